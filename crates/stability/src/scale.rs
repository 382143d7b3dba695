//! Scale models (docs/methods.md §7; Jang et al. 2022).
//!
//! Scaling every length by 1/n keeps every tipping angle of §2.2 unchanged,
//! and masses scale by 1/n³ for the same materials. A miniature printed in one
//! material does not keep the mass distribution, so a ballast (mass and
//! position) is solved that puts its CoG at the scaled position; the expected
//! angles and weight distribution are those of the full-size tractor, and a
//! measured miniature is compared with them.

use nalgebra::Vector3;
use overturn_model::mass::{material_density, solve_ballast, MassProperties};
use overturn_model::Tractor;

use crate::general::GeneralOptions;
use crate::StabilityError;

/// What the miniature is made of.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelMaterial {
    /// Density of the printing material, kg/m³.
    pub density: f64,
    /// Infill (solid fraction), 0–1.
    pub infill: f64,
}

impl ModelMaterial {
    /// A named material (see `overturn_model::mass::MATERIALS`) with an infill.
    pub fn named(name: &str, infill: f64) -> Result<ModelMaterial, StabilityError> {
        let density = material_density(name).ok_or_else(|| StabilityError::InvalidOption {
            option: "scale.material".into(),
            value: name.into(),
            constraint: format!(
                "must be one of {}",
                overturn_model::mass::MATERIALS
                    .iter()
                    .map(|(n, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        })?;
        ModelMaterial::new(density, infill)
    }

    /// A material from its density and infill.
    pub fn new(density: f64, infill: f64) -> Result<ModelMaterial, StabilityError> {
        if !(density > 0.0 && density.is_finite()) {
            return Err(StabilityError::InvalidOption {
                option: "scale.density".into(),
                value: format!("{density}"),
                constraint: "must be a positive density in kg/m³".into(),
            });
        }
        if !(infill > 0.0 && infill <= 1.0) {
            return Err(StabilityError::InvalidOption {
                option: "scale.infill".into(),
                value: format!("{infill}"),
                constraint: "must lie in (0, 1]".into(),
            });
        }
        Ok(ModelMaterial { density, infill })
    }
}

/// Options of the scale-model design.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScaleOptions {
    /// Scale denominator n (the model is 1:n).
    /// Domain key `scale.n`.
    pub n: f64,
    /// Printing material; `None` keeps the full-size materials (masses ÷ n³).
    pub material: Option<ModelMaterial>,
    /// Target mass of the finished miniature, kg. Default: the full-size mass ÷ n³.
    /// Domain key `scale.model_mass`.
    pub model_mass: Option<f64>,
}

/// The printed miniature and its ballast.
#[derive(Debug, Clone, PartialEq)]
pub struct PrintedModel {
    /// Mass of the printed parts (without ballast), kg.
    pub printed_mass: f64,
    /// CoG of the printed parts, m (model scale).
    pub printed_cog: Vector3<f64>,
    /// Target total mass, kg.
    pub target_mass: f64,
    /// Ballast mass, kg.
    pub ballast_mass: f64,
    /// Ballast centre, m (model scale).
    pub ballast_centre: Vector3<f64>,
    /// `true` when the ballast centre lies inside the model's envelope.
    pub ballast_inside_envelope: bool,
}

/// Measured results of a miniature, to compare with the expectation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MiniatureMeasurements {
    /// Measured front axle load, N (or any consistent unit with `rear_axle_load`).
    pub front_axle_load: Option<f64>,
    /// Measured rear axle load.
    pub rear_axle_load: Option<f64>,
    /// Measured front share directly (0–1), if the loads are not given.
    pub front_axle_load_fraction: Option<f64>,
    /// Measured static sidelong falling angle, rad.
    pub falling_angle: Option<f64>,
    /// Its standard deviation, rad.
    pub falling_angle_std: Option<f64>,
    /// Measured upslope rear lift angle, rad.
    pub rear_lift_angle: Option<f64>,
    /// Measured upslope front lift angle, rad.
    pub front_lift_angle: Option<f64>,
}

/// A comparison of one quantity: the expected value, the measured one, and
/// the relative difference `(measured − expected)/expected`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Comparison {
    /// Expected (from the full-size tractor by similarity).
    pub expected: f64,
    /// Measured on the miniature.
    pub measured: f64,
    /// `(measured − expected)/expected`.
    pub relative: f64,
}

impl Comparison {
    fn of(expected: f64, measured: f64) -> Comparison {
        Comparison {
            expected,
            measured,
            relative: (measured - expected) / expected,
        }
    }
}

/// The scale-model analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct ScaleAnalysis {
    /// The geometrically similar miniature (same materials).
    pub model: Tractor,
    /// Expected falling angle (the lower side), rad: equal for both scales.
    pub falling_angle: Option<f64>,
    /// Falling angle computed on the scaled tractor itself, rad (similarity check).
    pub model_falling_angle: Option<f64>,
    /// Expected upslope rear and front lift angles (the lower side's), rad.
    pub rear_lift: Option<f64>,
    /// Expected upslope front lift angle, rad.
    pub front_lift: Option<f64>,
    /// Expected front axle load share.
    pub front_axle_load_fraction: f64,
    /// Printed model and ballast, when a material is given and the tractor has parts.
    pub printed: Option<PrintedModel>,
    /// Why no ballast was computed (e.g. no parts), when a material was given.
    pub printed_note: Option<String>,
    /// Measured weight distribution against the expectation.
    pub weight_distribution: Option<Comparison>,
    /// Measured falling angle against the expectation.
    pub falling_angle_comparison: Option<Comparison>,
    /// Measured falling angle against the full-size tractor's measured (certified) one.
    pub falling_angle_vs_full_size_measured: Option<Comparison>,
    /// Measured rear lift angle against the expectation.
    pub rear_lift_comparison: Option<Comparison>,
    /// Measured front lift angle against the expectation.
    pub front_lift_comparison: Option<Comparison>,
    /// Standard deviation of the measured falling angle, rad.
    pub measured_falling_angle_std: Option<f64>,
}

/// Design and check a 1:n miniature of `t`.
pub fn analyse(
    t: &Tractor,
    options: &ScaleOptions,
    measured: Option<&MiniatureMeasurements>,
) -> Result<ScaleAnalysis, StabilityError> {
    let n = options.n;
    // A denominator below 1 is an enlargement, and almost always the ratio
    // typed the wrong way up (0.0909 for a 1:11 model).
    if !(1.0..=1e3).contains(&n) {
        return Err(StabilityError::InvalidOption {
            option: "scale.n".into(),
            value: format!("{n}"),
            constraint: if n > 0.0 && n < 1.0 {
                format!(
                    "must be a scale denominator between 1 and 1000: the model is 1:n, so a 1:{:.0} model is n = {:.0}, not {n}",
                    1.0 / n,
                    1.0 / n
                )
            } else {
                "must be a scale denominator between 1 and 1000 (the model is 1:n)".into()
            },
        });
    }
    if let Some(m) = options.model_mass {
        if !(m > 0.0 && m.is_finite()) {
            return Err(StabilityError::InvalidOption {
                option: "scale.model_mass".into(),
                value: format!("{m}"),
                constraint: "must be a positive mass in kg".into(),
            });
        }
    }
    let go = GeneralOptions::default();
    let model = t.scaled(n);
    let full = crate::statics::lateral_pair(t, &go)?;
    let mini = crate::statics::lateral_pair(&model, &go)?;
    let lower = full
        .iter()
        .min_by(|a, b| a.overturn.unwrap_or(9.0).total_cmp(&b.overturn.unwrap_or(9.0)));
    let falling_angle = full.iter().filter_map(|r| r.overturn).reduce(f64::min);
    let model_falling_angle = mini.iter().filter_map(|r| r.overturn).reduce(f64::min);
    let (printed, printed_note) = match options.material {
        None => (None, None),
        Some(mat) => printed_model(&model, mat, options.model_mass.unwrap_or(model.mass)),
    };
    let ff = t.front_axle_load_fraction();
    let cmp = |expected: Option<f64>, got: Option<f64>| match (expected, got) {
        (Some(e), Some(g)) => Some(Comparison::of(e, g)),
        _ => None,
    };
    let (weight_distribution, fa, fa_full, rl, fl) = match measured {
        None => (None, None, None, None, None),
        Some(m) => {
            let frac = match (m.front_axle_load, m.rear_axle_load) {
                (Some(f), Some(r)) => Some(f / (f + r)),
                _ => m.front_axle_load_fraction,
            };
            (
                frac.map(|f| Comparison::of(ff, f)),
                cmp(falling_angle, m.falling_angle),
                cmp(t.measured.falling_angle, m.falling_angle),
                cmp(lower.and_then(|r| r.rear_lift), m.rear_lift_angle),
                cmp(lower.and_then(|r| r.front_lift), m.front_lift_angle),
            )
        }
    };
    Ok(ScaleAnalysis {
        model,
        falling_angle,
        model_falling_angle,
        rear_lift: lower.and_then(|r| r.rear_lift),
        front_lift: lower.and_then(|r| r.front_lift),
        front_axle_load_fraction: ff,
        printed,
        printed_note,
        weight_distribution,
        falling_angle_comparison: fa,
        falling_angle_vs_full_size_measured: fa_full,
        rear_lift_comparison: rl,
        front_lift_comparison: fl,
        measured_falling_angle_std: measured.and_then(|m| m.falling_angle_std),
    })
}

/// Mass of the printed parts and the ballast that puts the CoG at the scaled position.
fn printed_model(model: &Tractor, mat: ModelMaterial, target: f64) -> (Option<PrintedModel>, Option<String>) {
    let parts: Vec<MassProperties> = model
        .parts
        .iter()
        .filter(|p| !p.ballast)
        .map(|p| {
            let m = mat.density * mat.infill * p.solid.volume();
            MassProperties {
                mass: m,
                cog: p.centre,
                inertia: p.solid.inertia(m),
            }
        })
        .collect();
    if parts.is_empty() || parts.iter().all(|p| p.mass == 0.0) {
        return (
            None,
            Some(
                "the tractor file has no solid parts: the printed mass and the ballast need [[parts]] with shapes"
                    .into(),
            ),
        );
    }
    let printed = MassProperties::sum(parts.iter());
    match solve_ballast(&printed, target, &model.cog) {
        Some(b) => (
            Some(PrintedModel {
                printed_mass: printed.mass,
                printed_cog: printed.cog,
                target_mass: target,
                ballast_mass: b.mass,
                ballast_centre: b.centre,
                ballast_inside_envelope: model.envelope.contains(&b.centre, 0.0),
            }),
            None,
        ),
        None => (
            None,
            Some(format!(
                "the printed parts weigh {:.4} kg, more than the target {:.4} kg: lower the infill or raise --model-mass-kg",
                printed.mass, target
            )),
        ),
    }
}
