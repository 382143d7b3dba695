//! The `overturn.study.v1` file, exactly as written in TOML (see docs/studies.md).

use overturn_model::Analysis;
use serde::{Deserialize, Serialize};

use crate::error::StudyError;

/// The schema tag every study file must carry.
pub const STUDY_SCHEMA: &str = "overturn.study.v1";

/// How distributions are sampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sampling {
    /// Plain Monte Carlo (independent draws).
    #[default]
    Mc,
    /// Latin hypercube: each input's range cut into `samples` equally probable strata, each hit once.
    Lhs,
}

/// How grids combine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Combine {
    /// Every combination of the grids' values (the first `[[vary]]` varies slowest).
    #[default]
    Factorial,
    /// The grids' values side by side (all grids of equal length).
    Zip,
}

/// Which sensitivities the summary gives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sensitivity {
    /// None.
    None,
    /// Standardized regression coefficients (the default).
    #[default]
    Src,
    /// Sobol first-order and total indices from Saltelli's design, plus SRC.
    Sobol,
}

/// A whole study file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// Must be `overturn.study.v1`.
    pub schema: String,
    /// Name shown in every output.
    pub name: String,
    /// The tractor file, relative to the study file.
    pub tractor: String,
    /// The scenario file (handling and impact), relative to the study file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<String>,
    /// The analysis every case runs.
    #[serde(serialize_with = "analysis_name")]
    pub analysis: Analysis,
    /// The analysis's options: the command's flag names and units (passed through).
    #[serde(default, skip_serializing_if = "toml::Table::is_empty")]
    pub options: toml::Table,
    /// Draws per grid point (Monte Carlo, LHS) or base samples N (Sobol).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<u64>,
    /// Seed of every random number of the study. Default 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// `mc` (default) or `lhs`.
    #[serde(default)]
    pub sampling: Sampling,
    /// `factorial` (default) or `zip`.
    #[serde(default)]
    pub combine: Combine,
    /// `src` (default), `sobol` or `none`.
    #[serde(default)]
    pub sensitivity: Sensitivity,
    /// The varied inputs.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub vary: Vec<VaryBlock>,
    /// Groups of correlated normal inputs.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub correlated: Vec<CorrelatedBlock>,
    /// The outputs read from each case's analysis document.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub output: Vec<OutputBlock>,
}

/// The study file's spelling of the analysis.
fn analysis_name<S: serde::Serializer>(a: &Analysis, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_str(a.name())
}

/// `{ mean, std }`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeanStd {
    /// Mean.
    pub mean: f64,
    /// Standard deviation.
    pub std: f64,
}

/// `{ min, max }`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MinMax {
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
}

/// `{ min, mode, max }`.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MinModeMax {
    /// Lower bound.
    pub min: f64,
    /// Most likely value.
    pub mode: f64,
    /// Upper bound.
    pub max: f64,
}

/// `add_mass = { at_m = [x, y, z] }`: the varied value is a mass in kg added at a point.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AddMassBlock {
    /// The masses, kg, written in the block instead of the entry's `values`:
    /// one mass (an implement carried in every case) or a list of them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mass_kg: Option<toml::Value>,
    /// Where the mass is added, vehicle axes, m.
    #[serde(deserialize_with = "overturn_model::exact::array")]
    pub at_m: [f64; 3],
    /// The mass is wheel ballast: also added to `wheels.rear_wheels_mass_kg`. Default false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub rear_wheels: bool,
}

/// One `[[vary]]` entry.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VaryBlock {
    /// `tractor:PATH`, `scenario:PATH` or `option:PATH` (or `add_mass` instead).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub key: Option<String>,
    /// Add a mass at a point instead of setting a key.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub add_mass: Option<AddMassBlock>,
    /// Column name. Default: the key (`add_mass_kg` for `add_mass`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Grid of values as written.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<toml::Value>>,
    /// Grid `[first, last, n]`, equally spaced.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linspace: Option<(f64, f64, u64)>,
    /// Grid `[first, last, n]`, geometrically spaced (first, last > 0: values, not decades).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub logspace: Option<(f64, f64, u64)>,
    /// Normal distribution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub normal: Option<MeanStd>,
    /// Uniform distribution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uniform: Option<MinMax>,
    /// Triangular distribution.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub triangular: Option<MinModeMax>,
    /// Log-normal distribution: mean and std of the variable itself.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lognormal: Option<MeanStd>,
    /// Truncate a distribution to `[lo, hi]`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "overturn_model::exact::option"
    )]
    pub truncate: Option<[f64; 2]>,
    /// The values are factors on the base file's value. Default false.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub relative: bool,
}

/// Where a covariance matrix is read from: a JSON document (e.g. `overturn cog --format json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CovarianceFrom {
    /// The document, relative to the study file.
    pub document: String,
    /// Path of the k×k matrix in it. Default `cog_covariance_m2`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub path: Option<String>,
}

/// The default `covariance_from.path`.
pub const DEFAULT_COVARIANCE_PATH: &str = "cog_covariance_m2";

/// One `[[correlated]]` group: jointly normal inputs.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CorrelatedBlock {
    /// The keys (`tractor:`, `scenario:` or `option:` paths).
    pub keys: Vec<String>,
    /// Column names. Default: the keys.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub names: Option<Vec<String>>,
    /// Means. Default: the base files' values at the keys.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean: Option<Vec<f64>>,
    /// Covariance matrix, k×k, in the keys' units squared.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub covariance: Option<Vec<Vec<f64>>>,
    /// Or: read the matrix from a JSON document.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub covariance_from: Option<CovarianceFrom>,
}

/// `thresholds = { below, above }`.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Thresholds {
    /// Report P(output < below).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub below: Option<f64>,
    /// Report P(output > above).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub above: Option<f64>,
}

/// One `[[output]]` entry.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputBlock {
    /// Dotted path into the analysis's JSON document, `[i]` for array elements.
    pub path: String,
    /// Column name. Default: the path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Exceedance thresholds.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thresholds: Option<Thresholds>,
}

impl StudyFile {
    /// Parse a study file. Unknown keys, wrong types and a wrong schema are errors
    /// naming the line and key; the values are checked by [`crate::Study::new`].
    pub fn from_toml_str(text: &str) -> Result<StudyFile, StudyError> {
        let f: StudyFile = overturn_model::error::parse_toml_schema(text, "study file", STUDY_SCHEMA)?;
        if f.schema != STUDY_SCHEMA {
            return Err(StudyError::invalid(
                "schema",
                format!("\"{}\"", f.schema),
                format!("must be \"{STUDY_SCHEMA}\""),
            ));
        }
        Ok(f)
    }

    /// The files the study names besides itself (tractor, scenario, covariance
    /// documents), as written (relative to the study file): the caller reads them
    /// and hands their text to [`crate::Study::new`] in a [`crate::BaseFiles`].
    pub fn documents(&self) -> Vec<&str> {
        self.correlated
            .iter()
            .filter_map(|c| c.covariance_from.as_ref().map(|d| d.document.as_str()))
            .collect()
    }

    /// The study as canonical text: the parsed file written back with sorted keys
    /// and shortest round-trip numbers, so that comments and layout do not change
    /// the study hash.
    pub fn canonical_text(&self) -> String {
        let v = toml::Value::try_from(self).expect("a parsed study file serialises");
        let mut s = String::new();
        canonical(&v, &mut s);
        s
    }
}

fn canonical(v: &toml::Value, out: &mut String) {
    match v {
        toml::Value::String(s) => out.push_str(&format!("{s:?}")),
        toml::Value::Integer(i) => out.push_str(&i.to_string()),
        toml::Value::Float(x) => out.push_str(&format!("{x:?}")),
        toml::Value::Boolean(b) => out.push_str(&b.to_string()),
        toml::Value::Datetime(d) => out.push_str(&d.to_string()),
        toml::Value::Array(a) => {
            out.push('[');
            for (i, x) in a.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                canonical(x, out);
            }
            out.push(']');
        }
        toml::Value::Table(t) => {
            let mut keys: Vec<&String> = t.keys().collect();
            keys.sort();
            out.push('{');
            for (i, k) in keys.into_iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&format!("{k:?}="));
                canonical(&t[k], out);
            }
            out.push('}');
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MINIMAL: &str = r#"
schema = "overturn.study.v1"
name = "n"
tractor = "t.toml"
analysis = "static"
[[output]]
path = "a"
"#;

    #[test]
    fn minimal_file_parses_with_defaults() {
        let f = StudyFile::from_toml_str(MINIMAL).unwrap();
        assert_eq!(f.sampling, Sampling::Mc);
        assert_eq!(f.combine, Combine::Factorial);
        assert_eq!(f.sensitivity, Sensitivity::Src);
        assert!(f.vary.is_empty());
    }

    #[test]
    fn unknown_key_is_named() {
        let text = format!("{MINIMAL}\n[[vary]]\nkey = \"tractor:mass.total_kg\"\nvalue = [1.0]\n");
        let e = StudyFile::from_toml_str(&text).unwrap_err().to_string();
        assert!(e.contains("vary.value") && e.contains("unknown key"), "{e}");
    }

    #[test]
    fn canonical_text_ignores_layout_and_comments() {
        let a = StudyFile::from_toml_str(MINIMAL).unwrap().canonical_text();
        let b = StudyFile::from_toml_str(&format!(
            "# comment\n{}",
            MINIMAL.replace("name = \"n\"", "name=\"n\"  ")
        ))
        .unwrap()
        .canonical_text();
        assert_eq!(a, b);
    }
}
