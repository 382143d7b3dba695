//! `overturn handling TRACTOR --scenario PRESET|FILE` and
//! `overturn handling TRACTOR --fit-braking FILE`.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, bail};
use overturn_analysis::{handling, ScenarioText};
use overturn_planar::{fit_braking_tests, BrakingTests, Preset, TractionSoil};

use crate::output::{emit_document, OutputArgs};

/// Planar handling (after the Nigeria thesis): a manoeuvre with Wismer–Luth traction and
/// rolling resistance, steering, braking and load transfer, integrated in time;
/// prints the braking distance and time, the largest lateral acceleration, the
/// overturn margin against the critical lateral acceleration of `overturn turn`
/// and the time an inner wheel unloads; the run ends where the tractor begins
/// to tip over: with a wheel lifted, where the statics' general method says it
/// overturns under the current lateral and longitudinal acceleration. With
/// --out: the time series (CSV), the path, velocity, lateral-acceleration,
/// margin, wheel-load and tyre-force plots.
///
/// With --fit-braking FILE instead of --scenario: fit an effective friction to
/// measured braking distances and times (e.g. examples/seed002_braking_tests.toml)
/// and re-simulate each run.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Tractor file (`overturn.tractor.v1`) or configuration (`overturn.configuration.v1`, wheeled).
    pub tractor: PathBuf,
    #[command(flatten)]
    pub positions: crate::input::PositionArgs,
    /// A preset (straight-acceleration, braking, step-steer, j-turn, steady-circle)
    /// or a scenario file (`overturn.handling-scenario.v1`).
    #[arg(long, value_name = "PRESET|FILE", required_unless_present = "fit_braking")]
    pub scenario: Option<String>,
    /// Fit an effective friction to the braking tests in FILE (`overturn.braking-tests.v1`).
    /// The file gives each surface; the manoeuvre options do not apply.
    #[arg(
        long,
        value_name = "FILE",
        conflicts_with_all = [
            "scenario", "speed", "steer", "brake_force", "duration", "soil", "cone_index", "friction", "step_ms",
            "step_control",
        ]
    )]
    pub fit_braking: Option<PathBuf>,
    /// Initial speed, m/s (straight-acceleration preset: the wheel speed the drive
    /// holds). Presets' defaults: straight-acceleration 4, braking 5, step-steer 5, j-turn 6, steady-circle 2.
    #[arg(long, value_name = "M_S", allow_hyphen_values = true)]
    pub speed: Option<f64>,
    /// Held steer angle of a preset, degrees, + = left (Ackermann reference angle at the
    /// front axle centre). Defaults: step-steer 10, j-turn 25, steady-circle 20, each at most the steering lock.
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub steer: Option<f64>,
    /// Braking force of the braking preset, N (default 0.35 × weight), on the rear wheels.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub brake_force: Option<f64>,
    /// Duration, s. Presets' defaults: straight-acceleration 8, step-steer 6, j-turn 5,
    /// steady-circle 20; braking until at rest (at most 120).
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    pub duration: Option<f64>,
    /// Soil: tarmac, unpaved_road, firm_soil, tilled_soil, soft_soil or high_grip
    /// (default: the scenario's; presets run on firm soil with the tyre file's friction).
    #[arg(long, value_name = "NAME")]
    pub soil: Option<String>,
    /// Cone index of the soil, kPa (overrides the soil's).
    #[arg(long, value_name = "KPA", allow_hyphen_values = true)]
    pub cone_index: Option<f64>,
    /// Tyre–ground friction coefficient (overrides the soil's and the tyre file's).
    #[arg(long, value_name = "MU", allow_hyphen_values = true)]
    pub friction: Option<f64>,
    /// RK4 grid step, ms (default 1; at most 5): every step with
    /// `--step-control fixed`, the shortest with the default adaptive control.
    #[arg(long, value_name = "MS", allow_hyphen_values = true)]
    pub step_ms: Option<f64>,
    /// Step control: adaptive (several grid steps at once where the error
    /// estimate allows; the default) or fixed (one grid step at a time).
    /// Overrides the scenario file's `step_control`.
    #[arg(long, value_name = "CONTROL", value_parser = ["adaptive", "fixed"])]
    pub step_control: Option<String>,
    /// Gravity, m/s² (default: the scenario file's `gravity_m_s2`, else standard
    /// gravity 9.80665). Used by the model, the critical values and the
    /// tip-over test alike, and by --fit-braking.
    #[arg(long, value_name = "M_S2", allow_hyphen_values = true)]
    pub gravity: Option<f64>,
    #[command(flatten)]
    pub output: OutputArgs,
}

fn positive(flag: &str, v: Option<f64>) -> anyhow::Result<()> {
    if let Some(v) = v {
        if !(v.is_finite() && v > 0.0) {
            bail!("{flag} = {v}: must be a positive number");
        }
    }
    Ok(())
}

/// The flags' ranges, checked with the flags' names (the library checks the
/// same on its options).
fn check(a: &Args) -> anyhow::Result<()> {
    if let Some(v) = a.speed {
        if !(v.is_finite() && v >= 0.0) {
            bail!("--speed = {v}: must be a speed of 0 m/s or more");
        }
    }
    if let Some(d) = a.steer {
        if !(d.is_finite() && d.abs() < 90.0) {
            bail!("--steer = {d}: must lie strictly between -90 and 90 degrees");
        }
    }
    if let Some(f) = a.brake_force {
        if !(f.is_finite() && f >= 0.0) {
            bail!("--brake-force = {f}: must be a force of 0 N or more");
        }
    }
    positive("--duration", a.duration)?;
    positive("--cone-index", a.cone_index)?;
    positive("--friction", a.friction)?;
    positive("--step-ms", a.step_ms)?;
    if let Some(n) = &a.soil {
        if TractionSoil::preset(n).is_none() {
            bail!("--soil = {n}: must be one of {}", TractionSoil::preset_names());
        }
    }
    Ok(())
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let t = crate::input::tractor(&a.tractor, &a.positions)?;
    positive("--gravity", a.gravity)?;
    if let Some(file) = &a.fit_braking {
        let g = a.gravity.unwrap_or(overturn_model::STANDARD_GRAVITY);
        let text = crate::input::read_text(file)?;
        let name = file.display().to_string();
        let tests =
            BrakingTests::from_toml_str(&text, &name).map_err(|e| anyhow!("{name}: invalid braking-test file\n{e}"))?;
        let fit = fit_braking_tests(&t, &tests, g)?;
        let doc = overturn_report::handling::fit_document(&t, &fit);
        return emit_document(
            &doc,
            overturn_report::handling::FIT_SCHEMA,
            overturn_report::handling::fit_text,
            || overturn_report::handling::fit_artifacts(&doc),
            &a.output,
        );
    }
    check(a)?;
    let name = a.scenario.as_deref().unwrap_or_default();
    let preset = Preset::from_name(name).is_some();
    let text = if preset {
        None
    } else {
        let path = Path::new(name);
        if !path.exists() {
            bail!(
                "--scenario {name}: neither a preset ({}) nor an existing scenario file",
                Preset::names()
            );
        }
        Some(crate::input::read_text(path)?)
    };
    match Preset::from_name(name) {
        Some(p) => {
            if a.brake_force.is_some() && p != Preset::Braking {
                bail!("--brake-force applies to the braking preset only");
            }
            if a.steer.is_some() && !matches!(p, Preset::StepSteer | Preset::JTurn | Preset::SteadyCircle) {
                bail!("--steer applies to the step-steer, j-turn and steady-circle presets");
            }
        }
        None if a.steer.is_some() || a.brake_force.is_some() => {
            bail!("--steer and --brake-force apply to presets; a scenario file gives its steering and braking as [steering] and [braking] tables");
        }
        None => {}
    }
    let file = text.as_deref().map(|text| ScenarioText { text, name });
    let options = handling::Options {
        scenario: preset.then(|| name.to_string()),
        speed_m_s: a.speed,
        steer_deg: a.steer,
        brake_force_n: a.brake_force,
        duration_s: a.duration,
        soil: a.soil.clone(),
        cone_index_kpa: a.cone_index,
        friction: a.friction,
        step_ms: a.step_ms,
        step_control: a.step_control.clone(),
        gravity_m_s2: a.gravity,
    };
    let r = handling::run(&t, &options, file).map_err(|e| crate::flags::rename_analysis(e, crate::flags::HANDLING))?;
    emit_document(
        &r.doc,
        overturn_report::handling::SCHEMA,
        overturn_report::handling::text,
        || overturn_report::handling::artifacts(&t, &r.run),
        &a.output,
    )
}
