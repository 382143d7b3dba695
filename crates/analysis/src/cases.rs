//! A study's cases through the analyses: the one case runner of
//! `overturn study` and of the Python package's studies. `overturn-study`
//! makes and runs the cases without knowing the analysis; this is where the
//! two meet.

use overturn_model::{Problem, TractorFile};
use overturn_study::{Case, CaseFailure, CaseInputs, Study, StudyError};

use crate::{check_options, document_from_file, document_from_trees, Analysis, AnalysisError, Reads};

/// The analysis of every case of a study: the edited trees through the
/// normal parse and validation, then the same code the subcommand runs.
#[derive(Debug, Clone)]
pub struct CaseRunner {
    analysis: Analysis,
    scenario_name: String,
    /// The study's output paths: the analysis may skip what none of them reads.
    outputs: Vec<String>,
    /// The base tractor file, read once: a case reads again only the entries
    /// it edits (`TractorFile::with_entry`). `None` if it does not parse.
    base_file: Option<TractorFile>,
}

/// Why a study's base files (no value varied) give no document it can read.
#[derive(Debug, Clone, thiserror::Error)]
pub enum BaseError {
    /// The analysis refused or failed on the base files.
    #[error("the base files (no value varied): {}", .0.message)]
    Failed(CaseFailure),
    /// An output path of the study is not in the document.
    #[error("{0}")]
    Outputs(StudyError),
}

impl BaseError {
    /// The first problem (key, value, constraint), where there is one.
    pub fn problem(&self) -> Option<&Problem> {
        match self {
            BaseError::Failed(_) => None,
            BaseError::Outputs(e) => e.problems().first(),
        }
    }
}

impl CaseRunner {
    /// The runner of `study`'s analysis, with its options checked before any
    /// case runs; `scenario_name` names the scenario file in messages.
    pub fn new(study: &Study, scenario_name: &str) -> Result<CaseRunner, AnalysisError> {
        let analysis = study.file().analysis;
        check_options(analysis, study.base_options())?;
        Ok(CaseRunner {
            analysis,
            scenario_name: scenario_name.to_string(),
            outputs: study.output_paths(),
            base_file: study.base_tractor().clone().try_into().ok(),
        })
    }

    /// One case's document (only what the study's outputs read); an invalid
    /// input is [`CaseFailure::invalid`], any other error
    /// [`CaseFailure::failed`].
    pub fn document(&self, c: CaseInputs) -> Result<serde_json::Value, CaseFailure> {
        self.document_reading(c, Reads::Paths(&self.outputs))
    }

    fn document_reading(&self, c: CaseInputs, reads: Reads<'_>) -> Result<serde_json::Value, CaseFailure> {
        // The base file with the edited entries read again; where one does not
        // parse, the whole tree, whose parse gives the message.
        let file = self.base_file.as_ref().and_then(|base| {
            c.tractor_entries
                .iter()
                .try_fold(base.clone(), |f, (k, v)| f.with_entry(k, v.clone())?.ok())
        });
        let (scenario, options) = (c.scenario.as_ref(), &c.options);
        match file {
            Some(f) => document_from_file(self.analysis, &f, scenario, &self.scenario_name, options, reads),
            None => document_from_trees(
                self.analysis,
                c.tractor(),
                scenario,
                &self.scenario_name,
                options,
                reads,
            ),
        }
        .map_err(|e| {
            if e.is_invalid_input() {
                CaseFailure::invalid(e.to_string())
            } else {
                CaseFailure::failed(format!("{e:#}"))
            }
        })
    }

    /// Run the base files once, so that the options and every output path
    /// are checked before any case runs (against the whole document, so that
    /// a wrong path is told the nearest of all the paths the document has).
    pub fn check_base(&self, study: &Study) -> Result<(), BaseError> {
        let base = Case {
            index: 0,
            values: Vec::new(),
        };
        let doc = self
            .document_reading(
                CaseInputs {
                    case: &base,
                    tractor_entries: toml::Table::new(),
                    base_tractor: study.base_tractor(),
                    scenario: study.base_scenario().cloned(),
                    options: study.base_options().clone(),
                },
                Reads::All,
            )
            .map_err(BaseError::Failed)?;
        study.check_outputs(&doc).map_err(BaseError::Outputs)
    }
}
