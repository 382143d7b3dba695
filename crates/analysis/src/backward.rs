//! `overturn backward`: backward rollover and front-axle unloading.

use overturn_model::Tractor;
use overturn_report::backward::{self as report, BackwardDoc};
use overturn_stability::backward::{self, BackwardAnalysis, BackwardOptions};
use serde::Deserialize;

use crate::AnalysisError;

/// The library's domain keys and the options that set them.
pub const OPTION_KEYS: &[crate::OptionKey] = &[
    crate::option_key("backward.drawbar_height", "drawbar_height_m", crate::same),
    crate::option_key("general.gravity", "gravity_m_s2", crate::same),
];

/// Options of `overturn backward`, with the flags' names, units and defaults.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Options {
    /// `--slope`, facing uphill, degrees.
    pub slope_deg: f64,
    /// `--pitch`: initial pitch of the body (nose up), degrees.
    pub pitch_deg: f64,
    /// `--drawbar-height`, m (default: the rear axle height).
    pub drawbar_height_m: Option<f64>,
    /// `--gravity`, m/s².
    pub gravity_m_s2: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            slope_deg: 0.0,
            pitch_deg: 0.0,
            drawbar_height_m: None,
            gravity_m_s2: overturn_model::STANDARD_GRAVITY,
        }
    }
}

impl Options {
    /// Checks that need no tractor.
    pub fn check(&self) -> Result<(), AnalysisError> {
        for (key, v) in [("slope_deg", self.slope_deg), ("pitch_deg", self.pitch_deg)] {
            if !(v.is_finite() && (-89.0..=89.0).contains(&v)) {
                return Err(AnalysisError::option(key, v, "must lie between -89 and 89 degrees"));
            }
        }
        Ok(())
    }
}

/// The analysis and its document.
#[derive(Debug, Clone)]
pub struct Run {
    /// The analysis (for the curves).
    pub analysis: BackwardAnalysis,
    /// The document.
    pub doc: BackwardDoc,
}

impl Run {
    /// The JSON document.
    pub fn to_value(&self) -> serde_json::Value {
        crate::document_value(report::SCHEMA, &self.doc)
    }
}

/// Run `overturn backward`.
pub fn run(t: &Tractor, o: &Options) -> Result<Run, AnalysisError> {
    o.check()?;
    let options = BackwardOptions {
        gravity: o.gravity_m_s2,
        drawbar_height: o.drawbar_height_m,
    };
    let analysis = backward::analyse(t, &options)?;
    let doc = report::document(
        t,
        &analysis,
        o.slope_deg.to_radians(),
        o.pitch_deg.to_radians(),
        o.gravity_m_s2,
    );
    Ok(Run { analysis, doc })
}
