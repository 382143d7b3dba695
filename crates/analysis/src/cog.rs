//! `overturn cog`: the centre of gravity from weighings.

use overturn_model::WeighingRecord;
use overturn_report::cog::{self as report, CogDoc};

use crate::AnalysisError;

/// The document of `overturn cog`.
#[derive(Debug, Clone)]
pub struct Run {
    /// The document.
    pub doc: CogDoc,
}

impl Run {
    /// The JSON document.
    pub fn to_value(&self) -> serde_json::Value {
        crate::document_value(report::SCHEMA, &self.doc)
    }
}

/// Run `overturn cog` on a validated weighing record.
pub fn run(r: &WeighingRecord) -> Result<Run, AnalysisError> {
    let e = overturn_stability::cog::from_weighings(r)?;
    Ok(Run {
        doc: report::document(r, &e),
    })
}
