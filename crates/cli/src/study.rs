//! `overturn study STUDY.toml` and `overturn study merge DIR... --out DIR`.
//!
//! The study directory: `study.json` (the study and its base files' texts, so
//! that a merge or a resume needs nothing else), `chunks/` (one binary file
//! per finished chunk, `Chunk::to_bytes`, written whole or not at all), and
//! the outputs `cases.csv`, `cases.parquet`, `summary.json` and the plots
//! (`*.svg`), written once every case of the study is there.

use std::collections::BTreeSet;
use std::fs;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use anyhow::{anyhow, bail, Context};
use overturn_analysis::cases::CaseRunner;
use overturn_report::study::Plotter;
use overturn_study::{
    finish_passes, Chunk, ChunkId, ChunkSink, Pass, Progress, ReadError, ShardSpec, Status, Study, StudyError,
    StudyTexts, Summarizer,
};
use serde::{Deserialize, Serialize};

use crate::output::{print_stdout, remove_stale_temporaries, write_atomic, AtomicFile, Format, OutputError};

mod spill;
use spill::RowSpill;

/// Run a study: one analysis over a grid, samples or a Sobol design of its
/// inputs (schema `overturn.study.v1`, see docs/studies.md). Cases run in
/// parallel and are written as they finish to DIR/chunks; `--resume` computes
/// only what is missing. Writes DIR/cases.csv, DIR/cases.parquet,
/// DIR/summary.json and the plots (DIR/*.svg) and prints the summary.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct Args {
    #[command(subcommand)]
    pub command: Option<StudyCommand>,
    /// Study file (`overturn.study.v1`); the files it names are relative to it.
    #[arg(required = true)]
    pub study: Option<PathBuf>,
    /// Study directory. Default: the study file's name without `.toml`, in the current directory.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Worker threads, 1 to 1024. Default: one per core.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Run only the cases with index mod N = I (round robin); join the shards with `overturn study merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Continue a study in DIR: compute only the chunks it lacks.
    #[arg(long)]
    pub resume: bool,
    /// No progress on standard error.
    #[arg(long)]
    pub quiet: bool,
    /// Output format on standard output (the summary).
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

#[derive(Debug, clap::Subcommand)]
pub enum StudyCommand {
    /// Join shard directories of one study into the outputs of one unsharded run.
    Merge(MergeArgs),
}

#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// Shard directories (each made by `overturn study ... --shard I/N`).
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Directory of the joined outputs.
    #[arg(long, value_name = "DIR", required = true)]
    pub out: PathBuf,
    /// Output format on standard output (the summary).
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

const STORE_SCHEMA: &str = "overturn.study-store.v1";

/// `study.json`: everything a resume or a merge needs.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Manifest {
    schema: String,
    #[serde(flatten)]
    texts: StudyTexts,
}

impl Manifest {
    fn study(&self) -> anyhow::Result<Study> {
        self.texts
            .study()
            .map_err(|e| anyhow!("{}: {e}", self.texts.study_file))
    }
}

/// Read the study file and the files it names (relative to it).
fn read_study(path: &Path) -> anyhow::Result<Manifest> {
    let text = crate::input::read_text(path)?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let texts = StudyTexts::read(path.display().to_string(), text, dir, |p, key| {
        crate::input::read_text(p).with_context(|| {
            if key == overturn_study::CONFIGURATION_TRACTOR_KEY {
                "the tractor file of the study's `tractor` (a configuration file: its `tractor`)".to_string()
            } else {
                format!("the study's `{key}`")
            }
        })
    })
    .map_err(|e| match e {
        ReadError::Read(e) => e,
        ReadError::Study(e) => anyhow!("{}: {e}", path.display()),
    })?;
    Ok(Manifest {
        schema: STORE_SCHEMA.into(),
        texts,
    })
}

fn read_manifest(dir: &Path) -> anyhow::Result<Option<Manifest>> {
    let p = dir.join("study.json");
    if !p.exists() {
        return Ok(None);
    }
    let text = crate::input::read_text(&p)?;
    let m: Manifest = serde_json::from_str(&text)
        .map_err(|e| anyhow!("{}: not a study directory's study.json ({e})", p.display()))?;
    if m.schema != STORE_SCHEMA {
        bail!("{}: schema = {:?}: must be {STORE_SCHEMA:?}", p.display(), m.schema);
    }
    Ok(Some(m))
}

/// The case runner of `study` (its options checked), and the base files run
/// once: the options and every output path are checked before any case runs.
fn runner(study: &Study, m: &Manifest) -> anyhow::Result<CaseRunner> {
    let runner = CaseRunner::new(study, m.texts.scenario_name.as_deref().unwrap_or_default())
        .map_err(|e| anyhow!("{}: options: {e}", m.texts.study_file))?;
    runner
        .check_base(study)
        .map_err(|e| anyhow!("{}: {e}", m.texts.study_file))?;
    Ok(runner)
}

fn chunk_file_name(shard: ShardSpec, ordinal: u64) -> String {
    format!("shard-{}-of-{}-chunk-{ordinal:08}.bin", shard.index, shard.count)
}

/// The shard and ordinal a chunk file's name gives: `.bin` (`Chunk::to_bytes`),
/// or `.json` as earlier versions wrote them, which are still read.
fn parse_chunk_file_name(name: &str) -> Option<(ShardSpec, u64)> {
    let stem = name.strip_prefix("shard-")?;
    let rest = stem.strip_suffix(".bin").or_else(|| stem.strip_suffix(".json"))?;
    let (i, rest) = rest.split_once("-of-")?;
    let (n, o) = rest.split_once("-chunk-")?;
    let shard = ShardSpec::parse(&format!("{i}/{n}")).ok()?;
    Some((shard, o.parse().ok()?))
}

/// What to do with a damaged chunk file: delete it and resume its shard.
fn recompute(path: &Path) -> String {
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let run = match parse_chunk_file_name(&name) {
        Some((shard, _)) if shard.count > 1 => format!("a run with `--shard {shard} --resume`"),
        _ => "a run with `--resume`".into(),
    };
    format!("delete it, and {run} computes its cases again")
}

/// The shards whose chunks a study directory's `chunks/` holds.
fn shards_in(chunks_dir: &Path) -> anyhow::Result<BTreeSet<ShardSpec>> {
    Ok(FileStore {
        dir: chunks_dir.to_path_buf(),
    }
    .list()?
    .into_iter()
    .map(|(s, _, _)| s)
    .collect())
}

/// A study directory's chunks are of one split (`--shard I/N` of one N, or
/// the unsharded run): those of two splits repeat cases, or leave a merge
/// unable to tell which to take.
fn check_one_split(dir: &Path, shards: &BTreeSet<ShardSpec>) -> anyhow::Result<()> {
    let splits: BTreeSet<u64> = shards.iter().map(|s| s.count).collect();
    if splits.len() > 1 {
        bail!(
            "{}: holds chunks {}: a study directory must hold the chunks of one split; delete the chunk files of \
             all splits but one (chunks/shard-I-of-N-chunk-*, N the split) and complete that split with `--resume`",
            dir.display(),
            overturn_study::describe_shards(shards)
        );
    }
    Ok(())
}

/// Chunks as files in DIR/chunks, each written atomically (temporary file,
/// then rename), so that a killed run leaves only whole chunks.
struct FileStore {
    dir: PathBuf,
}

impl FileStore {
    fn list(&self) -> anyhow::Result<Vec<(ShardSpec, u64, PathBuf)>> {
        let mut out = Vec::new();
        let entries = match fs::read_dir(&self.dir) {
            Ok(e) => e,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(out),
            Err(e) => return Err(e).with_context(|| format!("reading {}", self.dir.display())),
        };
        for e in entries {
            let e = e?;
            let name = e.file_name().to_string_lossy().into_owned();
            if let Some((s, o)) = parse_chunk_file_name(&name) {
                out.push((s, o, e.path()));
            }
        }
        out.sort_by_key(|(s, o, _)| (s.count, s.index, *o));
        Ok(out)
    }

    fn read(path: &Path) -> anyhow::Result<Chunk> {
        let bytes = fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        let chunk = if path.extension().is_some_and(|e| e == "json") {
            serde_json::from_slice(&bytes).map_err(|e| e.to_string())
        } else {
            Chunk::from_bytes(&bytes)
        };
        chunk.map_err(|e| anyhow!("{}: a damaged chunk file ({e}): {}", path.display(), recompute(path)))
    }

    /// The chunk files of the given shard (all shards with `None`).
    fn chunk_files(&self, shard: Option<ShardSpec>) -> anyhow::Result<Vec<(ChunkId, PathBuf)>> {
        Ok(self
            .list()?
            .into_iter()
            .filter(|(s, _, _)| shard.is_none_or(|x| x == *s))
            .map(|(shard, ordinal, p)| (ChunkId { shard, ordinal }, p))
            .collect())
    }
}

impl ChunkSink for FileStore {
    fn stored(&self, _study_hash: &str, shard: ShardSpec) -> Result<BTreeSet<u64>, StudyError> {
        // study.json was checked against the study before the run.
        Ok(self
            .list()
            .map_err(|e| StudyError::Sink(format!("{e:#}")))?
            .into_iter()
            .filter(|(s, _, _)| *s == shard)
            .map(|(_, o, _)| o)
            .collect())
    }

    fn store(&mut self, chunk: Chunk) -> Result<(), StudyError> {
        let bytes = chunk.to_bytes();
        let path = self.dir.join(chunk_file_name(chunk.shard, chunk.ordinal));
        write_atomic(&path, &bytes).map_err(|e| StudyError::Sink(format!("{e:#}")))
    }
}

/// Progress on standard error: a bar on a terminal, a line every few seconds otherwise.
struct StderrProgress {
    bar: Option<indicatif::ProgressBar>,
    total: AtomicU64,
    done: AtomicU64,
    failed: AtomicU64,
    start: Instant,
    last_line: Mutex<Instant>,
}

impl StderrProgress {
    fn new() -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let b = indicatif::ProgressBar::new(0);
            b.set_style(
                indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} cases  {per_sec}  ETA {eta}  {msg}")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            b
        });
        StderrProgress {
            bar,
            total: AtomicU64::new(0),
            done: AtomicU64::new(0),
            failed: AtomicU64::new(0),
            start: Instant::now(),
            last_line: Mutex::new(Instant::now()),
        }
    }

    fn line(&self) -> String {
        let (done, total) = (self.done.load(Ordering::Relaxed), self.total.load(Ordering::Relaxed));
        let secs = self.start.elapsed().as_secs_f64();
        let rate = done as f64 / secs.max(1e-9);
        let eta = if rate > 0.0 {
            format!("{:.0} s", total.saturating_sub(done) as f64 / rate)
        } else {
            "—".into()
        };
        format!(
            "{done}/{total} cases, {rate:.0} cases/s, ETA {eta}, {} failed or invalid",
            self.failed.load(Ordering::Relaxed)
        )
    }

    fn finish(&self) {
        match &self.bar {
            Some(b) => b.finish_and_clear(),
            None => eprintln!("{}", self.line()),
        }
    }
}

impl Progress for StderrProgress {
    fn start(&self, shard_cases: u64, already_done: u64) {
        self.total.store(shard_cases, Ordering::Relaxed);
        self.done.store(already_done, Ordering::Relaxed);
        if let Some(b) = &self.bar {
            b.set_length(shard_cases);
            b.set_position(already_done);
        }
    }

    fn case_done(&self, status: Status) {
        self.done.fetch_add(1, Ordering::Relaxed);
        if status != Status::Ok {
            let f = self.failed.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(b) = &self.bar {
                b.set_message(format!("{f} failed or invalid"));
            }
        }
        match &self.bar {
            Some(b) => b.inc(1),
            None => {
                if let Ok(mut last) = self.last_line.try_lock() {
                    if last.elapsed() >= Duration::from_secs(5) {
                        *last = Instant::now();
                        eprintln!("{}", self.line());
                    }
                }
            }
        }
    }
}

/// Bytes of `cases.csv` gathered before they are written.
const CSV_BUFFER: usize = 1 << 20;

/// The output files of a whole study, streamed from its chunk files in case
/// order: the memory held is one Parquet row group, the chunks that overlap
/// the current case and what the summary's and the plots' passes keep
/// (docs/studies.md), whatever the number of cases; the passes after the
/// first read the rows from a spill file. Every file is written whole or not at all.
fn write_outputs(
    dir: &Path,
    m: &Manifest,
    study: &Study,
    chunks: &[(ChunkId, PathBuf)],
) -> anyhow::Result<serde_json::Value> {
    let ids: Vec<ChunkId> = chunks.iter().map(|c| c.0).collect();
    // Missing or repeated cases are found before anything is read or written.
    overturn_study::check_coverage(study, &ids).map_err(|e| anyhow!("{e}"))?;
    let paths: std::collections::HashMap<ChunkId, &Path> = chunks.iter().map(|(i, p)| (*i, p.as_path())).collect();
    let out = |e: anyhow::Error| e.context(OutputError);
    write_manifest(dir, m).map_err(out)?;
    let mut csv = AtomicFile::create(&dir.join("cases.csv")).map_err(out)?;
    let mut parquet = AtomicFile::create(&dir.join("cases.parquet")).map_err(out)?;
    let mut table = overturn_study::table::ParquetTable::new(study).map_err(|e| out(anyhow!("{e}")))?;
    let mut spill = RowSpill::create(dir, study).map_err(out)?;
    let mut summarizer = Summarizer::new(study);
    let mut plotter = Plotter::new(study);
    let mut line = overturn_study::table::csv_header(study);
    // The first error of a read or a write, with its own exit code; the library sees a stop.
    let mut failure: Option<anyhow::Error> = None;
    let stop = |failure: &mut Option<anyhow::Error>, e: anyhow::Error| {
        *failure = Some(e);
        StudyError::Sink(String::new())
    };
    let sink = |e: anyhow::Error| StudyError::Sink(format!("{e:#}"));
    // The chunk last read: the library's check of a chunk's rows fails right after it is read.
    let mut last: Option<&Path> = None;
    let streamed = overturn_study::rows_in_case_order(
        study,
        &ids,
        |id| {
            last = Some(paths[&id]);
            FileStore::read(paths[&id]).map_err(|e| stop(&mut failure, e))
        },
        |row| {
            summarizer.row(&row);
            plotter.row(&row);
            spill.push(&row).map_err(sink)?;
            overturn_study::table::csv_row(&row, &mut line);
            if line.len() >= CSV_BUFFER {
                csv.write(line.as_bytes()).map_err(sink)?;
                line.clear();
            }
            table.push(row)?;
            parquet.write(&table.take_bytes()).map_err(sink)
        },
    );
    if let Some(e) = failure {
        return Err(e);
    }
    let sink_error = |e: StudyError| match e {
        StudyError::Sink(s) => out(anyhow!(s)),
        e => anyhow!("{e}"),
    };
    if let (Err(e), Some(path)) = (&streamed, last) {
        if let Some(p) = e.problems().first().filter(|p| p.key.starts_with("chunk ")) {
            let why = p.constraint.trim_end_matches(": run its shard again");
            bail!("{}: {}: {why}; {}", path.display(), p.value, recompute(path));
        }
    }
    streamed.map_err(sink_error)?;
    summarizer.end_pass();
    plotter.end_pass();
    finish_passes(&mut spill, &mut [&mut summarizer, &mut plotter]).map_err(sink_error)?;
    drop(spill);
    let summary = summarizer.finish().map_err(|e| anyhow!("{e}"))?;
    let mut json = serde_json::to_string_pretty(&summary).context("summary")?;
    json.push('\n');
    let write = || -> anyhow::Result<()> {
        csv.write(line.as_bytes())?;
        csv.commit()?;
        parquet.write(&table.finish().map_err(|e| anyhow!("{e}"))?)?;
        parquet.commit()?;
        write_atomic(&dir.join("summary.json"), json.as_bytes())?;
        for a in plotter.artifacts(&summary) {
            write_atomic(&dir.join(&a.path), a.contents.as_bytes())?;
        }
        Ok(())
    };
    write().map_err(out)?;
    Ok(summary)
}

fn write_manifest(dir: &Path, m: &Manifest) -> anyhow::Result<()> {
    let mut text = serde_json::to_string_pretty(m)?;
    text.push('\n');
    write_atomic(&dir.join("study.json"), text.as_bytes())
}

fn print_summary(summary: &serde_json::Value, format: Format, tail: &str) -> anyhow::Result<()> {
    let text = match format {
        Format::Text => overturn_report::study::text(summary) + tail,
        Format::Json => {
            let mut j = serde_json::to_string_pretty(summary).unwrap_or_default();
            j.push('\n');
            j
        }
    };
    print_stdout(&text)
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    if let Some(StudyCommand::Merge(m)) = &a.command {
        return merge(m);
    }
    let Some(path) = &a.study else {
        bail!("give a study file, or `overturn study merge DIR... --out DIR`");
    };
    // Everything is checked before any case runs.
    let m = read_study(path)?;
    let study = m.study()?;
    let shard = match &a.shard {
        Some(s) => ShardSpec::parse(s).map_err(|p| anyhow!("{p}"))?,
        None => ShardSpec::ALL,
    };
    if let Some(n) = a.threads {
        overturn_study::check_threads("--threads", n).map_err(|p| anyhow!("{p}"))?;
    }
    let runner = runner(&study, &m)?;
    let dir = a.out.clone().unwrap_or_else(|| {
        PathBuf::from(
            path.file_stem()
                .map(|s| s.to_os_string())
                .unwrap_or_else(|| "study".into()),
        )
    });
    if let Some(old) = read_manifest(&dir)? {
        if old.texts.study_hash != m.texts.study_hash {
            bail!(
                "--out {}: holds the study {} (hash {}), not this one ({}): use another directory",
                dir.display(),
                old.texts.study_file,
                &old.texts.study_hash[..12],
                &m.texts.study_hash[..12]
            );
        }
    }
    let chunks_dir = dir.join("chunks");
    // An --out that cannot be read holds no chunks; creating it says why (exit 1).
    let stored = shards_in(&chunks_dir).unwrap_or_default();
    check_one_split(&dir, &stored)?;
    if let Some(other) = stored.iter().find(|s| s.count != shard.count) {
        let resume = if other.count == 1 {
            "resume that run without `--shard`".to_string()
        } else {
            format!("resume its shards with `--shard I/{} --resume`", other.count)
        };
        bail!(
            "--out {}: holds chunks {}, not {}: a study directory holds the chunks of one split; {resume}, or give \
             this run another --out",
            dir.display(),
            overturn_study::describe_shards(&stored),
            overturn_study::describe_shards(&BTreeSet::from([shard]))
        );
    }
    let prepare = || -> anyhow::Result<()> {
        fs::create_dir_all(&chunks_dir).with_context(|| format!("creating {}", chunks_dir.display()))?;
        write_manifest(&dir, &m)
    };
    prepare().context(OutputError)?;
    // Chunks half-written by a killed run are temporaries, never chunks: clear them.
    remove_stale_temporaries(&dir);
    remove_stale_temporaries(&chunks_dir);
    let mut store = FileStore { dir: chunks_dir };
    if !a.resume {
        // A fresh run recomputes this shard's chunks (the old ones are replaced as it goes).
        for (s, _, p) in store.list()? {
            if s == shard {
                fs::remove_file(&p)
                    .with_context(|| format!("removing {}", p.display()))
                    .context(OutputError)?;
            }
        }
    }
    let progress = StderrProgress::new();
    let quiet = overturn_study::NoProgress;
    let progress_ref: &dyn Progress = if a.quiet { &quiet } else { &progress };
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = a.threads {
        pool = pool.num_threads(n);
    }
    let pool = pool.build().context("starting the worker threads")?;
    let report = pool
        .install(|| overturn_study::run_analysis(&study, shard, &runner, &mut store, progress_ref))
        .map_err(|e| match e {
            StudyError::Sink(s) => anyhow!(s).context(OutputError),
            e => anyhow!("{e}"),
        })?;
    if !a.quiet {
        progress.finish();
    }
    let done = format!(
        "computed {} cases ({} ok, {} invalid, {} failed), {} already stored",
        report.computed, report.ok, report.invalid, report.failed, report.resumed
    );
    if shard.count > 1 {
        let line = if a.format == Format::Text {
            format!(
                "shard {shard} of study {:?}: {done}; written to {}\njoin the shards with `overturn study merge DIR... --out DIR`\n",
                study.file().name,
                dir.display()
            )
        } else {
            let doc = serde_json::json!({ "shard": shard.to_string(), "computed": report.computed, "resumed": report.resumed, "dir": dir.display().to_string() });
            format!("{doc}\n")
        };
        return print_stdout(&line);
    }
    let chunks = store.chunk_files(Some(ShardSpec::ALL))?;
    let summary = write_outputs(&dir, &m, &study, &chunks)?;
    print_summary(
        &summary,
        a.format,
        &format!(
            "\n{done}\nwrote study.json, cases.csv, cases.parquet, summary.json and the plots (*.svg) to {}\n",
            dir.display()
        ),
    )
}

fn merge(a: &MergeArgs) -> anyhow::Result<()> {
    let mut manifest: Option<Manifest> = None;
    let mut chunks = Vec::new();
    let mut given: Vec<(PathBuf, &PathBuf)> = Vec::new();
    for d in &a.dirs {
        // The same directory under two spellings is the same shard twice.
        let real = fs::canonicalize(d).unwrap_or_else(|_| d.clone());
        if let Some((_, first)) = given.iter().find(|(r, _)| *r == real) {
            let also = if first.as_os_str() == d.as_os_str() {
                String::new()
            } else {
                format!(" (also as {})", first.display())
            };
            bail!(
                "{}: given twice{also}: give each study directory to the merge once",
                d.display()
            );
        }
        given.push((real, d));
        let m = read_manifest(d)?.ok_or_else(|| anyhow!("{}: no study.json: not a study directory", d.display()))?;
        if let Some(first) = &manifest {
            if first.texts.study_hash != m.texts.study_hash {
                bail!(
                    "{}: holds the study {} (hash {}), not the one of {} ({}): a merge joins shards of one study",
                    d.display(),
                    m.texts.study_file,
                    &m.texts.study_hash[..12],
                    a.dirs[0].display(),
                    &first.texts.study_hash[..12]
                );
            }
        } else {
            manifest = Some(m);
        }
        check_one_split(d, &shards_in(&d.join("chunks"))?)?;
        chunks.extend(FileStore { dir: d.join("chunks") }.chunk_files(None)?);
    }
    let m = manifest.ok_or_else(|| anyhow!("give at least one study directory"))?;
    let study = m.study()?;
    overturn_study::check_coverage(&study, &chunks.iter().map(|c| c.0).collect::<Vec<_>>())
        .map_err(|e| anyhow!("{e}"))?;
    fs::create_dir_all(&a.out)
        .with_context(|| format!("creating {}", a.out.display()))
        .context(OutputError)?;
    let summary = write_outputs(&a.out, &m, &study, &chunks)?;
    print_summary(
        &summary,
        a.format,
        &format!(
            "\nmerged {} cases from {} directories; wrote study.json, cases.csv, cases.parquet, summary.json and the plots (*.svg) to {}\n",
            study.case_count(),
            a.dirs.len(),
            a.out.display()
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunk_names_round_trip() {
        let s = ShardSpec { index: 3, count: 7 };
        assert_eq!(parse_chunk_file_name(&chunk_file_name(s, 42)), Some((s, 42)));
        assert_eq!(parse_chunk_file_name(".shard-0-of-1-chunk-00000001.bin.123.tmp"), None);
        // Not a shard: such a name is no chunk of any run.
        assert_eq!(parse_chunk_file_name("shard-0-of-0-chunk-00000001.bin"), None);
        assert_eq!(parse_chunk_file_name("shard-3-of-2-chunk-00000001.bin"), None);
        assert_eq!(
            parse_chunk_file_name("shard-3-of-7-chunk-00000042.json"),
            Some((s, 42)),
            "an earlier version's name"
        );
    }

    /// A study directory of an earlier version, whose chunks are JSON, is
    /// still read: its chunks and the new binary ones give the same rows.
    #[test]
    fn json_chunks_of_earlier_versions_are_read() {
        let dir = overturn_testkit::TempDir::new("chunks");
        let chunk = |ordinal| Chunk {
            study_hash: "0f".repeat(32),
            shard: ShardSpec::ALL,
            ordinal,
            rows: vec![overturn_study::Row {
                case: ordinal * 1024,
                inputs: vec![overturn_study::InputValue::Number(0.1 + ordinal as f64)],
                outputs: vec![Some(1.0 / 3.0), None],
                status: overturn_study::Status::Ok,
                message: String::new(),
            }],
        };
        let legacy = dir.join("shard-0-of-1-chunk-00000000.json");
        fs::write(&legacy, serde_json::to_vec(&chunk(0)).unwrap()).unwrap();
        let mut store = FileStore { dir: dir.to_path_buf() };
        store.store(chunk(1)).unwrap();
        let files = store.chunk_files(None).unwrap();
        let read: Vec<Chunk> = files.iter().map(|(_, p)| FileStore::read(p).unwrap()).collect();
        assert_eq!(read, vec![chunk(0), chunk(1)]);
        assert_eq!(files[1].1.extension().unwrap(), "bin");
    }
}
