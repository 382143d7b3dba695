//! `overturn impact`: the document, text, tables, plots and animation of a
//! roll-plane overturn (docs/methods.md §10), with the plastic-impulse model beside it
//! when asked for.

use std::fmt::Write;

use nalgebra::Vector2;
use overturn_model::geometry::convex_hull;
use overturn_model::rollplane::PointKind;
use overturn_model::{Froude, STANDARD_GRAVITY};
use overturn_rollplane::impulse::ImpulseRun;
use overturn_rollplane::{ImpactEndReason, ImpactEventKind, RollPlaneModel, RollPlaneRun, TerrainProfile};
use serde::Serialize;

use crate::svg::{escape, LinePlot, Series, Svg};
use crate::text::{f, fo};
use crate::{Artifact, Table};

/// Schema tag of the document.
pub const SCHEMA: &str = "overturn.impact.v1";

/// Side-load energy of the OECD static ROPS test for a standard tractor of
/// reference mass `m` kg: `E_is = 1.75 · M` J (OECD Standard Code 4 for the
/// official testing of protective structures on agricultural and forestry
/// tractors (static test); the same in ISO 5700).
pub fn oecd_side_energy(m: f64) -> f64 {
    1.75 * m
}

/// The same demand for a 1:`n` scale model of mass `m` kg: the full-size
/// demand 1.75 · (n³ m) J ÷ n⁴ (Froude similarity, docs/methods.md §7), so
/// that the model's ROPS energy is compared with what the full-size
/// structure must absorb. `None`: full size.
pub fn oecd_side_energy_of(m: f64, model_scale: Option<f64>) -> f64 {
    match model_scale {
        Some(n) => oecd_side_energy(m) / n,
        None => oecd_side_energy(m),
    }
}

/// What was run, for the header of the outputs.
#[derive(Debug, Clone)]
pub struct ImpactInput<'a> {
    /// Tractor name.
    pub tractor: &'a str,
    /// Scenario name.
    pub scenario: &'a str,
    /// The roll-plane model of the tractor.
    pub model: &'a RollPlaneModel,
    /// The terrain.
    pub terrain: &'a TerrainProfile,
    /// Restitution used by the impulse model.
    pub restitution: f64,
    /// Scale denominator n of a 1:n scale model (`[scale_model] ratio`);
    /// `None` at full size.
    pub model_scale: Option<f64>,
}

/// A scale model's results at full size (Froude similarity, docs/methods.md §7).
#[derive(Debug, Clone, Serialize)]
pub struct ScaleModelDoc {
    /// Scale denominator n: the tractor is a 1:n model.
    pub ratio: f64,
    /// The full-size tractor's mass, n³ · M, kg.
    pub full_size_mass_kg: f64,
    /// The ROPS energy at full size, n⁴ times the model's, J.
    pub rops_energy_full_size_j: f64,
    /// The OECD side-load energy of the full-size tractor, 1.75 · n³ M, J.
    pub oecd_side_load_energy_full_size_j: f64,
}

/// One event.
#[derive(Debug, Clone, Serialize)]
pub struct EventDoc {
    /// Time, s.
    pub time_s: f64,
    /// `first_impact`, `first_rops_contact`, `half_roll` or `rest`.
    pub event: String,
    /// Contact point concerned, if any.
    pub point: Option<String>,
    /// Half-rolls completed (for `half_roll`).
    pub half_rolls: Option<u32>,
}

/// Results of one contact point.
#[derive(Debug, Clone, Serialize)]
pub struct PointDoc {
    /// Name.
    pub name: String,
    /// Kind (`rops`, `tyre`, `tyre_side`, `rim`, `structure`).
    pub kind: String,
    /// Peak normal force from the ground, N.
    pub peak_normal_force_n: f64,
    /// Peak resultant ground force (normal and friction), N.
    pub peak_force_n: f64,
    /// Peak compression along the body's lateral axis, m.
    pub peak_lateral_deflection_m: f64,
    /// Peak compression along the body's vertical axis, m.
    pub peak_vertical_deflection_m: f64,
    /// Peak magnitude of the deflection, m.
    pub peak_deflection_m: f64,
    /// Permanent set at the end, lateral, m.
    pub permanent_set_lateral_m: f64,
    /// Permanent set at the end, vertical, m.
    pub permanent_set_vertical_m: f64,
    /// Peak penetration into the soil, m.
    pub peak_soil_penetration_m: f64,
    /// Work absorbed along the lateral characteristic, J.
    pub energy_lateral_j: f64,
    /// Work absorbed along the vertical characteristic, J.
    pub energy_vertical_j: f64,
    /// Work absorbed by the soil, J.
    pub energy_soil_j: f64,
    /// Work of friction at the point, J (can be slightly negative where
    /// elastic recovery drives the point along the friction force; the total is exact).
    pub energy_friction_j: f64,
    /// Total work absorbed at the point, J.
    pub energy_total_j: f64,
    /// Time of the first contact, s.
    pub first_contact_s: Option<f64>,
    /// The peak deflection went past the last breakpoint of the point's
    /// characteristic (the last line extrapolated).
    pub beyond_characteristic: bool,
}

/// Energy lost at one point in the impulse model.
#[derive(Debug, Clone, Serialize)]
pub struct ImpulsePointDoc {
    /// Point name.
    pub name: String,
    /// Kinetic energy lost in its impacts and by its sliding friction, J.
    pub energy_j: f64,
}

/// The plastic-impulse model's figures.
#[derive(Debug, Clone, Serialize)]
pub struct ImpulseDoc {
    /// Kinetic energy lost in impacts of the ROPS points, J.
    pub rops_energy_j: f64,
    /// Always `null`: the impulse model is rigid.
    pub rops_peak_deflection_m: Option<f64>,
    /// Completed half-rolls.
    pub half_rolls: u32,
    /// No half-roll after the first ROPS impact (`null`: the ROPS never struck).
    pub stops_after_first_rops_impact: Option<bool>,
    /// Energy balance error over the energy lost (integration only), fraction.
    pub energy_balance_error_fraction: Option<f64>,
    /// Energy the projection of the contact point back onto the ground took
    /// out of the body (booked at that point, part of the energy lost), J.
    pub projection_work_j: f64,
    /// `(impulse − force–deflection) / force–deflection` ROPS energy, fraction.
    pub rops_energy_difference_fraction: Option<f64>,
    /// Coefficient of restitution used.
    pub restitution: f64,
    /// Number of impacts.
    pub impacts: usize,
    /// The roll angle of largest magnitude, degrees (negative: rolled the other way).
    pub max_roll_deg: f64,
    /// Energy lost per contact point.
    pub points: Vec<ImpulsePointDoc>,
    /// `rest` or `duration`.
    pub end: String,
    /// Simulated time, s.
    pub end_time_s: f64,
}

/// The `overturn impact` document.
#[derive(Debug, Clone, Serialize)]
pub struct ImpactDoc {
    /// Tractor name.
    pub tractor: String,
    /// Scenario name.
    pub scenario: String,
    /// Terrain in words.
    pub terrain: String,
    /// Side the tractor rolls to.
    pub roll_to: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Roll inertia about the CoG, kg·m².
    pub roll_inertia_kg_m2: f64,
    /// `true` when the roll inertia is an estimate.
    pub inertia_estimated: bool,
    /// Where the roll inertia comes from.
    pub inertia_source: String,
    /// Largest structural work absorbed by the ROPS points together, J.
    pub rops_energy_j: f64,
    /// ROPS structural work at the end (after elastic recovery), J.
    pub rops_energy_final_j: f64,
    /// Largest deflection of a ROPS point, m.
    pub rops_peak_deflection_m: f64,
    /// Side-load energy of the OECD/ISO static ROPS test for this mass
    /// (1.75·M), J; for a 1:n scale model the full-size demand scaled to it
    /// (1.75·M/n).
    pub oecd_side_load_energy_j: f64,
    /// `rops_energy_j / oecd_side_load_energy_j`.
    pub rops_energy_over_oecd_side_load_energy: f64,
    /// Completed half-rolls.
    pub half_rolls: u32,
    /// No half-roll after the first ROPS impact (`null`: the ROPS never touched).
    pub stops_after_first_rops_impact: Option<bool>,
    /// The roll angle of largest magnitude, degrees (negative: rolled the other way).
    pub max_roll_deg: f64,
    /// Final roll angle, degrees.
    pub final_roll_deg: f64,
    /// Energy balance error over the energy absorbed at the contacts, fraction.
    pub energy_balance_error_fraction: Option<f64>,
    /// Kinetic, potential and initial elastic energy at the start, J.
    pub energy_initial_j: f64,
    /// Work absorbed at all contacts, J.
    pub energy_absorbed_j: f64,
    /// `rest` or `duration`.
    pub end: String,
    /// Simulated time, s.
    pub end_time_s: f64,
    /// Integration steps.
    pub steps: usize,
    /// `adaptive` (the steps below are the shortest) or `fixed` (every step
    /// is one of them): the scenario's `integration.step_control`.
    pub step_control: String,
    /// Step before the first impact, s.
    pub step_before_impact_s: f64,
    /// Step after the first impact, s.
    pub step_after_impact_s: f64,
    /// Events in time order.
    pub events: Vec<EventDoc>,
    /// Per contact point.
    pub points: Vec<PointDoc>,
    /// The plastic-impulse model on the same case, with `--compare-impulse`.
    pub impulse_model: Option<ImpulseDoc>,
    /// Values that are defaults, not from the tractor file.
    pub defaults: Vec<String>,
    /// Counts of numerical special cases in the run.
    pub diagnostics: DiagnosticsDoc,
    /// For a 1:n scale model (`[scale_model]`), the results at full size;
    /// `null` at full size.
    pub scale_model: Option<ScaleModelDoc>,
}

/// Numerical special cases of an impact run (use smaller steps if either of
/// the last two is not 0).
#[derive(Debug, Clone, Serialize)]
pub struct DiagnosticsDoc {
    /// Contact steps whose friction was limited to keep the contact solvable.
    pub friction_limited_contact_steps: usize,
    /// Contacts solved by bisection instead of the direct flexibility solve.
    pub bisection_solves: usize,
    /// Contact steps whose friction (dμ/dv) was stiffer than the step can follow.
    pub friction_stiffer_than_step: usize,
    /// Contact steps whose normal stiffness the step does not resolve.
    pub contact_stiffer_than_step: usize,
}

impl DiagnosticsDoc {
    fn any(&self) -> bool {
        self.friction_limited_contact_steps
            + self.bisection_solves
            + self.friction_stiffer_than_step
            + self.contact_stiffer_than_step
            > 0
    }
}

fn end_name(e: ImpactEndReason) -> &'static str {
    match e {
        ImpactEndReason::Rest => "rest",
        ImpactEndReason::Duration => "duration",
    }
}

/// Build the document.
pub fn document(input: &ImpactInput<'_>, run: &RollPlaneRun, impulse: Option<&ImpulseRun>) -> ImpactDoc {
    let m = input.model;
    let name = |i: usize| m.points.get(i).map(|p| p.name.clone());
    let events = run
        .outcome
        .events
        .iter()
        .map(|e| {
            let (event, point, k) = match e.kind {
                ImpactEventKind::FirstImpact { point } => ("first_impact", name(point), None),
                ImpactEventKind::FirstRopsContact { point } => ("first_rops_contact", name(point), None),
                ImpactEventKind::HalfRoll { k } => ("half_roll", None, Some(k)),
                ImpactEventKind::Rest => ("rest", None, None),
            };
            EventDoc {
                time_s: e.time,
                event: event.into(),
                point,
                half_rolls: k,
            }
        })
        .collect();
    let points = run
        .points
        .iter()
        .map(|p| PointDoc {
            name: p.name.clone(),
            kind: p.kind.name().into(),
            peak_normal_force_n: p.peak_normal_force,
            peak_force_n: p.peak_force,
            peak_lateral_deflection_m: p.peak_lateral_deflection,
            peak_vertical_deflection_m: p.peak_vertical_deflection,
            peak_deflection_m: p.peak_deflection,
            permanent_set_lateral_m: p.permanent_set[0],
            permanent_set_vertical_m: p.permanent_set[1],
            peak_soil_penetration_m: p.peak_soil_penetration,
            energy_lateral_j: p.energy_lateral,
            energy_vertical_j: p.energy_vertical,
            energy_soil_j: p.energy_soil,
            energy_friction_j: p.energy_friction,
            energy_total_j: p.energy_total,
            first_contact_s: p.first_contact,
            beyond_characteristic: p.beyond_characteristic,
        })
        .collect();
    let oecd = oecd_side_energy_of(m.mass, input.model_scale);
    let impulse_model = impulse.map(|i| ImpulseDoc {
        rops_energy_j: i.rops_energy,
        rops_peak_deflection_m: None,
        half_rolls: i.outcome.half_rolls,
        stops_after_first_rops_impact: i.outcome.stops_after_first_rops_impact,
        energy_balance_error_fraction: i.outcome.energy.error_fraction,
        projection_work_j: i.projection_work,
        rops_energy_difference_fraction: (run.rops_energy > 0.0)
            .then(|| (i.rops_energy - run.rops_energy) / run.rops_energy),
        restitution: input.restitution,
        impacts: i.impacts.len(),
        max_roll_deg: i.outcome.max_roll.to_degrees(),
        points: m
            .points
            .iter()
            .zip(&i.point_energy)
            .map(|(p, e)| ImpulsePointDoc {
                name: p.name.clone(),
                energy_j: *e,
            })
            .collect(),
        end: end_name(i.outcome.end).into(),
        end_time_s: i.outcome.end_time,
    });
    ImpactDoc {
        tractor: input.tractor.into(),
        scenario: input.scenario.into(),
        terrain: input.terrain.name.clone(),
        roll_to: m.side.name().into(),
        mass_kg: m.mass,
        roll_inertia_kg_m2: m.roll_inertia,
        inertia_estimated: m.inertia_estimated,
        inertia_source: m.inertia_source.clone(),
        rops_energy_j: run.rops_energy,
        rops_energy_final_j: run.rops_energy_final,
        rops_peak_deflection_m: run.rops_peak_deflection,
        oecd_side_load_energy_j: oecd,
        rops_energy_over_oecd_side_load_energy: run.rops_energy / oecd,
        half_rolls: run.outcome.half_rolls,
        stops_after_first_rops_impact: run.outcome.stops_after_first_rops_impact,
        max_roll_deg: run.outcome.max_roll.to_degrees(),
        final_roll_deg: run.outcome.final_roll.to_degrees(),
        energy_balance_error_fraction: run.outcome.energy.error_fraction,
        energy_initial_j: run.outcome.energy.initial,
        energy_absorbed_j: run.outcome.energy.absorbed,
        end: end_name(run.outcome.end).into(),
        end_time_s: run.outcome.end_time,
        steps: run.steps,
        step_control: run.step_control.name().into(),
        step_before_impact_s: run.steps_used[0],
        step_after_impact_s: run.steps_used[1],
        events,
        points,
        impulse_model,
        defaults: m.defaults.clone(),
        diagnostics: DiagnosticsDoc {
            friction_limited_contact_steps: run.friction_limited,
            bisection_solves: run.bisection_fallbacks,
            friction_stiffer_than_step: run.stiff_friction_steps,
            contact_stiffer_than_step: run.stiff_contact_steps,
        },
        scale_model: input.model_scale.map(|n| {
            let f = Froude::new(n);
            ScaleModelDoc {
                ratio: n,
                full_size_mass_kg: f.full_size_mass(m.mass),
                rops_energy_full_size_j: f.full_size_energy(run.rops_energy),
                oecd_side_load_energy_full_size_j: oecd_side_energy(f.full_size_mass(m.mass)),
            }
        }),
    }
}

fn stops_words(s: Option<bool>) -> &'static str {
    match s {
        Some(true) => "stops after the first ROPS impact",
        Some(false) => "continues after the first ROPS impact",
        None => "the ROPS never touches the ground",
    }
}

fn pct(v: Option<f64>) -> String {
    v.map(|v| format!("{} %", f(100.0 * v, 3)))
        .unwrap_or_else(|| "—".into())
}

/// The warnings that the results are unreliable (an energy balance closing
/// above 1 %, of the simulation or of the impulse model), as the text and a
/// study's row give them.
pub fn unreliable(d: &ImpactDoc) -> Vec<String> {
    let unbalanced = |e: Option<f64>| e.is_none_or(|e| e > 0.01);
    let mut out = Vec::new();
    if unbalanced(d.energy_balance_error_fraction) {
        out.push(
            "the energy balance closes above 1 % of the energy absorbed (or nothing was absorbed): the results are unreliable; smaller steps (--step-before, --step-after) or the tractor's own characteristics".to_string(),
        );
    }
    if d.impulse_model
        .as_ref()
        .is_some_and(|i| unbalanced(i.energy_balance_error_fraction))
    {
        out.push("the impulse model's energy balance closes above 1 %".to_string());
    }
    out
}

/// The warnings about the run besides [`unreliable`]: contacts stiffer than
/// the step, points deflected past their characteristic.
fn run_warnings(d: &ImpactDoc) -> Vec<String> {
    let mut out = Vec::new();
    if d.diagnostics.friction_stiffer_than_step > 0 {
        out.push("friction at some contacts is stiffer than the explicit step can follow: halve --step-after, or raise the soil's full_slip_velocity_m_s".to_string());
    }
    if d.diagnostics.contact_stiffer_than_step > 0 {
        out.push("some contacts are stiffer than the step resolves (a light or small tractor on stiff ground?): halve --step-before and --step-after and compare".to_string());
    }
    let beyond: Vec<&str> = d
        .points
        .iter()
        .filter(|p| p.beyond_characteristic)
        .map(|p| p.name.as_str())
        .collect();
    if !beyond.is_empty() {
        out.push(format!(
            "deflected past the last point of its characteristic (the last line extrapolated; for a ROPS, check the driver's clearance zone): {}",
            beyond.join(", ")
        ));
    }
    out
}

/// Every warning of the document, as the text gives them: [`unreliable`],
/// then the run's.
pub fn warnings(d: &ImpactDoc) -> Vec<String> {
    let mut out = unreliable(d);
    out.extend(run_warnings(d));
    out
}

/// Text for people.
pub fn text(d: &ImpactDoc) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{}: roll-plane impact, {}", d.tractor, d.scenario);
    let _ = writeln!(s, "  terrain          {}", d.terrain);
    let _ = writeln!(
        s,
        "  body             {} kg, roll inertia {} kg·m² ({}), rolling to the {}",
        f(d.mass_kg, 1),
        f(d.roll_inertia_kg_m2, 1),
        d.inertia_source,
        d.roll_to
    );
    let rops_t = d
        .events
        .iter()
        .find(|e| e.event == "first_rops_contact")
        .map(|e| format!(" (first ROPS contact at {} s)", f(e.time_s, 3)))
        .unwrap_or_default();
    let _ = writeln!(
        s,
        "  outcome          {} half-roll(s), largest roll {}°; {}{}",
        d.half_rolls,
        f(d.max_roll_deg, 1),
        stops_words(d.stops_after_first_rops_impact),
        rops_t
    );
    // A scale model's forces and energies are a thousand times smaller: N and J.
    let (kilo, prefix) = if d.scale_model.is_some() {
        (1.0, "")
    } else {
        (1000.0, "k")
    };
    let e = |j: f64| format!("{} {prefix}J", f(j / kilo, 2));
    let _ = writeln!(
        s,
        "  ROPS energy      {} (at the end {}), peak deflection {} mm",
        e(d.rops_energy_j),
        e(d.rops_energy_final_j),
        f(1000.0 * d.rops_peak_deflection_m, 1)
    );
    match &d.scale_model {
        None => {
            let _ = writeln!(
                s,
                "  OECD/ISO test    side-load energy 1.75·M = {} kJ: the ROPS absorbs {} times that",
                f(d.oecd_side_load_energy_j / 1000.0, 2),
                f(d.rops_energy_over_oecd_side_load_energy, 2)
            );
        }
        Some(m) => {
            let _ = writeln!(
                s,
                "  OECD/ISO test    side-load energy of the full-size tractor 1.75·M·n³ = {} kJ, ÷ n⁴ = {} J at 1:{}: the ROPS absorbs {} times that",
                f(m.oecd_side_load_energy_full_size_j / 1000.0, 2),
                f(d.oecd_side_load_energy_j, 3),
                overturn_model::tractor::fmt_num(m.ratio),
                f(d.rops_energy_over_oecd_side_load_energy, 2)
            );
            let _ = writeln!(
                s,
                "  at full size     ROPS energy {} kJ ({} t tractor; Froude similarity: energies × n⁴)",
                f(m.rops_energy_full_size_j / 1000.0, 2),
                f(m.full_size_mass_kg / 1000.0, 2)
            );
        }
    }
    let _ = writeln!(
        s,
        "  energy balance   error {} of the {} absorbed at the contacts (initial {})",
        pct(d.energy_balance_error_fraction),
        e(d.energy_absorbed_j),
        e(d.energy_initial_j)
    );
    let _ = writeln!(
        s,
        "  run              ended at {} after {} s, {} steps ({}{} ms before the first impact, {} ms after)",
        d.end,
        f(d.end_time_s, 3),
        d.steps,
        if d.step_control == "fixed" {
            "fixed: "
        } else {
            "chosen by the step control, the shortest "
        },
        f(1000.0 * d.step_before_impact_s, 3),
        f(1000.0 * d.step_after_impact_s, 3)
    );
    let _ = writeln!(
        s,
        "  {:<24} {:>9} {:>9} {:>9} {:>9} {:>8} {:>9} {:>9} {:>9} {:>9}",
        "point",
        format!("Fn {prefix}N"),
        format!("F {prefix}N"),
        "lat mm",
        "vert mm",
        "soil mm",
        format!("struct {prefix}J"),
        format!("soil {prefix}J"),
        format!("frict {prefix}J"),
        format!("total {prefix}J")
    );
    for p in d.points.iter().filter(|p| p.first_contact_s.is_some()) {
        let _ = writeln!(
            s,
            "  {:<24} {:>9} {:>9} {:>9} {:>9} {:>8} {:>9} {:>9} {:>9} {:>9}",
            p.name,
            f(p.peak_normal_force_n / kilo, 1),
            f(p.peak_force_n / kilo, 1),
            f(1000.0 * p.peak_lateral_deflection_m, 1),
            f(1000.0 * p.peak_vertical_deflection_m, 1),
            f(1000.0 * p.peak_soil_penetration_m, 1),
            f((p.energy_lateral_j + p.energy_vertical_j) / kilo, 2),
            f(p.energy_soil_j / kilo, 2),
            f(p.energy_friction_j / kilo, 2),
            f(p.energy_total_j / kilo, 2)
        );
    }
    let untouched: Vec<&str> = d
        .points
        .iter()
        .filter(|p| p.first_contact_s.is_none())
        .map(|p| p.name.as_str())
        .collect();
    if !untouched.is_empty() {
        let _ = writeln!(s, "  never touching   {}", untouched.join(", "));
    }
    if let Some(i) = &d.impulse_model {
        let _ = writeln!(
            s,
            "  impulse model    (rigid, plastic impulses, restitution {}): ROPS energy {} ({} against the force–deflection model), {} half-roll(s), {}; {} impacts, energy balance error {}",
            f(i.restitution, 2),
            e(i.rops_energy_j),
            i.rops_energy_difference_fraction
                .map(|v| format!("{:+.1} %", 100.0 * v))
                .unwrap_or_else(|| "—".into()),
            i.half_rolls,
            stops_words(i.stops_after_first_rops_impact),
            i.impacts,
            pct(i.energy_balance_error_fraction)
        );
    }
    for w in unreliable(d) {
        let _ = writeln!(s, "  WARNING: {w}");
    }
    if d.diagnostics.any() {
        let _ = writeln!(
            s,
            "  diagnostics      friction limited at {} contact step(s), {} contact(s) solved by bisection, friction stiffer than the step at {}, contact stiffer than the step at {}",
            d.diagnostics.friction_limited_contact_steps,
            d.diagnostics.bisection_solves,
            d.diagnostics.friction_stiffer_than_step,
            d.diagnostics.contact_stiffer_than_step
        );
    }
    for w in run_warnings(d) {
        let _ = writeln!(s, "  warning          {w}");
    }
    for a in &d.defaults {
        let _ = writeln!(s, "  default: {a}");
    }
    s
}

/// The files for `--out`: time series and per-point tables (CSV), plots
/// (SVG), a film strip (SVG) and an animation (self-contained HTML).
pub fn artifacts(input: &ImpactInput<'_>, run: &RollPlaneRun, impulse: Option<&ImpulseRun>) -> Vec<Artifact> {
    let m = input.model;
    let mut out = Vec::new();
    // Time series.
    let mut cols: Vec<String> = [
        "time_s",
        "cog_x_m",
        "cog_z_m",
        "roll_deg",
        "velocity_x_m_s",
        "velocity_z_m_s",
        "roll_rate_deg_s",
        "kinetic_energy_j",
        "potential_energy_j",
        "absorbed_energy_j",
        "energy_error_j",
        "rops_energy_j",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for p in &m.points {
        for c in [
            "x_m",
            "z_m",
            "force_x_n",
            "force_z_n",
            "lateral_compression_m",
            "vertical_compression_m",
        ] {
            cols.push(format!("{}_{c}", p.name));
        }
    }
    let mut ts = Table::with_columns(cols);
    for s in &run.samples {
        let mut row = vec![
            s.time,
            s.position[0],
            s.position[1],
            s.roll.to_degrees(),
            s.velocity[0],
            s.velocity[1],
            s.roll_rate.to_degrees(),
            s.kinetic,
            s.potential,
            s.absorbed,
            s.error,
            s.rops_energy,
        ];
        for k in 0..m.points.len() {
            row.extend([
                s.point_position[k][0],
                s.point_position[k][1],
                s.point_force[k][0],
                s.point_force[k][1],
                s.compression[k][0],
                s.compression[k][1],
            ]);
        }
        ts.push(row);
    }
    out.push(Artifact::new("impact/time_series.csv", ts.to_csv()));
    out.push(Artifact::new(
        "impact/points.csv",
        points_csv(&document(input, run, impulse)),
    ));
    if let Some(i) = impulse {
        let mut t = Table::new(&[
            "time_s",
            "cog_x_m",
            "cog_z_m",
            "roll_deg",
            "kinetic_energy_j",
            "potential_energy_j",
            "absorbed_energy_j",
        ]);
        for s in &i.samples {
            t.push(vec![
                s.time,
                s.position[0],
                s.position[1],
                s.roll.to_degrees(),
                s.kinetic,
                s.potential,
                s.absorbed,
            ]);
        }
        out.push(Artifact::new("impact/impulse_time_series.csv", t.to_csv()));
        let mut c = String::from("time_s,point,energy_j,normal_impulse_n_s,tangential_impulse_n_s,sticking\n");
        for k in &i.impacts {
            let _ = writeln!(
                c,
                "{},{},{},{},{},{}",
                k.time, m.points[k.point].name, k.energy, k.normal_impulse, k.tangential_impulse, k.sticking
            );
        }
        out.push(Artifact::new("impact/impulse_impacts.csv", c));
    }
    // Plots.
    let mut roll = LinePlot::new("Roll angle", "time (s)", "roll (deg)").with_series(Series::new(
        "force–deflection",
        run.samples.iter().map(|s| (s.time, s.roll.to_degrees())).collect(),
    ));
    if let Some(i) = impulse {
        roll = roll.with_series(
            Series::new(
                "plastic impulse",
                i.samples.iter().map(|s| (s.time, s.roll.to_degrees())).collect(),
            )
            .dashed(),
        );
    }
    for e in &run.outcome.events {
        let label = match e.kind {
            ImpactEventKind::FirstImpact { .. } => "first impact".to_string(),
            ImpactEventKind::FirstRopsContact { .. } => "first ROPS contact".to_string(),
            ImpactEventKind::HalfRoll { k } => format!("half-roll {k}"),
            ImpactEventKind::Rest => "rest".to_string(),
        };
        roll = roll.with_marker(e.time, label);
    }
    out.push(Artifact::new("impact/roll.svg", roll.to_svg()));
    let e0 = run.outcome.energy.initial;
    let energy = LinePlot::new("Energy balance", "time (s)", "energy (kJ)")
        .with_series(Series::new(
            "kinetic",
            run.samples.iter().map(|s| (s.time, s.kinetic / 1000.0)).collect(),
        ))
        .with_series(Series::new(
            "potential − E₀",
            run.samples
                .iter()
                .map(|s| (s.time, (s.potential - e0) / 1000.0))
                .collect(),
        ))
        .with_series(Series::new(
            "absorbed",
            run.samples.iter().map(|s| (s.time, s.absorbed / 1000.0)).collect(),
        ))
        .with_series(Series::new(
            "ROPS",
            run.samples.iter().map(|s| (s.time, s.rops_energy / 1000.0)).collect(),
        ))
        .with_series(
            Series::new(
                "balance error",
                run.samples.iter().map(|s| (s.time, s.error / 1000.0)).collect(),
            )
            .dashed(),
        );
    out.push(Artifact::new("impact/energy.svg", energy.to_svg()));
    let mut forces = LinePlot::new("Contact forces", "time (s)", "ground force (kN)");
    for (k, p) in m.points.iter().enumerate() {
        if run.points[k].first_contact.is_some() {
            forces = forces.with_series(Series::new(
                p.name.clone(),
                run.samples
                    .iter()
                    .map(|s| {
                        (
                            s.time,
                            Vector2::new(s.point_force[k][0], s.point_force[k][1]).norm() / 1000.0,
                        )
                    })
                    .collect(),
            ));
        }
    }
    out.push(Artifact::new("impact/contact_forces.svg", forces.to_svg()));
    let mut fd = LinePlot::new("ROPS force–deflection", "compression (mm)", "compressive force (kN)");
    for (k, p) in m.points.iter().enumerate().filter(|(_, p)| p.kind == PointKind::Rops) {
        for (dir, name) in [(0, "lateral"), (1, "vertical")] {
            fd = fd.with_series(Series::new(
                format!("{} {name}", p.name),
                run.samples
                    .iter()
                    .map(|s| (1000.0 * s.compression[k][dir], s.compressive_force[k][dir] / 1000.0))
                    .collect(),
            ));
        }
    }
    // Without a ROPS contact the curves sit at the origin: the plot says so.
    let rops: Vec<usize> = (0..m.points.len())
        .filter(|&k| m.points[k].kind == PointKind::Rops)
        .collect();
    if rops.is_empty() {
        fd = fd.with_note("no ROPS point in the roll-plane model");
    } else if !run
        .samples
        .iter()
        .any(|s| rops.iter().any(|&k| s.compression[k].iter().any(|c| *c > 0.0)))
    {
        fd = fd.with_note("the ROPS did not touch the ground in this run");
    }
    out.push(Artifact::new("impact/rops_force_deflection.svg", fd.to_svg()));
    out.push(Artifact::new("impact/filmstrip.svg", filmstrip(input, run)));
    out.push(Artifact::new("impact/animation.html", animation(input, run)));
    out
}

fn points_csv(d: &ImpactDoc) -> String {
    let mut s = String::from(
        "point,kind,peak_normal_force_n,peak_force_n,peak_lateral_deflection_m,peak_vertical_deflection_m,peak_deflection_m,permanent_set_lateral_m,permanent_set_vertical_m,peak_soil_penetration_m,energy_lateral_j,energy_vertical_j,energy_soil_j,energy_friction_j,energy_total_j,first_contact_s\n",
    );
    for p in &d.points {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            p.name,
            p.kind,
            p.peak_normal_force_n,
            p.peak_force_n,
            p.peak_lateral_deflection_m,
            p.peak_vertical_deflection_m,
            p.peak_deflection_m,
            p.permanent_set_lateral_m,
            p.permanent_set_vertical_m,
            p.peak_soil_penetration_m,
            p.energy_lateral_j,
            p.energy_vertical_j,
            p.energy_soil_j,
            p.energy_friction_j,
            p.energy_total_j,
            p.first_contact_s.map(|v| v.to_string()).unwrap_or_default()
        );
    }
    s
}

/// Order of the points around the outline of the section (convex hull of
/// their undeformed positions), as indices.
fn outline_order(m: &RollPlaneModel) -> Vec<usize> {
    let pts: Vec<Vector2<f64>> = m.points.iter().map(|p| p.base).collect();
    convex_hull(&pts)
        .iter()
        .filter_map(|h| pts.iter().position(|p| (p - h).norm() < 1e-12))
        .collect()
}

/// The view box of a run in ground axes: terrain near the motion and every point.
fn extent(terrain: &TerrainProfile, run: &RollPlaneRun) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut z0, mut z1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for s in &run.samples {
        for p in &s.point_position {
            x0 = x0.min(p[0]);
            x1 = x1.max(p[0]);
            z0 = z0.min(p[1]);
            z1 = z1.max(p[1]);
        }
    }
    if !x0.is_finite() {
        (x0, x1, z0, z1) = (-3.0, 3.0, -1.0, 3.0);
    }
    let margin = 1.0;
    let (x0, x1) = (x0 - margin, x1 + margin);
    let ends = [x0, x1].map(|x| Vector2::new(x, terrain.surface_at(x).0));
    for v in terrain.outline().iter().chain(&ends) {
        if v.x >= x0 && v.x <= x1 {
            z0 = z0.min(v.y);
            z1 = z1.max(v.y);
        }
    }
    (x0, x1, z0 - 0.5, z1 + margin)
}

fn ground_path(
    terrain: &TerrainProfile,
    x0: f64,
    x1: f64,
    z0: f64,
    sx: &dyn Fn(f64) -> f64,
    sz: &dyn Fn(f64) -> f64,
) -> String {
    // The whole ground across the view: the surface at both edges of the
    // view and every vertex between (a bank's top and its lower ground too).
    let mut pts: Vec<(f64, f64)> = vec![(sx(x0), sz(terrain.surface_at(x0).0))];
    pts.extend(
        terrain
            .outline()
            .iter()
            .filter(|v| v.x > x0 && v.x < x1)
            .map(|v| (sx(v.x), sz(v.y))),
    );
    pts.push((sx(x1), sz(terrain.surface_at(x1).0)));
    if let (Some(first), Some(last)) = (pts.first().copied(), pts.last().copied()) {
        pts.push((last.0, sz(z0)));
        pts.push((first.0, sz(z0)));
    }
    let p: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
    format!(
        "<polygon points=\"{}\" fill=\"#d9c9a8\" stroke=\"#7a6545\" stroke-width=\"1.5\"/>",
        p.join(" ")
    )
}

/// Outlines of the tractor at intervals over the terrain.
fn filmstrip(input: &ImpactInput<'_>, run: &RollPlaneRun) -> String {
    let (x0, x1, z0, z1) = extent(input.terrain, run);
    let w = 960.0;
    let scale = (w - 40.0) / (x1 - x0);
    let h = ((z1 - z0) * scale + 80.0).clamp(240.0, 1400.0);
    let sx = |x: f64| 20.0 + (x - x0) * scale;
    let sz = |z: f64| h - 30.0 - (z - z0) * scale;
    let mut s = Svg::new(w, h);
    s.text(
        w / 2.0,
        22.0,
        &format!("{} — {}", input.tractor, input.scenario),
        "middle",
        15.0,
        "bold",
    );
    s.raw(&ground_path(input.terrain, x0, x1, z0, &sx, &sz));
    let order = outline_order(input.model);
    let n = run.samples.len();
    let every = (n / 24).max(1);
    for (j, smp) in run
        .samples
        .iter()
        .enumerate()
        .filter(|(j, _)| j % every == 0 || *j + 1 == n)
    {
        let frac = j as f64 / n.max(1) as f64;
        let color = format!("hsl({:.0},70%,40%)", 220.0 - 200.0 * frac);
        let pts: Vec<(f64, f64)> = order
            .iter()
            .map(|&k| (sx(smp.point_position[k][0]), sz(smp.point_position[k][1])))
            .collect();
        let p: Vec<String> = pts.iter().map(|(x, y)| format!("{x:.1},{y:.1}")).collect();
        s.raw(&format!(
            "<polygon points=\"{}\" fill=\"none\" stroke=\"{color}\" stroke-width=\"1.2\" opacity=\"0.85\"><title>t = {:.2} s</title></polygon>",
            p.join(" "),
            smp.time
        ));
    }
    s.text(
        20.0,
        h - 8.0,
        &format!(
            "outline every {:.2} s, blue (start) to red (end); 1 m = {:.0} px",
            every as f64 * run.samples.get(1).map_or(0.01, |x| x.time),
            scale
        ),
        "start",
        11.0,
        "normal",
    );
    // Scale bar: 1 m.
    let (bx, by) = (w - 40.0 - scale, h - 12.0);
    s.line(bx, by, bx + scale, by, "#000", 3.0);
    s.text(bx - 6.0, by + 4.0, "1 m", "end", 11.0, "normal");
    s.finish()
}

/// A self-contained HTML page that plays the roll with the contact forces.
fn animation(input: &ImpactInput<'_>, run: &RollPlaneRun) -> String {
    let (x0, x1, z0, z1) = extent(input.terrain, run);
    let w = 960.0;
    let scale = (w - 40.0) / (x1 - x0);
    let h = ((z1 - z0) * scale + 60.0).clamp(240.0, 900.0);
    let sx = |x: f64| 20.0 + (x - x0) * scale;
    let sz = |z: f64| h - 20.0 - (z - z0) * scale;
    let order = outline_order(input.model);
    // Force arrows: 1 m of arrow per tractor weight.
    let fscale = scale / (input.model.mass * STANDARD_GRAVITY);
    let mut frames = String::from("[");
    for (j, smp) in run.samples.iter().enumerate() {
        if j > 0 {
            frames.push(',');
        }
        let _ = write!(frames, "[{:.3},{:.2},[", smp.time, smp.roll.to_degrees());
        for (k, p) in smp.point_position.iter().enumerate() {
            if k > 0 {
                frames.push(',');
            }
            let f = smp.point_force[k];
            let _ = write!(
                frames,
                "[{:.1},{:.1},{:.1},{:.1}]",
                sx(p[0]),
                sz(p[1]),
                f[0] * fscale,
                -f[1] * fscale
            );
        }
        frames.push_str("]]");
    }
    frames.push(']');
    let names: Vec<String> = input
        .model
        .points
        .iter()
        .map(|p| format!("\"{}\"", escape(&p.name)))
        .collect();
    let rops: Vec<String> = input.model.points.iter().map(|p| p.is_rops().to_string()).collect();
    let order_js: Vec<String> = order.iter().map(|k| k.to_string()).collect();
    let ground = ground_path(input.terrain, x0, x1, z0, &sx, &sz);
    format!(
        r##"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{title}</title>
<style>body{{font-family:sans-serif;margin:16px}} #info{{font-variant-numeric:tabular-nums}}</style></head>
<body><h2>{title}</h2>
<p>{terrain}. Arrows: ground force on the tractor (1 m of arrow per tractor weight); ROPS points in red.</p>
<svg id="view" width="{w}" height="{h:.0}" viewBox="0 0 {w} {h:.0}" style="background:#f4f8ff;border:1px solid #ccc">
{ground}
<polygon id="body" fill="#5b8c3a" fill-opacity="0.5" stroke="#2d4a1c" stroke-width="2"/>
<g id="arrows" stroke="#1f3fbf" stroke-width="2.5"></g>
<g id="dots"></g>
</svg>
<p><button id="play">Pause</button> <input id="slider" type="range" min="0" max="{last}" value="0" style="width:600px">
speed <select id="speed"><option>0.25</option><option selected>1</option><option>2</option></select></p>
<p id="info"></p>
<script>
const frames = {frames};
const names = [{names}];
const rops = [{rops}];
const order = [{order}];
const NS = "http://www.w3.org/2000/svg";
const body = document.getElementById("body"), arrows = document.getElementById("arrows"), dots = document.getElementById("dots");
const lines = [], circles = [];
for (let k = 0; k < names.length; k++) {{
  const l = document.createElementNS(NS, "line"); arrows.appendChild(l); lines.push(l);
  const c = document.createElementNS(NS, "circle"); c.setAttribute("r", 3.5);
  c.setAttribute("fill", rops[k] ? "#c0392b" : "#333");
  const t = document.createElementNS(NS, "title"); t.textContent = names[k]; c.appendChild(t);
  dots.appendChild(c); circles.push(c);
}}
const slider = document.getElementById("slider"), info = document.getElementById("info");
function show(i) {{
  const f = frames[i];
  body.setAttribute("points", order.map(k => f[2][k][0] + "," + f[2][k][1]).join(" "));
  let txt = "t = " + f[0].toFixed(2) + " s, roll " + f[1].toFixed(1) + "°";
  f[2].forEach((p, k) => {{
    circles[k].setAttribute("cx", p[0]); circles[k].setAttribute("cy", p[1]);
    const l = lines[k]; l.setAttribute("x1", p[0]); l.setAttribute("y1", p[1]);
    l.setAttribute("x2", p[0] + p[2]); l.setAttribute("y2", p[1] + p[3]);
    const kn = Math.hypot(p[2], p[3]);
    if (kn > 0.5) txt += "; " + names[k];
  }});
  info.textContent = txt;
  slider.value = i;
}}
let i = 0, playing = true, last = performance.now(), acc = 0;
const dt = frames.length > 1 ? frames[1][0] - frames[0][0] : 0.01;
function tick(now) {{
  if (playing) {{
    acc += (now - last) / 1000 * parseFloat(document.getElementById("speed").value);
    while (acc >= dt) {{ acc -= dt; i = (i + 1) % frames.length; }}
    show(i);
  }}
  last = now; requestAnimationFrame(tick);
}}
slider.oninput = () => {{ i = parseInt(slider.value); show(i); }};
document.getElementById("play").onclick = (e) => {{ playing = !playing; e.target.textContent = playing ? "Pause" : "Play"; }};
show(0); requestAnimationFrame(tick);
</script>
<p>{summary}</p>
</body></html>
"##,
        title = escape(&format!("{} — {}", input.tractor, input.scenario)),
        terrain = escape(&input.terrain.name),
        w = w,
        h = h,
        ground = ground,
        last = run.samples.len().saturating_sub(1),
        frames = frames,
        names = names.join(","),
        rops = rops.join(","),
        order = order_js.join(","),
        summary = escape(&format!(
            "ROPS energy {} kJ, peak deflection {} mm; {} half-roll(s); {}; energy balance error {}",
            f(run.rops_energy / 1000.0, 2),
            f(1000.0 * run.rops_peak_deflection, 1),
            run.outcome.half_rolls,
            stops_words(run.outcome.stops_after_first_rops_impact),
            fo(run.outcome.energy.error_fraction.map(|e| 100.0 * e), 3) + " %"
        )),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use overturn_model::Tractor;
    use overturn_rollplane::ImpactScenario;

    #[test]
    fn document_and_artifacts_of_a_short_bank_fall() {
        let t = Tractor::from_toml_str(include_str!("../../../examples/narrow_track_4wd.toml"), "n").unwrap();
        let mut s = ImpactScenario::bank(3.0, 20f64.to_radians());
        s.settings.duration = 2.5;
        let model = RollPlaneModel::from_tractor(&t, s.side);
        let terrain = s.terrain.build().unwrap();
        let run = s.run(&model).unwrap();
        let imp = s.run_impulse(&model).unwrap();
        let input = ImpactInput {
            tractor: &t.name,
            scenario: &s.name,
            model: &model,
            terrain: &terrain,
            restitution: 0.0,
            model_scale: None,
        };
        let d = document(&input, &run, Some(&imp));
        let json = crate::document(SCHEMA, &d);
        let v: serde_json::Value = serde_json::from_str(&json).unwrap();
        for k in [
            "rops_energy_j",
            "rops_peak_deflection_m",
            "half_rolls",
            "stops_after_first_rops_impact",
            "energy_balance_error_fraction",
        ] {
            assert!(v.get(k).is_some(), "{k}");
            assert!(v["impulse_model"].get(k).is_some(), "impulse_model.{k}");
        }
        // Every figure is a number, except where the model has none: the
        // impulse model has no ROPS deflection, and "stops after the first
        // ROPS impact" is null exactly when the ROPS is never hit.
        for m in [&v, &v["impulse_model"]] {
            for k in ["rops_energy_j", "energy_balance_error_fraction"] {
                assert!(m[k].as_f64().unwrap() >= 0.0, "{k} = {}", m[k]);
            }
            assert!(m["half_rolls"].is_u64(), "half_rolls = {}", m["half_rolls"]);
            let stops = &m["stops_after_first_rops_impact"];
            assert_eq!(stops.is_null(), m["rops_energy_j"].as_f64() == Some(0.0), "{stops}");
            assert!(stops.is_null() || stops.is_boolean(), "{stops}");
        }
        assert!(v["rops_peak_deflection_m"].as_f64().unwrap() >= 0.0);
        assert!(v["impulse_model"]["rops_peak_deflection_m"].is_null());
        assert!((v["oecd_side_load_energy_j"].as_f64().unwrap() - 1.75 * 2450.0).abs() < 1e-9);
        let a = artifacts(&input, &run, Some(&imp));
        let names: Vec<&str> = a.iter().map(|x| x.path.as_str()).collect();
        for n in [
            "impact/time_series.csv",
            "impact/roll.svg",
            "impact/animation.html",
            "impact/filmstrip.svg",
        ] {
            assert!(names.contains(&n), "{n} missing from {names:?}");
        }
        let html = &a.iter().find(|x| x.path == "impact/animation.html").unwrap().contents;
        assert!(html.contains("const frames = [[") && html.ends_with("</html>\n"));
        assert!(text(&d).contains("ROPS energy"));
        let fd = &a
            .iter()
            .find(|x| x.path == "impact/rops_force_deflection.svg")
            .unwrap()
            .contents;
        assert!(!fd.contains("did not touch"), "the ROPS touched in the fall");
    }

    /// A run where the ROPS never touches says so in its force–deflection
    /// plot, which otherwise holds only flat lines at the origin.
    #[test]
    fn a_rops_that_never_touches_is_said_in_its_plot() {
        let t = Tractor::from_toml_str(include_str!("../../../examples/rigid_box.toml"), "b").unwrap();
        let mut s = ImpactScenario::slope(5f64.to_radians());
        s.settings.duration = 0.5;
        let model = RollPlaneModel::from_tractor(&t, s.side);
        let terrain = s.terrain.build().unwrap();
        let run = s.run(&model).unwrap();
        let input = ImpactInput {
            tractor: &t.name,
            scenario: &s.name,
            model: &model,
            terrain: &terrain,
            restitution: 0.0,
            model_scale: None,
        };
        assert_eq!(document(&input, &run, None).stops_after_first_rops_impact, None);
        let a = artifacts(&input, &run, None);
        let fd = &a
            .iter()
            .find(|x| x.path == "impact/rops_force_deflection.svg")
            .unwrap()
            .contents;
        assert!(fd.contains("the ROPS did not touch the ground in this run"), "{fd}");
    }
}
