//! `overturn handling`: planar handling manoeuvres.

use overturn_model::{ModelError, Problem, Tractor};
use overturn_planar::{
    simulate_with_criterion, HandlingRun, Preset, PresetOptions, Scenario, StepControl, TractionSoil,
};
use overturn_report::handling::{self as report, HandlingDoc};
use overturn_stability::tip_over::{critical_limit, StaticsTipOver};
use serde::Deserialize;

use crate::{positive, AnalysisError, ScenarioText};

/// Options of `overturn handling`, with the flags' names, units and defaults.
/// The scenario is a preset named by `scenario` or a scenario file's text
/// passed to [`run`].
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Options {
    /// `--scenario PRESET`: straight-acceleration, braking, step-steer, j-turn, steady-circle.
    pub scenario: Option<String>,
    /// `--speed`: initial speed, m/s.
    pub speed_m_s: Option<f64>,
    /// `--steer`: held steer angle of a preset, degrees, + = left.
    pub steer_deg: Option<f64>,
    /// `--brake-force` of the braking preset, N.
    pub brake_force_n: Option<f64>,
    /// `--duration`, s.
    pub duration_s: Option<f64>,
    /// `--soil`: tarmac, unpaved_road, firm_soil, tilled_soil, soft_soil or high_grip.
    pub soil: Option<String>,
    /// `--cone-index` of the soil, kPa.
    pub cone_index_kpa: Option<f64>,
    /// `--friction`: tyre–ground friction coefficient.
    pub friction: Option<f64>,
    /// `--step-ms`: the RK4 grid step, ms (every step under the fixed
    /// control, the shortest under the adaptive one).
    pub step_ms: Option<f64>,
    /// `--step-control`: `adaptive` (the default of presets and scenario
    /// files) or `fixed` (one grid step at a time, as before the adaptive
    /// control; docs/methods.md §9).
    pub step_control: Option<String>,
    /// `--gravity`, m/s².
    pub gravity_m_s2: Option<f64>,
}

impl Options {
    /// Checks that need no tractor.
    pub fn check(&self) -> Result<(), AnalysisError> {
        if let Some(v) = self.speed_m_s {
            if !(v.is_finite() && v >= 0.0) {
                return Err(AnalysisError::option(
                    "speed_m_s",
                    v,
                    "must be a speed of 0 m/s or more",
                ));
            }
        }
        if let Some(d) = self.steer_deg {
            if !(d.is_finite() && d.abs() < 90.0) {
                return Err(AnalysisError::option(
                    "steer_deg",
                    d,
                    "must lie strictly between -90 and 90 degrees",
                ));
            }
        }
        if let Some(f) = self.brake_force_n {
            if !(f.is_finite() && f >= 0.0) {
                return Err(AnalysisError::option(
                    "brake_force_n",
                    f,
                    "must be a force of 0 N or more",
                ));
            }
        }
        positive("duration_s", self.duration_s)?;
        positive("cone_index_kpa", self.cone_index_kpa)?;
        positive("friction", self.friction)?;
        positive("step_ms", self.step_ms)?;
        if let Some(c) = &self.step_control {
            if StepControl::from_name(c).is_none() {
                return Err(AnalysisError::option(
                    "step_control",
                    format!("{c:?}"),
                    "must be \"adaptive\" or \"fixed\"",
                ));
            }
        }
        positive("gravity_m_s2", self.gravity_m_s2)?;
        if let Some(p) = &self.scenario {
            if Preset::from_name(p).is_none() {
                return Err(AnalysisError::option(
                    "scenario",
                    format!("{p:?}"),
                    format!(
                        "must be a preset ({}); a scenario file is given as a file",
                        Preset::names()
                    ),
                ));
            }
        }
        if let Some(n) = &self.soil {
            if TractionSoil::preset(n).is_none() {
                return Err(AnalysisError::option(
                    "soil",
                    format!("{n:?}"),
                    format!("must be one of {}", TractionSoil::preset_names()),
                ));
            }
        }
        Ok(())
    }

    /// The scenario: the preset or the file, with the options applied.
    pub fn scenario(&self, t: &Tractor, file: Option<ScenarioText<'_>>) -> Result<Scenario, AnalysisError> {
        self.check()?;
        let mut s = match (&self.scenario, file) {
            (Some(_), Some(f)) => {
                return Err(AnalysisError::option(
                    "scenario",
                    f.name,
                    "give a preset or a scenario file, not both",
                ))
            }
            (None, None) => {
                return Err(AnalysisError::option(
                    "scenario",
                    "(none)",
                    format!("give a preset ({}) or a scenario file", Preset::names()),
                ))
            }
            (Some(name), None) => {
                let p = Preset::from_name(name).unwrap_or(Preset::Braking);
                if self.brake_force_n.is_some() && p != Preset::Braking {
                    return Err(AnalysisError::option(
                        "brake_force_n",
                        self.brake_force_n.unwrap_or_default(),
                        "applies to the braking preset only",
                    ));
                }
                if self.steer_deg.is_some() && !matches!(p, Preset::StepSteer | Preset::JTurn | Preset::SteadyCircle) {
                    return Err(AnalysisError::option(
                        "steer_deg",
                        self.steer_deg.unwrap_or_default(),
                        "applies to the step-steer, j-turn and steady-circle presets",
                    ));
                }
                Scenario::preset(
                    p,
                    t,
                    &PresetOptions {
                        speed: self.speed_m_s,
                        steer: self.steer_deg.map(f64::to_radians),
                        duration: self.duration_s,
                        brake_force: self.brake_force_n,
                    },
                )
            }
            (None, Some(f)) => {
                if self.steer_deg.is_some() || self.brake_force_n.is_some() {
                    return Err(AnalysisError::option(
                        "steer_deg, brake_force_n",
                        "(given)",
                        "apply to presets; a scenario file gives its steering and braking as [steering] and [braking] tables",
                    ));
                }
                let mut s = Scenario::from_toml_str(f.text, f.name)
                    .map_err(|e| AnalysisError::Invalid(format!("{}: invalid handling scenario\n{e}", f.name)))?;
                if let Some(v) = self.speed_m_s {
                    s.initial_speed = v;
                }
                if let Some(d) = self.duration_s {
                    s.duration = d;
                }
                s
            }
        };
        if let Some(n) = &self.soil {
            if let Some(soil) = TractionSoil::preset(n) {
                s.soil = soil;
            }
        }
        if let Some(ci) = self.cone_index_kpa {
            s.soil.cone_index = ci * 1e3;
        }
        if self.friction.is_some() {
            s.soil.friction = self.friction;
        }
        if let Some(ms) = self.step_ms {
            s.step = ms * 1e-3;
            s.output_interval = s.output_interval.max(s.step);
        }
        if let Some(c) = self.step_control.as_deref().and_then(StepControl::from_name) {
            s.step_control = c;
        }
        if let Some(g) = self.gravity_m_s2 {
            s.gravity = g;
        }
        s.validate().map_err(|e| match e {
            ModelError::Invalid(problems) => AnalysisError::Problems {
                context: "invalid handling scenario (after the options)".into(),
                problems: problems.into_iter().map(|p| self.rename(p)).collect(),
            },
            e => AnalysisError::Invalid(format!("invalid handling scenario (after the options)\n{e}")),
        })?;
        Ok(s)
    }

    /// A scenario problem on a key that a given option set, as that option's
    /// (`initial_speed_m_s` → `speed_m_s`, `step_s` in s → `step_ms` in ms):
    /// the user gave the option, not the key. Other problems are the file's own.
    fn rename(&self, p: Problem) -> Problem {
        let ms = |v: f64| v * 1e3;
        let (option, to_option_unit): (&str, fn(f64) -> f64) = match p.key.as_str() {
            "initial_speed_m_s" if self.speed_m_s.is_some() => ("speed_m_s", crate::same),
            "duration_s" if self.duration_s.is_some() => ("duration_s", crate::same),
            "step_s" if self.step_ms.is_some() => ("step_ms", ms),
            "gravity_m_s2" if self.gravity_m_s2.is_some() => ("gravity_m_s2", crate::same),
            "soil.friction" if self.friction.is_some() => ("friction", crate::same),
            "soil.cone_index_kpa" if self.cone_index_kpa.is_some() => ("cone_index_kpa", crate::same),
            _ => return p,
        };
        let value = match p.value.parse::<f64>() {
            Ok(v) => crate::short_number(to_option_unit(v)),
            Err(_) => p.value,
        };
        let constraint = if option == "step_ms" {
            crate::convert_units(&p.constraint, ("s", " ms"), ms)
        } else {
            p.constraint
        };
        Problem::new(option, value, constraint)
    }
}

/// The run and its document.
#[derive(Debug, Clone)]
pub struct Run {
    /// The simulation (for the time series and plots).
    pub run: HandlingRun,
    /// The document.
    pub doc: HandlingDoc,
}

impl Run {
    /// The JSON document.
    pub fn to_value(&self) -> serde_json::Value {
        crate::document_value(report::SCHEMA, &self.doc)
    }
}

/// Run `overturn handling` on a preset (`scenario` option) or a scenario file.
pub fn run(t: &Tractor, o: &Options, file: Option<ScenarioText<'_>>) -> Result<Run, AnalysisError> {
    let s = o.scenario(t, file)?;
    // One gravity for the model, the critical values and the tip-over test.
    let limit = critical_limit(t, s.gravity)?;
    let criterion = StaticsTipOver::new(t, s.gravity)?;
    let run = simulate_with_criterion(t, &s, &limit, &criterion)?;
    let doc = report::document(t, &run);
    Ok(Run { run, doc })
}
