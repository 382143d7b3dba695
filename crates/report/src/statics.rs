//! `overturn static`: both sides by both methods, the heading sweep,
//! longitudinal tipping, contact-force curves and the model-versus-measurement table.

use overturn_model::{Side, Tractor};
use overturn_stability::general::LateralResult;
use overturn_stability::statics::{SideAnalysis, StaticAnalysis};
use serde::Serialize;

use crate::text::{f, fo};
use crate::{Artifact, LinePlot, PolarPlot, Series, Table};

/// Schema tag of the document.
pub const SCHEMA: &str = "overturn.static.v1";

fn d(v: Option<f64>) -> Option<f64> {
    v.map(f64::to_degrees)
}

/// One contact group's lift angle.
#[derive(Debug, Clone, Serialize)]
pub struct GroupLiftDoc {
    /// Wheel or track label.
    pub contact: String,
    /// Slope at which it unloads, degrees.
    pub lift_deg: Option<f64>,
}

/// The general method for one side.
#[derive(Debug, Clone, Serialize)]
pub struct GeneralDoc {
    /// First upslope contact to unload.
    pub first_lift_contact: Option<String>,
    /// Slope at which it unloads, degrees.
    pub first_lift_deg: Option<f64>,
    /// Upslope rear wheel (track rear end) unloads, degrees.
    pub rear_lift_deg: Option<f64>,
    /// Upslope front wheel (track front end) unloads, degrees.
    pub front_lift_deg: Option<f64>,
    /// Pivoting axle reaches its stop, degrees.
    pub stop_contact_deg: Option<f64>,
    /// Overturn (static sidelong falling angle of this side), degrees.
    pub overturn_deg: Option<f64>,
    /// With all wheels down, the upslope rear wheel would unload at, degrees.
    pub all_down_rear_lift_deg: Option<f64>,
    /// With all wheels down, the upslope front wheel would unload at, degrees.
    pub all_down_front_lift_deg: Option<f64>,
    /// Every group.
    pub group_lifts: Vec<GroupLiftDoc>,
}

impl GeneralDoc {
    fn of(r: &LateralResult) -> GeneralDoc {
        GeneralDoc {
            first_lift_contact: r.first_lift.as_ref().map(|e| e.contact.clone()),
            first_lift_deg: r.first_lift.as_ref().map(|e| e.angle.to_degrees()),
            rear_lift_deg: d(r.rear_lift),
            front_lift_deg: d(r.front_lift),
            stop_contact_deg: d(r.stop_contact),
            overturn_deg: d(r.overturn),
            all_down_rear_lift_deg: d(r.all_down_rear_lift),
            all_down_front_lift_deg: d(r.all_down_front_lift),
            group_lifts: r
                .group_lifts
                .iter()
                .map(|(c, a)| GroupLiftDoc {
                    contact: c.clone(),
                    lift_deg: d(*a),
                })
                .collect(),
        }
    }
}

/// The classical closed forms for one side.
#[derive(Debug, Clone, Serialize)]
pub struct ClassicalDoc {
    /// θ_R, degrees.
    pub rear_lift_deg: f64,
    /// θ_F, degrees.
    pub front_lift_deg: f64,
    /// The later of the two, degrees.
    pub falling_angle_deg: f64,
    /// The slope at which the whole tractor's CoG passes over the outer edges
    /// of the downhill tyres, degrees: no tractor on rigid tyres stands beyond it.
    pub rigid_body_bound_deg: f64,
    /// Whether the classical falling angle lies beyond that bound (the closed
    /// forms let the rear body turn about the pivot without limit).
    pub beyond_rigid_body_bound: bool,
}

/// One side.
#[derive(Debug, Clone, Serialize)]
pub struct SideDoc {
    /// General method.
    pub general: GeneralDoc,
    /// Classical closed forms (pivoting front axle only).
    pub classical: Option<ClassicalDoc>,
    /// General overturn minus classical falling angle, degrees.
    pub general_minus_classical_deg: Option<f64>,
}

/// Both sides.
#[derive(Debug, Clone, Serialize)]
pub struct SidesDoc {
    /// Slope falling to the right.
    pub right: SideDoc,
    /// Slope falling to the left.
    pub left: SideDoc,
}

/// One heading of the sweep.
#[derive(Debug, Clone, Serialize)]
pub struct HeadingDoc {
    /// Heading, degrees (0: contour, ground falling to the right; 90: facing uphill).
    pub heading_deg: f64,
    /// Slope at which the tractor overturns, degrees (null: stable to the maximum slope).
    pub critical_slope_deg: Option<f64>,
    /// Slope at which the first contact unloads, degrees.
    pub first_lift_deg: Option<f64>,
}

/// Longitudinal tipping.
#[derive(Debug, Clone, Serialize)]
pub struct LongitudinalDoc {
    /// Facing uphill (tipping backward), degrees.
    pub facing_uphill_deg: Option<f64>,
    /// Facing downhill (tipping forward), degrees.
    pub facing_downhill_deg: Option<f64>,
}

/// A model-versus-measurement row.
#[derive(Debug, Clone, Serialize)]
pub struct ComparisonDoc {
    /// What is compared.
    pub quantity: String,
    /// Measured or published value.
    pub measured: f64,
    /// Standard deviation of the measurement, when published.
    pub measured_std: Option<f64>,
    /// Predicted by the general method.
    pub general: Option<f64>,
    /// Error of the general method, % of the measured value.
    pub general_error_percent: Option<f64>,
    /// Predicted by the classical formulas.
    pub classical: Option<f64>,
    /// Error of the classical formulas, %.
    pub classical_error_percent: Option<f64>,
}

/// Method and options.
#[derive(Debug, Clone, Serialize)]
pub struct MethodDoc {
    /// Whether tyre/track compliance was included.
    pub compliance: bool,
    /// The contacts under which every angle of this document was found, in
    /// words: rigid (the default; `overturn tilt` simulates compliant
    /// contacts and finds lower angles where tyres deflect) or compliant with
    /// the tractor file's stiffness (`--compliance`).
    pub contact_assumption: &'static str,
    /// Largest slope searched, degrees.
    pub max_slope_deg: f64,
    /// Gravity used for the forces (and the deflections under compliance), m/s².
    pub gravity_m_s2: f64,
    /// Heading step of the sweep, degrees.
    pub heading_step_deg: f64,
    /// Statement of the friction assumption.
    pub friction_assumption: &'static str,
}

/// The static sidelong falling angle (general method, lateral heading, both
/// sides) under another contact assumption than its document's own: the
/// compliant answer beside `overturn static`'s rigid one, the rigid answer
/// beside `overturn tilt`'s compliant one.
#[derive(Debug, Clone, Serialize)]
pub struct FallingAngleDoc {
    /// The contacts of these angles, in words.
    pub contact_assumption: String,
    /// Slope falling to the right: the overturn angle, degrees (null: stable
    /// to the largest slope searched).
    pub right_deg: Option<f64>,
    /// Slope falling to the left, degrees.
    pub left_deg: Option<f64>,
    /// The lower of the two, degrees.
    pub static_sidelong_falling_angle_deg: Option<f64>,
}

impl FallingAngleDoc {
    /// From the two sides' overturn angles, rad.
    pub fn new(contact_assumption: impl Into<String>, right: Option<f64>, left: Option<f64>) -> FallingAngleDoc {
        FallingAngleDoc {
            contact_assumption: contact_assumption.into(),
            right_deg: d(right),
            left_deg: d(left),
            static_sidelong_falling_angle_deg: d(right.into_iter().chain(left).reduce(f64::min)),
        }
    }

    /// One text line: `name: 38.12 deg (right 38.12, left 38.40), on <contacts>`.
    pub fn line(&self, name: &str) -> String {
        format!(
            "  {name}: {} deg (right {}, left {}), on {}\n",
            fo(self.static_sidelong_falling_angle_deg, 2),
            fo(self.right_deg, 2),
            fo(self.left_deg, 2),
            self.contact_assumption
        )
    }
}

/// [`StaticDoc::compliant_falling_angle`]'s contact assumption.
pub const COMPLIANT_LATERAL: &str =
    "compliant contacts (the tractor file's tyre or track stiffness), lateral heading only";

/// The `overturn static` document.
#[derive(Debug, Clone, Serialize)]
pub struct StaticDoc {
    /// Tractor name.
    pub tractor: String,
    /// Method and options.
    pub method: MethodDoc,
    /// Both sides.
    pub sides: SidesDoc,
    /// The lower of the two sides' overturn angles, degrees.
    pub static_sidelong_falling_angle_deg: Option<f64>,
    /// Without `--compliance`, where the tractor file gives the stiffness of
    /// every contact: the falling angle with that compliance at the lateral
    /// headings (`overturn tilt` simulates compliant contacts; its angle is
    /// to be compared with this one). Null otherwise.
    pub compliant_falling_angle: Option<FallingAngleDoc>,
    /// Critical slope for every heading.
    pub by_heading: Vec<HeadingDoc>,
    /// Longitudinal tipping.
    pub longitudinal: LongitudinalDoc,
    /// Model against the tractor file's `[measured]` values.
    pub measured_comparison: Vec<ComparisonDoc>,
    /// Why the classical formulas were not applied (null: they were).
    pub classical_not_applicable: Option<String>,
    /// Defaults and estimates applied.
    pub assumptions: Vec<String>,
}

fn side_doc(s: &SideAnalysis) -> SideDoc {
    let classical = s.classical.map(|c| ClassicalDoc {
        rear_lift_deg: c.rear_lift.to_degrees(),
        front_lift_deg: c.front_lift.to_degrees(),
        falling_angle_deg: c.falling_angle.to_degrees(),
        rigid_body_bound_deg: c.rigid_body_bound.to_degrees(),
        beyond_rigid_body_bound: c.falling_angle > c.rigid_body_bound,
    });
    SideDoc {
        general: GeneralDoc::of(&s.general),
        general_minus_classical_deg: match (s.general.overturn, &classical) {
            (Some(o), Some(c)) => Some(o.to_degrees() - c.falling_angle_deg),
            _ => None,
        },
        classical,
    }
}

fn pct(pred: Option<f64>, meas: f64) -> Option<f64> {
    pred.map(|p| 100.0 * (p - meas) / meas)
}

fn comparisons(t: &Tractor, a: &StaticAnalysis) -> Vec<ComparisonDoc> {
    let m = &t.measured;
    // The side the measurement was made on, or else the lower (governing) side.
    let side = m.falling_side.unwrap_or_else(|| {
        let r = a.side(Side::Right).general.overturn.unwrap_or(f64::INFINITY);
        let l = a.side(Side::Left).general.overturn.unwrap_or(f64::INFINITY);
        if r <= l {
            Side::Right
        } else {
            Side::Left
        }
    });
    let s = a.side(side);
    let mut out = Vec::new();
    let mut row = |q: &str, meas: Option<f64>, std: Option<f64>, gen: Option<f64>, cla: Option<f64>| {
        if let Some(meas) = meas.map(f64::to_degrees) {
            let (gen, cla) = (d(gen), d(cla));
            out.push(ComparisonDoc {
                quantity: q.into(),
                measured: meas,
                measured_std: d(std),
                general: gen,
                general_error_percent: pct(gen, meas),
                classical: cla,
                classical_error_percent: pct(cla, meas),
            });
        }
    };
    let c = s.classical;
    row(
        &format!("static sidelong falling angle ({}), deg", side.name()),
        m.falling_angle,
        m.falling_angle_std,
        s.general.overturn,
        c.map(|c| c.falling_angle),
    );
    row(
        "upslope rear wheel lift, deg",
        m.rear_lift_angle,
        None,
        s.general.rear_lift,
        c.map(|c| c.rear_lift),
    );
    row(
        "upslope front wheel lift, deg",
        m.front_lift_angle,
        None,
        s.general.front_lift,
        c.map(|c| c.front_lift),
    );
    row(
        "falling angle of the source's own simulation, deg",
        m.reference_simulation_falling_angle,
        None,
        s.general.overturn,
        c.map(|c| c.falling_angle),
    );
    let axle_share = match (m.front_axle_load, m.rear_axle_load) {
        (Some(f), Some(r)) => Some(f / (f + r)),
        _ => None,
    };
    if let Some(ff) = m.front_axle_load_fraction.or(axle_share) {
        let pred = t.front_axle_load_fraction();
        out.push(ComparisonDoc {
            quantity: "front axle load share, %".into(),
            measured: 100.0 * ff,
            measured_std: None,
            general: Some(100.0 * pred),
            general_error_percent: Some(100.0 * (pred - ff) / ff),
            classical: None,
            classical_error_percent: None,
        });
    }
    out
}

/// [`MethodDoc::contact_assumption`] without compliance.
const RIGID: &str = "rigid contacts (tyres and tracks do not deflect)";

/// [`MethodDoc::contact_assumption`] with compliance.
const COMPLIANT: &str = "compliant contacts (the tractor file's tyre or track stiffness)";

/// The tractor's assumptions and those of this analysis.
fn assumptions(t: &Tractor, a: &StaticAnalysis) -> Vec<String> {
    let mut v = t.assumptions.clone();
    if let Some(w) = t.wheels() {
        // Four wheels under a rigid body share the load by their stiffness.
        if t.front_axle.is_none_or(|p| p.limit == 0.0) {
            v.push(match (w.front_tyre.vertical_stiffness, w.rear_tyre.vertical_stiffness) {
                (Some(f), Some(r)) => format!(
                    "the four wheels of the rigid chassis share the load as elastic supports of the tyres' vertical stiffness (front {} N/m, rear {} N/m)",
                    overturn_model::tractor::fmt_num(f),
                    overturn_model::tractor::fmt_num(r)
                ),
                _ => "the four wheels of the rigid chassis share the load as equal elastic supports (the tyres' vertical stiffness is not given for both axles; the first lift depends on it)".into(),
            });
        }
    }
    if a.options.general.compliance {
        match (t.wheels(), t.tracks()) {
            (Some(w), _) => {
                for (key, tyre) in [("front_tyre", &w.front_tyre), ("rear_tyre", &w.rear_tyre)] {
                    if tyre.lateral_stiffness.is_none() {
                        v.push(format!(
                            "wheels.{key}.lateral_stiffness_n_per_m not given: vertical compliance only for these tyres"
                        ));
                    }
                }
            }
            (None, Some(_)) => {
                v.push("tracks: vertical compliance only (a track's lateral compliance is not modelled)".into())
            }
            _ => {}
        }
    }
    v
}

/// Build the document.
pub fn document(t: &Tractor, a: &StaticAnalysis) -> StaticDoc {
    StaticDoc {
        tractor: t.name.clone(),
        method: MethodDoc {
            compliance: a.options.general.compliance,
            contact_assumption: if a.options.general.compliance {
                COMPLIANT
            } else {
                RIGID
            },
            max_slope_deg: a.options.general.max_slope.to_degrees(),
            gravity_m_s2: a.options.general.gravity,
            heading_step_deg: a.options.heading_step.to_degrees(),
            friction_assumption: "no sliding; tangential contact forces parallel to the downhill gravity component and proportional to each contact's normal force",
        },
        sides: SidesDoc {
            right: side_doc(a.side(Side::Right)),
            left: side_doc(a.side(Side::Left)),
        },
        static_sidelong_falling_angle_deg: d(a.falling_angle()),
        compliant_falling_angle: None,
        by_heading: a
            .by_heading
            .iter()
            .map(|h| HeadingDoc {
                heading_deg: h.heading.to_degrees(),
                critical_slope_deg: d(h.critical_slope),
                first_lift_deg: d(h.first_lift),
            })
            .collect(),
        longitudinal: LongitudinalDoc {
            facing_uphill_deg: d(a.longitudinal.facing_uphill),
            facing_downhill_deg: d(a.longitudinal.facing_downhill),
        },
        measured_comparison: comparisons(t, a),
        classical_not_applicable: overturn_stability::classical::not_applicable(t).map(str::to_string),
        assumptions: assumptions(t, a),
    }
}

/// The warnings of the document: a classical falling angle beyond the
/// rigid-body bound, per side (the text and the report give them).
pub fn warnings(doc: &StaticDoc) -> Vec<String> {
    let mut out = classical_warnings(doc);
    out.extend(compliant_warnings(doc));
    out
}

/// The classical falling angles beyond the rigid-body bound.
fn classical_warnings(doc: &StaticDoc) -> Vec<String> {
    let sides = [("right", &doc.sides.right), ("left", &doc.sides.left)];
    sides
        .into_iter()
        .filter_map(|(name, side)| side.classical.as_ref().map(|c| (name, c)))
        .filter(|(_, c)| c.beyond_rigid_body_bound)
        .map(|(name, c)| {
            format!(
                "the classical falling angle to the {name} ({} deg) lies beyond the rigid-body bound {} deg \
                 (the CoG over the outer tyre edges): the closed forms let the rear body turn about the pivot without limit; \
                 use the general method's overturn",
                f(c.falling_angle_deg, 2),
                f(c.rigid_body_bound_deg, 2)
            )
        })
        .collect()
}

/// A compliant overturn at 0: the tractor's own weight on its contacts tips it over.
fn compliant_warnings(doc: &StaticDoc) -> Vec<String> {
    let compliant: [(&str, Option<f64>); 2] = match (&doc.compliant_falling_angle, doc.method.compliance) {
        (_, true) => [
            ("right", doc.sides.right.general.overturn_deg),
            ("left", doc.sides.left.general.overturn_deg),
        ],
        (Some(c), false) => [("right", c.right_deg), ("left", c.left_deg)],
        (None, false) => [("right", None), ("left", None)],
    };
    compliant
        .iter()
        .filter(|(_, a)| *a == Some(0.0))
        .map(|(name, _)| {
            format!(
                "on its compliant contacts the tractor does not stand on level ground: its tyres (or tracks) deflect \
                 under its own weight until it tips over to the {name} (falling angle 0 deg); check the CoG's lateral \
                 position and the contact stiffness"
            )
        })
        .collect()
}

/// Text for people.
pub fn text(doc: &StaticDoc) -> String {
    let mut s = format!("Static stability of {}\n", doc.tractor);
    s += &format!(
        "  method: general quasi-static rigid-body{}; classical closed forms where the front axle pivots\n",
        if doc.method.compliance {
            " with tyre/track compliance"
        } else {
            ""
        }
    );
    s += "\n  slope falling to the      right        left      (degrees)\n";
    let (r, l) = (&doc.sides.right, &doc.sides.left);
    let line = |name: &str, a: Option<f64>, b: Option<f64>| format!("  {name:<24}{:>8} {:>11}\n", fo(a, 2), fo(b, 2));
    s += &line("first lift", r.general.first_lift_deg, l.general.first_lift_deg);
    s += &format!(
        "  {:<24}{:>8} {:>11}\n",
        "  (contact)",
        r.general.first_lift_contact.as_deref().unwrap_or("—"),
        l.general.first_lift_contact.as_deref().unwrap_or("—")
    );
    s += &line("rear lift (upslope)", r.general.rear_lift_deg, l.general.rear_lift_deg);
    s += &line(
        "front lift (upslope)",
        r.general.front_lift_deg,
        l.general.front_lift_deg,
    );
    s += &line(
        "axle stop contact",
        r.general.stop_contact_deg,
        l.general.stop_contact_deg,
    );
    // A side that neither lifts nor overturns within the slopes searched.
    let beyond = format!(">{}", f(doc.method.max_slope_deg, 2));
    let reached = |a: Option<f64>| a.map_or(beyond.clone(), |v| f(v, 2));
    if r.general.first_lift_deg.is_none() || l.general.first_lift_deg.is_none() {
        s += &format!(
            "  {:<24}{:>8} {:>11}\n",
            "  no lift up to",
            reached(r.general.first_lift_deg),
            reached(l.general.first_lift_deg)
        );
    }
    s += &format!(
        "  {:<24}{:>8} {:>11}\n",
        "overturn",
        reached(r.general.overturn_deg),
        reached(l.general.overturn_deg)
    );
    if let (Some(rc), Some(lc)) = (&r.classical, &l.classical) {
        s += "  classical (Yang et al. 2024, eq 3; Jang et al. 2022, eq 6; closed forms, not limited to the slopes searched):\n";
        s += &line("  rear lift θ_R", Some(rc.rear_lift_deg), Some(lc.rear_lift_deg));
        s += &line("  front lift θ_F", Some(rc.front_lift_deg), Some(lc.front_lift_deg));
        s += &line(
            "  falling angle",
            Some(rc.falling_angle_deg),
            Some(lc.falling_angle_deg),
        );
        s += &line(
            "general − classical",
            r.general_minus_classical_deg,
            l.general_minus_classical_deg,
        );
        for w in classical_warnings(doc) {
            s += &format!("  warning: {w}\n");
        }
    }
    if let Some(why) = &doc.classical_not_applicable {
        s += &format!("  classical formulas not applied: {why}\n");
    }
    s += &match doc.static_sidelong_falling_angle_deg {
        Some(a) => format!(
            "\n  static sidelong falling angle: {} deg, on {}\n",
            f(a, 2),
            doc.method.contact_assumption
        ),
        None => format!(
            "\n  static sidelong falling angle: stable up to {} deg on both sides (the largest slope searched)\n",
            f(doc.method.max_slope_deg, 2)
        ),
    };
    if let Some(c) = &doc.compliant_falling_angle {
        s += &c.line("the same with tyre compliance");
    }
    for w in compliant_warnings(doc) {
        s += &format!("  warning: {w}\n");
    }
    s += &format!(
        "  longitudinal: facing uphill {} deg, facing downhill {} deg\n",
        fo(doc.longitudinal.facing_uphill_deg, 2),
        fo(doc.longitudinal.facing_downhill_deg, 2)
    );
    if let Some(min) = doc
        .by_heading
        .iter()
        .filter(|h| h.critical_slope_deg.is_some())
        .min_by(|a, b| {
            a.critical_slope_deg
                .unwrap_or(90.0)
                .total_cmp(&b.critical_slope_deg.unwrap_or(90.0))
        })
    {
        s += &format!(
            "  least stable heading: {} deg, critical slope {} deg ({} headings swept)\n",
            f(min.heading_deg, 1),
            fo(min.critical_slope_deg, 2),
            doc.by_heading.len()
        );
    }
    if !doc.measured_comparison.is_empty() {
        s += "\n  against [measured]                                          measured   general  error %   classical  error %\n";
        for c in &doc.measured_comparison {
            let meas = match c.measured_std {
                Some(sd) => format!("{} ± {}", f(c.measured, 2), f(sd, 2)),
                None => f(c.measured, 2),
            };
            s += &format!(
                "  {:<52}{:>14} {:>9} {:>8} {:>11} {:>8}\n",
                truncate(&c.quantity, 52),
                meas,
                fo(c.general, 2),
                fo(c.general_error_percent, 2),
                fo(c.classical, 2),
                fo(c.classical_error_percent, 2)
            );
        }
    }
    for a in &doc.assumptions {
        s += &format!("  assumption: {a}\n");
    }
    s
}

fn truncate(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        s.chars().take(n - 1).collect::<String>() + "…"
    }
}

/// CSV and SVG files for `--out`.
pub fn artifacts(t: &Tractor, a: &StaticAnalysis) -> Vec<Artifact> {
    let mut out = Vec::new();
    for side in Side::BOTH {
        let s = a.side(side);
        let c = &s.curves;
        let mut cols = vec!["slope_deg".to_string()];
        cols.extend(c.labels.iter().map(|l| format!("{}_normal_n", l.replace('-', "_"))));
        if c.classical.is_some() {
            cols.push("classical_upslope_rear_n".into());
            cols.push("classical_upslope_front_n".into());
        }
        let mut table = Table::with_columns(cols);
        for (k, th) in c.slope.iter().enumerate() {
            let mut row = vec![th.to_degrees()];
            row.extend(c.normal.iter().map(|g| g[k]));
            if let Some((r, fr)) = &c.classical {
                row.push(r[k]);
                row.push(fr[k]);
            }
            table.push(row);
        }
        let name = side.name();
        out.push(Artifact::new(
            format!("static/contact_forces_{name}.csv"),
            table.to_csv(),
        ));
        let mut plot = LinePlot::new(
            format!("{}: contact forces, slope falling to the {name}", t.name),
            "slope (deg)",
            "normal force (N)",
        );
        for (g, label) in c.labels.iter().enumerate() {
            plot = plot.with_series(Series::new(
                label.clone(),
                c.slope
                    .iter()
                    .map(|x| x.to_degrees())
                    .zip(c.normal[g].iter().copied())
                    .collect(),
            ));
        }
        if let Some((r, fr)) = &c.classical {
            let xs: Vec<f64> = c.slope.iter().map(|x| x.to_degrees()).collect();
            plot = plot
                .with_series(
                    Series::new(
                        "classical upslope rear",
                        xs.iter().copied().zip(r.iter().copied()).collect(),
                    )
                    .dashed(),
                )
                .with_series(
                    Series::new(
                        "classical upslope front",
                        xs.iter().copied().zip(fr.iter().copied()).collect(),
                    )
                    .dashed(),
                );
        }
        if let Some(l) = &s.general.first_lift {
            plot = plot.with_marker(l.angle.to_degrees(), format!("{} lifts", l.contact));
        }
        if let Some(o) = s.general.overturn {
            plot = plot.with_marker(o.to_degrees(), "overturn");
        }
        out.push(Artifact::new(
            format!("static/contact_forces_{name}.svg"),
            plot.to_svg(),
        ));
    }
    let mut table = Table::new(&["heading_deg", "critical_slope_deg", "first_lift_deg"]);
    for h in &a.by_heading {
        table.push(vec![
            h.heading.to_degrees(),
            h.critical_slope.map_or(f64::NAN, f64::to_degrees),
            h.first_lift.map_or(f64::NAN, f64::to_degrees),
        ]);
    }
    out.push(Artifact::new("static/critical_slope_by_heading.csv", table.to_csv()));
    let mut polar = PolarPlot::new(format!("{}: critical slope by heading", t.name), "critical slope (deg)")
        .with_series(Series::new(
            "overturn",
            a.by_heading
                .iter()
                .map(|h| {
                    (
                        h.heading.to_degrees(),
                        h.critical_slope.map_or(f64::NAN, f64::to_degrees),
                    )
                })
                .collect(),
        ))
        .with_series(Series::new(
            "first lift",
            a.by_heading
                .iter()
                .map(|h| (h.heading.to_degrees(), h.first_lift.map_or(f64::NAN, f64::to_degrees)))
                .collect(),
        ));
    polar.angle_labels = vec![
        (0.0, "contour, falls right".into()),
        (90.0, "uphill".into()),
        (180.0, "contour, falls left".into()),
        (270.0, "downhill".into()),
    ];
    out.push(Artifact::new("static/critical_slope_polar.svg", polar.to_svg()));
    out
}
