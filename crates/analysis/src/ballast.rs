//! `overturn ballast`: axle loads, ballast rules and stability of every
//! combination of a configuration's load positions.

use overturn_model::Configuration;
use overturn_report::ballast::{self as report, BallastDoc};
use overturn_stability::ballast::{self, BallastAnalysis, BallastOptions};
use serde::Deserialize;

use crate::{finite, AnalysisError};

/// Options of `overturn ballast`, with the flags' names, units and defaults.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Options {
    /// `--gravity`, m/s².
    pub gravity_m_s2: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            gravity_m_s2: overturn_model::STANDARD_GRAVITY,
        }
    }
}

impl Options {
    /// Checks that need no tractor.
    pub fn check(&self) -> Result<(), AnalysisError> {
        finite("gravity_m_s2", self.gravity_m_s2)
    }
}

/// The analysis and its document.
#[derive(Debug, Clone)]
pub struct Run {
    /// The analysis.
    pub analysis: BallastAnalysis,
    /// The document.
    pub doc: BallastDoc,
}

impl Run {
    /// The JSON document.
    pub fn to_value(&self) -> serde_json::Value {
        crate::document_value(report::SCHEMA, &self.doc)
    }
}

/// Run `overturn ballast` on a configuration (a tractor file's own loads, or
/// a configuration file's with its tractor's).
pub fn run(conf: &Configuration, o: &Options) -> Result<Run, AnalysisError> {
    o.check()?;
    let analysis = ballast::analyse(
        conf,
        &BallastOptions {
            gravity: o.gravity_m_s2,
        },
    )?;
    let doc = report::document(conf, &analysis);
    Ok(Run { analysis, doc })
}
