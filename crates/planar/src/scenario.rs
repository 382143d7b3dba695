//! Handling scenarios in SI units and radians: the scenario, its validation
//! and the named presets. The file is read by [`Scenario::from_toml_str`].

use overturn_model::error::{Checker, ModelError};
use overturn_model::{Tractor, STANDARD_GRAVITY};
use serde::Deserialize;

use super::lateral::LateralForceModel;
use super::simulate::MAX_STEPS;
use super::table::PiecewiseLinear;
use super::terramechanics::{TractionSoil, DEFAULT_FRICTION};

/// The schema tag every handling scenario file must carry.
pub const HANDLING_SCENARIO_SCHEMA: &str = "overturn.handling-scenario.v1";

/// Default RK4 step, s (1 ms): the fixed step, or the grid of the adaptive
/// steps ([`StepControl`]).
pub const DEFAULT_STEP: f64 = 1e-3;
/// Default spacing of the output time series, s (10 ms).
pub const DEFAULT_OUTPUT_INTERVAL: f64 = 1e-2;
/// Most time-series samples a run may produce (the output interval is checked against it).
pub const MAX_SAMPLES: f64 = 1e6;
/// Largest accepted RK4 step, s: beyond it the explicit step is no longer
/// stable for the lateral tyre dynamics at walking speed.
pub const MAX_STEP: f64 = 5e-3;

/// How the RK4 integration chooses its steps (`step_control` in a scenario
/// file; docs/methods.md §9).
///
/// ```
/// use overturn_planar::StepControl;
/// assert_eq!(StepControl::adaptive().name(), "adaptive");
/// assert_eq!(StepControl::Fixed.name(), "fixed");
/// assert_eq!(StepControl::from_name("adaptive"), Some(StepControl::adaptive()));
/// assert_eq!(StepControl::from_name("rk45"), None);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepControl {
    /// Steps of `step_s` throughout (shortened only where the tyre dynamics
    /// are too stiff for them).
    Fixed,
    /// Steps of whole multiples of `step_s`, as long as the local error
    /// estimate (the embedded third-order solution against RK4's, from the
    /// slope at the step's end; where RK4 is held to `step_s` by it, a
    /// Dormand–Prince 5(4) step's) stays within `tolerance` and at most
    /// `largest_step`; a step that may hold an event, a new extreme at one of
    /// its inner `step_s` points, or a numerical failure is taken again in
    /// steps of `step_s`, so that events and extremes are found as with
    /// [`StepControl::Fixed`].
    Adaptive {
        /// Local error allowed per step, relative to `1 + |y_i|` for each
        /// state component (m/s, rad/s, m, rad).
        tolerance: f64,
        /// The longest step, s.
        largest_step: f64,
    },
}

impl StepControl {
    /// The default adaptive control (docs/validation.md §9: its tolerance
    /// chosen so that every example run stays as close to a 0.25 ms
    /// reference as 1 ms fixed steps).
    pub fn adaptive() -> Self {
        StepControl::Adaptive {
            tolerance: DEFAULT_STEP_TOLERANCE,
            largest_step: MAX_STEP,
        }
    }

    /// Snake-case name for outputs and files.
    pub fn name(&self) -> &'static str {
        match self {
            StepControl::Fixed => "fixed",
            StepControl::Adaptive { .. } => "adaptive",
        }
    }

    /// The control a file or option names: `adaptive` (the default
    /// control) or `fixed`; `None` for any other name.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "adaptive" => Some(StepControl::adaptive()),
            "fixed" => Some(StepControl::Fixed),
            _ => None,
        }
    }
}

/// The adaptive control's default tolerance ([`StepControl::adaptive`]).
pub const DEFAULT_STEP_TOLERANCE: f64 = 1e-12;

/// Which wheels a drive or brake acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axles {
    /// The rear wheels (the thesis's tractor: rear drive, rear brakes).
    Rear,
    /// All four wheels.
    All,
}

impl Axles {
    /// `rear` or `all`.
    pub fn name(self) -> &'static str {
        match self {
            Axles::Rear => "rear",
            Axles::All => "all",
        }
    }
}

/// How the two wheels of a driven axle share the drive.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Differential {
    /// Equal torque on both wheels, mean wheel speed imposed (a tractor's
    /// normal state): the wheel with less grip limits the drive.
    Open,
    /// Both wheels at the same circumferential speed (differential lock).
    Locked,
}

/// The drive input.
#[derive(Debug, Clone, PartialEq)]
pub enum DriveInput {
    /// No drive: the driven wheels roll freely (clutch disengaged).
    None,
    /// Circumferential speed `r ω` of the driven wheels (mean over an axle with
    /// an open differential), m/s; the slip `s = 1 − v/(r ω)` follows. Zero
    /// means the clutch is disengaged (the wheels roll freely).
    WheelSpeed(PiecewiseLinear),
    /// Slip of every driven wheel, dimensionless (−1 to 1).
    Slip(PiecewiseLinear),
    /// Total torque on the driven wheels, N·m, shared equally between them.
    Torque(PiecewiseLinear),
}

/// Drive: input, axles and differential.
#[derive(Debug, Clone, PartialEq)]
pub struct Driveline {
    /// The input history.
    pub input: DriveInput,
    /// Driven axles. Default rear.
    pub axles: Axles,
    /// Differential. Default open.
    pub differential: Differential,
}

/// Steering input.
#[derive(Debug, Clone, PartialEq)]
pub enum Steering {
    /// One angle, rad (+ = left): the bicycle-model angle at the front axle
    /// centre, `tan δ = L/R` with `R` the turn radius of the rear axle centre;
    /// the inner and outer wheels follow Ackermann geometry,
    /// `cot δ_in,out = cot δ ∓ t_f/(2L)`.
    Ackermann(PiecewiseLinear),
    /// Each front wheel's angle, rad (+ = left).
    Individual {
        /// Front-left wheel.
        left: PiecewiseLinear,
        /// Front-right wheel.
        right: PiecewiseLinear,
    },
}

/// Braking input.
#[derive(Debug, Clone, PartialEq)]
pub struct Braking {
    /// Total demanded braking force, N, shared equally between the braked
    /// wheels; each is limited by friction (`μ N`).
    pub force: PiecewiseLinear,
    /// Braked axles. Default rear (the thesis).
    pub axles: Axles,
}

/// A validated handling scenario, SI units and radians.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// Name shown in outputs.
    pub name: String,
    /// Simulated time, s.
    pub duration: f64,
    /// Forward speed at t = 0, m/s (the tractor starts straight, v = r = 0).
    pub initial_speed: f64,
    /// RK4 step, s: the fixed step, or the grid of the adaptive steps.
    /// Default [`DEFAULT_STEP`].
    pub step: f64,
    /// How the steps are chosen. Default [`StepControl::adaptive`].
    pub step_control: StepControl,
    /// Spacing of the output time series, s. Default [`DEFAULT_OUTPUT_INTERVAL`].
    pub output_interval: f64,
    /// Gravity, m/s². Default standard gravity.
    pub gravity: f64,
    /// The ground.
    pub soil: TractionSoil,
    /// Steering.
    pub steering: Steering,
    /// Braking.
    pub braking: Braking,
    /// Drive.
    pub drive: Driveline,
    /// Lateral force model.
    pub lateral: LateralForceModel,
}

impl Scenario {
    /// Check every value against its constraint, naming the file key. Run it
    /// again after changing fields (command-line overrides).
    pub fn validate(&self) -> Result<(), ModelError> {
        let mut c = Checker::new();
        if self.name.trim().is_empty() {
            c.push("name", "\"\"", "must not be empty");
        }
        if c.positive("duration_s", self.duration) && self.duration > 600.0 {
            c.push(
                "duration_s",
                self.duration,
                "must be at most 600 s (a manoeuvre, not a day's work)",
            );
        }
        if c.non_negative("initial_speed_m_s", self.initial_speed) && self.initial_speed > 30.0 {
            c.push(
                "initial_speed_m_s",
                self.initial_speed,
                "must be at most 30 m/s (108 km/h)",
            );
        }
        if c.positive("step_s", self.step) && !(1e-5..=MAX_STEP).contains(&self.step) {
            c.push("step_s", self.step, format!("must lie between 1e-5 s and {MAX_STEP} s"));
        } else if self.step_control == StepControl::Fixed
            && self.step > 0.0
            && self.duration > 0.0
            && (self.duration / self.step).ceil() > MAX_STEPS
        {
            // Refused before the run rather than after its first ten million steps.
            c.push(
                "step_s",
                self.step,
                format!(
                    "with duration_s = {} and fixed steps takes {} steps, more than the {MAX_STEPS} a run may take: give a longer step or a shorter duration",
                    self.duration,
                    (self.duration / self.step).ceil()
                ),
            );
        }
        if let StepControl::Adaptive {
            tolerance,
            largest_step,
        } = self.step_control
        {
            c.positive("step_control.tolerance", tolerance);
            if c.positive("step_control.largest_step_s", largest_step) && largest_step > MAX_STEP {
                c.push(
                    "step_control.largest_step_s",
                    largest_step,
                    format!("must be at most {MAX_STEP} s"),
                );
            }
        }
        if c.positive("output_interval_s", self.output_interval) {
            if self.output_interval < self.step {
                c.push(
                    "output_interval_s",
                    self.output_interval,
                    format!("must not be shorter than the step ({} s)", self.step),
                );
            } else if self.duration / self.output_interval > MAX_SAMPLES {
                c.push(
                    "output_interval_s",
                    self.output_interval,
                    format!(
                        "gives more than {MAX_SAMPLES} samples over duration_s = {}; must be at least {} s",
                        self.duration,
                        self.duration / MAX_SAMPLES
                    ),
                );
            }
        }
        c.plausible("gravity_m_s2", self.gravity, &overturn_model::plausible::GRAVITY);
        c.positive("soil.cone_index_kpa", self.soil.cone_index / 1e3);
        if let Some(mu) = self.soil.friction {
            if c.positive("soil.friction", mu) && mu > 3.0 {
                c.push("soil.friction", mu, "must be at most 3");
            }
        }
        let right_angle = 0.5 * std::f64::consts::PI;
        let check_angles = |c: &mut Checker, key: &str, f: &PiecewiseLinear| {
            for (i, p) in f.points().iter().enumerate() {
                if p.1.abs() >= right_angle {
                    c.push(
                        format!("{key}[{i}][1]"),
                        p.1.to_degrees(),
                        "steer angles must lie strictly between -90 and 90 degrees",
                    );
                }
            }
        };
        match &self.steering {
            Steering::Ackermann(a) => check_angles(&mut c, "steering.angle_deg", a),
            Steering::Individual { left, right } => {
                check_angles(&mut c, "steering.left_deg", left);
                check_angles(&mut c, "steering.right_deg", right);
            }
        }
        for (i, p) in self.braking.force.points().iter().enumerate() {
            if p.1 < 0.0 {
                c.push(
                    format!("braking.force_n[{i}][1]"),
                    p.1,
                    "a braking force must not be negative",
                );
            }
        }
        match &self.drive.input {
            DriveInput::None => {}
            DriveInput::WheelSpeed(w) => {
                for (i, p) in w.points().iter().enumerate() {
                    if !(0.0..=40.0).contains(&p.1) {
                        c.push(
                            format!("drive.wheel_speed_m_s[{i}][1]"),
                            p.1,
                            "must lie between 0 and 40 m/s (forward driving)",
                        );
                    }
                }
            }
            DriveInput::Slip(s) => {
                for (i, p) in s.points().iter().enumerate() {
                    if !(-1.0..=1.0).contains(&p.1) {
                        c.push(format!("drive.slip[{i}][1]"), p.1, "must lie between -1 and 1");
                    }
                }
            }
            DriveInput::Torque(_) => {}
        }
        match &self.lateral {
            LateralForceModel::LimitedCubic {
                cornering_stiffness: Some(k),
            } => {
                if c.positive("lateral_force.cornering_stiffness_per_rad", *k) && *k > 100.0 {
                    c.push(
                        "lateral_force.cornering_stiffness_per_rad",
                        k,
                        "must be at most 100 per rad (per unit load)",
                    );
                }
            }
            LateralForceModel::LimitedCubic { .. } => {}
            LateralForceModel::SeedCubic { coefficients, valid_to } => {
                if c.finite_vec("lateral_force.coefficients", coefficients) {
                    if coefficients[0] != 0.0 {
                        c.push(
                            "lateral_force.coefficients[0]",
                            coefficients[0],
                            "A must be 0: the odd extension of the cubic would give a lateral force without slip",
                        );
                    }
                    if coefficients[1] <= 0.0 {
                        c.push(
                            "lateral_force.coefficients[1]",
                            coefficients[1],
                            "B (the initial slope) must be positive: the lateral force must oppose the slip",
                        );
                    }
                }
                if c.positive("lateral_force.valid_to_deg", valid_to.to_degrees()) && *valid_to >= right_angle {
                    c.push(
                        "lateral_force.valid_to_deg",
                        valid_to.to_degrees(),
                        "must be below 90 degrees",
                    );
                }
            }
        }
        c.finish()
    }

    /// A preset manoeuvre for this tractor, with optional overrides.
    pub fn preset(preset: Preset, tractor: &Tractor, o: &PresetOptions) -> Scenario {
        let deg = std::f64::consts::PI / 180.0;
        let weight = tractor.mass * STANDARD_GRAVITY;
        let hold = |v: f64| PiecewiseLinear::constant(v);
        let no_brake = Braking {
            force: hold(0.0),
            axles: Axles::Rear,
        };
        let no_drive = Driveline {
            input: DriveInput::None,
            axles: Axles::Rear,
            differential: Differential::Open,
        };
        let wheel_speed = |v: f64| Driveline {
            input: DriveInput::WheelSpeed(hold(v)),
            axles: Axles::Rear,
            differential: Differential::Open,
        };
        let base = |name: String, duration: f64, u0: f64| Scenario {
            name,
            duration,
            initial_speed: u0,
            step: DEFAULT_STEP,
            step_control: StepControl::adaptive(),
            output_interval: DEFAULT_OUTPUT_INTERVAL,
            gravity: STANDARD_GRAVITY,
            soil: TractionSoil::default_soil(),
            steering: Steering::Ackermann(hold(0.0)),
            braking: no_brake.clone(),
            drive: no_drive.clone(),
            lateral: LateralForceModel::default(),
        };
        let ramp = |t0: f64, dt: f64, v: f64| PiecewiseLinear::new(vec![(t0, 0.0), (t0 + dt, v)]);
        // A preset's own steer angle is held within the steering lock: the Ackermann
        // reference angle whose inner wheel is at wheels.max_steer_angle_deg,
        // tan δ = tan δ_i / (1 + k tan δ_i) with k = t_f / (2 L). A --steer the user
        // gives is kept as given (and refused by the model if beyond the lock).
        let lock_ref = tractor.wheels().map_or(f64::INFINITY, |w| {
            let ti = w.max_steer.tan();
            (ti / (1.0 + 0.5 * w.front_track / w.wheelbase * ti)).atan()
        });
        let default_steer = |d: f64| o.steer.unwrap_or(d.min(lock_ref));
        let mut s = match preset {
            Preset::StraightAcceleration => {
                let v = o.speed.unwrap_or(4.0);
                let mut s = base(
                    format!("straight acceleration from rest to {v} m/s wheel speed"),
                    8.0,
                    0.0,
                );
                s.drive = wheel_speed(v);
                s
            }
            Preset::Braking => {
                let u0 = o.speed.unwrap_or(5.0);
                let f = o.brake_force.unwrap_or(0.35 * weight);
                // Long enough to stop: the deceleration is at most the brake
                // force over the mass, and no more than the ground gives (μg
                // times the braked axle's share of the weight, taken as half).
                // The run ends at standstill.
                let deceleration = (f / tractor.mass).min(0.5 * DEFAULT_FRICTION * STANDARD_GRAVITY);
                let t_stop = if f > 0.0 { u0 / deceleration } else { 10.0 };
                let mut s = base(
                    format!("braking from {u0} m/s with {f:.0} N applied at 0.5 s"),
                    (0.5 + 1.5 * t_stop + 1.0).min(120.0),
                    u0,
                );
                s.braking.force = PiecewiseLinear::new(vec![(0.5, 0.0), (0.5, f)]);
                s
            }
            Preset::StepSteer => {
                let u0 = o.speed.unwrap_or(5.0);
                let d = default_steer(10.0 * deg);
                let mut s = base(format!("step steer to {:.1} deg at {u0} m/s", d.to_degrees()), 6.0, u0);
                s.steering = Steering::Ackermann(ramp(1.0, 0.15, d));
                s.drive = wheel_speed(u0);
                s
            }
            Preset::JTurn => {
                let u0 = o.speed.unwrap_or(6.0);
                let d = default_steer(25.0 * deg);
                let mut s = base(format!("J-turn to {:.1} deg at {u0} m/s", d.to_degrees()), 5.0, u0);
                s.steering = Steering::Ackermann(ramp(1.0, 0.3, d));
                s.drive = wheel_speed(u0);
                s
            }
            Preset::SteadyCircle => {
                let u0 = o.speed.unwrap_or(2.0);
                let d = default_steer(20.0 * deg);
                let mut s = base(
                    format!("steady circle at {:.1} deg and {u0} m/s", d.to_degrees()),
                    20.0,
                    u0,
                );
                s.steering = Steering::Ackermann(ramp(0.0, 1.0, d));
                s.drive = wheel_speed(u0);
                s
            }
        };
        if let Some(d) = o.duration {
            s.duration = d;
        }
        s
    }

    /// Time at which braking starts (the demanded force first becomes positive).
    pub fn braking_start(&self) -> Option<f64> {
        self.braking.force.first_positive().filter(|t| *t < self.duration)
    }

    /// All breakpoint times of the inputs after `t`: the integrator lands on
    /// the next one so that every step sees smooth inputs.
    pub fn next_breakpoint(&self, t: f64) -> Option<f64> {
        let mut best: Option<f64> = None;
        let mut consider = |f: &PiecewiseLinear| {
            if let Some(b) = f.next_breakpoint(t) {
                best = Some(best.map_or(b, |x: f64| x.min(b)));
            }
        };
        match &self.steering {
            Steering::Ackermann(a) => consider(a),
            Steering::Individual { left, right } => {
                consider(left);
                consider(right);
            }
        }
        consider(&self.braking.force);
        match &self.drive.input {
            DriveInput::None => {}
            DriveInput::WheelSpeed(f) | DriveInput::Slip(f) | DriveInput::Torque(f) => consider(f),
        }
        best
    }
}

/// The named manoeuvres.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// From rest, rear wheels driven at a constant circumferential speed
    /// (default 4 m/s) for 8 s: wheel spin at the start, then the slip falls
    /// as the tractor gathers speed.
    StraightAcceleration,
    /// Straight at a speed (default 5 m/s), declutched; a braking force
    /// (default 0.35 × weight) applied as a step at 0.5 s; ends at standstill.
    Braking,
    /// At a speed (default 5 m/s) held by the drive, the steer angle ramps to
    /// its value (default 10°, at most the steering lock) in 0.15 s at t = 1 s and is held (ISO 7401 style); 6 s.
    StepSteer,
    /// At a speed (default 6 m/s) held by the drive, a fast steer to a large
    /// angle (default 25°, at most the steering lock) in 0.3 s at t = 1 s, held; 5 s. The rollover manoeuvre.
    JTurn,
    /// Steer angle ramped to its value (default 20°, at most the steering lock) over the first second,
    /// then held, at a speed (default 2 m/s) held by the drive, for 20 s.
    SteadyCircle,
}

impl Preset {
    /// Every preset.
    pub const ALL: [Preset; 5] = [
        Preset::StraightAcceleration,
        Preset::Braking,
        Preset::StepSteer,
        Preset::JTurn,
        Preset::SteadyCircle,
    ];

    /// The command-line name, e.g. `j-turn`.
    pub fn name(self) -> &'static str {
        match self {
            Preset::StraightAcceleration => "straight-acceleration",
            Preset::Braking => "braking",
            Preset::StepSteer => "step-steer",
            Preset::JTurn => "j-turn",
            Preset::SteadyCircle => "steady-circle",
        }
    }

    /// The preset with this name (`-` or `_` accepted).
    pub fn from_name(s: &str) -> Option<Preset> {
        let s = s.replace('_', "-");
        Preset::ALL.into_iter().find(|p| p.name() == s)
    }

    /// The names, for messages.
    pub fn names() -> String {
        Preset::ALL.map(|p| p.name()).join(", ")
    }
}

/// Overrides of a preset's defaults (SI units, radians). `None` keeps the default.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PresetOptions {
    /// Initial speed, m/s (for straight acceleration: the target wheel speed).
    pub speed: Option<f64>,
    /// Held steer angle, rad (Ackermann reference angle).
    pub steer: Option<f64>,
    /// Duration, s.
    pub duration: Option<f64>,
    /// Braking force, N (braking preset).
    pub brake_force: Option<f64>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn preset_names_round_trip() {
        for p in Preset::ALL {
            assert_eq!(Preset::from_name(p.name()), Some(p));
        }
        assert_eq!(Preset::from_name("j_turn"), Some(Preset::JTurn));
    }
}
