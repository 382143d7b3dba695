//! # overturn-report
//!
//! The output side of `overturn`: JSON documents with a `schema` key, CSV
//! tables with units in the header, SVG plots and drawings. Everything here
//! produces strings or [`Artifact`]s; only the command-line layer writes files.
//!
//! ```
//! use overturn_report::{Table, LinePlot, Series};
//! let mut t = Table::new(&["slope_deg", "force_n"]);
//! t.push(vec![0.0, 100.0]);
//! t.push(vec![10.0, 80.0]);
//! assert!(t.to_csv().starts_with("slope_deg,force_n\n"));
//! let plot = LinePlot::new("Contact force", "slope (deg)", "force (N)")
//!     .with_series(Series::new("rear-left", t.column(0).zip(t.column(1)).collect()));
//! assert!(plot.to_svg().contains("<svg"));
//! ```

pub mod backward;
pub mod ballast;
pub mod check;
pub mod cog;
pub mod csv;
pub mod dossier;
pub mod drive;
pub mod handling;
pub mod impact;
pub mod json;
pub mod scale;
pub mod statics;
pub mod study;
pub mod svg;
pub mod text;
pub mod tilt;
pub mod turn;

pub use csv::Table;
pub use json::{document, document_value, document_value_at};
pub use svg::{BarChart, Bars, HeatMap, Histogram, LinePlot, PolarPlot, Series, Svg};

/// A file an analysis wants written under the `--out` directory.
#[derive(Debug, Clone, PartialEq)]
pub struct Artifact {
    /// Path relative to the output directory, e.g. `static/contact_forces.csv`.
    pub path: String,
    /// Contents.
    pub contents: String,
}

impl Artifact {
    /// An artifact with a relative path and its contents.
    pub fn new(path: impl Into<String>, contents: impl Into<String>) -> Self {
        Artifact {
            path: path.into(),
            contents: contents.into(),
        }
    }
}

/// `wheeled` or `tracked`, as the documents name the running gear.
pub(crate) fn kind_name(k: overturn_model::TractorKind) -> &'static str {
    match k {
        overturn_model::TractorKind::Wheeled => "wheeled",
        overturn_model::TractorKind::Tracked => "tracked",
    }
}
