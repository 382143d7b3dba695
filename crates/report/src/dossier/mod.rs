//! `overturn report`: every analysis of one tractor in one document, as a
//! test station or a designer hands it on. [`Dossier`] holds the analyses'
//! own documents (each the one its command prints) and their files;
//! [`document`] adds the headline numbers and the standards context
//! (`overturn.report.v1`), [`html`] renders the self-contained page and
//! [`artifacts`] gives every file of the report directory.

use overturn_model::Tractor;
use serde::Serialize;

use crate::backward::BackwardDoc;
use crate::check::CheckDoc;
use crate::drive::DriveDoc;
use crate::handling::HandlingDoc;
use crate::impact::ImpactDoc;
use crate::statics::StaticDoc;
use crate::tilt::TiltDoc;
use crate::turn::TurnDoc;
use crate::Artifact;

mod drawing;
mod headline;
mod html;
mod sections;

pub use headline::{HeadlineDoc, StandardDoc};
pub use html::html;

/// Schema tag of the document.
pub const SCHEMA: &str = "overturn.report.v1";

/// The lateral stability angle of OECD Codes 6 and 7 on the tilt table, degrees, as context.
pub const OECD_TILT_TABLE_DEG: f64 = 38.0;

/// The slope of the non-continuous-rolling test, 1 vertical in 1.5 horizontal, degrees.
pub fn non_continuous_rolling_slope_deg() -> f64 {
    (1.0f64 / 1.5).atan().to_degrees()
}

/// The entry id of the 3 m bank fall.
pub const BANK_ID: &str = "impact_bank_3m";

/// The entry id of the roll down the 1:1.5 slope.
pub const SLOPE_ID: &str = "impact_slope_1in1.5";

/// One analysis's document, typed.
#[derive(Debug, Clone)]
pub enum AnalysisDoc {
    /// `overturn static` (rigid or with `--compliance`).
    Static(Box<StaticDoc>),
    /// `overturn turn`.
    Turn(Box<TurnDoc>),
    /// `overturn backward`.
    Backward(Box<BackwardDoc>),
    /// `overturn tilt`.
    Tilt(Box<TiltDoc>),
    /// `overturn drive`.
    Drive(Box<DriveDoc>),
    /// `overturn handling`.
    Handling(Box<HandlingDoc>),
    /// `overturn impact`.
    Impact(Box<ImpactDoc>),
}

impl AnalysisDoc {
    /// The document's schema tag.
    pub fn schema(&self) -> &'static str {
        match self {
            AnalysisDoc::Static(_) => crate::statics::SCHEMA,
            AnalysisDoc::Turn(_) => crate::turn::SCHEMA,
            AnalysisDoc::Backward(_) => crate::backward::SCHEMA,
            AnalysisDoc::Tilt(_) => crate::tilt::SCHEMA,
            AnalysisDoc::Drive(_) => crate::drive::SCHEMA,
            AnalysisDoc::Handling(_) => crate::handling::SCHEMA,
            AnalysisDoc::Impact(_) => crate::impact::SCHEMA,
        }
    }

    /// The JSON document, as the command prints it.
    pub fn to_value(&self) -> serde_json::Value {
        let s = self.schema();
        match self {
            AnalysisDoc::Static(d) => crate::document_value(s, d),
            AnalysisDoc::Turn(d) => crate::document_value(s, d),
            AnalysisDoc::Backward(d) => crate::document_value(s, d),
            AnalysisDoc::Tilt(d) => crate::document_value(s, d),
            AnalysisDoc::Drive(d) => crate::document_value(s, d),
            AnalysisDoc::Handling(d) => crate::document_value(s, d),
            AnalysisDoc::Impact(d) => crate::document_value(s, d),
        }
    }

    /// The warnings the command's text gives (an energy audit above 1 %, a
    /// run that stopped unsettled, a point past its characteristic, …).
    pub fn warnings(&self) -> Vec<String> {
        match self {
            AnalysisDoc::Static(d) => crate::statics::warnings(d),
            AnalysisDoc::Turn(_) | AnalysisDoc::Backward(_) => Vec::new(),
            AnalysisDoc::Tilt(d) => crate::tilt::warnings(d),
            AnalysisDoc::Drive(d) => crate::drive::warnings(d),
            AnalysisDoc::Handling(d) => crate::handling::warnings(d),
            AnalysisDoc::Impact(d) => crate::impact::warnings(d),
        }
    }

    /// The command's text output.
    pub fn text(&self) -> String {
        match self {
            AnalysisDoc::Static(d) => crate::statics::text(d),
            AnalysisDoc::Turn(d) => crate::turn::text(d),
            AnalysisDoc::Backward(d) => crate::backward::text(d),
            AnalysisDoc::Tilt(d) => crate::tilt::text(d),
            AnalysisDoc::Drive(d) => crate::drive::text(d),
            AnalysisDoc::Handling(d) => crate::handling::text(d),
            AnalysisDoc::Impact(d) => crate::impact::text(d),
        }
    }
}

/// How the reason of an analysis that `--quick` left out begins.
pub const SKIPPED_BY_QUICK: &str = "left out by --quick";

/// `subject` and an entry's [`Entry::not_run`] in one sentence: "the drive
/// test was skipped: …", "the drive test failed: …".
pub fn not_run_sentence(subject: &str, why: &str) -> String {
    if why.starts_with("failed") {
        format!("{subject} {why}")
    } else {
        format!("{subject} was {why}")
    }
}

/// What became of one analysis.
#[derive(Debug, Clone)]
pub enum Outcome {
    /// It ran: its document and its files (paths under the analysis's own folder,
    /// as the command writes them: `static/contact_forces.csv`).
    Done {
        /// The document.
        doc: AnalysisDoc,
        /// CSV and SVG files.
        artifacts: Vec<Artifact>,
    },
    /// Not run: the tractor cannot take it (a tracked tractor has no handling
    /// model, a key the analysis needs is missing) or `--quick` left it out.
    Skipped(String),
    /// It ran and failed (a numerical failure).
    Failed(String),
}

/// One analysis of the report.
#[derive(Debug, Clone)]
pub struct Entry {
    /// Identifier and folder name, e.g. `static_compliance`, `handling_j-turn`.
    pub id: String,
    /// The analysis (the subcommand's name).
    pub analysis: &'static str,
    /// Heading in the page.
    pub title: String,
    /// The equivalent command line after `overturn`, e.g. `static TRACTOR --compliance`.
    pub command: String,
    /// The result.
    pub outcome: Outcome,
}

impl Entry {
    /// The document, when the analysis ran.
    pub fn doc(&self) -> Option<&AnalysisDoc> {
        match &self.outcome {
            Outcome::Done { doc, .. } => Some(doc),
            _ => None,
        }
    }

    /// Whether `--quick` left it out.
    pub fn skipped_by_quick(&self) -> bool {
        matches!(&self.outcome, Outcome::Skipped(r) if r.starts_with(SKIPPED_BY_QUICK))
    }

    /// Why it has no result, as a summary row says it: skipped by `--quick`
    /// (with how to get it), skipped for its own reason (a key the tractor
    /// file lacks), or failed. `None` when it ran.
    pub fn not_run(&self) -> Option<String> {
        match &self.outcome {
            Outcome::Skipped(_) if self.skipped_by_quick() => Some(format!(
                "skipped by --quick: run the report without --quick, or `overturn {}`",
                self.command
            )),
            Outcome::Skipped(why) => Some(format!("skipped: {why}")),
            Outcome::Failed(why) => Some(format!("failed: {why}")),
            Outcome::Done { .. } => None,
        }
    }

    /// The files, re-rooted under the entry's folder (`handling_j-turn/path.svg`).
    pub fn files(&self) -> Vec<Artifact> {
        match &self.outcome {
            Outcome::Done { artifacts, .. } => artifacts
                .iter()
                .map(|a| {
                    let rest = a.path.split_once('/').map_or(a.path.as_str(), |(_, r)| r);
                    Artifact::new(format!("{}/{rest}", self.id), a.contents.clone())
                })
                .collect(),
            _ => Vec::new(),
        }
    }
}

/// Where the radius of the critical speed in a turn comes from.
#[derive(Debug, Clone, PartialEq)]
pub struct TurnRadius {
    /// Radius of the CoG's circle, m.
    pub radius_m: f64,
    /// Its source, in words.
    pub source: String,
}

/// Every analysis of one tractor.
#[derive(Debug, Clone)]
pub struct Dossier<'a> {
    /// The tractor.
    pub tractor: &'a Tractor,
    /// Its file's name as given.
    pub tractor_file: String,
    /// Its `overturn check` document.
    pub check: CheckDoc,
    /// The analyses, in the page's order.
    pub entries: Vec<Entry>,
    /// Whether `--quick` left the long simulations out.
    pub quick: bool,
    /// The radius the turn's critical speed is given at (the minimum turning radius).
    pub turn_radius: Option<TurnRadius>,
}

impl Dossier<'_> {
    /// The first entry of an analysis id.
    pub fn entry(&self, id: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.id == id)
    }
}

/// One analysis in the JSON document.
#[derive(Debug, Clone, Serialize)]
pub struct EntryDoc {
    /// Identifier and folder name.
    pub id: String,
    /// The subcommand.
    pub analysis: &'static str,
    /// Title.
    pub title: String,
    /// The equivalent command line after `overturn`.
    pub command: String,
    /// `done`, `skipped` or `failed`.
    pub status: &'static str,
    /// Why it was skipped or how it failed.
    pub reason: Option<String>,
    /// The warnings of the analysis's text output (empty when it did not run).
    pub warnings: Vec<String>,
    /// The files written under the entry's folder.
    pub files: Vec<String>,
    /// The analysis's document (`schema` first), the command's `--format json`.
    pub document: Option<serde_json::Value>,
}

/// One row of the measured-against-computed table.
#[derive(Debug, Clone, Serialize)]
pub struct MeasuredDoc {
    /// What is compared.
    pub quantity: String,
    /// The analysis that computed it.
    pub analysis: String,
    /// Measured (published) value.
    pub measured: f64,
    /// Computed value.
    pub computed: Option<f64>,
    /// (computed − measured) / measured, %.
    pub difference_percent: Option<f64>,
}

/// The energy audit of one simulation.
#[derive(Debug, Clone, Serialize)]
pub struct AuditDoc {
    /// The entry id.
    pub id: String,
    /// What the audit covers (a side of the tilt test, the run).
    pub run: String,
    /// Time step, s (the step after the first impact for impact).
    pub step_s: f64,
    /// Steps taken.
    pub steps: u64,
    /// The energy balance error as a fraction of the energy scale (None: no audit).
    pub energy_error_fraction: Option<f64>,
    /// How the balance is formed.
    pub note: String,
}

/// The `overturn report` document.
#[derive(Debug, Clone, Serialize)]
pub struct ReportDoc {
    /// Tractor name.
    pub tractor: String,
    /// The tractor file as given.
    pub tractor_file: String,
    /// `wheeled` or `tracked`.
    pub kind: &'static str,
    /// Whether `--quick` left the long simulations out.
    pub quick: bool,
    /// How the standards are referred to.
    pub standards_note: &'static str,
    /// The headline numbers.
    pub headline: HeadlineDoc,
    /// Each headline number against its standard's figure.
    pub standards: Vec<StandardDoc>,
    /// Measured (the tractor's `[measured]` block) against computed.
    pub measured_comparison: Vec<MeasuredDoc>,
    /// The note of the `[measured]` block.
    pub measured_note: Option<String>,
    /// Every assumption and default of the analyses, once, with the analyses that use it.
    pub assumptions: Vec<AssumptionDoc>,
    /// The energy audits of the simulations.
    pub energy_audits: Vec<AuditDoc>,
    /// The analyses: documents, skipped ones with the reason.
    pub analyses: Vec<EntryDoc>,
}

/// An assumption or default, and who uses it.
#[derive(Debug, Clone, Serialize)]
pub struct AssumptionDoc {
    /// The text.
    pub text: String,
    /// The entry ids that state it.
    pub used_by: Vec<String>,
}

/// The words that put the standards in their place.
pub const STANDARDS_NOTE: &str = "The OECD figures are given as context: these are computed values of a model, not the result of a test by an approved station, and no certification follows from them.";

/// The report document.
pub fn document(d: &Dossier<'_>) -> ReportDoc {
    let headline = headline::headline(d);
    ReportDoc {
        tractor: d.tractor.name.clone(),
        tractor_file: d.tractor_file.clone(),
        kind: crate::kind_name(d.tractor.kind()),
        quick: d.quick,
        standards_note: STANDARDS_NOTE,
        standards: headline::standards(&headline, &|id| d.entry(id).and_then(Entry::not_run)),
        headline,
        measured_comparison: measured(d),
        measured_note: d.tractor.measured.note.clone(),
        assumptions: assumptions(d),
        energy_audits: audits(d),
        analyses: d
            .entries
            .iter()
            .map(|e| {
                let (status, reason) = match &e.outcome {
                    Outcome::Done { .. } => ("done", None),
                    Outcome::Skipped(r) => ("skipped", Some(r.clone())),
                    Outcome::Failed(r) => ("failed", Some(r.clone())),
                };
                EntryDoc {
                    id: e.id.clone(),
                    analysis: e.analysis,
                    title: e.title.clone(),
                    command: e.command.clone(),
                    status,
                    reason,
                    warnings: e.doc().map_or_else(Vec::new, AnalysisDoc::warnings),
                    files: e.files().into_iter().map(|a| a.path).collect(),
                    document: e.doc().map(AnalysisDoc::to_value),
                }
            })
            .collect(),
    }
}

/// Every file of the report directory: `report.json`, with `html` also
/// `report.html`, and each analysis's CSV and SVG files in its folder.
pub fn artifacts(d: &Dossier<'_>, html: bool) -> Vec<Artifact> {
    let doc = document(d);
    let mut out: Vec<Artifact> = d.entries.iter().flat_map(Entry::files).collect();
    if html {
        out.push(Artifact::new("report.html", self::html(d, &doc)));
    }
    out.push(Artifact::new("report.json", crate::document(SCHEMA, &doc)));
    out
}

/// A short text of the headline numbers, for the terminal.
pub fn text(doc: &ReportDoc) -> String {
    let mut s = format!("{}: report\n", doc.tractor);
    // At least 58 columns; wider where a quantity is (a scale model's).
    let w = doc
        .standards
        .iter()
        .map(|st| st.quantity.chars().count())
        .fold(58, usize::max);
    for st in &doc.standards {
        s += &format!("  {:<w$} {:>12}  {}\n", st.quantity, st.value, st.verdict);
    }
    let skipped: Vec<&EntryDoc> = doc.analyses.iter().filter(|e| e.status != "done").collect();
    for e in skipped {
        s += &format!("  {} {}: {}\n", e.status, e.id, e.reason.as_deref().unwrap_or(""));
    }
    for e in &doc.analyses {
        for w in &e.warnings {
            s += &format!("  warning {}: {w}\n", e.id);
        }
    }
    s
}

fn pct(computed: Option<f64>, measured: f64) -> Option<f64> {
    computed
        .filter(|_| measured != 0.0)
        .map(|c| 100.0 * (c - measured) / measured)
}

/// Measured against computed: the comparisons of the analyses' documents, and
/// the axle loads of the check.
fn measured(d: &Dossier<'_>) -> Vec<MeasuredDoc> {
    let mut out = Vec::new();
    let mut push = |quantity: &str, analysis: &str, measured: f64, computed: Option<f64>| {
        out.push(MeasuredDoc {
            quantity: quantity.into(),
            analysis: analysis.into(),
            measured,
            computed,
            difference_percent: pct(computed, measured),
        })
    };
    if let Some(m) = d.check.measured_front_axle_load_fraction {
        push(
            "front axle load fraction",
            "check",
            m,
            Some(d.check.front_axle_load_fraction),
        );
    }
    for e in &d.entries {
        match e.doc() {
            Some(AnalysisDoc::Static(s)) => {
                for c in &s.measured_comparison {
                    push(
                        &format!("{} (general method)", c.quantity),
                        &e.id,
                        c.measured,
                        c.general,
                    );
                    if c.classical.is_some() {
                        push(&format!("{} (classical)", c.quantity), &e.id, c.measured, c.classical);
                    }
                }
            }
            Some(AnalysisDoc::Tilt(t)) => {
                for c in &t.measured_comparison {
                    push(&c.quantity, &e.id, c.measured, c.simulated);
                }
            }
            Some(AnalysisDoc::Drive(dr)) => {
                for c in &dr.measured_comparison {
                    push(&c.quantity, &e.id, c.measured, c.simulated);
                }
            }
            _ => {}
        }
    }
    out
}

/// Every assumption of the check and the analyses, once, in first-use order.
fn assumptions(d: &Dossier<'_>) -> Vec<AssumptionDoc> {
    let mut out: Vec<AssumptionDoc> = Vec::new();
    let mut add = |text: &str, id: &str| match out.iter_mut().find(|a| a.text == text) {
        Some(a) => {
            if !a.used_by.iter().any(|u| u == id) {
                a.used_by.push(id.into());
            }
        }
        None => out.push(AssumptionDoc {
            text: text.into(),
            used_by: vec![id.into()],
        }),
    };
    for a in &d.check.assumptions {
        add(a, "check");
    }
    if d.check.inertia_estimated {
        add(&format!("inertia: {}", d.check.inertia_source), "check");
    }
    for e in &d.entries {
        let list: Vec<String> = match e.doc() {
            Some(AnalysisDoc::Static(s)) => s.assumptions.clone(),
            Some(AnalysisDoc::Backward(b)) => b.assumptions.clone(),
            Some(AnalysisDoc::Tilt(t)) => {
                let mut l = t.assumptions.clone();
                l.extend(t.contact_model.notes.iter().cloned());
                l
            }
            Some(AnalysisDoc::Drive(dr)) => {
                let mut l = dr.assumptions.clone();
                l.extend(dr.contact_model.notes.iter().cloned());
                l
            }
            Some(AnalysisDoc::Handling(h)) => h.assumptions.clone(),
            Some(AnalysisDoc::Impact(i)) => i.defaults.clone(),
            _ => Vec::new(),
        };
        for a in &list {
            add(a, &e.id);
        }
    }
    out
}

/// The step and energy audit of every simulation that ran.
fn audits(d: &Dossier<'_>) -> Vec<AuditDoc> {
    let mut out = Vec::new();
    for e in &d.entries {
        match e.doc() {
            Some(AnalysisDoc::Tilt(t)) => {
                for (side, s) in [("right", &t.sides.right), ("left", &t.sides.left)] {
                    if let Some(s) = s {
                        out.push(AuditDoc {
                            id: e.id.clone(),
                            run: format!("table falling to the {side}"),
                            step_s: t.step_s,
                            steps: s.steps,
                            energy_error_fraction: Some(s.energy_error_fraction),
                            note: "kinetic + potential change against contact work, damping and input work".into(),
                        });
                    }
                }
            }
            Some(AnalysisDoc::Drive(dr)) => out.push(AuditDoc {
                id: e.id.clone(),
                run: "driving test".into(),
                step_s: dr.step_s,
                steps: dr.steps,
                energy_error_fraction: Some(dr.energy_error_fraction),
                note: "kinetic + potential change against contact work, damping and drive work".into(),
            }),
            Some(AnalysisDoc::Handling(h)) => out.push(AuditDoc {
                id: e.id.clone(),
                run: h.scenario.clone(),
                step_s: h.step_s,
                steps: h.steps as u64,
                energy_error_fraction: None,
                note: format!(
                    "RK4 on the planar model, no energy audit; {} shortened steps{}, wheel-load residual at most {:.2e} of the weight",
                    h.shortened_steps,
                    if h.split_steps > 0 {
                        format!(", {} taken in parts where a load solve failed", h.split_steps)
                    } else {
                        String::new()
                    },
                    h.max_load_residual_fraction
                ),
            }),
            Some(AnalysisDoc::Impact(i)) => out.push(AuditDoc {
                id: e.id.clone(),
                run: i.scenario.clone(),
                step_s: i.step_after_impact_s,
                steps: i.steps as u64,
                energy_error_fraction: i.energy_balance_error_fraction,
                note: format!(
                    "initial energy {} J against absorbed {} J and the final state",
                    crate::text::sig(i.energy_initial_j, 3),
                    crate::text::sig(i.energy_absorbed_j, 3)
                ),
            }),
            _ => {}
        }
    }
    out
}
