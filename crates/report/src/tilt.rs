//! `overturn tilt`: the dynamic tilt-table test — document, text, curves and
//! pictures of the tractor on the table.

use std::f64::consts::FRAC_PI_2;

use nalgebra::{Matrix3, Vector3};
use overturn_model::tractor::fmt_num;
use overturn_model::{Body, End, RunningGear, Side, Tractor, STANDARD_GRAVITY};
use overturn_rigid3d::contact::{PointProperties, ResolvedContacts, Sourced, StopProperties};
use overturn_rigid3d::tilt::{SideResult, TiltResult, TiltSnapshot};
use overturn_rigid3d::{TiltMode, ValueSource};
use serde::Serialize;

use crate::statics::FallingAngleDoc;
use crate::svg::{LinePlot, Series, Svg};
use crate::text::{f, fo};
use crate::{Artifact, Table};

/// Schema tag of the document.
pub const SCHEMA: &str = "overturn.tilt.v1";

/// A contact value with its unit in the key and its source.
#[derive(Debug, Clone, Serialize)]
pub struct ValueDoc {
    /// The value.
    pub value: f64,
    /// `tractor-file`, `preset` or `option`.
    pub source: &'static str,
}

impl From<Sourced> for ValueDoc {
    fn from(s: Sourced) -> Self {
        ValueDoc {
            value: s.value,
            source: match s.source {
                ValueSource::TractorFile => "tractor-file",
                ValueSource::Preset => "preset",
                ValueSource::Option => "option",
            },
        }
    }
}

/// A table angle held in radians, in degrees: the shortest decimal number of
/// degrees that converts back to exactly that angle. The table steps on a grid
/// of decimal degrees (0.01°), and a grid angle reads as its grid value
/// (46.79, not the 46.790000000000006 of a bare `to_degrees`).
fn deg(v: Option<f64>) -> Option<f64> {
    v.map(|rad| {
        let d0 = rad.to_degrees();
        if !d0.is_finite() || d0 == 0.0 {
            return d0;
        }
        // The neighbours of d0 within two units in the last place.
        let bits = d0.to_bits();
        (bits.saturating_sub(2)..=bits.saturating_add(2))
            .map(f64::from_bits)
            .filter(|d| d.to_radians() == rad)
            .min_by_key(|d| (d.to_string().len(), (d - d0).abs().to_bits()))
            .unwrap_or(d0)
    })
}

/// Properties of one contact point.
#[derive(Debug, Clone, Serialize)]
pub struct PointDoc {
    /// Normal stiffness, N/m.
    pub normal_stiffness_n_per_m: ValueDoc,
    /// Normal damping, N·s/m.
    pub normal_damping_n_s_per_m: ValueDoc,
    /// Tangential (stiction spring) stiffness, N/m.
    pub tangential_stiffness_n_per_m: ValueDoc,
    /// Tangential damping while sticking, N·s/m.
    pub tangential_damping_n_s_per_m: ValueDoc,
    /// Friction coefficient.
    pub friction: ValueDoc,
    /// Relaxation length, m.
    pub relaxation_length_m: ValueDoc,
}

impl From<&PointProperties> for PointDoc {
    fn from(p: &PointProperties) -> Self {
        PointDoc {
            normal_stiffness_n_per_m: p.normal_stiffness.into(),
            normal_damping_n_s_per_m: p.normal_damping.into(),
            tangential_stiffness_n_per_m: p.tangential_stiffness.into(),
            tangential_damping_n_s_per_m: p.tangential_damping.into(),
            friction: p.friction.into(),
            relaxation_length_m: p.relaxation_length.into(),
        }
    }
}

/// Axle stop.
#[derive(Debug, Clone, Serialize)]
pub struct StopDoc {
    /// Torsional stiffness, N·m/rad.
    pub stiffness_n_m_per_rad: f64,
    /// Torsional damping, N·m·s/rad.
    pub damping_n_m_s_per_rad: f64,
}

impl From<&StopProperties> for StopDoc {
    fn from(s: &StopProperties) -> Self {
        StopDoc {
            stiffness_n_m_per_rad: s.stiffness,
            damping_n_m_s_per_rad: s.damping,
        }
    }
}

/// The contact model a run used.
#[derive(Debug, Clone, Serialize)]
pub struct ContactModelDoc {
    /// `no-sideslip` or `realistic`.
    pub preset: String,
    /// Whether the tractor file's values were used where given.
    pub file_values: bool,
    /// Front tyre contact (wheeled).
    pub front_tyre: Option<PointDoc>,
    /// Rear tyre contact (wheeled).
    pub rear_tyre: Option<PointDoc>,
    /// One track contact point (tracked).
    pub track_point: Option<PointDoc>,
    /// Track contact points per row (two rows per track).
    pub track_points_per_row: Option<usize>,
    /// Track normal stiffness per unit length, N/m².
    pub track_stiffness_n_per_m2: Option<ValueDoc>,
    /// Axle stop (pivoting front axle).
    pub stop: Option<StopDoc>,
    /// How the preset values were derived.
    pub notes: Vec<String>,
}

impl ContactModelDoc {
    /// The document of resolved contacts.
    pub fn of(c: &ResolvedContacts) -> Self {
        ContactModelDoc {
            preset: c.model.preset.name().into(),
            file_values: c.model.use_file_values,
            front_tyre: c.front_tyre.as_ref().map(PointDoc::from),
            rear_tyre: c.rear_tyre.as_ref().map(PointDoc::from),
            track_point: c.track_point.as_ref().map(PointDoc::from),
            track_points_per_row: c.track_point.map(|_| c.track_points_per_row),
            track_stiffness_n_per_m2: c.track_stiffness_per_length.map(ValueDoc::from),
            stop: c.stop.as_ref().map(StopDoc::from),
            notes: c.notes.clone(),
        }
    }
}

/// Energy audit.
#[derive(Debug, Clone, Serialize)]
pub struct EnergyDoc {
    /// Kinetic energy change, J.
    pub kinetic_change_j: f64,
    /// Potential energy change, J.
    pub potential_change_j: f64,
    /// Work of the contact forces, J.
    pub contact_work_j: f64,
    /// Dissipated by dampers and friction, J.
    pub dissipated_j: f64,
    /// Put in by the table (or the drives), J.
    pub input_work_j: f64,
    /// `Δ(KE + PE) − W_contact` at the end, J.
    pub residual_j: f64,
    /// Largest |residual| over the run divided by the energy scale.
    pub error_fraction: f64,
    /// The energy scale (largest energy flow of the run), J.
    pub scale_j: f64,
}

impl EnergyDoc {
    /// From an audit.
    pub fn of(e: &overturn_rigid3d::EnergyAudit) -> Self {
        EnergyDoc {
            kinetic_change_j: e.kinetic_j - e.kinetic_start_j,
            potential_change_j: e.potential_j - e.potential_start_j,
            contact_work_j: e.contact_work_j,
            dissipated_j: e.damping_dissipated_j + e.friction_dissipated_j,
            input_work_j: e.input_work_j,
            residual_j: e.residual_j,
            error_fraction: e.error_fraction(),
            scale_j: e.scale_j(),
        }
    }
}

/// A lift-off.
#[derive(Debug, Clone, Serialize)]
pub struct LiftDoc {
    /// Contact or group.
    pub label: String,
    /// Table angle, degrees (null: did not lift).
    pub lift_off_deg: Option<f64>,
}

/// One side.
#[derive(Debug, Clone, Serialize)]
pub struct TiltSideDoc {
    /// The first upslope contact group to lift, degrees.
    pub lift_off_deg: Option<f64>,
    /// Its label.
    pub lift_off_contact: Option<String>,
    /// Upslope rear wheel (track rear end) lifts, degrees.
    pub rear_lift_deg: Option<f64>,
    /// Upslope front wheel (track front end) lifts, degrees.
    pub front_lift_deg: Option<f64>,
    /// The pivoting axle reaches its stop, degrees.
    pub stop_contact_deg: Option<f64>,
    /// The tractor overturns, degrees (null: standing at the maximum angle).
    pub overturn_deg: Option<f64>,
    /// The tractor tipped over to the upslope side instead, degrees (0: on
    /// the level table, where it does not stand on its contacts);
    /// `overturn_deg` is then null.
    pub fell_upslope_deg: Option<f64>,
    /// The tractor's support (its loaded contacts, weighted by their loads)
    /// slid 5 % of the track width down the table, or every loaded contact
    /// settled at its friction limit, degrees.
    pub sliding_deg: Option<f64>,
    /// Every upslope group.
    pub groups: Vec<LiftDoc>,
    /// Every upslope contact point.
    pub contacts: Vec<LiftDoc>,
    /// Energy audit.
    pub energy: EnergyDoc,
    /// Largest energy error fraction.
    pub energy_error_fraction: f64,
    /// Recorded table states.
    pub samples: usize,
    /// Increments that hit the settling time limit.
    pub unsettled_increments: usize,
    /// The test stopped here, degrees, after 20 increments in a row did not
    /// settle; `null` when it did not.
    pub stopped_unsettled_deg: Option<f64>,
    /// Time steps.
    pub steps: u64,
    /// Simulated time, s.
    pub simulated_s: f64,
}

/// Both sides.
#[derive(Debug, Clone, Serialize)]
pub struct TiltSidesDoc {
    /// Slope falling to the right.
    pub right: Option<TiltSideDoc>,
    /// Slope falling to the left.
    pub left: Option<TiltSideDoc>,
}

/// A measured or published value against the test.
#[derive(Debug, Clone, Serialize)]
pub struct TiltComparisonDoc {
    /// What is compared.
    pub quantity: String,
    /// Measured (or published) value.
    pub measured: f64,
    /// This test's value.
    pub simulated: Option<f64>,
    /// Error, % of the measured value.
    pub error_percent: Option<f64>,
}

/// The `overturn tilt` document.
#[derive(Debug, Clone, Serialize)]
pub struct TiltDoc {
    /// Tractor name.
    pub tractor: String,
    /// `increments` or `ramp`.
    pub mode: &'static str,
    /// Table increment (or sampling interval of a ramp), degrees.
    pub increment_deg: f64,
    /// Ramp rate, degrees per second (ramp mode).
    pub ramp_deg_per_s: Option<f64>,
    /// Time step, s.
    pub step_s: f64,
    /// Stiffest contact mode, rad/s.
    pub omega_max_rad_s: f64,
    /// The contact and stop dampers acted implicitly (trapezoidal rule), the
    /// step being beyond the explicit damping limit.
    pub implicit_damping: bool,
    /// The longest step of a fall, in regular steps (`null`: regular steps
    /// throughout: asked for, on a ramp, and where the front axle pivots).
    pub long_step_factor: Option<f64>,
    /// Largest energy error fraction of the sides.
    pub energy_error_fraction: f64,
    /// Per side.
    pub sides: TiltSidesDoc,
    /// The lower overturn angle of the two sides, degrees.
    pub static_sidelong_falling_angle_deg: Option<f64>,
    /// Whether the angles are static: always by increments; on a ramp only
    /// while the table's rotation ω²r (r from the hinge to the CoG) stays
    /// within the settling tolerance of g. A faster ramp's angles include the
    /// table's motion (the assumptions say by how much).
    pub quasi_static: bool,
    /// The contacts under which every angle of this document was found, in
    /// words (`overturn static` finds its angles on rigid contacts, lower
    /// where tyres deflect): compliant, with the stiffness from the tractor
    /// file or the preset.
    pub contact_assumption: String,
    /// The static sidelong falling angle of `overturn static` (the general
    /// method on rigid contacts, both sides), beside this document's angles
    /// on compliant contacts.
    pub static_rigid_falling_angle: Option<FallingAngleDoc>,
    /// The contact properties used.
    pub contact_model: ContactModelDoc,
    /// Where the inertia came from.
    pub inertia_source: String,
    /// `true` when the inertia is an estimate.
    pub inertia_estimated: bool,
    /// Against `[measured]`.
    pub measured_comparison: Vec<TiltComparisonDoc>,
    /// Modelling assumptions.
    pub assumptions: Vec<String>,
}

fn side_doc(s: &SideResult) -> TiltSideDoc {
    let lift = |v: &[overturn_rigid3d::tilt::LiftOff]| {
        v.iter()
            .map(|l| LiftDoc {
                label: l.label.clone(),
                lift_off_deg: deg(l.angle),
            })
            .collect()
    };
    TiltSideDoc {
        lift_off_deg: deg(s.lift_off),
        lift_off_contact: s.lift_off_group.clone(),
        rear_lift_deg: deg(s.rear_lift),
        front_lift_deg: deg(s.front_lift),
        stop_contact_deg: deg(s.stop_contact),
        overturn_deg: deg(s.overturn),
        fell_upslope_deg: deg(s.fell_upslope),
        sliding_deg: deg(s.sliding),
        groups: lift(&s.groups),
        contacts: lift(&s.contacts),
        energy: EnergyDoc::of(&s.energy),
        energy_error_fraction: s.energy_error_fraction,
        samples: s.samples.len(),
        unsettled_increments: s.unsettled_increments,
        stopped_unsettled_deg: deg(s.stopped_unsettled),
        steps: s.steps,
        simulated_s: s.simulated_s,
    }
}

fn comparison(quantity: &str, measured: Option<f64>, simulated: Option<f64>) -> Option<TiltComparisonDoc> {
    measured.map(|m| TiltComparisonDoc {
        quantity: quantity.into(),
        measured: m,
        simulated,
        error_percent: simulated.map(|s| 100.0 * (s - m) / m),
    })
}

/// Build the document.
pub fn document(t: &Tractor, r: &TiltResult) -> TiltDoc {
    let find = |side: Side| r.sides.iter().find(|s| s.side == side);
    let falling = deg(r.sides.iter().filter_map(|s| s.overturn).reduce(f64::min));
    // Compare on the side of the measurement, or else the lower side.
    let m = &t.measured;
    let governing = m.falling_side.and_then(find).or_else(|| {
        r.sides.iter().min_by(|a, b| {
            a.overturn
                .unwrap_or(FRAC_PI_2)
                .total_cmp(&b.overturn.unwrap_or(FRAC_PI_2))
        })
    });
    let mut cmp = Vec::new();
    if let Some(g) = governing {
        cmp.extend(comparison(
            "static sidelong falling angle (overturn), deg",
            m.falling_angle.map(f64::to_degrees),
            deg(g.overturn),
        ));
        cmp.extend(comparison(
            "static sidelong falling angle (upslope contacts lift), deg",
            m.falling_angle.map(f64::to_degrees),
            deg(g.groups.iter().filter_map(|l| l.angle).reduce(f64::max)),
        ));
        cmp.extend(comparison(
            "upslope rear lift, deg",
            m.rear_lift_angle.map(f64::to_degrees),
            deg(g.rear_lift),
        ));
        cmp.extend(comparison(
            "upslope front lift, deg",
            m.front_lift_angle.map(f64::to_degrees),
            deg(g.front_lift),
        ));
        cmp.extend(comparison(
            "source's own simulation: falling angle, deg",
            m.reference_simulation_falling_angle.map(f64::to_degrees),
            deg(g.overturn),
        ));
    }
    let mut assumptions = t.assumptions.clone();
    assumptions.extend(r.assumptions.iter().cloned());
    let quasi_static = match r.options.mode {
        TiltMode::Increments => true,
        TiltMode::Ramp => {
            // The CoG's distance from the hinge at the downhill edge of the support.
            let reach = (0.5 * t.envelope.width).hypot(t.cog.z);
            let share = r.options.ramp_rate.powi(2) * reach / STANDARD_GRAVITY;
            let quasi_static = share <= r.options.settle_tolerance;
            if !quasi_static {
                assumptions.push(format!(
                    "the ramp of {} deg/s is not quasi-static: the table's rotation gives ω²r = {:.1e} g at the CoG ({:.2} m from the hinge), above the settling tolerance {:.0e}; the angles include the table's motion (about {:.2} deg)",
                    fmt_num(r.options.ramp_rate.to_degrees()),
                    share,
                    reach,
                    r.options.settle_tolerance,
                    180.0 * share
                ));
            }
            quasi_static
        }
    };
    assumptions.push(
        "parking brake on the rear wheels (or the tracks); the front wheels roll freely; each increment turns the table and the tractor with it rigidly about the hinge, then the tractor settles".into(),
    );
    TiltDoc {
        tractor: t.name.clone(),
        mode: match r.options.mode {
            TiltMode::Increments => "increments",
            TiltMode::Ramp => "ramp",
        },
        increment_deg: r.options.increment.to_degrees(),
        ramp_deg_per_s: (r.options.mode == TiltMode::Ramp).then_some(r.options.ramp_rate.to_degrees()),
        step_s: r.step_s,
        omega_max_rad_s: r.omega_max_rad_s,
        implicit_damping: r.implicit_damping,
        long_step_factor: r.long_step_factor,
        energy_error_fraction: r.energy_error_fraction,
        sides: TiltSidesDoc {
            right: find(Side::Right).map(side_doc),
            left: find(Side::Left).map(side_doc),
        },
        static_sidelong_falling_angle_deg: falling,
        quasi_static,
        contact_assumption: contact_assumption(&ContactModelDoc::of(&r.contacts)),
        static_rigid_falling_angle: None,
        contact_model: ContactModelDoc::of(&r.contacts),
        inertia_source: t.inertia_source.describe().into(),
        inertia_estimated: t.inertia_source.is_estimate(),
        measured_comparison: cmp,
        assumptions,
    }
}

/// The contacts of a test in words: where each normal stiffness came from.
fn contact_assumption(c: &ContactModelDoc) -> String {
    let points = [&c.front_tyre, &c.rear_tyre, &c.track_point];
    let sources: Vec<&str> = points
        .iter()
        .filter_map(|p| p.as_ref().map(|p| p.normal_stiffness_n_per_m.source))
        .chain(c.track_stiffness_n_per_m2.as_ref().map(|v| v.source))
        .collect();
    let from_file = sources.iter().filter(|s| **s == "tractor-file").count();
    let stiffness = if from_file == 0 {
        format!("the {} preset's stiffness", c.preset)
    } else if from_file == sources.len() {
        "the tractor file's stiffness".to_string()
    } else {
        format!(
            "the tractor file's stiffness where given, the {} preset's for the rest",
            c.preset
        )
    };
    format!("compliant contacts ({stiffness})")
}

/// The warning that the results are unreliable (an energy audit closing
/// above 1 %), as the text and a study's row give it.
pub fn unreliable(d: &TiltDoc) -> Option<String> {
    (d.energy_error_fraction > 0.01).then(|| {
        format!(
            "the energy audit closes to {:.2} % only (above 1 %): the step is too large for these contacts; results are unreliable",
            100.0 * d.energy_error_fraction
        )
    })
}

/// Every warning of the document, as the text gives them: a side that
/// stopped unsettled, then [`unreliable`].
pub fn warnings(d: &TiltDoc) -> Vec<String> {
    let mut out: Vec<String> = [("right", &d.sides.right), ("left", &d.sides.left)]
        .into_iter()
        .filter_map(|(name, side)| side.as_ref().and_then(|x| x.stopped_unsettled_deg).map(|a| (name, a)))
        .map(|(name, a)| {
            format!(
                "slope falling to the {name}: the test stopped at {} deg, where 20 increments in a row did not settle (a motion the contacts do not damp); the angles above it are not found",
                fo(Some(a), 2)
            )
        })
        .collect();
    out.extend(unreliable(d));
    for (name, side) in [("right", &d.sides.right), ("left", &d.sides.left)] {
        if side.as_ref().and_then(|x| x.overturn_deg) == Some(0.0) {
            out.push(format!(
                "slope falling to the {name}: the tractor does not stand on its contacts on the level table: it tipped \
                 over to this side before the table turned (check the CoG's lateral position and the contact stiffness)"
            ));
        }
        if let Some(a) = side.as_ref().and_then(|x| x.fell_upslope_deg) {
            out.push(if a == 0.0 {
                format!(
                    "slope falling to the {name}: the tractor does not stand on its contacts on the level table: it tipped \
                     over to the other side before the table turned (check the CoG's lateral position and the contact \
                     stiffness)"
                )
            } else {
                format!(
                    "slope falling to the {name}: the tractor tipped over to the upslope side at {} deg, not down the slope",
                    fo(Some(a), 3)
                )
            });
        }
    }
    out
}

/// Text for people.
pub fn text(d: &TiltDoc) -> String {
    let mut s = format!("Tilt-table test of {}\n", d.tractor);
    s += &match d.mode {
        "increments" => format!("  table turned by {} deg increments with settling", d.increment_deg),
        _ => format!("  table turned at {} deg/s", d.ramp_deg_per_s.unwrap_or(0.0)),
    };
    s += &format!(
        "; time step {:.3e} s{}{}; contacts: {} preset{}\n",
        d.step_s,
        if d.implicit_damping { " (dampers implicit)" } else { "" },
        d.long_step_factor
            .map_or(String::new(), |f| format!(", the fall in steps of up to {f}")),
        d.contact_model.preset,
        if d.contact_model.file_values {
            " where the tractor file gives no value"
        } else {
            " (tractor file values not used)"
        }
    );
    s += "\n  slope falling to the        right        left      (degrees)\n";
    let pick = |g: &dyn Fn(&TiltSideDoc) -> Option<f64>| {
        (d.sides.right.as_ref().and_then(g), d.sides.left.as_ref().and_then(g))
    };
    let line =
        |name: &str, v: (Option<f64>, Option<f64>)| format!("  {name:<26}{:>8} {:>11}\n", fo(v.0, 3), fo(v.1, 3));
    s += &line("first upslope lift-off", pick(&|x| x.lift_off_deg));
    s += &format!(
        "  {:<26}{:>8} {:>11}\n",
        "  (contact)",
        d.sides
            .right
            .as_ref()
            .and_then(|x| x.lift_off_contact.clone())
            .unwrap_or_else(|| "—".into()),
        d.sides
            .left
            .as_ref()
            .and_then(|x| x.lift_off_contact.clone())
            .unwrap_or_else(|| "—".into())
    );
    s += &line("upslope rear lift", pick(&|x| x.rear_lift_deg));
    s += &line("upslope front lift", pick(&|x| x.front_lift_deg));
    s += &line("axle stop contact", pick(&|x| x.stop_contact_deg));
    s += &line("overturn", pick(&|x| x.overturn_deg));
    if [&d.sides.right, &d.sides.left]
        .iter()
        .any(|x| x.as_ref().is_some_and(|x| x.fell_upslope_deg.is_some()))
    {
        s += &line("fell to the upslope side", pick(&|x| x.fell_upslope_deg));
    }
    s += &line("sliding", pick(&|x| x.sliding_deg));
    s += &line("energy error, %", {
        let v = pick(&|x| Some(100.0 * x.energy_error_fraction));
        (v.0, v.1)
    });
    for w in warnings(d) {
        s += &format!("  WARNING: {w}\n");
    }
    s += &format!(
        "\n  {}: {} deg, on {}\n",
        if d.quasi_static {
            "static sidelong falling angle"
        } else {
            "falling angle on the ramp (dynamic, see the assumptions)"
        },
        fo(d.static_sidelong_falling_angle_deg, 2),
        d.contact_assumption
    );
    if let Some(r) = &d.static_rigid_falling_angle {
        s += &r.line("the same from overturn static");
    }
    s += &contact_lines(&d.contact_model);
    s += &format!(
        "  inertia: {}{}\n",
        d.inertia_source,
        if d.inertia_estimated { " (estimate)" } else { "" }
    );
    if !d.measured_comparison.is_empty() {
        s += "\n  against [measured]                                    measured  simulated  error %\n";
        for c in &d.measured_comparison {
            s += &format!(
                "  {:<52}{:>9} {:>10} {:>8}\n",
                c.quantity,
                f(c.measured, 2),
                fo(c.simulated, 2),
                fo(c.error_percent, 2)
            );
        }
    }
    for a in &d.assumptions {
        s += &format!("  assumption: {a}\n");
    }
    s
}

/// The contact values a run used, with their sources, as text lines.
pub fn contact_lines(cm: &ContactModelDoc) -> String {
    let point = |name: &str, p: &PointDoc| {
        format!(
            "  {name}: k_n {} N/m ({}), c_n {} N·s/m ({}), k_t {} N/m ({}), μ {} ({})\n",
            sci(p.normal_stiffness_n_per_m.value),
            src(&p.normal_stiffness_n_per_m),
            sci(p.normal_damping_n_s_per_m.value),
            src(&p.normal_damping_n_s_per_m),
            sci(p.tangential_stiffness_n_per_m.value),
            src(&p.tangential_stiffness_n_per_m),
            f(p.friction.value, 2),
            src(&p.friction)
        )
    };
    let mut s = String::from("\n  contact model:\n");
    if let Some(p) = &cm.front_tyre {
        s += &point("front tyre", p);
    }
    if let Some(p) = &cm.rear_tyre {
        s += &point("rear tyre", p);
    }
    if let Some(p) = &cm.track_point {
        s += &point(
            &format!("track point ({} per row)", cm.track_points_per_row.unwrap_or(0)),
            p,
        );
    }
    if let Some(st) = &cm.stop {
        s += &format!("  axle stop: {} N·m/rad\n", sci(st.stiffness_n_m_per_rad));
    }
    s
}

fn sci(v: f64) -> String {
    format!("{v:.3e}")
}

fn src(v: &ValueDoc) -> &'static str {
    match v.source {
        "tractor-file" => "file",
        s => s,
    }
}

/// CSV and SVG files for `--out`.
pub fn artifacts(t: &Tractor, r: &TiltResult) -> Vec<Artifact> {
    let mut out = Vec::new();
    let snake = |s: &str| s.replace('-', "_");
    for side in &r.sides {
        let name = side.side.name();
        let mut cols = vec!["table_angle_deg".to_string()];
        cols.extend(r.group_labels.iter().map(|l| format!("{}_normal_n", snake(l))));
        // A wheel is one contact in a group of its own name: its column is the group's.
        let own_column: Vec<bool> = r.contact_labels.iter().map(|l| !r.group_labels.contains(l)).collect();
        cols.extend(
            r.contact_labels
                .iter()
                .zip(&own_column)
                .filter(|(_, own)| **own)
                .map(|(l, _)| format!("{}_normal_n", snake(l))),
        );
        cols.extend(
            [
                "axle_angle_deg",
                "support_margin_m",
                "downslope_displacement_m",
                "settled",
            ]
            .map(String::from),
        );
        let mut table = Table::with_columns(cols);
        for smp in &side.samples {
            let mut row = vec![smp.angle.to_degrees()];
            row.extend(smp.group_force_n.iter().copied());
            row.extend(
                smp.normal_force_n
                    .iter()
                    .zip(&own_column)
                    .filter(|(_, own)| **own)
                    .map(|(f, _)| *f),
            );
            row.push(smp.axle_angle.to_degrees());
            row.push(if smp.margin_m.is_finite() {
                smp.margin_m
            } else {
                f64::NAN
            });
            row.push(smp.table_displacement_m);
            row.push(if smp.settled { 1.0 } else { 0.0 });
            table.push(row);
        }
        out.push(Artifact::new(format!("tilt/contact_forces_{name}.csv"), table.to_csv()));
        let mut plot = LinePlot::new(
            format!("{}: normal forces on the tilt table, falling to the {name}", t.name),
            "table angle (deg)",
            "normal force (N)",
        );
        for (g, label) in r.group_labels.iter().enumerate() {
            plot = plot.with_series(Series::new(
                label.clone(),
                side.samples
                    .iter()
                    .map(|s| (s.angle.to_degrees(), s.group_force_n[g]))
                    .collect(),
            ));
        }
        if let (Some(a), Some(l)) = (deg(side.lift_off), &side.lift_off_group) {
            plot = plot.with_marker(a, format!("{l} lifts"));
        }
        if let Some(a) = deg(side.stop_contact) {
            plot = plot.with_marker(a, "axle stop");
        }
        if let Some(a) = deg(side.overturn) {
            plot = plot.with_marker(a, "overturn");
        }
        out.push(Artifact::new(format!("tilt/contact_forces_{name}.svg"), plot.to_svg()));
        // Every contact point (tracks have many).
        if r.contact_labels.len() > r.group_labels.len() {
            let mut plot = LinePlot::new(
                format!("{}: contact point forces, falling to the {name}", t.name),
                "table angle (deg)",
                "normal force (N)",
            );
            for (c, label) in r.contact_labels.iter().enumerate() {
                plot = plot.with_series(Series::new(
                    label.clone(),
                    side.samples
                        .iter()
                        .map(|s| (s.angle.to_degrees(), s.normal_force_n[c]))
                        .collect(),
                ));
            }
            out.push(Artifact::new(
                format!("tilt/contact_point_forces_{name}.svg"),
                plot.to_svg(),
            ));
        }
        out.push(Artifact::new(format!("tilt/picture_{name}.svg"), picture(t, side, r)));
    }
    out
}

/// A rear view of the tractor on the table at lift-off and at overturn.
pub fn picture(t: &Tractor, side: &SideResult, r: &TiltResult) -> String {
    let panels: Vec<(&str, &TiltSnapshot)> = [
        ("first upslope lift-off", side.at_lift_off.as_ref()),
        ("overturn", side.at_overturn.as_ref()),
    ]
    .into_iter()
    .filter_map(|(n, s)| s.map(|s| (n, s)))
    .collect();
    let (pw, ph) = (460.0, 400.0);
    let w = pw * panels.len().max(1) as f64;
    let mut svg = Svg::new(w, ph + 40.0);
    svg.text(
        w / 2.0,
        22.0,
        &format!(
            "{}: tilt table, slope falling to the {} (rear view)",
            t.name,
            side.side.name()
        ),
        "middle",
        15.0,
        "bold",
    );
    if panels.is_empty() {
        svg.text(
            w / 2.0,
            ph / 2.0,
            "the tractor neither lifted nor overturned",
            "middle",
            13.0,
            "normal",
        );
        return svg.finish();
    }
    let _ = r;
    for (i, (title, snap)) in panels.iter().enumerate() {
        draw_panel(&mut svg, t, snap, title, i as f64 * pw, 40.0, pw, ph);
    }
    svg.finish()
}

/// Outline of the tractor in vehicle axes as polygons in the y–z plane
/// (viewed along x), with the body each belongs to (`true`: front axle).
fn outlines(t: &Tractor) -> Vec<(Vec<Vector3<f64>>, bool, &'static str)> {
    let mut v = Vec::new();
    let e = &t.envelope;
    let x = t.cog.x;
    let hw = 0.5 * e.width;
    let clear = match t.gear {
        RunningGear::Wheeled(w) => 0.6 * w.rear_tyre.radius.min(w.front_tyre.radius),
        RunningGear::Tracked(tr) => 2.0 * tr.sprocket_height.max(tr.idler_height),
    };
    let body_w = match t.gear {
        RunningGear::Wheeled(w) => (w.rear_track.min(w.front_track) - w.rear_tyre.width).max(0.3 * e.width),
        RunningGear::Tracked(tr) => tr.gauge - tr.shoe_width,
    };
    let bw = 0.5 * body_w;
    v.push((
        vec![
            Vector3::new(x, -bw, clear),
            Vector3::new(x, bw, clear),
            Vector3::new(x, bw, e.height),
            Vector3::new(x, -bw, e.height),
        ],
        false,
        "#c9d6e3",
    ));
    let _ = hw;
    match t.gear {
        RunningGear::Wheeled(_) => {
            for c in t.corners().into_iter().flatten() {
                let (hw, r) = (0.5 * c.tyre.width, c.tyre.radius);
                let (xw, y) = (c.position.x, c.position.y);
                v.push((
                    vec![
                        Vector3::new(xw, y - hw, 0.0),
                        Vector3::new(xw, y + hw, 0.0),
                        Vector3::new(xw, y + hw, 2.0 * r),
                        Vector3::new(xw, y - hw, 2.0 * r),
                    ],
                    c.body == Body::Front,
                    match c.end {
                        End::Front => "#555555",
                        End::Rear => "#333333",
                    },
                ));
            }
        }
        RunningGear::Tracked(tr) => {
            let hgt = 2.0 * tr.sprocket_height.max(tr.idler_height);
            for y in [-0.5 * tr.gauge, 0.5 * tr.gauge] {
                let hw = 0.5 * tr.shoe_width;
                v.push((
                    vec![
                        Vector3::new(0.0, y - hw, 0.0),
                        Vector3::new(0.0, y + hw, 0.0),
                        Vector3::new(0.0, y + hw, hgt),
                        Vector3::new(0.0, y - hw, hgt),
                    ],
                    false,
                    "#333333",
                ));
            }
        }
    }
    v
}

#[allow(clippy::too_many_arguments)]
fn draw_panel(svg: &mut Svg, t: &Tractor, s: &TiltSnapshot, title: &str, x0: f64, y0: f64, w: f64, h: f64) {
    let rot = Matrix3::from_fn(|i, j| s.rotation[i][j]);
    let rear_cog = Vector3::from(s.rear_cog_m);
    let rb_cog = t.rear_body().cog;
    let phi = s.axle_angle_rad;
    let (sp, cp) = phi.sin_cos();
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, cp, -sp, 0.0, sp, cp);
    let to_world = |p: &Vector3<f64>, front: bool| -> Vector3<f64> {
        let local = match (front, t.front_axle) {
            (true, Some(a)) => a.pivot - rb_cog + rx * (p - a.pivot),
            _ => p - rb_cog,
        };
        rear_cog + rot * local
    };
    let shapes: Vec<(Vec<Vector3<f64>>, &str)> = outlines(t)
        .into_iter()
        .map(|(pts, front, col)| (pts.iter().map(|p| to_world(p, front)).collect(), col))
        .collect();
    // The table: from the hinge up the slope; the floor under it.
    let theta = s.table_angle;
    let (st, ct) = theta.sin_cos();
    let up = Vector3::new(0.0, s.table_sense * ct, st);
    let hinge = Vector3::new(0.0, s.hinge_y_m, 0.0);
    let reach = 2.2 * s.hinge_y_m.abs() + t.envelope.width;
    let table_end = hinge + up * reach;
    // Fit everything: world y → screen x (viewed from behind, +y to the left), z → up.
    let mut pts: Vec<Vector3<f64>> = shapes.iter().flat_map(|(p, _)| p.iter().copied()).collect();
    pts.push(hinge);
    pts.push(table_end);
    pts.push(hinge - Vector3::new(0.0, s.table_sense * 0.3 * reach, 0.0));
    let (mut ymin, mut ymax, mut zmin, mut zmax) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in &pts {
        ymin = ymin.min(p.y);
        ymax = ymax.max(p.y);
        zmin = zmin.min(p.z);
        zmax = zmax.max(p.z);
    }
    let pad = 30.0;
    let scale = ((w - 2.0 * pad) / (ymax - ymin).max(1e-9)).min((h - 2.0 * pad - 30.0) / (zmax - zmin).max(1e-9));
    let cx = x0 + w / 2.0;
    let cy = y0 + h - pad;
    let ymid = 0.5 * (ymin + ymax);
    let sx = |p: &Vector3<f64>| (cx - (p.y - ymid) * scale, cy - (p.z - zmin) * scale);
    svg.text(
        x0 + w / 2.0,
        y0 + 16.0,
        &format!("{title}: table at {:.2}°", s.table_angle.to_degrees()),
        "middle",
        13.0,
        "bold",
    );
    // Floor and table.
    let floor_a = hinge - Vector3::new(0.0, s.table_sense * 0.3 * reach, 0.0);
    let floor_b = hinge + Vector3::new(0.0, s.table_sense * reach, 0.0);
    let (a, b) = (sx(&floor_a), sx(&floor_b));
    svg.line(a.0, a.1, b.0, b.1, "#999999", 1.5);
    let (a, b) = (sx(&hinge), sx(&table_end));
    svg.line(a.0, a.1, b.0, b.1, "#8b5a2b", 4.0);
    svg.circle(a.0, a.1, 4.0, "#8b5a2b");
    for (poly, col) in &shapes {
        let p: Vec<(f64, f64)> = poly.iter().map(sx).collect();
        svg.polygon(&p, col, "#222222");
    }
    // Contact points: filled when loaded.
    for (p, f) in s.contact_points_m.iter().zip(&s.normal_force_n) {
        let q = sx(&Vector3::from(*p));
        if *f > 0.0 {
            svg.circle(q.0, q.1, 3.0, "#d62728");
        } else {
            svg.raw(&format!(
                "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"3\" fill=\"none\" stroke=\"#d62728\"/>",
                q.0, q.1
            ));
        }
    }
    // CoG and weight line.
    let g = Vector3::from(s.system_cog_m);
    let gs = sx(&g);
    // Where the vertical through the CoG meets the table plane.
    let n = Vector3::new(0.0, -s.table_sense * st, ct);
    let gap = (g - hinge).dot(&n);
    let foot = g - Vector3::z() * (gap / ct.max(1e-9));
    let fs = sx(&foot);
    svg.raw(&format!(
        "<line x1=\"{:.2}\" y1=\"{:.2}\" x2=\"{:.2}\" y2=\"{:.2}\" stroke=\"#1f77b4\" stroke-width=\"1.5\" stroke-dasharray=\"5 3\"/>",
        gs.0, gs.1, fs.0, fs.1
    ));
    svg.circle(gs.0, gs.1, 5.0, "#1f77b4");
    svg.text(gs.0 + 8.0, gs.1 - 6.0, "CoG", "start", 11.0, "normal");
}
