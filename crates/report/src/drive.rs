//! `overturn drive`: the driving (turning) test — document, text, path and
//! force curves.

use overturn_model::{Tractor, TractorKind};
use overturn_rigid3d::drive::{CircleFit, DriveResult, KMH};
use overturn_rigid3d::{ContactEvent, DriveCommand};
use serde::Serialize;

use crate::svg::{LinePlot, Series};
use crate::text::{f, fo};
use crate::tilt::{ContactModelDoc, EnergyDoc};
use crate::{Artifact, Table};

/// Schema tag of the document.
pub const SCHEMA: &str = "overturn.drive.v1";

/// The driver's command, in output units.
#[derive(Debug, Clone, Serialize)]
pub struct CommandDoc {
    /// Left track speed, km/h (tracked).
    pub left_track_km_h: Option<f64>,
    /// Right track speed, km/h (tracked).
    pub right_track_km_h: Option<f64>,
    /// Mean rear rim speed, km/h (wheeled).
    pub speed_km_h: Option<f64>,
    /// Inner front wheel steer angle, degrees; positive turns left (wheeled).
    pub steer_deg: Option<f64>,
    /// Front-right and front-left steer angles (Ackermann), degrees.
    pub wheel_steer_deg: Option<[f64; 2]>,
    /// Driving time after the start-up, s.
    pub duration_s: f64,
    /// Speed ramp-up time, s.
    pub ramp_s: f64,
    /// Ground slope, degrees.
    pub slope_deg: f64,
    /// Heading on the slope, degrees (0: contour, ground falling to the right).
    pub heading_deg: f64,
}

/// A fitted circle.
#[derive(Debug, Clone, Serialize)]
pub struct FitDoc {
    /// Radius, m.
    pub radius_m: f64,
    /// Centre (world x, y), m.
    pub centre_m: [f64; 2],
    /// RMS distance of the points from the circle, m.
    pub rms_residual_m: f64,
    /// Arc covered by the fitted points, degrees.
    pub arc_deg: f64,
    /// Number of points.
    pub points: usize,
}

impl From<&CircleFit> for FitDoc {
    fn from(c: &CircleFit) -> Self {
        FitDoc {
            radius_m: c.radius_m,
            centre_m: c.centre_m,
            rms_residual_m: c.rms_residual_m,
            arc_deg: c.arc.to_degrees(),
            points: c.points,
        }
    }
}

/// A discrete event of a run, tagged by `kind`.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum EventDoc {
    /// Every point of a contact group lost its load.
    GroupLift {
        /// Time, s.
        time_s: f64,
        /// Group index.
        group: usize,
    },
    /// A group took load again.
    GroupTouch {
        /// Time, s.
        time_s: f64,
        /// Group index.
        group: usize,
    },
    /// The pivoting axle reached an oscillation stop.
    StopReached {
        /// Time, s.
        time_s: f64,
        /// Oscillation angle, degrees.
        angle_deg: f64,
    },
    /// The tractor overturned.
    Overturn {
        /// Time, s.
        time_s: f64,
    },
}

impl EventDoc {
    /// The document of an event.
    pub fn of(e: &ContactEvent) -> Self {
        match *e {
            ContactEvent::GroupLift { time_s, group } => EventDoc::GroupLift { time_s, group },
            ContactEvent::GroupTouch { time_s, group } => EventDoc::GroupTouch { time_s, group },
            ContactEvent::StopReached { time_s, angle } => EventDoc::StopReached {
                time_s,
                angle_deg: angle.to_degrees(),
            },
            ContactEvent::Overturn { time_s } => EventDoc::Overturn { time_s },
        }
    }
}

/// One sample of the path.
#[derive(Debug, Clone, Serialize)]
pub struct PathPointDoc {
    /// Time since the start of driving, s.
    pub time_s: f64,
    /// System CoG (world), m.
    pub cog_m: [f64; 3],
    /// Heading, degrees (unwrapped).
    pub yaw_deg: f64,
    /// Centre of every wheel or track (world), m.
    pub centres_m: Vec<[f64; 3]>,
}

/// Comparison with a measured or published value.
#[derive(Debug, Clone, Serialize)]
pub struct DriveComparisonDoc {
    /// What is compared.
    pub quantity: String,
    /// Measured (published) value.
    pub measured: f64,
    /// This test's value.
    pub simulated: Option<f64>,
    /// Error, % of the measured value.
    pub error_percent: Option<f64>,
}

/// The `overturn drive` document.
#[derive(Debug, Clone, Serialize)]
pub struct DriveDoc {
    /// Tractor name.
    pub tractor: String,
    /// `wheeled` or `tracked`.
    pub kind: &'static str,
    /// The command.
    pub command: CommandDoc,
    /// Turning radius of the outer track's (outer front wheel's) centre, m
    /// (null: not turning).
    pub turning_radius_m: Option<f64>,
    /// The group whose path was fitted.
    pub fitted: String,
    /// The fit.
    pub fit: Option<FitDoc>,
    /// Circle fitted to the CoG path.
    pub cog_fit: Option<FitDoc>,
    /// Kinematic (no-slip) radius of the same point, m.
    pub kinematic_radius_m: Option<f64>,
    /// Mean yaw rate over the fit window, deg/s.
    pub yaw_rate_deg_s: f64,
    /// Start of the fit window, s.
    pub fit_after_s: f64,
    /// Time step, s.
    pub step_s: f64,
    /// Largest energy error fraction.
    pub energy_error_fraction: f64,
    /// Energy audit.
    pub energy: EnergyDoc,
    /// Time steps.
    pub steps: u64,
    /// Simulated time including settling, s.
    pub simulated_s: f64,
    /// Did the tractor overturn?
    pub overturned: bool,
    /// Lift-offs, touchdowns, stop contacts, overturn (first 100).
    pub events: Vec<EventDoc>,
    /// Mean normal force of every group over the fit window, N.
    pub mean_normal_force_n: Vec<(String, f64)>,
    /// The contact properties used.
    pub contact_model: ContactModelDoc,
    /// Where the inertia came from.
    pub inertia_source: String,
    /// `true` when the inertia is an estimate.
    pub inertia_estimated: bool,
    /// Against `[measured]`.
    pub measured_comparison: Vec<DriveComparisonDoc>,
    /// The path (with `--out`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path: Option<Vec<PathPointDoc>>,
    /// Modelling assumptions.
    pub assumptions: Vec<String>,
}

/// Build the document; `with_path` adds the sampled path.
pub fn document(t: &Tractor, r: &DriveResult, with_path: bool) -> DriveDoc {
    let o = &r.options;
    let command = match o.command {
        DriveCommand::Tracks { left_m_s, right_m_s } => CommandDoc {
            left_track_km_h: Some(left_m_s / KMH),
            right_track_km_h: Some(right_m_s / KMH),
            speed_km_h: None,
            steer_deg: None,
            wheel_steer_deg: None,
            duration_s: o.duration_s,
            ramp_s: o.ramp_s,
            slope_deg: o.slope.to_degrees(),
            heading_deg: o.heading.to_degrees(),
        },
        DriveCommand::Wheels { speed_m_s, steer_rad } => CommandDoc {
            left_track_km_h: None,
            right_track_km_h: None,
            speed_km_h: Some(speed_m_s / KMH),
            steer_deg: Some(steer_rad.to_degrees()),
            wheel_steer_deg: Some([r.steer_rad[0].to_degrees(), r.steer_rad[1].to_degrees()]),
            duration_s: o.duration_s,
            ramp_s: o.ramp_s,
            slope_deg: o.slope.to_degrees(),
            heading_deg: o.heading.to_degrees(),
        },
    };
    let fit_after = o.fit_after_s.unwrap_or(o.ramp_s + 0.2 * o.duration_s);
    let window: Vec<_> = r.samples.iter().filter(|s| s.time_s >= fit_after).collect();
    let mean_force = r
        .group_labels
        .iter()
        .enumerate()
        .map(|(g, l)| {
            let m = window.iter().map(|s| s.group_normal_force_n[g]).sum::<f64>() / window.len().max(1) as f64;
            (l.clone(), m)
        })
        .collect();
    let mut cmp = Vec::new();
    let row = |q: &str, m: Option<f64>| {
        m.map(|m| DriveComparisonDoc {
            quantity: q.into(),
            measured: m,
            simulated: r.turning_radius_m,
            error_percent: r.turning_radius_m.map(|s| 100.0 * (s - m) / m),
        })
    };
    cmp.extend(row("minimum turning radius, m", t.measured.minimum_turning_radius));
    cmp.extend(row(
        "source's own simulation: turning radius, m",
        t.measured.reference_simulation_turning_radius,
    ));
    let mut assumptions = t.assumptions.clone();
    assumptions.extend(r.assumptions.iter().cloned());
    assumptions.push(match r.kind {
        TractorKind::Tracked => "track speeds prescribed (hydrostatic drive); belt inertia neglected".into(),
        TractorKind::Wheeled => {
            "rear-wheel drive through an ideal open differential (equal longitudinal forces); front wheels steered by Ackermann geometry, rolling freely".into()
        }
    });
    DriveDoc {
        tractor: t.name.clone(),
        kind: crate::kind_name(r.kind),
        command,
        turning_radius_m: r.turning_radius_m,
        fitted: r.fitted_group.clone(),
        fit: r.fit.as_ref().map(FitDoc::from),
        cog_fit: r.cog_fit.as_ref().map(FitDoc::from),
        kinematic_radius_m: r.kinematic_radius_m,
        yaw_rate_deg_s: r.yaw_rate_rad_s.to_degrees(),
        fit_after_s: fit_after,
        step_s: r.step_s,
        energy_error_fraction: r.energy_error_fraction,
        energy: EnergyDoc::of(&r.energy),
        steps: r.steps,
        simulated_s: r.simulated_s,
        overturned: r.overturned,
        events: r.events.iter().take(100).map(EventDoc::of).collect(),
        mean_normal_force_n: mean_force,
        contact_model: ContactModelDoc::of(&r.contacts),
        inertia_source: t.inertia_source.describe().into(),
        inertia_estimated: t.inertia_source.is_estimate(),
        measured_comparison: cmp,
        path: with_path.then(|| {
            r.samples
                .iter()
                .map(|s| PathPointDoc {
                    time_s: s.time_s,
                    cog_m: s.cog_m,
                    yaw_deg: s.yaw_rad.to_degrees(),
                    centres_m: s.group_centre_m.clone(),
                })
                .collect()
        }),
        assumptions,
    }
}

/// Why a fit gives no turning radius: its arc is shorter than the least
/// arc a radius is reported from (a slow turn of a large tractor), with the
/// duration that would cover it at the run's yaw rate.
fn short_arc_note(d: &DriveDoc, fit: &FitDoc) -> String {
    let least = overturn_rigid3d::drive::MIN_TURNING_ARC.to_degrees();
    if d.turning_radius_m.is_some() || fit.arc_deg >= least {
        return String::new();
    }
    let mut s = format!(
        "  no turning radius: the fitted path covers {} deg of arc, less than the {least:.0} deg a radius is reported from",
        f(fit.arc_deg, 1)
    );
    let rate = d.yaw_rate_deg_s.abs();
    if rate > 0.0 && fit.arc_deg > 0.0 {
        // The window grows with the duration, in proportion where the fit
        // starts at a fraction of it (the default), by the extra time where
        // it starts at a given time: the larger covers both, 2 % to spare for
        // a yaw rate that is not quite steady.
        let dur = d.command.duration_s;
        let need = (1.02 * (dur * least / fit.arc_deg).max(dur + (least - fit.arc_deg) / rate)).ceil();
        let most = overturn_rigid3d::drive::MAX_DRIVE_DURATION_S;
        s += &if need <= most {
            format!("; a --duration of at least {need:.0} s covers it")
        } else {
            // A run that hardly turns (straight ahead, or a very slow turn):
            // no duration the test accepts covers the arc.
            format!("; at this yaw rate not even the longest --duration, {most:.0} s, covers it")
        };
    } else {
        s += "; the run does not turn";
    }
    s + "\n"
}

/// The warning that the results are unreliable (an energy audit closing
/// above 1 %, after the repeats at smaller steps), as the text and a study's
/// row give it.
pub fn unreliable(d: &DriveDoc) -> Option<String> {
    (d.energy_error_fraction > 0.01).then(|| {
        "the energy audit closes above 1 %: the step is too large for these contacts; results are unreliable"
            .to_string()
    })
}

/// Every warning of the document: [`unreliable`] (the text gives it).
pub fn warnings(d: &DriveDoc) -> Vec<String> {
    unreliable(d).into_iter().collect()
}

/// Text for people.
pub fn text(d: &DriveDoc) -> String {
    let mut s = format!("Driving test of {}\n", d.tractor);
    let c = &d.command;
    s += &match d.kind {
        "tracked" => format!(
            "  tracks: left {} km/h, right {} km/h",
            fo(c.left_track_km_h, 3),
            fo(c.right_track_km_h, 3)
        ),
        _ => format!(
            "  rear wheels {} km/h, inner front wheel steered {} deg (wheels {} / {} deg)",
            fo(c.speed_km_h, 3),
            fo(c.steer_deg, 2),
            fo(c.wheel_steer_deg.map(|w| w[0]), 2),
            fo(c.wheel_steer_deg.map(|w| w[1]), 2)
        ),
    };
    s += &format!(
        " for {} s on a {} deg slope; time step {:.3e} s; contacts: {} preset{}\n",
        f(c.duration_s, 1),
        f(c.slope_deg, 1),
        d.step_s,
        d.contact_model.preset,
        if d.contact_model.file_values {
            " where the tractor file gives no value"
        } else {
            ""
        }
    );
    s += &format!(
        "\n  turning radius of {} centre   {} m (kinematic {} m)\n",
        d.fitted,
        fo(d.turning_radius_m, 5),
        fo(d.kinematic_radius_m, 5)
    );
    if let Some(fit) = &d.fit {
        s += &format!(
            "  fitted after {} s over {} deg of arc, {} points, rms {:.2e} m\n",
            f(d.fit_after_s, 2),
            f(fit.arc_deg, 1),
            fit.points,
            fit.rms_residual_m
        );
        s += &short_arc_note(d, fit);
    }
    if let Some(cf) = &d.cog_fit {
        s += &format!(
            "  CoG path radius {} m, turning centre ({}, {}) m\n",
            f(cf.radius_m, 5),
            f(cf.centre_m[0], 4),
            f(cf.centre_m[1], 4)
        );
    }
    s += &format!("  yaw rate {} deg/s\n", f(d.yaw_rate_deg_s, 4));
    s += &format!(
        "  energy error {} % (residual {:.3e} J of {:.3e} J)\n",
        f(100.0 * d.energy_error_fraction, 4),
        d.energy.residual_j,
        d.energy.scale_j
    );
    if let Some(w) = unreliable(d) {
        s += &format!("  WARNING: {w}\n");
    }
    if d.overturned {
        s += "  the tractor OVERTURNED\n";
    }
    for (l, fmean) in &d.mean_normal_force_n {
        s += &format!("  mean normal force {l:<14} {} N\n", f(*fmean, 2));
    }
    if !d.measured_comparison.is_empty() {
        s += "\n  against [measured]                              measured  simulated  error %\n";
        for c in &d.measured_comparison {
            s += &format!(
                "  {:<46}{:>9} {:>10} {:>8}\n",
                c.quantity,
                f(c.measured, 5),
                fo(c.simulated, 5),
                fo(c.error_percent, 2)
            );
        }
    }
    s += &crate::tilt::contact_lines(&d.contact_model);
    s += &format!(
        "  inertia: {}{}\n",
        d.inertia_source,
        if d.inertia_estimated { " (estimate)" } else { "" }
    );
    for a in &d.assumptions {
        s += &format!("  assumption: {a}\n");
    }
    s
}

/// CSV and SVG files for `--out`.
pub fn artifacts(t: &Tractor, r: &DriveResult) -> Vec<Artifact> {
    let snake = |s: &str| s.replace('-', "_");
    let mut cols: Vec<String> = ["time_s", "cog_x_m", "cog_y_m", "cog_z_m", "yaw_deg"]
        .map(String::from)
        .to_vec();
    for l in &r.group_labels {
        let l = snake(l);
        cols.push(format!("{l}_x_m"));
        cols.push(format!("{l}_y_m"));
        cols.push(format!("{l}_normal_n"));
        cols.push(format!("{l}_tangential_x_n"));
        cols.push(format!("{l}_tangential_y_n"));
        cols.push(format!("{l}_sliding_fraction"));
    }
    let mut table = Table::with_columns(cols);
    for s in &r.samples {
        let mut row = vec![s.time_s, s.cog_m[0], s.cog_m[1], s.cog_m[2], s.yaw_rad.to_degrees()];
        for g in 0..r.group_labels.len() {
            row.push(s.group_centre_m[g][0]);
            row.push(s.group_centre_m[g][1]);
            row.push(s.group_normal_force_n[g]);
            row.push(s.group_tangential_force_n[g][0]);
            row.push(s.group_tangential_force_n[g][1]);
            row.push(s.group_sliding_fraction[g]);
        }
        table.push(row);
    }
    let mut out = vec![Artifact::new("drive/path.csv", table.to_csv())];
    let mut plot = LinePlot::new(format!("{}: path seen from above", t.name), "x (m)", "y (m)");
    plot.include_zero = false;
    plot = plot.with_series(Series::new(
        "CoG",
        r.samples.iter().map(|s| (s.cog_m[0], s.cog_m[1])).collect(),
    ));
    for (g, l) in r.group_labels.iter().enumerate() {
        plot = plot.with_series(Series::new(
            format!("{l} centre"),
            r.samples
                .iter()
                .map(|s| (s.group_centre_m[g][0], s.group_centre_m[g][1]))
                .collect(),
        ));
    }
    if let Some(fit) = &r.fit {
        let pts = (0..=180)
            .map(|k| {
                let a = k as f64 * std::f64::consts::TAU / 180.0;
                (
                    fit.centre_m[0] + fit.radius_m * a.cos(),
                    fit.centre_m[1] + fit.radius_m * a.sin(),
                )
            })
            .collect();
        plot = plot.with_series(Series::new(format!("fitted circle R = {:.4} m", fit.radius_m), pts).dashed());
    }
    out.push(Artifact::new("drive/path.svg", plot.to_svg()));
    let mut forces = LinePlot::new(format!("{}: contact forces", t.name), "time (s)", "normal force (N)");
    for (g, l) in r.group_labels.iter().enumerate() {
        forces = forces.with_series(Series::new(
            l.clone(),
            r.samples
                .iter()
                .map(|s| (s.time_s, s.group_normal_force_n[g]))
                .collect(),
        ));
    }
    out.push(Artifact::new("drive/normal_forces.svg", forces.to_svg()));
    let mut tang = LinePlot::new(
        format!("{}: tangential contact forces", t.name),
        "time (s)",
        "tangential force (N)",
    );
    for (g, l) in r.group_labels.iter().enumerate() {
        tang = tang.with_series(Series::new(
            l.clone(),
            r.samples
                .iter()
                .map(|s| {
                    let v = s.group_tangential_force_n[g];
                    (s.time_s, (v[0] * v[0] + v[1] * v[1]).sqrt())
                })
                .collect(),
        ));
    }
    out.push(Artifact::new("drive/tangential_forces.svg", tang.to_svg()));
    out
}
