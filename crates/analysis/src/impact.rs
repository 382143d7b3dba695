//! `overturn impact`: roll-plane overturn and impact.

use overturn_model::{Side, Tractor};
use overturn_report::impact::{self as report, ImpactDoc, ImpactInput};
use overturn_rollplane::scenario::DEFAULT_SLOPE;
use overturn_rollplane::{
    BankProfile, DeformableSoil, ImpactScenario, ImpulseRun, RollPlaneModel, RollPlaneRun, Start, TerrainProfile,
    TerrainSpec,
};
use serde::Deserialize;

use crate::{AnalysisError, ScenarioText};

/// The library's domain keys and the options that set them.
pub const OPTION_KEYS: &[crate::OptionKey] = &[
    crate::option_key("impact.step_before", "step_before_s", crate::same),
    crate::option_key("impact.step_after", "step_after_s", crate::same),
    crate::option_key("impact.duration", "duration_s", crate::same),
    crate::option_key("impact.restitution", "restitution", crate::same),
];

/// Side the tractor rolls to (`--roll-to`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RollTo {
    /// Towards −y.
    Right,
    /// Towards +y.
    Left,
}

/// How the overturn starts (`--start`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum StartKind {
    /// Balanced on the downhill tyre's outer tread edge, pushed over at the roll rate.
    Tipping,
    /// Standing on both tyres, rolled about the downhill tread edge at the roll rate.
    Upright,
}

/// Options of `overturn impact`, with the flags' names, units and defaults.
/// A scenario file's text is passed to [`run`]; without one, `scenario` names
/// the preset terrain.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Options {
    /// `--scenario`: `bank` or `slope` (when no scenario file is given).
    pub scenario: String,
    /// `--bank-height`, m [bank; default 3].
    pub bank_height_m: Option<f64>,
    /// `--face-angle` from the vertical, degrees [bank; default 20].
    pub face_angle_deg: Option<f64>,
    /// `--top-slope`, degrees [bank; default 0].
    pub top_slope_deg: Option<f64>,
    /// `--lower-slope`, degrees [bank; default 0].
    pub lower_slope_deg: Option<f64>,
    /// `--slope`, degrees [slope; default 25].
    pub slope_deg: Option<f64>,
    /// `--soil` of a preset terrain: firm, soft or hard [default firm].
    pub soil: Option<String>,
    /// `--roll-to`: `right` or `left`.
    pub roll_to: Option<RollTo>,
    /// `--start`: `tipping` or `upright`.
    pub start: Option<StartKind>,
    /// `--roll-rate`, degrees per second.
    pub roll_rate_deg_s: Option<f64>,
    /// `--forward-speed`, m/s.
    pub forward_speed_m_s: Option<f64>,
    /// `--duration`, s.
    pub duration_s: Option<f64>,
    /// `--step-before` the first impact, s.
    pub step_before_s: Option<f64>,
    /// `--step-after` the first impact approaches, s.
    pub step_after_s: Option<f64>,
    /// `--compare-impulse`: also run the plastic-impulse model.
    pub compare_impulse: bool,
    /// `--restitution` of the impulse model.
    pub restitution: Option<f64>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            scenario: "bank".into(),
            bank_height_m: None,
            face_angle_deg: None,
            top_slope_deg: None,
            lower_slope_deg: None,
            slope_deg: None,
            soil: None,
            roll_to: None,
            start: None,
            roll_rate_deg_s: None,
            forward_speed_m_s: None,
            duration_s: None,
            step_before_s: None,
            step_after_s: None,
            compare_impulse: false,
            restitution: None,
        }
    }
}

fn option(key: &str, value: impl std::fmt::Display, constraint: impl Into<String>) -> AnalysisError {
    AnalysisError::option(key, value, constraint)
}

impl Options {
    fn bank_options(&self) -> bool {
        self.bank_height_m.is_some()
            || self.face_angle_deg.is_some()
            || self.top_slope_deg.is_some()
            || self.lower_slope_deg.is_some()
    }

    /// Checks that need no tractor and no scenario file.
    pub fn check(&self) -> Result<(), AnalysisError> {
        if let Some(n) = &self.soil {
            if DeformableSoil::named(n).is_none() {
                return Err(option(
                    "soil",
                    format!("{n:?}"),
                    format!("must be one of {}", DeformableSoil::PRESETS.join(", ")),
                ));
            }
        }
        match self.scenario.as_str() {
            "bank" if self.slope_deg.is_some() => {
                return Err(option(
                    "slope_deg",
                    self.slope_deg.unwrap_or_default(),
                    "applies to the slope scenario, not bank",
                ))
            }
            "slope" if self.bank_options() => {
                return Err(option(
                    "bank_height_m, face_angle_deg, top_slope_deg, lower_slope_deg",
                    "(given)",
                    "apply to the bank scenario, not slope",
                ))
            }
            "bank" | "slope" => {}
            other => {
                return Err(option(
                    "scenario",
                    format!("{other:?}"),
                    "must be bank or slope (a scenario file is given as a file)",
                ))
            }
        }
        // The same ranges as the scenario file's keys that these options override.
        use overturn_rollplane::ranges::*;
        for (key, value, (lo, hi), unit) in [
            ("bank_height_m", self.bank_height_m, BANK_HEIGHT_M, "m"),
            ("face_angle_deg", self.face_angle_deg, FACE_FROM_VERTICAL_DEG, "deg"),
            ("top_slope_deg", self.top_slope_deg, BANK_SLOPES_DEG, "deg"),
            ("lower_slope_deg", self.lower_slope_deg, BANK_SLOPES_DEG, "deg"),
            ("slope_deg", self.slope_deg, SLOPE_DEG, "deg"),
            ("roll_rate_deg_s", self.roll_rate_deg_s, ROLL_RATE_DEG_S, "deg/s"),
            ("forward_speed_m_s", self.forward_speed_m_s, FORWARD_SPEED_M_S, "m/s"),
            ("duration_s", self.duration_s, DURATION_S, "s"),
            ("step_before_s", self.step_before_s, STEP_S, "s"),
            ("step_after_s", self.step_after_s, STEP_S, "s"),
            ("restitution", self.restitution, RESTITUTION, ""),
        ] {
            if let Some(v) = value {
                if !(v.is_finite() && (lo..=hi).contains(&v)) {
                    let unit = if unit.is_empty() {
                        String::new()
                    } else {
                        format!(" {unit}")
                    };
                    return Err(option(key, v, format!("must lie between {lo} and {hi}{unit}")));
                }
            }
        }
        if self.restitution.is_some() && !self.compare_impulse {
            return Err(option(
                "restitution",
                self.restitution.unwrap_or_default(),
                "applies to the impulse model: needs compare_impulse = true",
            ));
        }
        Ok(())
    }

    /// The scenario: the preset terrain or the file, with the options applied.
    pub fn scenario(&self, file: Option<ScenarioText<'_>>) -> Result<ImpactScenario, AnalysisError> {
        self.check()?;
        let soil = self.soil.as_deref().and_then(DeformableSoil::named);
        let mut s = match (file, self.scenario.as_str()) {
            (Some(f), _) => {
                if self.bank_options() || self.slope_deg.is_some() || self.soil.is_some() {
                    return Err(option(
                        "bank_height_m, face_angle_deg, top_slope_deg, lower_slope_deg, slope_deg, soil",
                        "(given)",
                        "apply to the preset terrains; a scenario file gives its own [terrain]",
                    ));
                }
                ImpactScenario::from_toml_str(f.text, f.name)
                    .map_err(|e| AnalysisError::Invalid(format!("{}: invalid scenario file\n{e}", f.name)))?
            }
            (None, "slope") => {
                let slope = self.slope_deg.map(f64::to_radians).unwrap_or(DEFAULT_SLOPE);
                let mut s = ImpactScenario::slope(slope);
                s.terrain = TerrainSpec::Slope {
                    slope,
                    soil: soil.unwrap_or_else(DeformableSoil::firm),
                };
                s
            }
            (None, _) => {
                let mut p = BankProfile::new(
                    self.bank_height_m.unwrap_or(3.0),
                    self.face_angle_deg.unwrap_or(20.0).to_radians(),
                );
                p.top_slope = self.top_slope_deg.unwrap_or(0.0).to_radians();
                p.lower_slope = self.lower_slope_deg.unwrap_or(0.0).to_radians();
                let mut s = ImpactScenario::bank(p.height, p.face_from_vertical);
                s.terrain = TerrainSpec::Bank {
                    profile: p,
                    soil: soil.unwrap_or_else(DeformableSoil::firm),
                };
                s.name = format!(
                    "bank {} m, face {}° from vertical",
                    fmt(p.height),
                    fmt(p.face_from_vertical.to_degrees())
                );
                s
            }
        };
        if let Some(r) = self.roll_to {
            s.side = match r {
                RollTo::Right => Side::Right,
                RollTo::Left => Side::Left,
            };
        }
        let (edge, rate, lateral) = match s.start {
            Start::Tipping {
                edge_distance,
                roll_rate,
                lateral_velocity,
            }
            | Start::Upright {
                edge_distance,
                roll_rate,
                lateral_velocity,
            } => (edge_distance, roll_rate, lateral_velocity),
            Start::State { roll_rate, .. } => (0.0, roll_rate, 0.0),
        };
        let rate = self.roll_rate_deg_s.map(f64::to_radians).unwrap_or(rate);
        let tipping = Start::Tipping {
            edge_distance: edge,
            roll_rate: rate,
            lateral_velocity: lateral,
        };
        let upright = Start::Upright {
            edge_distance: edge,
            roll_rate: rate,
            lateral_velocity: lateral,
        };
        s.start = match (self.start, s.start) {
            (Some(StartKind::Tipping), _) | (None, Start::Tipping { .. }) => tipping,
            (Some(StartKind::Upright), _) | (None, Start::Upright { .. }) => upright,
            (
                None,
                Start::State {
                    position,
                    roll,
                    velocity,
                    ..
                },
            ) => Start::State {
                position,
                roll,
                velocity,
                roll_rate: rate,
            },
        };
        if let Some(v) = self.forward_speed_m_s {
            s.forward_speed = v;
        }
        if let Some(d) = self.duration_s {
            s.settings.duration = d;
        }
        if let Some(h) = self.step_before_s {
            s.settings.step_before_impact = h;
        }
        if let Some(h) = self.step_after_s {
            s.settings.step_after_impact = h;
        }
        if let Some(e) = self.restitution {
            s.impulse.restitution = e;
        }
        Ok(s)
    }
}

fn fmt(v: f64) -> String {
    overturn_model::tractor::fmt_num(v)
}

/// The runs and the document.
#[derive(Debug, Clone)]
pub struct Run {
    /// The scenario as run (steps possibly refined).
    pub scenario: ImpactScenario,
    /// The roll-plane model of the tractor.
    pub model: RollPlaneModel,
    /// The terrain.
    pub terrain: TerrainProfile,
    /// The force–deflection run.
    pub run: RollPlaneRun,
    /// The plastic-impulse run, with `compare_impulse`.
    pub impulse: Option<ImpulseRun>,
    /// The document.
    pub doc: ImpactDoc,
}

impl Run {
    /// The JSON document.
    pub fn to_value(&self) -> serde_json::Value {
        crate::document_value(report::SCHEMA, &self.doc)
    }
}

/// Run `overturn impact` on a preset terrain or a scenario file.
pub fn run(t: &Tractor, o: &Options, file: Option<ScenarioText<'_>>) -> Result<Run, AnalysisError> {
    let mut s = o.scenario(file)?;
    // A scale model meets a preset, given at full size, Froude-scaled; a
    // scenario file's terrain is the model's own (docs/methods.md §7).
    let scaled_preset = match (file, t.model_scale) {
        (None, Some(n)) if n != 1.0 => {
            let full = s.name.clone();
            s = s.froude_scaled(n)?;
            Some((n, full))
        }
        _ => None,
    };
    let model = RollPlaneModel::from_tractor(t, s.side);
    let terrain = s.terrain.build()?;
    // Steps given as options are kept; otherwise Chisholm's are refined where
    // they do not resolve this tractor (said among the defaults).
    let seed_steps = (s.settings.step_before_impact, s.settings.step_after_impact);
    let fd = if o.step_before_s.is_some() || o.step_after_s.is_some() {
        s.run(&model)?
    } else {
        s.run_refining_default_steps(&model)?
    };
    let refined = (s.settings.step_before_impact, s.settings.step_after_impact) != seed_steps;
    let imp = if o.compare_impulse {
        Some(s.run_impulse(&model)?)
    } else {
        None
    };
    let input = ImpactInput {
        tractor: &t.name,
        scenario: &s.name,
        model: &model,
        terrain: &terrain,
        restitution: s.impulse.restitution,
        model_scale: t.model_scale,
    };
    let mut doc = report::document(&input, &fd, imp.as_ref());
    if let Some((n, full)) = &scaled_preset {
        let n = fmt(*n);
        doc.defaults.push(format!(
            "a 1:{n} scale model (scale_model.ratio): the preset is the full-size scenario ({full}) Froude-scaled, lengths ÷ {n}, times and speeds ÷ √{n}, forces ÷ {n}³, energies ÷ {n}⁴"
        ));
    }
    if refined {
        doc.defaults.push(format!(
            "steps refined from the default {} ms / {} ms (Chisholm 1979{}) to {:.4} ms / {:.4} ms: at the default steps the energy balance closed above 1 %",
            fmt(1e3 * seed_steps.0),
            fmt(1e3 * seed_steps.1),
            if scaled_preset.is_some() { ", Froude-scaled" } else { "" },
            1e3 * s.settings.step_before_impact,
            1e3 * s.settings.step_after_impact
        ));
    }
    Ok(Run {
        scenario: s,
        model,
        terrain,
        run: fd,
        impulse: imp,
        doc,
    })
}

impl Run {
    /// The report's view of this run (for the text and the artifacts).
    pub fn input<'a>(&'a self, tractor: &'a Tractor) -> ImpactInput<'a> {
        ImpactInput {
            tractor: &tractor.name,
            scenario: &self.scenario.name,
            model: &self.model,
            terrain: &self.terrain,
            restitution: self.scenario.impulse.restitution,
            model_scale: tractor.model_scale,
        }
    }
}
