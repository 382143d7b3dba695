//! # overturn-python
//!
//! The extension module `overturn._native` of the Python package `overturn`
//! (python/): a front end like the command line, over the same code path
//! (`overturn_analysis`, `overturn_study`). Keyword arguments become the
//! analysis's options table (the study file's option names: `increment_deg`,
//! `radius_m`, `side`), the returned JSON document becomes Python values
//! (`convert.rs`), errors become the package's exceptions (`errors.rs`). The GIL
//! is released while an analysis or a study runs.
//!
//! The Python API, its units and its types are documented in the package
//! (`python/overturn/__init__.py`, the stubs and python/README.md).

use std::path::Path;
use std::sync::Arc;

use overturn_analysis::{input, Analysis, ScenarioText};
use overturn_model::{Configuration, Problem, Tractor};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

mod convert;
mod errors;
mod options;
mod study;

/// Read a file as text; a missing or unreadable file is an `InputError` naming it
/// (the command line's message).
fn read_text(py: Python<'_>, path: &Path) -> PyResult<String> {
    std::fs::read_to_string(path).map_err(|e| {
        let p = Problem::new(
            "path",
            format!("{:?}", path.display().to_string()),
            format!("cannot read it: {e}"),
        );
        errors::input_error(py, format!("cannot read {}: {e}", path.display()), Some(&p))
    })
}

/// A path from a str or an os.PathLike; anything else is an `InputError`
/// naming `key` and saying what it takes (`what`).
fn path_arg(obj: &Bound<'_, PyAny>, key: &str, what: &str) -> PyResult<std::path::PathBuf> {
    let py = obj.py();
    let refused = || errors::problem(py, &Problem::new(key, convert::repr(obj), format!("must be {what}")));
    let p = py
        .import("os")?
        .getattr("fspath")?
        .call1((obj,))
        .map_err(|_| refused())?;
    p.extract::<String>()
        .map(std::path::PathBuf::from)
        .map_err(|_| refused())
}

const A_PATH: &str = "a path (str or os.PathLike)";

/// The `positions` of `from_file`: a list (or tuple) of str; a bare str,
/// which would read as its letters, is refused.
fn positions_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<String>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Vec::new());
    };
    let refused = |hint: &str| {
        let p = Problem::new(
            "positions",
            convert::repr(obj),
            format!("must be a list of \"LOAD=POSITION\" or \"POSITION\" strings{hint}"),
        );
        errors::problem(obj.py(), &p)
    };
    if let Ok(s) = obj.cast::<PyString>() {
        return Err(refused(&format!(" (give [{:?}])", s.to_cow()?)));
    }
    obj.extract::<Vec<String>>().map_err(|_| refused(""))
}

/// Where a tractor came from, enough to build it again (pickling, `to_dict`).
#[derive(Debug, Clone)]
struct Source {
    /// The tractor file's name in messages.
    name: String,
    /// The tractor file's text.
    text: String,
    /// A configuration file's name and text.
    configuration: Option<(String, String)>,
    /// The positions chosen for the loads (`--position`).
    positions: Vec<String>,
}

/// A validated tractor (schema `overturn.tractor.v1`, or a configuration with
/// its loads at the chosen positions), and every analysis of it.
#[pyclass(frozen, module = "overturn._native", name = "Tractor")]
struct PyTractor {
    tractor: Arc<Tractor>,
    source: Source,
}

/// The configuration of a tractor's source: a tractor file's text, or a
/// configuration file's with the tractor file's text it named.
fn source_configuration(py: Python<'_>, source: &Source) -> PyResult<Configuration> {
    match &source.configuration {
        None => input::tractor_file(&source.text, &source.name).map_err(|e| errors::input_file_error(py, &e)),
        Some((cname, ctext)) => {
            input::configuration(Path::new(cname), ctext, |_| Ok::<_, PyErr>(Some(source.text.clone())))
                .map_err(|e| errors::read_error(py, e))
        }
    }
}

/// The tractor of `conf` (from `source`) with its loads at the source's positions.
fn with_positions(py: Python<'_>, conf: &Configuration, source: Source) -> PyResult<PyTractor> {
    let name = source.configuration.as_ref().map_or(&source.name, |(cname, _)| cname);
    let tractor =
        input::tractor(conf, &source.positions, name, "positions").map_err(|e| errors::input_file_error(py, &e))?;
    Ok(PyTractor {
        tractor: Arc::new(tractor),
        source,
    })
}

fn build(py: Python<'_>, source: Source) -> PyResult<PyTractor> {
    let conf = source_configuration(py, &source)?;
    with_positions(py, &conf, source)
}

/// The scenario argument of handling and impact: a preset's name, a scenario
/// file's path, or the file's contents as a dict.
enum ScenarioArg {
    Preset(String),
    File { name: String, text: String },
}

fn scenario_arg(py: Python<'_>, obj: &Bound<'_, PyAny>, presets: &[&str], names: &str) -> PyResult<ScenarioArg> {
    if let Ok(d) = obj.cast::<PyDict>() {
        let table = convert::dict_to_table(d, "scenario")?;
        let text = toml::to_string(&table).map_err(|e| PyTypeError::new_err(format!("scenario: {e}")))?;
        return Ok(ScenarioArg::File {
            name: "scenario (dict)".into(),
            text,
        });
    }
    if let Ok(s) = obj.cast::<PyString>() {
        let s = s.to_cow()?;
        let s: &str = &s;
        if presets.contains(&s) {
            return Ok(ScenarioArg::Preset(s.to_string()));
        }
    }
    let path = path_arg(
        obj,
        "scenario",
        &format!("a preset ({names}), a scenario file's path or a dict of its keys"),
    )?;
    if !path.exists() {
        let shown = path.display().to_string();
        let hint = match options::nearest(&shown, presets) {
            Some(n) => format!(" (did you mean {n:?}?)"),
            None => String::new(),
        };
        let constraint = format!("neither a preset ({names}) nor an existing scenario file{hint}");
        let p = Problem::new("scenario", &shown, &constraint);
        return Err(errors::input_error(
            py,
            format!("scenario {shown}: {constraint}"),
            Some(&p),
        ));
    }
    Ok(ScenarioArg::File {
        name: path.display().to_string(),
        text: read_text(py, &path)?,
    })
}

/// Run an analysis without the GIL; its document as Python values.
fn run_analysis<'py>(
    py: Python<'py>,
    tractor: &Tractor,
    analysis: Analysis,
    scenario: Option<(&str, &str)>,
    table: &toml::Table,
) -> PyResult<Bound<'py, PyAny>> {
    let scenario = scenario.map(|(text, name)| ScenarioText { text, name });
    let doc = errors::guard(py, || {
        let r = py.detach(|| {
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                overturn_analysis::document(analysis, tractor, scenario, table)
            }))
        });
        match r {
            Ok(r) => Ok(r),
            Err(payload) => Err(errors::internal(
                py,
                format!(
                    "internal error (please report it): {}",
                    errors::panic_message(&*payload)
                ),
            )),
        }
    })?;
    match doc {
        Ok(v) => convert::json_to_py(py, &v, true),
        Err(e) => Err(errors::analysis_error(py, &e)),
    }
}

#[pymethods]
impl PyTractor {
    /// Read a tractor file (`overturn.tractor.v1`) or a configuration file
    /// (`overturn.configuration.v1`, the tractor file it names relative to it).
    #[staticmethod]
    #[pyo3(signature = (path, positions = None))]
    fn from_file(py: Python<'_>, path: &Bound<'_, PyAny>, positions: Option<&Bound<'_, PyAny>>) -> PyResult<PyTractor> {
        let path = path_arg(path, "path", A_PATH)?;
        let positions = positions_arg(positions)?;
        let text = read_text(py, &path)?;
        let name = path.display().to_string();
        errors::guard(py, || {
            // The tractor file a configuration names, as read.
            let mut named: Option<(String, String)> = None;
            let conf = input::configuration(&path, &text, |p| {
                if !p.is_file() {
                    return Ok(None);
                }
                let t = read_text(py, p)?;
                named = Some((p.display().to_string(), t.clone()));
                Ok(Some(t))
            })
            .map_err(|e| errors::read_error(py, e))?;
            let source = match named {
                None => Source {
                    name,
                    text,
                    configuration: None,
                    positions,
                },
                Some((tractor_name, tractor_text)) => Source {
                    name: tractor_name,
                    text: tractor_text,
                    configuration: Some((name, text)),
                    positions,
                },
            };
            with_positions(py, &conf, source)
        })
    }

    /// A tractor from the text of a tractor file; `name` names it in messages.
    #[staticmethod]
    #[pyo3(signature = (text, name = "tractor (text)"))]
    fn from_toml(py: Python<'_>, text: String, name: &str) -> PyResult<PyTractor> {
        errors::guard(py, || {
            build(
                py,
                Source {
                    name: name.to_string(),
                    text,
                    configuration: None,
                    positions: Vec::new(),
                },
            )
        })
    }

    /// A tractor from a dict with the tractor file's keys and units.
    #[staticmethod]
    #[pyo3(signature = (d, name = "tractor (dict)"))]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyDict>, name: &str) -> PyResult<PyTractor> {
        let table = convert::dict_to_table(d, "")?;
        let text = toml::to_string(&table).map_err(|e| PyTypeError::new_err(format!("{name}: {e}")))?;
        Self::from_toml(py, text, name)
    }

    /// Rebuild from the parts `__reduce__` gives (pickling).
    #[staticmethod]
    fn _from_parts(
        py: Python<'_>,
        name: String,
        text: String,
        configuration: Option<(String, String)>,
        positions: Vec<String>,
    ) -> PyResult<PyTractor> {
        errors::guard(py, || {
            build(
                py,
                Source {
                    name,
                    text,
                    configuration,
                    positions,
                },
            )
        })
    }

    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let py = slf.py();
        let s = &slf.get().source;
        let f = py.get_type::<PyTractor>().getattr("_from_parts")?;
        let args = (
            s.name.clone(),
            s.text.clone(),
            s.configuration.clone(),
            s.positions.clone(),
        )
            .into_pyobject(py)?;
        Ok((f, args.into_any()))
    }

    /// The tractor file's keys as a dict (file units: m, kg, degrees where the
    /// file has degrees). For a tractor read from a configuration file, the
    /// tractor file it names with the configuration's name, loads (each at
    /// the position chosen) and hitch loads added: `from_dict` builds the same
    /// tractor.
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        convert::toml_to_py(py, &toml::Value::Table(self.file_table(py)?))
    }

    /// The tractor file's text; for a configuration, the tractor file of
    /// `to_dict` (written anew, without the files' comments).
    fn to_toml(&self, py: Python<'_>) -> PyResult<String> {
        if self.source.configuration.is_none() {
            return Ok(self.source.text.clone());
        }
        toml::to_string(&self.file_table(py)?).map_err(|e| errors::internal(py, e.to_string()))
    }

    /// The name the tractor is reported under (its file's path as given).
    #[getter]
    fn name(&self) -> String {
        match &self.source.configuration {
            Some((n, _)) => n.clone(),
            None => self.source.name.clone(),
        }
    }

    /// The positions of the configuration's loads given to `from_file`.
    #[getter]
    fn positions(&self) -> Vec<String> {
        self.source.positions.clone()
    }

    fn __repr__(&self) -> String {
        format!("Tractor({:?})", self.name())
    }

    /// `overturn check`: the document `overturn.check.v1` (mass in kg, CoG in m,
    /// axle loads in N, inertia in kg·m², the support polygon in m).
    fn check<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let v = errors::guard(py, || Ok(overturn_analysis::check::run(&self.tractor).to_value()))?;
        convert::json_to_py(py, &v, true)
    }

    /// `overturn static`: the document `overturn.static.v1` (angles in degrees).
    ///
    /// Options (the command's defaults): `compliance` (False), `heading_step_deg`
    /// (1.0, deg), `curve_step_deg` (0.25, deg), `max_slope_deg` (89.0, deg),
    /// `gravity_m_s2` (9.80665, m/s²).
    #[pyo3(signature = (**options))]
    fn r#static<'py>(&self, py: Python<'py>, options: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        self.simple(py, Analysis::Static, options)
    }

    /// `overturn turn`: the document `overturn.turn.v1`.
    ///
    /// Options: `radius_m` (CoG turning radius for the critical speed, m),
    /// `slope_deg` (0, deg), `heading_deg` (0, deg), `radii_m` ([min, max] of
    /// the curve, m; default 0.5 to 15 wheelbases), `gravity_m_s2` (9.80665).
    #[pyo3(signature = (**options))]
    fn turn<'py>(&self, py: Python<'py>, options: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        self.simple(py, Analysis::Turn, options)
    }

    /// `overturn backward`: the document `overturn.backward.v1`.
    ///
    /// Options: `slope_deg` (facing uphill, 0, deg), `pitch_deg` (initial nose-up
    /// pitch, 0, deg), `drawbar_height_m` (m; default the rear axle height),
    /// `gravity_m_s2` (9.80665).
    #[pyo3(signature = (**options))]
    fn backward<'py>(&self, py: Python<'py>, options: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        self.simple(py, Analysis::Backward, options)
    }

    /// `overturn tilt`: the document `overturn.tilt.v1` (angles in degrees).
    ///
    /// Options: `side` ("both", "right", "left"), `increment_deg` (0.01, deg),
    /// `coarse_deg` (deg), `ramp_deg_s` (a ramp instead of increments, deg/s),
    /// `max_angle_deg` (75, deg), `contact` ("file", "no-sideslip",
    /// "realistic"), `friction`, `track_points`, `step_s` (s),
    /// `settle_tolerance` (2e-5, fraction of g), `long_steps` (16: the longest
    /// step of a fall, in regular steps; 1: regular steps throughout, as on a
    /// tractor whose front axle pivots).
    #[pyo3(signature = (**options))]
    fn tilt<'py>(&self, py: Python<'py>, options: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        self.simple(py, Analysis::Tilt, options)
    }

    /// `overturn drive`: the document `overturn.drive.v1`.
    ///
    /// Options: `test` ("min-turning-radius"), `left_track_kmh`,
    /// `right_track_kmh`, `speed_kmh` (km/h), `steer_deg` (deg, + = left),
    /// `full_lock` (False), `duration_s` (20, s), `ramp_s` (1, s), `fit_after_s`
    /// (s), `slope_deg` (0, deg), `heading_deg` (0, deg), `contact`, `friction`,
    /// `track_points`, `step_s` (s).
    #[pyo3(signature = (**options))]
    fn drive<'py>(&self, py: Python<'py>, options: Option<&Bound<'py, PyDict>>) -> PyResult<Bound<'py, PyAny>> {
        self.simple(py, Analysis::Drive, options)
    }

    /// `overturn scale`: the document `overturn.scale.v1`; `measured` is a
    /// tractor (or its file) with a `[measured]` block (`--measured`).
    ///
    /// Options: `scale` (the model is 1:scale, required), `material` (pla, abs,
    /// petg, steel, …) or `density_kg_m3` (kg/m³), `infill` (1, 0–1),
    /// `model_mass_kg` (kg).
    #[pyo3(signature = (measured = None, **options))]
    fn scale<'py>(
        &self,
        py: Python<'py>,
        measured: Option<&Bound<'py, PyAny>>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let Some(m) = measured.filter(|m| !m.is_none()) else {
            return self.simple(py, Analysis::Scale, options);
        };
        let m: Arc<Tractor> = match m.cast::<PyTractor>() {
            Ok(t) => t.get().tractor.clone(),
            Err(_) => {
                let what = format!("a Tractor or {A_PATH} of a tractor file with a [measured] block");
                path_arg(m, "measured", &what)?;
                PyTractor::from_file(py, m, None)?.tractor
            }
        };
        let table = options::table(py, Analysis::Scale, options)?;
        let Some(measurements) = overturn_analysis::scale::measurements(&m) else {
            let p = Problem::new("measured", "(given)", "has no [measured] block to compare with");
            return Err(errors::problem(py, &p));
        };
        let o: overturn_analysis::scale::Options = overturn_analysis::options_from_table(Analysis::Scale, &table)
            .map_err(|e| errors::analysis_error(py, &e))?;
        let tractor = &self.tractor;
        let r = errors::guard(py, || {
            Ok(py.detach(|| {
                overturn_analysis::scale::run(tractor, &o, Some(&measurements))
                    .map_err(|e| overturn_analysis::rename_options(e, overturn_analysis::scale::OPTION_KEYS))
                    .map(|r| r.to_value())
            }))
        })?;
        match r {
            Ok(v) => convert::json_to_py(py, &v, true),
            Err(e) => Err(errors::analysis_error(py, &e)),
        }
    }

    /// `overturn handling --scenario PRESET|FILE`: the document `overturn.handling.v1`.
    /// `scenario`: a preset (straight-acceleration, braking, step-steer, j-turn,
    /// steady-circle), a scenario file's path, or its keys as a dict.
    ///
    /// Options: `speed_m_s` (m/s), `steer_deg` (deg, + = left), `brake_force_n`
    /// (N), `duration_s` (s), `soil`, `cone_index_kpa` (kPa), `friction`,
    /// `step_ms` (RK4 grid step, ms), `step_control` ("adaptive" or "fixed"),
    /// `gravity_m_s2` (m/s²); presets' defaults as the command's.
    #[pyo3(signature = (scenario, **options))]
    fn handling<'py>(
        &self,
        py: Python<'py>,
        scenario: &Bound<'py, PyAny>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let presets = [
            "straight-acceleration",
            "braking",
            "step-steer",
            "j-turn",
            "steady-circle",
        ];
        let names = overturn_planar::Preset::names();
        let mut table = options::table(py, Analysis::Handling, options)?;
        if table.contains_key("scenario") {
            let p = Problem::new(
                "scenario",
                "(given twice)",
                "give the scenario as the first argument only",
            );
            return Err(errors::problem(py, &p));
        }
        match scenario_arg(py, scenario, &presets, &names)? {
            ScenarioArg::Preset(p) => {
                table.insert("scenario".into(), toml::Value::String(p));
                run_analysis(py, &self.tractor, Analysis::Handling, None, &table)
            }
            ScenarioArg::File { name, text } => {
                run_analysis(py, &self.tractor, Analysis::Handling, Some((&text, &name)), &table)
            }
        }
    }

    /// `overturn impact`: the document `overturn.impact.v1`. `scenario`: "bank"
    /// (default) or "slope", a scenario file's path, or its keys as a dict;
    /// `compare_impulse`: also run the plastic-impulse model.
    ///
    /// Options: `bank_height_m` (m), `face_angle_deg`, `top_slope_deg`,
    /// `lower_slope_deg`, `slope_deg` (deg), `soil` (firm, soft, hard),
    /// `roll_to` ("right", "left"), `start` ("tipping", "upright"),
    /// `roll_rate_deg_s` (deg/s), `forward_speed_m_s` (m/s), `duration_s`,
    /// `step_before_s`, `step_after_s` (s), `restitution`.
    #[pyo3(
        signature = (scenario = None, compare_impulse = None, **options),
        text_signature = "($self, scenario=None, compare_impulse=False, **options)"
    )]
    fn impact<'py>(
        &self,
        py: Python<'py>,
        scenario: Option<&Bound<'py, PyAny>>,
        compare_impulse: Option<&Bound<'py, PyAny>>,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let compare_impulse = match compare_impulse {
            None => false,
            Some(c) => match convert::py_to_toml(c, "compare_impulse")? {
                None => false,
                Some(toml::Value::Boolean(b)) => b,
                Some(v) => {
                    let p = Problem::new("compare_impulse", v, "must be True or False");
                    return Err(errors::problem(py, &p));
                }
            },
        };
        let mut table = options::table(py, Analysis::Impact, options)?;
        if table.contains_key("scenario") || table.contains_key("compare_impulse") {
            let p = Problem::new(
                "scenario",
                "(given twice)",
                "give the scenario and compare_impulse as arguments only",
            );
            return Err(errors::problem(py, &p));
        }
        table.insert("compare_impulse".into(), toml::Value::Boolean(compare_impulse));
        let scenario = match scenario.filter(|s| !s.is_none()) {
            Some(s) => scenario_arg(py, s, &["bank", "slope"], "bank, slope")?,
            None => ScenarioArg::Preset("bank".into()),
        };
        match scenario {
            ScenarioArg::Preset(p) => {
                table.insert("scenario".into(), toml::Value::String(p));
                run_analysis(py, &self.tractor, Analysis::Impact, None, &table)
            }
            ScenarioArg::File { name, text } => {
                run_analysis(py, &self.tractor, Analysis::Impact, Some((&text, &name)), &table)
            }
        }
    }
}

impl PyTractor {
    /// The tractor file's table of [`to_dict`](Self::to_dict).
    fn file_table(&self, py: Python<'_>) -> PyResult<toml::Table> {
        let parse = |name: &str, text: &str| {
            toml::from_str::<toml::Table>(text).map_err(|e| errors::input_error(py, format!("{name}: {e}"), None))
        };
        let mut table = parse(&self.source.name, &self.source.text)?;
        let Some((cname, ctext)) = &self.source.configuration else {
            return Ok(table);
        };
        let conf_table = parse(cname, ctext)?;
        let conf = source_configuration(py, &self.source)?;
        let chosen = conf
            .choose(&self.source.positions)
            .map_err(|e| errors::model_error(py, cname, &e))?;
        if let Some(name) = conf_table.get("name") {
            table.insert("name".into(), name.clone());
        }
        for key in ["load", "hitch_load"] {
            if let Some(toml::Value::Array(added)) = conf_table.get(key) {
                match table.entry(key).or_insert_with(|| toml::Value::Array(Vec::new())) {
                    toml::Value::Array(a) => a.extend(added.iter().cloned()),
                    _ => {
                        return Err(errors::internal(
                            py,
                            format!("{}: `{key}` is not an array", self.source.name),
                        ))
                    }
                }
            }
        }
        if let Some(toml::Value::Array(loads)) = table.get_mut("load") {
            for load in loads.iter_mut().filter_map(toml::Value::as_table_mut) {
                let position = load
                    .get("name")
                    .and_then(toml::Value::as_str)
                    .and_then(|n| chosen.get(n));
                if let Some(p) = position {
                    load.insert("position".into(), toml::Value::String(p.clone()));
                }
            }
        }
        Ok(table)
    }

    fn simple<'py>(
        &self,
        py: Python<'py>,
        analysis: Analysis,
        options: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let table = options::table(py, analysis, options)?;
        run_analysis(py, &self.tractor, analysis, None, &table)
    }
}

/// `overturn cog`: the centre of gravity from a weighing record (a path, or a dict of its keys).
#[pyfunction]
fn cog<'py>(py: Python<'py>, weighings: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let (text, name) = match weighings.cast::<PyDict>() {
        Ok(d) => {
            let table = convert::dict_to_table(d, "")?;
            (
                toml::to_string(&table).map_err(|e| PyTypeError::new_err(format!("weighings: {e}")))?,
                "weighings (dict)".to_string(),
            )
        }
        Err(_) => {
            let path = path_arg(
                weighings,
                "weighings",
                &format!("{A_PATH} of a weighing file or a dict of its keys"),
            )?;
            (read_text(py, &path)?, path.display().to_string())
        }
    };
    let v = errors::guard(py, || {
        let r = input::weighing(&text, &name).map_err(|e| errors::input_file_error(py, &e))?;
        py.detach(|| overturn_analysis::cog::run(&r).map(|r| r.to_value()))
            .map_err(|e| errors::analysis_error(py, &e))
    })?;
    convert::json_to_py(py, &v, true)
}

/// The option names of an analysis (the keyword arguments it takes).
#[pyfunction]
fn option_names(py: Python<'_>, analysis: &str) -> PyResult<Vec<&'static str>> {
    match Analysis::from_name(analysis) {
        Some(a) => Ok(options::names(a).to_vec()),
        None => Err(errors::problem(
            py,
            &Problem::new(
                "analysis",
                format!("{analysis:?}"),
                format!("must be one of {}", Analysis::names()),
            ),
        )),
    }
}

/// The benchmark's reference (python/bench): seconds for `n` runs of an
/// analysis in Rust alone (`overturn_analysis::document`, the document as a
/// JSON value, no Python objects), without the GIL.
#[pyfunction]
#[pyo3(signature = (tractor, analysis, n, **options))]
fn _time_rust(
    py: Python<'_>,
    tractor: &Bound<'_, PyTractor>,
    analysis: &str,
    n: usize,
    options: Option<&Bound<'_, PyDict>>,
) -> PyResult<f64> {
    let a = Analysis::from_name(analysis).ok_or_else(|| PyTypeError::new_err(format!("no analysis {analysis:?}")))?;
    let table = options::table(py, a, options)?;
    let t = tractor.get().tractor.clone();
    let r = py.detach(|| {
        let start = std::time::Instant::now();
        for _ in 0..n {
            std::hint::black_box(overturn_analysis::document(a, &t, None, &table)?);
        }
        Ok(start.elapsed().as_secs_f64())
    });
    r.map_err(|e| errors::analysis_error(py, &e))
}

/// Panic with `message` inside the boundary's guard: the test (python/tests)
/// that a Rust panic reaches Python as `overturn.InternalError`.
#[pyfunction]
fn _panic(py: Python<'_>, message: String) -> PyResult<()> {
    errors::guard(py, || -> PyResult<()> { panic!("{message}") })
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyTractor>()?;
    m.add_function(wrap_pyfunction!(cog, m)?)?;
    m.add_function(wrap_pyfunction!(option_names, m)?)?;
    m.add_function(wrap_pyfunction!(_time_rust, m)?)?;
    m.add_function(wrap_pyfunction!(_panic, m)?)?;
    study::register(m)?;
    Ok(())
}
