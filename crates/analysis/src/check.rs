//! `overturn check`: a tractor's derived properties.

use overturn_model::Tractor;
use overturn_report::check::{self as report, CheckDoc};

/// The document of `overturn check`.
#[derive(Debug, Clone)]
pub struct Run {
    /// The document.
    pub doc: CheckDoc,
}

impl Run {
    /// The JSON document.
    pub fn to_value(&self) -> serde_json::Value {
        crate::document_value(report::SCHEMA, &self.doc)
    }
}

/// Run `overturn check` (it has no options: the tractor was validated when it was read).
pub fn run(t: &Tractor) -> Run {
    Run {
        doc: report::document(t),
    }
}
