//! The two file formats of the handling model, read into validated SI
//! structs: `overturn.handling-scenario.v1` ([`Scenario::from_toml_str`]) and
//! `overturn.braking-tests.v1` ([`BrakingTests::from_toml_str`]). Only this
//! module sees the files' units (degrees, kPa) and key names.
//!
//! A handling scenario:
//!
//! ```toml
//! schema = "overturn.handling-scenario.v1"
//! name = "J-turn at 6 m/s"
//! duration_s = 5.0
//! initial_speed_m_s = 6.0
//! # step_s = 0.001             # RK4 step, default 0.001
//! # step_control = "adaptive"  # adaptive | fixed (steps of step_s throughout); default adaptive
//! # output_interval_s = 0.01   # time-series spacing, default 0.01
//!
//! [soil]
//! preset = "firm_soil"         # or cone_index_kpa = ..., friction = ...
//!
//! [steering]                   # mode = "ackermann" (default) or "individual"
//! angle_deg = [[0.0, 0.0], [1.0, 0.0], [1.3, 25.0]]   # [time_s, deg], + = left
//!
//! [drive]                      # one of wheel_speed_m_s, slip, torque_n_m
//! wheel_speed_m_s = [[0.0, 6.0]]
//!
//! [braking]
//! force_n = [[0.0, 0.0]]
//! ```

use overturn_model::error::{parse_toml_schema, Checker, ModelError};
use overturn_model::STANDARD_GRAVITY;
use serde::Deserialize;

use crate::braking_fit::{BrakingSurface, BrakingTests, BRAKING_TESTS_SCHEMA};
use crate::lateral::LateralForceModel;
use crate::scenario::{
    Axles, Braking, Differential, DriveInput, Driveline, Scenario, Steering, StepControl, DEFAULT_OUTPUT_INTERVAL,
    DEFAULT_STEP, HANDLING_SCENARIO_SCHEMA,
};
use crate::table::PiecewiseLinear;
use crate::terramechanics::TractionSoil;

// ---------------------------------------------------------------- handling scenario

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    /// Must be `overturn.handling-scenario.v1`.
    schema: String,
    /// Name shown in the outputs.
    name: String,
    /// Simulated time, s (at most 600; the run ends earlier at standstill or tip-over).
    duration_s: f64,
    /// Forward speed at the start, m/s. Default 0.
    #[serde(default)]
    initial_speed_m_s: f64,
    /// RK4 step, s: the fixed step, or the grid of the adaptive steps (1e-5 to 0.005). Default 0.001 (shortened where the tyre dynamics need it).
    step_s: Option<f64>,
    /// `adaptive`: steps of whole multiples of `step_s`, up to 5 ms, where the local error estimate allows, events and extremes found on the `step_s` grid (docs/methods.md §9); `fixed`: steps of `step_s` throughout. Default adaptive.
    step_control: Option<String>,
    /// Interval of the recorded time series, s. Default 0.01.
    output_interval_s: Option<f64>,
    /// Gravity, m/s². Default 9.80665 (0.1 to 30).
    gravity_m_s2: Option<f64>,
    /// The ground: a preset or a cone index (Wismer–Luth traction), optional friction.
    soil: Option<SoilBlock>,
    /// Steer angles against time; absent: straight ahead.
    steering: Option<SteeringBlock>,
    /// Braking force against time; absent: no braking.
    braking: Option<BrakingBlock>,
    /// The drive input against time; absent: declutched.
    drive: Option<DriveBlock>,
    /// The tyres' lateral force law; absent: the limited cubic with the tyres' cornering stiffness.
    lateral_force: Option<LateralBlock>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SoilBlock {
    /// A named soil: `tarmac`, `unpaved_road`, `firm_soil`, `tilled_soil`, `soft_soil` or `high_grip`
    /// (docs/methods.md §9). Default `firm_soil`.
    preset: Option<String>,
    /// Cone index, kPa (instead of a preset, or overriding the preset's).
    cone_index_kpa: Option<f64>,
    /// Peak tyre–ground friction coefficient (at most 3). Default the preset's, else 0.8.
    friction: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
enum SteeringMode {
    Ackermann,
    Individual,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct SteeringBlock {
    /// Ackermann (one reference angle) or individual (each front wheel). Default ackermann.
    mode: Option<SteeringMode>,
    /// `[[time_s, angle_deg], …]`: the Ackermann reference steer angle, linear between rows (left positive).
    #[serde(default, deserialize_with = "overturn_model::exact::option_rows")]
    angle_deg: Option<Vec<[f64; 2]>>,
    /// `[[time_s, angle_deg], …]`: the left front wheel's angle (individual mode).
    #[serde(default, deserialize_with = "overturn_model::exact::option_rows")]
    left_deg: Option<Vec<[f64; 2]>>,
    /// `[[time_s, angle_deg], …]`: the right front wheel's angle (individual mode).
    #[serde(default, deserialize_with = "overturn_model::exact::option_rows")]
    right_deg: Option<Vec<[f64; 2]>>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct BrakingBlock {
    /// `[[time_s, force_n], …]`: the total braking force demanded, N, linear between rows (a repeated time is a step).
    #[serde(deserialize_with = "overturn_model::exact::rows")]
    force_n: Vec<[f64; 2]>,
    /// The braked wheels. Default rear.
    axles: Option<Axles>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct DriveBlock {
    /// The driven wheels. Default rear.
    axles: Option<Axles>,
    /// Default open.
    differential: Option<Differential>,
    /// `[[time_s, speed_m_s], …]`: the driven wheels' circumferential speed, m/s (one of the three inputs).
    #[serde(default, deserialize_with = "overturn_model::exact::option_rows")]
    wheel_speed_m_s: Option<Vec<[f64; 2]>>,
    /// `[[time_s, slip], …]`: the driven wheels' longitudinal slip (one of the three inputs).
    #[serde(default, deserialize_with = "overturn_model::exact::option_rows")]
    slip: Option<Vec<[f64; 2]>>,
    /// `[[time_s, torque_n_m], …]`: the total drive torque, N·m (one of the three inputs).
    #[serde(default, deserialize_with = "overturn_model::exact::option_rows")]
    torque_n_m: Option<Vec<[f64; 2]>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "snake_case")]
enum LateralKind {
    LimitedCubic,
    SeedCubic,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct LateralBlock {
    /// The lateral force law. Default limited_cubic.
    model: Option<LateralKind>,
    /// Cornering stiffness per unit load, 1/rad (limited_cubic). Default the tyres', else 5.
    cornering_stiffness_per_rad: Option<f64>,
    /// `[A, B, C, D]` of the fitted cubic F_y/F_z = A + B α + C α² + D α³ (seed_cubic, α in rad).
    #[serde(default, deserialize_with = "overturn_model::exact::option")]
    coefficients: Option<[f64; 4]>,
    /// The largest slip angle of the seed_cubic fit, degrees; beyond it the force is held.
    valid_to_deg: Option<f64>,
}

impl Scenario {
    /// Parse and validate a scenario file. `what` names the file in messages.
    pub fn from_toml_str(text: &str, what: &str) -> Result<Scenario, ModelError> {
        let f: ScenarioFile = parse_toml_schema(text, what, HANDLING_SCENARIO_SCHEMA)?;
        let mut c = Checker::new();
        c.schema(&f.schema, HANDLING_SCENARIO_SCHEMA);
        let deg = std::f64::consts::PI / 180.0;
        let soil = soil(&mut c, &f);
        let zero = || PiecewiseLinear::constant(0.0);
        let steering = steering(&mut c, &f, deg);
        // [braking]
        let braking = match &f.braking {
            None => Braking {
                force: zero(),
                axles: Axles::Rear,
            },
            Some(b) => Braking {
                force: PiecewiseLinear::checked(&mut c, "braking.force_n", &b.force_n, 1.0).unwrap_or_else(zero),
                axles: b.axles.unwrap_or(Axles::Rear),
            },
        };
        // [drive]
        let drive = match &f.drive {
            None => Driveline {
                input: DriveInput::None,
                axles: Axles::Rear,
                differential: Differential::Open,
            },
            Some(d) => {
                let given: Vec<&str> = [
                    ("wheel_speed_m_s", d.wheel_speed_m_s.is_some()),
                    ("slip", d.slip.is_some()),
                    ("torque_n_m", d.torque_n_m.is_some()),
                ]
                .iter()
                .filter(|x| x.1)
                .map(|x| x.0)
                .collect();
                if given.len() > 1 {
                    c.push(
                        "drive",
                        given.join(", "),
                        "give exactly one of wheel_speed_m_s, slip, torque_n_m",
                    );
                }
                let input = if let Some(r) = &d.wheel_speed_m_s {
                    PiecewiseLinear::checked(&mut c, "drive.wheel_speed_m_s", r, 1.0)
                        .map(DriveInput::WheelSpeed)
                        .unwrap_or(DriveInput::None)
                } else if let Some(r) = &d.slip {
                    PiecewiseLinear::checked(&mut c, "drive.slip", r, 1.0)
                        .map(DriveInput::Slip)
                        .unwrap_or(DriveInput::None)
                } else if let Some(r) = &d.torque_n_m {
                    PiecewiseLinear::checked(&mut c, "drive.torque_n_m", r, 1.0)
                        .map(DriveInput::Torque)
                        .unwrap_or(DriveInput::None)
                } else {
                    DriveInput::None
                };
                Driveline {
                    input,
                    axles: d.axles.unwrap_or(Axles::Rear),
                    differential: d.differential.unwrap_or(Differential::Open),
                }
            }
        };
        // [lateral_force]
        let lateral = match &f.lateral_force {
            None => LateralForceModel::default(),
            Some(l) => match l.model.unwrap_or(LateralKind::LimitedCubic) {
                LateralKind::LimitedCubic => {
                    for (k, present) in [
                        ("coefficients", l.coefficients.is_some()),
                        ("valid_to_deg", l.valid_to_deg.is_some()),
                    ] {
                        if present {
                            c.push(
                                format!("lateral_force.{k}"),
                                "(present)",
                                "belongs to model = \"seed_cubic\"",
                            );
                        }
                    }
                    LateralForceModel::LimitedCubic {
                        cornering_stiffness: l.cornering_stiffness_per_rad,
                    }
                }
                LateralKind::SeedCubic => {
                    if l.cornering_stiffness_per_rad.is_some() {
                        c.push(
                            "lateral_force.cornering_stiffness_per_rad",
                            "(present)",
                            "belongs to model = \"limited_cubic\" (the slope of model = \"seed_cubic\" is its coefficient B)",
                        );
                    }
                    let k = l.coefficients.unwrap_or_else(|| {
                        c.push(
                            "lateral_force.coefficients",
                            "(missing)",
                            "model = \"seed_cubic\" needs [A, B, C, D]",
                        );
                        [0.0, 1.0, 0.0, 0.0]
                    });
                    let valid_to = l.valid_to_deg.unwrap_or_else(|| {
                        c.push(
                            "lateral_force.valid_to_deg",
                            "(missing)",
                            "model = \"seed_cubic\" needs the largest slip angle of its fit",
                        );
                        10.0
                    }) * deg;
                    LateralForceModel::SeedCubic {
                        coefficients: k,
                        valid_to,
                    }
                }
            },
        };
        let step_control = match f.step_control.as_deref() {
            None => StepControl::adaptive(),
            Some(name) => StepControl::from_name(name).unwrap_or_else(|| {
                c.push("step_control", format!("{name:?}"), "must be one of adaptive, fixed");
                StepControl::adaptive()
            }),
        };
        c.checkpoint()?;
        let s = Scenario {
            name: f.name.clone(),
            duration: f.duration_s,
            initial_speed: f.initial_speed_m_s,
            step: f.step_s.unwrap_or(DEFAULT_STEP),
            step_control,
            output_interval: f.output_interval_s.unwrap_or(DEFAULT_OUTPUT_INTERVAL),
            gravity: f.gravity_m_s2.unwrap_or(STANDARD_GRAVITY),
            soil,
            steering,
            braking,
            drive,
            lateral,
        };
        s.validate()?;
        Ok(s)
    }
}

// ---------------------------------------------------------------- braking tests

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct BrakingTestsFile {
    /// Must be `overturn.braking-tests.v1`.
    schema: String,
    /// Name shown in the outputs.
    name: String,
    /// Where the measurements come from (free text).
    source: Option<String>,
    /// One `[[surface]]` per surface tested (at least one).
    surface: Vec<SurfaceBlock>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SurfaceBlock {
    /// The surface's name.
    name: String,
    /// A named soil for the traction model (as `[soil] preset` of a scenario).
    soil_preset: Option<String>,
    /// Cone index, kPa (instead of a preset).
    cone_index_kpa: Option<f64>,
    /// The braked wheels. Default rear.
    braked_axles: Option<Axles>,
    /// `[[distance_m, time_s], …]`: each run's measured braking distance, m, and braking time, s (at least two runs).
    #[serde(deserialize_with = "overturn_model::exact::rows")]
    runs: Vec<[f64; 2]>,
}

impl BrakingTests {
    /// Parse and validate a braking-test file (`overturn.braking-tests.v1`).
    pub fn from_toml_str(text: &str, what: &str) -> Result<BrakingTests, ModelError> {
        let f: BrakingTestsFile = parse_toml_schema(text, what, BRAKING_TESTS_SCHEMA)?;
        let mut c = Checker::new();
        c.schema(&f.schema, BRAKING_TESTS_SCHEMA);
        if f.surface.is_empty() {
            c.push("surface", "[]", "needs at least one [[surface]]");
        }
        let mut surfaces = Vec::new();
        for (k, s) in f.surface.iter().enumerate() {
            let key = format!("surface[{k}]");
            let mut soil = match &s.soil_preset {
                Some(p) => TractionSoil::preset(p).unwrap_or_else(|| {
                    c.push(
                        format!("{key}.soil_preset"),
                        format!("{p:?}"),
                        format!("must be one of {}", TractionSoil::preset_names()),
                    );
                    TractionSoil::default_soil()
                }),
                None => TractionSoil::default_soil(),
            };
            if let Some(ci) = s.cone_index_kpa {
                if c.positive(format_args!("{key}.cone_index_kpa"), ci) {
                    soil.cone_index = ci * 1e3;
                }
            }
            if s.runs.len() < 2 {
                c.push(
                    format!("{key}.runs"),
                    s.runs.len(),
                    "needs at least two [distance_m, time_s] runs to fit",
                );
            }
            for (i, r) in s.runs.iter().enumerate() {
                let rk = format!("{key}.runs[{i}]");
                c.positive(format_args!("{rk}[0]"), r[0]);
                c.positive(format_args!("{rk}[1]"), r[1]);
            }
            surfaces.push(BrakingSurface {
                name: s.name.clone(),
                soil,
                braked: s.braked_axles.unwrap_or(Axles::Rear),
                runs: s.runs.iter().map(|r| (r[0], r[1])).collect(),
            });
        }
        c.finish()?;
        Ok(BrakingTests {
            name: f.name,
            source: f.source,
            surfaces,
        })
    }
}

/// `[soil]`.
fn soil(c: &mut Checker, f: &ScenarioFile) -> TractionSoil {
    match &f.soil {
        None => TractionSoil::default_soil(),
        Some(s) => {
            let mut soil = match &s.preset {
                Some(p) => TractionSoil::preset(p).unwrap_or_else(|| {
                    c.push(
                        "soil.preset",
                        format!("{p:?}"),
                        format!("must be one of {}", TractionSoil::preset_names()),
                    );
                    TractionSoil::default_soil()
                }),
                None => TractionSoil::default_soil(),
            };
            if let Some(ci) = s.cone_index_kpa {
                soil.cone_index = ci * 1e3;
                if s.preset.is_none() {
                    soil.name = "custom".into();
                }
            }
            if s.friction.is_some() {
                soil.friction = s.friction;
            }
            soil
        }
    }
}

/// `[steering]`.
fn steering(c: &mut Checker, f: &ScenarioFile, deg: f64) -> Steering {
    let zero = || PiecewiseLinear::constant(0.0);
    match &f.steering {
        None => Steering::Ackermann(zero()),
        Some(s) => match s.mode.unwrap_or(SteeringMode::Ackermann) {
            SteeringMode::Ackermann => {
                for (k, v) in [("left_deg", &s.left_deg), ("right_deg", &s.right_deg)] {
                    if v.is_some() {
                        c.push(
                            format!("steering.{k}"),
                            "(present)",
                            "belongs to mode = \"individual\"; Ackermann steering takes angle_deg",
                        );
                    }
                }
                match &s.angle_deg {
                    Some(rows) => Steering::Ackermann(
                        PiecewiseLinear::checked(c, "steering.angle_deg", rows, deg).unwrap_or_else(zero),
                    ),
                    None => {
                        c.push("steering.angle_deg", "(missing)", "Ackermann steering needs angle_deg");
                        Steering::Ackermann(zero())
                    }
                }
            }
            SteeringMode::Individual => {
                if s.angle_deg.is_some() {
                    c.push(
                        "steering.angle_deg",
                        "(present)",
                        "belongs to mode = \"ackermann\"; individual steering takes left_deg and right_deg",
                    );
                }
                let mut one = |k: &str, v: &Option<Vec<[f64; 2]>>| match v {
                    Some(rows) => PiecewiseLinear::checked(c, &format!("steering.{k}"), rows, deg).unwrap_or_else(zero),
                    None => {
                        c.push(
                            format!("steering.{k}"),
                            "(missing)",
                            "individual steering needs both wheels",
                        );
                        zero()
                    }
                };
                let left = one("left_deg", &s.left_deg);
                let right = one("right_deg", &s.right_deg);
                Steering::Individual { left, right }
            }
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = r#"
schema = "overturn.handling-scenario.v1"
name = "test"
duration_s = 3.0
initial_speed_m_s = 4.0
[soil]
preset = "tilled_soil"
friction = 0.55
[steering]
angle_deg = [[0.0, 0.0], [1.0, 10.0]]
[braking]
force_n = [[2.0, 0.0], [2.0, 5000.0]]
[drive]
slip = [[0.0, 0.1]]
"#;

    #[test]
    fn file_parses() {
        let s = Scenario::from_toml_str(FILE, "t.toml").unwrap();
        assert_eq!(s.soil.cone_index, 1.2e6);
        assert_eq!(s.soil.friction, Some(0.55));
        assert_eq!(s.braking_start(), Some(2.0));
        assert_eq!(s.next_breakpoint(0.5), Some(1.0));
        assert_eq!(s.next_breakpoint(1.0), Some(2.0));
        match &s.steering {
            Steering::Ackermann(a) => assert!((a.value(1.0) - 10f64.to_radians()).abs() < 1e-15),
            _ => panic!("ackermann expected"),
        }
    }

    #[test]
    fn the_step_control_is_adaptive_unless_fixed_is_asked() {
        let s = Scenario::from_toml_str(FILE, "t.toml").unwrap();
        assert_eq!(s.step_control, StepControl::adaptive());
        let fixed = FILE.replace(
            "initial_speed_m_s = 4.0",
            "initial_speed_m_s = 4.0\nstep_control = \"fixed\"",
        );
        let s = Scenario::from_toml_str(&fixed, "t.toml").unwrap();
        assert_eq!(s.step_control, StepControl::Fixed);
        let e = Scenario::from_toml_str(&fixed.replace("\"fixed\"", "\"rk45\""), "t.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("step_control") && e.contains("rk45") && e.contains("adaptive, fixed"),
            "{e}"
        );
    }

    #[test]
    fn unknown_keys_and_bad_values_are_named() {
        let e = Scenario::from_toml_str(&FILE.replace("friction = 0.55", "grip = 0.55"), "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("soil.grip") && e.contains("unknown key"), "{e}");
        let e = Scenario::from_toml_str(&FILE.replace("[[2.0, 0.0], [2.0, 5000.0]]", "[[0.0, -5.0]]"), "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("braking.force_n[0][1]") && e.contains("-5"), "{e}");
        let e = Scenario::from_toml_str(
            &FILE.replace("slip = [[0.0, 0.1]]", "slip = [[0.0, 0.1]]\ntorque_n_m = [[0.0, 1.0]]"),
            "t.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("exactly one"), "{e}");
        let e = Scenario::from_toml_str(&FILE.replace("tilled_soil", "swamp"), "t.toml")
            .unwrap_err()
            .to_string();
        assert!(e.contains("soil.preset") && e.contains("firm_soil"), "{e}");
    }
}
