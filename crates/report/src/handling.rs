//! `overturn handling`: a planar manoeuvre with the overturn margin in time
//! (document, text, time-series CSV, path and time plots), and the fit of
//! measured braking tests.

use overturn_model::Tractor;
use overturn_planar::{BrakingFit, HandlingEventKind, HandlingRun, HandlingSample};
use serde::Serialize;

use crate::svg::{escape, nice_ticks};
use crate::text::{f, fo};
use crate::{Artifact, LinePlot, Series, Svg, Table};

/// Schema tag of the handling document.
pub const SCHEMA: &str = "overturn.handling.v1";
/// Schema tag of the braking-fit document.
pub const FIT_SCHEMA: &str = "overturn.braking-fit.v1";

/// One wheel's loads over the run.
#[derive(Debug, Clone, Serialize)]
pub struct WheelDoc {
    /// `rear-right`, `rear-left`, `front-right` or `front-left`.
    pub wheel: String,
    /// Static load on level ground, N.
    pub static_load_n: f64,
    /// Smallest normal load in the time series, N.
    pub min_load_n: f64,
    /// Largest normal load in the time series, N.
    pub max_load_n: f64,
    /// Tyre–ground friction used.
    pub friction: f64,
}

/// An event of the run.
#[derive(Debug, Clone, Serialize)]
pub struct EventDoc {
    /// Time, s.
    pub time_s: f64,
    /// `braking_start`, `wheel_lift`, `wheel_landing`, `tip_over`, `stopped` or `spin_out`.
    pub event: String,
    /// The wheel, for lifts and landings.
    pub wheel: Option<String>,
    /// For a tip-over, what decided it: `criterion` (the statics' quasi-static
    /// test with a wheel lifted), `support` (the resultant left the planar
    /// three-wheel support) or `lost_support` (no load distribution carries
    /// the tractor).
    pub cause: Option<String>,
    /// Lateral acceleration then, m/s².
    pub lateral_accel_m_s2: f64,
    /// Speed then, m/s.
    pub speed_m_s: f64,
    /// In words.
    pub description: String,
}

/// The ground of the run.
#[derive(Debug, Clone, Serialize)]
pub struct SoilDoc {
    /// Preset name or `custom`.
    pub name: String,
    /// Cone index, kPa.
    pub cone_index_kpa: f64,
    /// Friction given by the scenario (`null`: the tyre file's or the default, see `wheels`).
    pub friction: Option<f64>,
}

/// The `overturn handling` document.
#[derive(Debug, Clone, Serialize)]
pub struct HandlingDoc {
    /// Tractor name.
    pub tractor: String,
    /// Scenario name.
    pub scenario: String,
    /// `completed`, `stopped` or `tip_over`.
    pub end: String,
    /// Time the run ended, s.
    pub end_time_s: f64,
    /// RK4 step, s: the fixed step, or the grid of the adaptive steps.
    pub step_s: f64,
    /// `adaptive` (steps of whole multiples of `step_s` where the local
    /// error estimate allows, docs/methods.md §9) or `fixed`.
    pub step_control: String,
    /// Steps taken.
    pub steps: usize,
    /// Adaptive steps computed and not used (error estimate above the
    /// tolerance, or taken again in steps of `step_s` around an event, a
    /// possible extreme or a numerical failure); 0 with fixed steps.
    pub rejected_steps: usize,
    /// Steps shortened below `step_s` for the stability of the explicit step
    /// (stiff tyre dynamics at low speed).
    pub shortened_steps: usize,
    /// Steps of `step_s` taken in parts because a load solve at one of their
    /// stages found no loads (near the edge of grip); 0 in most runs.
    pub split_steps: usize,
    /// Model evaluations whose load transfer stalled short of its tolerance
    /// (1e-12 of the weight) and took the closest loads (residual at most 1e-3
    /// of the weight): a tyre working right at its friction limit.
    pub approximate_load_evaluations: usize,
    /// Largest residual of those loads, as a fraction of the weight.
    pub max_load_residual_fraction: f64,
    /// The ground.
    pub soil: SoilDoc,
    /// Yaw inertia used, kg·m².
    pub yaw_inertia_kg_m2: f64,
    /// Critical lateral acceleration of a left turn (the statics), m/s²
    /// (`null`: the tractor does not overturn to that side; margin 1 there).
    pub critical_lateral_accel_left_turn_m_s2: Option<f64>,
    /// Critical lateral acceleration of a right turn, m/s² (`null` as above).
    pub critical_lateral_accel_right_turn_m_s2: Option<f64>,
    /// Where the critical values come from.
    pub critical_method: String,
    /// What decides the tip-over that ends a run.
    pub tip_over_rule: String,
    /// Start of braking, s (`null` without braking).
    pub braking_start_s: Option<f64>,
    /// Speed at the start of braking, m/s.
    pub braking_speed_m_s: Option<f64>,
    /// Distance from the start of braking to rest, m (`null`: no braking, or not at rest by the end).
    pub braking_distance_m: Option<f64>,
    /// Time from the start of braking to rest, s.
    pub braking_time_s: Option<f64>,
    /// Mean deceleration `v0/t` of the braking, m/s².
    pub braking_mean_deceleration_m_s2: Option<f64>,
    /// Largest |lateral acceleration| of the CoG, m/s².
    pub max_lateral_accel_m_s2: f64,
    /// When, s.
    pub max_lateral_accel_time_s: f64,
    /// Smallest overturn margin `1 − |a_y|/a_crit` (0: at the critical value; negative: beyond).
    pub min_overturn_margin: f64,
    /// When, s.
    pub min_overturn_margin_time_s: f64,
    /// First time a wheel on the inside of the turn unloads (normal load 0), s; `null` if none does.
    pub inner_wheel_lift_time_s: Option<f64>,
    /// That wheel.
    pub inner_wheel_lift_wheel: Option<String>,
    /// Lateral acceleration at that lift, m/s².
    pub inner_wheel_lift_lateral_accel_m_s2: Option<f64>,
    /// First time any wheel unloads, s.
    pub first_wheel_lift_time_s: Option<f64>,
    /// That wheel.
    pub first_wheel_lift_wheel: Option<String>,
    /// Time the tip-over begins, s (`null`: no tip-over).
    pub tip_over_time_s: Option<f64>,
    /// What decided it (see [`EventDoc::cause`]).
    pub tip_over_cause: Option<String>,
    /// Lateral acceleration of the CoG then, m/s².
    pub tip_over_lateral_accel_m_s2: Option<f64>,
    /// Longitudinal acceleration of the CoG then, m/s².
    pub tip_over_longitudinal_accel_m_s2: Option<f64>,
    /// Largest speed, m/s.
    pub max_speed_m_s: f64,
    /// Speed at the end, m/s.
    pub final_speed_m_s: f64,
    /// Distance travelled by the CoG, m.
    pub distance_m: f64,
    /// Largest |yaw rate|, deg/s.
    pub max_yaw_rate_deg_s: f64,
    /// Largest |sideslip angle| of the CoG, deg.
    pub max_sideslip_deg: f64,
    /// Turning radius of the rear axle centre at the end, m.
    pub final_rear_axle_radius_m: Option<f64>,
    /// Kinematic radius `L/tan δ` of the final Ackermann steer angle, m.
    pub kinematic_radius_m: Option<f64>,
    /// Per wheel.
    pub wheels: Vec<WheelDoc>,
    /// Events in time order.
    pub events: Vec<EventDoc>,
    /// Defaults and estimates applied.
    pub assumptions: Vec<String>,
}

fn event_name(k: HandlingEventKind, labels: &[String; 4]) -> (&'static str, Option<String>) {
    match k {
        HandlingEventKind::BrakingStart => ("braking_start", None),
        HandlingEventKind::WheelLift { wheel } => ("wheel_lift", Some(labels[wheel].clone())),
        HandlingEventKind::WheelLanding { wheel } => ("wheel_landing", Some(labels[wheel].clone())),
        HandlingEventKind::TipOver { .. } => ("tip_over", None),
        HandlingEventKind::Stopped => ("stopped", None),
        HandlingEventKind::SpinOut => ("spin_out", None),
    }
}

/// A critical value for outputs: `None` where it is infinite.
fn finite(a: f64) -> Option<f64> {
    a.is_finite().then_some(a)
}

/// Build the document.
pub fn document(t: &Tractor, run: &HandlingRun) -> HandlingDoc {
    let s = &run.summary;
    let b = s.braking.as_ref();
    let wheels = (0..4)
        .map(|i| {
            let loads = run.samples.iter().map(|p| p.tyres[i].normal);
            WheelDoc {
                wheel: run.wheel_labels[i].clone(),
                static_load_n: run.static_loads[i],
                min_load_n: loads.clone().fold(f64::INFINITY, f64::min),
                max_load_n: loads.fold(f64::NEG_INFINITY, f64::max),
                friction: run.friction[i],
            }
        })
        .collect();
    HandlingDoc {
        tractor: t.name.clone(),
        scenario: run.scenario.clone(),
        end: run.end.name().into(),
        end_time_s: run.end_time,
        step_s: run.step,
        step_control: run.step_control.name().into(),
        steps: run.steps,
        rejected_steps: run.rejected_steps,
        shortened_steps: run.shortened_steps,
        split_steps: run.split_steps,
        approximate_load_evaluations: run.approximate_load_evaluations,
        max_load_residual_fraction: run.max_load_residual,
        soil: SoilDoc {
            name: run.soil.name.clone(),
            cone_index_kpa: run.soil.cone_index / 1e3,
            friction: run.soil.friction,
        },
        yaw_inertia_kg_m2: run.yaw_inertia,
        critical_lateral_accel_left_turn_m_s2: finite(run.limit.left_turn),
        critical_lateral_accel_right_turn_m_s2: finite(run.limit.right_turn),
        critical_method: run.limit.method.clone(),
        tip_over_rule: run.tip_over_rule.clone(),
        braking_start_s: b.map(|b| b.start),
        braking_speed_m_s: b.map(|b| b.speed_at_start),
        braking_distance_m: b.and_then(|b| b.distance),
        braking_time_s: b.and_then(|b| b.time),
        braking_mean_deceleration_m_s2: b.and_then(|b| b.mean_deceleration()),
        max_lateral_accel_m_s2: s.max_lateral_acceleration,
        max_lateral_accel_time_s: s.time_of_max_lateral_acceleration,
        min_overturn_margin: s.min_overturn_margin,
        min_overturn_margin_time_s: s.time_of_min_margin,
        inner_wheel_lift_time_s: s.inner_wheel_lift.as_ref().map(|l| l.time),
        inner_wheel_lift_wheel: s.inner_wheel_lift.as_ref().map(|l| run.wheel_labels[l.wheel].clone()),
        inner_wheel_lift_lateral_accel_m_s2: s.inner_wheel_lift.as_ref().map(|l| l.lateral_acceleration),
        first_wheel_lift_time_s: s.first_wheel_lift.as_ref().map(|l| l.time),
        first_wheel_lift_wheel: s.first_wheel_lift.as_ref().map(|l| run.wheel_labels[l.wheel].clone()),
        tip_over_time_s: s.tip_over.as_ref().map(|x| x.time),
        tip_over_cause: s.tip_over.as_ref().map(|x| x.cause.name().to_string()),
        tip_over_lateral_accel_m_s2: s.tip_over.as_ref().map(|x| x.lateral_acceleration),
        tip_over_longitudinal_accel_m_s2: s.tip_over.as_ref().map(|x| x.longitudinal_acceleration),
        max_speed_m_s: s.max_speed,
        final_speed_m_s: s.final_speed,
        distance_m: s.distance,
        max_yaw_rate_deg_s: s.max_yaw_rate.to_degrees(),
        max_sideslip_deg: s.max_sideslip.to_degrees(),
        final_rear_axle_radius_m: s.final_rear_axle_radius,
        kinematic_radius_m: s.final_kinematic_radius,
        wheels,
        events: run
            .events
            .iter()
            .map(|e| {
                let (name, wheel) = event_name(e.kind, &run.wheel_labels);
                EventDoc {
                    time_s: e.time,
                    event: name.into(),
                    wheel,
                    cause: match e.kind {
                        HandlingEventKind::TipOver { cause } => Some(cause.name().into()),
                        _ => None,
                    },
                    lateral_accel_m_s2: e.lateral_acceleration,
                    speed_m_s: e.speed,
                    description: e.describe(&run.wheel_labels),
                }
            })
            .collect(),
        assumptions: run.assumptions.clone(),
    }
}

/// The warnings of the document: loads taken with a load-transfer residual
/// (the text and the report give them).
pub fn warnings(d: &HandlingDoc) -> Vec<String> {
    (d.approximate_load_evaluations > 0)
        .then(|| {
            format!(
                "{} evaluations took loads whose load-transfer residual is up to {:.1e} of the weight (a tyre at its friction limit)",
                d.approximate_load_evaluations, d.max_load_residual_fraction
            )
        })
        .into_iter()
        .collect()
}

/// Text for people.
pub fn text(d: &HandlingDoc) -> String {
    let mut s = format!("Handling: {} — {}\n", d.tractor, d.scenario);
    s += &format!(
        "  ground                 {} (cone index {} kPa{})\n",
        d.soil.name,
        f(d.soil.cone_index_kpa, 0),
        d.soil
            .friction
            .map(|m| format!(", friction {}", f(m, 2)))
            .unwrap_or_default()
    );
    let end = match d.end.as_str() {
        "stopped" => "at rest",
        "spin_out" => {
            "spin-out: the forward speed is zero while the tractor still slides or spins (the planar model ends here)"
        }
        "tip_over" => "tip-over begins (the planar model ends here)",
        _ => "end of the manoeuvre",
    };
    let steps = match d.step_control.as_str() {
        "fixed" => format!("{} steps of {} ms", d.steps, f(1e3 * d.step_s, 3)),
        _ => format!(
            "{} adaptive steps on a {} ms grid ({} rejected)",
            d.steps,
            f(1e3 * d.step_s, 3),
            d.rejected_steps
        ),
    };
    s += &format!(
        "  run                    {} s, {steps}; ended: {end}\n",
        f(d.end_time_s, 3)
    );
    if d.shortened_steps > 0 {
        s += &format!(
            "                         {} steps shortened for the stability of the explicit step (stiff tyres at low speed)\n",
            d.shortened_steps
        );
    }
    if d.split_steps > 0 {
        s += &format!(
            "                         {} steps taken in parts: a load solve at one of their stages found no loads (the edge of grip; a finer --step-ms shows whether the verdict holds)\n",
            d.split_steps
        );
    }
    for w in warnings(d) {
        s += &format!("  warning                {w}\n");
    }
    let crit = |a: Option<f64>| match a {
        Some(a) => format!("{} m/s²", f(a, 3)),
        None => "none (does not overturn to that side; margin 1)".into(),
    };
    s += &format!(
        "  critical lateral accel left turn {}, right turn {} ({})\n",
        crit(d.critical_lateral_accel_left_turn_m_s2),
        crit(d.critical_lateral_accel_right_turn_m_s2),
        d.critical_method
    );
    s += &format!(
        "  max lateral accel      {} m/s² at {} s\n",
        f(d.max_lateral_accel_m_s2, 3),
        f(d.max_lateral_accel_time_s, 3)
    );
    s += &format!(
        "  min overturn margin    {} at {} s{}\n",
        f(d.min_overturn_margin, 3),
        f(d.min_overturn_margin_time_s, 3),
        if d.min_overturn_margin < 0.0 {
            "  (beyond the critical lateral acceleration)"
        } else {
            ""
        }
    );
    match (&d.inner_wheel_lift_time_s, &d.inner_wheel_lift_wheel) {
        (Some(t), Some(w)) => {
            s += &format!(
                "  inner wheel lifts      {w} at {} s (lateral accel {} m/s²)\n",
                f(*t, 4),
                fo(d.inner_wheel_lift_lateral_accel_m_s2, 3)
            )
        }
        _ => s += "  inner wheel lifts      no\n",
    }
    if d.first_wheel_lift_time_s != d.inner_wheel_lift_time_s {
        if let (Some(t), Some(w)) = (&d.first_wheel_lift_time_s, &d.first_wheel_lift_wheel) {
            s += &format!("  first wheel lift       {w} at {} s\n", f(*t, 4));
        }
    }
    if let Some(t) = d.tip_over_time_s {
        s += &format!(
            "  tip-over begins        at {} s, lateral accel {} m/s², longitudinal {} m/s² ({})\n",
            f(t, 4),
            fo(d.tip_over_lateral_accel_m_s2, 3),
            fo(d.tip_over_longitudinal_accel_m_s2, 3),
            d.tip_over_cause.as_deref().unwrap_or("")
        );
    }
    s += &format!("  tip-over rule          {}\n", d.tip_over_rule);
    if let Some(t0) = d.braking_start_s {
        s += &format!(
            "  braking                from {} s at {} m/s: distance {} m, time {} s, mean deceleration {} m/s²\n",
            f(t0, 3),
            fo(d.braking_speed_m_s, 3),
            fo(d.braking_distance_m, 3),
            fo(d.braking_time_s, 3),
            fo(d.braking_mean_deceleration_m_s2, 3)
        );
        if d.end == "spin_out" {
            s += "                         (no braking distance: the tractor spun out before it came to rest)\n";
        } else if d.braking_distance_m.is_none() {
            s += "                         (not at rest by the end of the run)\n";
        }
    }
    s += &format!(
        "  speed                  max {} m/s, final {} m/s; distance {} m\n",
        f(d.max_speed_m_s, 3),
        f(d.final_speed_m_s, 3),
        f(d.distance_m, 2)
    );
    s += &format!(
        "  yaw rate max           {} deg/s; sideslip max {} deg\n",
        f(d.max_yaw_rate_deg_s, 2),
        f(d.max_sideslip_deg, 2)
    );
    if let Some(r) = d.final_rear_axle_radius_m {
        s += &format!(
            "  final turn radius      {} m (rear axle centre; kinematic L/tan δ {} m)\n",
            f(r, 3),
            fo(d.kinematic_radius_m, 3)
        );
    }
    s += "  wheel loads, N         static      min       max   friction\n";
    for w in &d.wheels {
        s += &format!(
            "    {:<20}{:>9} {:>9} {:>9} {:>9}\n",
            w.wheel,
            f(w.static_load_n, 0),
            f(w.min_load_n, 0),
            f(w.max_load_n, 0),
            f(w.friction, 2)
        );
    }
    for e in &d.events {
        s += &format!("  event {:>9} s  {}\n", f(e.time_s, 4), e.description);
    }
    for a in &d.assumptions {
        s += &format!("  assumption: {a}\n");
    }
    s
}

/// Column names of the time series, with the run's wheel labels.
pub fn time_series_columns(labels: &[String; 4]) -> Vec<String> {
    let mut c: Vec<String> = [
        "t_s",
        "x_m",
        "y_m",
        "yaw_deg",
        "u_m_s",
        "v_m_s",
        "speed_m_s",
        "yaw_rate_deg_s",
        "distance_m",
        "a_x_m_s2",
        "a_y_m_s2",
        "overturn_margin",
        "brake_demand_n",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for w in labels {
        let w = w.replace('-', "_");
        for q in [
            "steer_deg",
            "normal_n",
            "traction_n",
            "resistance_n",
            "brake_n",
            "longitudinal_n",
            "lateral_n",
            "slip_angle_deg",
            "slip",
        ] {
            c.push(format!("{w}_{q}"));
        }
    }
    c
}

/// The time series as a table (the data every plot is drawn from).
pub fn time_series(run: &HandlingRun) -> Table {
    let mut t = Table::with_columns(time_series_columns(&run.wheel_labels));
    for p in &run.samples {
        let mut row = vec![
            p.t,
            p.x,
            p.y,
            p.yaw.to_degrees(),
            p.u,
            p.v,
            p.speed(),
            p.r.to_degrees(),
            p.distance,
            p.a_x,
            p.a_y,
            p.margin,
            p.brake_demand,
        ];
        for ty in &p.tyres {
            row.extend([
                ty.steer.to_degrees(),
                ty.normal,
                ty.traction,
                ty.resistance,
                ty.brake,
                ty.longitudinal,
                ty.lateral,
                ty.slip_angle.to_degrees(),
                ty.slip,
            ]);
        }
        t.push(row);
    }
    t
}

fn with_events(mut plot: LinePlot, run: &HandlingRun) -> LinePlot {
    for e in &run.events {
        let label = match e.kind {
            HandlingEventKind::WheelLift { wheel } => format!("{} lifts", run.wheel_labels[wheel]),
            HandlingEventKind::WheelLanding { wheel } => format!("{} lands", run.wheel_labels[wheel]),
            HandlingEventKind::TipOver { .. } => "tip-over".into(),
            HandlingEventKind::Stopped => "at rest".into(),
            HandlingEventKind::SpinOut => "spin-out".into(),
            HandlingEventKind::BrakingStart => "brakes on".into(),
        };
        plot = plot.with_marker(e.time, label);
    }
    plot
}

fn series(run: &HandlingRun, name: &str, y: impl Fn(&HandlingSample) -> f64) -> Series {
    Series::new(name, run.samples.iter().map(|p| (p.t, y(p))).collect())
}

/// The path of the CoG in the ground frame at equal scale, with the
/// tractor's outline at intervals and the events marked.
pub fn path_svg(t: &Tractor, run: &HandlingRun) -> String {
    let (w, h) = (760.0, 600.0);
    let (ml, mr, mt, mb) = (70.0, 30.0, 44.0, 56.0);
    // Outline of the envelope relative to the CoG, body axes.
    let e = &t.envelope;
    let outline = [
        (e.x_min(), -0.5 * e.width),
        (e.x_max(), -0.5 * e.width),
        (e.x_max(), 0.5 * e.width),
        (e.x_min(), 0.5 * e.width),
    ]
    .map(|(x, y)| (x - t.cog.x, y - t.cog.y));
    let world = |p: &HandlingSample, (bx, by): (f64, f64)| {
        let (sn, cs) = p.yaw.sin_cos();
        (p.x + cs * bx - sn * by, p.y + sn * bx + cs * by)
    };
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in &run.samples {
        for c in outline {
            let (x, y) = world(p, c);
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
    }
    // Equal scale on both axes.
    let (pw, ph) = (w - ml - mr, h - mt - mb);
    let scale = (pw / (x1 - x0).max(1e-9)).min(ph / (y1 - y0).max(1e-9));
    let cx = 0.5 * (x0 + x1);
    let cy = 0.5 * (y0 + y1);
    let sx = |x: f64| ml + 0.5 * pw + (x - cx) * scale;
    let sy = |y: f64| mt + 0.5 * ph - (y - cy) * scale;
    let mut s = Svg::new(w, h);
    s.text(
        w / 2.0,
        24.0,
        &format!("{}: path of the CoG", t.name),
        "middle",
        15.0,
        "bold",
    );
    s.raw(&format!(
        "<rect x=\"{ml}\" y=\"{mt}\" width=\"{pw}\" height=\"{ph}\" fill=\"none\" stroke=\"#444\"/>"
    ));
    let (xa, xb) = (cx - 0.5 * pw / scale, cx + 0.5 * pw / scale);
    let (ya, yb) = (cy - 0.5 * ph / scale, cy + 0.5 * ph / scale);
    for tk in nice_ticks(xa, xb, 8) {
        let x = sx(tk);
        s.line(x, mt, x, mt + ph, "#e6e6e6", 1.0);
        s.text(x, mt + ph + 18.0, &format!("{tk}"), "middle", 12.0, "normal");
    }
    for tk in nice_ticks(ya, yb, 6) {
        let y = sy(tk);
        s.line(ml, y, ml + pw, y, "#e6e6e6", 1.0);
        s.text(ml - 6.0, y + 4.0, &format!("{tk}"), "end", 12.0, "normal");
    }
    s.text(
        ml + pw / 2.0,
        h - 14.0,
        "X (m), initial heading",
        "middle",
        13.0,
        "normal",
    );
    s.raw(&format!(
        "<text x=\"18\" y=\"{0}\" font-size=\"13\" text-anchor=\"middle\" transform=\"rotate(-90 18 {0})\" font-family=\"sans-serif\">Y (m), to the initial left</text>",
        mt + ph / 2.0
    ));
    // Outlines at about ten instants.
    let n = run.samples.len();
    let every = (n / 10).max(1);
    for (k, p) in run.samples.iter().enumerate() {
        if k % every == 0 || k + 1 == n {
            let pts: Vec<(f64, f64)> = outline
                .iter()
                .map(|c| {
                    let (x, y) = world(p, *c);
                    (sx(x), sy(y))
                })
                .collect();
            s.polygon(&pts, "none", "#9aa7b8");
        }
    }
    let path: Vec<(f64, f64)> = run.samples.iter().map(|p| (sx(p.x), sy(p.y))).collect();
    s.polyline(&path, "#1f77b4", 2.0);
    // Labels already placed (x, y of the baseline start, width): a label that
    // would overlap one moves down, with a leader to its point.
    let mut placed: Vec<(f64, f64, f64)> = Vec::new();
    for e in &run.events {
        let Some(p) = run
            .samples
            .iter()
            .min_by(|a, b| (a.t - e.time).abs().total_cmp(&(b.t - e.time).abs()))
        else {
            continue;
        };
        let (color, label) = match e.kind {
            HandlingEventKind::WheelLift { wheel } => ("#d62728", format!("{} lifts", run.wheel_labels[wheel])),
            HandlingEventKind::WheelLanding { wheel } => ("#2ca02c", format!("{} lands", run.wheel_labels[wheel])),
            HandlingEventKind::TipOver { .. } => ("#d62728", "tip-over".to_string()),
            HandlingEventKind::Stopped => ("#000000", "at rest".to_string()),
            HandlingEventKind::SpinOut => ("#d62728", "spin-out".to_string()),
            HandlingEventKind::BrakingStart => ("#ff7f0e", "brakes on".to_string()),
        };
        let text = format!("{label} ({:.2} s)", e.time);
        let (px, py) = (sx(p.x), sy(p.y));
        let (tx, width) = (px + 7.0, 6.2 * text.chars().count() as f64);
        let mut ty = py - 6.0;
        let overlaps = |ty: f64, placed: &[(f64, f64, f64)]| {
            placed
                .iter()
                .any(|&(x, y, w)| tx < x + w && x < tx + width && (ty - y).abs() < 13.0)
        };
        while overlaps(ty, &placed) {
            ty += 13.0;
        }
        if ty > py - 6.0 + 1.0 {
            s.line(px, py, tx - 2.0, ty - 4.0, color, 0.8);
        }
        placed.push((tx, ty, width));
        s.circle(px, py, 4.5, color);
        s.raw(&format!(
            "<text x=\"{tx:.2}\" y=\"{ty:.2}\" font-size=\"11\" fill=\"{color}\" font-family=\"sans-serif\">{}</text>",
            escape(&text)
        ));
    }
    s.finish()
}

/// Every file for `--out`: the time series and the plots drawn from it.
pub fn artifacts(t: &Tractor, run: &HandlingRun) -> Vec<Artifact> {
    let velocity = with_events(
        LinePlot::new(format!("{}: velocities", t.name), "time (s)", "velocity (m/s)")
            .with_series(series(run, "forward u", |p| p.u))
            .with_series(series(run, "lateral v", |p| p.v))
            .with_series(series(run, "speed", |p| p.speed()).dashed()),
        run,
    );
    let crit_l = run.limit.left_turn;
    let crit_r = run.limit.right_turn;
    let t_end = run.end_time;
    let mut lateral = LinePlot::new(
        format!("{}: lateral acceleration", t.name),
        "time (s)",
        "lateral acceleration (m/s²)",
    )
    .with_series(series(run, "a_y of the CoG", |p| p.a_y));
    // A side without a finite critical value has no line.
    if crit_l.is_finite() {
        lateral =
            lateral.with_series(Series::new("critical, left turn", vec![(0.0, crit_l), (t_end, crit_l)]).dashed());
    }
    if crit_r.is_finite() {
        lateral =
            lateral.with_series(Series::new("critical, right turn", vec![(0.0, -crit_r), (t_end, -crit_r)]).dashed());
    }
    let lateral = with_events(lateral, run);
    let margin = with_events(
        LinePlot::new(
            format!("{}: overturn margin 1 − |a_y|/a_crit", t.name),
            "time (s)",
            "overturn margin",
        )
        .with_series(series(run, "overturn margin", |p| p.margin)),
        run,
    );
    let mut loads = LinePlot::new(format!("{}: wheel normal loads", t.name), "time (s)", "normal load (N)");
    let mut lateral_forces = LinePlot::new(
        format!("{}: tyre lateral forces", t.name),
        "time (s)",
        "lateral force across the wheel (N)",
    );
    for (i, label) in run.wheel_labels.iter().enumerate() {
        loads = loads.with_series(series(run, label, |p| p.tyres[i].normal));
        lateral_forces = lateral_forces.with_series(series(run, label, |p| p.tyres[i].lateral));
    }
    vec![
        Artifact::new("handling/time_series.csv", time_series(run).to_csv()),
        Artifact::new("handling/path.svg", path_svg(t, run)),
        Artifact::new("handling/velocity.svg", velocity.to_svg()),
        Artifact::new("handling/lateral_acceleration.svg", lateral.to_svg()),
        Artifact::new("handling/overturn_margin.svg", margin.to_svg()),
        Artifact::new("handling/wheel_loads.svg", with_events(loads, run).to_svg()),
        Artifact::new("handling/lateral_forces.svg", with_events(lateral_forces, run).to_svg()),
    ]
}

// ------------------------------------------------------------- braking fit

/// One run of a braking test against the fit.
#[derive(Debug, Clone, Serialize)]
pub struct FitRunDoc {
    /// Measured braking distance, m.
    pub distance_m: f64,
    /// Measured braking time, s.
    pub time_s: f64,
    /// The run's own deceleration `2d/t²`, m/s².
    pub deceleration_m_s2: f64,
    /// Distance of the fit at the measured time, m.
    pub fitted_distance_m: f64,
    /// Measured minus fitted, m.
    pub residual_m: f64,
    /// Distance of the offset fit, m.
    pub offset_fit_distance_m: f64,
    /// Speed at the start of braking that stops in the measured time, m/s.
    pub initial_speed_m_s: f64,
    /// The handling model's stopping distance from that speed, m.
    pub simulated_distance_m: Option<f64>,
    /// The handling model's stopping time, s.
    pub simulated_time_s: Option<f64>,
    /// More than 1 g: not possible for rubber on a road.
    pub implausible: bool,
}

/// One surface.
#[derive(Debug, Clone, Serialize)]
pub struct FitSurfaceDoc {
    /// Surface name.
    pub surface: String,
    /// Soil used in the re-simulation.
    pub soil: String,
    /// Cone index, kPa.
    pub cone_index_kpa: f64,
    /// Braked axles.
    pub braked_axles: String,
    /// Number of runs.
    pub runs_count: usize,
    /// Fitted constant deceleration (`d = a t²/2`), m/s².
    pub deceleration_m_s2: f64,
    /// Effective friction `a/g`.
    pub effective_friction: f64,
    /// RMS distance residual, m.
    pub rms_residual_m: f64,
    /// Coefficient of determination of the fit.
    pub r_squared: f64,
    /// Offset fit `d = a t²/2 + c`: deceleration, m/s².
    pub offset_fit_deceleration_m_s2: f64,
    /// Offset fit: offset, m.
    pub offset_fit_offset_m: f64,
    /// Offset fit: RMS residual, m.
    pub offset_fit_rms_residual_m: f64,
    /// Friction of the braked wheels (locked) that gives the fitted deceleration in the handling model.
    pub braked_wheel_friction: Option<f64>,
    /// Every run.
    pub runs: Vec<FitRunDoc>,
}

/// The braking-fit document.
#[derive(Debug, Clone, Serialize)]
pub struct BrakingFitDoc {
    /// Tractor name.
    pub tractor: String,
    /// Test series.
    pub tests: String,
    /// Where the data come from.
    pub source: Option<String>,
    /// Gravity used, m/s².
    pub gravity_m_s2: f64,
    /// Per surface.
    pub surfaces: Vec<FitSurfaceDoc>,
}

/// Build the braking-fit document.
pub fn fit_document(t: &Tractor, fit: &BrakingFit) -> BrakingFitDoc {
    BrakingFitDoc {
        tractor: t.name.clone(),
        tests: fit.name.clone(),
        source: fit.source.clone(),
        gravity_m_s2: fit.gravity,
        surfaces: fit
            .surfaces
            .iter()
            .map(|s| FitSurfaceDoc {
                surface: s.name.clone(),
                soil: s.soil.name.clone(),
                cone_index_kpa: s.soil.cone_index / 1e3,
                braked_axles: s.braked.name().into(),
                runs_count: s.runs.len(),
                deceleration_m_s2: s.deceleration,
                effective_friction: s.effective_friction,
                rms_residual_m: s.rms_residual,
                r_squared: s.r_squared,
                offset_fit_deceleration_m_s2: s.offset_fit_deceleration,
                offset_fit_offset_m: s.offset_fit_offset,
                offset_fit_rms_residual_m: s.offset_fit_rms,
                braked_wheel_friction: s.tyre_friction,
                runs: s
                    .runs
                    .iter()
                    .map(|r| FitRunDoc {
                        distance_m: r.distance,
                        time_s: r.time,
                        deceleration_m_s2: r.deceleration,
                        fitted_distance_m: r.fitted_distance,
                        residual_m: r.residual,
                        offset_fit_distance_m: r.offset_fit_distance,
                        initial_speed_m_s: r.initial_speed,
                        simulated_distance_m: r.simulated_distance,
                        simulated_time_s: r.simulated_time,
                        implausible: r.implausible,
                    })
                    .collect(),
            })
            .collect(),
    }
}

/// Text for people.
pub fn fit_text(d: &BrakingFitDoc) -> String {
    let mut s = format!("Braking tests: {} — fitted with {}\n", d.tests, d.tractor);
    for su in &d.surfaces {
        s += &format!(
            "\n  {} ({} runs; re-simulated on {}, {} braked)\n",
            su.surface, su.runs_count, su.soil, su.braked_axles
        );
        s += &format!(
            "    constant deceleration d = a t²/2:   a = {} m/s², effective friction a/g = {}, RMS residual {} m, R² {}\n",
            f(su.deceleration_m_s2, 3),
            f(su.effective_friction, 3),
            f(su.rms_residual_m, 3),
            f(su.r_squared, 3)
        );
        s += &format!(
            "    with an offset d = a t²/2 + c:      a = {} m/s², c = {} m, RMS residual {} m\n",
            f(su.offset_fit_deceleration_m_s2, 3),
            f(su.offset_fit_offset_m, 3),
            f(su.offset_fit_rms_residual_m, 3)
        );
        s += &format!(
            "    braked-wheel friction giving a:     {}\n",
            fo(su.braked_wheel_friction, 3)
        );
        s += "      distance m   time s   own a m/s²   fitted d m   residual m   model d m   model t s\n";
        for r in &su.runs {
            s += &format!(
                "      {:>10} {:>8} {:>12} {:>12} {:>12} {:>11} {:>11}{}\n",
                f(r.distance_m, 3),
                f(r.time_s, 2),
                f(r.deceleration_m_s2, 2),
                f(r.fitted_distance_m, 3),
                f(r.residual_m, 3),
                fo(r.simulated_distance_m, 3),
                fo(r.simulated_time_s, 3),
                if r.implausible { "  more than 1 g" } else { "" }
            );
        }
    }
    s
}

/// The runs with their fits (CSV) and the distance–time plot.
pub fn fit_artifacts(d: &BrakingFitDoc) -> Vec<Artifact> {
    let mut table = Table::new(&[
        "surface_index",
        "distance_m",
        "time_s",
        "deceleration_m_s2",
        "fitted_distance_m",
        "residual_m",
        "offset_fit_distance_m",
        "initial_speed_m_s",
        "simulated_distance_m",
        "simulated_time_s",
    ]);
    let mut plot = LinePlot::new(
        "Braking tests: distance against time".to_string(),
        "braking time (s)",
        "braking distance (m)",
    );
    for (k, su) in d.surfaces.iter().enumerate() {
        for r in &su.runs {
            table.push(vec![
                k as f64,
                r.distance_m,
                r.time_s,
                r.deceleration_m_s2,
                r.fitted_distance_m,
                r.residual_m,
                r.offset_fit_distance_m,
                r.initial_speed_m_s,
                r.simulated_distance_m.unwrap_or(f64::NAN),
                r.simulated_time_s.unwrap_or(f64::NAN),
            ]);
        }
        let t_max = su.runs.iter().fold(0.0f64, |m, r| m.max(r.time_s)) * 1.1;
        let curve: Vec<(f64, f64)> = (0..=60)
            .map(|i| {
                let t = t_max * i as f64 / 60.0;
                (t, 0.5 * su.deceleration_m_s2 * t * t)
            })
            .collect();
        plot = plot
            .with_series(
                Series::new(
                    su.surface.clone(),
                    su.runs.iter().map(|r| (r.time_s, r.distance_m)).collect(),
                )
                .markers(),
            )
            .with_series(Series::new(format!("fit a = {:.2} m/s²", su.deceleration_m_s2), curve).dashed());
    }
    vec![
        Artifact::new("handling/braking_fit.csv", table.to_csv()),
        Artifact::new("handling/braking_fit.svg", plot.to_svg()),
    ]
}
