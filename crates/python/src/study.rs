//! Studies from Python: the study file and the files it names as one bundle
//! (what a task of a distributed run carries), run in memory, in shards, and
//! merged, with the rows, the cases table and the summary of `overturn study`.

use std::path::Path;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Duration;

use overturn_analysis::cases::CaseRunner;
use overturn_study::{
    merge_owned_chunks, summarize, Case, CaseAnalysis, CaseDocument, CaseFailure, CaseInputs, Chunk, MemorySink,
    Progress, ReadError, Row, RunReport, ShardSpec, Status, Study, StudyError, StudyTexts,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use serde::{Deserialize, Serialize};

use crate::{convert, errors, options, path_arg, read_text};

const BUNDLE_SCHEMA: &str = "overturn.study-bundle.v1";

/// A study file and the texts of the files it names: everything a run needs,
/// with no file system (the fields of the command line's `study.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Bundle {
    schema: String,
    #[serde(flatten)]
    texts: StudyTexts,
}

fn study_error(py: Python<'_>, context: &str, e: &StudyError) -> PyErr {
    let message = e.to_string();
    // A study file that does not parse has its key only in the message.
    let parsed = errors::parse_problem(&message);
    errors::input_error(
        py,
        format!("{context}: {message}"),
        e.problems().first().or(parsed.as_ref()),
    )
}

impl Bundle {
    fn study(&self, py: Python<'_>) -> PyResult<Study> {
        self.texts
            .study()
            .map_err(|e| study_error(py, &self.texts.study_file, &e))
    }

    fn from_json(py: Python<'_>, text: &str) -> PyResult<Bundle> {
        let b: Bundle = serde_json::from_str(text).map_err(|e| {
            errors::input_error(
                py,
                format!("not a study bundle ({e}): make one with overturn.study_bundle"),
                None,
            )
        })?;
        if b.schema != BUNDLE_SCHEMA {
            let p = overturn_model::Problem::new(
                "schema",
                format!("{:?}", b.schema),
                format!("must be {BUNDLE_SCHEMA:?}"),
            );
            return Err(errors::problem(py, &p));
        }
        Ok(b)
    }
}

/// Read a study (its text, named `study_file`, with the files it names relative to `dir`).
fn bundle(py: Python<'_>, study_file: String, text: String, dir: &Path) -> PyResult<Bundle> {
    let texts = StudyTexts::read(study_file.clone(), text, dir, |p, _| read_text(py, p)).map_err(|e| match e {
        ReadError::Read(e) => e,
        ReadError::Study(e) => study_error(py, &study_file, &e),
    })?;
    Ok(Bundle {
        schema: BUNDLE_SCHEMA.into(),
        texts,
    })
}

/// The bundle of a study file (a path) or of a study given as a dict (its
/// files relative to `base_dir`, default the working directory), as JSON text.
#[pyfunction]
#[pyo3(signature = (study, base_dir = None))]
fn study_bundle(py: Python<'_>, study: &Bound<'_, PyAny>, base_dir: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
    let base_dir = base_dir
        .filter(|d| !d.is_none())
        .map(|d| path_arg(d, "base_dir", "a directory (str or os.PathLike)"))
        .transpose()?;
    let b = errors::guard(py, || match study.cast::<PyDict>() {
        Ok(d) => {
            let table = convert::dict_to_table(d, "")?;
            let text = toml::to_string(&table).map_err(|e| PyTypeError::new_err(format!("study: {e}")))?;
            bundle(py, "study (dict)".into(), text, &base_dir.unwrap_or_default())
        }
        Err(_) => {
            let path = path_arg(
                study,
                "study",
                "a study file's path (str or os.PathLike) or a dict of its keys",
            )?;
            let text = read_text(py, &path)?;
            let dir = base_dir.unwrap_or_else(|| path.parent().map(Path::to_path_buf).unwrap_or_default());
            bundle(py, path.display().to_string(), text, &dir)
        }
    })?;
    serde_json::to_string(&b).map_err(|e| errors::internal(py, e.to_string()))
}

/// The case runner of a study (its options checked), and the base files run
/// once (without the GIL): the options and every output path are checked
/// before any case runs.
fn case_runner(py: Python<'_>, study: &Study, b: &Bundle) -> PyResult<CaseRunner> {
    // The options table key by key first, as keyword options are checked.
    if let Err(p) = options::check(study.file().analysis, study.base_options(), "options.") {
        return Err(errors::input_error(
            py,
            format!("{}: {p}", b.texts.study_file),
            Some(&p),
        ));
    }
    let runner = CaseRunner::new(study, b.texts.scenario_name.as_deref().unwrap_or_default())
        .map_err(|e| options::options_error(py, &e, &b.texts.study_file))?;
    py.detach(|| runner.check_base(study))
        .map_err(|e| errors::input_error(py, format!("{}: {e}", b.texts.study_file), e.problem()))?;
    Ok(runner)
}

/// The `threads` argument: `None` (one per core) or a whole number, checked
/// as `--threads` is; any other value is an `InputError` naming it.
fn threads_arg(py: Python<'_>, threads: Option<&Bound<'_, PyAny>>) -> PyResult<Option<usize>> {
    let Some(t) = threads.filter(|t| !t.is_none()) else {
        return Ok(None);
    };
    let value = || convert::repr(t);
    if t.is_instance_of::<pyo3::types::PyBool>() {
        return Err(errors::problem(
            py,
            &overturn_model::Problem::new("threads", value(), "must be a whole number of worker threads"),
        ));
    }
    let n: i128 = t.extract().map_err(|_| {
        errors::problem(
            py,
            &overturn_model::Problem::new("threads", value(), "must be a whole number of worker threads"),
        )
    })?;
    let n = usize::try_from(n.max(0)).unwrap_or(usize::MAX);
    overturn_study::check_threads("threads", n).map_err(|p| {
        // A negative count is reported as given, not as 0.
        errors::problem(py, &overturn_model::Problem::new(p.key, value(), p.constraint))
    })?;
    Ok(Some(n))
}

/// Progress counted by the worker threads and read by the Python thread.
#[derive(Default)]
struct Counter {
    total: AtomicU64,
    done: AtomicU64,
    cancelled: AtomicBool,
}

impl Progress for Counter {
    fn start(&self, shard_cases: u64, already_done: u64) {
        self.total.store(shard_cases, Ordering::Relaxed);
        self.done.store(already_done, Ordering::Relaxed);
    }

    fn case_done(&self, _: Status) {
        self.done.fetch_add(1, Ordering::Relaxed);
    }
}

/// The case runner, each case `failed` once Ctrl-C has cancelled the run.
struct Cancellable<'a> {
    runner: &'a CaseRunner,
    cancelled: &'a AtomicBool,
}

impl Cancellable<'_> {
    fn cancelled(&self) -> bool {
        self.cancelled.load(Ordering::Relaxed)
    }
}

impl CaseAnalysis for Cancellable<'_> {
    fn document(&self, c: CaseInputs) -> Result<CaseDocument, CaseFailure> {
        if self.cancelled() {
            return Err(CaseFailure::failed("cancelled"));
        }
        self.runner.document(c)
    }

    fn case_document(&self, study: &Study, case: &Case) -> Option<Result<CaseDocument, CaseFailure>> {
        if self.cancelled() {
            return Some(Err(CaseFailure::failed("cancelled")));
        }
        self.runner.case_document(study, case)
    }
}

/// Run one shard into memory without the GIL, on `threads` worker threads;
/// every 0.1 s the Python thread calls `progress(done, total)` and looks for
/// Ctrl-C (which stops the run: the remaining cases are skipped and
/// `KeyboardInterrupt` raised).
fn run_chunks(
    py: Python<'_>,
    b: &Bundle,
    shard: ShardSpec,
    threads: Option<usize>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(Study, Vec<Chunk>, RunReport)> {
    let study = b.study(py)?;
    let runner = case_runner(py, &study, b)?;
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = threads {
        pool = pool.num_threads(n);
    }
    let pool = pool
        .build()
        .map_err(|e| errors::internal(py, format!("starting the worker threads: {e}")))?;
    let counter = Counter::default();
    let mut python_error: Option<PyErr> = None;
    let outcome = py.detach(|| {
        std::thread::scope(|s| {
            let work = s.spawn(|| {
                std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
                    let mut sink = MemorySink::default();
                    let analysis = Cancellable {
                        runner: &runner,
                        cancelled: &counter.cancelled,
                    };
                    pool.install(|| overturn_study::run_analysis(&study, shard, &analysis, &mut sink, &counter))
                        .map(|report| (sink.chunks, report))
                }))
            });
            while !work.is_finished() {
                std::thread::sleep(Duration::from_millis(100));
                if counter.cancelled.load(Ordering::Relaxed) {
                    continue;
                }
                Python::attach(|py| {
                    let r = py.check_signals().and_then(|()| match &progress {
                        Some(cb) => cb
                            .call1(
                                py,
                                (
                                    counter.done.load(Ordering::Relaxed),
                                    counter.total.load(Ordering::Relaxed),
                                ),
                            )
                            .map(|_| ()),
                        None => Ok(()),
                    });
                    if let Err(e) = r {
                        counter.cancelled.store(true, Ordering::Relaxed);
                        python_error = Some(e);
                    }
                });
            }
            work.join()
        })
    });
    if let Some(e) = python_error {
        return Err(e);
    }
    let (chunks, report) = match outcome {
        Ok(Ok(Ok(r))) => r,
        Ok(Ok(Err(e))) => return Err(study_error(py, &b.texts.study_file, &e)),
        Ok(Err(payload)) | Err(payload) => {
            return Err(errors::internal(
                py,
                format!(
                    "internal error (please report it): {}",
                    errors::panic_message(&*payload)
                ),
            ))
        }
    };
    if let Some(cb) = &progress {
        cb.call1(
            py,
            (
                counter.done.load(Ordering::Relaxed),
                counter.total.load(Ordering::Relaxed),
            ),
        )?;
    }
    Ok((study, chunks, report))
}

fn report_dict<'py>(py: Python<'py>, r: &RunReport) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("cases", r.shard_cases)?;
    d.set_item("computed", r.computed)?;
    d.set_item("ok", r.ok)?;
    d.set_item("invalid", r.invalid)?;
    d.set_item("failed", r.failed)?;
    Ok(d)
}

/// The outputs of a whole study: the cases table as Parquet bytes (the
/// command's `cases.parquet`) and the summary (its `summary.json`).
fn outputs<'py>(py: Python<'py>, study: &Study, rows: &[Row]) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyAny>)> {
    let (parquet, summary) = py.detach(|| {
        let parquet = overturn_study::table::parquet(study, rows);
        let summary = summarize(study, rows);
        (parquet, summary)
    });
    let parquet = parquet.map_err(|e| errors::internal(py, e.to_string()))?;
    let summary = summary.map_err(|e| errors::internal(py, e.to_string()))?;
    Ok((PyBytes::new(py, &parquet), convert::json_to_py(py, &summary, false)?))
}

/// Run a whole study in this process: (cases table as Parquet bytes, summary, run report).
#[pyfunction]
#[pyo3(signature = (bundle, threads = None, progress = None))]
fn run_study<'py>(
    py: Python<'py>,
    bundle: &str,
    threads: Option<&Bound<'py, PyAny>>,
    progress: Option<Py<PyAny>>,
) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyAny>, Bound<'py, PyDict>)> {
    let threads = threads_arg(py, threads)?;
    let b = Bundle::from_json(py, bundle)?;
    let (study, chunks, report) = run_chunks(py, &b, ShardSpec::ALL, threads, progress)?;
    let rows = merge_owned_chunks(&study, chunks).map_err(|e| study_error(py, &b.texts.study_file, &e))?;
    let (parquet, summary) = outputs(py, &study, &rows)?;
    Ok((parquet, summary, report_dict(py, &report)?))
}

/// Run shard `index` of `count` (the cases with case index mod count = index,
/// as `overturn study --shard index/count`): its chunks' bytes
/// (`overturn_study::chunks_to_bytes`).
#[pyfunction]
#[pyo3(signature = (bundle, index, count, threads = None))]
fn run_shard<'py>(
    py: Python<'py>,
    bundle: &str,
    index: u64,
    count: u64,
    threads: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyBytes>> {
    let threads = threads_arg(py, threads)?;
    let b = Bundle::from_json(py, bundle)?;
    let shard = ShardSpec::parse(&format!("{index}/{count}")).map_err(|p| errors::problem(py, &p))?;
    let (_, chunks, _) = run_chunks(py, &b, shard, threads, None)?;
    Ok(PyBytes::new(py, &overturn_study::chunks_to_bytes(&chunks)))
}

/// The case indices of shard `index` of `count` in the study.
#[pyfunction]
fn shard_cases(py: Python<'_>, bundle: &str, index: u64, count: u64) -> PyResult<Vec<u64>> {
    let b = Bundle::from_json(py, bundle)?;
    let study = b.study(py)?;
    let shard = ShardSpec::parse(&format!("{index}/{count}")).map_err(|p| errors::problem(py, &p))?;
    let total = study.case_count();
    Ok((0..shard.chunk_count(total))
        .flat_map(|o| shard.chunk_cases(total, o))
        .collect())
}

/// Join shards' chunks (each `run_shard`'s bytes). With every case present:
/// (Parquet bytes, summary, []); with some missing (a shard that failed): the
/// table of the cases present, no summary (`None`) and the missing case indices.
#[pyfunction]
fn merge_shards<'py>(
    py: Python<'py>,
    bundle: &str,
    shards: Vec<Vec<u8>>,
) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyAny>, Vec<u64>)> {
    let b = Bundle::from_json(py, bundle)?;
    let study = b.study(py)?;
    let mut chunks: Vec<Chunk> = Vec::new();
    for s in &shards {
        let c = overturn_study::chunks_from_bytes(s)
            .map_err(|e| errors::input_error(py, format!("not the chunks of a shard: {e}"), None))?;
        chunks.extend(c);
    }
    let total = study.case_count();
    let mut present = vec![false; total as usize];
    for c in &chunks {
        for r in &c.rows {
            if let Some(p) = present.get_mut(r.case as usize) {
                *p = true;
            }
        }
    }
    let missing: Vec<u64> = (0..total).filter(|&i| !present[i as usize]).collect();
    if missing.is_empty() {
        let rows = merge_owned_chunks(&study, chunks).map_err(|e| study_error(py, &b.texts.study_file, &e))?;
        let (parquet, summary) = outputs(py, &study, &rows)?;
        return Ok((parquet, summary, missing));
    }
    let mut rows: Vec<Row> = chunks.into_iter().flat_map(|c| c.rows).collect();
    rows.sort_by_key(|r| r.case);
    rows.dedup_by_key(|r| r.case);
    let parquet = overturn_study::table::parquet(&study, &rows).map_err(|e| errors::internal(py, e.to_string()))?;
    Ok((PyBytes::new(py, &parquet), py.None().into_bound(py), missing))
}

/// The study's case count and hash.
#[pyfunction]
fn study_info(py: Python<'_>, bundle: &str) -> PyResult<(u64, String, String)> {
    let b = Bundle::from_json(py, bundle)?;
    let study = b.study(py)?;
    Ok((study.case_count(), study.hash().to_string(), study.file().name.clone()))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(study_bundle, m)?)?;
    m.add_function(wrap_pyfunction!(run_study, m)?)?;
    m.add_function(wrap_pyfunction!(run_shard, m)?)?;
    m.add_function(wrap_pyfunction!(shard_cases, m)?)?;
    m.add_function(wrap_pyfunction!(merge_shards, m)?)?;
    m.add_function(wrap_pyfunction!(study_info, m)?)?;
    Ok(())
}
