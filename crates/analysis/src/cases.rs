//! A study's cases through the analyses: the one case runner of
//! `overturn study` and of the Python package's studies. `overturn-study`
//! makes and runs the cases without knowing the analysis; this is where the
//! two meet.

use std::sync::Mutex;

use overturn_model::{MasslessTables, Problem, TractorFile};
use overturn_study::{
    Case, CaseAnalysis, CaseDocument, CaseFailure, CaseInputs, FileEdits, InputValue, Study, StudyError,
};

use crate::{
    check_options, document_from_file, document_from_file_with, document_from_trees, Analysis, AnalysisError,
    ReadPaths, Reads, Trees,
};

/// The analysis of every case of a study: the edited trees through the
/// normal parse and validation, then the same code the subcommand runs.
#[derive(Debug)]
pub struct CaseRunner {
    analysis: Analysis,
    scenario_name: String,
    /// The study's output paths: the analysis may skip what none of them reads.
    outputs: ReadPaths,
    /// The base tractor file, read once: a case reads again only the entries
    /// it edits (`TractorFile::with_entry`). `None` if it does not parse.
    base_file: Option<TractorFile>,
    /// How the cases edit the parsed base file instead of its tree, where
    /// they can (`Study::file_edits`: numbers of the file, added masses).
    file_edits: Option<FileEdits>,
    /// The base file's tables other than `[mass]` and `[[parts]]`, checked
    /// once, where the cases edit only those two (`Tractor::from_file_with`).
    massless: Option<MasslessTables>,
    /// Copies of the base file with some entries edited, about one per thread
    /// running cases: a case that edits the same entries (in a study, every
    /// case does) replaces those in a copy instead of copying the whole file.
    // Boxed: a case takes one out and puts it back, and a tractor file is
    // large to move (0.5k instructions a case moved, against 0.05k boxed).
    #[allow(clippy::vec_box)]
    copies: Mutex<Vec<Box<EditedCopy>>>,
}

impl Clone for CaseRunner {
    /// The same runner, with no kept copies of its own yet.
    fn clone(&self) -> Self {
        CaseRunner {
            analysis: self.analysis,
            scenario_name: self.scenario_name.clone(),
            outputs: self.outputs.clone(),
            base_file: self.base_file.clone(),
            file_edits: self.file_edits.clone(),
            massless: self.massless.clone(),
            copies: Mutex::new(Vec::new()),
        }
    }
}

/// The base tractor file with the entries `edited` replaced.
#[derive(Debug)]
struct EditedCopy {
    edited: Vec<String>,
    file: TractorFile,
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
        // Names and types first (of `options`, then of the varied options),
        // so that a misspelt option is told as such, not as one missing.
        crate::options_parse(analysis, study.base_options())
            .or_else(|_| check_options(analysis, study.base_options()))?;
        check_varied_options(analysis, study)?;
        // Options that need each other (drive's track speeds, scale's
        // material) may be completed by the varied ones, as the base run is.
        check_options(analysis, study.base_options()).or_else(|e| {
            let completed = study.base_run_options();
            if &completed != study.base_options() && check_options(analysis, &completed).is_ok() {
                Ok(())
            } else {
                Err(e)
            }
        })?;
        let base_file: Option<TractorFile> = study.base_tractor().clone().try_into().ok();
        let file_edits = base_file.as_ref().and_then(|b| study.file_edits(b));
        let massless = match (&base_file, &file_edits) {
            (Some(b), Some(e)) if e.entries().iter().all(|k| k == "mass" || k == "parts") => MasslessTables::of(b),
            _ => None,
        };
        Ok(CaseRunner {
            analysis,
            scenario_name: scenario_name.to_string(),
            outputs: ReadPaths::new(&study.output_paths()),
            file_edits,
            massless,
            base_file,
            copies: Mutex::new(Vec::new()),
        })
    }

    /// One case's document (only what the study's outputs read), with the
    /// analysis's warnings that its results are unreliable; an invalid
    /// input is [`CaseFailure::invalid`], any other error
    /// [`CaseFailure::failed`].
    pub fn document(&self, c: CaseInputs) -> Result<CaseDocument, CaseFailure> {
        self.document_reading(c, Reads::Paths(&self.outputs))
    }

    fn document_reading(&self, c: CaseInputs, reads: Reads<'_>) -> Result<CaseDocument, CaseFailure> {
        // The base file with the edited entries read again; where one does not
        // parse, the whole tree, whose parse gives the message.
        let file = self.base_file.as_ref().and_then(|base| {
            let (copy, edited) = self.edited_copy(base, &c.tractor_entries);
            let file = c
                .tractor_entries
                .iter()
                .try_fold(copy, |f, (k, v)| f.with_entry(k, v.clone())?.ok())?;
            Some(Box::new(EditedCopy { edited, file }))
        });
        let (configuration, scenario, options) = (c.configuration.as_ref(), c.scenario.as_ref(), &c.options);
        let document = match &file {
            Some(f) => document_from_file(
                self.analysis,
                &f.file,
                configuration,
                scenario,
                &self.scenario_name,
                options,
                reads,
            ),
            None => document_from_trees(
                self.analysis,
                c.tractor(),
                configuration,
                scenario,
                &self.scenario_name,
                options,
                reads,
            ),
        }
        .map_err(failure);
        if let Some(copy) = file {
            self.keep(copy);
        }
        document
    }

    /// A case's document with its edits made to a copy of the parsed base
    /// file (`Study::edit_file`), where they can be: the file that its trees
    /// give, so the same document or message.
    fn file_document(&self, study: &Study, case: &Case) -> Option<Result<CaseDocument, CaseFailure>> {
        let (base, edits) = (self.base_file.as_ref()?, self.file_edits.as_ref()?);
        let kept = self.copies.lock().unwrap_or_else(|p| p.into_inner()).pop();
        let mut copy = match kept {
            // The entries this case edits, and those an earlier case edited, as the base has them.
            Some(mut c) if c.edited == edits.entries() => {
                for key in edits.entries() {
                    c.file.restore_entry(key, base);
                }
                c
            }
            Some(mut c) => {
                for key in c.edited.iter().chain(edits.entries()) {
                    c.file.restore_entry(key, base);
                }
                c.edited = edits.entries().to_vec();
                c
            }
            None => Box::new(EditedCopy {
                edited: edits.entries().to_vec(),
                file: base.clone(),
            }),
        };
        let Some(trees) = study.edit_file(edits, case, &mut copy.file) else {
            self.keep(copy);
            return None;
        };
        let document = document_from_file_with(
            self.analysis,
            &copy.file,
            self.massless.as_ref(),
            Trees {
                configuration: trees.configuration.as_ref(),
                scenario: trees.scenario.as_ref(),
                scenario_name: &self.scenario_name,
            },
            &trees.options,
            Reads::Paths(&self.outputs),
        )
        .map_err(failure);
        self.keep(copy);
        Some(document)
    }

    /// Keep a copy of the base file for a later case.
    fn keep(&self, copy: Box<EditedCopy>) {
        self.copies.lock().unwrap_or_else(|p| p.into_inner()).push(copy);
    }

    /// A copy of `base` to edit `entries` in, and the keys it will have
    /// edited: a kept copy whose edited keys are these (each is read again
    /// whole, so the previous case's values do not remain), else the base file.
    fn edited_copy(&self, base: &TractorFile, entries: &toml::Table) -> (TractorFile, Vec<String>) {
        let kept = self.copies.lock().unwrap_or_else(|p| p.into_inner()).pop();
        match kept {
            Some(c)
                if c.edited
                    .iter()
                    .map(String::as_str)
                    .eq(entries.keys().map(String::as_str)) =>
            {
                let c = *c;
                (c.file, c.edited)
            }
            _ => (base.clone(), entries.keys().cloned().collect()),
        }
    }

    /// Run the base files once, so that the options and every output path
    /// are checked before any case runs (against the whole document, so that
    /// a wrong path is told the nearest of all the paths the document has).
    /// Where the base run as written fails or lacks an output path, it is
    /// run again with the first case's value of each option the study
    /// varies and `options` leaves out (`Study::base_run_options`), and that
    /// run's document is the check; else the first run's problem is told.
    pub fn check_base(&self, study: &Study) -> Result<(), BaseError> {
        let base = Case {
            index: 0,
            values: Vec::new(),
        };
        let check = |options: toml::Table| {
            let doc = self
                .document_reading(
                    CaseInputs {
                        case: &base,
                        tractor_entries: toml::Table::new(),
                        base_tractor: study.base_tractor(),
                        configuration: study.base_configuration().cloned(),
                        scenario: study.base_scenario().cloned(),
                        options,
                    },
                    Reads::All,
                )
                .map_err(|f| BaseError::Failed(unvaried_option_hint(study, f)))?;
            study.check_outputs(&doc.value).map_err(BaseError::Outputs)
        };
        let as_written = check(study.base_options().clone());
        if as_written.is_err() {
            let completed = study.base_run_options();
            if &completed != study.base_options() {
                match (&as_written, check(completed)) {
                    (_, Ok(())) => return Ok(()),
                    // The completed options run: their document's problem
                    // (a misspelt path) is the one to tell, not the options'.
                    (Err(BaseError::Failed(_)), Err(e @ BaseError::Outputs(_))) => return Err(e),
                    _ => {}
                }
            }
        }
        as_written
    }
}

impl CaseAnalysis for CaseRunner {
    fn document(&self, inputs: CaseInputs) -> Result<CaseDocument, CaseFailure> {
        CaseRunner::document(self, inputs)
    }

    fn case_document(&self, study: &Study, case: &Case) -> Option<Result<CaseDocument, CaseFailure>> {
        self.file_document(study, case)
    }
}

/// An analysis's refusal of a case's input is an invalid case, any other error a failed one.
fn failure(e: AnalysisError) -> CaseFailure {
    if e.is_invalid_input() {
        CaseFailure::invalid(e.to_string())
    } else {
        CaseFailure::failed(format!("{e:#}"))
    }
}

/// A base run refused for an option that the study varies but `options`
/// leaves out (handling's `scenario`, which has no default): the base run
/// takes `options` as written, so say where its value goes.
fn unvaried_option_hint(study: &Study, mut f: CaseFailure) -> CaseFailure {
    let mut names: Vec<String> = study
        .option_trials()
        .into_iter()
        .filter_map(|(key, _, _)| {
            key.strip_prefix("option:")
                .map(|k| k.split(['.', '[']).next().unwrap_or(k).to_string())
        })
        .filter(|name| !study.base_options().contains_key(name) && f.message.contains(&format!("`{name}`")))
        .collect();
    names.dedup();
    if let Some(name) = names.first() {
        f.message += &format!(
            " (the study varies `option:{name}`, but the base run, with nothing varied, takes `options` as written: give `{name}` a value there too)"
        );
    }
    f
}

/// Each `option:` key a study varies names an option of its analysis, and
/// each of its grid values (a drawn input: its first case's) has the
/// option's type, and a string value is one the option takes (a preset's
/// or a soil's name): checked before any case runs, since a misspelt option
/// would make every case invalid. (Values out of range stay the cases' own:
/// they are invalid rows.)
fn check_varied_options(analysis: Analysis, study: &Study) -> Result<(), AnalysisError> {
    let completed = study.base_run_options();
    for (key, value, options) in study.option_trials() {
        let name = key.strip_prefix("option:").unwrap_or(&key);
        if let Err(m) = crate::options_parse(analysis, &options) {
            return Err(if m.starts_with("unknown field") {
                AnalysisError::option(
                    &key,
                    format!("\"{name}\""),
                    format!("is not an option of {}: {m}", analysis.name()),
                )
            } else {
                let value = match value {
                    InputValue::Text(t) => format!("\"{t}\""),
                    v => v.to_string(),
                };
                AnalysisError::option(&key, value, format!("is not a value of the option `{name}`: {m}"))
            });
        }
        // A string names one of a set (a preset, a soil): a misspelt one
        // would make every case with it invalid. Only that option's own
        // refusal counts here; what it does with others is the cases'.
        let top = name.split(['.', '[']).next().unwrap_or(name);
        if let (InputValue::Text(t), Some(v)) = (&value, options.get(top)) {
            let mut trial = completed.clone();
            trial.insert(top.to_string(), v.clone());
            if let Err(AnalysisError::Option(p)) = check_options(analysis, &trial) {
                if p.key == top {
                    return Err(AnalysisError::option(&key, format!("\"{t}\""), p.constraint));
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use overturn_study::{BaseFiles, StudyFile};

    fn study(vary: &str) -> Study {
        let file = StudyFile::from_toml_str(&format!(
            "schema = \"overturn.study.v1\"\nname = \"t\"\ntractor = \"t.toml\"\nanalysis = \"static\"\n\
             samples = 8\nseed = 3\n{vary}\n[[output]]\npath = \"sides.right.general.overturn_deg\"\n"
        ))
        .unwrap();
        let tractor = overturn_testkit::example_text("reference_4wd.toml");
        Study::new(
            file,
            BaseFiles {
                tractor,
                ..Default::default()
            },
        )
        .unwrap()
    }

    /// A study of `analysis` on an example tractor; `body` holds its options, varied keys and outputs.
    fn study_of(tractor: &str, analysis: &str, body: &str) -> Study {
        let file = StudyFile::from_toml_str(&format!(
            "schema = \"overturn.study.v1\"\nname = \"t\"\ntractor = \"t.toml\"\nanalysis = \"{analysis}\"\n{body}"
        ))
        .unwrap();
        let base = BaseFiles {
            tractor: overturn_testkit::example_text(tractor),
            ..Default::default()
        };
        Study::new(file, base).unwrap_or_else(|e| panic!("{e}"))
    }

    /// Options that need each other (drive's two track speeds, scale's
    /// material with its infill) may come from the varied options: the
    /// options are checked, and the base run made, with the first case's
    /// values of those that `options` leaves out. A misspelt varied option
    /// is told as such, not as the options' missing one.
    #[test]
    fn varied_options_complete_the_options_they_need() {
        let tracks = |left: &str| {
            format!(
                "options = {{ duration_s = 2.0 }}\n[[vary]]\nkey = \"option:{left}\"\nvalues = [-0.04, 0.02]\n\
                 [[vary]]\nkey = \"option:right_track_kmh\"\nvalues = [0.04]\n[[output]]\npath = \"turning_radius_m\"\n"
            )
        };
        let drive = study_of("tracked_miniature_1to11.toml", "drive", &tracks("left_track_kmh"));
        CaseRunner::new(&drive, "").unwrap_or_else(|e| panic!("{e}"));
        let typo = study_of("tracked_miniature_1to11.toml", "drive", &tracks("left_track_zzz"));
        let m = CaseRunner::new(&typo, "").unwrap_err().to_string();
        assert!(
            m.contains("option:left_track_zzz") && m.contains("is not an option of drive"),
            "{m}"
        );
        let scale = study_of(
            "daeho_rt135.toml",
            "scale",
            "options = { scale = 20.0, infill = 0.1 }\n[[vary]]\nkey = \"option:material\"\nvalues = [\"pla\", \"petg\"]\n\
             [[output]]\npath = \"printed.printed_mass_kg\"\n",
        );
        let runner = CaseRunner::new(&scale, "").unwrap_or_else(|e| panic!("{e}"));
        runner.check_base(&scale).unwrap_or_else(|e| panic!("{e}"));
        // A misspelt path is told as such, not as the material that the
        // options as written lack.
        let typo = study_of(
            "daeho_rt135.toml",
            "scale",
            "options = { scale = 20.0, infill = 0.1 }\n[[vary]]\nkey = \"option:material\"\nvalues = [\"pla\", \"petg\"]\n\
             [[output]]\npath = \"printed.printed_mas_kg\"\n",
        );
        let runner = CaseRunner::new(&typo, "").unwrap_or_else(|e| panic!("{e}"));
        let m = runner.check_base(&typo).unwrap_err().to_string();
        assert!(
            m.contains("printed.printed_mas_kg") && m.contains("`printed.printed_mass_kg`"),
            "{m}"
        );
    }

    fn document(runner: &CaseRunner, study: &Study, i: u64) -> Result<serde_json::Value, CaseFailure> {
        let case = study.case(i);
        let trees = study.case_entries(&case).unwrap();
        runner
            .document(CaseInputs {
                case: &case,
                tractor_entries: trees.tractor.as_table().unwrap().clone(),
                base_tractor: study.base_tractor(),
                configuration: trees.configuration,
                scenario: trees.scenario,
                options: trees.options,
            })
            .map(|d| d.value)
    }

    /// A varied option that the analysis does not have, or of the wrong
    /// type, is refused before any case runs, naming the key and the valid
    /// options; a value out of range is the case's own (an invalid row).
    #[test]
    fn varied_options_are_checked_before_any_case() {
        let typo = study("[[vary]]\nkey = \"option:heading_stp_deg\"\nuniform = { min = 5.0, max = 10.0 }");
        let m = CaseRunner::new(&typo, "").unwrap_err().to_string();
        assert!(
            m.contains("option:heading_stp_deg") && m.contains("heading_step_deg"),
            "{m}"
        );
        let cog = "[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nnormal = { mean = 0.95, std = 0.01 }";
        // Every value of a grid, not only the first case's.
        let kind = study(&format!(
            "{cog}\n[[vary]]\nkey = \"option:heading_step_deg\"\nvalues = [2.0, \"five\"]"
        ));
        let m = CaseRunner::new(&kind, "").unwrap_err().to_string();
        assert!(
            m.contains("option:heading_step_deg") && m.contains("\"five\"") && !m.contains("is not an option"),
            "{m}"
        );
        // Whole numbers for an option the study's `options` leave out are
        // written as integers, which a count needs (a real option reads them too).
        let counts = study(&format!(
            "{cog}\n[[vary]]\nkey = \"option:heading_step_deg\"\nvalues = [5, 10]"
        ));
        let runner = CaseRunner::new(&counts, "").unwrap();
        assert!(document(&runner, &counts, 0).is_ok());
        let range = study("[[vary]]\nkey = \"option:heading_step_deg\"\nuniform = { min = -5.0, max = -1.0 }");
        let runner = CaseRunner::new(&range, "").unwrap();
        let e = document(&runner, &range, 0).unwrap_err();
        assert!(e.message.contains("heading_step_deg"), "{}", e.message);
    }

    /// A string value of a varied option must be one the option takes (a
    /// handling preset, an impact soil), every value of the grid, before any
    /// case runs.
    #[test]
    fn varied_option_names_are_checked_before_any_case() {
        let preset = study_of(
            "reference_4wd.toml",
            "handling",
            "[[vary]]\nkey = \"option:scenario\"\nvalues = [\"j-turn\", \"lane-change\"]\n\
             [[output]]\npath = \"tip_over_time_s\"\n",
        );
        let m = CaseRunner::new(&preset, "").unwrap_err().to_string();
        assert!(
            m.contains("`option:scenario` = \"lane-change\"")
                && m.contains("must be a preset (")
                && m.contains("j-turn"),
            "{m}"
        );
        let soil = study_of(
            "reference_4wd_rops.toml",
            "impact",
            "options = { scenario = \"slope\" }\n[[vary]]\nkey = \"option:soil\"\nvalues = [\"firm\", \"mud\"]\n\
             [[output]]\npath = \"half_rolls\"\n",
        );
        let m = CaseRunner::new(&soil, "").unwrap_err().to_string();
        assert!(
            m.contains("`option:soil` = \"mud\"") && m.contains("must be one of"),
            "{m}"
        );
        let good = study_of(
            "reference_4wd_rops.toml",
            "impact",
            "options = { scenario = \"slope\" }\n[[vary]]\nkey = \"option:soil\"\nvalues = [\"firm\", \"soft\"]\n\
             [[output]]\npath = \"half_rolls\"\n",
        );
        CaseRunner::new(&good, "").unwrap_or_else(|e| panic!("{e}"));
    }

    /// A case gets the document of its own files whatever ran before on the
    /// same runner: the kept copies of the base file hold earlier cases' edits,
    /// of the same entries or of others.
    #[test]
    fn earlier_cases_leave_nothing_in_a_later_one() {
        let mass = study("[[vary]]\nkey = \"tractor:mass.cog_m[2]\"\nnormal = { mean = 0.95, std = 0.05 }");
        let wheels = study("[[vary]]\nkey = \"tractor:wheels.rear_track_m\"\nuniform = { min = 1.4, max = 1.9 }");
        let shared = CaseRunner::new(&mass, "").unwrap();
        let mut seen = std::collections::BTreeSet::new();
        for (s, i) in [
            (&mass, 0),
            (&mass, 1),
            (&wheels, 0),
            (&mass, 2),
            (&wheels, 1),
            (&wheels, 2),
            (&mass, 3),
        ] {
            let fresh = CaseRunner::new(s, "").unwrap();
            let (a, b) = (document(&shared, s, i).unwrap(), document(&fresh, s, i).unwrap());
            assert_eq!(a, b, "case {i}");
            seen.insert(a.to_string());
        }
        assert_eq!(seen.len(), 7, "every case its own angle");
    }
}
