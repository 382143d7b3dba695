//! Weighing records (`overturn.weighing.v1`): the measurements from which the
//! centre of gravity is found (ISO 789-6 style, docs/methods.md §2).
//!
//! ```toml
//! schema = "overturn.weighing.v1"
//! name = "Reference 4WD, weighbridge"
//! kind = "wheeled"
//! total_weight_n = 46300.0
//! scale_accuracy_n = 20.0      # standard uncertainty of every force reading
//! length_accuracy_m = 0.002    # of every measured length
//! angle_accuracy_deg = 0.1     # of every measured angle
//!
//! [reference]
//! support_spacing_m = 2.30     # wheelbase, or knife-edge spacing
//! rear_wheel_radius_m = 0.80   # static loaded radii (wheeled, for lifted weighings)
//! front_wheel_radius_m = 0.58
//! lateral_spacing_m = 1.90     # track (wheeled) or gauge (tracked)
//!
//! [level]
//! front_reaction_n = 21250.0   # the tractor's share at the front support
//! right_reaction_n = 23300.0   # the right-hand wheels or track
//!
//! [[lifted]]
//! end = "front"                # the lifted end
//! angle_deg = 22.0
//! support_reaction_n = 28750.0 # reaction of the end that stays on the scale
//! ```

use nalgebra::Vector2;
use serde::Deserialize;

use crate::error::{parse_toml_schema, Checker, ModelError};
use crate::file::TractorKind;
use crate::plausible;

/// The schema tag every weighing file must carry.
pub const WEIGHING_SCHEMA: &str = "overturn.weighing.v1";

/// A whole weighing file, as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WeighingFile {
    /// Must be `overturn.weighing.v1`.
    pub schema: String,
    /// Name of the record.
    pub name: String,
    /// `wheeled` or `tracked`.
    pub kind: TractorKind,
    /// Free text.
    #[serde(default)]
    pub source: Option<String>,
    /// Total weight of the tractor, N.
    pub total_weight_n: f64,
    /// Standard uncertainty of every force reading, N. Default 0.
    #[serde(default)]
    pub scale_accuracy_n: f64,
    /// Standard uncertainty of every measured length, m. Default 0.
    #[serde(default)]
    pub length_accuracy_m: f64,
    /// Standard uncertainty of every measured angle, degrees. Default 0.
    #[serde(default)]
    pub angle_accuracy_deg: f64,
    /// Reference distances.
    pub reference: ReferenceBlock,
    /// The tractor level.
    pub level: LevelBlock,
    /// Any number of lifted attitudes.
    #[serde(default)]
    pub lifted: Vec<LiftedBlock>,
}

/// `[reference]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceBlock {
    /// Distance between the front and rear supports (wheelbase or knife edges), m.
    pub support_spacing_m: f64,
    /// x of the rear support in vehicle axes, m. Default 0.
    #[serde(default)]
    pub rear_support_x_m: f64,
    /// Static loaded radius of the rear wheels, m (wheeled, lifted weighings).
    #[serde(default)]
    pub rear_wheel_radius_m: Option<f64>,
    /// Static loaded radius of the front wheels, m.
    #[serde(default)]
    pub front_wheel_radius_m: Option<f64>,
    /// Lateral distance between the left and right supports (track or gauge), m.
    #[serde(default)]
    pub lateral_spacing_m: Option<f64>,
    /// Front track, m (with `level.wheel_loads_n`).
    #[serde(default)]
    pub front_track_m: Option<f64>,
    /// Rear track, m (with `level.wheel_loads_n`).
    #[serde(default)]
    pub rear_track_m: Option<f64>,
}

/// `[level]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LevelBlock {
    /// Reading at the front support, N.
    #[serde(default)]
    pub front_reaction_n: Option<f64>,
    /// Reading of the front deck and knife edge alone, subtracted, N. Default 0.
    #[serde(default)]
    pub front_tare_n: f64,
    /// Reading under the right-hand wheels or track, N.
    #[serde(default)]
    pub right_reaction_n: Option<f64>,
    /// Tare subtracted from `right_reaction_n`, N. Default 0.
    #[serde(default)]
    pub right_tare_n: f64,
    /// The four wheel loads instead (wheeled).
    #[serde(default)]
    pub wheel_loads_n: Option<WheelLoads>,
}

/// Four wheel loads, N.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelLoads {
    /// Front left, N.
    pub front_left: f64,
    /// Front right, N.
    pub front_right: f64,
    /// Rear left, N.
    pub rear_left: f64,
    /// Rear right, N.
    pub rear_right: f64,
}

/// Which end was lifted.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LiftedEnd {
    /// Front end up, rear on the scale.
    Front,
    /// Rear end up, front on the scale.
    Rear,
}

/// One `[[lifted]]` weighing.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LiftedBlock {
    /// The lifted end.
    pub end: LiftedEnd,
    /// Angle of the vehicle x axis to the horizontal, degrees (1 to 80; the standard uses 20 to 25).
    pub angle_deg: f64,
    /// Reading of the support that stays on the scale, N.
    pub support_reaction_n: f64,
    /// Tare subtracted from it, N. Default 0.
    #[serde(default)]
    pub support_tare_n: f64,
    /// Support point `[x, z]` in vehicle axes, m. Default (wheeled): the axle centre
    /// of the axle on the scale. Required for a tracked tractor (the knife edge).
    #[serde(default, deserialize_with = "crate::exact::option")]
    pub support_point_m: Option<[f64; 2]>,
    /// Point where the lifting force acts `[x, z]`, m. Default (wheeled): the other
    /// axle centre. Required for a tracked tractor unless `horizontal_distance_m` is given.
    #[serde(default, deserialize_with = "crate::exact::option")]
    pub lift_point_m: Option<[f64; 2]>,
    /// Measured horizontal distance between the lifting point and the support, m
    /// (the d₁, d₂ of Yang et al. 2024). Default: computed from the two points and the angle.
    #[serde(default)]
    pub horizontal_distance_m: Option<f64>,
}

/// A validated weighing record in SI units (net readings, tares removed).
#[derive(Debug, Clone, PartialEq)]
pub struct WeighingRecord {
    /// Name.
    pub name: String,
    /// Tractor kind.
    pub kind: TractorKind,
    /// Total weight, N.
    pub total_weight: f64,
    /// x of the rear support, m.
    pub rear_support_x: f64,
    /// Support spacing, m.
    pub support_spacing: f64,
    /// Tractor's net share at the front support with the tractor level, N.
    pub level_front: Option<f64>,
    /// Lateral weighing.
    pub lateral: Option<LateralWeighing>,
    /// Lifted attitudes.
    pub lifted: Vec<LiftedWeighing>,
    /// Standard uncertainties.
    pub accuracy: Accuracy,
}

/// Standard uncertainties of the readings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accuracy {
    /// Each force, N.
    pub force: f64,
    /// Each length, m.
    pub length: f64,
    /// Each angle, rad.
    pub angle: f64,
}

/// Lateral position data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LateralWeighing {
    /// Right-hand reaction `F₅` over the spacing `d_t` (Yang et al. 2024, eqs 10–11).
    RightReaction {
        /// Net reading, N.
        right: f64,
        /// Spacing, m.
        spacing: f64,
    },
    /// Four wheel loads and the two tracks.
    WheelLoads {
        /// Loads, N.
        loads: [f64; 4],
        /// Front track, m.
        front_track: f64,
        /// Rear track, m.
        rear_track: f64,
    },
}

/// A lifted attitude, SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftedWeighing {
    /// Lifted end.
    pub end: LiftedEnd,
    /// Angle of the x axis to the horizontal, rad (positive).
    pub angle: f64,
    /// Net reading of the support on the scale, N.
    pub support_reaction: f64,
    /// Support point `[x, z]`, m.
    pub support_point: Vector2<f64>,
    /// Horizontal distance from the support to the lifting point, m (positive).
    pub horizontal_distance: HorizontalDistance,
}

/// How the lever arm of the lifting force is known.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HorizontalDistance {
    /// Measured directly, m.
    Measured(f64),
    /// From the lifting point `[x, z]` in vehicle axes and the angle.
    FromPoint(Vector2<f64>),
}

impl WeighingRecord {
    /// Parse and validate a weighing file.
    pub fn from_toml_str(text: &str, what: &str) -> Result<WeighingRecord, ModelError> {
        let f: WeighingFile = parse_toml_schema(text, what, WEIGHING_SCHEMA)?;
        WeighingRecord::from_file(&f)
    }

    /// Validate a parsed weighing file.
    pub fn from_file(f: &WeighingFile) -> Result<WeighingRecord, ModelError> {
        let mut c = Checker::new();
        c.schema(&f.schema, WEIGHING_SCHEMA);
        c.positive("total_weight_n", f.total_weight_n);
        c.non_negative("scale_accuracy_n", f.scale_accuracy_n);
        c.non_negative("length_accuracy_m", f.length_accuracy_m);
        c.non_negative("angle_accuracy_deg", f.angle_accuracy_deg);
        let r = &f.reference;
        length(&mut c, "reference.support_spacing_m", r.support_spacing_m);
        coordinates(&mut c, "reference.rear_support_x_m", &[r.rear_support_x_m]);
        let w = f.total_weight_n;
        let level_front = level_front(&mut c, f);
        let lateral = lateral_weighing(&mut c, f);
        let level_front = match (level_front, &lateral) {
            (None, Some(LateralWeighing::WheelLoads { loads, .. })) => Some(loads[0] + loads[1]),
            (v, _) => v,
        };
        let lifted: Vec<LiftedWeighing> = f
            .lifted
            .iter()
            .enumerate()
            .map(|(i, b)| lifted_weighing(&mut c, f, i, b))
            .collect();
        if let (Some(rr), Some(rf)) = (r.rear_wheel_radius_m, r.front_wheel_radius_m) {
            if rr + rf >= r.support_spacing_m && rr > 0.0 && rf > 0.0 {
                c.push(
                    "reference.rear_wheel_radius_m",
                    rr,
                    format!(
                        "with reference.front_wheel_radius_m = {rf} must be less than reference.support_spacing_m = {} (the wheels would overlap)",
                        r.support_spacing_m
                    ),
                );
            }
        }
        let lines = usize::from(level_front.is_some()) + lifted.len();
        if lines < 2 {
            c.push(
                "lifted",
                format!("{} lifted weighing(s)", lifted.len()),
                "the height needs at least two independent lines: the level weighing and one lifted weighing, or two lifted weighings",
            );
        }
        c.finish()?;
        Ok(WeighingRecord {
            name: f.name.clone(),
            kind: f.kind,
            total_weight: w,
            rear_support_x: r.rear_support_x_m,
            support_spacing: r.support_spacing_m,
            level_front,
            lateral,
            lifted,
            accuracy: Accuracy {
                force: f.scale_accuracy_n,
                length: f.length_accuracy_m,
                angle: f.angle_accuracy_deg.to_radians(),
            },
        })
    }
}

/// `[level]`: the front axle's net reaction, N.
fn level_front(c: &mut Checker, f: &WeighingFile) -> Option<f64> {
    let w = f.total_weight_n;
    let l = &f.level;
    let level_front = l.front_reaction_n.map(|v| {
        c.finite("level.front_reaction_n", v);
        c.finite("level.front_tare_n", l.front_tare_n);
        let net = v - l.front_tare_n;
        if !(net > 0.0 && net < w) {
            c.push(
                "level.front_reaction_n",
                v,
                format!(
                    "minus level.front_tare_n ({}) must lie between 0 and total_weight_n = {w}",
                    l.front_tare_n
                ),
            );
        }
        net
    });
    if l.front_reaction_n.is_some() && l.wheel_loads_n.is_some() {
        c.push(
            "level.front_reaction_n",
            "(given with wheel_loads_n)",
            "give the front reaction or the four wheel loads, not both (the wheel loads already give the front axle load)",
        );
    }
    level_front
}

/// A length of the weighing, m: greater than zero and within
/// [`plausible::WEIGHING_LENGTH`].
fn length(c: &mut Checker, key: impl std::fmt::Display, v: f64) -> bool {
    let key = key.to_string();
    c.positive(&key, v) && c.plausible(&key, v, &plausible::WEIGHING_LENGTH)
}

/// Each coordinate of a point of the weighing, m: finite and within
/// [`plausible::WEIGHING_LENGTH`] in magnitude.
fn coordinates(c: &mut Checker, key: &str, p: &[f64]) -> bool {
    if !c.finite_vec(key, p) {
        return false;
    }
    let r = plausible::WEIGHING_LENGTH;
    let mut ok = true;
    for (i, v) in p.iter().enumerate() {
        if v.abs() > r.hi {
            let at = if p.len() > 1 {
                format!("{key}[{i}]")
            } else {
                key.to_string()
            };
            c.push(
                at,
                v,
                format!("must lie between -{} and {} {} ({})", r.hi, r.hi, r.unit, r.why),
            );
            ok = false;
        }
    }
    ok
}

/// `[level]`: the lateral weighing (a right reaction or four wheel loads).
fn lateral_weighing(c: &mut Checker, f: &WeighingFile) -> Option<LateralWeighing> {
    let w = f.total_weight_n;
    let l = &f.level;
    let r = &f.reference;
    match (l.right_reaction_n, &l.wheel_loads_n) {
        (Some(_), Some(_)) => {
            c.push(
                "level.wheel_loads_n",
                "(given with right_reaction_n)",
                "give either right_reaction_n or wheel_loads_n",
            );
            None
        }
        (Some(v), None) => {
            let net = v - l.right_tare_n;
            if c.finite("level.right_reaction_n", v) && !(net > 0.0 && net < w) {
                c.push(
                    "level.right_reaction_n",
                    v,
                    format!("minus level.right_tare_n must lie between 0 and total_weight_n = {w}"),
                );
            }
            match r.lateral_spacing_m {
                Some(s) => {
                    length(c, "reference.lateral_spacing_m", s);
                    Some(LateralWeighing::RightReaction { right: net, spacing: s })
                }
                None => {
                    c.push(
                        "reference.lateral_spacing_m",
                        "(missing)",
                        "required with level.right_reaction_n",
                    );
                    None
                }
            }
        }
        (None, Some(wl)) => {
            if f.kind != TractorKind::Wheeled {
                c.push("level.wheel_loads_n", "(given)", "wheel loads need kind = \"wheeled\"");
            }
            let loads = [wl.front_left, wl.front_right, wl.rear_left, wl.rear_right];
            for (k, v) in ["front_left", "front_right", "rear_left", "rear_right"]
                .iter()
                .zip(loads)
            {
                c.positive(format_args!("level.wheel_loads_n.{k}"), v);
            }
            let sum: f64 = loads.iter().sum();
            // The four readings must add up to the total within 4 standard uncertainties (2 N floor).
            let tol = (4.0 * 2.0 * f.scale_accuracy_n).max(2.0).max(1e-3 * w);
            if (sum - w).abs() > tol {
                c.push(
                    "level.wheel_loads_n",
                    format!("sum {sum}"),
                    format!("must add up to total_weight_n = {w} (within {tol:.3} N)"),
                );
            }
            match (r.front_track_m, r.rear_track_m) {
                (Some(ft), Some(rt)) => {
                    length(c, "reference.front_track_m", ft);
                    length(c, "reference.rear_track_m", rt);
                    Some(LateralWeighing::WheelLoads {
                        loads,
                        front_track: ft,
                        rear_track: rt,
                    })
                }
                _ => {
                    c.push(
                        "reference.front_track_m",
                        "(missing)",
                        "reference.front_track_m and rear_track_m are required with wheel_loads_n",
                    );
                    None
                }
            }
        }
        (None, None) => None,
    }
}

/// `[[lifted]]` entry `i`.
fn lifted_weighing(c: &mut Checker, f: &WeighingFile, i: usize, b: &LiftedBlock) -> LiftedWeighing {
    let w = f.total_weight_n;
    let r = &f.reference;
    let key = format!("lifted[{i}]");
    if c.finite(format_args!("{key}.angle_deg"), b.angle_deg) && !(b.angle_deg > 1.0 && b.angle_deg < 80.0) {
        c.push(
            format!("{key}.angle_deg"),
            b.angle_deg,
            "must lie between 1 and 80 degrees (the standard uses 20–25)",
        );
    }
    let net = b.support_reaction_n - b.support_tare_n;
    if c.finite(format_args!("{key}.support_reaction_n"), b.support_reaction_n) && !(net > 0.0 && net < w) {
        c.push(
            format!("{key}.support_reaction_n"),
            b.support_reaction_n,
            format!("minus support_tare_n must lie between 0 and total_weight_n = {w}"),
        );
    }
    let (rear_x, front_x) = (r.rear_support_x_m, r.rear_support_x_m + r.support_spacing_m);
    let radius = |c: &mut Checker, name: &str, v: Option<f64>| -> Option<f64> {
        match v {
            Some(v) => length(c, format_args!("reference.{name}"), v).then_some(v),
            None => {
                c.push(
                    format!("reference.{name}"),
                    "(missing)",
                    format!("required for {key} when its support or lifting point is not given"),
                );
                None
            }
        }
    };
    let axle = |c: &mut Checker, end: LiftedEnd| -> Vector2<f64> {
        match end {
            LiftedEnd::Front => Vector2::new(
                front_x,
                radius(c, "front_wheel_radius_m", r.front_wheel_radius_m).unwrap_or(0.0),
            ),
            LiftedEnd::Rear => Vector2::new(
                rear_x,
                radius(c, "rear_wheel_radius_m", r.rear_wheel_radius_m).unwrap_or(0.0),
            ),
        }
    };
    let staying = match b.end {
        LiftedEnd::Front => LiftedEnd::Rear,
        LiftedEnd::Rear => LiftedEnd::Front,
    };
    let support_point = match (b.support_point_m, f.kind) {
        (Some(p), _) => {
            coordinates(c, &format!("{key}.support_point_m"), &p);
            Vector2::from(p)
        }
        (None, TractorKind::Wheeled) => axle(c, staying),
        (None, TractorKind::Tracked) => {
            c.push(
                format!("{key}.support_point_m"),
                "(missing)",
                "required for a tracked tractor (the knife edge position)",
            );
            Vector2::zeros()
        }
    };
    let horizontal_distance = match (b.horizontal_distance_m, b.lift_point_m, f.kind) {
        (Some(d), _, _) => {
            length(c, format_args!("{key}.horizontal_distance_m"), d);
            HorizontalDistance::Measured(d)
        }
        (None, Some(p), _) => {
            coordinates(c, &format!("{key}.lift_point_m"), &p);
            HorizontalDistance::FromPoint(Vector2::from(p))
        }
        (None, None, TractorKind::Wheeled) => HorizontalDistance::FromPoint(axle(c, b.end)),
        (None, None, TractorKind::Tracked) => {
            c.push(
                format!("{key}.lift_point_m"),
                "(missing)",
                "give lift_point_m or horizontal_distance_m for a tracked tractor",
            );
            HorizontalDistance::Measured(1.0)
        }
    };
    LiftedWeighing {
        end: b.end,
        angle: b.angle_deg.to_radians(),
        support_reaction: net,
        support_point,
        horizontal_distance,
    }
}
