//! The force–deflection simulation: contact-point equations in flexibility
//! form, second-order Adams–Bashforth with variable step, the energy balance
//! at every step, and the events of an overturn.
//!
//! The integrator is our own because the contact characteristics change line
//! (elastic, plastic, recovery, contact made or lost) at almost every step
//! after impact, and damping and friction use values of the previous step
//! (Chisholm 1979, §5.2): a one-evaluation-per-step method is what the model
//! needs, and an adaptive Runge–Kutta would only refine its step at every
//! discontinuity. Its step is Chisholm's (fixed) or, by default, chosen at
//! every step from the step's error estimate, its energy balance, the
//! contacts' stiffness and friction and the approach of the points off the
//! ground, never shorter than Chisholm's (docs/methods.md §10).

use nalgebra::Vector2;
use overturn_model::rollplane::PointKind;
use overturn_model::STANDARD_GRAVITY;

use super::characteristic::{Characteristic, CharacteristicState, Line, LINE_TOLERANCE};
use super::friction::FrictionLaw;
use super::terrain::TerrainProfile;
use super::{body_axes, point_velocity, roll_moment, ContactPointModel, RollPlaneError, RollPlaneModel};

/// Integration and output settings.
///
/// ```
/// let s = overturn_rollplane::SimulationSettings::seed();
/// assert_eq!(s.step_before_impact, 1e-3);
/// assert_eq!(s.step_after_impact, 5e-4);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulationSettings {
    /// `impact.step_before`: step before the first impact, s, in (0, 0.01].
    /// Default 1 ms (Chisholm 1979, §5.3).
    pub step_before_impact: f64,
    /// `impact.step_after`: step from the approach of the first impact on, s,
    /// in (0, 0.01]. Default 0.5 ms (Chisholm 1979, §5.3).
    pub step_after_impact: f64,
    /// `impact.duration`: longest simulated time, s, in (0, 600]. Default 8.
    pub duration: f64,
    /// `impact.output_interval`: interval of the recorded time series, s,
    /// positive; `None` records none (fastest). Default 0.01.
    pub output_interval: Option<f64>,
    /// The tractor is at rest when its CoG moves slower than this, m/s. Default 0.05.
    pub rest_speed: f64,
    /// … and it rolls slower than this, rad/s. Default 0.05.
    pub rest_roll_rate: f64,
    /// … for this long, s. Default 0.3.
    pub rest_time: f64,
    /// `impact.gravity`: gravity, m/s², positive. Default 9.80665.
    pub gravity: f64,
    /// `integration.step_control`: Chisholm's fixed steps, or steps of
    /// their own length where the motion allows (docs/methods.md §10).
    /// Default [`StepControl::adaptive`].
    pub step_control: StepControl,
    /// Scale of the model's own lengths — the approach distance of 0.1 m at
    /// which the step after impact begins, the 0.25 m crater, the 2 cm idle
    /// margin, the 10 µm of the energy balance's allowance: 1 at full size,
    /// 1/n for a 1:n scale model ([`crate::ImpactScenario::froude_scaled`]).
    pub length_scale: f64,
}

/// How the force–deflection integration chooses its steps.
///
/// ```
/// use overturn_rollplane::{SimulationSettings, StepControl};
/// assert_eq!(SimulationSettings::seed().step_control, StepControl::Fixed);
/// assert_eq!(SimulationSettings::default().step_control, StepControl::adaptive());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepControl {
    /// The step before the first impact, then the step after it (Chisholm
    /// 1979, §5.3), every step.
    Fixed,
    /// Those steps are the shortest: a step is longer where the local error
    /// estimate of the Adams–Bashforth step (the predictor against the
    /// trapezoidal rule on the same derivatives) stays within `tolerance`,
    /// the contacts' and the friction's stiffness let the explicit step
    /// follow them, and no point that is off the ground can reach it within
    /// the step; never longer than `largest_step`.
    Adaptive {
        /// Local error allowed per step: metres of CoG position (the roll
        /// times 1 m), and this divided by 0.1 s in m/s of velocity.
        tolerance: f64,
        /// Change of the energy balance error allowed in a step, as a
        /// fraction of the work the contacts do in it (plus that fraction of
        /// the weight times 10 µm).
        energy_tolerance: f64,
        /// The longest step, s.
        largest_step: f64,
    },
}

impl StepControl {
    /// The default adaptive control: 1 µm a step, a step's balance change
    /// 1e-4 of its contact work, steps up to 20 ms (docs/validation.md §10:
    /// chosen so that every example whose ROPS energy converges at Chisholm's
    /// steps keeps it within 0.5 %).
    pub fn adaptive() -> Self {
        StepControl::Adaptive {
            tolerance: 1e-6,
            energy_tolerance: 1e-4,
            largest_step: 0.02,
        }
    }

    /// The same control with its tolerance, energy tolerance and longest
    /// step multiplied by these factors (fixed steps have none).
    pub fn scaled(self, tolerance_factor: f64, energy_factor: f64, step_factor: f64) -> Self {
        match self {
            StepControl::Fixed => StepControl::Fixed,
            StepControl::Adaptive {
                tolerance,
                energy_tolerance,
                largest_step,
            } => StepControl::Adaptive {
                tolerance: tolerance * tolerance_factor,
                energy_tolerance: energy_tolerance * energy_factor,
                largest_step: largest_step * step_factor,
            },
        }
    }

    /// `fixed` or `adaptive`, as the scenario file's `integration.step_control`
    /// names it.
    pub fn name(&self) -> &'static str {
        match self {
            StepControl::Fixed => "fixed",
            StepControl::Adaptive { .. } => "adaptive",
        }
    }
}

impl SimulationSettings {
    /// The steps of Chisholm 1979 (1 ms before the first impact, 0.5 ms
    /// after), fixed.
    pub fn seed() -> Self {
        SimulationSettings {
            step_before_impact: 1e-3,
            step_after_impact: 5e-4,
            duration: 8.0,
            output_interval: Some(0.01),
            rest_speed: 0.05,
            rest_roll_rate: 0.05,
            rest_time: 0.3,
            gravity: STANDARD_GRAVITY,
            step_control: StepControl::Fixed,
            length_scale: 1.0,
        }
    }

    /// The same with both steps divided by `f` (for convergence checks);
    /// an adaptive control's longest step too, its tolerance by `f³` (the
    /// local error of a step of `h` is of order `h³`) and its energy
    /// tolerance by `f²` (that error against the work of a step, of order `h`).
    pub fn refined(self, f: f64) -> Self {
        SimulationSettings {
            step_before_impact: self.step_before_impact / f,
            step_after_impact: self.step_after_impact / f,
            step_control: self.step_control.scaled(1.0 / (f * f * f), 1.0 / (f * f), 1.0 / f),
            ..self
        }
    }
}

/// Chisholm's steps under the adaptive step control.
impl Default for SimulationSettings {
    fn default() -> Self {
        SimulationSettings {
            step_control: StepControl::adaptive(),
            ..Self::seed()
        }
    }
}

/// Initial state of the body, ground axes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState {
    /// CoG position `(X, Z)`, m.
    pub position: Vector2<f64>,
    /// Roll angle, rad (positive towards +X).
    pub roll: f64,
    /// CoG velocity, m/s.
    pub velocity: Vector2<f64>,
    /// Roll rate, rad/s.
    pub roll_rate: f64,
    /// Nominal forward speed of the tractor (out of the plane), m/s, for the tyre slip angle.
    pub forward_speed: f64,
}

/// What happened, and when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ImpactEventKind {
    /// First contact of a point that was not touching the ground at the start.
    FirstImpact {
        /// Index of the point.
        point: usize,
    },
    /// First contact of a ROPS point.
    FirstRopsContact {
        /// Index of the point.
        point: usize,
    },
    /// The roll angle passed `k · 180°` for the first time.
    HalfRoll {
        /// Number of half-rolls completed.
        k: u32,
    },
    /// The tractor came to rest.
    Rest,
}

/// An event with its time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpactEvent {
    /// Time, s.
    pub time: f64,
    /// What happened.
    pub kind: ImpactEventKind,
}

/// Why the run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImpactEndReason {
    /// The tractor came to rest.
    Rest,
    /// The duration was reached.
    Duration,
}

/// One point of the recorded time series.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpactSample {
    /// Time, s.
    pub time: f64,
    /// CoG position `(X, Z)`, m.
    pub position: [f64; 2],
    /// Roll angle, rad.
    pub roll: f64,
    /// CoG velocity, m/s.
    pub velocity: [f64; 2],
    /// Roll rate, rad/s.
    pub roll_rate: f64,
    /// Kinetic energy, J.
    pub kinetic: f64,
    /// Potential energy above the lowest terrain vertex, J.
    pub potential: f64,
    /// Work absorbed at all contacts so far, J.
    pub absorbed: f64,
    /// Energy balance error `E + W − E₀`, J.
    pub error: f64,
    /// ROPS structural work so far (both corners), J.
    pub rops_energy: f64,
    /// Per point: ground position of the (deflected) point, m.
    pub point_position: Vec<[f64; 2]>,
    /// Per point: force of the ground on the body in ground axes, N.
    pub point_force: Vec<[f64; 2]>,
    /// Per point: compression `[lateral, vertical]` of its characteristics, m.
    pub compression: Vec<[f64; 2]>,
    /// Per point: compressive force `[lateral, vertical]` on its characteristics, N.
    pub compressive_force: Vec<[f64; 2]>,
}

/// Results for one contact point.
#[derive(Debug, Clone, PartialEq)]
pub struct PointResult {
    /// Name.
    pub name: String,
    /// Kind.
    pub kind: PointKind,
    /// Peak normal force from the ground, N.
    pub peak_normal_force: f64,
    /// Peak magnitude of the ground force (normal and friction), N.
    pub peak_force: f64,
    /// Peak compression of the lateral characteristic, m.
    pub peak_lateral_deflection: f64,
    /// Peak compression of the vertical characteristic, m.
    pub peak_vertical_deflection: f64,
    /// Peak magnitude of the deflection vector, m.
    pub peak_deflection: f64,
    /// Permanent set at the end `[lateral, vertical]`, m.
    pub permanent_set: [f64; 2],
    /// Peak penetration into the soil, m.
    pub peak_soil_penetration: f64,
    /// Work absorbed by the lateral characteristic, J.
    pub energy_lateral: f64,
    /// Work absorbed by the vertical characteristic, J.
    pub energy_vertical: f64,
    /// Work absorbed by the soil under the point, J.
    pub energy_soil: f64,
    /// Work dissipated by friction at the point, J.
    pub energy_friction: f64,
    /// Sum of the four, J.
    pub energy_total: f64,
    /// Time of the first contact, s (`None`: never touched; 0 when touching at the start).
    pub first_contact: Option<f64>,
    /// The peak deflection in a direction went past the last breakpoint of
    /// its characteristic, where the last line is extrapolated: the result
    /// there rests on data the characteristic does not give.
    pub beyond_characteristic: bool,
}

/// The energy balance of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnergySummary {
    /// Kinetic + potential energy at the start, with the elastic energy of
    /// the initial deflections, J.
    pub initial: f64,
    /// Kinetic energy at the end, J.
    pub final_kinetic: f64,
    /// Potential energy at the end, J.
    pub final_potential: f64,
    /// Work absorbed at the contacts (dissipated and still stored), J.
    pub absorbed: f64,
    /// Largest `|E + W − E₀|` during the run, J.
    pub max_error: f64,
    /// `max_error / absorbed` (`None` when nothing was absorbed).
    pub error_fraction: Option<f64>,
}

impl EnergySummary {
    /// The balance of a run from its energies, J (`error_fraction` from the
    /// largest error and the work absorbed).
    pub fn new(initial: f64, final_kinetic: f64, final_potential: f64, absorbed: f64, max_error: f64) -> Self {
        EnergySummary {
            initial,
            final_kinetic,
            final_potential,
            absorbed,
            max_error,
            error_fraction: (absorbed > 0.0).then(|| max_error / absorbed),
        }
    }
}

/// What both roll-plane models report of a run: how and when it ended, its
/// events, the rolls and the energy balance.
#[derive(Debug, Clone, PartialEq)]
pub struct RollOutcome {
    /// Why the run ended.
    pub end: ImpactEndReason,
    /// Simulated time, s.
    pub end_time: f64,
    /// Events in time order (first impact, first ROPS contact, half-rolls, rest).
    pub events: Vec<ImpactEvent>,
    /// Completed half-rolls (the roll angle passed k·180° either way).
    pub half_rolls: u32,
    /// Half-rolls completed when the ROPS first touched the ground.
    pub half_rolls_at_first_rops_contact: Option<u32>,
    /// `Some(true)` when no further half-roll followed the first ROPS impact;
    /// `None` when the ROPS never touched the ground.
    pub stops_after_first_rops_impact: Option<bool>,
    /// The roll angle of largest magnitude, rad (negative: the body rolled
    /// the other way).
    pub max_roll: f64,
    /// Roll angle at the end, rad.
    pub final_roll: f64,
    /// Energy balance.
    pub energy: EnergySummary,
}

impl RollOutcome {
    /// Time of the first event of a kind, if it happened.
    pub fn time_of(&self, f: impl Fn(&ImpactEventKind) -> bool) -> Option<f64> {
        self.events.iter().find(|e| f(&e.kind)).map(|e| e.time)
    }
}

/// The result of a force–deflection run.
#[derive(Debug, Clone, PartialEq)]
pub struct RollPlaneRun {
    /// How it ended, the rolls and the energy balance.
    pub outcome: RollOutcome,
    /// Number of steps.
    pub steps: usize,
    /// Per contact point.
    pub points: Vec<PointResult>,
    /// Recorded time series (empty when `output_interval` is `None`).
    pub samples: Vec<ImpactSample>,
    /// Largest structural work absorbed by the ROPS points together at any time, J
    /// (for a single impact: the energy at peak deflection, as in the static test).
    pub rops_energy: f64,
    /// Structural work of the ROPS points at the end (after elastic recovery), J.
    pub rops_energy_final: f64,
    /// Largest deflection of a ROPS point, m.
    pub rops_peak_deflection: f64,
    /// CoG position at the end `(X, Z)`, m.
    pub final_position: [f64; 2],
    /// Steps at which friction was reduced to keep a contact solvable, and
    /// contacts solved by the bisection fallback (diagnostics).
    pub friction_limited: usize,
    /// Contacts whose line iteration did not settle and were solved by bisection.
    pub bisection_fallbacks: usize,
    /// Contact steps at which friction was stiffer than the explicit step can
    /// follow (`F_n · dμ/dv · h` above the point's effective mass): a sign to
    /// use smaller steps or a larger full-slip velocity. At the fixed steps
    /// only: under the adaptive control such friction is implicit.
    pub stiff_friction_steps: usize,
    /// Contact steps at which the contact was stiffer than the step resolves
    /// (`ω h > 0.5`, ω from the normal stiffness on the body's effective mass
    /// at the point): a sign to use smaller steps.
    pub stiff_contact_steps: usize,
    /// Steps used before and after the first impact, s (the shortest under
    /// the adaptive step control).
    pub steps_used: [f64; 2],
    /// The step control the run used.
    pub step_control: StepControl,
}

/// State of one contact point between steps.
#[derive(Debug, Clone)]
struct PointState {
    lat: CharacteristicState,
    vert: CharacteristicState,
    soil: CharacteristicState,
    /// Compression of the lateral and vertical characteristics, m.
    xi: [f64; 2],
    /// Soil compression, m.
    w: f64,
    in_contact: bool,
    /// Soil, outward normal and tangent of the surface under the point.
    soil_index: usize,
    normal: Vector2<f64>,
    tangent: Vector2<f64>,
    /// Crater: where the point last loaded the soil.
    crater: Option<Vector2<f64>>,
    /// Signed friction coefficient (F_t = μ F_n along the tangent).
    mu: f64,
    /// Its steady value at the previous step.
    mu_target: f64,
    fn_: f64,
    ft: f64,
    /// Compressive forces on the characteristics, N.
    p: [f64; 2],
    position: Vector2<f64>,
    force: Vector2<f64>,
    // Accumulated results.
    work: [f64; 4],
    peak_fn: f64,
    peak_force: f64,
    peak_xi: [f64; 2],
    peak_delta: f64,
    peak_w: f64,
    first_contact: Option<f64>,
    /// Unloaded and fully recovered: nothing changes until it nears the ground.
    idle: bool,
    /// Lower bound of the distance to the ground while idle, m.
    clearance: f64,
    /// The step at which this contact's stiffness or friction outruns the
    /// explicit step (the stiff-step diagnostics' thresholds), s; infinite
    /// when unloaded.
    step_limit: f64,
    /// `|∂μ/∂v|` of this step's friction coefficient against the sliding
    /// velocity, s/m (0 when unloaded), and the roll moment arm of a push
    /// along the tangent: the friction's damper for the implicit step.
    friction_slope: f64,
    arm: f64,
}

impl PointState {
    fn new() -> Self {
        PointState {
            lat: CharacteristicState::default(),
            vert: CharacteristicState::default(),
            soil: CharacteristicState::default(),
            xi: [0.0; 2],
            w: 0.0,
            in_contact: false,
            soil_index: 0,
            normal: Vector2::new(0.0, 1.0),
            tangent: Vector2::new(1.0, 0.0),
            crater: None,
            mu: 0.0,
            mu_target: 0.0,
            fn_: 0.0,
            ft: 0.0,
            p: [0.0; 2],
            position: Vector2::zeros(),
            force: Vector2::zeros(),
            work: [0.0; 4],
            peak_fn: 0.0,
            peak_force: 0.0,
            peak_xi: [0.0; 2],
            peak_delta: 0.0,
            peak_w: 0.0,
            first_contact: None,
            idle: false,
            clearance: 0.0,
            step_limit: f64::INFINITY,
            friction_slope: 0.0,
            arm: 0.0,
        }
    }
}

/// Pose of the body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RollPose {
    /// CoG `(X, Z)`, m.
    pub g: Vector2<f64>,
    /// Roll, rad.
    pub theta: f64,
}

/// A pose with its body axes computed once per step.
#[derive(Debug, Clone, Copy)]
struct Frame {
    g: Vector2<f64>,
    theta: f64,
    ea: Vector2<f64>,
    eb: Vector2<f64>,
}

impl Frame {
    fn new(p: &RollPose) -> Self {
        let (ea, eb) = body_axes(p.theta);
        Frame {
            g: p.g,
            theta: p.theta,
            ea,
            eb,
        }
    }

    fn ground(&self, b: &Vector2<f64>) -> Vector2<f64> {
        self.g + self.ea * b.x + self.eb * b.y
    }
}

/// Distance from the ground at which a point that was clear at the start
/// switches the integration to the step after impact, m.
const APPROACH_DISTANCE: f64 = 0.1;

/// Margin on the clearance of an idle point before it is examined again, m.
const IDLE_MARGIN: f64 = 0.02;

/// Crater size, m: a point that touches down again within this distance of
/// where it last loaded the soil finds the soil already compacted.
const CRATER_SIZE: f64 = 0.25;

/// Line iterations before the bisection fallback (Chisholm 1979, Appendix A(g) allows ten).
const MAX_LINE_ITERATIONS: usize = 10;

/// The contact-point solver: everything a point needs besides its own state.
pub(crate) struct ContactSolver<'a> {
    pub model: &'a RollPlaneModel,
    pub terrain: &'a TerrainProfile,
    pub soils: Vec<Characteristic>,
    pub forward_speed: f64,
    /// Per point: how far it can move per radian of roll, plus a metre for
    /// its deflection (`|base| + 1`), for the idle points' clearance bound.
    pub reach: Vec<f64>,
    /// Keep each loaded point's step limit (`PointState::step_limit`) for
    /// the adaptive step control.
    pub step_limits: bool,
    /// Friction implicit in the step (`Stepper::advance`) at the points
    /// where the explicit step would chatter (`IMPLICIT_FROM`), which are
    /// then not counted as stiffer than the step.
    pub implicit_friction: bool,
    /// [`SimulationSettings::length_scale`].
    pub length_scale: f64,
}

/// Outcome of solving one point.
struct Solved {
    la: Line,
    lb: Line,
    ls: Line,
    xi: [f64; 2],
    w: f64,
    fn_: f64,
    mu: f64,
    /// Stiffnesses of the three lines (lateral, vertical, soil), N/m.
    stiffness: [f64; 3],
    friction_limited: bool,
    bisection: bool,
}

/// The element data of one step: damped offset and flexibility of a characteristic's line.
#[inline]
fn element(c: &Characteristic, st: &CharacteristicState, line: Line, xi_b: f64, dt: f64) -> (f64, f64, f64, f64, f64) {
    let l = c.line(st, line);
    let (off, flex) = c.damped(&l, xi_b, dt);
    // An unloaded damped element creeps back towards its line geometrically;
    // end the creep once it is below a nanometre (and before denormal numbers).
    let off = if !c.rigid && (off - l.xi_f0).abs() < 1e-9 {
        l.xi_f0
    } else {
        off
    };
    (off, flex, l.lo, l.hi, l.stiffness)
}

/// Compression on a damped characteristic carrying compressive force `p`:
/// the line whose range contains the resulting compression.
fn compression_for_force(c: &Characteristic, st: &CharacteristicState, xi_b: f64, dt: f64, p: f64) -> (Line, f64) {
    if c.rigid {
        return (Line::Loading(0), 0.0);
    }
    let mut line = Line::Tension;
    loop {
        let (off, flex, _lo, hi, _) = element(c, st, line, xi_b, dt);
        let xi = off + flex * p;
        if xi <= hi + LINE_TOLERANCE {
            return (line, xi);
        }
        match c.line_above(st, line) {
            Some(l) => line = l,
            None => return (line, xi),
        }
    }
}

impl<'a> ContactSolver<'a> {
    pub(crate) fn new(model: &'a RollPlaneModel, terrain: &'a TerrainProfile, forward_speed: f64) -> Self {
        ContactSolver {
            model,
            terrain,
            soils: terrain.soils.iter().map(|s| Characteristic::new(&s.normal)).collect(),
            forward_speed,
            reach: model.points.iter().map(|p| p.base.norm() + 1.0).collect(),
            step_limits: false,
            implicit_friction: false,
            length_scale: 1.0,
        }
    }

    fn friction_law(&self, p: &ContactPointModel, soil: usize) -> (FrictionLaw, f64) {
        let s = &self.terrain.soils[soil];
        match p.kind {
            PointKind::Tyre => (
                FrictionLaw::TyreSlip {
                    cornering_stiffness: self.model.tyre.cornering_stiffness,
                    relaxation_length: self.model.tyre.relaxation_length,
                    forward_speed: self.forward_speed,
                    smoothing_velocity: s.full_slip_velocity,
                },
                s.tyre_friction,
            ),
            PointKind::TyreSide => (
                FrictionLaw::Sliding {
                    full_slip_velocity: s.full_slip_velocity,
                },
                s.tyre_friction,
            ),
            _ => (
                FrictionLaw::Sliding {
                    full_slip_velocity: s.full_slip_velocity,
                },
                s.friction,
            ),
        }
    }

    /// Deflection in body axes from the compressions.
    fn delta(p: &ContactPointModel, xi: [f64; 2]) -> Vector2<f64> {
        Vector2::new(p.lateral_sign * xi[0], p.vertical_sign * xi[1])
    }

    /// Solve one point at `pose` (Chisholm 1979, eqs 9–14 with 21–22), `dt` being the
    /// time since the previous solution (for the damping rates). Returns the
    /// work increments and updates the state.
    #[allow(clippy::too_many_arguments)]
    fn solve_point(
        &self,
        i: usize,
        st: &mut PointState,
        now: &Frame,
        before: &Frame,
        moved: (f64, f64),
        velocity: &Vector2<f64>,
        omega: f64,
        dt: f64,
        time: f64,
        diagnostics: &mut [usize; 4],
    ) -> Result<bool, RollPlaneError> {
        // An idle point far from the ground stays idle: its clearance can only
        // have shrunk by the distance it moved (a cheap bound, no terrain search:
        // the CoG's displacement and the roll's, both of the step, computed
        // once per step). Its position is not stored (`Run::position`).
        if st.idle {
            st.clearance -= moved.0 + moved.1 * self.reach[i];
            if st.clearance > IDLE_MARGIN * self.length_scale {
                return Ok(false);
            }
        }
        let p = &self.model.points[i];
        let (ea, eb) = (now.ea, now.eb);
        let base = p.base;
        let estimate = now.ground(&(base + Self::delta(p, st.xi)));
        let loc = self.terrain.locate(&estimate);
        let soil_c = &self.soils[loc.soil];
        // Old values for the work increments (Chisholm 1979, Appendix A(h): the previous
        // tangential position is recomputed against the current surface).
        let old_xi = st.xi;
        let old_p = st.p;
        let old_w = st.w;
        let old_fn = st.fn_;
        let old_ft = st.ft;
        let old_pos = before.ground(&(base + Self::delta(p, old_xi)));
        let old_u = (old_pos - loc.surface).dot(&loc.t);

        // Fresh soil unless the point lands back in its own crater, or is
        // still below the undisturbed surface, ploughing its crater along.
        let newly = !st.in_contact;
        if newly {
            let same = st
                .crater
                .is_some_and(|c| (c - loc.surface).norm() < CRATER_SIZE * self.length_scale);
            if !same && loc.distance > 0.0 {
                st.soil = CharacteristicState::default();
                st.w = 0.0;
            }
            st.soil.line = soil_c.line_containing(&st.soil, st.w);
        }
        let (n, t) = (loc.n, loc.t);
        let (na, nb, ta, tb) = (n.dot(&ea), n.dot(&eb), t.dot(&ea), t.dot(&eb));
        let gap0 = (now.ground(&base) - loc.surface).dot(&n);
        // Friction for a new contact: the steady value at the present sliding velocity.
        let (law, mu_max) = self.friction_law(p, loc.soil);
        let r_est = estimate - now.g;
        let v_slide = point_velocity(velocity, omega, &r_est).dot(&t);
        // μ is not iterated with this step's forces (Chisholm 1979, eq 9): it follows
        // the sliding velocity at this step, which the integrator gave before
        // any force of the step is known, through its build-up lag.
        let (target, slope) = law.steady_with_slope(v_slide, mu_max);
        let (mu_in, weight) = if newly {
            match p.kind {
                PointKind::Tyre => (0.0, 0.0),
                _ => (target, 1.0),
            }
        } else {
            law.next_with_weight(st.mu, st.mu_target, target, v_slide, dt)
        };
        st.mu_target = target;
        // Friction acts on the body like a damper of F_n·dμ/dv; beyond
        // c·h ≈ m_t (m_t the body's effective mass for a push along the
        // surface at the point) the explicit step cannot follow it and μ
        // chatters from step to step. Count such steps for the user.
        let mut step_limit = f64::INFINITY;
        let q = Vector2::new(r_est.y, -r_est.x).dot(&t);
        let m_t = 1.0 / (1.0 / self.model.mass + q * q / self.model.roll_inertia);
        if old_fn > 0.0 && dt < 1.0 {
            let c = old_fn * law.max_slope(mu_max);
            if c * dt > m_t && !self.implicit_friction {
                diagnostics[2] += 1;
            }
            if self.step_limits {
                step_limit = FRICTION_FRACTION * m_t / c;
            }
        }
        let sol = self.solve_lines(p, st, soil_c, [na, nb, ta, tb], gap0, mu_in, old_xi, old_w, dt);
        let sol = match sol {
            Some(s) => s,
            None => {
                return Err(RollPlaneError::Numerical {
                    time,
                    what: format!(
                        "contact point {} meets the ground with no flexibility (a rigid point on a rigid soil)",
                        p.name
                    ),
                })
            }
        };
        if sol.friction_limited {
            diagnostics[0] += 1;
        }
        if sol.bisection {
            diagnostics[1] += 1;
        }
        // A contact stiffer than the step resolves (ω h > 0.5 for the normal
        // stiffness on the body's effective mass at the point) is counted.
        if sol.fn_ > 0.0 && dt < 1.0 {
            // The stiffnesses of the lines the solve ended on (before the commit).
            let flex = |c: &Characteristic, k: f64| if c.rigid { 0.0 } else { 1.0 / k };
            let d = na * na * flex(&p.lateral, sol.stiffness[0])
                + nb * nb * flex(&p.vertical, sol.stiffness[1])
                + flex(soil_c, sol.stiffness[2]);
            let q = roll_moment(&r_est, &n);
            let m_n = 1.0 / (1.0 / self.model.mass + q * q / self.model.roll_inertia);
            if d > 0.0 && dt * dt > 0.25 * m_n * d {
                diagnostics[3] += 1;
            }
            if d > 0.0 && self.step_limits {
                step_limit = step_limit.min(CONTACT_FRACTION * 0.5 * (m_n * d).sqrt());
            }
        }
        st.step_limit = if sol.fn_ > 0.0 { step_limit } else { f64::INFINITY };
        // The damper of the implicit step (`implicit_friction_velocity`):
        // where the explicit step would chatter, at half its stability bound
        // (the step held at the shortest, a light body); none where μ was
        // limited or the point solved frictionless.
        let damper = sol.fn_ * slope * weight;
        st.friction_slope = if self.implicit_friction && sol.mu == mu_in && damper * dt > IMPLICIT_FROM * m_t {
            slope * weight
        } else {
            0.0
        };
        st.arm = roll_moment(&r_est, &t);
        // Commit the lines (advance the plastic maxima).
        p.lateral.commit(&mut st.lat, sol.la, sol.xi[0]);
        p.vertical.commit(&mut st.vert, sol.lb, sol.xi[1]);
        let in_contact = sol.fn_ > 0.0;
        let fn_ = sol.fn_;
        let ft = sol.mu * fn_;
        let ca = na + sol.mu * ta;
        let cb = nb + sol.mu * tb;
        st.xi = sol.xi;
        st.p = [p.lateral_sign * fn_ * ca, p.vertical_sign * fn_ * cb];
        if in_contact {
            soil_c.commit(&mut st.soil, sol.ls, sol.w);
            st.w = sol.w;
            st.crater = Some(loc.surface);
            if st.first_contact.is_none() {
                st.first_contact = Some(time);
            }
        } else {
            st.w = st.soil.xi_set;
        }
        st.in_contact = in_contact;
        st.soil_index = loc.soil;
        st.normal = n;
        st.tangent = t;
        st.fn_ = fn_;
        st.ft = ft;
        st.position = now.ground(&(base + Self::delta(p, st.xi)));
        st.force = n * fn_ + t * ft;
        let u = (st.position - loc.surface).dot(&t);

        // Work of the contact force on the deflecting elements (trapezoidal, Chisholm 1979, Appendix A(h)).
        st.work[0] += 0.5 * (st.p[0] + old_p[0]) * (st.xi[0] - old_xi[0]);
        st.work[1] += 0.5 * (st.p[1] + old_p[1]) * (st.xi[1] - old_xi[1]);
        if in_contact || old_fn > 0.0 {
            st.work[2] += 0.5 * (fn_ + old_fn) * (st.w - old_w);
            st.work[3] -= 0.5 * (ft + old_ft) * (u - old_u);
        }
        // Peaks.
        st.peak_fn = st.peak_fn.max(fn_);
        st.peak_force = st.peak_force.max(st.force.norm());
        st.peak_xi[0] = st.peak_xi[0].max(st.xi[0]);
        st.peak_xi[1] = st.peak_xi[1].max(st.xi[1]);
        st.peak_delta = st.peak_delta.max((st.xi[0] * st.xi[0] + st.xi[1] * st.xi[1]).sqrt());
        st.peak_w = st.peak_w.max(st.w);

        // The sliding velocity is the rigid-body velocity of the point (Chisholm
        // 1979, Appendix A(b): not the deflecting point's own velocity, which would feed the
        // deflection rate back into the force).
        st.mu = if in_contact { mu_in } else { 0.0 };
        // Idle once unloaded and back on its unloaded lines (the damped creep ended).
        let at_rest = |c: &Characteristic, cs: &CharacteristicState, x: f64| c.rigid || x == c.line(cs, cs.line).xi_f0;
        st.idle = !in_contact
            && at_rest(&p.lateral, &st.lat, st.xi[0])
            && at_rest(&p.vertical, &st.vert, st.xi[1])
            && loc.distance > 0.0;
        st.clearance = loc.distance;
        Ok(true)
    }

    /// The line iteration of Chisholm 1979, Figs 5 and 7: solve eq 14 with the
    /// current lines, move each element whose compression left its line to
    /// the neighbouring line, repeat; after ten tries, bisection on F_v.
    #[allow(clippy::too_many_arguments)]
    fn solve_lines(
        &self,
        p: &ContactPointModel,
        st: &PointState,
        soil: &Characteristic,
        dirs: [f64; 4],
        gap0: f64,
        mu_in: f64,
        xi_b: [f64; 2],
        w_b: f64,
        dt: f64,
    ) -> Option<Solved> {
        let [na, nb, ta, tb] = dirs;
        let (sa, sb) = (p.lateral_sign, p.vertical_sign);
        let mut la = st.lat.line;
        let mut lb = st.vert.line;
        let mut ls = st.soil.line;
        let mut mu = mu_in;
        let mut friction_limited = false;
        // Each element's line data, recomputed only where the line changed.
        let mut ea = element(&p.lateral, &st.lat, la, xi_b[0], dt);
        let mut eb = element(&p.vertical, &st.vert, lb, xi_b[1], dt);
        let mut es = element(soil, &st.soil, ls, w_b, dt);
        for _ in 0..MAX_LINE_ITERATIONS {
            let (offa, ka, loa, hia, _) = ea;
            let (offb, kb, lob, hib, _) = eb;
            let (offs, ks, los, his, _) = es;
            let d0 = ka * na * na + kb * nb * nb + ks;
            if d0 <= 0.0 {
                return None;
            }
            // Friction must not make the normal compliance negative (a friction
            // paradox of the fixed-μ assumption): limit μ for this step.
            let x = ka * na * ta + kb * nb * tb;
            if mu * x < -0.5 * d0 {
                mu = -0.5 * d0 / x;
                friction_limited = true;
            }
            let ca = na + mu * ta;
            let cb = nb + mu * tb;
            let denom = d0 + mu * x;
            let num = gap0 + na * sa * offa + nb * sb * offb + offs;
            let fn_ = (-num / denom).max(0.0);
            // Compressive forces on the elements and their compressions.
            let pa = sa * fn_ * ca;
            let pb = sb * fn_ * cb;
            let xa = offa + ka * pa;
            let xb = offb + kb * pb;
            let xs = if fn_ > 0.0 { offs + ks * fn_ } else { st.soil.xi_set };
            let lines = [la, lb, ls];
            let mut settled = true;
            if !p.lateral.rigid {
                if xa > hia + LINE_TOLERANCE {
                    if let Some(l) = p.lateral.line_above(&st.lat, la) {
                        la = l;
                        settled = false;
                    }
                } else if xa < loa - LINE_TOLERANCE {
                    if let Some(l) = p.lateral.line_below(&st.lat, la) {
                        la = l;
                        settled = false;
                    }
                }
            }
            if !p.vertical.rigid {
                if xb > hib + LINE_TOLERANCE {
                    if let Some(l) = p.vertical.line_above(&st.vert, lb) {
                        lb = l;
                        settled = false;
                    }
                } else if xb < lob - LINE_TOLERANCE {
                    if let Some(l) = p.vertical.line_below(&st.vert, lb) {
                        lb = l;
                        settled = false;
                    }
                }
            }
            if fn_ > 0.0 && !soil.rigid {
                if xs > his + LINE_TOLERANCE {
                    if let Some(l) = soil.line_above(&st.soil, ls) {
                        ls = l;
                        settled = false;
                    }
                } else if xs < los - LINE_TOLERANCE {
                    if let Some(l) = soil.line_below(&st.soil, ls) {
                        ls = l;
                        settled = false;
                    }
                }
            }
            if settled {
                return Some(Solved {
                    la,
                    lb,
                    ls,
                    xi: [xa, xb],
                    w: xs,
                    fn_,
                    mu,
                    stiffness: [ea.4, eb.4, es.4],
                    friction_limited,
                    bisection: false,
                });
            }
            if la != lines[0] {
                ea = element(&p.lateral, &st.lat, la, xi_b[0], dt);
            }
            if lb != lines[1] {
                eb = element(&p.vertical, &st.vert, lb, xi_b[1], dt);
            }
            if ls != lines[2] {
                es = element(soil, &st.soil, ls, w_b, dt);
            }
        }
        // Bisection on the normal force with each element's exact inverse
        // (frictionless for this step, so that the gap is monotonic in F_v).
        let mu = 0.0;
        let gap = |fn_: f64| -> (f64, Line, Line, Line, f64, f64, f64) {
            let (la, xa) = compression_for_force(&p.lateral, &st.lat, xi_b[0], dt, sa * fn_ * na);
            let (lb, xb) = compression_for_force(&p.vertical, &st.vert, xi_b[1], dt, sb * fn_ * nb);
            let (ls, xs) = compression_for_force(soil, &st.soil, w_b, dt, fn_);
            (gap0 + na * sa * xa + nb * sb * xb + xs, la, lb, ls, xa, xb, xs)
        };
        let stiffness = |g: &(f64, Line, Line, Line, f64, f64, f64), ls: Line| {
            [
                p.lateral.line(&st.lat, g.1).stiffness,
                p.vertical.line(&st.vert, g.2).stiffness,
                soil.line(&st.soil, ls).stiffness,
            ]
        };
        let g0 = gap(0.0);
        if g0.0 >= 0.0 {
            return Some(Solved {
                la: g0.1,
                lb: g0.2,
                ls: st.soil.line,
                xi: [g0.4, g0.5],
                w: st.soil.xi_set,
                fn_: 0.0,
                mu,
                stiffness: stiffness(&g0, st.soil.line),
                friction_limited,
                bisection: true,
            });
        }
        let mut lo = 0.0;
        let mut hi = 1.0;
        while gap(hi).0 < 0.0 {
            hi *= 4.0;
            if hi > 1e13 {
                return None;
            }
        }
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if gap(mid).0 < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let g = gap(hi);
        Some(Solved {
            la: g.1,
            lb: g.2,
            ls: g.3,
            xi: [g.4, g.5],
            w: g.6,
            fn_: hi,
            mu,
            stiffness: stiffness(&g, g.3),
            friction_limited,
            bisection: true,
        })
    }
}

/// The damping matrix of the contacts' friction in the body's coordinates
/// `(X, Z, θ)`: `Σ F_n |∂μ/∂v| jᵀj` over the loaded points, `j = (t_X, t_Z,
/// arm)` the sliding velocity's gradient; `None` where no point's friction
/// follows its velocity (all sliding at full friction, or none loaded).
fn friction_damping(points: &[PointState]) -> Option<[[f64; 3]; 3]> {
    let mut c = [[0.0; 3]; 3];
    let mut any = false;
    for st in points.iter().filter(|st| st.fn_ > 0.0 && st.friction_slope > 0.0) {
        let k = st.fn_ * st.friction_slope;
        let j = [st.tangent.x, st.tangent.y, st.arm];
        for (a, row) in c.iter_mut().enumerate() {
            for (b, x) in row.iter_mut().enumerate() {
                *x += k * j[a] * j[b];
            }
        }
        any = true;
    }
    any.then_some(c)
}

/// The velocity step with the friction implicit (docs/methods.md §10).
///
/// Friction that follows the sliding velocity is a damper `C` of `F_n·dμ/dv`
/// on the body; explicit, its lag chatters past `h·C ≈ M`, which on a light
/// body happens at Chisholm's shortest step (a 6 kg model: μ between ±μ_max
/// from step to step). For the points past half that bound
/// (`IMPLICIT_FROM`) the damper's linear part acts on the step's own
/// velocity change (backward Euler) and the rest of the forces stay
/// Adams–Bashforth:
/// `(M + hC)Δv = h F_n + c (F_n − F_{n−1}) + c C (v_n − v_{n−1})`,
/// `c = h²/(2h_{n−1})`, the last term taking the damper out of the
/// extrapolation. A pure damper then decays as `1/(1 + h C/M)` at any step,
/// a sticking point creeps at the speed its force over `C` allows, and
/// without friction in its sloped range the step is Adams–Bashforth's.
#[allow(clippy::too_many_arguments)]
fn implicit_friction_velocity(
    m: &RollPlaneModel,
    c: &[[f64; 3]; 3],
    h: f64,
    ab2: f64,
    y: &State,
    f: &State,
    f_prev: &State,
    y_new: &mut State,
) -> bool {
    let mass = [m.mass, m.mass, m.roll_inertia];
    let mut a = *c;
    let mut rhs = [0.0; 3];
    for k in 0..3 {
        for j in 0..3 {
            a[k][j] *= h;
            rhs[k] += ab2 * c[k][j] * (f[j] - f_prev[j]);
        }
        a[k][k] += mass[k];
        rhs[k] += mass[k] * (y_new[3 + k] - y[3 + k]);
    }
    match overturn_numerics::solve(
        &a,
        &rhs,
        overturn_numerics::Pivoting::InOrder,
        overturn_numerics::RowFactor::Quotient,
    ) {
        Some(dv) => {
            for k in 0..3 {
                y_new[3 + k] = y[3 + k] + dv[k];
            }
            true
        }
        None => false,
    }
}

/// Mechanical energy `(kinetic, potential)` of the body.
/// The most kinetic energy a run that does not diverge can have: what it
/// starts with (kinetic, potential above the lowest terrain point, elastic),
/// doubled, plus the weight times the farthest contact point's distance from
/// the CoG (a margin for sinking into soil and for a start at rest, whose
/// available energy is zero). The contacts only take energy out, so a run
/// beyond it is a numerical divergence (a step too long for the contacts'
/// stiffness against the mass), and ends before its events grow without bound.
fn kinetic_energy_bound(m: &RollPlaneModel, g: f64, start: (f64, f64), elastic: f64) -> f64 {
    let reach = m.points.iter().map(|p| p.base.norm()).fold(0.0, f64::max);
    2.0 * (start.0 + start.1.max(0.0) + elastic.abs()) + m.mass * g * reach
}

fn energies(m: &RollPlaneModel, g: f64, datum: f64, pose: &RollPose, v: &Vector2<f64>, omega: f64) -> (f64, f64) {
    (
        0.5 * m.mass * v.norm_squared() + 0.5 * m.roll_inertia * omega * omega,
        m.mass * g * (pose.g.y - datum),
    )
}

/// The state vector `[X, Z, θ, Ẋ, Ż, θ̇]` and its derivative.
type State = [f64; 6];

struct Run<'a> {
    solver: ContactSolver<'a>,
    points: Vec<PointState>,
    settings: SimulationSettings,
    diagnostics: [usize; 4],
    /// The pose of the last solution with its axes (saves a sin/cos per step).
    last: Option<Frame>,
    /// Some point was solved since `works` was last summed.
    work_changed: bool,
    /// The last `(absorbed, rops_work)`.
    works: (f64, f64),
    /// Some point touched for the first time at the last solution.
    first_contact_now: bool,
    /// The friction's damping matrix at the last solution (`friction_damping`),
    /// where friction is implicit and some loaded point's coefficient follows
    /// its sliding velocity.
    damping: Option<[[f64; 3]; 3]>,
}

impl Run<'_> {
    /// Solve every contact at state `y` (time since the last solution `dt`)
    /// and return the derivative.
    fn derivative(&mut self, y: &State, prev: &RollPose, dt: f64, time: f64) -> Result<State, RollPlaneError> {
        let pose = RollPose {
            g: Vector2::new(y[0], y[1]),
            theta: y[2],
        };
        let now = Frame::new(&pose);
        let before = match self.last {
            Some(f) if f.g == prev.g && f.theta == prev.theta => f,
            _ => Frame::new(prev),
        };
        self.last = Some(now);
        let v = Vector2::new(y[3], y[4]);
        let omega = y[5];
        let mut f = Vector2::zeros();
        let mut moment = 0.0;
        let moved = ((now.g - before.g).norm(), (now.theta - before.theta).abs());
        self.first_contact_now = false;
        let mut damped = false;
        for i in 0..self.points.len() {
            let st = &mut self.points[i];
            let solved =
                self.solver
                    .solve_point(i, st, &now, &before, moved, &v, omega, dt, time, &mut self.diagnostics)?;
            self.work_changed |= solved;
            self.first_contact_now |= solved && st.first_contact == Some(time);
            if st.fn_ > 0.0 {
                f += st.force;
                moment += roll_moment(&(st.position - pose.g), &st.force);
                damped |= st.friction_slope > 0.0;
            }
        }
        self.damping = if damped { friction_damping(&self.points) } else { None };
        let m = self.solver.model;
        Ok([
            y[3],
            y[4],
            y[5],
            f.x / m.mass,
            f.y / m.mass - self.settings.gravity,
            moment / m.roll_inertia,
        ])
    }

    fn sample(&self, time: f64, y: &State, e: (f64, f64), absorbed: f64, error: f64, rops: f64) -> ImpactSample {
        ImpactSample {
            time,
            position: [y[0], y[1]],
            roll: y[2],
            velocity: [y[3], y[4]],
            roll_rate: y[5],
            kinetic: e.0,
            potential: e.1,
            absorbed,
            error,
            rops_energy: rops,
            point_position: (0..self.points.len())
                .map(|i| {
                    let q = self.position(i);
                    [q.x, q.y]
                })
                .collect(),
            point_force: self.points.iter().map(|s| [s.force.x, s.force.y]).collect(),
            compression: self.points.iter().map(|s| s.xi).collect(),
            compressive_force: self.points.iter().map(|s| s.p).collect(),
        }
    }

    /// Ground position of point `i` at the last solution: what `solve_point`
    /// stores for a point it solves, the same expression for an idle one
    /// (whose position it does not store).
    fn position(&self, i: usize) -> Vector2<f64> {
        let st = &self.points[i];
        if !st.idle {
            return st.position;
        }
        let p = &self.solver.model.points[i];
        match &self.last {
            Some(now) => now.ground(&(p.base + ContactSolver::delta(p, st.xi))),
            None => st.position,
        }
    }

    /// Work absorbed at all contacts, J, and the ROPS structural work, J:
    /// summed again only after a step in which some point was solved (an
    /// idle point's work does not change), in the same order.
    fn works(&mut self) -> (f64, f64) {
        if self.work_changed {
            self.work_changed = false;
            self.works = (self.absorbed(), self.rops_work());
        }
        self.works
    }

    fn absorbed(&self) -> f64 {
        self.points.iter().map(|s| s.work.iter().sum::<f64>()).sum()
    }

    /// The shortest of the loaded contacts' step limits at the last solution, s.
    fn step_limit(&self) -> f64 {
        self.points.iter().map(|s| s.step_limit).fold(f64::INFINITY, f64::min)
    }

    /// The longest step, up to `longest`, in which no point off the ground
    /// can reach it (its distance against its approach speed and a bound on
    /// its acceleration), s: a point comes down to the ground in steps that
    /// shrink to the phase's fixed step (`Control::next`), and enters it as
    /// at that step.
    fn approach_limit(&self, y: &State, f: &State, longest: f64) -> f64 {
        let g = Vector2::new(y[0], y[1]);
        let v = Vector2::new(y[3], y[4]);
        let omega = y[5];
        let accel = (f[3] * f[3] + f[4] * f[4]).sqrt();
        // Bounds on any point's speed and acceleration, per metre of reach.
        let speed = v.norm();
        let spin = f[5].abs() + omega * omega;
        let mut h = longest;
        for (i, st) in self.points.iter().enumerate() {
            if st.fn_ != 0.0 {
                continue;
            }
            // A point that cannot reach the ground within `h` at its fastest
            // (the CoG's speed and the roll's, at its reach) sets no limit.
            let reach = self.solver.reach[i];
            if (speed + omega.abs() * reach) * h + 0.5 * (accel + spin * reach) * h * h < st.clearance {
                continue;
            }
            let (gap, r, c) = if st.idle {
                // Its position is not kept (`Run::position`), its clearance is
                // a lower bound, its surface unknown: the distance to the
                // ground changes no faster than the point moves.
                let r = self.position(i) - g;
                (st.clearance, r, point_velocity(&v, omega, &r).norm())
            } else {
                // Located at the last solution: its approach along the
                // normal there. Below the surface, unloaded, it is in its
                // crater: the soil carries it again at the crater's bottom.
                let gap = if st.clearance > 0.0 {
                    st.clearance
                } else {
                    st.clearance + st.w
                };
                let r = st.position - g;
                (gap, r, (-point_velocity(&v, omega, &r).dot(&st.normal)).max(0.0))
            };
            // c h + a h²/2 = gap, the root written without cancellation.
            let a = accel + spin * r.norm();
            let room = gap.max(0.0);
            h = h.min(2.0 * room / (c + (c * c + 2.0 * a * room).sqrt()));
        }
        h
    }

    fn rops_work(&self) -> f64 {
        self.solver
            .model
            .points
            .iter()
            .zip(&self.points)
            .filter(|(p, _)| p.is_rops())
            .map(|(_, s)| s.work[0] + s.work[1])
            .sum()
    }
}

fn check_settings(s: &SimulationSettings) -> Result<(), RollPlaneError> {
    let bad = |key: &str, v: f64, c: &str| {
        Err(RollPlaneError::Invalid {
            key: key.into(),
            value: v.to_string(),
            constraint: c.into(),
        })
    };
    for (k, v) in [
        ("impact.step_before", s.step_before_impact),
        ("impact.step_after", s.step_after_impact),
    ] {
        if !(v > 0.0 && v <= 0.01) {
            return bad(k, v, "must lie in (0, 0.01] s");
        }
    }
    if !(s.duration > 0.0 && s.duration <= 600.0) {
        return bad("impact.duration", s.duration, "must lie in (0, 600] s");
    }
    if let Some(o) = s.output_interval {
        if !(o > 0.0 && o.is_finite()) {
            return bad("impact.output_interval", o, "must be greater than zero");
        }
    }
    if !(s.gravity > 0.0 && s.gravity.is_finite()) {
        return bad("impact.gravity", s.gravity, "must be greater than zero");
    }
    if !(s.length_scale > 0.0 && s.length_scale.is_finite()) {
        return bad("impact.length_scale", s.length_scale, "must be greater than zero");
    }
    // The work and the memory a run may take, known before it starts.
    let (key, step) = if s.step_before_impact <= s.step_after_impact {
        ("impact.step_before", s.step_before_impact)
    } else {
        ("impact.step_after", s.step_after_impact)
    };
    let steps = s.duration / step;
    if steps > MAX_STEPS {
        return bad(
            key,
            step,
            &format!(
                "with impact.duration = {} s needs up to {} steps, more than the {} a run may take (about half a minute of computing): give a longer step or a shorter duration",
                s.duration,
                overturn_model::tractor::fmt_num(steps.ceil()),
                MAX_STEPS
            ),
        );
    }
    if let Some(o) = s.output_interval {
        let samples = s.duration / o;
        if samples > MAX_SAMPLES {
            return bad(
                "impact.output_interval",
                o,
                &format!(
                    "with impact.duration = {} s records {} samples, more than the {} a run may keep: give a longer interval",
                    s.duration,
                    overturn_model::tractor::fmt_num(samples.ceil()),
                    MAX_SAMPLES
                ),
            );
        }
    }
    Ok(())
}

/// The most steps a run may take: 20 million steps of about a microsecond
/// (the 3 m bank of the examples takes 10,000 in 5 s at Chisholm's steps).
pub const MAX_STEPS: f64 = 2e7;

/// The most time-series samples a run may keep (about 200 bytes each).
pub const MAX_SAMPLES: f64 = 1e6;

/// Run the force–deflection model of `model` on `terrain` from `initial`.
///
/// Every step solves each point's contact equations in flexibility form,
/// then advances the body with the variable-step second-order
/// Adams–Bashforth formula of Chisholm 1979, eq 25:
/// `x_{n+1} = x_n + h_n ẋ_n + (ẋ_n − ẋ_{n−1}) h_n² / (2 h_{n−1})`.
/// The step changes from `step_before_impact` to `step_after_impact` as the
/// first impact approaches (a point that was clear at the start comes within
/// 0.1 m of the ground) — Chisholm 1979 changes it at the impact. Under
/// [`StepControl::Adaptive`] those are the shortest steps and the step is
/// chosen anew after every step (`Control::next`). The run ends at rest or at
/// the duration; an overturn is a result, never an error.
///
/// A step is a sequence of named phases: the Adams–Bashforth step with the
/// contact solve (`Stepper::advance`), the contact events
/// (`Course::contacts`), the half-rolls (`Course::half_rolls`), the
/// energy audit and the sample (`Course::audit`) and the rest test
/// (`Course::at_rest`).
pub fn simulate(
    model: &RollPlaneModel,
    terrain: &TerrainProfile,
    initial: &InitialState,
    settings: &SimulationSettings,
) -> Result<RollPlaneRun, RollPlaneError> {
    check_settings(settings)?;
    if !(model.mass > 0.0 && model.roll_inertia > 0.0) {
        return Err(RollPlaneError::Invalid {
            key: "mass".into(),
            value: format!("{} kg, Ixx {} kg m2", model.mass, model.roll_inertia),
            constraint: "mass and roll inertia must be greater than zero".into(),
        });
    }
    let mut solver = ContactSolver::new(model, terrain, initial.forward_speed);
    solver.step_limits = settings.step_control != StepControl::Fixed;
    // Chisholm's fixed steps keep his explicit friction (Chisholm 1979, §5.2);
    // the adaptive control's long steps need it implicit.
    solver.implicit_friction = solver.step_limits;
    solver.length_scale = settings.length_scale;
    let mut run = Run {
        solver,
        points: model.points.iter().map(|_| PointState::new()).collect(),
        settings: *settings,
        diagnostics: [0; 4],
        last: None,
        work_changed: true,
        works: (0.0, 0.0),
        first_contact_now: false,
        damping: None,
    };
    let mut stepper = Stepper::start(&mut run, model, terrain, initial)?;
    let audit = EnergyAudit::new(model, settings.gravity, terrain.lowest(), &stepper, run.absorbed());
    let mut course = Course::new(&run, &stepper);
    if let Some(dt) = settings.output_interval {
        let e0 = audit.energies(&stepper);
        course.samples.push(run.sample(0.0, &stepper.y, e0, 0.0, 0.0, 0.0));
        course.next_output = dt;
    }
    let mut end = ImpactEndReason::Duration;
    let mut control = Control::new(settings);
    control.balance = course.balance;
    control.weight_work = model.mass * settings.gravity * 1e-5 * settings.length_scale;
    while stepper.t < settings.duration - 1e-12 {
        let shortest = if course.fine {
            settings.step_after_impact
        } else {
            settings.step_before_impact
        };
        let h = match settings.step_control {
            StepControl::Fixed => shortest.min(settings.duration - stepper.t),
            StepControl::Adaptive { .. } => control.next(&run, &stepper, shortest, course.next_output),
        };
        let theta_old = stepper.y[2];
        stepper.advance(&mut run, h)?;
        course.contacts(&run, stepper.t);
        course.half_rolls(stepper.y[2], theta_old, stepper.t, h);
        course.audit(&mut run, &audit, &stepper)?;
        if settings.step_control != StepControl::Fixed {
            control.observe(course.balance);
        }
        if course.at_rest(settings, &stepper) {
            end = ImpactEndReason::Rest;
            break;
        }
    }
    Ok(finish(&run, &audit, &stepper, course, end))
}

/// The Adams–Bashforth integration of the body's state: time, steps, the
/// state, its pose and its last two derivatives with the last step size.
struct Stepper {
    t: f64,
    steps: usize,
    y: State,
    pose: RollPose,
    f: State,
    f_prev: State,
    h_prev: f64,
    /// The friction's damping matrix at `y` (`Run::damping`).
    damping: Option<[[f64; 3]; 3]>,
    /// Local error estimate of the last step: `[position, velocity]`
    /// (`m`, the roll times 1 m; `m/s`, the roll rate times 1 m).
    error: [f64; 2],
}

impl Stepper {
    /// The initial state solved twice: once without friction held and
    /// without a deflection rate (a very long "previous step"), once with the
    /// friction that holds the initial contacts. The work of the contacts
    /// counts from the unstressed state, so the elastic energy of the initial
    /// deflections is part of the initial energy.
    fn start(
        run: &mut Run,
        model: &RollPlaneModel,
        terrain: &TerrainProfile,
        initial: &InitialState,
    ) -> Result<Stepper, RollPlaneError> {
        let y: State = [
            initial.position.x,
            initial.position.y,
            initial.roll,
            initial.velocity.x,
            initial.velocity.y,
            initial.roll_rate,
        ];
        let pose = RollPose {
            g: initial.position,
            theta: initial.roll,
        };
        run.derivative(&y, &pose, 1e9, 0.0)?;
        hold_initial_friction(model, terrain, &mut run.points);
        let f = run.derivative(&y, &pose, 1e9, 0.0)?;
        Ok(Stepper {
            t: 0.0,
            steps: 0,
            y,
            pose,
            f,
            f_prev: f,
            h_prev: run.settings.step_before_impact,
            damping: run.damping,
            error: [0.0; 2],
        })
    }

    /// One step of size `h` (Chisholm 1979, eq 25) and the contact solve at
    /// its end.
    fn advance(&mut self, run: &mut Run, h: f64) -> Result<(), RollPlaneError> {
        let c = h * h / (2.0 * self.h_prev);
        let mut y_new = [0.0; 6];
        for k in 0..6 {
            y_new[k] = self.y[k] + h * self.f[k] + c * (self.f[k] - self.f_prev[k]);
        }
        if let Some(d) = &self.damping {
            let m = run.solver.model;
            if !implicit_friction_velocity(m, d, h, c, &self.y, &self.f, &self.f_prev, &mut y_new) {
                return Err(RollPlaneError::Numerical {
                    time: self.t + h,
                    what: "the implicit friction step has no solution".into(),
                });
            }
        }
        if y_new.iter().any(|v| !v.is_finite()) {
            return Err(RollPlaneError::Numerical {
                time: self.t + h,
                what: "the state is no longer finite".into(),
            });
        }
        let old_pose = self.pose;
        self.t += h;
        self.steps += 1;
        self.pose = RollPose {
            g: Vector2::new(y_new[0], y_new[1]),
            theta: y_new[2],
        };
        let f_new = run.derivative(&y_new, &old_pose, h, self.t)?;
        if !matches!(run.settings.step_control, StepControl::Fixed) {
            // Milne's device: the trapezoidal rule on the same derivatives
            // has the local error −h³y‴/12, the variable-step predictor
            // y‴(h³/6 + h_prev h²/4); their difference estimates the latter.
            let scale = (2.0 * h + 3.0 * self.h_prev) / (3.0 * (h + self.h_prev));
            let mut e = [0.0f64; 6];
            for k in 0..6 {
                e[k] = (self.y[k] + 0.5 * h * (self.f[k] + f_new[k]) - y_new[k]).abs() * scale;
            }
            self.error = [e[0].max(e[1]).max(e[2]), e[3].max(e[4]).max(e[5])];
        }
        self.f_prev = self.f;
        self.f = f_new;
        self.damping = run.damping;
        self.h_prev = h;
        self.y = y_new;
        Ok(())
    }
}

/// The adaptive control's longest step on a loaded contact, as a fraction
/// of the step at which the contact is stiffer than the step resolves (ω h =
/// 0.5, the `stiff_contact_steps` threshold): ω h ≤ 0.25, about 25 steps a
/// period, where the explicit step with the elements' damping is stable.
const CONTACT_FRACTION: f64 = 0.5;

/// … and of the step at which friction is stiffer than the step follows
/// (`F_n · dμ/dv · h` = the effective mass, the `stiff_friction_steps`
/// threshold): a tenth. Friction holding a point (a tipping tyre, a
/// sliding roof) is a damper whose explicit lag changes the motion well
/// before it is unstable: at half its time constant the FIAT 666DT tipping
/// off the 2 m wall made its first impact 19 ms early and took 4 % more
/// ROPS energy; at a tenth both are within the seed steps' own convergence.
const FRICTION_FRACTION: f64 = 0.1;

/// The share of the explicit friction's stability bound (`F_n · dμ/dv · h`
/// = the effective mass) from which a point's friction is implicit. Below it
/// the explicit step is kept: it is second order, and the implicit one
/// (backward Euler on the damper) first order, so that taken everywhere its
/// error estimate shortened the steps (the bench 5 % more steps at the same
/// friction limit) and without the friction limit it moved the FIAT 666DT's
/// 2 m wall fall by +2.9 % (docs/validation.md §10, Speed).
const IMPLICIT_FROM: f64 = 0.5;

/// Largest growth of the step from one step to the next.
const MAX_GROWTH: f64 = 1.5;

/// The adaptive step control (`StepControl::Adaptive`): the next step from
/// the last one's error estimate, the contacts' limits and the approach of
/// the points off the ground, never shorter than the phase's fixed step
/// (except to land on an output time or the end), landing on the output
/// times and the duration.
struct Control {
    tolerance: f64,
    largest: f64,
    duration: f64,
    recording: bool,
    /// The step the control chose last, before landing.
    chosen: f64,
    /// The energy balance error and the work absorbed after the last step, J.
    balance: (f64, f64),
    /// The last step's change of the balance error against what it may be:
    /// `energy_tolerance` of the work done in the step, plus that fraction of
    /// the weight times 10 µm.
    energy_error: f64,
    energy_tolerance: f64,
    weight_work: f64,
}

impl Control {
    fn new(s: &SimulationSettings) -> Control {
        let (tolerance, energy_tolerance, largest) = match s.step_control {
            StepControl::Adaptive {
                tolerance,
                energy_tolerance,
                largest_step,
            } => (tolerance, energy_tolerance, largest_step),
            StepControl::Fixed => (f64::INFINITY, f64::INFINITY, 0.0),
        };
        Control {
            tolerance,
            largest,
            duration: s.duration,
            recording: s.output_interval.is_some(),
            chosen: 0.0,
            balance: (0.0, 0.0),
            energy_error: 0.0,
            energy_tolerance,
            weight_work: 0.0,
        }
    }

    /// The energy balance after a step: its change against the work done in it.
    fn observe(&mut self, balance: (f64, f64)) {
        let defect = (balance.0 - self.balance.0).abs();
        let work = (balance.1 - self.balance.1).abs();
        self.energy_error = defect / (self.energy_tolerance * (work + self.weight_work));
        self.balance = balance;
    }

    fn next(&mut self, run: &Run, s: &Stepper, shortest: f64, next_output: f64) -> f64 {
        let e = (s.error[0] / self.tolerance)
            .max(s.error[1] * 0.1 / self.tolerance)
            .max(self.energy_error);
        // 0.9 e^(-1/3), at most MAX_GROWTH (no root needed below (0.9/MAX_GROWTH)³).
        let grow = if e > 0.216 { 0.9 / e.cbrt() } else { MAX_GROWTH };
        let base = if s.steps == 0 { shortest } else { self.chosen };
        let h = (base * grow).min(self.largest).min(run.step_limit());
        let h = run.approach_limit(&s.y, &s.f, h).max(shortest);
        self.chosen = h;
        // Land on the next output time and on the end: a step that would
        // leave less than itself before it is halved.
        let target = if self.recording {
            next_output.min(self.duration)
        } else {
            self.duration
        };
        let left = target - s.t;
        if left <= h * (1.0 + 1e-9) {
            left
        } else if left < 2.0 * h {
            0.5 * left
        } else {
            h
        }
    }
}

/// The energy balance of a run: the energy it started with and the bound on
/// the kinetic energy past which the state diverges.
struct EnergyAudit<'a> {
    model: &'a RollPlaneModel,
    g: f64,
    /// The height potential energy counts from (the terrain's lowest point), m.
    datum: f64,
    /// Kinetic, potential and absorbed energy at the start, J.
    initial: f64,
    kinetic_bound: f64,
}

impl<'a> EnergyAudit<'a> {
    fn new(model: &'a RollPlaneModel, g: f64, datum: f64, start: &Stepper, absorbed: f64) -> EnergyAudit<'a> {
        let mut audit = EnergyAudit {
            model,
            g,
            datum,
            initial: 0.0,
            kinetic_bound: 0.0,
        };
        let e0 = audit.energies(start);
        audit.initial = e0.0 + e0.1 + absorbed;
        audit.kinetic_bound = kinetic_energy_bound(model, g, e0, absorbed);
        audit
    }

    /// Kinetic and potential energy of the state, J.
    fn energies(&self, s: &Stepper) -> (f64, f64) {
        let y = &s.y;
        energies(self.model, self.g, self.datum, &s.pose, &Vector2::new(y[3], y[4]), y[5])
    }
}

/// What a run has seen so far: the events, the rolls, the energy error, the
/// ROPS work, the samples and how long it has been slow.
struct Course {
    /// The points in contact at the start (their contact is no impact).
    initially: Vec<bool>,
    impact: bool,
    /// The short step is in use.
    fine: bool,
    events: Vec<ImpactEvent>,
    half_rolls: u32,
    half_rolls_at_rops: Option<u32>,
    max_roll: f64,
    max_error: f64,
    /// The energy balance error and the work absorbed at the last audit, J.
    balance: (f64, f64),
    rops_max: f64,
    samples: Vec<ImpactSample>,
    next_output: f64,
    rest_since: Option<f64>,
}

impl Course {
    fn new(run: &Run, start: &Stepper) -> Course {
        Course {
            initially: run.points.iter().map(|s| s.fn_ > 0.0).collect(),
            impact: false,
            fine: false,
            events: Vec::new(),
            half_rolls: 0,
            half_rolls_at_rops: None,
            max_roll: start.y[2],
            max_error: 0.0,
            balance: (0.0, run.absorbed()),
            rops_max: 0.0,
            samples: Vec::new(),
            next_output: 0.0,
            rest_since: None,
        }
    }

    /// The first impact and the first ROPS contact at time `t`; the short
    /// step starts as the first impact approaches, so that the impact is
    /// entered at the step that resolves it.
    fn contacts(&mut self, run: &Run, t: f64) {
        let model = run.solver.model;
        // Only a point solved at this step can have touched for the first time.
        for (i, st) in run.points.iter().enumerate().filter(|_| run.first_contact_now) {
            if st.first_contact == Some(t) {
                if !self.impact && !self.initially[i] {
                    self.impact = true;
                    self.events.push(ImpactEvent {
                        time: t,
                        kind: ImpactEventKind::FirstImpact { point: i },
                    });
                }
                if model.points[i].is_rops() && self.half_rolls_at_rops.is_none() {
                    self.half_rolls_at_rops = Some(self.half_rolls);
                    self.events.push(ImpactEvent {
                        time: t,
                        kind: ImpactEventKind::FirstRopsContact { point: i },
                    });
                }
            }
        }
        self.fine = self.fine
            || self.impact
            || run
                .points
                .iter()
                .zip(&self.initially)
                .any(|(st, &init)| !init && st.clearance < APPROACH_DISTANCE * run.solver.length_scale);
    }

    /// The half-rolls completed in the step of size `h` ending at `t` (roll
    /// `theta_old` to `theta`), each at its interpolated time.
    fn half_rolls(&mut self, theta: f64, theta_old: f64, t: f64, h: f64) {
        // Either way: a body thrown back up the slope rolls through −k·180°.
        while theta.abs() >= f64::from(self.half_rolls + 1) * std::f64::consts::PI {
            self.half_rolls += 1;
            let target = theta.signum() * f64::from(self.half_rolls) * std::f64::consts::PI;
            let frac = ((target - theta_old) / (theta - theta_old)).clamp(0.0, 1.0);
            self.events.push(ImpactEvent {
                time: t - h + frac * h,
                kind: ImpactEventKind::HalfRoll { k: self.half_rolls },
            });
        }
        // The roll of largest magnitude, either way (a body can tumble away
        // from the edge, down a bank top falling the other way).
        if theta.abs() > self.max_roll.abs() {
            self.max_roll = theta;
        }
    }

    /// The energy balance after a step (an error where the state diverges),
    /// the ROPS work, and the sample when one is due.
    fn audit(&mut self, run: &mut Run, audit: &EnergyAudit, s: &Stepper) -> Result<(), RollPlaneError> {
        let e = audit.energies(s);
        // Below the lowest vertex (down a profile's end, extended without
        // end) the fall releases what the bound could not count.
        if e.0 > audit.kinetic_bound - 2.0 * e.1.min(0.0) {
            return Err(RollPlaneError::Numerical {
                time: s.t,
                what: format!(
                    "the state diverges: the kinetic energy ({} J) exceeds twice the energy the run started with plus the weight times the reach of the contact points ({} J); the tractor's mass properties or the steps do not suit the model",
                    overturn_model::tractor::fmt_num(e.0),
                    overturn_model::tractor::fmt_num(audit.kinetic_bound)
                ),
            });
        }
        let (absorbed, rops) = run.works();
        let error = e.0 + e.1 + absorbed - audit.initial;
        self.balance = (error, absorbed);
        self.max_error = self.max_error.max(error.abs());
        self.rops_max = self.rops_max.max(rops);
        if let Some(dt) = run.settings.output_interval {
            if s.t >= self.next_output - 1e-12 {
                self.samples.push(run.sample(s.t, &s.y, e, absorbed, error, rops));
                self.next_output += dt;
            }
        }
        Ok(())
    }

    /// Rest: after the first impact, slow in every degree of freedom for
    /// `rest_time` (the event is at the time it became slow).
    fn at_rest(&mut self, settings: &SimulationSettings, s: &Stepper) -> bool {
        let y = &s.y;
        let slow = (y[3] * y[3] + y[4] * y[4]).sqrt() < settings.rest_speed && y[5].abs() < settings.rest_roll_rate;
        if self.impact && slow {
            let since = *self.rest_since.get_or_insert(s.t);
            if s.t - since >= settings.rest_time {
                self.events.push(ImpactEvent {
                    time: since,
                    kind: ImpactEventKind::Rest,
                });
                return true;
            }
        } else {
            self.rest_since = None;
        }
        false
    }
}

/// The run's result: the last sample where the end fell between samples,
/// the energy summary, the point results and the diagnostics.
fn finish(run: &Run, audit: &EnergyAudit, s: &Stepper, mut course: Course, end: ImpactEndReason) -> RollPlaneRun {
    let (t, y) = (s.t, &s.y);
    if run.settings.output_interval.is_some() && course.samples.last().is_some_and(|x| x.time < t - 1e-12) {
        let e = audit.energies(s);
        let absorbed = run.absorbed();
        course
            .samples
            .push(run.sample(t, y, e, absorbed, e.0 + e.1 + absorbed - audit.initial, run.rops_work()));
    }
    let e_end = audit.energies(s);
    let absorbed = run.absorbed();
    let points = point_results(run.solver.model, &run.points);
    let rops_peak_deflection = points
        .iter()
        .filter(|p| p.kind == PointKind::Rops)
        .map(|p| p.peak_deflection)
        .fold(0.0, f64::max);
    let stops = course.half_rolls_at_rops.map(|k| k == course.half_rolls);
    RollPlaneRun {
        outcome: RollOutcome {
            end,
            end_time: t,
            events: course.events,
            half_rolls: course.half_rolls,
            half_rolls_at_first_rops_contact: course.half_rolls_at_rops,
            stops_after_first_rops_impact: stops,
            max_roll: course.max_roll,
            final_roll: y[2],
            energy: EnergySummary::new(audit.initial, e_end.0, e_end.1, absorbed, course.max_error),
        },
        steps: s.steps,
        points,
        samples: course.samples,
        rops_energy: course.rops_max,
        rops_energy_final: run.rops_work(),
        rops_peak_deflection,
        final_position: [y[0], y[1]],
        friction_limited: run.diagnostics[0],
        bisection_fallbacks: run.diagnostics[1],
        stiff_friction_steps: run.diagnostics[2],
        stiff_contact_steps: run.diagnostics[3],
        steps_used: [run.settings.step_before_impact, run.settings.step_after_impact],
        step_control: run.settings.step_control,
    }
}

/// Each contact point's peaks, set and energies at the end of a run.
fn point_results(model: &RollPlaneModel, states: &[PointState]) -> Vec<PointResult> {
    model
        .points
        .iter()
        .zip(states)
        .map(|(p, s)| PointResult {
            name: p.name.clone(),
            kind: p.kind,
            peak_normal_force: s.peak_fn,
            peak_force: s.peak_force,
            peak_lateral_deflection: s.peak_xi[0],
            peak_vertical_deflection: s.peak_xi[1],
            peak_deflection: s.peak_delta,
            permanent_set: [s.lat.xi_set, s.vert.xi_set],
            peak_soil_penetration: s.peak_w,
            energy_lateral: s.work[0],
            energy_vertical: s.work[1],
            energy_soil: s.work[2],
            energy_friction: s.work[3],
            energy_total: s.work.iter().sum(),
            first_contact: s.first_contact,
            beyond_characteristic: [(&p.lateral, s.peak_xi[0]), (&p.vertical, s.peak_xi[1])]
                .iter()
                .any(|(c, xi)| !c.rigid && c.last_breakpoint() > 0.0 && *xi > c.last_breakpoint() * (1.0 + 1e-9)),
        })
        .collect()
}

/// A point loaded at the start carries the friction that holds it (static),
/// limited to μ_max, rather than building up from zero.
fn hold_initial_friction(model: &RollPlaneModel, terrain: &TerrainProfile, points: &mut [PointState]) {
    for (i, st) in points.iter_mut().enumerate() {
        if st.fn_ > 0.0 {
            let soil = &terrain.soils[st.soil_index];
            let mu_max = match model.points[i].kind {
                PointKind::Tyre | PointKind::TyreSide => soil.tyre_friction,
                _ => soil.friction,
            };
            // Holding the weight, the ground force is vertical: F_t / F_n = t_z / n_z.
            st.mu = (st.tangent.y / st.normal.y.max(1e-9)).clamp(-mu_max, mu_max);
        }
    }
}
