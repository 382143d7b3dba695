//! `overturn report`: every analysis that applies to one tractor, run in
//! parallel, gathered into an [`overturn_report::dossier::Dossier`] (the
//! report's document, page and files are made from it by
//! `overturn_report::dossier`).
//!
//! What runs: the check; static stability rigid and with tyre compliance;
//! the steady turn, at the CoG radius of the minimum-turning-radius drive
//! test; backward rollover; the tilt-table test to both sides; the drive test
//! (`--test min-turning-radius`: counter-rotating tracks, or full lock); the
//! handling presets, or the handling scenario files given; the impact presets
//! (a fall off a 3 m bank, a roll down a 1:1.5 slope) and the impact scenario
//! files given. Each with the command's defaults, so that each document is
//! the one its command prints. An analysis the tractor cannot take (a tracked
//! tractor in the planar handling model, a missing key) is listed as skipped
//! with the reason; a numerical failure is listed as failed; neither stops
//! the report.

use overturn_model::{Tractor, TractorKind};
use overturn_planar::Preset;
use overturn_report::dossier::{
    non_continuous_rolling_slope_deg, not_run_sentence, AnalysisDoc, Dossier, Entry, Outcome, TurnRadius, BANK_ID,
    SKIPPED_BY_QUICK, SLOPE_ID,
};
use rayon::prelude::*;

use crate::{backward, drive, handling, impact, statics, tilt, turn, AnalysisError, ScenarioText};

/// Options of `overturn report`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Options {
    /// `--quick`: leave out the simulations that take about a second or more
    /// (tilt table, drive test, handling) and the compliant statics.
    pub quick: bool,
}

/// Check every scenario file (schema, keys, values) before anything runs:
/// the error names the file, the key, the value and the constraint.
pub fn check_scenarios(
    t: &Tractor,
    handling_files: &[ScenarioText<'_>],
    impact_files: &[ScenarioText<'_>],
) -> Result<(), AnalysisError> {
    for f in handling_files {
        handling::Options::default().scenario(t, Some(*f))?;
    }
    for f in impact_files {
        impact::Options::default().scenario(Some(*f))?;
    }
    Ok(())
}

/// One analysis to run.
enum Job<'a> {
    Static {
        compliance: bool,
    },
    Backward,
    Tilt,
    Drive,
    Handling {
        id: String,
        options: handling::Options,
        file: Option<ScenarioText<'a>>,
    },
    Impact {
        id: String,
        title: String,
        options: impact::Options,
        file: Option<ScenarioText<'a>>,
    },
    /// Not run, with the entry it leaves.
    Skip(Entry),
}

/// Whether an analysis error is a numerical failure (else the tractor cannot
/// take the analysis: missing data, a kind the model does not cover).
fn is_numerical(e: &AnalysisError) -> bool {
    let AnalysisError::Failed(b) = e else {
        return false;
    };
    if let Some(e) = b.downcast_ref::<overturn_stability::StabilityError>() {
        return matches!(e, overturn_stability::StabilityError::Numerical(_));
    }
    if let Some(e) = b.downcast_ref::<overturn_rigid3d::Rigid3dError>() {
        return matches!(e, overturn_rigid3d::Rigid3dError::Numerical(_));
    }
    if let Some(e) = b.downcast_ref::<overturn_planar::PlanarError>() {
        return matches!(e, overturn_planar::PlanarError::Numerical { .. });
    }
    if let Some(e) = b.downcast_ref::<overturn_rollplane::RollPlaneError>() {
        return matches!(e, overturn_rollplane::RollPlaneError::Numerical { .. });
    }
    false
}

fn outcome(r: Result<(AnalysisDoc, Vec<overturn_report::Artifact>), AnalysisError>) -> Outcome {
    match r {
        Ok((doc, artifacts)) => Outcome::Done { doc, artifacts },
        Err(e) if is_numerical(&e) || e.is_invalid_input() => Outcome::Failed(e.to_string()),
        Err(e) => Outcome::Skipped(e.to_string()),
    }
}

fn entry(id: &str, analysis: &'static str, title: &str, command: String, outcome: Outcome) -> Entry {
    Entry {
        id: id.into(),
        analysis,
        title: title.into(),
        command,
        outcome,
    }
}

/// The folder-safe stem of a scenario file's name.
fn stem(name: &str) -> String {
    let base = name.rsplit(['/', '\\']).next().unwrap_or(name);
    let base = base.strip_suffix(".toml").unwrap_or(base);
    base.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn unique(id: String, taken: &mut Vec<String>) -> String {
    let mut out = id.clone();
    let mut k = 2;
    while taken.contains(&out) {
        out = format!("{id}-{k}");
        k += 1;
    }
    taken.push(out.clone());
    out
}

const QUICK: &str = "(a simulation of a second or more)";

/// The tractor argument of the commands shown: the file and the `--position`
/// choices it was read with, so that each command gives its entry's document.
fn command_tractor(file: &str, positions: &[String]) -> String {
    let mut s = file.to_string();
    for p in positions {
        if p.contains(char::is_whitespace) {
            s.push_str(&format!(" --position \"{p}\""));
        } else {
            s.push_str(&format!(" --position {p}"));
        }
    }
    s
}

/// Run every analysis that applies to `t` and gather the report.
/// `tractor_file` is the tractor file's name as given and `positions` the
/// `--position` choices `t` was read with (both in the commands shown).
pub fn run<'t>(
    t: &'t Tractor,
    tractor_file: &str,
    positions: &[String],
    o: &Options,
    handling_files: &[ScenarioText<'_>],
    impact_files: &[ScenarioText<'_>],
) -> Result<Dossier<'t>, AnalysisError> {
    check_scenarios(t, handling_files, impact_files)?;
    let command_file = command_tractor(tractor_file, positions);
    let tf = command_file.as_str();
    let mut taken: Vec<String> = ["static", "static_compliance", "turn", "backward", "tilt", "drive"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut jobs: Vec<Job<'_>> = vec![Job::Static { compliance: false }];
    jobs.push(if o.quick {
        Job::Skip(entry(
            "static_compliance",
            "static",
            "Static stability with tyre compliance",
            format!("static {tf} --compliance"),
            Outcome::Skipped(format!(
                "{SKIPPED_BY_QUICK} (the iterated deflections take about a second)"
            )),
        ))
    } else {
        Job::Static { compliance: true }
    });
    jobs.push(Job::Backward);
    let long = |id: &str, analysis: &'static str, title: &str, command: String| {
        Job::Skip(entry(
            id,
            analysis,
            title,
            command,
            Outcome::Skipped(format!("{SKIPPED_BY_QUICK} {QUICK}")),
        ))
    };
    jobs.push(if o.quick {
        long("tilt", "tilt", "Tilt-table test (3D)", format!("tilt {tf}"))
    } else {
        Job::Tilt
    });
    jobs.push(if o.quick {
        long(
            "drive",
            "drive",
            "Driving test: minimum turning radius",
            format!("drive {tf} --test min-turning-radius"),
        )
    } else {
        Job::Drive
    });
    // Handling: the files given, else the presets.
    let mut handling_jobs: Vec<(String, handling::Options, Option<ScenarioText<'_>>, String)> = Vec::new();
    if handling_files.is_empty() {
        for p in Preset::ALL {
            handling_jobs.push((
                format!("handling_{}", p.name()),
                handling::Options {
                    scenario: Some(p.name().into()),
                    ..handling::Options::default()
                },
                None,
                format!("handling {tf} --scenario {}", p.name()),
            ));
        }
    } else {
        for f in handling_files {
            let s = stem(f.name);
            let s = s.strip_prefix("handling_").unwrap_or(&s);
            handling_jobs.push((
                format!("handling_{s}"),
                handling::Options::default(),
                Some(*f),
                format!("handling {tf} --scenario {}", f.name),
            ));
        }
    }
    for (id, options, file, command) in handling_jobs {
        let id = unique(id, &mut taken);
        let title = format!("Handling: {}", id.trim_start_matches("handling_"));
        jobs.push(if t.kind() == TractorKind::Tracked {
            Job::Skip(entry(
                &id,
                "handling",
                &title,
                command,
                Outcome::Skipped(
                    "the planar handling model needs a wheeled tractor (four tyres); this one is tracked".into(),
                ),
            ))
        } else if o.quick {
            long(&id, "handling", &title, command)
        } else {
            Job::Handling { id, options, file }
        });
    }
    // Impact: the two presets of the headline, then the files given.
    let slope_deg = non_continuous_rolling_slope_deg();
    taken.push(BANK_ID.into());
    taken.push(SLOPE_ID.into());
    jobs.push(Job::Impact {
        id: BANK_ID.into(),
        title: "Impact: fall off a 3 m bank".into(),
        options: impact::Options {
            scenario: "bank".into(),
            ..impact::Options::default()
        },
        file: None,
    });
    jobs.push(Job::Impact {
        id: SLOPE_ID.into(),
        title: "Impact: roll down a 1:1.5 slope".into(),
        options: impact::Options {
            scenario: "slope".into(),
            slope_deg: Some(slope_deg),
            ..impact::Options::default()
        },
        file: None,
    });
    for f in impact_files {
        let s = stem(f.name);
        let s = s.strip_prefix("impact_").unwrap_or(&s);
        let id = unique(format!("impact_{s}"), &mut taken);
        jobs.push(Job::Impact {
            title: format!("Impact: {s}"),
            id,
            options: impact::Options::default(),
            file: Some(*f),
        });
    }

    let mut entries: Vec<Entry> = jobs.into_par_iter().map(|j| run_job(t, tf, j)).collect();

    // The turn at the minimum turning radius: the drive test's CoG circle
    // when it ran, else the kinematic radius of a wheeled tractor at full lock.
    let drive_radius = entries.iter().find_map(|e| match e.doc() {
        Some(AnalysisDoc::Drive(d)) => d.cog_fit.as_ref().map(|f| f.radius_m),
        _ => None,
    });
    let drive_ran = entries.iter().any(|e| matches!(e.doc(), Some(AnalysisDoc::Drive(_))));
    // Why the drive test gave no circle, where --quick is not the reason.
    let drive_not_run = entries
        .iter()
        .find(|e| e.id == "drive" && !e.skipped_by_quick())
        .and_then(Entry::not_run)
        .map(|why| not_run_sentence("the drive test", &why));
    let turn_radius = match (drive_radius, t.wheels()) {
        (Some(r), _) => Some(TurnRadius {
            radius_m: r,
            source: "the radius of the CoG's circle in the minimum-turning-radius drive test".into(),
        }),
        (None, Some(w)) if w.max_steer > 0.0 => {
            let r_axle = w.wheelbase / w.max_steer.tan() + 0.5 * w.front_track;
            Some(TurnRadius {
                radius_m: r_axle.hypot(t.cog.x),
                source: format!(
                    "kinematic: rear-axle centre at wheelbase / tan(steering lock) + half the front track, to the CoG ({})",
                    if drive_ran {
                        "the drive test found no circle of the CoG"
                    } else if let Some(why) = &drive_not_run {
                        why
                    } else if o.quick {
                        "the drive test was skipped by --quick"
                    } else {
                        "the drive test did not run"
                    }
                ),
            })
        }
        _ => None,
    };
    let turn_options = turn::Options {
        radius_m: turn_radius.as_ref().map(|r| r.radius_m),
        ..turn::Options::default()
    };
    let command = match &turn_radius {
        Some(r) => format!("turn {tf} --radius {}", r.radius_m),
        None => format!("turn {tf}"),
    };
    let turn = outcome(turn::run(t, &turn_options).map(|r| {
        let artifacts = overturn_report::turn::artifacts(&r.doc, &r.radii);
        (AnalysisDoc::Turn(Box::new(r.doc)), artifacts)
    }));
    let at = entries.iter().position(|e| e.id == "backward").unwrap_or(entries.len());
    entries.insert(at, entry("turn", "turn", "Steady turn", command, turn));

    Ok(Dossier {
        tractor: t,
        tractor_file: tractor_file.into(),
        check: overturn_report::check::document(t),
        entries,
        quick: o.quick,
        turn_radius,
    })
}

fn run_job(t: &Tractor, tf: &str, job: Job<'_>) -> Entry {
    match job {
        Job::Skip(e) => e,
        Job::Static { compliance } => {
            let r = statics::run(
                t,
                &statics::Options {
                    compliance,
                    ..statics::Options::default()
                },
            )
            .map(|r| {
                let a = overturn_report::statics::artifacts(t, &r.analysis);
                (AnalysisDoc::Static(Box::new(r.doc)), a)
            });
            if compliance {
                entry(
                    "static_compliance",
                    "static",
                    "Static stability with tyre compliance",
                    format!("static {tf} --compliance"),
                    outcome(r),
                )
            } else {
                entry(
                    "static",
                    "static",
                    "Static stability, rigid tyres",
                    format!("static {tf}"),
                    outcome(r),
                )
            }
        }
        Job::Backward => {
            let o = backward::Options::default();
            let r = backward::run(t, &o).map(|r| {
                let a = overturn_report::backward::artifacts(t, &r.analysis, o.gravity_m_s2);
                (AnalysisDoc::Backward(Box::new(r.doc)), a)
            });
            entry(
                "backward",
                "backward",
                "Backward rollover",
                format!("backward {tf}"),
                outcome(r),
            )
        }
        Job::Tilt => {
            let r = tilt::run(t, &tilt::Options::default()).map(|r| {
                let a = overturn_report::tilt::artifacts(t, &r.result);
                (AnalysisDoc::Tilt(Box::new(r.doc)), a)
            });
            entry("tilt", "tilt", "Tilt-table test (3D)", format!("tilt {tf}"), outcome(r))
        }
        Job::Drive => {
            let o = drive::Options {
                test: Some(drive::DriveTest::MinTurningRadius),
                ..drive::Options::default()
            };
            let r = drive::run(t, &o, false).map(|r| {
                let a = overturn_report::drive::artifacts(t, &r.result);
                (AnalysisDoc::Drive(Box::new(r.doc)), a)
            });
            entry(
                "drive",
                "drive",
                "Driving test: minimum turning radius",
                format!("drive {tf} --test min-turning-radius"),
                outcome(r),
            )
        }
        Job::Handling { id, options, file } => {
            let command = match (&options.scenario, file) {
                (Some(p), _) => format!("handling {tf} --scenario {p}"),
                (None, Some(f)) => format!("handling {tf} --scenario {}", f.name),
                (None, None) => format!("handling {tf}"),
            };
            let r = handling::run(t, &options, file).map(|r| {
                let a = overturn_report::handling::artifacts(t, &r.run);
                (AnalysisDoc::Handling(Box::new(r.doc)), a)
            });
            let title = format!("Handling: {}", id.trim_start_matches("handling_"));
            entry(&id, "handling", &title, command, outcome(r))
        }
        Job::Impact {
            id,
            title,
            options,
            file,
        } => {
            let command = match file {
                Some(f) => format!("impact {tf} --scenario {}", f.name),
                None if options.scenario == "slope" => format!(
                    "impact {tf} --scenario slope --slope {}",
                    options.slope_deg.unwrap_or_default()
                ),
                None => format!("impact {tf} --scenario {}", options.scenario),
            };
            let r = impact::run(t, &options, file).map(|r| {
                let a = overturn_report::impact::artifacts(&r.input(t), &r.run, r.impulse.as_ref());
                (AnalysisDoc::Impact(Box::new(r.doc)), a)
            });
            entry(&id, "impact", &title, command, outcome(r))
        }
    }
}
