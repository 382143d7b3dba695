//! Validation of a tractor file, one function per table: each checks its
//! keys (key, value, constraint) and converts to SI once. [`tractor`] runs
//! them in order and stops where later checks would need what is broken.

use nalgebra::{Matrix3, Vector2, Vector3};

use crate::error::{Checker, ModelError};
use crate::file::*;
use crate::geometry::SupportPolygon;
use crate::mass::{self, BallastSolution, MassProperties, Part, Solid};
use crate::plausible;
use crate::tractor::{
    Envelope, InertiaSource, Limits, Measured, PivotingAxle, RunningGear, Tracks, Tractor, Tyre, TyreCapacity, Wheels,
    DEFAULT_MAX_STEER,
};

fn deg(v: f64) -> f64 {
    v.to_radians()
}

/// Size-relative tolerance for "inside the envelope": 0.1 % of the length.
pub(crate) fn envelope_tolerance(envelope: &Envelope) -> f64 {
    1e-3 * envelope.length
}

/// The bare tractor of a file (its `[[load]]` entries are not applied here).
pub(crate) fn tractor(f: &TractorFile) -> Result<Tractor, ModelError> {
    tractor_with(f, None)
}

/// What the tables of a tractor file other than `[mass]` and `[[parts]]`
/// give, checked: the running gear, the envelope, their assumptions, the
/// measured values, the roll-plane contacts, the tyres' load capacities and
/// the standing check's polygons. A study whose cases edit
/// only `[mass]` and `[[parts]]` checks them once, on its base file
/// ([`Tractor::from_file_with`](crate::Tractor::from_file_with)).
#[derive(Debug, Clone)]
pub struct MasslessTables {
    gear: RunningGear,
    envelope: Envelope,
    /// The assumptions of the gear and the envelope, which come first.
    assumptions: Vec<String>,
    measured: Measured,
    rollplane: Option<crate::rollplane::RollPlaneSpec>,
    /// The tyres' load capacities (`[wheels]`).
    tyres: TyreCapacities,
    /// The standing check's polygons, of the first tractor checked (they
    /// depend on none of `[mass]` and `[[parts]]`).
    standing: std::sync::OnceLock<StandingPolygons>,
}

impl MasslessTables {
    /// The tables of `f` other than `[mass]` and `[[parts]]`, where every
    /// check of them passes.
    pub fn of(f: &TractorFile) -> Option<MasslessTables> {
        let mut c = Checker::new();
        let mut assumptions = Vec::new();
        header(&mut c, f);
        let gear = running_gear(&mut c, f, &mut assumptions)?;
        let envelope = resolve_envelope(&mut c, &f.envelope, &gear, &mut assumptions).ok()?;
        gear_inside_envelope(&mut c, &gear, &envelope);
        gear_proportions(&mut c, &gear, &envelope);
        let measured = measured_block(&mut c, f.measured.as_ref());
        let rollplane = crate::rollplane::check_block(&mut c, f.rollplane.as_ref(), &envelope);
        let tyres = tyre_capacities(&mut c, f.wheels.as_ref());
        c.is_ok().then_some(MasslessTables {
            gear,
            envelope,
            assumptions,
            measured,
            rollplane,
            tyres,
            standing: std::sync::OnceLock::new(),
        })
    }
}

/// [`tractor`]; with `massless` (the tables of `f` other than `[mass]` and
/// `[[parts]]`, which must be those it was made of), the checks of only
/// `[mass]`, `[[parts]]` and what they meet. Those of the other tables pass
/// (they did on the file `massless` was made of), so the problems, and the
/// checkpoints that stop at them, are the same as checking `f` whole.
pub(crate) fn tractor_with(f: &TractorFile, massless: Option<&MasslessTables>) -> Result<Tractor, ModelError> {
    let mut c = Checker::new();
    let mut assumptions = Vec::new();
    if massless.is_none() {
        header(&mut c, f);
    }
    mass_block(&mut c, &f.mass);
    scale_model_mass(&mut c, f);
    envelope_block(&mut c, &f.envelope, f.mass.total_kg);
    let gear = match massless {
        Some(m) => {
            assumptions.clone_from(&m.assumptions);
            Some(m.gear)
        }
        None => running_gear(&mut c, f, &mut assumptions),
    };
    // Stop here if the basics are broken: later checks need them.
    c.checkpoint()?;
    let gear = gear.expect("checked above");
    let envelope = match massless {
        Some(m) => m.envelope,
        None => resolve_envelope(&mut c, &f.envelope, &gear, &mut assumptions)?,
    };
    let cog = resolve_cog(&mut c, &f.mass, &gear, &mut assumptions);
    c.checkpoint()?;
    let cog = cog.expect("checked above");
    cog_inside_envelope(&mut c, &cog, &envelope);
    if massless.is_none() {
        gear_inside_envelope(&mut c, &gear, &envelope);
        gear_proportions(&mut c, &gear, &envelope);
    }
    gyration(&mut c, &f.mass, &envelope);
    let front_axle = front_axle_block(&mut c, f, &gear, &envelope);
    steering_and_rear_wheels(&mut c, f, &gear, &mut assumptions);
    let limits = limits(&mut c, &f.mass, f.wheels.as_ref(), massless.map(|m| m.tyres));
    c.checkpoint()?;

    let (measured, rollplane) = match massless {
        Some(m) => (m.measured.clone(), m.rollplane.clone()),
        None => (
            measured_block(&mut c, f.measured.as_ref()),
            crate::rollplane::check_block(&mut c, f.rollplane.as_ref(), &envelope),
        ),
    };
    let (parts, ballast, parts_props) = parts_list(&mut c, &f.parts, f.mass.total_kg, &cog, &envelope);
    let (inertia, inertia_source) = inertia(&f.mass, parts_props, &envelope, &mut assumptions);
    c.checkpoint()?;

    let tractor = Tractor {
        name: f.name.clone(),
        source: f.source.clone(),
        mass: f.mass.total_kg,
        cog,
        inertia,
        inertia_source,
        envelope,
        gear,
        front_axle,
        parts,
        ballast,
        measured,
        assumptions,
        rollplane,
        limits,
        loads: Vec::new(),
        configuration: None,
        // 1:1 is full size.
        model_scale: f.scale_model.as_ref().map(|s| s.ratio).filter(|&n| n != 1.0),
    };
    let own;
    let polygons = match massless {
        Some(m) => m.standing.get_or_init(|| StandingPolygons::of(&tractor)),
        None => {
            own = StandingPolygons::of(&tractor);
            &own
        }
    };
    standing_on(
        &mut c,
        &tractor,
        polygons,
        "mass.cog_m",
        format_args!("{:?}", cog_array(&cog)),
        Cause::TractorFile,
    );
    contact_deflection(&mut c, &tractor);
    c.finish()?;
    Ok(tractor)
}

fn cog_array(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

/// `schema` and `name`.
fn header(c: &mut Checker, f: &TractorFile) {
    c.schema(&f.schema, TRACTOR_SCHEMA);
    if f.name.trim().is_empty() {
        c.push("name", "\"\"", "must not be empty");
    }
    if let Some(s) = &f.scale_model {
        let n = s.ratio;
        if !(1.0..=1e3).contains(&n) {
            // Below 1 is almost always the ratio typed the wrong way up.
            let hint = if n > 0.0 && n < 1.0 {
                format!(": a 1:{0:.0} model is ratio = {0:.0}", 1.0 / n)
            } else {
                String::new()
            };
            c.push(
                "scale_model.ratio",
                n,
                format!("must be a scale denominator from 1 to 1000 (the model is 1:ratio){hint}"),
            );
        }
    }
}

/// A scale model's full-size tractor, n³ times its mass, must be a tractor:
/// a full-size file marked as a model (or the ratio typed for another
/// model) would meet its scenarios shrunk n times over.
fn scale_model_mass(c: &mut Checker, f: &TractorFile) {
    let Some(s) = &f.scale_model else { return };
    let (n, m) = (s.ratio, f.mass.total_kg);
    let full = m * n.powi(3);
    if (1.0..=1e3).contains(&n) && m > 0.0 && !(100.0..=plausible::MASS.hi).contains(&full) {
        c.push(
            "scale_model.ratio",
            n,
            format!(
                "with mass.total_kg = {} the full-size tractor would weigh {} kg (n³ × mass); a 1:n model's full size must be a tractor of 100 kg to {} kg",
                crate::tractor::fmt_num(m),
                crate::tractor::fmt_num(full),
                crate::tractor::fmt_num(plausible::MASS.hi)
            ),
        );
    }
}

/// `[mass]`: total, CoG entries, inertia (the CoG itself needs the wheelbase: [`resolve_cog`]).
fn mass_block(c: &mut Checker, m: &MassBlock) {
    if c.positive("mass.total_kg", m.total_kg) {
        c.plausible("mass.total_kg", m.total_kg, &plausible::MASS);
    }
    if let Some(cog) = m.cog_m {
        c.finite_vec("mass.cog_m", &cog);
    }
    if let Some(i) = m.inertia_kg_m2 {
        for (k, v) in ["Ixx", "Iyy", "Izz"].iter().zip(i) {
            c.positive(format_args!("mass.inertia_kg_m2 ({k})"), v);
        }
        let (a, b, cc) = (i[0], i[1], i[2]);
        if a + b < cc || a + cc < b || b + cc < a {
            c.push(
                "mass.inertia_kg_m2",
                format!("{i:?}"),
                "principal moments must satisfy the triangle inequality (each at most the sum of the other two)",
            );
        }
    }
    if let Some(p) = m.inertia_products_kg_m2 {
        c.finite_vec("mass.inertia_products_kg_m2", &p);
        if m.inertia_kg_m2.is_none() {
            c.push(
                "mass.inertia_products_kg_m2",
                format!("{p:?}"),
                "needs mass.inertia_kg_m2: products of inertia without the moments cannot be used",
            );
        } else if let Some(i) = m.inertia_kg_m2 {
            let t = Matrix3::new(i[0], -p[0], -p[1], -p[0], i[1], -p[2], -p[1], -p[2], i[2]);
            if i.iter().chain(p.iter()).all(|v| v.is_finite()) && !mass::is_positive_definite(&t) {
                c.push(
                    "mass.inertia_products_kg_m2",
                    format!("{p:?}"),
                    format!("with mass.inertia_kg_m2 = {i:?} the inertia tensor must be positive definite"),
                );
            }
        }
    }
}

/// `[envelope]`.
fn envelope_block(c: &mut Checker, e: &EnvelopeBlock, total_kg: f64) {
    let mut sized = true;
    for (key, v) in [
        ("envelope.length_m", e.length_m),
        ("envelope.width_m", e.width_m),
        ("envelope.height_m", e.height_m),
    ] {
        sized &= c.positive(key, v) && c.plausible(key, v, &plausible::ENVELOPE);
    }
    let density = total_kg / (e.length_m * e.width_m * e.height_m);
    if sized && total_kg > 0.0 && !plausible::MEAN_DENSITY.contains(density) {
        c.push(
            "mass.total_kg",
            total_kg,
            format!(
                "over the envelope's {:.4} m³ gives a mean density of {} kg/m³, which {}",
                e.length_m * e.width_m * e.height_m,
                crate::tractor::fmt_num(density),
                plausible::MEAN_DENSITY.constraint()
            ),
        );
    }
    if let Some(o) = e.rear_overhang_m {
        if c.non_negative("envelope.rear_overhang_m", o) && o >= e.length_m {
            c.push("envelope.rear_overhang_m", o, "must be less than envelope.length_m");
        }
    }
}

/// `[wheels]` or `[tracks]`, as `kind` says.
fn running_gear(c: &mut Checker, f: &TractorFile, assumptions: &mut Vec<String>) -> Option<RunningGear> {
    let e = &f.envelope;
    match f.kind {
        TractorKind::Wheeled => {
            if f.tracks.is_some() {
                c.push(
                    "tracks",
                    "(present)",
                    "a wheeled tractor must not have a [tracks] block",
                );
            }
            match &f.wheels {
                None => {
                    c.push("wheels", "(missing)", "kind = \"wheeled\" requires a [wheels] block");
                    None
                }
                Some(w) => wheels_block(c, w, assumptions).map(RunningGear::Wheeled),
            }
        }
        TractorKind::Tracked => {
            if f.wheels.is_some() {
                c.push(
                    "wheels",
                    "(present)",
                    "a tracked tractor must not have a [wheels] block",
                );
            }
            if f.front_axle.is_some() {
                c.push(
                    "front_axle",
                    "(present)",
                    "a tracked tractor has no pivoting front axle",
                );
            }
            match &f.tracks {
                None => {
                    c.push("tracks", "(missing)", "kind = \"tracked\" requires a [tracks] block");
                    None
                }
                Some(t) => tracks_block(c, t, e).map(RunningGear::Tracked),
            }
        }
    }
}

/// The envelope with its default rear overhang.
fn resolve_envelope(
    c: &mut Checker,
    e: &EnvelopeBlock,
    gear: &RunningGear,
    assumptions: &mut Vec<String>,
) -> Result<Envelope, ModelError> {
    let rear_overhang = e.rear_overhang_m.unwrap_or_else(|| {
        let o = match gear {
            RunningGear::Wheeled(w) => w.rear_tyre.radius,
            RunningGear::Tracked(t) => 0.5 * (e.length_m - t.contact_length).max(0.0),
        };
        assumptions.push(format!(
            "envelope.rear_overhang_m not given: {o:.4} m assumed ({})",
            match gear {
                RunningGear::Wheeled(_) => "the rear tyre radius",
                RunningGear::Tracked(_) => "half the length beyond the track contact",
            }
        ));
        o
    });
    if e.rear_overhang_m.is_none() && rear_overhang >= e.length_m {
        c.push(
            "envelope.rear_overhang_m",
            format!("(default {rear_overhang})"),
            format!(
                "the default (the rear tyre radius) is not less than envelope.length_m = {}: give the rear overhang",
                e.length_m
            ),
        );
        c.checkpoint()?;
    }
    Ok(Envelope {
        length: e.length_m,
        width: e.width_m,
        height: e.height_m,
        rear_overhang,
    })
}

/// The CoG: `mass.cog_m`, or its x from the published axle loads (then said
/// among the assumptions); both given must agree within 0.5 % of the total.
fn resolve_cog(
    c: &mut Checker,
    m: &MassBlock,
    gear: &RunningGear,
    assumptions: &mut Vec<String>,
) -> Option<Vector3<f64>> {
    // Axle loads as published are rounded: 0.5 % of the total mass.
    const AXLE_LOAD_TOLERANCE: f64 = 0.005;
    let given = m.cog_m.map(Vector3::from);
    if given.is_some() {
        for (key, v) in [
            ("mass.cog_height_m", m.cog_height_m),
            ("mass.cog_lateral_m", m.cog_lateral_m),
        ] {
            if let Some(v) = v {
                c.push(
                    key,
                    v,
                    "give either mass.cog_m or the axle loads with mass.cog_height_m, not both",
                );
            }
        }
    }
    let axle_loads = match (m.front_axle_load_kg, m.rear_axle_load_kg) {
        (None, None) => None,
        (Some(f), Some(r)) => {
            let ok = c.non_negative("mass.front_axle_load_kg", f) & c.non_negative("mass.rear_axle_load_kg", r);
            ok.then_some((f, r))
        }
        (Some(_), None) => {
            c.push(
                "mass.rear_axle_load_kg",
                "(missing)",
                "required with mass.front_axle_load_kg (the two axle loads give the CoG's x)",
            );
            None
        }
        (None, Some(_)) => {
            c.push(
                "mass.front_axle_load_kg",
                "(missing)",
                "required with mass.rear_axle_load_kg (the two axle loads give the CoG's x)",
            );
            None
        }
    };
    let Some((front, rear)) = axle_loads else {
        if given.is_none() {
            c.push(
                "mass.cog_m",
                "(missing)",
                "give mass.cog_m, or mass.front_axle_load_kg and mass.rear_axle_load_kg with mass.cog_height_m",
            );
        }
        return given;
    };
    let RunningGear::Wheeled(w) = gear else {
        c.push(
            "mass.front_axle_load_kg",
            front,
            "axle loads describe a wheeled tractor: give mass.cog_m for a tracked one",
        );
        return given;
    };
    let total = m.total_kg;
    let sum = front + rear;
    if (sum - total).abs() > AXLE_LOAD_TOLERANCE * total {
        c.push(
            "mass.front_axle_load_kg + mass.rear_axle_load_kg",
            format!("{front} + {rear} = {sum} kg"),
            format!("must equal mass.total_kg = {total} within 0.5 %"),
        );
        return given;
    }
    if sum <= 0.0 {
        return given;
    }
    let x = w.wheelbase * front / sum;
    match given {
        Some(cog) => {
            let implied = total * cog.x / w.wheelbase;
            if (implied - front).abs() > AXLE_LOAD_TOLERANCE * total {
                c.push(
                    "mass.front_axle_load_kg, mass.cog_m",
                    format!(
                        "{front} kg, cog_m[0] = {} m (which puts {implied:.1} kg on the front axle)",
                        cog.x
                    ),
                    format!(
                        "the axle loads and the CoG's x must agree within 0.5 % of mass.total_kg (x = {x:.4} m from the axle loads)"
                    ),
                );
            }
            Some(cog)
        }
        None => {
            let z = match m.cog_height_m {
                Some(z) => {
                    c.positive("mass.cog_height_m", z);
                    z
                }
                None => {
                    c.push(
                        "mass.cog_height_m",
                        "(missing)",
                        "required when mass.cog_m is left out (the axle loads give only the CoG's x)",
                    );
                    return None;
                }
            };
            let y = match m.cog_lateral_m {
                Some(y) => {
                    c.finite("mass.cog_lateral_m", y);
                    y
                }
                None => {
                    assumptions.push("mass.cog_lateral_m not given: the CoG on the centre line (y = 0)".into());
                    0.0
                }
            };
            assumptions.push(format!(
                "mass.cog_m not given: x = wheelbase × front / (front + rear) = {x:.4} m from the axle loads ({front} kg front, {rear} kg rear)"
            ));
            Some(Vector3::new(x, y, z))
        }
    }
}

fn cog_inside_envelope(c: &mut Checker, cog: &Vector3<f64>, envelope: &Envelope) {
    let arr = cog_array(cog);
    if !envelope.contains(cog, envelope_tolerance(envelope)) {
        c.push(
            "mass.cog_m",
            format!("{arr:?}"),
            format!(
                "must lie inside the envelope: x in [{:.4}, {:.4}], |y| <= {:.4}, z in (0, {:.4}] m",
                envelope.x_min(),
                envelope.x_max(),
                0.5 * envelope.width,
                envelope.height
            ),
        );
    } else if cog.z <= 0.0 {
        c.push(
            "mass.cog_m",
            format!("{arr:?}"),
            "the CoG height (z) must be above the ground",
        );
    }
}

fn gear_inside_envelope(c: &mut Checker, gear: &RunningGear, envelope: &Envelope) {
    match gear {
        RunningGear::Wheeled(w) => {
            if w.wheelbase > envelope.length {
                c.push(
                    "wheels.wheelbase_m",
                    w.wheelbase,
                    format!("must not exceed envelope.length_m = {}", envelope.length),
                );
            }
            for (end, key, track, tyre) in [
                ("front", "wheels.front_track_m", w.front_track, &w.front_tyre),
                ("rear", "wheels.rear_track_m", w.rear_track, &w.rear_tyre),
            ] {
                if track > envelope.width {
                    c.push(
                        key,
                        track,
                        format!("must not exceed envelope.width_m = {}", envelope.width),
                    );
                } else if tyre.width >= track {
                    c.push(
                        format!("wheels.{end}_tyre.width_m"),
                        tyre.width,
                        format!("must be less than {key} = {track} (the {end} tyres would overlap)"),
                    );
                } else if track + tyre.width > envelope.width * (1.0 + TYRE_OUTSIDE_ENVELOPE) {
                    c.push(
                        format!("wheels.{end}_tyre.width_m"),
                        tyre.width,
                        format!(
                            "with {key} = {track} puts the tyres' outer edges {} m apart, more than {} % beyond envelope.width_m = {}",
                            crate::tractor::fmt_num(track + tyre.width),
                            100.0 * TYRE_OUTSIDE_ENVELOPE,
                            envelope.width
                        ),
                    );
                }
            }
        }
        RunningGear::Tracked(t) => {
            if t.gauge + t.shoe_width > envelope.width * (1.0 + 1e-9) {
                c.push(
                    "tracks.gauge_m",
                    t.gauge,
                    format!(
                        "gauge + shoe width must not exceed envelope.width_m = {}",
                        envelope.width
                    ),
                );
            }
            if t.contact_length > envelope.length {
                c.push(
                    "tracks.contact_length_m",
                    t.contact_length,
                    format!("must not exceed envelope.length_m = {}", envelope.length),
                );
            }
        }
    }
}

/// How far the tyres' outer edges may lie beyond the envelope's width:
/// published widths are often measured over the mudguards or at the narrowest
/// wheel setting, up to 7 % inside the tyres' outer edges among the examples
/// (Fiat 666 DT); a wider gap is a wrong track or tyre width.
const TYRE_OUTSIDE_ENVELOPE: f64 = 0.15;

/// Every running-gear length a plausible share of the envelope's size.
fn gear_proportions(c: &mut Checker, gear: &RunningGear, envelope: &Envelope) {
    let size = envelope.length.max(envelope.width).max(envelope.height);
    let share = plausible::GEAR_SHARE_OF_SIZE;
    let range = share.of(size, "m");
    let lengths: Vec<(&str, f64)> = match gear {
        RunningGear::Wheeled(w) => vec![
            ("wheels.wheelbase_m", w.wheelbase),
            ("wheels.front_track_m", w.front_track),
            ("wheels.rear_track_m", w.rear_track),
            ("wheels.front_tyre.radius_m", w.front_tyre.radius),
            ("wheels.front_tyre.width_m", w.front_tyre.width),
            ("wheels.rear_tyre.radius_m", w.rear_tyre.radius),
            ("wheels.rear_tyre.width_m", w.rear_tyre.width),
        ],
        RunningGear::Tracked(t) => vec![
            ("tracks.gauge_m", t.gauge),
            ("tracks.contact_length_m", t.contact_length),
            ("tracks.shoe_width_m", t.shoe_width),
            ("tracks.sprocket_height_m", t.sprocket_height),
            ("tracks.idler_height_m", t.idler_height),
        ],
    };
    for (key, v) in lengths {
        if !range.contains(v) {
            c.push(
                key,
                v,
                format!(
                    "must lie between {} and {} m, {} to {} % of the envelope's largest dimension ({size} m): {}",
                    crate::tractor::fmt_num(range.lo),
                    crate::tractor::fmt_num(range.hi),
                    100.0 * share.lo,
                    100.0 * share.hi,
                    share.why
                ),
            );
        }
    }
}

/// A given inertia's radii of gyration against the envelope
/// ([`plausible::GYRATION_SHARE_OF_DIAGONAL`]).
fn gyration(c: &mut Checker, m: &MassBlock, envelope: &Envelope) {
    let Some(i) = m.inertia_kg_m2 else {
        return;
    };
    let (l, w, h) = (envelope.length, envelope.width, envelope.height);
    for (axis, moment, diagonal) in [
        ("Ixx", i[0], w.hypot(h)),
        ("Iyy", i[1], l.hypot(h)),
        ("Izz", i[2], l.hypot(w)),
    ] {
        let k = (moment / m.total_kg).sqrt();
        let r = plausible::GYRATION_SHARE_OF_DIAGONAL;
        if !r.contains(k / diagonal) {
            c.push(
                format!("mass.inertia_kg_m2 ({axis})"),
                moment,
                format!(
                    "gives a radius of gyration sqrt(I/m) = {} m, {} % of the envelope's diagonal across the axis ({} m); it must lie between {} and {} % ({})",
                    crate::tractor::fmt_num(k),
                    crate::tractor::fmt_num(100.0 * k / diagonal),
                    crate::tractor::fmt_num(diagonal),
                    100.0 * r.lo,
                    100.0 * r.hi,
                    r.why
                ),
            );
        }
    }
}

/// `[front_axle]`.
fn front_axle_block(c: &mut Checker, f: &TractorFile, gear: &RunningGear, envelope: &Envelope) -> Option<PivotingAxle> {
    let (Some(a), RunningGear::Wheeled(w)) = (&f.front_axle, gear) else {
        return None;
    };
    let total = f.mass.total_kg;
    c.positive("front_axle.pivot_height_m", a.pivot_height_m);
    if a.pivot_height_m > envelope.height {
        c.push(
            "front_axle.pivot_height_m",
            a.pivot_height_m,
            "must be below envelope.height_m",
        );
    }
    c.in_range("front_axle.oscillation_limit_deg", a.oscillation_limit_deg, 0.0, 45.0);
    if c.positive("front_axle.mass_kg", a.mass_kg) {
        let share = plausible::FRONT_AXLE_SHARE;
        if !share.contains(a.mass_kg / total) {
            c.push(
                "front_axle.mass_kg",
                a.mass_kg,
                format!(
                    "must lie between {} and {} % of mass.total_kg = {total} ({})",
                    100.0 * share.lo,
                    100.0 * share.hi,
                    share.why
                ),
            );
        }
    }
    if c.finite_vec("front_axle.cog_m", &a.cog_m) {
        let [x, _, z] = a.cog_m;
        if x < 0.5 * w.wheelbase {
            c.push(
                "front_axle.cog_m",
                format!("{:?}", a.cog_m),
                format!(
                    "x must lie ahead of the wheelbase's midpoint ({} m): the front axle assembly's CoG is near the front wheels",
                    0.5 * w.wheelbase
                ),
            );
        } else if z <= 0.0 {
            c.push(
                "front_axle.cog_m",
                format!("{:?}", a.cog_m),
                "z must be above the ground",
            );
        }
    }
    let pivot_x = a.pivot_x_m.unwrap_or(w.wheelbase);
    if let Some(px) = a.pivot_x_m {
        if c.finite("front_axle.pivot_x_m", px) && !(px > 0.0 && px <= envelope.x_max()) {
            c.push(
                "front_axle.pivot_x_m",
                px,
                format!(
                    "must lie ahead of the rear axle and inside the envelope: (0, {:.4}] m",
                    envelope.x_max()
                ),
            );
        }
    }
    let fcog = Vector3::from(a.cog_m);
    if !envelope.contains(&fcog, envelope_tolerance(envelope)) {
        c.push(
            "front_axle.cog_m",
            format!("{:?}", a.cog_m),
            "must lie inside the envelope",
        );
    }
    Some(PivotingAxle {
        pivot: Vector3::new(pivot_x, 0.0, a.pivot_height_m),
        limit: deg(a.oscillation_limit_deg),
        mass: a.mass_kg,
        cog: fcog,
    })
}

/// The steering-lock default and the rear wheels' mass against the rear body's.
fn steering_and_rear_wheels(c: &mut Checker, f: &TractorFile, gear: &RunningGear, assumptions: &mut Vec<String>) {
    let (Some(w), RunningGear::Wheeled(_)) = (f.wheels.as_ref(), gear) else {
        return;
    };
    if w.max_steer_angle_deg.is_none() {
        assumptions.push(format!(
            "wheels.max_steer_angle_deg not given: steering lock {:.0} deg assumed (full-lock turning tests depend on it)",
            DEFAULT_MAX_STEER.to_degrees()
        ));
    }
    let body = f.mass.total_kg - f.front_axle.as_ref().map_or(0.0, |a| a.mass_kg);
    if let Some(mw) = w.rear_wheels_mass_kg {
        if mw >= body {
            c.push(
                "wheels.rear_wheels_mass_kg",
                mw,
                format!("must be less than the rear body's mass ({body} kg: mass.total_kg less front_axle.mass_kg)"),
            );
        }
    }
}

/// A tyre's load capacity and its speed.
fn tyre_capacity(c: &mut Checker, key: &str, t: &TyreBlock) -> Option<TyreCapacity> {
    let speed = t.load_capacity_speed_km_h.map(|v| {
        if c.positive(format_args!("{key}.load_capacity_speed_km_h"), v) && t.load_capacity_kg.is_none() {
            c.push(
                format!("{key}.load_capacity_speed_km_h"),
                v,
                format!("needs {key}.load_capacity_kg (the capacity it is rated at)"),
            );
        }
        v / 3.6
    });
    t.load_capacity_kg.map(|load| {
        c.positive(format_args!("{key}.load_capacity_kg"), load);
        TyreCapacity { load, speed }
    })
}

/// The permissible total and axle loads of `[mass]`, the tyres' capacities
/// (`tyres`: those of [`MasslessTables`], else checked here, after `[mass]`).
fn limits(c: &mut Checker, m: &MassBlock, wheels: Option<&WheelsBlock>, tyres: Option<TyreCapacities>) -> Limits {
    let pos = |c: &mut Checker, key: &str, v: Option<f64>| {
        v.inspect(|&v| {
            c.positive(format_args!("mass.{key}"), v);
        })
    };
    let total = pos(c, "permissible_total_kg", m.permissible_total_kg);
    let front_axle = pos(c, "permissible_front_axle_load_kg", m.permissible_front_axle_load_kg);
    let rear_axle = pos(c, "permissible_rear_axle_load_kg", m.permissible_rear_axle_load_kg);
    let (front_tyre, rear_tyre) = tyres.unwrap_or_else(|| tyre_capacities(c, wheels));
    Limits {
        total,
        front_axle,
        rear_axle,
        front_tyre,
        rear_tyre,
    }
}

/// The front and rear tyres' load capacities.
type TyreCapacities = (Option<TyreCapacity>, Option<TyreCapacity>);

/// The tyres' capacities of `[wheels]`, checked.
fn tyre_capacities(c: &mut Checker, wheels: Option<&WheelsBlock>) -> TyreCapacities {
    (
        wheels.and_then(|w| tyre_capacity(c, "wheels.front_tyre", &w.front_tyre)),
        wheels.and_then(|w| tyre_capacity(c, "wheels.rear_tyre", &w.rear_tyre)),
    )
}

/// The inertia tensor: given, from the parts, or the envelope box.
fn inertia(
    m: &MassBlock,
    parts: Option<MassProperties>,
    envelope: &Envelope,
    assumptions: &mut Vec<String>,
) -> (Matrix3<f64>, InertiaSource) {
    let mut products = Matrix3::zeros();
    if let Some(p) = m.inertia_products_kg_m2 {
        products[(0, 1)] = -p[0];
        products[(1, 0)] = -p[0];
        products[(0, 2)] = -p[1];
        products[(2, 0)] = -p[1];
        products[(1, 2)] = -p[2];
        products[(2, 1)] = -p[2];
    }
    match (m.inertia_kg_m2, parts) {
        (Some(i), _) => (
            Matrix3::from_diagonal(&Vector3::from(i)) + products,
            InertiaSource::Given,
        ),
        (None, Some(p)) => {
            assumptions.push("inertia not given: computed from the parts".into());
            (p.inertia, InertiaSource::Parts)
        }
        (None, None) => {
            assumptions.push("inertia not given: estimated as a uniform box of the envelope".into());
            (
                mass::envelope_box_inertia(m.total_kg, envelope.length, envelope.width, envelope.height),
                InertiaSource::EnvelopeBox,
            )
        }
    }
}

/// What puts a CoG where it cannot stand, for the standing check's messages
/// to name what to change.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Cause {
    /// The tractor file's mass keys.
    TractorFile,
    /// A configuration's loads on the tractor.
    Loads,
}

/// Which way `p` lies outside the polygon `vertices`, from the polygon's
/// nearest point (beyond a corner that is the corner's way, not an edge's):
/// `left`, `right`, `ahead` or `behind`.
fn beyond(vertices: &[Vector2<f64>], p: &Vector2<f64>) -> &'static str {
    let mut out = (f64::INFINITY, Vector2::zeros());
    for (i, a) in vertices.iter().enumerate() {
        let e = vertices[(i + 1) % vertices.len()] - a;
        let s = ((p - a).dot(&e) / e.norm_squared()).clamp(0.0, 1.0);
        let d = p - (a + s * e);
        if d.norm() < out.0 {
            out = (d.norm(), d);
        }
    }
    let d = out.1;
    match (d.y.abs() >= d.x.abs(), d.y > 0.0, d.x > 0.0) {
        (true, true, _) => "left",
        (true, false, _) => "right",
        (false, _, true) => "ahead",
        (false, _, false) => "behind",
    }
}

/// What the loads must change for a CoG `margin` m outside `region` that way
/// (`beyond`'s word).
fn loads_cure(what: &str, margin: f64, side: &str, region: &str) -> String {
    let (at, cure) = match side {
        "left" | "right" => (
            format!("to the {side} of"),
            "move a load nearer the centreline (its cog_m's y nearer 0)",
        ),
        "ahead" => ("ahead of".into(), "move a load back (a smaller cog_m x)"),
        _ => ("behind".into(), "move a load forward (a larger cog_m x)"),
    };
    format!(
        "the loads put {what} {margin:.4} m {at} {region}: the tractor cannot stand on level ground; {cure}, or lighten it (mass_kg)"
    )
}

/// The tractor can stand on level ground: the rear body's CoG inside the
/// envelope and inside the triangle of the rear contacts and the pivot, the
/// whole CoG inside the support polygon. `key` and `value` name the CoG in
/// messages, `cause` what the user changes to move it. `value` is formatted
/// only when there is a problem to report.
pub(crate) fn standing(c: &mut Checker, tractor: &Tractor, key: &str, value: impl std::fmt::Display, cause: Cause) {
    standing_on(c, tractor, &StandingPolygons::of(tractor), key, value, cause);
}

/// The polygons of the standing check: the support polygon of the ground
/// contacts and, with a pivoting front axle, the rear body's triangle (its
/// two rear wheels and the pivot). They depend on the running gear and
/// `[front_axle]` alone, so a study's cases that edit only `[mass]` and
/// `[[parts]]` share them ([`MasslessTables`]).
#[derive(Debug, Clone)]
pub(crate) struct StandingPolygons {
    support: SupportPolygon,
    rear: Option<SupportPolygon>,
}

impl StandingPolygons {
    fn of(tractor: &Tractor) -> StandingPolygons {
        let rear = match (tractor.front_axle, tractor.wheels()) {
            (Some(a), Some(w)) => Some(SupportPolygon::from_points(&[
                Vector2::new(0.0, -0.5 * w.rear_track),
                Vector2::new(0.0, 0.5 * w.rear_track),
                Vector2::new(a.pivot.x, a.pivot.y),
            ])),
            _ => None,
        };
        StandingPolygons {
            support: tractor.support_polygon(),
            rear,
        }
    }
}

/// [`standing`] with the tractor's polygons.
fn standing_on(
    c: &mut Checker,
    tractor: &Tractor,
    polygons: &StandingPolygons,
    key: &str,
    value: impl std::fmt::Display,
    cause: Cause,
) {
    let envelope = &tractor.envelope;
    if let (Some(a), Some(tri)) = (tractor.front_axle, &polygons.rear) {
        // Its CoG alone: the check runs for every tractor (every case of a
        // study), and the rear body's inertia is not needed here.
        let rb_cog = tractor.rear_body_cog();
        if !envelope.contains(&rb_cog, envelope_tolerance(envelope)) {
            // Formatted only here: this check runs for every tractor (every case of a study).
            let rb_cog = format!("rear body CoG [{:.4}, {:.4}, {:.4}]", rb_cog.x, rb_cog.y, rb_cog.z);
            match cause {
                Cause::TractorFile => c.push(
                    "front_axle",
                    rb_cog,
                    "mass.total_kg, mass.cog_m and the front axle's mass_kg and cog_m together put the rear body's CoG outside the envelope",
                ),
                Cause::Loads => c.push(
                    key,
                    format!("{value} ({rb_cog})"),
                    "the loads put the rear body's CoG outside the envelope: the tractor cannot stand on level ground; move a load nearer the middle of the tractor (its cog_m), or lighten it (mass_kg)",
                ),
            }
        } else if a.limit > 0.0 {
            // On level ground the rear body stands on its two rear wheels and the pivot.
            let p = Vector2::new(rb_cog.x, rb_cog.y);
            let margin = tri.signed_distance(&p);
            if margin <= 0.0 {
                c.push(
                    key,
                    format!(
                        "{value} (rear body CoG [{:.4}, {:.4}], {:.4} m outside)",
                        rb_cog.x, rb_cog.y, -margin
                    ),
                    match cause {
                        Cause::TractorFile => "with front_axle.mass_kg and front_axle.cog_m, the rear body's CoG lies outside the triangle of the rear contacts and the pivot: the tractor cannot stand on level ground".into(),
                        Cause::Loads => loads_cure(
                            "the rear body's CoG",
                            -margin,
                            beyond(&tri.vertices, &p),
                            "the triangle of the rear contacts and the front axle's pivot, on which it stands",
                        ),
                    },
                );
            }
        }
    }
    let poly = &polygons.support;
    let p = Vector2::new(tractor.cog.x, tractor.cog.y);
    let margin = poly.signed_distance(&p);
    if margin <= 0.0 {
        c.push(
            key,
            &value,
            match cause {
                Cause::TractorFile => {
                    "the CoG lies outside the support polygon on level ground: the tractor cannot stand".into()
                }
                Cause::Loads => loads_cure(
                    "the CoG",
                    -margin,
                    beyond(&poly.vertices, &p),
                    "the support polygon of its contacts",
                ),
            },
        );
    }
}

/// Every given contact stiffness carries the static load of the heavier
/// wheel of its axle (or the heavier track) on level ground within what the
/// contact can deflect (`plausible::STATIC_DEFLECTION_SHARE`): a tyre's section
/// height, vertically and under a side force equal to the load; a track's
/// lower axle height. Softer contacts put the deflected geometry of the
/// compliant statics and the contact simulations below the ground
/// (docs/methods.md §4, §8, §10; docs/files.md).
pub(crate) fn contact_deflection(c: &mut Checker, t: &Tractor) {
    let weight = t.mass * crate::geometry::STANDARD_GRAVITY;
    let share = plausible::STATIC_DEFLECTION_SHARE;
    let front = t.front_axle_load_fraction().clamp(0.0, 1.0);
    // `per_length`: the contact length a stiffness per unit length acts along (1 for a tyre).
    // The key and the words are formatted only for a problem: this runs for every tractor.
    let mut check = |key: std::fmt::Arguments,
                     k: f64,
                     unit: &str,
                     per_length: f64,
                     load: f64,
                     room: (f64, &str),
                     what: std::fmt::Arguments| {
        let least = load / (share.hi * room.0 * per_length);
        if k < least {
            c.push(
                key.to_string(),
                k,
                format!(
                    "must be at least {least:.0} {unit}: {what} on level ground, {load:.1} N, deflects it by {:.4} m, beyond {} of {:.4} m ({})",
                    load / (k * per_length),
                    room.1,
                    room.0,
                    share.why
                ),
            );
        }
    };
    if let Some(w) = t.wheels() {
        for (end, tyre, axle, track) in [
            ("rear", &w.rear_tyre, 1.0 - front, w.rear_track),
            ("front", &w.front_tyre, front, w.front_track),
        ] {
            let load = weight * axle * (0.5 + t.cog.y.abs() / track).min(1.0);
            let room = (
                (0.85 * tyre.width).min(0.5 * tyre.radius),
                "its section height (0.85 × width_m, at most half radius_m)",
            );
            if let Some(k) = tyre.vertical_stiffness {
                check(
                    format_args!("wheels.{end}_tyre.vertical_stiffness_n_per_m"),
                    k,
                    "N/m",
                    1.0,
                    load,
                    room,
                    format_args!("the static load of the heavier {end} wheel"),
                );
            }
            if let Some(k) = tyre.lateral_stiffness {
                check(
                    format_args!("wheels.{end}_tyre.lateral_stiffness_n_per_m"),
                    k,
                    "N/m",
                    1.0,
                    load,
                    room,
                    format_args!("a side force equal to the static load of the heavier {end} wheel"),
                );
            }
        }
    }
    if let Some(tr) = t.tracks() {
        if let Some(k) = tr.stiffness_per_length {
            let load = weight * (0.5 + t.cog.y.abs() / tr.gauge).min(1.0);
            let room = (
                tr.sprocket_height.min(tr.idler_height),
                "its lower axle height (sprocket_height_m, idler_height_m)",
            );
            check(
                format_args!("tracks.stiffness_n_per_m2"),
                k,
                "N/m²",
                tr.contact_length,
                load,
                room,
                format_args!("the static load of the heavier track along contact_length_m"),
            );
        }
    }
}

/// A tyre (inline table of `[wheels]`).
fn tyre_block(c: &mut Checker, key: &str, t: &TyreBlock, assumptions: &mut Vec<String>) -> Tyre {
    c.positive(format_args!("{key}.radius_m"), t.radius_m);
    c.positive(format_args!("{key}.width_m"), t.width_m);
    let opt_pos = |c: &mut Checker, name: &str, v: Option<f64>| {
        if let Some(v) = v {
            c.positive(format_args!("{key}.{name}"), v);
        }
    };
    opt_pos(c, "vertical_stiffness_n_per_m", t.vertical_stiffness_n_per_m);
    opt_pos(c, "lateral_stiffness_n_per_m", t.lateral_stiffness_n_per_m);
    opt_pos(c, "cornering_stiffness_per_rad", t.cornering_stiffness_per_rad);
    if let Some(d) = t.vertical_damping_n_s_per_m {
        c.non_negative(format_args!("{key}.vertical_damping_n_s_per_m"), d);
    }
    if let Some(mu) = t.friction {
        if c.positive(format_args!("{key}.friction"), mu) && mu > 3.0 {
            c.push(
                format!("{key}.friction"),
                mu,
                "must be at most 3 (no tyre–ground pair has more)",
            );
        }
    }
    let rolling = match t.rolling_radius_m {
        Some(r) => {
            if c.positive(format_args!("{key}.rolling_radius_m"), r) && r > t.radius_m {
                c.push(
                    format!("{key}.rolling_radius_m"),
                    r,
                    format!("must not exceed {key}.radius_m = {}", t.radius_m),
                );
            }
            r
        }
        None => {
            let _ = assumptions;
            t.radius_m
        }
    };
    Tyre {
        radius: t.radius_m,
        width: t.width_m,
        vertical_stiffness: t.vertical_stiffness_n_per_m,
        vertical_damping: t.vertical_damping_n_s_per_m,
        lateral_stiffness: t.lateral_stiffness_n_per_m,
        friction: t.friction,
        cornering_stiffness: t.cornering_stiffness_per_rad,
        rolling_radius: rolling,
    }
}

/// `[wheels]` with its two tyres.
fn wheels_block(c: &mut Checker, w: &WheelsBlock, assumptions: &mut Vec<String>) -> Option<Wheels> {
    let ok = c.positive("wheels.wheelbase_m", w.wheelbase_m)
        & c.positive("wheels.front_track_m", w.front_track_m)
        & c.positive("wheels.rear_track_m", w.rear_track_m);
    let front_tyre = tyre_block(c, "wheels.front_tyre", &w.front_tyre, assumptions);
    let rear_tyre = tyre_block(c, "wheels.rear_tyre", &w.rear_tyre, assumptions);
    if let Some(m) = w.rear_wheels_mass_kg {
        c.non_negative("wheels.rear_wheels_mass_kg", m);
    }
    let max_steer = match w.max_steer_angle_deg {
        Some(a) => {
            if c.finite("wheels.max_steer_angle_deg", a) && !(a > 0.0 && a < 90.0) {
                c.push("wheels.max_steer_angle_deg", a, "must lie between 0 and 90 (exclusive)");
            }
            deg(a)
        }
        None => DEFAULT_MAX_STEER,
    };
    ok.then_some(Wheels {
        wheelbase: w.wheelbase_m,
        front_track: w.front_track_m,
        rear_track: w.rear_track_m,
        front_tyre,
        rear_tyre,
        rear_wheels_mass: w.rear_wheels_mass_kg,
        max_steer,
    })
}

/// `[tracks]`.
fn tracks_block(c: &mut Checker, t: &TracksBlock, e: &EnvelopeBlock) -> Option<Tracks> {
    let ok = c.positive("tracks.gauge_m", t.gauge_m)
        & c.positive("tracks.contact_length_m", t.contact_length_m)
        & c.positive("tracks.shoe_width_m", t.shoe_width_m)
        & c.positive("tracks.sprocket_height_m", t.sprocket_height_m)
        & c.positive("tracks.idler_height_m", t.idler_height_m);
    if ok && t.shoe_width_m >= t.gauge_m {
        c.push(
            "tracks.shoe_width_m",
            t.shoe_width_m,
            format!(
                "must be less than tracks.gauge_m = {} (the tracks would overlap)",
                t.gauge_m
            ),
        );
    }
    for (k, v) in [
        ("tracks.sprocket_height_m", t.sprocket_height_m),
        ("tracks.idler_height_m", t.idler_height_m),
    ] {
        if v > e.height_m {
            c.push(k, v, "must be below envelope.height_m");
        }
    }
    if let Some(k) = t.stiffness_n_per_m2 {
        c.positive("tracks.stiffness_n_per_m2", k);
    }
    if let Some(d) = t.damping_n_s_per_m2 {
        c.non_negative("tracks.damping_n_s_per_m2", d);
    }
    if let Some(mu) = t.friction {
        if c.positive("tracks.friction", mu) && mu > 3.0 {
            c.push("tracks.friction", mu, "must be at most 3");
        }
    }
    ok.then_some(Tracks {
        gauge: t.gauge_m,
        contact_length: t.contact_length_m,
        shoe_width: t.shoe_width_m,
        sprocket_height: t.sprocket_height_m,
        idler_height: t.idler_height_m,
        stiffness_per_length: t.stiffness_n_per_m2,
        damping_per_length: t.damping_n_s_per_m2,
        friction: t.friction,
    })
}

/// `[measured]`.
fn measured_block(c: &mut Checker, m: Option<&MeasuredBlock>) -> Measured {
    let Some(m) = m else {
        return Measured::default();
    };
    let angle = |c: &mut Checker, key: &str, v: Option<f64>| {
        v.map(|v| {
            c.in_range(format_args!("measured.{key}"), v, 0.0, 90.0);
            deg(v)
        })
    };
    let pos = |c: &mut Checker, key: &str, v: Option<f64>| {
        v.inspect(|&v| {
            c.positive(format_args!("measured.{key}"), v);
        })
    };
    let fraction = m.front_axle_load_fraction.inspect(|&v| {
        if c.finite("measured.front_axle_load_fraction", v) && !(v > 0.0 && v < 1.0) {
            c.push(
                "measured.front_axle_load_fraction",
                v,
                "must lie between 0 and 1 (exclusive)",
            );
        }
    });
    Measured {
        falling_angle: angle(
            c,
            "static_sidelong_falling_angle_deg",
            m.static_sidelong_falling_angle_deg,
        ),
        falling_angle_std: angle(
            c,
            "static_sidelong_falling_angle_std_deg",
            m.static_sidelong_falling_angle_std_deg,
        ),
        falling_side: m.falling_side,
        rear_lift_angle: angle(c, "upslope_rear_lift_angle_deg", m.upslope_rear_lift_angle_deg),
        front_lift_angle: angle(c, "upslope_front_lift_angle_deg", m.upslope_front_lift_angle_deg),
        front_axle_load_fraction: fraction,
        front_axle_load: pos(c, "front_axle_load_n", m.front_axle_load_n),
        rear_axle_load: pos(c, "rear_axle_load_n", m.rear_axle_load_n),
        minimum_turning_radius: pos(c, "minimum_turning_radius_m", m.minimum_turning_radius_m),
        reference_simulation_falling_angle: angle(
            c,
            "reference_simulation_falling_angle_deg",
            m.reference_simulation_falling_angle_deg,
        ),
        reference_simulation_turning_radius: pos(
            c,
            "reference_simulation_turning_radius_m",
            m.reference_simulation_turning_radius_m,
        ),
        note: m.note.clone(),
    }
}

/// `[[parts]]`: validate each part, solve the ballast, and check the totals
/// against `[mass]`. Returns the parts, the ballast solution and the total
/// mass properties of the parts (with the ballast), if any parts were given.
fn parts_list(
    c: &mut Checker,
    parts: &[PartBlock],
    total: f64,
    cog: &Vector3<f64>,
    env: &Envelope,
) -> (Vec<Part>, Option<BallastSolution>, Option<MassProperties>) {
    if parts.is_empty() {
        return (Vec::new(), None, None);
    }
    let mut out = Vec::new();
    let mut ballast_index = None;
    for (i, p) in parts.iter().enumerate() {
        if p.ballast {
            if ballast_index.is_some() {
                c.push(
                    format!("parts[{i}].ballast"),
                    "true",
                    "only one part may be the ballast",
                );
            }
            ballast_index = Some(i);
        }
        out.push(part(c, &format!("parts[{i}]"), p));
    }
    if !c.is_ok() {
        return (out, None, None);
    }
    let fixed: Vec<MassProperties> = out.iter().filter(|p| !p.ballast).map(|p| p.mass_properties()).collect();
    let fixed_total = MassProperties::sum(fixed.iter());
    let ballast = match ballast_index {
        Some(bi) => solved_ballast(c, bi, &mut out, &fixed_total, total, cog, env),
        None => {
            parts_match_mass(c, &fixed_total, total, cog, env);
            None
        }
    };
    let all: Vec<MassProperties> = out.iter().map(|p| p.mass_properties()).collect();
    let props = MassProperties::sum(all.iter());
    (out, ballast, Some(props))
}

/// One part: its solid, infill, density, mass and centre.
fn part(c: &mut Checker, key: &str, p: &PartBlock) -> Part {
    let solid = part_solid(c, key, p);
    let infill = match p.infill {
        Some(f) => {
            if c.finite(format_args!("{key}.infill"), f) && !(f > 0.0 && f <= 1.0) {
                c.push(format!("{key}.infill"), f, "must lie in (0, 1]");
            }
            f
        }
        None => 1.0,
    };
    let density = part_density(c, key, p);
    let mass = part_mass(c, key, p, &solid, density, infill);
    let centre = match p.centre_m {
        Some(cm) => {
            c.finite_vec(&format!("{key}.centre_m"), &cm);
            Vector3::from(cm)
        }
        None => {
            if !p.ballast {
                c.push(
                    format!("{key}.centre_m"),
                    "(missing)",
                    "required for every part except the ballast",
                );
            }
            Vector3::zeros()
        }
    };
    Part {
        name: p.name.clone(),
        solid,
        centre,
        mass,
        density,
        infill,
        ballast: p.ballast,
    }
}

/// The part's shape and the dimensions it requires.
fn part_solid(c: &mut Checker, key: &str, p: &PartBlock) -> Solid {
    let dim = |c: &mut Checker, name: &str, v: Option<f64>| -> f64 {
        match v {
            Some(v) => {
                c.positive(format_args!("{key}.{name}"), v);
                v
            }
            None => {
                c.push(
                    format!("{key}.{name}"),
                    "(missing)",
                    format!("required for shape = \"{:?}\"", p.shape).to_lowercase(),
                );
                1.0
            }
        }
    };
    match p.shape {
        PartShape::Box => match p.size_m {
            Some(s) => {
                for (j, v) in s.iter().enumerate() {
                    c.positive(format_args!("{key}.size_m[{j}]"), *v);
                }
                Solid::Box(Vector3::from(s))
            }
            None => {
                c.push(format!("{key}.size_m"), "(missing)", "required for shape = \"box\"");
                Solid::Point
            }
        },
        PartShape::Cylinder => {
            let radius = dim(c, "radius_m", p.radius_m);
            let length = dim(c, "length_m", p.length_m);
            let axis = match p.axis {
                Some(PartAxis::X) => 0,
                Some(PartAxis::Y) => 1,
                Some(PartAxis::Z) => 2,
                None => {
                    c.push(
                        format!("{key}.axis"),
                        "(missing)",
                        "required for shape = \"cylinder\" (x, y or z)",
                    );
                    0
                }
            };
            Solid::Cylinder { radius, length, axis }
        }
        PartShape::Sphere => Solid::Sphere(dim(c, "radius_m", p.radius_m)),
        PartShape::Point => Solid::Point,
    }
}

/// The density of a named material or `density_kg_m3`, if either is given.
fn part_density(c: &mut Checker, key: &str, p: &PartBlock) -> Option<f64> {
    match (&p.material, p.density_kg_m3) {
        (Some(_), Some(_)) => {
            c.push(
                format!("{key}.density_kg_m3"),
                "(given with material)",
                "give either material or density_kg_m3, not both",
            );
            None
        }
        (Some(name), None) => match mass::material_density(name) {
            Some(d) => Some(d),
            None => {
                let names: Vec<&str> = mass::MATERIALS.iter().map(|(n, _)| *n).collect();
                c.push(
                    format!("{key}.material"),
                    format!("{name:?}"),
                    format!("must be one of {}", names.join(", ")),
                );
                None
            }
        },
        (None, Some(d)) => {
            c.positive(format_args!("{key}.density_kg_m3"), d);
            Some(d)
        }
        (None, None) => None,
    }
}

/// The part's mass: given, or density × infill × volume.
fn part_mass(c: &mut Checker, key: &str, p: &PartBlock, solid: &Solid, density: Option<f64>, infill: f64) -> f64 {
    match (p.mass_kg, density) {
        (Some(m), None) => {
            c.positive(format_args!("{key}.mass_kg"), m);
            m
        }
        (Some(_), Some(_)) => {
            c.push(
                format!("{key}.mass_kg"),
                "(given with a material or density)",
                "give either mass_kg or a material/density, not both",
            );
            0.0
        }
        (None, Some(d)) => {
            if matches!(solid, Solid::Point) {
                c.push(
                    format!("{key}.material"),
                    "(point)",
                    "a point part needs mass_kg, not a density",
                );
            }
            d * infill * solid.volume()
        }
        (None, None) => {
            if !p.ballast {
                c.push(
                    format!("{key}.mass_kg"),
                    "(missing)",
                    "give mass_kg, material or density_kg_m3",
                );
            }
            0.0
        }
    }
}

/// Solve the ballast part `bi` so that the parts give `[mass]`; it must lie inside the envelope.
fn solved_ballast(
    c: &mut Checker,
    bi: usize,
    parts: &mut [Part],
    fixed_total: &MassProperties,
    total: f64,
    cog: &Vector3<f64>,
    env: &Envelope,
) -> Option<BallastSolution> {
    match mass::solve_ballast(fixed_total, total, cog) {
        Some(b) => {
            if !env.contains(&b.centre, envelope_tolerance(env)) {
                c.push(
                    format!("parts[{bi}]"),
                    format!(
                        "solved ballast centre [{:.4}, {:.4}, {:.4}] m",
                        b.centre.x, b.centre.y, b.centre.z
                    ),
                    "the ballast needed to match mass.cog_m lies outside the envelope: the parts cannot give this CoG",
                );
            }
            parts[bi].mass = b.mass;
            parts[bi].centre = b.centre;
            Some(b)
        }
        None => {
            c.push(
                format!("parts[{bi}]"),
                format!("parts without ballast weigh {:.6} kg", fixed_total.mass),
                format!("the other parts must weigh less than mass.total_kg = {total} so that a ballast can be solved"),
            );
            None
        }
    }
}

/// Without a ballast the parts must reproduce `[mass]`: 1 % of the mass, 1 % of the length for the CoG.
fn parts_match_mass(c: &mut Checker, fixed_total: &MassProperties, total: f64, cog: &Vector3<f64>, env: &Envelope) {
    if (fixed_total.mass - total).abs() > 0.01 * total {
        c.push(
            "parts",
            format!("total {:.6} kg", fixed_total.mass),
            format!("the parts must add up to mass.total_kg = {total} within 1 % (or mark one part ballast = true)"),
        );
    } else if (fixed_total.cog - cog).norm() > 0.01 * env.length {
        c.push(
            "parts",
            format!(
                "CoG [{:.4}, {:.4}, {:.4}] m",
                fixed_total.cog.x, fixed_total.cog.y, fixed_total.cog.z
            ),
            "the parts' CoG must match mass.cog_m within 1 % of the length (or mark one part ballast = true)",
        );
    }
}
