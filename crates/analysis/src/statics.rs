//! `overturn static`: classical and general static stability.

use overturn_model::Side;
use overturn_model::Tractor;
use overturn_report::statics::{self as report, StaticDoc};
use overturn_stability::general::{self, GeneralOptions};
use overturn_stability::statics::{self, Parts, StaticAnalysis, StaticOptions};
use serde::Deserialize;

use crate::{finite, AnalysisError};

/// The library's domain keys and the options that set them.
pub const OPTION_KEYS: &[crate::OptionKey] = &[
    crate::option_key("static.heading_step", "heading_step_deg", f64::to_degrees),
    crate::option_key("static.curve_step", "curve_step_deg", f64::to_degrees),
    crate::option_key("general.max_slope", "max_slope_deg", f64::to_degrees),
    crate::option_key("general.gravity", "gravity_m_s2", crate::same),
];

/// Options of `overturn static`, with the flags' names, units and defaults.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Options {
    /// `--compliance`: tyre (track) vertical and lateral compliance.
    pub compliance: bool,
    /// `--heading-step`, degrees.
    pub heading_step_deg: f64,
    /// `--curve-step`, degrees.
    pub curve_step_deg: f64,
    /// `--max-slope`, degrees.
    pub max_slope_deg: f64,
    /// `--gravity`, m/s².
    pub gravity_m_s2: f64,
    /// What to compute besides the sides and the longitudinal tipping (not a
    /// key of the table: everything unless a caller that reads only some of the
    /// document's paths says otherwise, see [`parts_for_paths`]).
    #[serde(skip)]
    pub parts: Parts,
}

/// The parts of the analysis that a reader of only these document paths
/// needs: the heading sweep only for a `by_heading` path, the compliant
/// lateral angle only for a `compliant_falling_angle` path; the contact-force
/// curves never (they are not in the document, only in the command's files).
pub fn parts_for_paths<S: AsRef<str>>(paths: &[S]) -> Parts {
    let reads = |prefix: &str| paths.iter().any(|p| p.as_ref().starts_with(prefix));
    Parts {
        heading_sweep: reads("by_heading"),
        contact_curves: false,
        compliant_lateral: reads("compliant_falling_angle"),
    }
}

impl Default for Options {
    fn default() -> Self {
        Options {
            compliance: false,
            heading_step_deg: 1.0,
            curve_step_deg: 0.25,
            max_slope_deg: 89.0,
            gravity_m_s2: overturn_model::STANDARD_GRAVITY,
            parts: Parts::ALL,
        }
    }
}

impl Options {
    /// Checks that need no tractor (the analysis checks the ranges).
    pub fn check(&self) -> Result<(), AnalysisError> {
        finite("heading_step_deg", self.heading_step_deg)?;
        finite("curve_step_deg", self.curve_step_deg)?;
        finite("max_slope_deg", self.max_slope_deg)?;
        finite("gravity_m_s2", self.gravity_m_s2)
    }
}

/// The analysis and its document.
#[derive(Debug, Clone)]
pub struct Run {
    /// The analysis (for the curves and plots).
    pub analysis: StaticAnalysis,
    /// The document.
    pub doc: StaticDoc,
}

impl Run {
    /// The JSON document.
    pub fn to_value(&self) -> serde_json::Value {
        crate::document_value(report::SCHEMA, &self.doc)
    }
}

/// Run `overturn static`.
pub fn run(t: &Tractor, o: &Options) -> Result<Run, AnalysisError> {
    o.check()?;
    let options = StaticOptions {
        general: GeneralOptions {
            compliance: o.compliance,
            max_slope: o.max_slope_deg.to_radians(),
            gravity: o.gravity_m_s2,
        },
        heading_step: o.heading_step_deg.to_radians(),
        curve_step: o.curve_step_deg.to_radians(),
    };
    let analysis = statics::analyse_parts(t, &options, o.parts)?;
    let mut doc = report::document(t, &analysis);
    if o.parts.compliant_lateral && !o.compliance && general::require_compliance_data(t).is_ok() {
        // The lateral headings only: the compliant heading sweep costs many times the analysis.
        let compliant = GeneralOptions {
            compliance: true,
            ..options.general
        };
        let model = general::GeneralModel::new(t, compliant)?;
        let [right, left] = Side::BOTH.map(|side| model.compliant_overturn(side));
        doc.compliant_falling_angle = Some(report::FallingAngleDoc::new(report::COMPLIANT_LATERAL, right, left));
    }
    Ok(Run { analysis, doc })
}
