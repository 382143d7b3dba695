//! `overturn report TRACTOR --out DIR`.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use overturn_analysis::{report, AnalysisError, ScenarioText};
use overturn_report::dossier;

use crate::output::{write_artifacts, OutputError};

/// What the report writes besides `report.json` and the analyses' files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ReportFormat {
    /// Also the page `report.html`; prints the headline numbers.
    Html,
    /// `report.json` and the files only; prints the JSON document.
    Json,
}

/// Every analysis that applies to one tractor, in parallel, in one document:
/// the check; static stability rigid and with tyre compliance; the steady
/// turn (critical speed at the minimum turning radius); backward rollover;
/// the tilt-table test to both sides; the minimum-turning-radius drive test;
/// the handling presets (or the handling scenario files given); a fall off a
/// 3 m bank, a roll down a 1:1.5 slope and the impact scenario files given.
/// Writes DIR/report.html (self-contained: readable on a phone, printable on
/// A4), DIR/report.json (`overturn.report.v1`: the headline numbers, read
/// against the OECD figures as context, and each analysis's document) and
/// each analysis's CSV and SVG files in a folder of its own. An analysis the
/// tractor cannot take is listed as skipped, with the reason.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Tractor file (`overturn.tractor.v1`) or configuration file (`overturn.configuration.v1`).
    pub tractor: PathBuf,
    #[command(flatten)]
    pub positions: crate::input::PositionArgs,
    /// Folder whose scenario files are run: every `*.toml` whose schema is
    /// `overturn.handling-scenario.v1` or `overturn.impact-scenario.v1`.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["handling", "impact"])]
    pub scenario_dir: Option<PathBuf>,
    /// Handling scenario files, run instead of the handling presets.
    #[arg(long, value_name = "FILE", num_args = 1..)]
    pub handling: Vec<PathBuf>,
    /// Impact scenario files, run beside the 3 m bank and the 1:1.5 slope.
    #[arg(long, value_name = "FILE", num_args = 1..)]
    pub impact: Vec<PathBuf>,
    /// Leave out the simulations of a second or more (tilt table, drive test,
    /// handling) and the compliant statics; the report lists them as skipped.
    #[arg(long)]
    pub quick: bool,
    /// Output folder (created if missing; files written whole or not at all).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// `html`: also write report.html and print the headline numbers;
    /// `json`: report.json and the files, and print the JSON document.
    #[arg(long, value_enum, default_value_t = ReportFormat::Html)]
    pub format: ReportFormat,
}

const HANDLING_SCHEMA: &str = "overturn.handling-scenario.v1";
const IMPACT_SCHEMA: &str = "overturn.impact-scenario.v1";

/// A scenario file read from disk.
struct File {
    name: String,
    text: String,
}

fn read(path: &Path) -> anyhow::Result<File> {
    Ok(File {
        name: path.display().to_string(),
        text: crate::input::read_text(path)?,
    })
}

/// The `schema` key of a TOML text, if it parses and has one.
fn schema_of(text: &str) -> Option<String> {
    let v: toml::Table = toml::from_str(text).ok()?;
    v.get("schema")?.as_str().map(str::to_string)
}

/// The scenario files of `--scenario-dir`, sorted by name: (handling, impact).
fn scenario_dir(dir: &Path) -> anyhow::Result<(Vec<File>, Vec<File>)> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(dir)
        .with_context(|| format!("--scenario-dir {}: cannot read the folder", dir.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    let (mut h, mut i) = (Vec::new(), Vec::new());
    for p in paths {
        let f = read(&p)?;
        match schema_of(&f.text).as_deref() {
            Some(HANDLING_SCHEMA) => h.push(f),
            Some(IMPACT_SCHEMA) => i.push(f),
            _ => {}
        }
    }
    if h.is_empty() && i.is_empty() {
        bail!(
            "--scenario-dir {}: no scenario file in the folder (schema {HANDLING_SCHEMA} or {IMPACT_SCHEMA})",
            dir.display()
        );
    }
    Ok((h, i))
}

fn texts(files: &[File]) -> Vec<ScenarioText<'_>> {
    files
        .iter()
        .map(|f| ScenarioText {
            text: &f.text,
            name: &f.name,
        })
        .collect()
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let t = crate::input::tractor(&a.tractor, &a.positions)?;
    let (handling, impact) = match &a.scenario_dir {
        Some(dir) => scenario_dir(dir)?,
        None => (
            a.handling.iter().map(|p| read(p)).collect::<anyhow::Result<Vec<_>>>()?,
            a.impact.iter().map(|p| read(p)).collect::<anyhow::Result<Vec<_>>>()?,
        ),
    };
    let (h, i) = (texts(&handling), texts(&impact));
    // Every scenario file is checked before anything runs.
    report::check_scenarios(&t, &h, &i).map_err(anyhow::Error::from)?;
    let tractor_file = a.tractor.display().to_string();
    let d = report::run(
        &t,
        &tractor_file,
        &a.positions.position,
        &report::Options { quick: a.quick },
        &h,
        &i,
    )
    .map_err(|e: AnalysisError| anyhow::Error::from(e))?;
    let html = a.format == ReportFormat::Html;
    let files = dossier::artifacts(&d, html);
    write_artifacts(&a.out, &files).context(OutputError)?;
    let doc = dossier::document(&d);
    for e in doc.analyses.iter().filter(|e| e.status == "failed") {
        eprintln!("warning: {} failed: {}", e.id, e.reason.as_deref().unwrap_or(""));
    }
    let out = match a.format {
        ReportFormat::Html => format!(
            "{}wrote {} file(s) to {}\n",
            dossier::text(&doc),
            files.len(),
            a.out.display()
        ),
        ReportFormat::Json => overturn_report::document(dossier::SCHEMA, &doc),
    };
    crate::output::print_stdout(&out)
}
