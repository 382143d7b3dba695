//! `overturn scale`: scale models.

use overturn_model::Tractor;
use overturn_report::scale::{self as report, ScaleDoc};
use overturn_stability::scale::{self, MiniatureMeasurements, ModelMaterial, ScaleOptions};
use serde::Deserialize;

use crate::AnalysisError;

/// The library's domain keys and the options that set them.
pub const OPTION_KEYS: &[crate::OptionKey] = &[
    crate::option_key("scale.n", "scale", crate::same),
    crate::option_key("scale.material", "material", crate::same),
    crate::option_key("scale.density", "density_kg_m3", crate::same),
    crate::option_key("scale.infill", "infill", crate::same),
    crate::option_key("scale.model_mass", "model_mass_kg", crate::same),
];

/// Options of `overturn scale`, with the flags' names, units and defaults. The
/// measured miniature (`--measured FILE`) is a tractor, passed to [`run`].
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Options {
    /// `--scale`: the model is 1:n (required).
    pub scale: Option<f64>,
    /// `--material`: printing material (pla, abs, petg, steel, …).
    pub material: Option<String>,
    /// `--density` of the printing material instead of a name, kg/m³.
    pub density_kg_m3: Option<f64>,
    /// `--infill`, 0–1 (default 1).
    pub infill: Option<f64>,
    /// `--model-mass-kg`: target mass of the finished model, kg.
    pub model_mass_kg: Option<f64>,
}

impl Options {
    /// Checks that need no tractor.
    pub fn check(&self) -> Result<(), AnalysisError> {
        self.material().map(|_| ())
    }

    fn material(&self) -> Result<Option<ModelMaterial>, AnalysisError> {
        if self.scale.is_none() {
            return Err(AnalysisError::option(
                "scale",
                "(none)",
                "is required: the scale denominator n of a 1:n model",
            ));
        }
        let infill = self.infill.unwrap_or(1.0);
        if self.material.is_none() && self.density_kg_m3.is_none() && (self.model_mass_kg.is_some() || infill != 1.0) {
            return Err(AnalysisError::option(
                "model_mass_kg, infill",
                "(given)",
                "describe the printed model: give material or density_kg_m3 with them",
            ));
        }
        Ok(match (&self.material, self.density_kg_m3) {
            (Some(name), None) => Some(ModelMaterial::named(name, infill)?),
            (None, Some(d)) => Some(ModelMaterial::new(d, infill)?),
            (None, None) => None,
            (Some(_), Some(_)) => {
                return Err(AnalysisError::option(
                    "material, density_kg_m3",
                    "(both given)",
                    "give one, not both",
                ))
            }
        })
    }
}

/// The document.
#[derive(Debug, Clone)]
pub struct Run {
    /// The document.
    pub doc: ScaleDoc,
}

impl Run {
    /// The JSON document.
    pub fn to_value(&self) -> serde_json::Value {
        crate::document_value(report::SCHEMA, &self.doc)
    }
}

/// The measurements of a built miniature (`[measured]` of its tractor file).
pub fn measurements(m: &Tractor) -> Option<MiniatureMeasurements> {
    let mm = &m.measured;
    if *mm == overturn_model::tractor::Measured::default() {
        return None;
    }
    Some(MiniatureMeasurements {
        front_axle_load: mm.front_axle_load,
        rear_axle_load: mm.rear_axle_load,
        front_axle_load_fraction: mm.front_axle_load_fraction,
        falling_angle: mm.falling_angle,
        falling_angle_std: mm.falling_angle_std,
        rear_lift_angle: mm.rear_lift_angle,
        front_lift_angle: mm.front_lift_angle,
    })
}

/// Run `overturn scale`, with the measured miniature's values if there are any.
pub fn run(t: &Tractor, o: &Options, measured: Option<&MiniatureMeasurements>) -> Result<Run, AnalysisError> {
    let material = o.material()?;
    let n = o.scale.unwrap_or(f64::NAN);
    let options = ScaleOptions {
        n,
        material,
        model_mass: o.model_mass_kg,
    };
    let analysis = scale::analyse(t, &options, measured)?;
    let doc = report::document(t, n, &analysis);
    Ok(Run { doc })
}
