//! Running the cases: shards, chunks, the chunk store, and merging.

use std::collections::BTreeSet;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::design::{Case, InputValue, Study};
use crate::error::{Problem, StudyError};

/// Cases per chunk: the unit of writing, of resuming and of progress between
/// writes. Fixed, so that a resumed run cuts its shard into the same chunks.
pub const CHUNK_CASES: u64 = 1024;

/// The most worker threads a run may ask for. Each thread holds its own
/// buffers and stack, and a study gains nothing from more threads than cores:
/// a mistyped count (`--threads 100000`) would otherwise start them all.
pub const MAX_THREADS: usize = 1024;

/// Check a requested worker-thread count; `key` names it in the message
/// (`--threads` on the command line, `threads` in Python).
pub fn check_threads(key: &str, threads: usize) -> Result<(), Problem> {
    if threads == 0 {
        return Err(Problem::new(key, threads, "must be at least 1"));
    }
    if threads > MAX_THREADS {
        return Err(Problem::new(
            key,
            threads,
            format!(
                "must be at most {MAX_THREADS} (a bound against a mistyped count: each thread holds its own buffers)"
            ),
        ));
    }
    Ok(())
}

/// `--shard I/N`: this run computes the cases with `i mod N = I`.
///
/// Round-robin rather than contiguous blocks, so that every shard gets a fair
/// share of every region of a grid (case cost often varies along a grid axis).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct ShardSpec {
    /// This shard, `0 ≤ index < count`.
    pub index: u64,
    /// Number of shards, ≥ 1.
    pub count: u64,
}

impl ShardSpec {
    /// The whole study in one shard (`0/1`).
    pub const ALL: ShardSpec = ShardSpec { index: 0, count: 1 };

    /// Parse `I/N`.
    pub fn parse(text: &str) -> Result<ShardSpec, Problem> {
        let bad = |why: &str| Problem::new("--shard", format!("\"{text}\""), why.to_string());
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| bad("must be I/N, e.g. 0/4 for the first of four shards"))?;
        let index: u64 = i.trim().parse().map_err(|_| bad("I must be a whole number from 0"))?;
        let count: u64 = n.trim().parse().map_err(|_| bad("N must be a whole number from 1"))?;
        if count == 0 {
            return Err(bad("N must be at least 1"));
        }
        if index >= count {
            return Err(bad(&format!(
                "I must be less than N: the shards are numbered 0 to {}",
                count - 1
            )));
        }
        Ok(ShardSpec { index, count })
    }

    /// Number of this shard's cases in a study of `total` cases.
    pub fn case_count(&self, total: u64) -> u64 {
        if self.index >= total {
            0
        } else {
            (total - self.index).div_ceil(self.count)
        }
    }

    /// Number of chunks of this shard.
    pub fn chunk_count(&self, total: u64) -> u64 {
        self.case_count(total).div_ceil(CHUNK_CASES)
    }

    /// The case indices of chunk `ordinal` of this shard.
    pub fn chunk_cases(&self, total: u64, ordinal: u64) -> impl Iterator<Item = u64> {
        let n = self.case_count(total);
        let (lo, hi) = ((ordinal * CHUNK_CASES).min(n), ((ordinal + 1) * CHUNK_CASES).min(n));
        let (index, count) = (self.index, self.count);
        (lo..hi).map(move |p| index + p * count)
    }
}

impl std::fmt::Display for ShardSpec {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

/// How a case ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    /// The analysis ran; its outputs are in the row (a null output is missing).
    Ok,
    /// The case's input is invalid: a value could not be applied, or the edited
    /// files fail validation (the varied CoG leaves the support, a negative radius).
    Invalid,
    /// The analysis failed, or its document lacks an output.
    Failed,
}

impl Status {
    /// `ok`, `invalid` or `failed`.
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Invalid => "invalid",
            Status::Failed => "failed",
        }
    }
}

/// Why an analysis gave no document for a case.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CaseFailure {
    /// [`Status::Invalid`] or [`Status::Failed`].
    pub status: Status,
    /// What went wrong, for the row's `message`.
    pub message: String,
}

impl CaseFailure {
    /// The case's input is invalid (parse or validation of the edited files).
    pub fn invalid(message: impl Into<String>) -> Self {
        CaseFailure {
            status: Status::Invalid,
            message: message.into(),
        }
    }

    /// The analysis failed.
    pub fn failed(message: impl Into<String>) -> Self {
        CaseFailure {
            status: Status::Failed,
            message: message.into(),
        }
    }
}

/// An analysis's document of one case, with its warnings that the results
/// are unreliable (the command's text gives them: an energy audit closing
/// above 1 %); a case with warnings is ok, and they are its message.
#[derive(Debug, Clone, PartialEq)]
pub struct CaseDocument {
    /// The JSON document (or what the study's output paths reach of it).
    pub value: serde_json::Value,
    /// The warnings, none for most cases.
    pub warnings: Vec<String>,
}

impl From<serde_json::Value> for CaseDocument {
    fn from(value: serde_json::Value) -> Self {
        CaseDocument {
            value,
            warnings: Vec::new(),
        }
    }
}

/// What the analysis gets for one case: the base trees with the case applied.
#[derive(Debug, Clone)]
pub struct CaseInputs<'a> {
    /// The case (index and input values).
    pub case: &'a Case,
    /// The tractor file's top-level entries that the study's edits touch,
    /// edited; the others are the base file's ([`CaseInputs::tractor`] joins them).
    pub tractor_entries: toml::Table,
    /// The base tractor file's tree.
    pub base_tractor: &'a toml::Value,
    /// The configuration file's tree, edited, where the study's `tractor`
    /// names one: its loads join the tractor file's.
    pub configuration: Option<toml::Value>,
    /// The scenario file's tree, if the study has one.
    pub scenario: Option<toml::Value>,
    /// The analysis options.
    pub options: toml::Table,
}

impl CaseInputs<'_> {
    /// The case's whole tractor tree: the base file's with the edited entries.
    pub fn tractor(&self) -> toml::Value {
        let mut t = self.base_tractor.clone();
        if let toml::Value::Table(t) = &mut t {
            t.extend(self.tractor_entries.clone());
        }
        t
    }
}

/// One result row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Case index.
    pub case: u64,
    /// Input values, in the order of [`Study::inputs`].
    pub inputs: Vec<InputValue>,
    /// Output values in the order of [`Study::output_names`]; `None` = missing
    /// (null in the document, or the case did not run).
    pub outputs: Vec<Option<f64>>,
    /// How the case ended.
    pub status: Status,
    /// Empty when `status` is ok.
    pub message: String,
}

/// A finished chunk: self-describing, so that a merge can check it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Chunk {
    /// [`Study::hash`] of the study that made it.
    pub study_hash: String,
    /// The shard it belongs to.
    pub shard: ShardSpec,
    /// Its number within the shard.
    pub ordinal: u64,
    /// Its rows, by case index.
    pub rows: Vec<Row>,
}

/// Where finished chunks go (the command line: atomically written files).
/// [`run`] stores them from a thread of its own, while the next chunk is computed.
pub trait ChunkSink: Send {
    /// The ordinals of the chunks of `shard` already stored for the study with
    /// this hash (for resuming; empty for a fresh run). A store that holds
    /// another study's chunks refuses with an error.
    fn stored(&self, study_hash: &str, shard: ShardSpec) -> Result<BTreeSet<u64>, StudyError>;

    /// Store one chunk, whole or not at all.
    fn store(&mut self, chunk: Chunk) -> Result<(), StudyError>;
}

/// A chunk store in memory, for tests and for small studies.
#[derive(Debug, Clone, Default)]
pub struct MemorySink {
    /// The stored chunks, in the order they were stored.
    pub chunks: Vec<Chunk>,
}

impl ChunkSink for MemorySink {
    fn stored(&self, study_hash: &str, shard: ShardSpec) -> Result<BTreeSet<u64>, StudyError> {
        if let Some(c) = self.chunks.iter().find(|c| c.study_hash != study_hash) {
            return Err(StudyError::invalid(
                "study",
                &c.study_hash[..12.min(c.study_hash.len())],
                "the store holds chunks of another study (or another version of the files)",
            ));
        }
        Ok(self
            .chunks
            .iter()
            .filter(|c| c.shard == shard)
            .map(|c| c.ordinal)
            .collect())
    }

    fn store(&mut self, chunk: Chunk) -> Result<(), StudyError> {
        self.chunks.push(chunk);
        Ok(())
    }
}

/// Progress of a run. Called from the worker threads; everything is optional.
pub trait Progress: Sync {
    /// The run starts: its shard's case count and how many of them are already stored.
    fn start(&self, _shard_cases: u64, _already_done: u64) {}
    /// One case finished.
    fn case_done(&self, _status: Status) {}
    /// One chunk was stored.
    fn chunk_stored(&self, _ordinal: u64) {}
}

/// No progress reports.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {}

/// What a run did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunReport {
    /// Cases of this shard.
    pub shard_cases: u64,
    /// Cases computed by this run.
    pub computed: u64,
    /// Cases skipped because their chunk was already stored.
    pub resumed: u64,
    /// Ok cases computed.
    pub ok: u64,
    /// Invalid cases computed.
    pub invalid: u64,
    /// Failed cases computed.
    pub failed: u64,
    /// Chunks stored by this run.
    pub chunks_stored: u64,
}

/// What computes a study's cases: a closure from a case's edited trees to
/// its document (`Fn(CaseInputs) -> Result<D, CaseFailure>`, [`run`]), or an
/// analysis that may make a case from its values itself
/// ([`CaseAnalysis::case_document`], [`run_analysis`]).
pub trait CaseAnalysis: Sync {
    /// The document of a case from its edited trees.
    fn document(&self, inputs: CaseInputs) -> Result<CaseDocument, CaseFailure>;

    /// The document of `case` without its edited trees, where the analysis
    /// can make them cheaper (the parsed base file edited: `Study::edit_file`)
    /// and give what [`CaseAnalysis::document`] of the trees gives; `None`:
    /// the trees are made and [`CaseAnalysis::document`] runs.
    fn case_document(&self, _study: &Study, _case: &Case) -> Option<Result<CaseDocument, CaseFailure>> {
        None
    }
}

/// A closure over the edited trees, as [`run`] takes it.
struct Trees<F>(F);

impl<F, D> CaseAnalysis for Trees<F>
where
    F: Fn(CaseInputs) -> Result<D, CaseFailure> + Sync,
    D: Into<CaseDocument>,
{
    fn document(&self, inputs: CaseInputs) -> Result<CaseDocument, CaseFailure> {
        (self.0)(inputs).map(Into::into)
    }
}

/// Run one case: apply, analyse, extract. Never fails: a problem is the row's status.
pub fn run_case<F, D>(study: &Study, index: u64, analysis: &F) -> Row
where
    F: Fn(CaseInputs) -> Result<D, CaseFailure> + Sync,
    D: Into<CaseDocument>,
{
    case_row(study, index, &Trees(analysis))
}

/// [`run_case`] of a [`CaseAnalysis`].
fn case_row(study: &Study, index: u64, analysis: &dyn CaseAnalysis) -> Row {
    let case = study.case(index);
    let n_out = study.outputs.len();
    let result = catch_unwind(AssertUnwindSafe(|| -> Result<_, Problem> {
        if let Some(d) = analysis.case_document(study, &case) {
            return Ok(d);
        }
        let trees = study.case_entries(&case)?;
        let inputs = CaseInputs {
            case: &case,
            tractor_entries: match trees.tractor {
                toml::Value::Table(t) => t,
                _ => unreachable!("the edits keep the root a table"),
            },
            base_tractor: study.base_tractor(),
            configuration: trees.configuration,
            scenario: trees.scenario,
            options: trees.options,
        };
        Ok(analysis.document(inputs))
    }));
    let (status, message, outputs) = match result {
        Ok(Err(p)) => (Status::Invalid, p.to_string(), vec![None; n_out]),
        Ok(Ok(Ok(doc))) => match study.extract(&doc.value) {
            // A warning (results unreliable) is the ok row's message.
            Ok(out) => (Status::Ok, doc.warnings.join("; "), out),
            Err(p) => (Status::Failed, p.to_string(), vec![None; n_out]),
        },
        Ok(Ok(Err(f))) => (f.status, f.message, vec![None; n_out]),
        Err(panic) => {
            let what = panic
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| panic.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "(no message)".into());
            (
                Status::Failed,
                format!("the analysis panicked: {what}"),
                vec![None; n_out],
            )
        }
    };
    Row {
        case: index,
        // The case's own values: no copy.
        inputs: case.values,
        outputs,
        status,
        message,
    }
}

/// Run a shard of a study: every chunk that the sink does not already hold is
/// computed (its cases in parallel on the current rayon pool, rows in case
/// order) and stored as it finishes. Results depend only on the study and the
/// case indices, never on the thread count, the shard split or what was resumed.
pub fn run<F, D>(
    study: &Study,
    shard: ShardSpec,
    analysis: F,
    sink: &mut dyn ChunkSink,
    progress: &dyn Progress,
) -> Result<RunReport, StudyError>
where
    F: Fn(CaseInputs) -> Result<D, CaseFailure> + Sync,
    D: Into<CaseDocument>,
{
    run_analysis(study, shard, &Trees(analysis), sink, progress)
}

/// [`run`] with a [`CaseAnalysis`].
pub fn run_analysis(
    study: &Study,
    shard: ShardSpec,
    analysis: &dyn CaseAnalysis,
    sink: &mut dyn ChunkSink,
    progress: &dyn Progress,
) -> Result<RunReport, StudyError> {
    let total = study.case_count();
    let done = sink.stored(study.hash(), shard)?;
    let chunks = shard.chunk_count(total);
    let mut report = RunReport {
        shard_cases: shard.case_count(total),
        ..RunReport::default()
    };
    let resumed: u64 = done
        .iter()
        .filter(|&&o| o < chunks)
        .map(|&o| shard.chunk_cases(total, o).count() as u64)
        .sum();
    report.resumed = resumed;
    progress.start(report.shard_cases, resumed);
    let pending: Vec<u64> = (0..chunks).filter(|o| !done.contains(o)).collect();
    // A thread of its own stores each chunk while the next one is computed: a
    // store serialises the chunk and waits for the disk (a chunk file is synced
    // before it is renamed into place), and the cores would idle meanwhile.
    // The hand-over holds no chunk (a rendezvous), so at most two are in
    // memory: the one being stored and the one being computed. When the
    // writer stops (an error, a panic), the chunk being computed would never
    // be stored: its remaining cases are skipped.
    let writer_stopped = AtomicBool::new(false);
    std::thread::scope(|scope| {
        let (hand_over, handed) = std::sync::mpsc::sync_channel::<Chunk>(0);
        let writer = scope.spawn(|| -> Result<u64, StudyError> {
            struct Stopped<'a>(&'a AtomicBool);
            impl Drop for Stopped<'_> {
                fn drop(&mut self) {
                    self.0.store(true, Ordering::Relaxed);
                }
            }
            let _stopped = Stopped(&writer_stopped);
            let mut stored = 0;
            for chunk in handed {
                let ordinal = chunk.ordinal;
                sink.store(chunk)?;
                stored += 1;
                progress.chunk_stored(ordinal);
            }
            Ok(stored)
        });
        for &ordinal in &pending {
            let cases: Vec<u64> = shard.chunk_cases(total, ordinal).collect();
            let rows: Vec<Option<Row>> = cases
                .par_iter()
                .map(|&i| {
                    if writer_stopped.load(Ordering::Relaxed) {
                        return None;
                    }
                    let r = case_row(study, i, analysis);
                    progress.case_done(r.status);
                    Some(r)
                })
                .collect();
            let Some(rows) = rows.into_iter().collect::<Option<Vec<Row>>>() else {
                break;
            };
            for r in &rows {
                match r.status {
                    Status::Ok => report.ok += 1,
                    Status::Invalid => report.invalid += 1,
                    Status::Failed => report.failed += 1,
                }
            }
            report.computed += rows.len() as u64;
            let chunk = Chunk {
                study_hash: study.hash().to_string(),
                shard,
                ordinal,
                rows,
            };
            // Refused only when the writer has stopped, which its result
            // below carries.
            if hand_over.send(chunk).is_err() {
                break;
            }
        }
        drop(hand_over);
        let stored = writer.join().unwrap_or_else(|panic| std::panic::resume_unwind(panic))?;
        report.chunks_stored = stored;
        Ok(report)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shard_spec_parses_and_refuses() {
        assert_eq!(ShardSpec::parse("1/3").unwrap(), ShardSpec { index: 1, count: 3 });
        let e = ShardSpec::parse("3/2").unwrap_err();
        assert_eq!(e.key, "--shard");
        assert_eq!(e.value, "\"3/2\"");
        assert!(e.constraint.contains("less than N"), "{e}");
        for bad in ["1", "a/2", "0/0", "-1/2", "1/x"] {
            assert!(ShardSpec::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn shards_cover_every_case_once() {
        let total = 2500;
        for n in 1..5 {
            let mut all: Vec<u64> = (0..n)
                .flat_map(|i| {
                    let s = ShardSpec { index: i, count: n };
                    (0..s.chunk_count(total)).flat_map(move |o| s.chunk_cases(total, o))
                })
                .collect();
            all.sort();
            assert_eq!(all, (0..total).collect::<Vec<_>>());
        }
        assert_eq!(ShardSpec { index: 4, count: 5 }.case_count(3), 0);
    }
}
