//! The checked study: its inputs, the cases they make, and how a case edits
//! the base files' TOML trees.

use std::collections::{BTreeMap, HashSet};

use rand_chacha::ChaCha20Rng;
use rand_core::{RngCore, SeedableRng};
use serde::Serialize;

use overturn_model::Analysis;

use crate::dist::{cholesky_psd, normal_quantile, Marginal, Permutation};
use crate::error::{Problem, Problems, StudyError};
use crate::file::{Combine, CorrelatedBlock, Sampling, Sensitivity, StudyFile, VaryBlock, DEFAULT_COVARIANCE_PATH};
use crate::paths::{self, locate, missing_leaf_problem, parse_path, Reached, Segment, Slot};

mod file_edits;
pub use file_edits::FileEdits;

/// Most cases one study may have (2⁴⁸).
pub const MAX_CASES: u64 = 1 << 48;

/// Stream numbers at the top of the range are kept for the study's own uses;
/// case streams are sample indices, far below.
const STREAM_LHS_KEYS: u64 = u64::MAX;
pub(crate) const STREAM_BOOTSTRAP: u64 = u64::MAX - 1;

/// The texts of the files a study names (the caller reads them; this crate does no I/O).
#[derive(Debug, Clone, Default)]
pub struct BaseFiles {
    /// The tractor file's text: where the study's `tractor` names a
    /// configuration file, the text of the tractor file it names.
    pub tractor: String,
    /// The configuration file's text (`overturn.configuration.v1`), where the
    /// study's `tractor` names one.
    pub configuration: Option<String>,
    /// The scenario file's text, if the study names one.
    pub scenario: Option<String>,
    /// The covariance documents (JSON text), keyed by the name the study file gives
    /// ([`StudyFile::documents`]).
    pub documents: BTreeMap<String, String>,
}

/// The value of one varied input in one case.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
#[serde(untagged)]
pub enum InputValue {
    /// A number in the key's file unit (kg for `add_mass`).
    Number(f64),
    /// A string from a `values` grid.
    Text(String),
    /// A boolean from a `values` grid.
    Bool(bool),
}

impl InputValue {
    /// The number, if it is one.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            InputValue::Number(x) => Some(*x),
            _ => None,
        }
    }

    fn to_toml(&self) -> toml::Value {
        match self {
            InputValue::Number(x) => toml::Value::Float(*x),
            InputValue::Text(s) => toml::Value::String(s.clone()),
            InputValue::Bool(b) => toml::Value::Boolean(*b),
        }
    }
}

impl std::fmt::Display for InputValue {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            InputValue::Number(x) => write!(f, "{x}"),
            InputValue::Text(s) => write!(f, "\"{s}\""),
            InputValue::Bool(b) => write!(f, "{b}"),
        }
    }
}

/// One case: its index and the value of every input, in the study's input order.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Case index, 0-based.
    pub index: u64,
    /// Values in the order of [`Study::inputs`].
    pub values: Vec<InputValue>,
}

/// Which file a key edits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
enum Target {
    Tractor,
    Configuration,
    Scenario,
    Option,
}

#[derive(Debug, Clone)]
enum Edit {
    Set { target: Target, path: Vec<Segment> },
    AddMass { at: [f64; 3], rear_wheels: bool },
}

#[derive(Debug, Clone)]
enum Source {
    Grid { axis: usize },
    Marginal { dim: usize, dist: Marginal },
    Correlated { group: usize, component: usize },
}

#[derive(Debug, Clone)]
struct Input {
    name: String,
    key: String,
    kind: &'static str,
    edit: Edit,
    source: Source,
    /// `relative = true`: the base file's value that the draws multiply.
    factor_of: Option<f64>,
}

#[derive(Debug, Clone)]
struct Group {
    mean: Vec<f64>,
    factor: Vec<Vec<f64>>,
    first_dim: usize,
}

/// A described input, for tables and summaries.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct InputInfo {
    /// Column name.
    pub name: String,
    /// The key as written (`tractor:mass.cog_m[2]`, or `add_mass`).
    pub key: String,
    /// `grid`, `normal`, `uniform`, `triangular`, `lognormal` or `correlated`.
    pub kind: &'static str,
}

/// A checked output.
#[derive(Debug, Clone)]
pub(crate) struct Output {
    pub name: String,
    pub path_text: String,
    path: Vec<Segment>,
    pub below: Option<f64>,
    pub above: Option<f64>,
}

/// A checked study, ready to generate and apply cases.
///
/// Case order: without Sobol, case `i` is grid point `g = i / S` and draw
/// `s = i mod S` (`S` = `samples`, 1 without distributions); every grid point
/// gets the same `S` draws (common random numbers), so grid points differ only
/// by their grid values. The grid point's values: factorial with the first
/// `[[vary]]` grid varying slowest, or zip. With Sobol, case `i` is base sample
/// `n = i / (k+2)` and row `r = i mod (k+2)`: `A`, `B`, then `A` with column
/// `j` from `B` for `j = 0..k` (Saltelli's `A_B^(j)`).
///
/// The uniform numbers of draw `s` come only from ChaCha20 keyed by the seed
/// (`seed_from_u64`) with stream `s`; the Latin hypercube's strata come from a
/// keyed permutation per input that depends on the seed alone.
#[derive(Debug, Clone)]
pub struct Study {
    file: StudyFile,
    hash: String,
    tractor: toml::Value,
    configuration: Option<toml::Value>,
    scenario: Option<toml::Value>,
    options: toml::Table,
    inputs: Vec<Input>,
    pub(crate) outputs: Vec<Output>,
    axes: Vec<Vec<InputValue>>,
    grid_points: u64,
    samples: u64,
    dims: usize,
    groups: Vec<Group>,
    case_count: u64,
    rng: ChaCha20Rng,
    permutations: Vec<Permutation>,
}

/// Uniform numbers a case keeps on the stack (more go to the heap).
const UNIFORMS_ON_STACK: usize = 32;

/// The first `n` of `stack`, or of `long` where they do not fit.
fn scratch<'a>(stack: &'a mut [f64; UNIFORMS_ON_STACK], long: &'a mut Vec<f64>, n: usize) -> &'a mut [f64] {
    if n <= UNIFORMS_ON_STACK {
        &mut stack[..n]
    } else {
        long.resize(n, 0.0);
        &mut long[..]
    }
}

/// A case's edited trees ([`Study::case_trees`], [`Study::case_entries`]).
#[derive(Debug, Clone, PartialEq)]
pub struct CaseTrees {
    /// The tractor file's tree (of [`Study::case_entries`]: only its edited
    /// top-level entries).
    pub tractor: toml::Value,
    /// The configuration file's tree, where the study's `tractor` names one.
    pub configuration: Option<toml::Value>,
    /// The scenario file's tree, if the study has one.
    pub scenario: Option<toml::Value>,
    /// The analysis options.
    pub options: toml::Table,
}

/// Whether a key may be absent from its base file, the case adding it: an
/// option the study's `options` leave out (the command's default applies),
/// or a load's `position` (absent, the load stands at its `cog_m`).
fn optional_leaf(t: Target, path: &[Segment]) -> bool {
    match t {
        Target::Option => true,
        Target::Tractor | Target::Configuration => matches!(
            path,
            [Segment::Key(l), Segment::Index(_), Segment::Key(p)] if l == "load" && p == "position"
        ),
        Target::Scenario => false,
    }
}

fn is_configuration(tree: &toml::Value) -> bool {
    tree.get("schema").and_then(toml::Value::as_str) == Some(overturn_model::file::CONFIGURATION_SCHEMA)
}

fn parse_base(text: &str, what: &str) -> Result<toml::Value, StudyError> {
    text.parse::<toml::Table>()
        .map(toml::Value::Table)
        .map_err(|e| StudyError::Parse(format!("{what}: {}", e.message().trim())))
}

fn number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn kind_of(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::Float(_) | toml::Value::Integer(_) => "a number",
        toml::Value::String(_) => "a string",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

fn value_kind(v: &InputValue) -> &'static str {
    match v {
        InputValue::Number(_) => "a number",
        InputValue::Text(_) => "a string",
        InputValue::Bool(_) => "a boolean",
    }
}

fn grid(key: &str, (a, b, n): (f64, f64, u64), geometric: bool) -> Result<Vec<f64>, Problem> {
    let what = if geometric { "logspace" } else { "linspace" };
    let k = format!("{key}.{what}");
    let shown = format!("[{a}, {b}, {n}]");
    if !a.is_finite() || !b.is_finite() {
        return Err(Problem::new(k, shown, "first and last must be finite numbers"));
    }
    if n == 0 || n > 1_000_000 {
        return Err(Problem::new(k, shown, "n must be between 1 and 1000000"));
    }
    if geometric && (a <= 0.0 || b <= 0.0) {
        return Err(Problem::new(
            k,
            shown,
            "first and last must be greater than zero (they are values, not decades)",
        ));
    }
    if n == 1 {
        // One value cannot include two different ends.
        if a != b {
            return Err(Problem::new(
                k,
                shown,
                "n = 1 gives one value, which cannot be both first and last: give n ≥ 2, or first = last",
            ));
        }
        return Ok(vec![a]);
    }
    Ok((0..n)
        .map(|j| {
            if j == n - 1 {
                b
            } else {
                let t = j as f64 / (n - 1) as f64;
                if geometric {
                    a * (b / a).powf(t)
                } else {
                    a + (b - a) * t
                }
            }
        })
        .collect())
}

impl Study {
    /// Check a study against its base files. Every problem found is reported
    /// at once, each naming the key, the value and the constraint; nothing here
    /// runs a case.
    pub fn new(file: StudyFile, base: BaseFiles) -> Result<Study, StudyError> {
        let tractor = parse_base(&base.tractor, "tractor file")?;
        if is_configuration(&tractor) {
            // Its tractor is another file, which the caller reads with it
            // (`StudyTexts::read` does); the tractor parser's message
            // (unknown field `tractor`) would say nothing of this.
            return Err(StudyError::invalid(
                "tractor",
                format!("\"{}\"", file.tractor),
                "is a configuration file (`overturn.configuration.v1`) given as the tractor file's text: give it as \
                 the configuration's text and the tractor file it names as the tractor's (`BaseFiles`; \
                 `StudyTexts::read` reads both)",
            ));
        }
        let configuration = match &base.configuration {
            Some(text) => {
                let c = parse_base(text, "configuration file")?;
                if !is_configuration(&c) {
                    return Err(StudyError::invalid(
                        "tractor",
                        format!("\"{}\"", file.tractor),
                        "the configuration's text is not a configuration file (`schema = \"overturn.configuration.v1\"`)",
                    ));
                }
                Some(c)
            }
            None => None,
        };
        if let Some(sc) = &file.scenario {
            // Only these read one: a scenario named for another is a mistake,
            // not a file to pass over in silence.
            if !matches!(file.analysis, Analysis::Handling | Analysis::Impact) {
                return Err(StudyError::invalid(
                    "scenario",
                    format!("\"{sc}\""),
                    format!(
                        "only the handling and impact analyses read a scenario file; analysis = \"{}\" does not",
                        file.analysis.name()
                    ),
                ));
            }
        }
        let scenario = match (&file.scenario, &base.scenario) {
            (Some(_), Some(t)) => Some(parse_base(t, "scenario file")?),
            (Some(s), None) => {
                return Err(StudyError::invalid(
                    "scenario",
                    format!("\"{s}\""),
                    "the scenario file's text was not provided",
                ))
            }
            (None, _) => None,
        };
        let mut p = Problems::default();
        let mut study = Study {
            hash: String::new(),
            tractor,
            configuration,
            scenario,
            options: file.options.clone(),
            inputs: Vec::new(),
            outputs: Vec::new(),
            axes: Vec::new(),
            grid_points: 1,
            samples: 1,
            dims: 0,
            groups: Vec::new(),
            case_count: 0,
            rng: ChaCha20Rng::seed_from_u64(file.seed.unwrap_or(0)),
            permutations: Vec::new(),
            file,
        };
        let file = study.file.clone();

        let mut seen_keys = HashSet::new();
        for (i, v) in file.vary.iter().enumerate() {
            if let Err(e) = study.add_vary(i, v, &mut seen_keys) {
                p.add(e);
            }
        }
        for (i, c) in file.correlated.iter().enumerate() {
            if let Err(e) = study.add_correlated(i, c, &base, &mut seen_keys) {
                p.add(e);
            }
        }
        study.add_outputs(&mut p);
        // Unique column names.
        let mut names = HashSet::new();
        for n in study
            .inputs
            .iter()
            .map(|i| &i.name)
            .chain(study.outputs.iter().map(|o| &o.name))
        {
            if n.trim().is_empty() || n.chars().any(char::is_control) {
                p.push(
                    "name",
                    format!("{n:?}"),
                    "must be a visible name without line breaks or tabs: it heads a column of the tables and names \
                     the plot files",
                );
            } else if ["case", "status", "message"].contains(&n.as_str()) {
                p.push(
                    "name",
                    format!("\"{n}\""),
                    "`case`, `status` and `message` are column names of every study",
                );
            } else if !names.insert(n.clone()) {
                p.push(
                    "name",
                    format!("\"{n}\""),
                    "each input and output needs its own name (give `name` to tell them apart)",
                );
            }
        }
        p.finish()?;
        study.count_cases()?;
        study.hash = study_hash(&study.file, &base);
        Ok(study)
    }

    fn target(&self, i: usize, key: &str) -> Result<(Target, Vec<Segment>, &'static str), Problem> {
        let (t, rest, what) = if let Some(r) = key.strip_prefix("tractor:") {
            (Target::Tractor, r, "tractor file")
        } else if let Some(r) = key.strip_prefix("configuration:") {
            (Target::Configuration, r, "configuration file")
        } else if let Some(r) = key.strip_prefix("scenario:") {
            (Target::Scenario, r, "scenario file")
        } else if let Some(r) = key.strip_prefix("option:") {
            (Target::Option, r, "options")
        } else {
            return Err(Problem::new(
                format!("vary[{i}].key"),
                format!("\"{key}\""),
                "must start with `tractor:`, `configuration:`, `scenario:` or `option:`",
            ));
        };
        if t == Target::Configuration && self.configuration.is_none() {
            return Err(Problem::new(
                format!("vary[{i}].key"),
                format!("\"{key}\""),
                "the study's `tractor` is a tractor file, not a configuration file (`overturn.configuration.v1`): \
                 its loads are `tractor:load[N]...` and `tractor:hitch_load[N]...`",
            ));
        }
        if t == Target::Configuration && matches!(rest, "tractor" | "schema") {
            return Err(Problem::new(
                format!("vary[{i}].key"),
                format!("\"{key}\""),
                "cannot be varied: the configuration's tractor file is read once, with the study (vary its keys \
                 as `tractor:...`, or run a study per tractor file)",
            ));
        }
        if t == Target::Scenario && self.scenario.is_none() {
            return Err(Problem::new(
                format!("vary[{i}].key"),
                format!("\"{key}\""),
                "the study names no scenario file (`scenario = \"...\"`): name one, or vary the preset through its options (`option:bank_height_m`, `option:speed_m_s`, …: the options of `overturn impact` and `overturn handling`)",
            ));
        }
        Ok((t, parse_path(key, rest)?, what))
    }

    /// The base value at a key, checking that the path exists. `None`: an option the
    /// study's `options` table does not give (the command's default applies).
    fn base_value(&self, key: &str, t: Target, path: &[Segment], what: &str) -> Result<Option<toml::Value>, Problem> {
        let mut root = match t {
            Target::Tractor => self.tractor.clone(),
            Target::Configuration => self.configuration.clone().expect("checked"),
            Target::Scenario => self.scenario.clone().expect("checked"),
            Target::Option => toml::Value::Table(self.options.clone()),
        };
        let probe = root.clone();
        let found = match locate(&mut root, path, key, what) {
            Ok(Slot::Present(v)) => Ok(Some(v.clone())),
            Ok(Slot::MissingLeaf(..)) if optional_leaf(t, path) => Ok(None),
            Ok(Slot::MissingLeaf(..)) => Err(missing_leaf_problem(&probe, path, key, what)),
            Err(e) => Err(e),
        };
        // The loads of a configuration are in its own file, not in its tractor's.
        let a_load = matches!(path.first(), Some(Segment::Key(k)) if k == "load" || k == "hitch_load");
        found.map_err(|mut e| {
            if t == Target::Tractor && a_load && self.configuration.is_some() {
                e.constraint.push_str(&format!(
                    "; the configuration's own loads are `configuration:{}`",
                    key.trim_start_matches("tractor:")
                ));
            }
            e
        })
    }

    /// The entry with `add_mass.mass_kg` as its `values` grid, where the
    /// block gives the masses; `None` where it does not.
    fn masses_as_values(at: &str, v: &VaryBlock) -> Result<Option<VaryBlock>, Problem> {
        let Some(masses) = v.add_mass.as_ref().and_then(|m| m.mass_kg.as_ref()) else {
            return Ok(None);
        };
        let other = [
            ("values", v.values.is_some()),
            ("linspace", v.linspace.is_some()),
            ("logspace", v.logspace.is_some()),
            ("normal", v.normal.is_some()),
            ("uniform", v.uniform.is_some()),
            ("triangular", v.triangular.is_some()),
            ("lognormal", v.lognormal.is_some()),
        ];
        if let Some((name, _)) = other.iter().find(|(_, given)| *given) {
            return Err(Problem::new(
                format!("{at}.add_mass.mass_kg"),
                masses,
                format!("gives the entry's masses, and so does `{name}`: give one of them"),
            ));
        }
        let values = match masses {
            toml::Value::Array(list) => list.clone(),
            one => vec![one.clone()],
        };
        if values.is_empty() {
            return Err(Problem::new(
                format!("{at}.add_mass.mass_kg"),
                "[]",
                "must give at least one mass (kg)",
            ));
        }
        for (k, m) in values.iter().enumerate() {
            let finite = match m {
                toml::Value::Float(x) => x.is_finite(),
                toml::Value::Integer(_) => true,
                _ => false,
            };
            if !finite {
                let key = match masses {
                    toml::Value::Array(_) => format!("{at}.add_mass.mass_kg[{k}]"),
                    _ => format!("{at}.add_mass.mass_kg"),
                };
                return Err(Problem::new(key, m, "must be a mass in kg (a finite number)"));
            }
        }
        Ok(Some(VaryBlock {
            values: Some(values),
            ..v.clone()
        }))
    }

    /// Exactly one source of values, and `truncate` only on a distribution.
    fn check_source(at: &str, v: &VaryBlock) -> Result<(), Problem> {
        let sources = [
            v.values.is_some(),
            v.linspace.is_some(),
            v.logspace.is_some(),
            v.normal.is_some(),
            v.uniform.is_some(),
            v.triangular.is_some(),
            v.lognormal.is_some(),
        ];
        let given = sources.iter().filter(|&&x| x).count();
        if given != 1 {
            return Err(Problem::new(
                at.to_string(),
                format!("{given} of them"),
                "needs exactly one of values, linspace, logspace, normal, uniform, triangular, lognormal",
            ));
        }
        let is_grid = sources[..3].iter().any(|&x| x);
        if let (true, Some(t)) = (is_grid, v.truncate) {
            return Err(Problem::new(
                format!("{at}.truncate"),
                format!("{t:?}"),
                "applies to distributions, not to grids",
            ));
        }
        Ok(())
    }

    /// What a `[[vary]]` entry edits: the edit, its key, the files' value
    /// there and the input's default name.
    fn vary_edit(
        &self,
        i: usize,
        v: &VaryBlock,
        seen: &mut HashSet<(Target, Vec<Segment>)>,
    ) -> Result<(Edit, String, Option<toml::Value>, String), Problem> {
        let at = format!("vary[{i}]");
        match (&v.key, &v.add_mass) {
            (Some(key), None) => {
                let (t, path, what) = self.target(i, key)?;
                if !seen.insert((t, path.clone())) {
                    return Err(Problem::new(
                        format!("{at}.key"),
                        format!("\"{key}\""),
                        "is varied twice: each key may be varied once",
                    ));
                }
                let base = self.base_value(key, t, &path, what)?;
                if let Some(b) = &base {
                    if matches!(b, toml::Value::Table(_) | toml::Value::Array(_)) && v.values.is_none() {
                        return Err(Problem::new(
                            format!("{at}.key"),
                            format!("\"{key}\""),
                            format!("is {} in the {what}: name one element, e.g. `{key}[0]`", kind_of(b)),
                        ));
                    }
                }
                Ok((Edit::Set { target: t, path }, key.clone(), base, key.clone()))
            }
            (None, Some(m)) => {
                self.check_add_mass(&at, m.at_m, m.rear_wheels)?;
                let n = self
                    .inputs
                    .iter()
                    .filter(|x| matches!(x.edit, Edit::AddMass { .. }))
                    .count();
                let name = if n == 0 {
                    "add_mass_kg".to_string()
                } else {
                    format!("add_mass_kg_{}", n + 1)
                };
                Ok((
                    Edit::AddMass {
                        at: m.at_m,
                        rear_wheels: m.rear_wheels,
                    },
                    "add_mass".to_string(),
                    None,
                    name,
                ))
            }
            _ => Err(Problem::new(
                at,
                if v.key.is_some() {
                    "key and add_mass"
                } else {
                    "neither key nor add_mass"
                },
                "needs exactly one of `key` and `add_mass`",
            )),
        }
    }

    /// The values of a `values` grid, checked against the files' value at `key`.
    fn value_grid(
        at: &str,
        key: &str,
        vals: &[toml::Value],
        scale: f64,
        factor_of: Option<f64>,
        base: &Option<toml::Value>,
        edit: &Edit,
    ) -> Result<Vec<InputValue>, Problem> {
        let mut out = Vec::with_capacity(vals.len());
        for (j, x) in vals.iter().enumerate() {
            let iv = match x {
                toml::Value::Float(f) => InputValue::Number(*f * scale),
                toml::Value::Integer(n) => InputValue::Number(*n as f64 * scale),
                toml::Value::String(s) if factor_of.is_none() => InputValue::Text(s.clone()),
                toml::Value::Boolean(b) if factor_of.is_none() => InputValue::Bool(*b),
                other => {
                    return Err(Problem::new(
                        format!("{at}.values[{j}]"),
                        other,
                        if factor_of.is_some() {
                            "must be a number (relative = true: a factor on the file's value)"
                        } else {
                            "must be a number, a string or a boolean"
                        },
                    ))
                }
            };
            if let Some(b) = &base {
                let want = kind_of(b);
                if want != value_kind(&iv) {
                    return Err(Problem::new(
                        format!("{at}.values[{j}]"),
                        x,
                        format!("must be {want} like the file's value at `{key}`"),
                    ));
                }
            }
            if matches!(edit, Edit::AddMass { .. }) && iv.as_f64().is_none() {
                return Err(Problem::new(format!("{at}.values[{j}]"), x, "must be a mass in kg"));
            }
            if let InputValue::Number(f) = iv {
                if !f.is_finite() {
                    return Err(Problem::new(format!("{at}.values[{j}]"), x, "must be a finite number"));
                }
            }
            out.push(iv);
        }
        Ok(out)
    }

    /// A grid of a load's `position` names only positions the load has: a name it
    /// lacks would make every case that uses it invalid, found one case at a time.
    fn check_position_names(&self, at: &str, key: &str, edit: &Edit, vals: &[InputValue]) -> Result<(), Problem> {
        let Edit::Set { target, path } = edit else {
            return Ok(());
        };
        let tree = match target {
            Target::Tractor => &self.tractor,
            Target::Configuration => match &self.configuration {
                Some(c) => c,
                None => return Ok(()),
            },
            _ => return Ok(()),
        };
        let [Segment::Key(l), Segment::Index(n), Segment::Key(p)] = path.as_slice() else {
            return Ok(());
        };
        if l != "load" || p != "position" {
            return Ok(());
        }
        let names: Vec<&str> = tree
            .get("load")
            .and_then(|loads| loads.get(*n))
            .and_then(|load| load.get("positions"))
            .and_then(toml::Value::as_table)
            .map(|t| t.keys().map(String::as_str).collect())
            .unwrap_or_default();
        for (j, v) in vals.iter().enumerate() {
            let named = matches!(v, InputValue::Text(t) if names.contains(&t.as_str()));
            if !named {
                let shown = match v {
                    InputValue::Text(t) => format!("{t:?}"),
                    InputValue::Number(x) => x.to_string(),
                    InputValue::Bool(b) => b.to_string(),
                };
                let base = key.rsplit_once('.').map_or(key, |(b, _)| b);
                return Err(Problem::new(
                    format!("{at}.values[{j}]"),
                    shown,
                    if names.is_empty() {
                        format!("names a position, but `{base}` defines no positions (give its `positions`)")
                    } else {
                        format!("must be one of the positions of `{base}`: {}", names.join(", "))
                    },
                ));
            }
        }
        Ok(())
    }

    fn add_vary(&mut self, i: usize, v: &VaryBlock, seen: &mut HashSet<(Target, Vec<Segment>)>) -> Result<(), Problem> {
        let at = format!("vary[{i}]");
        let with_masses = Self::masses_as_values(&at, v)?;
        let v = with_masses.as_ref().unwrap_or(v);
        Self::check_source(&at, v)?;
        let (edit, key, base, default_name) = self.vary_edit(i, v, seen)?;
        let factor_of = if v.relative {
            match &base {
                Some(b) => {
                    let x = number(b).ok_or_else(|| {
                        Problem::new(
                            format!("{at}.relative"),
                            "true",
                            format!("needs a number in the file at `{key}`; it is {}", kind_of(b)),
                        )
                    })?;
                    // Every factor on 0 gives 0: the input would not vary.
                    if x == 0.0 {
                        return Err(Problem::new(
                            format!("{at}.relative"),
                            "true",
                            format!(
                                "needs a non-zero number in the file at `{key}`; it is 0, which every factor \
                                 leaves 0 (vary it by its values instead, without relative)"
                            ),
                        ));
                    }
                    Some(x)
                }
                None => {
                    return Err(Problem::new(
                        format!("{at}.relative"),
                        "true",
                        format!("needs a base value at `{key}`, and the files give none"),
                    ))
                }
            }
        } else {
            None
        };
        let numeric_leaf = |what: &str| -> Result<(), Problem> {
            match &base {
                Some(b) if number(b).is_none() => Err(Problem::new(
                    format!("{at}.{what}"),
                    format!("\"{key}\""),
                    format!("gives numbers, but the file's value there is {}", kind_of(b)),
                )),
                _ => Ok(()),
            }
        };
        let scale = factor_of.unwrap_or(1.0);
        let source_key = at.clone();
        let (source, kind) = if let Some(vals) = &v.values {
            if vals.is_empty() {
                return Err(Problem::new(
                    format!("{at}.values"),
                    "[]",
                    "must list at least one value",
                ));
            }
            let out = Self::value_grid(&at, &key, vals, scale, factor_of, &base, &edit)?;
            self.check_position_names(&at, &key, &edit, &out)?;
            self.axes.push(out);
            (
                Source::Grid {
                    axis: self.axes.len() - 1,
                },
                "grid",
            )
        } else if let Some(l) = v.linspace {
            numeric_leaf("linspace")?;
            let g = grid(&at, l, false)?;
            self.axes
                .push(g.into_iter().map(|x| InputValue::Number(x * scale)).collect());
            (
                Source::Grid {
                    axis: self.axes.len() - 1,
                },
                "grid",
            )
        } else if let Some(l) = v.logspace {
            numeric_leaf("logspace")?;
            let g = grid(&at, l, true)?;
            self.axes
                .push(g.into_iter().map(|x| InputValue::Number(x * scale)).collect());
            (
                Source::Grid {
                    axis: self.axes.len() - 1,
                },
                "grid",
            )
        } else {
            let dist = if let Some(d) = v.normal {
                Marginal::normal(&format!("{source_key}.normal"), d.mean, d.std)
            } else if let Some(d) = v.uniform {
                Marginal::uniform(&format!("{source_key}.uniform"), d.min, d.max)
            } else if let Some(d) = v.triangular {
                Marginal::triangular(&format!("{source_key}.triangular"), d.min, d.mode, d.max)
            } else {
                let d = v.lognormal.expect("one source given");
                Marginal::lognormal(&format!("{source_key}.lognormal"), d.mean, d.std)
            }?;
            let kind = dist.kind();
            numeric_leaf(kind)?;
            let dist = match v.truncate {
                Some([lo, hi]) => dist.truncate(&at, lo, hi)?,
                None => dist,
            };
            self.dims += 1;
            (
                Source::Marginal {
                    dim: self.dims - 1,
                    dist,
                },
                kind,
            )
        };
        self.inputs.push(Input {
            name: v.name.clone().unwrap_or(default_name),
            key,
            kind,
            edit,
            source,
            factor_of,
        });
        Ok(())
    }

    fn check_add_mass(&self, at: &str, p: [f64; 3], rear_wheels: bool) -> Result<(), Problem> {
        if p.iter().any(|x| !x.is_finite()) {
            return Err(Problem::new(
                format!("{at}.add_mass.at_m"),
                format!("{p:?}"),
                "must be finite numbers, m",
            ));
        }
        if p[2] < 0.0 {
            // As a `[[load]]`'s CoG: a mass in the ground would prop the tractor up.
            return Err(Problem::new(
                format!("{at}.add_mass.at_m"),
                format!("{p:?}"),
                "lies below the ground (z < 0)",
            ));
        }
        let mass = paths::get(&self.tractor, &[Segment::Key("mass".into())]);
        let ok = mass.and_then(|m| m.get("total_kg")).and_then(number).is_some()
            && mass
                .and_then(|m| m.get("cog_m"))
                .and_then(|c| c.as_array())
                .is_some_and(|c| c.len() == 3 && c.iter().all(|x| number(x).is_some()));
        if !ok {
            return Err(Problem::new(
                format!("{at}.add_mass"),
                "(tractor file)",
                "needs `mass.total_kg` and `mass.cog_m = [x, y, z]` in the tractor file",
            ));
        }
        if rear_wheels && self.tractor.get("wheels").and_then(|w| w.as_table()).is_none() {
            return Err(Problem::new(
                format!("{at}.add_mass.rear_wheels"),
                "true",
                "needs a `[wheels]` block in the tractor file",
            ));
        }
        Ok(())
    }

    fn add_correlated(
        &mut self,
        i: usize,
        c: &CorrelatedBlock,
        base: &BaseFiles,
        seen: &mut HashSet<(Target, Vec<Segment>)>,
    ) -> Result<(), Problem> {
        let at = format!("correlated[{i}]");
        let k = c.keys.len();
        if k == 0 {
            return Err(Problem::new(format!("{at}.keys"), "[]", "must name at least one key"));
        }
        if let Some(n) = &c.names {
            if n.len() != k {
                return Err(Problem::new(
                    format!("{at}.names"),
                    format!("{} names", n.len()),
                    format!("must give one name per key ({k})"),
                ));
            }
        }
        let mut base_means = Vec::with_capacity(k);
        let mut targets = Vec::with_capacity(k);
        for (j, key) in c.keys.iter().enumerate() {
            let (t, path, what) = self.target(i, key).map_err(|mut e| {
                e.key = format!("{at}.keys[{j}]");
                e
            })?;
            if !seen.insert((t, path.clone())) {
                return Err(Problem::new(
                    format!("{at}.keys[{j}]"),
                    format!("\"{key}\""),
                    "is varied twice: each key may be varied once",
                ));
            }
            let b = self.base_value(key, t, &path, what)?;
            base_means.push(b.as_ref().and_then(number));
            if let Some(b) = &b {
                if number(b).is_none() {
                    return Err(Problem::new(
                        format!("{at}.keys[{j}]"),
                        format!("\"{key}\""),
                        format!("must be a number in the file; it is {}", kind_of(b)),
                    ));
                }
            }
            targets.push((t, path));
        }
        let mean = match &c.mean {
            Some(m) if m.len() != k => {
                return Err(Problem::new(
                    format!("{at}.mean"),
                    format!("{} values", m.len()),
                    format!("must give one mean per key ({k})"),
                ))
            }
            Some(m) => {
                if let Some(j) = m.iter().position(|x| !x.is_finite()) {
                    return Err(Problem::new(format!("{at}.mean[{j}]"), m[j], "must be a finite number"));
                }
                m.clone()
            }
            None => {
                let mut out = Vec::with_capacity(k);
                for (j, b) in base_means.iter().enumerate() {
                    out.push(b.ok_or_else(|| {
                        Problem::new(
                            format!("{at}.mean"),
                            "(missing)",
                            format!("needed: the files give no value at `{}`", c.keys[j]),
                        )
                    })?);
                }
                out
            }
        };
        let (cov, cov_key) = match (&c.covariance, &c.covariance_from) {
            (Some(m), None) => (m.clone(), format!("{at}.covariance")),
            (None, Some(from)) => {
                let key = format!("{at}.covariance_from");
                let text = base.documents.get(&from.document).ok_or_else(|| {
                    Problem::new(
                        format!("{key}.document"),
                        format!("\"{}\"", from.document),
                        "the document's text was not provided",
                    )
                })?;
                let doc: serde_json::Value = serde_json::from_str(text).map_err(|e| {
                    Problem::new(
                        format!("{key}.document"),
                        format!("\"{}\"", from.document),
                        format!("is not valid JSON: {e}"),
                    )
                })?;
                let path_text = from.path.as_deref().unwrap_or(DEFAULT_COVARIANCE_PATH);
                let path = parse_path(&format!("{key}.path"), path_text)?;
                let m = paths::json_get(&doc, &path, &format!("{key}.path"))?;
                let rows: Option<Vec<Vec<f64>>> = m.as_array().and_then(|r| {
                    r.iter()
                        .map(|x| x.as_array().and_then(|x| x.iter().map(|v| v.as_f64()).collect()))
                        .collect()
                });
                let rows = rows.ok_or_else(|| {
                    Problem::new(
                        format!("{key}.path"),
                        format!("\"{path_text}\""),
                        "must be a matrix of numbers (an array of rows)",
                    )
                })?;
                (rows, format!("{key} (\"{}\" at `{path_text}`)", from.document))
            }
            _ => {
                return Err(Problem::new(
                    at,
                    if c.covariance.is_some() {
                        "covariance and covariance_from"
                    } else {
                        "neither covariance nor covariance_from"
                    },
                    "needs exactly one of `covariance` and `covariance_from`",
                ))
            }
        };
        if cov.len() != k || cov.iter().any(|r| r.len() != k) {
            return Err(Problem::new(
                cov_key,
                format!(
                    "{} rows of {:?} columns",
                    cov.len(),
                    cov.iter().map(|r| r.len()).collect::<Vec<_>>()
                ),
                format!("must be {k}×{k}, one row and column per key"),
            ));
        }
        for a in 0..k {
            for b in 0..k {
                let x = cov[a][b];
                if !x.is_finite() {
                    return Err(Problem::new(
                        format!("{cov_key}[{a}][{b}]"),
                        x,
                        "must be a finite number",
                    ));
                }
                let tol = 1e-9 * (cov[a][a].abs() * cov[b][b].abs()).sqrt() + f64::MIN_POSITIVE;
                if (x - cov[b][a]).abs() > tol {
                    return Err(Problem::new(
                        format!("{cov_key}[{a}][{b}]"),
                        x,
                        format!(
                            "must equal [{b}][{a}] = {} (a covariance matrix is symmetric)",
                            cov[b][a]
                        ),
                    ));
                }
            }
            if cov[a][a] < 0.0 {
                return Err(Problem::new(
                    format!("{cov_key}[{a}][{a}]"),
                    cov[a][a],
                    "a variance must not be negative",
                ));
            }
        }
        // Symmetrise the rounding of a computed matrix before factoring.
        let sym: Vec<Vec<f64>> = (0..k)
            .map(|a| (0..k).map(|b| 0.5 * (cov[a][b] + cov[b][a])).collect())
            .collect();
        let factor = cholesky_psd(&sym).map_err(|row| {
            Problem::new(
                cov_key.clone(),
                format!("row {row}"),
                "must be positive semi-definite (a covariance matrix; correlations within −1 and 1)",
            )
        })?;
        let group = self.groups.len();
        self.groups.push(Group {
            mean,
            factor,
            first_dim: self.dims,
        });
        self.dims += k;
        for (j, (t, path)) in targets.into_iter().enumerate() {
            self.inputs.push(Input {
                name: c.names.as_ref().map_or_else(|| c.keys[j].clone(), |n| n[j].clone()),
                key: c.keys[j].clone(),
                kind: "correlated",
                edit: Edit::Set { target: t, path },
                source: Source::Correlated { group, component: j },
                factor_of: None,
            });
        }
        Ok(())
    }

    fn add_outputs(&mut self, p: &mut Problems) {
        if self.file.output.is_empty() {
            p.push(
                "output",
                "(none)",
                "a study needs at least one [[output]] (a path into the analysis document)",
            );
        }
        for (i, o) in self.file.output.iter().enumerate() {
            let path = match parse_path(&format!("output[{i}].path"), &o.path) {
                Ok(x) => x,
                Err(e) => {
                    p.add(e);
                    continue;
                }
            };
            let t = o.thresholds.unwrap_or_default();
            for (what, x) in [("below", t.below), ("above", t.above)] {
                if let Some(x) = x {
                    if !x.is_finite() {
                        p.push(format!("output[{i}].thresholds.{what}"), x, "must be a finite number");
                    }
                }
            }
            self.outputs.push(Output {
                name: o.name.clone().unwrap_or_else(|| o.path.clone()),
                path_text: o.path.clone(),
                path,
                below: t.below,
                above: t.above,
            });
        }
    }

    fn count_cases(&mut self) -> Result<(), StudyError> {
        let f = &self.file;
        let mut p = Problems::default();
        let grid_lengths: Vec<u64> = self.axes.iter().map(|a| a.len() as u64).collect();
        self.grid_points = match f.combine {
            Combine::Factorial => grid_lengths
                .iter()
                .try_fold(1u64, |acc, &n| acc.checked_mul(n))
                .unwrap_or(u64::MAX),
            Combine::Zip => {
                if let Some(&n0) = grid_lengths.first() {
                    if let Some(j) = grid_lengths.iter().position(|&n| n != n0) {
                        let name = &self
                            .inputs
                            .iter()
                            .filter(|x| matches!(x.source, Source::Grid { .. }))
                            .nth(j)
                            .expect("grid")
                            .name;
                        p.push(
                            "combine",
                            "\"zip\"",
                            format!(
                                "needs grids of equal length: `{name}` has {} values, the first grid {n0}",
                                grid_lengths[j]
                            ),
                        );
                    }
                    n0
                } else {
                    1
                }
            }
        };
        let sobol = f.sensitivity == Sensitivity::Sobol;
        if self.dims == 0 {
            if let Some(s) = f.samples {
                p.push(
                    "samples",
                    s,
                    "needs at least one distribution to sample (grids give their own cases)",
                );
            }
            self.samples = 1;
        } else {
            match f.samples {
                None => p.push("samples", "(missing)", "needed: the study has distributions to sample"),
                Some(0) => p.push("samples", 0, "must be at least 1"),
                Some(s) if sobol && s < 2 => p.push("samples", s, "must be at least 2 for Sobol indices"),
                Some(s) => self.samples = s,
            }
        }
        if sobol {
            let k = self.inputs.len();
            if k < 2 {
                p.push(
                    "sensitivity",
                    "\"sobol\"",
                    format!("needs at least 2 varied inputs; the study has {k}"),
                );
            }
            for x in &self.inputs {
                if !matches!(x.source, Source::Marginal { .. }) {
                    p.push(
                        "sensitivity",
                        "\"sobol\"",
                        format!(
                            "needs every input to be an independent distribution; `{}` is {}",
                            x.name,
                            if x.kind == "grid" {
                                "a grid"
                            } else {
                                "in a [[correlated]] group"
                            }
                        ),
                    );
                }
            }
        }
        p.finish()?;
        let count = if sobol {
            self.samples.checked_mul(self.inputs.len() as u64 + 2)
        } else {
            self.grid_points.checked_mul(self.samples)
        };
        match count {
            Some(n) if n <= MAX_CASES => self.case_count = n,
            _ => {
                return Err(StudyError::invalid(
                    "samples",
                    format!("{} grid points × {} samples", self.grid_points, self.samples),
                    format!("a study may have at most {MAX_CASES} cases"),
                ))
            }
        }
        if self.file.sampling == Sampling::Lhs && self.dims > 0 {
            let matrices = if sobol { 2 } else { 1 };
            let mut keyer = self.rng.clone();
            keyer.set_stream(STREAM_LHS_KEYS);
            self.permutations = (0..matrices * self.dims)
                .map(|_| {
                    let keys = [keyer.next_u64(), keyer.next_u64(), keyer.next_u64(), keyer.next_u64()];
                    Permutation::new(self.samples, keys)
                })
                .collect();
        }
        Ok(())
    }

    // ------------------------------------------------------------ queries

    /// The study file as parsed.
    pub fn file(&self) -> &StudyFile {
        &self.file
    }

    /// The study hash: SHA-256 over the canonical study text, the base files'
    /// texts and this crate's version (hex). Chunks carry it, so that results of
    /// another study or another engine version are never mixed in.
    pub fn hash(&self) -> &str {
        &self.hash
    }

    /// Number of cases.
    pub fn case_count(&self) -> u64 {
        self.case_count
    }

    /// Number of grid points (1 without grids).
    pub fn grid_points(&self) -> u64 {
        self.grid_points
    }

    /// Draws per grid point, or Sobol base samples (1 without distributions).
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// Whether the design is Saltelli's (sensitivity = "sobol").
    pub fn is_sobol(&self) -> bool {
        self.file.sensitivity == Sensitivity::Sobol
    }

    /// The varied inputs in column order: `[[vary]]` entries in file order, then
    /// each `[[correlated]]` group's keys.
    pub fn inputs(&self) -> Vec<InputInfo> {
        self.inputs
            .iter()
            .map(|i| InputInfo {
                name: i.name.clone(),
                key: i.key.clone(),
                kind: i.kind,
            })
            .collect()
    }

    /// The output names in column order.
    pub fn output_names(&self) -> Vec<String> {
        self.outputs.iter().map(|o| o.name.clone()).collect()
    }

    /// The output paths in column order, as written.
    pub fn output_paths(&self) -> Vec<String> {
        self.outputs.iter().map(|o| o.path_text.clone()).collect()
    }

    /// The base tractor tree.
    pub fn base_tractor(&self) -> &toml::Value {
        &self.tractor
    }

    /// The base configuration tree, where the study's `tractor` names a
    /// configuration file (its tractor file is [`Study::base_tractor`]).
    pub fn base_configuration(&self) -> Option<&toml::Value> {
        self.configuration.as_ref()
    }

    /// The base scenario tree.
    pub fn base_scenario(&self) -> Option<&toml::Value> {
        self.scenario.as_ref()
    }

    /// The base options (the study's `options` table).
    pub fn base_options(&self) -> &toml::Table {
        &self.options
    }

    /// `options` as written and each option the study varies but `options`
    /// leaves out at its first case's value: the base run's options where
    /// those as written fail or lack an output path (a turn study varying
    /// `radius_m` has a base document without critical speeds; handling's
    /// `scenario` has no default at all). A value the first case cannot
    /// write is left out: its case reports it.
    pub fn base_run_options(&self) -> toml::Table {
        if self.case_count == 0 {
            return self.options.clone();
        }
        let first = self.case(0);
        let mut root = toml::Value::Table(self.options.clone());
        for (x, v) in self.inputs.iter().zip(&first.values) {
            let Edit::Set {
                target: Target::Option,
                path,
            } = &x.edit
            else {
                continue;
            };
            let unset = match path.first() {
                Some(Segment::Key(k)) => !self.options.contains_key(k),
                _ => false,
            };
            if unset {
                let mut trial = root.clone();
                if set(&mut trial, path, &x.key, "options", &x.name, v, true).is_ok() {
                    root = trial;
                }
            }
        }
        match root {
            toml::Value::Table(t) => t,
            _ => self.options.clone(),
        }
    }

    pub(crate) fn seed_rng(&self) -> &ChaCha20Rng {
        &self.rng
    }

    /// The study's base options with each value of each `option:` input
    /// written in as a case writes it: every value of a grid, a drawn
    /// input's value in the first case. Items: the input's key, the value,
    /// the options. What the analysis checks for names and types before any
    /// case runs; a value a case cannot write is left to that case.
    pub fn option_trials(&self) -> Vec<(String, InputValue, toml::Table)> {
        let first = (self.case_count > 0).then(|| self.case(0));
        let mut out = Vec::new();
        for (i, x) in self.inputs.iter().enumerate() {
            let Edit::Set {
                target: Target::Option,
                path,
            } = &x.edit
            else {
                continue;
            };
            let values: Vec<InputValue> = match (self.grid_values(i), &first) {
                (Some(grid), _) => grid.to_vec(),
                (None, Some(c)) => vec![c.values[i].clone()],
                (None, None) => Vec::new(),
            };
            for v in values {
                let mut root = toml::Value::Table(self.options.clone());
                if set(&mut root, path, &x.key, "options", &x.name, &v, true).is_ok() {
                    if let toml::Value::Table(t) = root {
                        out.push((x.key.clone(), v, t));
                    }
                }
            }
        }
        out
    }

    /// The values of a grid input (each occurs in some case), `None` for a drawn one.
    pub(crate) fn grid_values(&self, input: usize) -> Option<&[InputValue]> {
        self.grid_axis_of(input).map(|a| self.axes[a].as_slice())
    }

    pub(crate) fn grid_axis_of(&self, input: usize) -> Option<usize> {
        match self.inputs[input].source {
            Source::Grid { axis } => Some(axis),
            _ => None,
        }
    }

    /// The uniform numbers in (0, 1) of draw `s` for Saltelli matrices A
    /// (and B, with `matrices` = 2), written to `out` (`matrices × dims` long).
    fn uniforms(&self, s: u64, out: &mut [f64]) {
        const SCALE: f64 = 1.0 / (1u64 << 53) as f64;
        let mut rng = self.rng.clone();
        rng.set_stream(s);
        for (d, u) in out.iter_mut().enumerate() {
            // 53 random bits, centred in their interval: never 0, never 1.
            let v = ((rng.next_u64() >> 11) as f64 + 0.5) * SCALE;
            *u = if self.permutations.is_empty() {
                v
            } else {
                (self.permutations[d].apply(s) as f64 + v) / self.samples as f64
            };
        }
    }

    fn values_from(&self, grid_point: u64, u: &[f64]) -> Vec<InputValue> {
        // Grid indices: factorial with the last axis fastest, or zip.
        let mut axis_index = vec![0usize; self.axes.len()];
        match self.file.combine {
            Combine::Zip => axis_index.iter_mut().for_each(|x| *x = grid_point as usize),
            Combine::Factorial => {
                let mut g = grid_point;
                for a in (0..self.axes.len()).rev() {
                    let n = self.axes[a].len() as u64;
                    axis_index[a] = (g % n) as usize;
                    g /= n;
                }
            }
        }
        let group_values: Vec<Vec<f64>> = self
            .groups
            .iter()
            .map(|g| {
                let k = g.mean.len();
                let z: Vec<f64> = (0..k).map(|j| normal_quantile(u[g.first_dim + j])).collect();
                (0..k)
                    .map(|r| g.mean[r] + (0..=r).map(|c| g.factor[r][c] * z[c]).sum::<f64>())
                    .collect()
            })
            .collect();
        self.inputs
            .iter()
            .map(|x| match &x.source {
                Source::Grid { axis } => self.axes[*axis][axis_index[*axis]].clone(),
                Source::Marginal { dim, dist } => {
                    let v = dist.quantile(u[*dim]);
                    InputValue::Number(x.factor_of.map_or(v, |b| b * v))
                }
                Source::Correlated { group, component } => InputValue::Number(group_values[*group][*component]),
            })
            .collect()
    }

    /// The inputs of case `index`; a pure function of the study and the index.
    ///
    /// # Panics
    ///
    /// If `index >= case_count()` (a caller's bug, never the user's input).
    pub fn case(&self, index: u64) -> Case {
        assert!(index < self.case_count, "case {index} of {}", self.case_count);
        // A case's uniforms on the stack where they fit (every case draws them).
        let (mut stack, mut long) = ([0.0; UNIFORMS_ON_STACK], Vec::new());
        let values = if self.is_sobol() {
            let k = self.dims;
            let (n, r) = (index / (k as u64 + 2), (index % (k as u64 + 2)) as usize);
            let u = scratch(&mut stack, &mut long, 2 * k);
            self.uniforms(n, u);
            let (a, b) = u.split_at_mut(k);
            match r {
                0 => {}
                1 => a.copy_from_slice(b),
                _ => a[r - 2] = b[r - 2],
            }
            self.values_from(0, a)
        } else {
            let (g, s) = (index / self.samples, index % self.samples);
            let u = scratch(&mut stack, &mut long, self.dims);
            if self.dims > 0 {
                self.uniforms(s, u);
            }
            self.values_from(g, u)
        };
        Case { index, values }
    }

    /// The grid point and draw of a case (Sobol: the base sample and the row).
    pub fn case_position(&self, index: u64) -> (u64, u64) {
        if self.is_sobol() {
            let w = self.dims as u64 + 2;
            (index / w, index % w)
        } else {
            (index / self.samples, index % self.samples)
        }
    }

    // ------------------------------------------------------------ applying

    /// Write a case's values into copies of the base trees: key edits first, in
    /// input order, then the `add_mass` entries in input order (so that an added
    /// mass lands on the case's varied CoG). `Err` names the input, the value and
    /// why it cannot be applied (the case becomes an invalid row).
    pub fn apply(
        &self,
        case: &Case,
        tractor: &mut toml::Value,
        configuration: Option<&mut toml::Value>,
        scenario: Option<&mut toml::Value>,
        options: &mut toml::Table,
    ) -> Result<(), Problem> {
        self.apply_edits(case, Some(tractor), configuration, scenario, options)
    }

    /// [`Study::apply`]; without a `tractor` tree, the edits of the other
    /// trees alone (the tractor's are made to the parsed file: `file_edits`).
    fn apply_edits(
        &self,
        case: &Case,
        mut tractor: Option<&mut toml::Value>,
        mut configuration: Option<&mut toml::Value>,
        mut scenario: Option<&mut toml::Value>,
        options: &mut toml::Table,
    ) -> Result<(), Problem> {
        let mut options_root = toml::Value::Table(std::mem::take(options));
        let mut result = Ok(());
        for (x, v) in self.inputs.iter().zip(&case.values) {
            if let Edit::Set { target, path } = &x.edit {
                let (root, what) = match target {
                    Target::Tractor => match tractor.as_deref_mut() {
                        Some(t) => (t, "tractor file"),
                        None => continue,
                    },
                    Target::Configuration => match configuration.as_deref_mut() {
                        Some(c) => (c, "configuration file"),
                        None => {
                            result = Err(Problem::new(&x.name, v, "the case has no configuration tree to edit"));
                            break;
                        }
                    },
                    Target::Scenario => match scenario.as_deref_mut() {
                        Some(s) => (s, "scenario file"),
                        None => {
                            result = Err(Problem::new(&x.name, v, "the case has no scenario tree to edit"));
                            break;
                        }
                    },
                    Target::Option => (&mut options_root, "options"),
                };
                if let Err(e) = set(root, path, &x.key, what, &x.name, v, optional_leaf(*target, path)) {
                    result = Err(e);
                    break;
                }
            }
        }
        if let (true, Some(tractor)) = (result.is_ok(), tractor) {
            for (x, v) in self.inputs.iter().zip(&case.values) {
                if let Edit::AddMass { at, rear_wheels } = &x.edit {
                    let m = v.as_f64().expect("checked: add_mass values are numbers");
                    if let Err(e) = add_mass(tractor, m, *at, *rear_wheels, &x.name) {
                        result = Err(e);
                        break;
                    }
                }
            }
        }
        if let toml::Value::Table(t) = options_root {
            *options = t;
        }
        result
    }

    /// Copies of the base trees with case `index` applied.
    pub fn case_trees(&self, case: &Case) -> Result<CaseTrees, Problem> {
        let mut t = CaseTrees {
            tractor: self.tractor.clone(),
            configuration: self.configuration.clone(),
            scenario: self.scenario.clone(),
            options: self.options.clone(),
        };
        self.apply(
            case,
            &mut t.tractor,
            t.configuration.as_mut(),
            t.scenario.as_mut(),
            &mut t.options,
        )?;
        Ok(t)
    }

    /// Whether an edit of the study may touch the tractor file's top-level entry `key`.
    fn edits_entry(&self, key: &str) -> bool {
        self.inputs.iter().any(|x| match &x.edit {
            Edit::Set {
                target: Target::Tractor,
                path,
            } => matches!(path.first(), Some(Segment::Key(k)) if k == key),
            Edit::Set { .. } => false,
            Edit::AddMass { rear_wheels, .. } => matches!(key, "mass" | "parts") || (*rear_wheels && key == "wheels"),
        })
    }

    /// [`Study::case_trees`] with the tractor tree as only the top-level
    /// entries that the study's edits touch (copies of the base file's,
    /// edited): the whole tree is the base file's with these entries replaced
    /// ([`CaseInputs::tractor`](crate::CaseInputs::tractor)), and the other
    /// entries are neither copied nor read again.
    pub fn case_entries(&self, case: &Case) -> Result<CaseTrees, Problem> {
        let base = self.tractor.as_table().expect("a TOML file is a table");
        let edited: toml::Table = base
            .iter()
            .filter(|(k, _)| self.edits_entry(k))
            .map(|(k, v)| (k.clone(), v.clone()))
            .collect();
        let mut t = CaseTrees {
            tractor: toml::Value::Table(edited),
            configuration: self.configuration.clone(),
            scenario: self.scenario.clone(),
            options: self.options.clone(),
        };
        match self.apply(
            case,
            &mut t.tractor,
            t.configuration.as_mut(),
            t.scenario.as_mut(),
            &mut t.options,
        ) {
            Ok(()) => Ok(t),
            // A refusal names the nearest keys of the whole file: the whole trees again.
            Err(_) => self.case_trees(case),
        }
    }

    // ------------------------------------------------------------ outputs

    /// Every output of a document: `Some` for a number (a boolean reads 1 or 0),
    /// `None` for null (the case's output is missing). `Err`: a path the document
    /// does not have, with the nearest ones it has, or a value that is no number.
    pub fn extract(&self, doc: &serde_json::Value) -> Result<Vec<Option<f64>>, Problem> {
        self.outputs
            .iter()
            .enumerate()
            .map(|(i, o)| {
                // The key is formatted only for a message: this runs for every case.
                let key = || format!("output[{i}].path");
                match paths::json_output(doc, &o.path, &key)? {
                    Reached::Value(v) => output_value(v, &key, &o.path_text),
                    Reached::Missing => Ok(None),
                }
            })
            .collect()
    }

    /// Check every output path against one analysis document (the command line
    /// runs the base files once before any case); all problems at once.
    pub fn check_outputs(&self, doc: &serde_json::Value) -> Result<(), StudyError> {
        let mut p = Problems::default();
        for o in &self.outputs {
            let key = || {
                format!(
                    "output[{}].path",
                    self.outputs.iter().position(|x| x.name == o.name).unwrap_or(0)
                )
            };
            // A string, array or object is no output in any case: refused
            // here, not as a failed row of every case.
            // A path through a null or past an array's end may reach a value
            // in another case: only a path that leaves the document otherwise
            // (a key its object lacks) is refused.
            let checked = paths::json_output(doc, &o.path, &key).and_then(|r| match r {
                Reached::Value(v) => output_value(v, &key, &o.path_text).map(|_| ()),
                Reached::Missing => Ok(()),
            });
            if let Err(e) = checked {
                p.add(e);
            }
        }
        p.finish()
    }
}

/// An output's value in a document: a number, a boolean as 1 or 0, null as
/// missing; anything else is refused with the output's key and path.
fn output_value(v: &serde_json::Value, key: &dyn Fn() -> String, path_text: &str) -> Result<Option<f64>, Problem> {
    match v {
        serde_json::Value::Null => Ok(None),
        serde_json::Value::Bool(b) => Ok(Some(if *b { 1.0 } else { 0.0 })),
        serde_json::Value::Number(n) => Ok(n.as_f64()),
        other => Err(Problem::new(
            key(),
            format!("\"{path_text}\""),
            format!(
                "is {} in the analysis document, not a number",
                match other {
                    serde_json::Value::String(_) => "a string",
                    serde_json::Value::Array(_) => "an array",
                    _ => "an object",
                }
            ),
        )),
    }
}

fn set(
    root: &mut toml::Value,
    path: &[Segment],
    key: &str,
    what: &str,
    name: &str,
    v: &InputValue,
    may_add: bool,
) -> Result<(), Problem> {
    match locate(root, path, key, what)? {
        Slot::Present(slot) => {
            *slot = match (&*slot, v) {
                (toml::Value::Integer(_), InputValue::Number(x)) => {
                    if x.fract() == 0.0 && x.abs() < 9.0e15 {
                        toml::Value::Integer(*x as i64)
                    } else {
                        return Err(Problem::new(
                            name,
                            x,
                            format!("must be a whole number: the {what} gives an integer at `{key}`"),
                        ));
                    }
                }
                _ => v.to_toml(),
            };
            Ok(())
        }
        Slot::MissingLeaf(table, k) if may_add => {
            // An option the study's `options` leave out: a whole number is
            // written as an integer, which an integer option (a count)
            // needs and a real one reads as the same number.
            let value = match v {
                InputValue::Number(x) if x.fract() == 0.0 && x.abs() < 9.0e15 => toml::Value::Integer(*x as i64),
                _ => v.to_toml(),
            };
            table.insert(k, value);
            Ok(())
        }
        Slot::MissingLeaf(..) => unreachable!("checked when the study was read"),
    }
}

fn get_f64(t: &toml::Table, k: &str) -> Option<f64> {
    t.get(k).and_then(number)
}

fn get_vec3(t: &toml::Table, k: &str) -> Option<[f64; 3]> {
    let a = t.get(k)?.as_array()?;
    if a.len() != 3 {
        return None;
    }
    Some([number(&a[0])?, number(&a[1])?, number(&a[2])?])
}

fn vec3(x: [f64; 3]) -> toml::Value {
    toml::Value::Array(x.iter().map(|&v| toml::Value::Float(v)).collect())
}

/// What adding a point mass does to `[mass]`: the new total and CoG, and
/// the inertia and products where the file gives inertia (the products
/// written where the file gives them or they become non-zero).
pub(crate) struct AddedMass {
    pub total: f64,
    pub cog: [f64; 3],
    pub inertia: Option<([f64; 3], Option<[f64; 3]>)>,
}

/// [`AddedMass`] of a point mass `m` at `p` on a tractor of mass `m0` and CoG
/// `c0` with the moments `i0` and products `prod0` its file gives; `None` for
/// `m = 0`, which leaves the file as it is. `parts_tractor`: the file has
/// `[[parts]]`. The one arithmetic of both edits: of the tree ([`add_mass`])
/// and of the parsed file (`file_edits`).
pub(crate) fn added_mass(
    m: f64,
    p: [f64; 3],
    name: &str,
    parts_tractor: bool,
    (m0, c0): (f64, [f64; 3]),
    (i0, prod0): (Option<[f64; 3]>, Option<[f64; 3]>),
) -> Result<Option<AddedMass>, Problem> {
    if m == 0.0 {
        return Ok(None);
    }
    if !m.is_finite() {
        return Err(Problem::new(name, m, "the added mass must be a finite number, kg"));
    }
    // Refused here, not by the tractor's validation, whose message would name
    // a part (`parts[9]`) that the user's file does not have.
    if parts_tractor && m < 0.0 {
        return Err(Problem::new(
            name,
            m,
            format!(
                "is the study's added mass (`add_mass`), a point part `added mass ({name})` of this tractor built \
                 from [[parts]], and a part's mass must be positive: to remove mass, vary the parts' masses"
            ),
        ));
    }
    let m1 = m0 + m;
    if m1.is_nan() || m1 <= 0.0 {
        return Err(Problem::new(
            name,
            m,
            format!("leaves a total mass of {m1} kg: the tractor's mass must stay positive"),
        ));
    }
    let c1: [f64; 3] = std::array::from_fn(|a| (m0 * c0[a] + m * p[a]) / m1);
    let inertia = i0.map(|i0| {
        let had_products = prod0.is_some();
        let prod0 = prod0.unwrap_or([0.0; 3]);
        let d0: [f64; 3] = std::array::from_fn(|a| c0[a] - c1[a]);
        let d1: [f64; 3] = std::array::from_fn(|a| p[a] - c1[a]);
        let moment = |a: usize, b: usize| m0 * (d0[a] * d0[a] + d0[b] * d0[b]) + m * (d1[a] * d1[a] + d1[b] * d1[b]);
        // Products as the file defines them: ∫xy dm, ∫xz dm, ∫yz dm.
        let product = |a: usize, b: usize| m0 * d0[a] * d0[b] + m * d1[a] * d1[b];
        let i1 = [i0[0] + moment(1, 2), i0[1] + moment(0, 2), i0[2] + moment(0, 1)];
        let prod1 = [
            prod0[0] + product(0, 1),
            prod0[1] + product(0, 2),
            prod0[2] + product(1, 2),
        ];
        (i1, (had_products || prod1.iter().any(|&x| x != 0.0)).then_some(prod1))
    });
    Ok(Some(AddedMass {
        total: m1,
        cog: c1,
        inertia,
    }))
}

/// The name of the point part an added mass makes on a tractor built from parts.
pub(crate) fn added_part_name(name: &str) -> String {
    format!("added mass ({name})")
}

/// Add a point mass `m` at `p`: `mass.total_kg`, `mass.cog_m` and, where the file
/// gives them, `mass.inertia_kg_m2` with its products by the parallel-axis
/// theorem about the new CoG. A tractor built from `[[parts]]` also gains a point
/// part, so that its solved ballast and its parts' inertia stay what they were.
/// The mass belongs to the rear body (a pivoting front axle keeps its own mass and
/// CoG). `rear_wheels`: the mass is also wheel ballast.
fn add_mass(tree: &mut toml::Value, m: f64, p: [f64; 3], rear_wheels: bool, name: &str) -> Result<(), Problem> {
    let root = tree.as_table_mut().expect("a TOML file is a table");
    let parts_tractor = matches!(root.get("parts"), Some(toml::Value::Array(a)) if !a.is_empty());
    let mass = root
        .get_mut("mass")
        .and_then(|x| x.as_table_mut())
        .expect("checked: the tractor has [mass]");
    let Some(added) = added_mass(
        m,
        p,
        name,
        parts_tractor,
        (
            get_f64(mass, "total_kg").expect("checked"),
            get_vec3(mass, "cog_m").expect("checked"),
        ),
        (
            get_vec3(mass, "inertia_kg_m2"),
            mass.contains_key("inertia_products_kg_m2")
                .then(|| get_vec3(mass, "inertia_products_kg_m2").unwrap_or([0.0; 3])),
        ),
    )?
    else {
        return Ok(());
    };
    if let Some((i1, prod1)) = added.inertia {
        mass.insert("inertia_kg_m2".into(), vec3(i1));
        if let Some(prod1) = prod1 {
            mass.insert("inertia_products_kg_m2".into(), vec3(prod1));
        }
    }
    mass.insert("total_kg".into(), toml::Value::Float(added.total));
    mass.insert("cog_m".into(), vec3(added.cog));
    if let Some(toml::Value::Array(parts)) = root.get_mut("parts") {
        if !parts.is_empty() {
            let mut part = toml::Table::new();
            part.insert("name".into(), toml::Value::String(added_part_name(name)));
            part.insert("shape".into(), toml::Value::String("point".into()));
            part.insert("centre_m".into(), vec3(p));
            part.insert("mass_kg".into(), toml::Value::Float(m));
            parts.push(toml::Value::Table(part));
        }
    }
    if rear_wheels {
        let wheels = root
            .get_mut("wheels")
            .and_then(|x| x.as_table_mut())
            .expect("checked: the tractor has [wheels]");
        let w = get_f64(wheels, "rear_wheels_mass_kg").unwrap_or(0.0) + m;
        wheels.insert("rear_wheels_mass_kg".into(), toml::Value::Float(w));
    }
    Ok(())
}

fn study_hash(file: &StudyFile, base: &BaseFiles) -> String {
    let mut text = String::new();
    let mut part = |label: &str, s: &str| {
        text.push_str(&format!("{label} {}\n{s}\n", s.len()));
    };
    part("engine", concat!("overturn-study ", env!("CARGO_PKG_VERSION")));
    part("study", &file.canonical_text());
    part("tractor", &base.tractor);
    // Absent from the hash of a study of a tractor file, which stays what it was.
    if let Some(c) = &base.configuration {
        part("configuration", c);
    }
    if file.scenario.is_some() {
        part("scenario", base.scenario.as_deref().unwrap_or(""));
    }
    for d in file.documents() {
        part(
            &format!("document {d}"),
            base.documents.get(d).map_or("", |s| s.as_str()),
        );
    }
    crate::hash::sha256_hex(text.as_bytes())
}
