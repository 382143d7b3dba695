//! Time integration of a handling scenario: classical fourth-order
//! Runge–Kutta, with steps of its own length where the motion allows
//! ([`StepControl::Adaptive`], the default; Dormand–Prince 5(4) for those
//! where RK4's error estimate holds it to the grid) or fixed steps, written here
//! rather than taken from a library because the run must
//! - land exactly on every breakpoint of the input histories (a steer ramp's
//!   corner, a brake step), so that each step sees smooth inputs and keeps
//!   its fourth order;
//! - locate events inside a step (a wheel unloading, the tractor coming to
//!   rest, the resultant leaving the support) by re-stepping from the step's
//!   start, and restart there, because the dynamics change form at each;
//! - shorten a step where the tyre dynamics are too stiff for it (slow
//!   speeds, stiff tyres), which a fixed-step library integrator would not;
//! - read the extremes and the output samples on the grid of `step_s` under
//!   either control (docs/methods.md §9).

use nalgebra::Vector2;
use overturn_model::{OverturnLimit, Side, TipOverCriterion, Tractor};

use super::model::{Evaluation, InputValues, State, StepInputs, TyreForces, Vehicle};
use super::scenario::{Scenario, Steering, StepControl};
use super::terramechanics::TractionSoil;
use super::PlanarError;

mod dormand_prince;
mod step_control;
use step_control::{Plan, StepBounds};

/// One instant of the time series.
#[derive(Debug, Clone, PartialEq)]
pub struct HandlingSample {
    /// Time, s.
    pub t: f64,
    /// Forward velocity of the CoG in vehicle axes, m/s.
    pub u: f64,
    /// Lateral velocity of the CoG in vehicle axes, m/s (+ = left).
    pub v: f64,
    /// Yaw rate, rad/s (+ = turning left).
    pub r: f64,
    /// Ground-frame position of the CoG, m (origin at its start, X along the initial heading).
    pub x: f64,
    /// Ground-frame position of the CoG, m (Y to the initial left).
    pub y: f64,
    /// Yaw angle, rad.
    pub yaw: f64,
    /// Distance travelled by the CoG along its path, m.
    pub distance: f64,
    /// Longitudinal acceleration of the CoG, vehicle axes, m/s².
    pub a_x: f64,
    /// Lateral acceleration of the CoG, vehicle axes, m/s² (+ = towards the left).
    pub a_y: f64,
    /// Overturn margin `1 − |a_y|/a_crit` (see [`OverturnLimit::margin`]).
    pub margin: f64,
    /// Demanded braking force, N.
    pub brake_demand: f64,
    /// The four tyres, in the order of [`HandlingRun::wheel_labels`].
    pub tyres: [TyreForces; 4],
}

impl HandlingSample {
    /// Speed of the CoG, m/s.
    pub fn speed(&self) -> f64 {
        self.u.hypot(self.v)
    }

    /// Sideslip angle of the CoG, rad.
    pub fn sideslip(&self) -> f64 {
        self.v.atan2(self.u)
    }
}

/// What happened.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HandlingEventKind {
    /// Braking started (the demanded force became positive).
    BrakingStart,
    /// A wheel's normal load reached zero.
    WheelLift {
        /// Index into [`HandlingRun::wheel_labels`].
        wheel: usize,
    },
    /// A lifted wheel took load again.
    WheelLanding {
        /// Index into [`HandlingRun::wheel_labels`].
        wheel: usize,
    },
    /// The tractor begins to tip over. The planar model ends here.
    TipOver {
        /// What decided it.
        cause: TipOverCause,
    },
    /// At rest: the forward speed reached zero with the sideways speed and
    /// the yaw rate at rest too (below 0.05 m/s and 0.05 rad/s).
    Stopped,
    /// The forward speed reached zero while the tractor still slid sideways
    /// or spun: a spin-out. The planar model, whose tyre slips are taken
    /// along the forward motion, ends here; no braking distance is given.
    SpinOut,
}

/// Sideways speed below which a tractor whose forward speed reached zero is
/// at rest, m/s.
pub const REST_LATERAL_SPEED: f64 = 0.05;

/// Yaw rate below which a tractor whose forward speed reached zero is at
/// rest, rad/s (about 3°/s).
pub const REST_YAW_RATE: f64 = 0.05;

/// What decided a tip-over.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TipOverCause {
    /// With a wheel lifted, the caller's quasi-static criterion
    /// ([`TipOverCriterion`]) says the tractor overturns under the current
    /// d'Alembert tilt vector.
    Criterion,
    /// The resultant of weight and inertia force left the support of the
    /// wheels still on the ground (the planar model's rigid three-wheel
    /// support).
    Support,
    /// No distribution of the normal loads carries the tractor: two wheels
    /// unload together and the support changes under the load iteration.
    LostSupport,
}

impl TipOverCause {
    /// Snake-case name for outputs.
    pub fn name(self) -> &'static str {
        match self {
            TipOverCause::Criterion => "criterion",
            TipOverCause::Support => "support",
            TipOverCause::LostSupport => "lost_support",
        }
    }

    /// In words.
    pub fn describe(self) -> &'static str {
        match self {
            TipOverCause::Criterion => "with a wheel lifted, the quasi-static criterion says the tractor overturns",
            TipOverCause::Support => "the resultant leaves the support of the wheels on the ground",
            TipOverCause::LostSupport => "no load distribution carries the tractor (wheels unloading together)",
        }
    }
}

/// An event with its time and the state of motion then.
#[derive(Debug, Clone, PartialEq)]
pub struct HandlingEvent {
    /// Time, s (located to 1e-10 s inside its step).
    pub time: f64,
    /// What happened.
    pub kind: HandlingEventKind,
    /// Lateral acceleration then, m/s².
    pub lateral_acceleration: f64,
    /// Speed then, m/s.
    pub speed: f64,
}

impl HandlingEvent {
    /// Words for outputs; `labels` are the run's [`HandlingRun::wheel_labels`].
    pub fn describe(&self, labels: &[String; 4]) -> String {
        match self.kind {
            HandlingEventKind::BrakingStart => "braking starts".into(),
            HandlingEventKind::WheelLift { wheel } => format!("{} wheel lifts (normal load 0)", labels[wheel]),
            HandlingEventKind::WheelLanding { wheel } => format!("{} wheel back on the ground", labels[wheel]),
            HandlingEventKind::TipOver { cause } => format!("tip-over begins: {}", cause.describe()),
            HandlingEventKind::Stopped => "standstill".into(),
            HandlingEventKind::SpinOut => {
                "spin-out: the forward speed is zero while the tractor still slides or spins".into()
            }
        }
    }
}

/// Why the run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HandlingEndReason {
    /// The scenario's duration was reached.
    Completed,
    /// The tractor came to rest.
    Stopped,
    /// The forward speed reached zero while the tractor slid sideways or spun.
    SpinOut,
    /// The tractor began to tip over (the planar model cannot follow it further).
    TipOver,
}

impl HandlingEndReason {
    /// Snake-case name for outputs.
    pub fn name(self) -> &'static str {
        match self {
            HandlingEndReason::Completed => "completed",
            HandlingEndReason::Stopped => "stopped",
            HandlingEndReason::SpinOut => "spin_out",
            HandlingEndReason::TipOver => "tip_over",
        }
    }
}

/// A wheel lift with its circumstances.
#[derive(Debug, Clone, PartialEq)]
pub struct WheelLift {
    /// Time, s.
    pub time: f64,
    /// Index into [`HandlingRun::wheel_labels`].
    pub wheel: usize,
    /// Lateral acceleration then, m/s².
    pub lateral_acceleration: f64,
}

/// The start of a tip-over with its circumstances.
#[derive(Debug, Clone, PartialEq)]
pub struct TipOver {
    /// Time, s.
    pub time: f64,
    /// What decided it.
    pub cause: TipOverCause,
    /// Lateral acceleration of the CoG then, m/s².
    pub lateral_acceleration: f64,
    /// Longitudinal acceleration of the CoG then, m/s².
    pub longitudinal_acceleration: f64,
}

/// Stopping distance and time of a braking manoeuvre.
#[derive(Debug, Clone, PartialEq)]
pub struct BrakingResult {
    /// Time braking started, s.
    pub start: f64,
    /// Speed then, m/s.
    pub speed_at_start: f64,
    /// Distance travelled by the CoG from the start of braking to rest, m
    /// (`None`: not at rest by the end of the run).
    pub distance: Option<f64>,
    /// Time from the start of braking to rest, s.
    pub time: Option<f64>,
}

impl BrakingResult {
    /// Mean deceleration `v0/t`, m/s².
    pub fn mean_deceleration(&self) -> Option<f64> {
        self.time.map(|t| self.speed_at_start / t)
    }
}

/// The run's key numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Largest |a_y| over every step, m/s².
    pub max_lateral_acceleration: f64,
    /// When it occurred, s.
    pub time_of_max_lateral_acceleration: f64,
    /// Smallest overturn margin over every step.
    pub min_overturn_margin: f64,
    /// When it occurred, s.
    pub time_of_min_margin: f64,
    /// First lift of a wheel on the inside of the turn.
    pub inner_wheel_lift: Option<WheelLift>,
    /// First lift of any wheel.
    pub first_wheel_lift: Option<WheelLift>,
    /// Start of tip-over.
    pub tip_over: Option<TipOver>,
    /// Braking distance and time (scenarios with braking).
    pub braking: Option<BrakingResult>,
    /// Largest speed, m/s.
    pub max_speed: f64,
    /// Speed at the end, m/s.
    pub final_speed: f64,
    /// Distance travelled, m.
    pub distance: f64,
    /// Largest |yaw rate|, rad/s.
    pub max_yaw_rate: f64,
    /// Largest |sideslip| of the CoG while faster than 0.5 m/s, rad.
    pub max_sideslip: f64,
    /// At the end: radius of the path of the rear axle centre, `|v_rear|/|r|`, m
    /// (`None` when not turning: yaw rate below 0.001 rad/s).
    pub final_rear_axle_radius: Option<f64>,
    /// At the end: kinematic radius of the rear axle centre `L/tan δ` for the
    /// Ackermann reference angle, m.
    pub final_kinematic_radius: Option<f64>,
}

/// A finished run: time series, events and summary.
#[derive(Debug, Clone, PartialEq)]
pub struct HandlingRun {
    /// Scenario name.
    pub scenario: String,
    /// Time series at the scenario's output interval, plus every event.
    pub samples: Vec<HandlingSample>,
    /// Events in time order.
    pub events: Vec<HandlingEvent>,
    /// Why the run ended.
    pub end: HandlingEndReason,
    /// When it ended, s.
    pub end_time: f64,
    /// Key numbers.
    pub summary: Summary,
    /// The critical lateral accelerations the margin is measured against.
    pub limit: OverturnLimit,
    /// What decides a tip-over, in words: the caller's criterion, or the
    /// planar model's own three-wheel support.
    pub tip_over_rule: String,
    /// Labels of the four wheels, in the order of every per-wheel array
    /// (from [`Tractor::corners`]).
    pub wheel_labels: [String; 4],
    /// Nominal RK4 step, s (the fixed step, or the grid of the adaptive ones).
    pub step: f64,
    /// How the steps were chosen.
    pub step_control: StepControl,
    /// Number of steps taken.
    pub steps: usize,
    /// Steps of the adaptive control computed and not used: their error
    /// estimate was above the tolerance, or they were taken again in grid
    /// steps (an event, a possible extreme or a failure inside). 0 with
    /// fixed steps.
    pub rejected_steps: usize,
    /// Steps shortened below the nominal one because the tyre dynamics were
    /// too stiff for it (`λ h` above [`STABLE_DECAY_STEP`]).
    pub shortened_steps: usize,
    /// Grid steps taken in parts (halves, quarters, …) because a load solve
    /// at one of their stages failed: near the edge of grip a stage can land
    /// where the load transfer has no solution. 0 in most runs.
    pub split_steps: usize,
    /// Most load-transfer iterations any evaluation needed.
    pub max_load_iterations: usize,
    /// Model evaluations (four per step, more where events are located).
    pub evaluations: usize,
    /// Mean load-transfer iterations per evaluation.
    pub mean_load_iterations: f64,
    /// Evaluations whose load-transfer iteration stalled short of its
    /// tolerance (1e-12 of the weight) and whose closest loads were accepted
    /// (a tyre working right at its friction limit; residual at most
    /// [`LOAD_FALLBACK_TOLERANCE`](super::LOAD_FALLBACK_TOLERANCE) of the weight). 0 in most runs.
    pub approximate_load_evaluations: usize,
    /// Largest residual of those loads, as a fraction of the weight.
    pub max_load_residual: f64,
    /// Static wheel loads on level ground, N.
    pub static_loads: [f64; 4],
    /// The ground of the run.
    pub soil: TractionSoil,
    /// Tyre–ground friction used at each wheel (the soil's, else the tyre file's, else the default).
    pub friction: [f64; 4],
    /// Yaw inertia used, kg·m².
    pub yaw_inertia: f64,
    /// Defaults and estimates applied.
    pub assumptions: Vec<String>,
}

/// Run a handling scenario for a tractor, measuring the overturn margin
/// against `limit`. Tip-over is the planar model's own: the resultant leaving
/// the rigid three-wheel support after a wheel lifts (right for rigid axles;
/// for a pivoting front axle see [`simulate_with_criterion`]).
///
/// ```
/// use overturn_planar::{simulate, OverturnLimit, Preset, PresetOptions, Scenario};
/// let text = r#"
/// schema = "overturn.tractor.v1"
/// name = "box"
/// kind = "wheeled"
/// [mass]
/// total_kg = 3000.0
/// cog_m = [0.9, 0.0, 0.9]
/// [envelope]
/// length_m = 3.6
/// width_m = 2.0
/// height_m = 2.5
/// [wheels]
/// wheelbase_m = 2.2
/// front_track_m = 1.6
/// rear_track_m = 1.6
/// front_tyre = { radius_m = 0.45, width_m = 0.3 }
/// rear_tyre = { radius_m = 0.75, width_m = 0.45 }
/// "#;
/// let tractor = overturn_model::Tractor::from_toml_str(text, "box.toml").unwrap();
/// let limit = OverturnLimit::support_axis(&tractor, 9.80665).unwrap();
/// let scenario = Scenario::preset(Preset::Braking, &tractor, &PresetOptions::default());
/// let run = simulate(&tractor, &scenario, &limit).unwrap();
/// let b = run.summary.braking.unwrap();
/// assert!(b.distance.unwrap() > 0.0 && b.time.unwrap() > 0.0);
/// ```
pub fn simulate(tractor: &Tractor, scenario: &Scenario, limit: &OverturnLimit) -> Result<HandlingRun, PlanarError> {
    run(tractor, scenario, limit, None)
}

/// [`simulate`] with a quasi-static tip-over criterion: while a wheel has
/// lifted, the run ends in a tip-over where `criterion` says the tractor
/// overturns under the d'Alembert tilt vector `τ = −(a_x, a_y)/g` (see
/// [`TipOverCriterion`]), or where the planar three-wheel support gives way,
/// whichever comes first.
///
/// ```
/// # use overturn_planar::{simulate_with_criterion, OverturnLimit, Preset, PresetOptions, Scenario};
/// # let text = r#"
/// # schema = "overturn.tractor.v1"
/// # name = "box"
/// # kind = "wheeled"
/// # [mass]
/// # total_kg = 3000.0
/// # cog_m = [0.9, 0.0, 0.9]
/// # [envelope]
/// # length_m = 3.6
/// # width_m = 2.0
/// # height_m = 2.5
/// # [wheels]
/// # wheelbase_m = 2.2
/// # front_track_m = 1.6
/// # rear_track_m = 1.6
/// # front_tyre = { radius_m = 0.45, width_m = 0.3 }
/// # rear_tyre = { radius_m = 0.75, width_m = 0.45 }
/// # "#;
/// # let tractor = overturn_model::Tractor::from_toml_str(text, "box.toml").unwrap();
/// let limit = OverturnLimit::support_axis(&tractor, 9.80665).unwrap();
/// // A (made-up) criterion: overturned beyond 0.5 g of lateral tilt.
/// let criterion = |tau: nalgebra::Vector2<f64>| tau.y.abs() > 0.5;
/// let s = Scenario::preset(Preset::JTurn, &tractor, &PresetOptions::default());
/// let run = simulate_with_criterion(&tractor, &s, &limit, &criterion).unwrap();
/// assert!(run.summary.tip_over.is_none() || run.summary.first_wheel_lift.is_some());
/// ```
pub fn simulate_with_criterion(
    tractor: &Tractor,
    scenario: &Scenario,
    limit: &OverturnLimit,
    criterion: &dyn TipOverCriterion,
) -> Result<HandlingRun, PlanarError> {
    run(tractor, scenario, limit, Some(criterion))
}

fn run(
    tractor: &Tractor,
    scenario: &Scenario,
    limit: &OverturnLimit,
    criterion: Option<&dyn TipOverCriterion>,
) -> Result<HandlingRun, PlanarError> {
    scenario.validate()?;
    let veh = Vehicle::new(tractor, scenario)?;
    Integrator {
        veh: &veh,
        s: scenario,
        limit,
        criterion,
        guess: veh.static_loads,
        scratch: Evaluation::empty(),
        stats: Stats::default(),
        k4: [0.0; 7],
        trace: [([0.0; 7], 0.0, [0.0; 4]); 2],
        fifth_order: false,
        dp_error: [0.0; 7],
        start_loads: veh.static_loads,
        load_rate: None,
        first_order_stages: matches!(scenario.step_control, StepControl::Adaptive { .. }) && veh.first_order_stages(),
        sample_from: 0.0,
        locating: false,
    }
    .run()
}

/// Why a run took more than [`MAX_STEPS`] steps: the duration and the
/// nominal step alone where they ask for more (the tractor is not the
/// reason), else the tyre dynamics that shortened the steps.
fn too_many_steps(t_end: f64, h_nom: f64, shortened: usize) -> String {
    let grid_steps = (t_end / h_nom).ceil();
    if grid_steps > MAX_STEPS {
        format!(
            "the run needs more than {MAX_STEPS} steps: {t_end} s at the {h_nom} s step is up to {grid_steps} steps; give a longer step or a shorter duration"
        )
    } else {
        format!(
            "the run needs more than {MAX_STEPS} steps ({shortened} of them shortened for tyre dynamics too stiff for the {h_nom} s step): the tractor's mass and tyres do not suit the planar model at this step"
        )
    }
}

/// Largest `λ h` a step may have, with `λ` the bound of the fastest decay
/// rate of the tyre dynamics (see the model): RK4 is stable on the negative
/// real axis up to 2.785; 2.5 leaves room for the change of `λ` within the step.
pub const STABLE_DECAY_STEP: f64 = 2.5;

/// How many times a grid step that fails numerically is halved before the
/// failure ends the run (1/64 of a 1 ms step is about 16 µs).
const MAX_FAILED_STEP_HALVINGS: u32 = 6;

/// The most steps a run may take, shortened ones included (600 s at the
/// default 1 ms step are 600,000; each step costs a few microseconds).
pub const MAX_STEPS: f64 = 1e7;

/// Event location: the bracket of an event in time, s.
const EVENT_RESOLUTION: f64 = 1e-10;

/// The steps a run took, rejected (adaptive steps taken again on the grid),
/// shortened (for tyre dynamics too stiff for the grid step) and split (a
/// grid step whose load solve failed, taken in parts).
#[derive(Debug, Default, Clone, Copy)]
struct StepCounts {
    taken: usize,
    rejected: usize,
    shortened: usize,
    split: usize,
}

/// The run's events and summary as they accumulate.
struct Journal {
    events: Vec<HandlingEvent>,
    summary: Summary,
    /// Each wheel's side (which wheel is the inner one).
    sides: [Side; 4],
}

impl Journal {
    fn new(sides: [Side; 4]) -> Self {
        Journal {
            events: Vec::new(),
            summary: Summary {
                max_lateral_acceleration: 0.0,
                time_of_max_lateral_acceleration: 0.0,
                min_overturn_margin: f64::INFINITY,
                time_of_min_margin: 0.0,
                inner_wheel_lift: None,
                first_wheel_lift: None,
                tip_over: None,
                braking: None,
                max_speed: 0.0,
                final_speed: 0.0,
                distance: 0.0,
                max_yaw_rate: 0.0,
                max_sideslip: 0.0,
                final_rear_axle_radius: None,
                final_kinematic_radius: None,
            },
            sides,
        }
    }

    /// Records an event; returns how it ends the run, if it does.
    fn record(&mut self, kind: HandlingEventKind, t: f64, y: &State, e: &Evaluation) -> Option<HandlingEndReason> {
        // The forward speed's zero is a standstill only with the rest of
        // the motion at rest too.
        let kind = match kind {
            HandlingEventKind::Stopped if y[1].abs() > REST_LATERAL_SPEED || y[2].abs() > REST_YAW_RATE => {
                HandlingEventKind::SpinOut
            }
            k => k,
        };
        self.events.push(HandlingEvent {
            time: t,
            kind,
            lateral_acceleration: e.a_y,
            speed: y[0].hypot(y[1]),
        });
        match kind {
            HandlingEventKind::WheelLift { wheel } => {
                let lift = WheelLift {
                    time: t,
                    wheel,
                    lateral_acceleration: e.a_y,
                };
                if self.summary.first_wheel_lift.is_none() {
                    self.summary.first_wheel_lift = Some(lift.clone());
                }
                // Inner: on the side the lateral acceleration points to.
                let inner = if e.a_y > 0.0 { Side::Left } else { Side::Right };
                if self.summary.inner_wheel_lift.is_none() && e.a_y != 0.0 && self.sides[wheel] == inner {
                    self.summary.inner_wheel_lift = Some(lift);
                }
                None
            }
            HandlingEventKind::TipOver { cause } => {
                self.summary.tip_over = Some(TipOver {
                    time: t,
                    cause,
                    lateral_acceleration: e.a_y,
                    longitudinal_acceleration: e.a_x,
                });
                Some(HandlingEndReason::TipOver)
            }
            HandlingEventKind::Stopped => Some(HandlingEndReason::Stopped),
            HandlingEventKind::SpinOut => Some(HandlingEndReason::SpinOut),
            _ => None,
        }
    }

    /// Braking starts at `t`: its result opened, its event recorded.
    fn start_braking(&mut self, t: f64, y: &State, e: &Evaluation) {
        self.summary.braking = Some(BrakingResult {
            start: t,
            speed_at_start: y[0],
            distance: None,
            time: None,
        });
        self.record(HandlingEventKind::BrakingStart, t, y, e);
    }

    /// Records the events of one instant; the first that ends the run ends it.
    fn record_all(
        &mut self,
        end: &mut HandlingEndReason,
        kinds: &[HandlingEventKind],
        t: f64,
        y: &State,
        e: &Evaluation,
    ) {
        for &kind in kinds {
            if *end != HandlingEndReason::Completed {
                break;
            }
            if let Some(r) = self.record(kind, t, y, e) {
                *end = r;
            }
        }
    }
}

impl Summary {
    /// The extremes so far, with the state at `t`.
    fn track(&mut self, t: f64, y: &State, e: &Evaluation, limit: &OverturnLimit) {
        let ay = e.a_y.abs();
        if ay > self.max_lateral_acceleration {
            self.max_lateral_acceleration = ay;
            self.time_of_max_lateral_acceleration = t;
        }
        let m = limit.margin(e.a_y);
        if m < self.min_overturn_margin {
            self.min_overturn_margin = m;
            self.time_of_min_margin = t;
        }
        // The speed and the sideslip only where they may be a new extreme
        // (`hypot(u, v) ≤ |u| + |v|`, `|atan(v/u)| ≤ |v|/u`, each with room
        // for their rounding): the values kept are the same to the bit.
        let (u, v) = (y[0], y[1]);
        if (u.abs() + v.abs()) * (1.0 + 1e-12) >= self.max_speed {
            self.max_speed = self.max_speed.max(u.hypot(v));
        }
        self.max_yaw_rate = self.max_yaw_rate.max(y[2].abs());
        // Near standstill atan(v/u) says nothing about the handling.
        if u > 0.5 && v.abs() / u * (1.0 + 1e-12) >= self.max_sideslip {
            self.max_sideslip = self.max_sideslip.max(v.atan2(u).abs());
        }
    }
}

struct Integrator<'a> {
    veh: &'a Vehicle,
    s: &'a Scenario,
    limit: &'a OverturnLimit,
    criterion: Option<&'a dyn TipOverCriterion>,
    guess: [f64; 4],
    /// The evaluation the RK4 stages are computed into.
    scratch: Evaluation,
    stats: Stats,
    /// The last RK4 step's fourth slope (its error estimate).
    k4: State,
    /// The last RK4 step's second and third stage states (a Dormand–Prince
    /// step's third and fourth) with their lateral accelerations and
    /// four-contact loads (a look inside the step for the extremes).
    trace: [(State, f64, [f64; 4]); 2],
    /// Whether the step being taken is a Dormand–Prince one (a long step of
    /// the adaptive control where RK4 is held to the grid).
    fifth_order: bool,
    /// The last Dormand–Prince step's error weights times its first six
    /// slopes (its error estimate less the end's share).
    dp_error: State,
    /// The loads at the start of the current step.
    start_loads: [f64; 4],
    /// The loads' rate of change over the last step (adaptive steps only).
    load_rate: Option<[f64; 4]>,
    /// Whether the stages' load solves may end to first order (adaptive
    /// steps only: fixed steps keep the mapped solve; docs/methods.md §9).
    first_order_stages: bool,
    /// Step ends from this time on are samples of the time series (the next
    /// output time, or the run's end): their load solves are mapped, so that
    /// the tyre forces reported are the mapped ones.
    sample_from: f64,
    /// Whether an event is being located inside a step (its end is a sample).
    locating: bool,
}

/// The load solutions' record over a run.
#[derive(Default)]
struct Stats {
    max_iterations: usize,
    evaluations: usize,
    total_iterations: usize,
    approximate_loads: usize,
    max_load_residual: f64,
}

impl Stats {
    /// Evaluate the model at `(t, y)` into `e` from the loads `guess`, and
    /// book it (`stage`: see [`Vehicle::evaluate_into`]).
    #[allow(clippy::too_many_arguments)]
    fn eval_into(
        &mut self,
        veh: &Vehicle,
        guess: &mut [f64; 4],
        t: f64,
        y: &State,
        p: &StepInputs,
        stage: bool,
        e: &mut Evaluation,
    ) -> Result<InputValues, PlanarError> {
        if y.iter().any(|x| !x.is_finite()) {
            return Err(PlanarError::Numerical {
                time: t,
                what: "the state is no longer finite (step too large for the tyre dynamics?)".into(),
            });
        }
        let inp = veh.input_values(p, t);
        veh.evaluate_into(t, y, &inp, guess, stage, e)?;
        self.max_iterations = self.max_iterations.max(e.iterations);
        self.evaluations += 1;
        self.total_iterations += e.iterations;
        if e.load_residual > 0.0 {
            self.approximate_loads += 1;
            self.max_load_residual = self.max_load_residual.max(e.load_residual);
        }
        Ok(inp)
    }
}

/// The event indicators at one state.
#[derive(Debug, Clone, Copy)]
struct Flags {
    moving: bool,
    /// Each wheel's four-contact load is positive.
    down: [bool; 4],
    tip: Option<TipOverCause>,
}

impl Flags {
    /// `true` when [`Flags::changes`] would list an event, without building
    /// the list (checked on every step).
    fn eventful(&self, to: &Flags) -> bool {
        self.down != to.down || (self.tip.is_none() && to.tip.is_some()) || (self.moving && !to.moving)
    }

    /// The events between two states, wheel lifts and landings first (a
    /// tip-over at a wheel's lift comes after that lift).
    fn changes(&self, to: &Flags) -> Vec<HandlingEventKind> {
        let mut out = Vec::new();
        for w in 0..4 {
            match (self.down[w], to.down[w]) {
                (true, false) => out.push(HandlingEventKind::WheelLift { wheel: w }),
                (false, true) => out.push(HandlingEventKind::WheelLanding { wheel: w }),
                _ => {}
            }
        }
        if let (None, Some(cause)) = (self.tip, to.tip) {
            out.push(HandlingEventKind::TipOver { cause });
        }
        if self.moving && !to.moving {
            out.push(HandlingEventKind::Stopped);
        }
        out
    }
}

/// A partial step: reached (with the indicators at its end), or not because
/// its loads gave way, or because the load solution failed.
// A short-lived stack value returned once per trial step; boxing the large
// variant would allocate on every step of the hot loop.
#[allow(clippy::large_enum_variant)]
enum Trial {
    Reached(StepEnd, Flags),
    Unresolved,
    Failed(PlanarError),
}

/// The end of a step: time, state, evaluation and inputs there, and its events.
struct StepEnd {
    t: f64,
    y: State,
    e: Evaluation,
    inp: InputValues,
    events: Vec<HandlingEventKind>,
}

impl Integrator<'_> {
    fn eval(&mut self, t: f64, y: &State, p: &StepInputs) -> Result<(Evaluation, InputValues), PlanarError> {
        let mut e = Evaluation::empty();
        let inp = self.eval_into(t, y, p, &mut e)?;
        Ok((e, inp))
    }

    /// An RK4 stage: its slope, `None` where its loads were unresolved.
    fn stage(&mut self, t: f64, y: &State, p: &StepInputs) -> Result<Option<State>, PlanarError> {
        let e = &mut self.scratch;
        self.stats
            .eval_into(self.veh, &mut self.guess, t, y, p, self.first_order_stages, e)?;
        Ok(e.resolved.then_some(e.deriv))
    }

    fn eval_into(&mut self, t: f64, y: &State, p: &StepInputs, e: &mut Evaluation) -> Result<InputValues, PlanarError> {
        self.stats.eval_into(self.veh, &mut self.guess, t, y, p, false, e)
    }

    /// One RK4 step of length `h` from `(t, y)` with the known first slope
    /// `k1`; `false` with it when a stage's loads were unresolved (the step
    /// crosses a tip-over and its result must not be used).
    fn rk4(&mut self, t: f64, y: &State, h: f64, p: &StepInputs, k1: &State) -> Result<(State, bool), PlanarError> {
        let add = |a: &State, k: &State, f: f64| -> State {
            let mut o = *a;
            for i in 0..7 {
                o[i] += f * k[i];
            }
            o
        };
        // With a load rate (adaptive steps), the stages half a step on start
        // from the loads extrapolated to their time: the load solve needs
        // fewer Newton steps than from the loads half a step before.
        let start_loads = self.start_loads;
        let ahead = |from: &[f64; 4], rate: &[f64; 4]| -> [f64; 4] {
            std::array::from_fn(|i| (from[i] + 0.5 * h * rate[i]).max(0.0))
        };
        if let Some(rate) = &self.load_rate {
            self.guess = ahead(&start_loads, rate);
        }
        let y2 = add(y, k1, 0.5 * h);
        let Some(k2) = self.stage(t + 0.5 * h, &y2, p)? else {
            return Ok((*y, false));
        };
        self.trace[0] = (y2, self.scratch.a_y, self.scratch.loads.four);
        let y3 = add(y, &k2, 0.5 * h);
        let Some(k3) = self.stage(t + 0.5 * h, &y3, p)? else {
            return Ok((*y, false));
        };
        self.trace[1] = (y3, self.scratch.a_y, self.scratch.loads.four);
        if let Some(rate) = &self.load_rate {
            self.guess = ahead(&self.guess, rate);
        }
        let Some(k4) = self.stage(t + h, &add(y, &k3, h), p)? else {
            return Ok((*y, false));
        };
        self.k4 = k4;
        let mut o = *y;
        for i in 0..7 {
            o[i] += h / 6.0 * (k1[i] + 2.0 * (k2[i] + k3[i]) + k4[i]);
        }
        Ok((o, true))
    }

    /// The event indicators of a state.
    fn flags(&self, y: &State, e: &Evaluation) -> Flags {
        let tip = if !e.resolved {
            Some(TipOverCause::LostSupport)
        } else if !e.loads.feasible {
            Some(TipOverCause::Support)
        } else if e.loads.lifted.is_some()
            && self.criterion.is_some_and(|c| {
                // The d'Alembert tilt vector of the statics (docs/conventions.md).
                let tau = -Vector2::new(e.a_x, e.a_y) / self.veh.g;
                c.overturned(tau)
            })
        {
            Some(TipOverCause::Criterion)
        } else {
            None
        };
        Flags {
            moving: y[0] > 0.0,
            down: std::array::from_fn(|w| e.loads.four[w] > 0.0),
            tip,
        }
    }

    fn sample(&self, t: f64, y: &State, e: &Evaluation, inp: &InputValues) -> HandlingSample {
        HandlingSample {
            t,
            u: y[0],
            v: y[1],
            r: y[2],
            x: y[3],
            y: y[4],
            yaw: y[5],
            distance: y[6],
            a_x: e.a_x,
            a_y: e.a_y,
            margin: self.limit.margin(e.a_y),
            brake_demand: inp.brake,
            tyres: e.tyres,
        }
    }

    /// The partial step of length `theta·h` from `(t, y)`, evaluated at its end.
    ///
    /// Where the stages' load solves start from extrapolated loads (adaptive
    /// steps) and the step fails or gives way, it is taken again from the
    /// loads the fixed steps start from: near a friction limit or a lift the
    /// solve's outcome depends on its start, and the extrapolation must not
    /// make a run fail or tip over where the fixed steps would not.
    #[allow(clippy::too_many_arguments)]
    fn try_step(&mut self, t: f64, y: &State, h: f64, theta: f64, p: &StepInputs, k1: &State) -> Trial {
        let guess = self.guess;
        let trial = self.try_step_from(t, y, h, theta, p, k1);
        if matches!(trial, Trial::Reached(..)) || self.load_rate.is_none() {
            return trial;
        }
        let rate = self.load_rate.take();
        self.guess = guess;
        let again = self.try_step_from(t, y, h, theta, p, k1);
        self.load_rate = rate;
        again
    }

    #[allow(clippy::too_many_arguments)]
    fn try_step_from(&mut self, t: f64, y: &State, h: f64, theta: f64, p: &StepInputs, k1: &State) -> Trial {
        let t1 = t + theta * h;
        let step = if self.fifth_order {
            self.dp5(t, y, theta * h, p, k1)
        } else {
            self.rk4(t, y, theta * h, p, k1)
        };
        let y1 = match step {
            Ok((y1, true)) => y1,
            Ok((_, false)) => return Trial::Unresolved,
            Err(e) => return Trial::Failed(e),
        };
        // A step's end that is no sample may end its load solve to first
        // order as the stages do (docs/methods.md §9).
        let first_order = self.first_order_stages && !self.locating && t1 < self.sample_from;
        // The end's evaluation is written in place (an evaluation is large).
        let mut end = StepEnd {
            t: t1,
            y: y1,
            e: Evaluation::empty(),
            inp: InputValues::default(),
            events: Vec::new(),
        };
        match self
            .stats
            .eval_into(self.veh, &mut self.guess, t1, &y1, p, first_order, &mut end.e)
        {
            Ok(inp1) if end.e.resolved => {
                end.inp = inp1;
                let flags = self.flags(&end.y, &end.e);
                Trial::Reached(end, flags)
            }
            Ok(_) => Trial::Unresolved,
            Err(e) => Trial::Failed(e),
        }
    }

    /// [`Integrator::step`], and where it fails numerically (a load solve
    /// at a stage's state finds no loads), the same step in halves, then in
    /// quarters, down to 1/64 of it (`MAX_FAILED_STEP_HALVINGS`): near the edge
    /// of grip a stage half a step on can land where the load transfer has
    /// no solution while the path itself has one. The step and the end it
    /// reached; the failure where the shortest part fails too.
    #[allow(clippy::too_many_arguments)]
    fn step_or_part(
        &mut self,
        t: f64,
        y: &State,
        e: &Evaluation,
        inp: &InputValues,
        f0: &Flags,
        t1: f64,
        p: &StepInputs,
    ) -> Result<(StepEnd, f64), PlanarError> {
        // Grid steps are RK4's, as with fixed steps.
        self.fifth_order = false;
        let guess = self.guess;
        let mut part = t1;
        let mut halvings = 0;
        loop {
            match self.step(t, y, e, inp, f0, part, p) {
                Err(PlanarError::Numerical { .. }) if halvings < MAX_FAILED_STEP_HALVINGS => {
                    self.guess = guess;
                    part = t + 0.5 * (part - t);
                    halvings += 1;
                }
                result => return result.map(|end| (end, part)),
            }
        }
    }

    /// Step from `(t, y)` (evaluated as `e`, indicators `f0`) to `t1`; where
    /// an event happens inside the step, stop at its first one instead, found
    /// by bisection on the step fraction, re-stepping from the step's start
    /// (one RK4 step of length θh is a fourth-order approximation of the
    /// solution at t + θh). A step whose loads become unresolved ends at the
    /// last resolved fraction with a tip-over; a numerical failure inside the
    /// step is an error only where no event comes before it.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        t: f64,
        y: &State,
        e: &Evaluation,
        inp: &InputValues,
        f0: &Flags,
        t1: f64,
        p: &StepInputs,
    ) -> Result<StepEnd, PlanarError> {
        let h = t1 - t;
        let k1 = e.deriv;
        let quiet = |trial: &Trial| matches!(trial, Trial::Reached(_, f) if !f0.eventful(f));
        let full = self.try_step(t, y, h, 1.0, p, &k1);
        if quiet(&full) {
            if let Trial::Reached(end, _) = full {
                return Ok(end);
            }
        }
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let mut at_hi = full;
        // The located end is a sample: its trials are mapped.
        let first_order_end = self.first_order_stages && !self.locating && t + h < self.sample_from;
        let locating = std::mem::replace(&mut self.locating, true);
        if first_order_end && matches!(at_hi, Trial::Reached(..)) {
            at_hi = self.try_step(t, y, h, 1.0, p, &k1);
        }
        while (hi - lo) * h > EVENT_RESOLUTION {
            let mid = 0.5 * (lo + hi);
            let trial = self.try_step(t, y, h, mid, p, &k1);
            if quiet(&trial) {
                lo = mid;
            } else {
                hi = mid;
                at_hi = trial;
            }
        }
        let located = self.locate_end(t, y, e, inp, f0, h, p, &k1, lo, at_hi);
        self.locating = locating;
        located
    }

    /// The end of a step from `(t, y)` whose event lies within
    /// `EVENT_RESOLUTION` after the fraction `lo`, `at_hi` the trial just
    /// past it ([`Integrator::step`]).
    #[allow(clippy::too_many_arguments)]
    fn locate_end(
        &mut self,
        t: f64,
        y: &State,
        e: &Evaluation,
        inp: &InputValues,
        f0: &Flags,
        h: f64,
        p: &StepInputs,
        k1: &State,
        lo: f64,
        at_hi: Trial,
    ) -> Result<StepEnd, PlanarError> {
        match at_hi {
            Trial::Reached(mut end, f) => {
                end.events = f0.changes(&f);
                Ok(end)
            }
            Trial::Failed(err) => Err(err),
            Trial::Unresolved => {
                // The loads give way within 1e-10 s after `lo`: the tip-over
                // starts there, in the last state the model can represent.
                let mut end = match (lo > 0.0).then(|| self.try_step(t, y, h, lo, p, k1)) {
                    Some(Trial::Reached(end, _)) => end,
                    _ => StepEnd {
                        t,
                        y: *y,
                        e: e.clone(),
                        inp: *inp,
                        events: Vec::new(),
                    },
                };
                end.events = f0.changes(&self.flags(&end.y, &end.e));
                if !end
                    .events
                    .iter()
                    .any(|k| matches!(k, HandlingEventKind::TipOver { .. }))
                {
                    end.events.push(HandlingEventKind::TipOver {
                        cause: TipOverCause::LostSupport,
                    });
                }
                Ok(end)
            }
        }
    }

    fn run(mut self) -> Result<HandlingRun, PlanarError> {
        let s = self.s;
        let veh = self.veh;
        let t_end = s.duration;
        let h_nom = s.step;
        let mut t = 0.0;
        let mut y: State = [s.initial_speed, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let mut p = veh.step_inputs(s, t);
        let (mut e, mut inp) = self.eval(t, &y, &p)?;
        let mut samples = vec![self.sample(t, &y, &e, &inp)];
        let mut log = Journal::new(veh.layout.side);
        let braking_start = s.braking_start();
        let mut braking_start_distance = 0.0;
        let mut end = HandlingEndReason::Completed;
        let mut counts = StepCounts::default();
        let mut next_output = s.output_interval;

        log.summary.track(t, &y, &e, self.limit);

        // Braking from t = 0.
        if braking_start == Some(0.0) {
            log.start_braking(t, &y, &e);
        }
        if let Some(cause) = self.flags(&y, &e).tip {
            log.record_all(&mut end, &[HandlingEventKind::TipOver { cause }], t, &y, &e);
        }

        // Steps are counted from the last breakpoint (or event), so that time
        // does not drift by round-off and a breakpoint is never missed by 1e-16 s.
        let mut anchor = 0.0;
        let mut k_steps = 0u64;
        // The adaptive control (docs/methods.md §9): its tolerance and its
        // longest step in grid intervals; the next step it asks for; grid
        // steps still to take before it may ask again; steps not used.
        let control = match s.step_control {
            StepControl::Fixed => None,
            StepControl::Adaptive {
                tolerance,
                largest_step,
            } => Some((
                tolerance,
                ((largest_step / h_nom) * (1.0 + 1e-9)).floor().max(1.0) as u64,
            )),
        };
        let mut plan = Plan::default();
        while end == HandlingEndReason::Completed && t < t_end {
            let bounds = StepBounds {
                anchor,
                k_steps,
                h: h_nom,
                breakpoint: s.next_breakpoint(t),
                end: t_end,
                next_output,
            };
            self.sample_from = (next_output - 1e-9 * h_nom).min(t_end);
            let rate = veh.decay_rate_bound(&y, &inp, &e);
            let long = match (control, plan.nominal_left) {
                (Some((tolerance, n_max)), 0) => self
                    .long_step(&bounds, t, &y, &inp, &e, rate, plan.n.min(n_max))
                    .map(|(n, t1, at_bp)| (tolerance, n_max, n, t1, at_bp)),
                _ => None,
            };
            let (next, at_breakpoint, advance);
            if let Some((tolerance, n_max, n, t1, at_bp)) = long {
                let guess = self.guess;
                let Some(end) = self.long_trial(
                    &mut plan,
                    &bounds,
                    (t, &y, &e, &p),
                    t1,
                    n,
                    (tolerance, n_max),
                    &log.summary,
                ) else {
                    counts.rejected += 1;
                    self.guess = guess;
                    continue;
                };
                (next, at_breakpoint, advance) = (end, at_bp, n);
            } else {
                let (mut t1, mut at_bp) = bounds.end_of(1);
                // Stiff tyre dynamics (slow, stiff tyres): take the step in parts
                // short enough for the explicit step to stay stable; the nominal
                // grid resumes once the part reaches it.
                let parts = (rate * (t1 - t) / STABLE_DECAY_STEP).ceil();
                let shortened = parts > 1.0;
                if shortened {
                    t1 = t + (t1 - t) / parts.min(1e6);
                    at_bp = false;
                    counts.shortened += 1;
                }
                let f0 = self.flags(&y, &e);
                self.start_loads = e.loads.active;
                let (step_end, part) = self.step_or_part(t, &y, &e, &inp, &f0, t1, &p)?;
                let shortened = shortened || part < t1;
                if part < t1 {
                    (t1, at_bp) = (part, false);
                    counts.split += 1;
                }
                let reached = step_end.t >= t1;
                if let Some((tolerance, n_max)) = control {
                    if !shortened && reached && step_end.events.is_empty() {
                        let err = self.error_norm::<false>(&y, &step_end, t1 - t, tolerance);
                        plan.after_grid_step(err, n_max);
                    }
                }
                advance = u64::from(!shortened && reached);
                plan.nominal_left = plan.nominal_left.saturating_sub(advance);
                at_breakpoint = at_bp && reached;
                next = step_end;
            }
            let event_here = !next.events.is_empty();
            counts.taken += 1;
            if counts.taken as f64 > MAX_STEPS {
                return Err(PlanarError::Numerical {
                    time: t,
                    what: too_many_steps(t_end, h_nom, counts.shortened),
                });
            }
            k_steps += advance;
            if at_breakpoint || event_here {
                anchor = next.t;
                k_steps = 0;
            }
            if event_here {
                // The dynamics change form at an event: the control starts
                // again from one grid step.
                plan = Plan::default();
            }
            if control.is_some() {
                // The loads' rate over the step, for the next step's first guesses
                // (none across an event or an input's breakpoint).
                self.load_rate = (!event_here && !at_breakpoint && next.t > t)
                    .then(|| std::array::from_fn(|i| (next.e.loads.active[i] - e.loads.active[i]) / (next.t - t)));
            }
            t = next.t;
            y = next.y;
            e = next.e;
            inp = next.inp;
            log.record_all(&mut end, &next.events, t, &y, &e);
            if end == HandlingEndReason::Completed && at_breakpoint {
                // New input pieces; an input step may itself trigger events here.
                p = veh.step_inputs(s, t);
                let (er, ir) = self.eval(t, &y, &p)?;
                if er.resolved {
                    let kinds = self.flags(&y, &e).changes(&self.flags(&y, &er));
                    e = er;
                    inp = ir;
                    log.record_all(&mut end, &kinds, t, &y, &e);
                } else {
                    let kinds = [HandlingEventKind::TipOver {
                        cause: TipOverCause::LostSupport,
                    }];
                    log.record_all(&mut end, &kinds, t, &y, &e);
                }
                if end == HandlingEndReason::Completed && braking_start == Some(t) {
                    braking_start_distance = y[6];
                    log.start_braking(t, &y, &e);
                }
            }
            if let (Some(b), HandlingEndReason::Stopped) = (&mut log.summary.braking, end) {
                b.time = Some(t - b.start);
            }
            log.summary.track(t, &y, &e, self.limit);
            if event_here || t >= next_output - 1e-9 * h_nom || end != HandlingEndReason::Completed || t >= t_end {
                samples.push(self.sample(t, &y, &e, &inp));
                while next_output <= t + 1e-9 * h_nom {
                    next_output += s.output_interval;
                }
            }
        }
        if let Some(b) = &mut log.summary.braking {
            if b.time.is_some() {
                b.distance = Some(y[6] - braking_start_distance);
            }
        }
        Ok(self.finish(log, samples, end, t, &y, counts))
    }

    /// The run's result from its journal, samples and last state: the final
    /// speed, distance and radii, and the counts.
    fn finish(
        self,
        mut log: Journal,
        samples: Vec<HandlingSample>,
        end: HandlingEndReason,
        t: f64,
        y: &State,
        counts: StepCounts,
    ) -> HandlingRun {
        let (s, veh) = (self.s, self.veh);
        log.summary.final_speed = y[0].hypot(y[1]);
        log.summary.distance = y[6];
        // Turning: a yaw rate above 0.001 rad/s (a radius below about a kilometre).
        if y[2].abs() > 1e-3 {
            let rear = (y[0] + y[2] * veh.cog.y).hypot(y[1] - y[2] * veh.cog.x);
            log.summary.final_rear_axle_radius = Some(rear / y[2].abs());
        }
        if let Steering::Ackermann(a) = &s.steering {
            let d = a.value(t);
            if d.abs() > 1e-9 {
                log.summary.final_kinematic_radius = Some(veh.wheelbase / d.tan().abs());
            }
        }
        if log.summary.min_overturn_margin == f64::INFINITY {
            log.summary.min_overturn_margin = 1.0;
        }
        HandlingRun {
            scenario: s.name.clone(),
            samples,
            events: log.events,
            end,
            end_time: t,
            summary: log.summary,
            limit: self.limit.clone(),
            tip_over_rule: match self.criterion {
                Some(c) => format!(
                    "{}, while a wheel has lifted; else the planar model's rigid three-wheel support",
                    c.describe()
                ),
                None => "the planar model's rigid three-wheel support after a wheel lifts".into(),
            },
            wheel_labels: veh.layout.labels.clone(),
            step: s.step,
            step_control: s.step_control,
            steps: counts.taken,
            rejected_steps: counts.rejected,
            shortened_steps: counts.shortened,
            split_steps: counts.split,
            max_load_iterations: self.stats.max_iterations,
            evaluations: self.stats.evaluations,
            mean_load_iterations: self.stats.total_iterations as f64 / self.stats.evaluations.max(1) as f64,
            approximate_load_evaluations: self.stats.approximate_loads,
            max_load_residual: self.stats.max_load_residual,
            static_loads: veh.static_loads,
            soil: s.soil.clone(),
            friction: veh.friction,
            yaw_inertia: veh.izz,
            assumptions: veh.assumptions.clone(),
        }
    }
}
