//! # overturn-analysis
//!
//! One interface to every analysis, shared by the `overturn` subcommands, the
//! study engine and any other front end: for each analysis an options struct
//! that reads a TOML table with the command's option names and units
//! (`side`, `increment_deg`, `radius_m`: the flag's name with the unit suffix
//! of the JSON documents; unknown keys refused, listing the valid ones;
//! defaults those of the flags), and a `run` that takes a validated
//! [`Tractor`] (and a scenario file's text for handling and impact) and gives
//! the command's document. [`document`] does all of it from a table and
//! returns the JSON document as a [`serde_json::Value`], the same document
//! `overturn <analysis> --format json` prints.
//!
//! No files, no printing, no argument parsing: the caller reads the files.
//!
//! ```
//! use overturn_analysis::{document, Analysis};
//! let t = overturn_model::Tractor::from_toml_str(
//!     &overturn_testkit::example_text("rigid_box.toml"), "rigid_box.toml").unwrap();
//! let options: toml::Table = toml::from_str("heading_step_deg = 5.0").unwrap();
//! let doc = document(Analysis::Static, &t, None, &options).unwrap();
//! assert_eq!(doc["schema"], "overturn.static.v1");
//! let bad: toml::Table = toml::from_str("heading_stp_deg = 5.0").unwrap();
//! let e = document(Analysis::Static, &t, None, &bad).unwrap_err();
//! assert!(e.to_string().contains("heading_stp_deg") && e.to_string().contains("heading_step_deg"));
//! ```

use overturn_model::{Problem, Tractor};
use overturn_study::CaseDocument;
use serde::de::DeserializeOwned;
use serde::Serialize;

pub mod backward;
pub mod ballast;
pub mod cases;
pub mod check;
pub mod cog;
pub mod drive;
pub mod handling;
pub mod impact;
pub mod input;
pub mod report;
pub mod scale;
pub mod statics;
pub mod tilt;
pub mod turn;

/// The analyses by name (the study file's `analysis` key is the same type).
pub use overturn_model::Analysis;

/// Why an analysis gave no document.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    /// The options or the scenario are invalid (unknown or mistyped keys,
    /// values out of range, a scenario file that fails validation): the
    /// message names the key, the value and the constraint.
    #[error("{0}")]
    Invalid(String),
    /// One option out of its range or inconsistent with another: its key (the
    /// option's name, `bank_height_m`), the value and the constraint, so that
    /// a front end can name its own spelling of the option (`--bank-height`).
    #[error("{0}")]
    Option(Problem),
    /// The same, as the validation problems (each naming its key, value and
    /// constraint) after a line saying what was invalid; a front end can
    /// rename the keys (the command line to its flags).
    #[error("{context}\n{}", overturn_model::ModelError::Invalid(.problems.clone()))]
    Problems {
        /// What was invalid, e.g. "invalid handling scenario (after the command-line options)".
        context: String,
        /// The problems.
        problems: Vec<Problem>,
    },
    /// The analysis itself failed (invalid tractor for this analysis, numerical failure).
    #[error(transparent)]
    Failed(Box<dyn std::error::Error + Send + Sync + 'static>),
}

impl AnalysisError {
    /// An invalid option value.
    pub fn option(key: &str, value: impl std::fmt::Display, constraint: impl Into<String>) -> Self {
        AnalysisError::Option(Problem::new(key, value, constraint))
    }

    /// A failure of the analysis.
    pub fn failed(e: impl std::error::Error + Send + Sync + 'static) -> Self {
        AnalysisError::Failed(Box::new(e))
    }

    /// Whether the input (options, scenario) is at fault rather than the analysis.
    pub fn is_invalid_input(&self) -> bool {
        matches!(
            self,
            AnalysisError::Invalid(_) | AnalysisError::Option(_) | AnalysisError::Problems { .. }
        )
    }

    /// The key, value and constraint of the (first) problem, where the error
    /// has them as values: an invalid option, a validation problem, or a
    /// library's invalid-value error (rigid3d, stability, roll-plane, planar).
    pub fn problem(&self) -> Option<Problem> {
        match self {
            AnalysisError::Option(p) => Some(p.clone()),
            AnalysisError::Problems { problems, .. } => problems.first().cloned(),
            AnalysisError::Invalid(_) => None,
            AnalysisError::Failed(b) => {
                if let Some(overturn_rigid3d::Rigid3dError::Invalid(p)) = b.downcast_ref() {
                    return Some(p.clone());
                }
                if let Some(overturn_stability::StabilityError::InvalidOption {
                    option,
                    value,
                    constraint,
                }) = b.downcast_ref()
                {
                    return Some(Problem::new(option, value, constraint.clone()));
                }
                if let Some(overturn_rollplane::RollPlaneError::Invalid { key, value, constraint }) = b.downcast_ref() {
                    return Some(Problem::new(key, value, constraint.clone()));
                }
                // The handling model refusing the tractor (a tracked one).
                if let Some(overturn_planar::PlanarError::Invalid(overturn_model::ModelError::Invalid(ps))) =
                    b.downcast_ref()
                {
                    return ps.first().cloned();
                }
                None
            }
        }
    }
}

macro_rules! failed_from {
    ($($t:ty),*) => {$(
        impl From<$t> for AnalysisError {
            fn from(e: $t) -> Self {
                AnalysisError::failed(e)
            }
        }
    )*};
}
failed_from!(
    overturn_stability::StabilityError,
    overturn_rigid3d::Rigid3dError,
    overturn_planar::PlanarError,
    overturn_rollplane::RollPlaneError
);

/// A scenario file's text and the name it is reported under.
#[derive(Debug, Clone, Copy)]
pub struct ScenarioText<'a> {
    /// The file's TOML text.
    pub text: &'a str,
    /// Its name in messages (the path as given).
    pub name: &'a str,
}

/// Options of an analysis from a TOML table (the study file's `options`):
/// unknown keys and wrong types refused with the key and the valid keys.
pub fn options_from_table<T: DeserializeOwned>(analysis: Analysis, table: &toml::Table) -> Result<T, AnalysisError> {
    deserialize_options(table).map_err(|m| {
        let m = mistyped_option(table, &m, deserialize_options::<T>).unwrap_or(m);
        AnalysisError::Invalid(format!("options of {}: {m}", analysis.name()))
    })
}

/// serde's type error names no key (`invalid type: string "ten", expected
/// f64`): the key whose table of one entry fails, with its value, in front of
/// it. An unknown key's message already names it (and lists the valid ones).
fn mistyped_option<T>(
    table: &toml::Table,
    message: &str,
    parse: impl Fn(&toml::Table) -> Result<T, String>,
) -> Option<String> {
    if message.starts_with("unknown field") {
        return None;
    }
    table.iter().find_map(|(k, v)| {
        let one = toml::Table::from_iter([(k.clone(), v.clone())]);
        parse(&one).err().map(|m| format!("`{k}` = {v}: {m}"))
    })
}

fn deserialize_options<T: DeserializeOwned>(table: &toml::Table) -> Result<T, String> {
    toml::Value::Table(table.clone())
        .try_into::<T>()
        .map_err(|e| e.message().trim().to_string())
}

/// Whether a table has only keys of the analysis's options, each of its type
/// (no range checks): the serde message, which lists the valid keys, if not.
pub fn options_parse(analysis: Analysis, table: &toml::Table) -> Result<(), String> {
    match analysis {
        Analysis::Static => deserialize_options::<statics::Options>(table).map(drop),
        Analysis::Turn => deserialize_options::<turn::Options>(table).map(drop),
        Analysis::Backward => deserialize_options::<backward::Options>(table).map(drop),
        Analysis::Scale => deserialize_options::<scale::Options>(table).map(drop),
        Analysis::Tilt => deserialize_options::<tilt::Options>(table).map(drop),
        Analysis::Drive => deserialize_options::<drive::Options>(table).map(drop),
        Analysis::Handling => deserialize_options::<handling::Options>(table).map(drop),
        Analysis::Impact => deserialize_options::<impact::Options>(table).map(drop),
    }
}

/// The JSON document of a command (`schema` first), as the command prints it.
pub fn document_value<D: Serialize>(schema: &str, doc: &D) -> serde_json::Value {
    overturn_report::document_value(schema, doc)
}

/// Check an analysis's options without running it (keys, types, ranges that
/// need no tractor).
pub fn check_options(analysis: Analysis, table: &toml::Table) -> Result<(), AnalysisError> {
    match analysis {
        Analysis::Static => options_from_table::<statics::Options>(analysis, table)?.check(),
        Analysis::Turn => options_from_table::<turn::Options>(analysis, table)?.check(),
        Analysis::Backward => options_from_table::<backward::Options>(analysis, table)?.check(),
        Analysis::Scale => options_from_table::<scale::Options>(analysis, table)?.check(),
        Analysis::Tilt => options_from_table::<tilt::Options>(analysis, table)?.check(),
        Analysis::Drive => options_from_table::<drive::Options>(analysis, table)?.check(),
        Analysis::Handling => options_from_table::<handling::Options>(analysis, table)?.check(),
        Analysis::Impact => options_from_table::<impact::Options>(analysis, table)?.check(),
    }
}

/// Run an analysis with options from a TOML table and return its JSON document,
/// the one `overturn <analysis> --format json` prints for the same tractor,
/// scenario and options. `scenario` is the scenario file of handling and impact
/// (ignored by the others; for handling and impact without one the `scenario`
/// option names a preset).
pub fn document(
    analysis: Analysis,
    tractor: &Tractor,
    scenario: Option<ScenarioText<'_>>,
    options: &toml::Table,
) -> Result<serde_json::Value, AnalysisError> {
    document_reading(analysis, tractor, scenario, options, Reads::All)
}

/// What a caller reads from a document.
#[derive(Debug, Clone, Copy)]
pub enum Reads<'a> {
    /// The whole document ([`document`]).
    All,
    /// Only these dotted paths (a study's outputs): the analysis may leave out
    /// what no path reaches (the static analysis's heading sweep,
    /// [`statics::parts_for_paths`]); the values at the paths are the same,
    /// bit for bit.
    Paths(&'a ReadPaths),
}

/// Dotted document paths, parsed once for the many documents read along them.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadPaths {
    texts: Vec<String>,
    /// `None` where a text does not parse: its reader gets the whole document.
    parsed: Option<Vec<Vec<overturn_study::Segment>>>,
}

impl ReadPaths {
    /// Parse `texts` (such as `sides.right.general.overturn_deg`).
    pub fn new<S: AsRef<str>>(texts: &[S]) -> ReadPaths {
        ReadPaths {
            texts: texts.iter().map(|t| t.as_ref().to_string()).collect(),
            parsed: texts
                .iter()
                .map(|t| overturn_study::parse_path("output", t.as_ref()).ok())
                .collect(),
        }
    }

    /// The paths as given.
    pub fn texts(&self) -> &[String] {
        &self.texts
    }
}

/// [`document`] for a caller that reads only `reads` of it.
pub fn document_reading(
    analysis: Analysis,
    tractor: &Tractor,
    scenario: Option<ScenarioText<'_>>,
    options: &toml::Table,
    reads: Reads<'_>,
) -> Result<serde_json::Value, AnalysisError> {
    warned_reading(analysis, tractor, scenario, options, reads).map(|d| d.value)
}

/// [`document_reading`] with the warnings that the command's text gives
/// when its results are unreliable (an energy audit closing above 1 %).
fn warned_reading(
    analysis: Analysis,
    tractor: &Tractor,
    scenario: Option<ScenarioText<'_>>,
    options: &toml::Table,
    reads: Reads<'_>,
) -> Result<CaseDocument, AnalysisError> {
    use overturn_report as r;
    let plain = |value| CaseDocument {
        value,
        warnings: Vec::new(),
    };
    Ok(match analysis {
        Analysis::Static => {
            let mut o: statics::Options = options_from_table(analysis, options)?;
            if let Reads::Paths(p) = reads {
                o.parts = statics::parts_for_paths(p.texts());
            }
            let run = statics::run(tractor, &o).map_err(|e| rename_options(e, statics::OPTION_KEYS))?;
            plain(value_reading(r::statics::SCHEMA, &run.doc, reads))
        }
        Analysis::Turn => {
            let run = turn::run(tractor, &options_from_table(analysis, options)?)
                .map_err(|e| rename_options(e, turn::OPTION_KEYS))?;
            plain(value_reading(r::turn::SCHEMA, &run.doc, reads))
        }
        Analysis::Backward => {
            let run = backward::run(tractor, &options_from_table(analysis, options)?)
                .map_err(|e| rename_options(e, backward::OPTION_KEYS))?;
            plain(value_reading(r::backward::SCHEMA, &run.doc, reads))
        }
        Analysis::Scale => {
            let run = scale::run(tractor, &options_from_table(analysis, options)?, None)
                .map_err(|e| rename_options(e, scale::OPTION_KEYS))?;
            plain(value_reading(r::scale::SCHEMA, &run.doc, reads))
        }
        Analysis::Tilt => {
            let run = tilt::run(tractor, &options_from_table(analysis, options)?)
                .map_err(|e| rename_rigid3d(e, tilt::OPTION_KEYS))?;
            CaseDocument {
                value: value_reading(r::tilt::SCHEMA, &run.doc, reads),
                warnings: r::tilt::unreliable(&run.doc).into_iter().collect(),
            }
        }
        Analysis::Drive => {
            let run = drive::run(tractor, &options_from_table(analysis, options)?, false)
                .map_err(|e| rename_rigid3d(e, drive::OPTION_KEYS))?;
            CaseDocument {
                value: value_reading(r::drive::SCHEMA, &run.doc, reads),
                warnings: r::drive::unreliable(&run.doc).into_iter().collect(),
            }
        }
        Analysis::Handling => {
            let run = handling::run(tractor, &options_from_table(analysis, options)?, scenario)?;
            plain(value_reading(r::handling::SCHEMA, &run.doc, reads))
        }
        Analysis::Impact => {
            let run = impact::run(tractor, &options_from_table(analysis, options)?, scenario)
                .map_err(|e| rename_options(e, impact::OPTION_KEYS))?;
            CaseDocument {
                value: value_reading(r::impact::SCHEMA, &run.doc, reads),
                warnings: r::impact::unreliable(&run.doc),
            }
        }
    })
}

/// The document, or for a reader of some paths only what they reach
/// (`overturn_report::document_value_at`: the same values at those paths). A
/// path that leaves it (`overturn_study::json_reach`; one through a null or
/// past an array's end stays: a missing output either way) gets the whole
/// document, so that the reader's message lists the paths the document has.
fn value_reading<D: Serialize>(schema: &str, doc: &D, reads: Reads<'_>) -> serde_json::Value {
    if let Reads::Paths(paths) = reads {
        let pruned = paths.parsed.as_ref().and_then(|p| {
            overturn_report::document_value_at(schema, doc, p)
                .filter(|v| p.iter().all(|p| overturn_study::json_reach(v, p).is_some()))
        });
        if let Some(v) = pruned {
            return v;
        }
    }
    document_value(schema, doc)
}

/// [`document_reading`] from the TOML trees of the files (as a study edits
/// them), with the analysis's warnings that its results are unreliable: the
/// tractor tree goes through the normal parse and validation of a tractor
/// file, a configuration tree (where the study's `tractor` names a
/// configuration file) through a configuration file's, with its loads at
/// their file positions, the scenario tree is written back to TOML for the
/// scenario's parser (`scenario_name` names it in messages). An invalid tree
/// is [`AnalysisError::Invalid`].
pub fn document_from_trees(
    analysis: Analysis,
    tractor: toml::Value,
    configuration: Option<&toml::Value>,
    scenario: Option<&toml::Value>,
    scenario_name: &str,
    options: &toml::Table,
    reads: Reads<'_>,
) -> Result<CaseDocument, AnalysisError> {
    let file: overturn_model::TractorFile = tractor
        .try_into()
        .map_err(|e: toml::de::Error| AnalysisError::Invalid(format!("tractor file: {}", e.message().trim())))?;
    document_from_file(analysis, &file, configuration, scenario, scenario_name, options, reads)
}

/// [`document_from_trees`] with the tractor file already read: its
/// validation (with the configuration's loads), then the analysis.
pub fn document_from_file(
    analysis: Analysis,
    file: &overturn_model::TractorFile,
    configuration: Option<&toml::Value>,
    scenario: Option<&toml::Value>,
    scenario_name: &str,
    options: &toml::Table,
    reads: Reads<'_>,
) -> Result<CaseDocument, AnalysisError> {
    let trees = Trees {
        configuration,
        scenario,
        scenario_name,
    };
    document_from_file_with(analysis, file, None, trees, options, reads)
}

/// The trees beside a case's tractor file ([`document_from_file`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Trees<'a> {
    pub configuration: Option<&'a toml::Value>,
    pub scenario: Option<&'a toml::Value>,
    pub scenario_name: &'a str,
}

/// [`document_from_file`]; with `massless`, the tables of `file` other than
/// `[mass]` and `[[parts]]` checked beforehand (`Tractor::from_file_with`:
/// the same tractor or problems).
pub(crate) fn document_from_file_with(
    analysis: Analysis,
    file: &overturn_model::TractorFile,
    massless: Option<&overturn_model::MasslessTables>,
    Trees {
        configuration,
        scenario,
        scenario_name,
    }: Trees<'_>,
    options: &toml::Table,
    reads: Reads<'_>,
) -> Result<CaseDocument, AnalysisError> {
    let t = match configuration {
        None => match massless {
            Some(m) => Tractor::from_file_with(file, m),
            None => Tractor::from_file(file),
        }
        .map_err(|e| AnalysisError::Invalid(format!("tractor file: {e}")))?,
        Some(tree) => {
            let invalid = |e: String| AnalysisError::Invalid(format!("configuration file: {e}"));
            let c: overturn_model::ConfigurationFile = tree
                .clone()
                .try_into()
                .map_err(|e: toml::de::Error| invalid(e.message().trim().to_string()))?;
            overturn_model::Configuration::from_tractor_file(file)
                .map_err(|e| AnalysisError::Invalid(format!("tractor file: {e}")))?
                .with_file(&c)
                .and_then(|conf| conf.tractor(&Default::default()))
                .map_err(|e| invalid(e.to_string()))?
        }
    };
    let text = match scenario {
        Some(s) => Some(toml::to_string(s).map_err(|e| AnalysisError::Invalid(format!("scenario file: {e}")))?),
        None => None,
    };
    let scenario = text.as_deref().map(|text| ScenarioText {
        text,
        name: scenario_name,
    });
    warned_reading(analysis, &t, scenario, options, reads)
}

/// A domain key of a library's options (`tilt.increment`, in the library's
/// unit), the option that sets it (`increment_deg`) and the conversion from
/// the library's unit to the option's.
#[derive(Debug, Clone, Copy)]
pub struct OptionKey {
    /// Domain key, e.g. `tilt.increment`.
    pub domain: &'static str,
    /// Option key, e.g. `increment_deg`.
    pub option: &'static str,
    /// Library unit to option unit.
    pub to_option_unit: fn(f64) -> f64,
}

pub(crate) const fn option_key(
    domain: &'static str,
    option: &'static str,
    to_option_unit: fn(f64) -> f64,
) -> OptionKey {
    OptionKey {
        domain,
        option,
        to_option_unit,
    }
}

pub(crate) fn same(v: f64) -> f64 {
    v
}

/// A rigid3d problem with a domain key that an option sets becomes an invalid
/// option with that option's key and unit (`tilt.increment` = 0.0873 rad →
/// `increment_deg` = 5); other errors are kept. [`document`] does this for the
/// options tables of front ends and studies; the subcommands map the same
/// domain keys to their flags.
pub fn rename_rigid3d(e: AnalysisError, keys: &[OptionKey]) -> AnalysisError {
    let AnalysisError::Failed(b) = e else {
        return e;
    };
    match b.downcast::<overturn_rigid3d::Rigid3dError>() {
        Ok(r) => match *r {
            overturn_rigid3d::Rigid3dError::Invalid(p) => match keys.iter().find(|k| k.domain == p.key) {
                Some(k) => {
                    let value = match p.value.parse::<f64>() {
                        Ok(v) => short_number((k.to_option_unit)(v)),
                        Err(_) => p.value,
                    };
                    AnalysisError::option(k.option, value, rename_constraint(&p.constraint, k, keys))
                }
                None => AnalysisError::failed(overturn_rigid3d::Rigid3dError::Invalid(p)),
            },
            other => AnalysisError::failed(other),
        },
        Err(b) => AnalysisError::Failed(b),
    }
}

/// [`rename_rigid3d`] for the stability and roll-plane libraries too: an
/// invalid-option error with a domain key that an option sets
/// (`static.heading_step` in rad) becomes an invalid option with that
/// option's key and unit (`heading_step_deg` in degrees); other errors are kept.
pub fn rename_options(e: AnalysisError, keys: &[OptionKey]) -> AnalysisError {
    let AnalysisError::Failed(b) = e else {
        return e;
    };
    let renamed = |key: &str, value: String, constraint: String| {
        keys.iter().find(|k| k.domain == key).map(|k| {
            let value = match value.parse::<f64>() {
                Ok(v) => short_number((k.to_option_unit)(v)),
                Err(_) => value.clone(),
            };
            AnalysisError::option(k.option, value, rename_constraint(&constraint, k, keys))
        })
    };
    let b = match b.downcast::<overturn_stability::StabilityError>() {
        Ok(s) => {
            return match *s {
                overturn_stability::StabilityError::InvalidOption {
                    option,
                    value,
                    constraint,
                } => renamed(&option, value.clone(), constraint.clone()).unwrap_or_else(|| {
                    AnalysisError::failed(overturn_stability::StabilityError::InvalidOption {
                        option,
                        value,
                        constraint,
                    })
                }),
                other => AnalysisError::failed(other),
            }
        }
        Err(b) => b,
    };
    let b = match b.downcast::<overturn_rollplane::RollPlaneError>() {
        Ok(r) => {
            return match *r {
                overturn_rollplane::RollPlaneError::Invalid { key, value, constraint } => {
                    renamed(&key, value.clone(), constraint.clone()).unwrap_or_else(|| {
                        AnalysisError::failed(overturn_rollplane::RollPlaneError::Invalid { key, value, constraint })
                    })
                }
                other => AnalysisError::failed(other),
            }
        }
        Err(b) => b,
    };
    rename_rigid3d(AnalysisError::Failed(b), keys)
}

/// The constraint in the options' words: the domain keys it names become
/// their options, and a number followed by the library's unit is converted to
/// the option's (`0.0873 rad` → `5°` for an option in degrees, `m/s` → `km/h`
/// for one in km/h), as the command line does for its flags.
fn rename_constraint(text: &str, own: &OptionKey, keys: &[OptionKey]) -> String {
    let mut text = text.to_string();
    for k in keys {
        text = text.replace(k.domain, k.option);
    }
    let units = if own.option.ends_with("_deg_s") {
        ("rad/s", "°/s")
    } else if own.option.ends_with("_deg") {
        ("rad", "°")
    } else if own.option.ends_with("_kmh") {
        ("m/s", " km/h")
    } else {
        return text;
    };
    convert_units(&text, units, own.to_option_unit)
}

/// A constraint with every number followed by the unit `units.0` converted by
/// `to` and followed by `units.1` instead (`0.0873 rad` → `5°`); a unit that
/// only begins like `units.0` (`m/s²` for `m/s`) is left alone. The front ends
/// use it to state a library's constraint in their own units.
pub fn convert_units(text: &str, units: (&str, &str), to: fn(f64) -> f64) -> String {
    let words: Vec<&str> = text.split(' ').collect();
    let mut out: Vec<String> = Vec::with_capacity(words.len());
    let mut i = 0;
    while i < words.len() {
        let w = words[i];
        let number = w
            .find(|c: char| c.is_ascii_digit() || c == '-' || c == '.')
            .and_then(|s| w[s..].parse::<f64>().ok().map(|v| (s, v)));
        let rest = words
            .get(i + 1)
            .and_then(|n| n.strip_prefix(units.0))
            .filter(|rest| !rest.starts_with(|c: char| c.is_alphanumeric() || c == '/' || c == '²'));
        if let (Some((s, v)), Some(rest)) = (number, rest) {
            out.push(format!("{}{}{}{rest}", &w[..s], short_number(to(v)), units.1));
            i += 2;
        } else {
            out.push(w.to_string());
            i += 1;
        }
    }
    out.join(" ")
}

/// A number for a message: as computed where short; in scientific notation
/// where its decimal form is mostly zeros (1e-12); else to six significant digits.
pub fn short_number(v: f64) -> String {
    let s = v.to_string();
    if s.len() <= 12 || !v.is_finite() || v == 0.0 {
        return s;
    }
    let scientific = format!("{v:e}");
    if scientific.len() + 4 < s.len() {
        return scientific;
    }
    let digits = (5 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// `Ok` for a finite number, else an option error.
pub(crate) fn finite(key: &str, v: f64) -> Result<(), AnalysisError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(AnalysisError::option(key, v, "must be a finite number"))
    }
}

/// `Ok` for `None` or a positive finite number.
pub(crate) fn positive(key: &str, v: Option<f64>) -> Result<(), AnalysisError> {
    match v {
        Some(v) if !(v.is_finite() && v > 0.0) => Err(AnalysisError::option(key, v, "must be a positive number")),
        _ => Ok(()),
    }
}

/// A heading other than 0 means nothing on level ground.
pub(crate) fn heading_needs_slope(slope_deg: f64, heading_deg: f64) -> Result<(), AnalysisError> {
    if slope_deg == 0.0 && heading_deg != 0.0 {
        return Err(AnalysisError::option(
            "heading_deg",
            heading_deg,
            "a heading needs a slope: give slope_deg as well",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tractor(name: &str) -> Tractor {
        Tractor::from_toml_str(&overturn_testkit::example_text(name), name).unwrap()
    }

    /// Every leaf path of a JSON value (numbers, booleans, nulls, strings), in order.
    fn leaf_paths(v: &serde_json::Value, at: String, out: &mut Vec<String>) {
        match v {
            serde_json::Value::Object(m) => m.iter().for_each(|(k, v)| {
                let p = if at.is_empty() { k.clone() } else { format!("{at}.{k}") };
                leaf_paths(v, p, out)
            }),
            serde_json::Value::Array(a) => a
                .iter()
                .enumerate()
                .for_each(|(i, v)| leaf_paths(v, format!("{at}[{i}]"), out)),
            _ => out.push(at),
        }
    }

    fn at<'a>(v: &'a serde_json::Value, path: &str) -> Option<&'a serde_json::Value> {
        overturn_study::json_at(v, &overturn_study::parse_path("path", path).unwrap())
    }

    /// A reader of some paths gets the values the whole document has there,
    /// bit for bit: the static analysis without the heading sweep unless a
    /// path reads a heading, without the compliant lateral angle unless one
    /// reads it; and a document pruned to those paths.
    #[test]
    fn static_parts_leave_the_read_values_unchanged() {
        let sides = [
            "sides.right.general.overturn_deg".to_string(),
            "sides.left.classical.falling_angle_deg".to_string(),
            "longitudinal.facing_uphill_deg".to_string(),
            "static_sidelong_falling_angle_deg".to_string(),
        ];
        let parts = statics::parts_for_paths(&sides);
        assert!(!parts.heading_sweep && !parts.compliant_lateral && !parts.contact_curves);
        let compliant = ["compliant_falling_angle.right_deg".to_string()];
        assert!(statics::parts_for_paths(&compliant).compliant_lateral);
        let heading = ["by_heading[90].critical_slope_deg".to_string()];
        assert!(statics::parts_for_paths(&heading).heading_sweep);
        for name in [
            "rigid_box.toml",
            "reference_4wd.toml",
            "narrow_track_4wd.toml",
            "daeho_rt135.toml",
            "fiat_666dt.toml",
            "tracked_miniature_1to11.toml",
        ] {
            let t = tractor(name);
            for options in ["", "compliance = true"] {
                let options: toml::Table = toml::from_str(options).unwrap();
                let Ok(full) = document(Analysis::Static, &t, None, &options) else {
                    continue;
                };
                for reads in [&sides[..], &compliant, &heading] {
                    let part = document_reading(
                        Analysis::Static,
                        &t,
                        None,
                        &options,
                        Reads::Paths(&ReadPaths::new(reads)),
                    )
                    .unwrap();
                    for p in reads {
                        let (a, b) = (at(&part, p), at(&full, p));
                        assert_eq!(a.map(|v| v.to_string()), b.map(|v| v.to_string()), "{name}: {p}");
                    }
                    if reads.iter().all(|p| at(&part, p).is_some()) {
                        assert!(part.get("method").is_none(), "pruned: {name}");
                    }
                }
            }
        }
    }

    /// A document pruned to any of its paths holds the same JSON there as the
    /// whole document (every leaf of static, turn, backward, scale and impact
    /// documents, one path at a time and all of them at once); a path the
    /// document lacks gets the whole document (for the reader's message).
    #[test]
    fn pruned_documents_hold_the_whole_documents_values() {
        let t = tractor("reference_4wd.toml");
        let impact: toml::Table = toml::from_str("scenario = \"bank\"\nduration_s = 1.0").unwrap();
        let cases = [
            (Analysis::Static, toml::Table::new()),
            (Analysis::Turn, toml::Table::new()),
            (Analysis::Backward, toml::Table::new()),
            (Analysis::Scale, toml::from_str("scale = 10.0").unwrap()),
            (Analysis::Impact, impact),
        ];
        for (analysis, options) in cases {
            let full = document(analysis, &t, None, &options).unwrap();
            let mut paths = Vec::new();
            leaf_paths(&full, String::new(), &mut paths);
            assert!(paths.len() > 10, "{analysis:?}");
            // Every 7th leaf (the static document has thousands), and the last.
            let some: Vec<String> = paths.iter().step_by(7).chain(paths.last()).cloned().collect();
            for p in &some {
                let one = ReadPaths::new(std::slice::from_ref(p));
                let part = document_reading(analysis, &t, None, &options, Reads::Paths(&one)).unwrap();
                assert_eq!(
                    at(&part, p).map(|v| v.to_string()),
                    at(&full, p).map(|v| v.to_string()),
                    "{analysis:?}: {p}"
                );
                assert!(
                    part.to_string().len() < full.to_string().len(),
                    "{analysis:?}: {p} pruned"
                );
            }
            let part = document_reading(analysis, &t, None, &options, Reads::Paths(&ReadPaths::new(&some))).unwrap();
            for p in &some {
                assert_eq!(at(&part, p), at(&full, p), "{analysis:?}: {p} among all");
            }
            let missing = ["no.such[3].path".to_string()];
            let part = document_reading(analysis, &t, None, &options, Reads::Paths(&ReadPaths::new(&missing))).unwrap();
            let keys = |v: &serde_json::Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
            assert_eq!(keys(&part), keys(&full), "{analysis:?}: the whole document");
        }
        // A path through a null (no printed model without a material) or past
        // an array's end reaches no value in the whole document either: the
        // document stays pruned, not built whole for every case.
        let scale: toml::Table = toml::from_str("scale = 10.0").unwrap();
        let beyond = ["printed.printed_mass_kg".to_string(), "model_cog_m[7]".to_string()];
        let part = document_reading(
            Analysis::Scale,
            &t,
            None,
            &scale,
            Reads::Paths(&ReadPaths::new(&beyond)),
        )
        .unwrap();
        assert_eq!(part["printed"], serde_json::Value::Null, "{part}");
        assert!(part.get("model_mass_kg").is_none(), "pruned: {part}");
    }

    /// A library check of the statics names the option in the option's unit,
    /// its constraint too.
    #[test]
    fn static_errors_name_the_option_keys_in_degrees() {
        let t = tractor("rigid_box.toml");
        let options: toml::Table = toml::from_str("heading_step_deg = -1.0").unwrap();
        let e = document(Analysis::Static, &t, None, &options).unwrap_err();
        let p = e.problem().expect("a problem");
        assert_eq!((p.key.as_str(), p.value.as_str()), ("heading_step_deg", "-1"), "{e}");
        assert!(
            !p.constraint.contains("rad") && !p.constraint.contains("static."),
            "{e}"
        );
        assert!(e.is_invalid_input(), "{e}");
    }

    /// The test's own checks name the option that the table set, in its unit.
    #[test]
    fn tilt_and_drive_errors_name_the_option_keys() {
        let t = tractor("rigid_box.toml");
        let options: toml::Table = toml::from_str("increment_deg = 10.0").unwrap();
        let e = document(Analysis::Tilt, &t, None, &options).unwrap_err();
        assert!(e.is_invalid_input(), "{e}");
        let text = e.to_string();
        assert!(text.starts_with("`increment_deg` = 10"), "{text}");
        assert!(!text.contains("tilt."), "{text}");
        let options: toml::Table = toml::from_str("speed_kmh = 2.0\nsteer_deg = 10.0\nduration_s = -1.0").unwrap();
        let e = document(Analysis::Drive, &t, None, &options).unwrap_err();
        let text = e.to_string();
        assert!(text.starts_with("`duration_s` = -1"), "{text}");
        assert!(e.is_invalid_input(), "{text}");
    }
}
