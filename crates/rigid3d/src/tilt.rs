//! The tilt-table test (static sidelong falling angle, Yang et al. 2024): the table
//! turns about a hinge line under the tractor, by small increments with
//! settling (the default, 0.01° as in Yang et al. 2024) or as a slow ramp; the test
//! records every contact's normal force against the table angle, the angle at
//! which each upslope contact unloads, the angle at which the pivoting axle
//! reaches its stop, and the angle at which the tractor overturns.
//!
//! A settled state is one in which every contact point accelerates less than
//! `tol·g` and moves slower than `tol·g/ω_min` (`tol` =
//! [`TiltOptions::settle_tolerance`], `ω_min` the slowest contact mode: both
//! bound the same oscillation amplitude in that mode) and
//! the weight line lies inside the support of the loaded contacts, so that
//! a static equilibrium exists. Each increment starts from a continuation
//! predictor (the last two equilibria extrapolated in table axes); where the
//! first step does not already meet the criterion, a static Newton corrector
//! ([`Simulation::correct_to_equilibrium`]) moves it to the equilibrium
//! nearby before the integration goes on, so that no increment rings down
//! from a predictor error in a lightly damped mode. The tractor has overturned when every
//! contact on its upslope side is clear of the table by a quarter of the
//! track width (about 15° of roll about the downslope contacts); the overturn
//! angle is the table angle held while it tipped.

use std::cell::Cell;

use nalgebra::{Matrix3, Vector3};
use overturn_model::{ContactGroup, Side, Tractor, TractorKind};

use super::contact::{self, ContactModel, ResolvedContacts};
use super::model::{Model, WheelDrive};
use super::sim::{Configuration, ContactEvent, DefaultStep, Simulation};
use super::terrain::TiltTable;
use super::Rigid3dError;
use overturn_model::tractor::fmt_num;

/// How the table is turned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TiltMode {
    /// By increments with settling after each (Yang et al. 2024).
    Increments,
    /// At a constant slow rate.
    Ramp,
}

/// Options of the tilt-table test.
#[derive(Debug, Clone, PartialEq)]
pub struct TiltOptions {
    /// Increments or ramp. Default increments.
    pub mode: TiltMode,
    /// Table increment, rad (and the sampling interval of a ramp). Default
    /// 0.01° (`0.01f64.to_radians()`). Domain key `tilt.increment`: at most 5°.
    pub increment: f64,
    /// Coarse increment, rad, used while no contact changes state: an
    /// interval in which something happens is redone from its start with
    /// `increment` (so the answer keeps the fine resolution). Default
    /// `None`: fine increments from 0 (as Yang et al. 2024). Domain key
    /// `tilt.coarse_increment`: between `increment` and 10°.
    pub coarse_increment: Option<f64>,
    /// Ramp rate, rad/s. Default 0.5°/s. Domain key `tilt.ramp_rate`.
    pub ramp_rate: f64,
    /// The test stops at this table angle if the tractor is still standing,
    /// rad. Default 75°. Domain key `tilt.max_angle`: below 89°.
    pub max_angle: f64,
    /// Sides to test (the side the table falls to). Default both, right first.
    pub sides: Vec<Side>,
    /// Time step, s (`None`: chosen from the contact stiffness).
    pub step_s: Option<f64>,
    /// Settling tolerance as a fraction of g (see the module docs): a residual
    /// acceleration of `tol·g` is a force error of `tol` times the weight; a
    /// wheel's load changes by about a third of the weight per radian, so the
    /// error on a lift-off angle is about `180·tol` degrees. Default 2e-5 (0.004°).
    pub settle_tolerance: f64,
    /// Longest settling time per increment, s. Default 3.
    pub max_settle_s: f64,
    /// The longest step of a fall, in regular steps (see
    /// [`Simulation::advance_long`]): a tractor that keeps gathering speed
    /// for half a period of its slowest contact mode is falling and steps
    /// over the slow part of its fall, the contacts' switches still met at
    /// the regular step. Below 2: regular steps throughout. Default 16.
    /// Domain key `tilt.long_step_factor` (`--long-steps`): from 1 to 64.
    /// Increments only, and a tractor whose front axle does not pivot
    /// ([`TiltTableTest::long_step_factor`]): a ramp, and the swing of a
    /// pivoting axle onto its stop, take regular steps.
    pub long_step_factor: f64,
}

impl Default for TiltOptions {
    fn default() -> Self {
        TiltOptions {
            mode: TiltMode::Increments,
            increment: 0.01f64.to_radians(),
            coarse_increment: None,
            ramp_rate: 0.5f64.to_radians(),
            max_angle: 75f64.to_radians(),
            sides: Side::BOTH.to_vec(),
            step_s: None,
            settle_tolerance: 2e-5,
            max_settle_s: 3.0,
            long_step_factor: 16.0,
        }
    }
}

/// One recorded (settled) state of the table.
#[derive(Debug, Clone, PartialEq)]
pub struct TiltSample {
    /// Table angle, rad.
    pub angle: f64,
    /// Normal force of every contact point, N (model order).
    pub normal_force_n: Vec<f64>,
    /// Normal force of every contact group, N.
    pub group_force_n: Vec<f64>,
    /// Front axle oscillation relative to the chassis, rad.
    pub axle_angle: f64,
    /// Support margin of the weight line, m (see [`Simulation::support_margin`]).
    pub margin_m: f64,
    /// Largest downslope displacement of a loaded contact's patch along the
    /// table since the start (slip, and a track's ground shear), m.
    pub table_displacement_m: f64,
    /// Friction utilisation of the whole tractor: the sum of the tangential
    /// forces over the sum of μ times the normal forces (1: it slides).
    pub friction_utilisation: f64,
    /// Whether the state met the settling criterion (false: time limit).
    pub settled: bool,
}

/// Increments in a row that may reach the settling time limit before the
/// test stops (each takes `max_settle_s` of simulated time, so 20 of them are
/// a minute of motion that the contacts do not damp).
pub const MAX_CONSECUTIVE_UNSETTLED: usize = 20;

/// The tractor on the table at one moment, for pictures.
#[derive(Debug, Clone, PartialEq)]
pub struct TiltSnapshot {
    /// Table angle, rad.
    pub table_angle: f64,
    /// y of the hinge line, m.
    pub hinge_y_m: f64,
    /// +1: the +y side of the table rises; −1: the −y side.
    pub table_sense: f64,
    /// World position of the rear body's CoG, m.
    pub rear_cog_m: [f64; 3],
    /// Rotation from vehicle to world axes (rows).
    pub rotation: [[f64; 3]; 3],
    /// Front axle oscillation, rad.
    pub axle_angle_rad: f64,
    /// System CoG, world, m.
    pub system_cog_m: [f64; 3],
    /// Contact points, world, m.
    pub contact_points_m: Vec<[f64; 3]>,
    /// Normal forces, N.
    pub normal_force_n: Vec<f64>,
}

/// Lift-off of a contact or group.
#[derive(Debug, Clone, PartialEq)]
pub struct LiftOff {
    /// Label of the contact or group.
    pub label: String,
    /// Table angle at which its normal force reached zero, rad
    /// (interpolated between increments; `None`: it never lifted).
    pub angle: Option<f64>,
}

/// Result for one side (the side the table falls to).
#[derive(Debug, Clone, PartialEq)]
pub struct SideResult {
    /// Side the slope falls to.
    pub side: Side,
    /// Table angle at which the first upslope contact group unloads, rad.
    pub lift_off: Option<f64>,
    /// Label of that group.
    pub lift_off_group: Option<String>,
    /// Upslope rear wheel (or the upslope track's rear end) unloads, rad.
    pub rear_lift: Option<f64>,
    /// Upslope front wheel (or the upslope track's front end) unloads, rad.
    pub front_lift: Option<f64>,
    /// Pivoting axle reaches its stop, rad.
    pub stop_contact: Option<f64>,
    /// The tractor overturns, rad (`None`: still standing at the maximum angle).
    pub overturn: Option<f64>,
    /// The tractor tipped over to the upslope side instead, rad: it does not
    /// stand on its contacts there (0 on the level table: its contacts,
    /// deflected under its own weight, put its CoG past the other side's
    /// edge); `overturn` is then `None`.
    pub fell_upslope: Option<f64>,
    /// The tractor slides: every loaded contact at the Coulomb limit in a
    /// settled state (friction utilisation 1), or its support (the loaded
    /// contacts, weighted by their loads) slid 5 % of the track width down the
    /// table (which ends the test), rad.
    pub sliding: Option<f64>,
    /// Every upslope group's lift-off.
    pub groups: Vec<LiftOff>,
    /// Every upslope contact point's lift-off.
    pub contacts: Vec<LiftOff>,
    /// Settled states, one per increment (or per sampling interval of a ramp).
    pub samples: Vec<TiltSample>,
    /// Increments that reached the settling time limit.
    pub unsettled_increments: usize,
    /// The test stopped at this table angle, rad, because
    /// [`MAX_CONSECUTIVE_UNSETTLED`] increments in a row did not settle (a
    /// motion the contacts do not damp, e.g. a swing about a tipping axis):
    /// the angles above it are not found.
    pub stopped_unsettled: Option<f64>,
    /// The tractor at the first lift-off: the first recorded state with an
    /// upslope group unloaded, or, where the tractor tips within the same
    /// increment, the last equilibrium before it (one increment earlier).
    pub at_lift_off: Option<TiltSnapshot>,
    /// The tractor when it overturned.
    pub at_overturn: Option<TiltSnapshot>,
    /// Energy balance of the run.
    pub energy: super::EnergyAudit,
    /// `energy.error_fraction()`.
    pub energy_error_fraction: f64,
    /// Time steps taken.
    pub steps: u64,
    /// Simulated time, s.
    pub simulated_s: f64,
    /// Simulation events (lift-offs, touchdowns, stop, overturn).
    pub events: Vec<ContactEvent>,
}

/// Result of the tilt-table test.
#[derive(Debug, Clone, PartialEq)]
pub struct TiltResult {
    /// Per side, in the order asked for.
    pub sides: Vec<SideResult>,
    /// Time step, s.
    pub step_s: f64,
    /// Stiffest contact mode, rad/s.
    pub omega_max_rad_s: f64,
    /// The contact and stop dampers acted implicitly (the step is beyond the
    /// explicit damping limit `0.8/γ_max`; see [`Simulation::advance`]).
    pub implicit_damping: bool,
    /// Largest energy error fraction of the sides.
    pub energy_error_fraction: f64,
    /// The contact properties used.
    pub contacts: ResolvedContacts,
    /// Labels of the contact points (model order).
    pub contact_labels: Vec<String>,
    /// Labels of the contact groups.
    pub group_labels: Vec<String>,
    /// Options used.
    pub options: TiltOptions,
    /// The longest step of a fall, in regular steps, where falls took long
    /// steps ([`TiltTableTest::long_step_factor`]); `None`: regular steps throughout.
    pub long_step_factor: Option<f64>,
    /// Modelling assumptions.
    pub assumptions: Vec<String>,
    /// Mass properties of the bodies.
    pub bodies: Vec<(String, super::model::BodyInertia)>,
}

/// The tilt-table test of one tractor, ready to run.
#[derive(Debug, Clone)]
pub struct TiltTableTest {
    model: Model,
    contacts: ResolvedContacts,
    options: TiltOptions,
    /// The increment in degrees, converted once: the table stands at whole
    /// multiples of it, `(k·0.01)°` in radians, as tilt-table procedures
    /// state their grid (and as the tests' reference angles were found).
    increment_deg: f64,
    envelope_width: f64,
    kind: TractorKind,
}

/// Run the tilt-table test.
pub fn tilt_table_test(t: &Tractor, contacts: &ContactModel, opts: &TiltOptions) -> Result<TiltResult, Rigid3dError> {
    TiltTableTest::new(t, contacts, opts)?.run()
}

// The limits of the options, as the round degree values they are; the
// messages state them in rad (the options' unit).
const MAX_INCREMENT_DEG: f64 = 5.0;
const MAX_COARSE_INCREMENT_DEG: f64 = 10.0;
const MAX_ANGLE_DEG: f64 = 89.0;

/// The most table increments per side (75° at 0.01° is 7,500).
pub const MAX_INCREMENTS: f64 = 100_000.0;

/// The fastest ramp, °/s: at 5°/s (0.087 rad/s) the table's rotation gives a
/// centripetal acceleration ω²r of 0.09 % of g at 1.2 m from the hinge, a
/// force error that moves the angles by about 180·ω²r/g ≈ 0.17° (see
/// `settle_tolerance`); at 100°/s the reference 4WD overturned at 11°.
pub const MAX_RAMP_RATE_DEG_S: f64 = 5.0;

/// The longest ramp, s of table motion (75° at the slowest rate, 0.02°/s).
pub const MAX_RAMP_S: f64 = 3600.0;

fn check_options(o: &TiltOptions) -> Result<(), Rigid3dError> {
    let pos = |k: &str, v: f64| {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(Rigid3dError::invalid(k, v, "must be a positive number"))
        }
    };
    pos("tilt.increment", o.increment)?;
    if o.increment > MAX_INCREMENT_DEG.to_radians() {
        return Err(Rigid3dError::invalid(
            "tilt.increment",
            o.increment,
            format!("must be at most {} rad", MAX_INCREMENT_DEG.to_radians()),
        ));
    }
    if let Some(c) = o.coarse_increment {
        pos("tilt.coarse_increment", c)?;
        if c < o.increment || c > MAX_COARSE_INCREMENT_DEG.to_radians() {
            return Err(Rigid3dError::invalid(
                "tilt.coarse_increment",
                c,
                format!(
                    "must lie between tilt.increment = {} rad and {} rad",
                    o.increment,
                    MAX_COARSE_INCREMENT_DEG.to_radians()
                ),
            ));
        }
    }
    pos("tilt.ramp_rate", o.ramp_rate)?;
    pos("tilt.max_angle", o.max_angle)?;
    match o.mode {
        TiltMode::Increments => {
            let increments = o.max_angle / o.coarse_increment.unwrap_or(o.increment);
            if increments > MAX_INCREMENTS {
                return Err(Rigid3dError::invalid(
                    "tilt.increment",
                    o.increment,
                    format!(
                        "with tilt.max_angle = {} rad makes {} increments per side, more than the {MAX_INCREMENTS} a test may take (each settles for up to {} s of simulated time): give a larger increment or a coarse increment",
                        o.max_angle,
                        fmt_num(increments.ceil()),
                        fmt_num(o.max_settle_s)
                    ),
                ));
            }
        }
        TiltMode::Ramp => {
            if o.ramp_rate > MAX_RAMP_RATE_DEG_S.to_radians() {
                return Err(Rigid3dError::invalid(
                    "tilt.ramp_rate",
                    o.ramp_rate,
                    format!(
                        "must be at most {} rad/s: faster, the table's own rotation moves the tractor (ω²r beyond 0.09 % of g at 1.2 m from the hinge, some 0.2° on the angles) and the answer is no longer the static falling angle",
                        MAX_RAMP_RATE_DEG_S.to_radians()
                    ),
                ));
            }
            if o.max_angle / o.ramp_rate > MAX_RAMP_S {
                return Err(Rigid3dError::invalid(
                    "tilt.ramp_rate",
                    o.ramp_rate,
                    format!(
                        "must be at least {} rad/s: slower, the table takes {} s to reach tilt.max_angle, more than the {MAX_RAMP_S} s a test may take",
                        o.max_angle / MAX_RAMP_S,
                        fmt_num(o.max_angle / o.ramp_rate)
                    ),
                ));
            }
        }
    }
    if o.max_angle > MAX_ANGLE_DEG.to_radians() {
        return Err(Rigid3dError::invalid(
            "tilt.max_angle",
            o.max_angle,
            format!("must be below {} rad", MAX_ANGLE_DEG.to_radians()),
        ));
    }
    pos("tilt.settle_tolerance", o.settle_tolerance)?;
    pos("tilt.max_settle_s", o.max_settle_s)?;
    if !(o.long_step_factor >= 1.0 && o.long_step_factor <= MAX_LONG_STEP_FACTOR) {
        return Err(Rigid3dError::invalid(
            "tilt.long_step_factor",
            o.long_step_factor,
            format!("must lie between 1 and {MAX_LONG_STEP_FACTOR}"),
        ));
    }
    if let Some(h) = o.step_s {
        pos("tilt.step_s", h)?;
    }
    if o.sides.is_empty() {
        return Err(Rigid3dError::invalid("tilt.sides", "[]", "name at least one side"));
    }
    Ok(())
}

/// The table angle, rad, at which one contact force of the samples falls to
/// zero. The crossing is interpolated in degrees, as the outputs have always
/// been, so that the reported angles keep their bits.
fn lift_angle(samples: &[TiltSample], force: impl Fn(&TiltSample) -> f64) -> Option<f64> {
    let series: Vec<(f64, f64)> = samples.iter().map(|s| (s.angle.to_degrees(), force(s))).collect();
    zero_crossing(&series).map(f64::to_radians)
}

/// Linear extrapolation of a decreasing positive force to zero, clamped to
/// the interval where it was first seen at zero.
fn zero_crossing(samples: &[(f64, f64)]) -> Option<f64> {
    let mut was_loaded = false;
    for k in 0..samples.len() {
        let (a, f) = samples[k];
        if f > 0.0 {
            was_loaded = true;
            continue;
        }
        if !was_loaded || k == 0 {
            continue;
        }
        let (a1, f1) = samples[k - 1];
        if k >= 2 {
            let (a0, f0) = samples[k - 2];
            if f0 > f1 && f0 > 0.0 {
                let est = a1 + f1 * (a1 - a0) / (f0 - f1);
                return Some(est.clamp(a1, a));
            }
        }
        return Some(a);
    }
    None
}

/// Step factor of the tilt test, `h = 0.5/ω_max` (the general default is
/// 0.3): the test's contacts are critically damped, its answers are settled
/// states, and the fall at the overturn is slow against the contact modes.
/// Measured: the angles move by less than 10⁻⁵° from 0.3 to 0.5 and stay
/// within 0.01° of the answers at half the step (tested), the sliding angle on
/// file tyres is the same, and the energy errors stay below 10⁻³; the fall
/// takes 40 % fewer steps.
pub const TILT_STEP_FACTOR: f64 = 0.5;

/// The tilt test's default step, [`TILT_STEP_FACTOR`]`/ω_max`.
pub const TILT_DEFAULT_STEP: DefaultStep = DefaultStep {
    factor: TILT_STEP_FACTOR,
    cap: f64::INFINITY,
};

/// Newton iterations of the static corrector per increment.
const CORRECTOR_ITERATIONS: usize = 4;
/// The corrector's target residual as a fraction of the settling tolerance.
const CORRECTOR_TARGET: f64 = 0.01;
/// Largest move of a corrector iteration, fraction of the track width: a
/// larger one means there is no equilibrium nearby (the tractor tips).
const CORRECTOR_MAX_MOVE: f64 = 0.01;

/// Steps of rising kinetic energy after which an increment found falling
/// before (it landed on its stop, say) takes long steps again.
const RISING_WHILE_FALLING: u32 = 10;
/// Largest `tilt.long_step_factor`.
const MAX_LONG_STEP_FACTOR: f64 = 64.0;

/// When a settling increment may take long steps, and how long.
#[derive(Debug, Clone, Copy)]
struct LongSteps {
    /// Steps of steadily rising kinetic energy after which the increment is
    /// falling: half a period of the slowest contact mode, longer than any
    /// ringing of the contacts gains energy.
    after: u32,
    /// The longest step, in regular steps.
    factor: f64,
}

impl LongSteps {
    const NONE: LongSteps = LongSteps {
        after: u32::MAX,
        factor: 1.0,
    };
}

enum Settle {
    /// Settled, with the support margin of the final state, m.
    Settled(f64),
    Overturned,
    SlidOff,
    TimedOut,
}

impl TiltTableTest {
    /// Prepare the test.
    pub fn new(t: &Tractor, contacts: &ContactModel, opts: &TiltOptions) -> Result<Self, Rigid3dError> {
        check_options(opts)?;
        let resolved = contact::resolve(t, contacts)?;
        let model = Model::new(t, &resolved)?;
        Ok(TiltTableTest {
            model,
            contacts: resolved,
            options: opts.clone(),
            increment_deg: opts.increment.to_degrees(),
            envelope_width: t.envelope.width,
            kind: t.kind(),
        })
    }

    /// The model the test runs.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Run every side asked for.
    pub fn run(&self) -> Result<TiltResult, Rigid3dError> {
        let mut sides = Vec::new();
        let mut step = 0.0;
        let mut omega = 0.0;
        for &side in &self.options.sides {
            let (r, h, w) = self.run_side(side)?;
            step = h;
            omega = w;
            sides.push(r);
        }
        let err = sides.iter().map(|s| s.energy_error_fraction).fold(0.0, f64::max);
        let implicit_damping = self.new_sim(self.options.sides[0])?.implicit_damping();
        Ok(TiltResult {
            sides,
            step_s: step,
            omega_max_rad_s: omega,
            implicit_damping,
            energy_error_fraction: err,
            contacts: self.contacts.clone(),
            contact_labels: self.model.contacts.iter().map(|c| c.label.clone()).collect(),
            group_labels: self.model.groups.iter().map(|g| g.label.clone()).collect(),
            options: self.options.clone(),
            long_step_factor: self.long_step_factor(),
            assumptions: self.model.assumptions.clone(),
            bodies: self.model.bodies(),
        })
    }

    /// The longest step of a fall, in regular steps, or `None` for regular
    /// steps throughout: a ramp, a factor below 2, and a tractor whose front
    /// axle pivots. Its rear body swings through the axle's play onto the
    /// stop and either rocks back or tips over, and on a marginal case that
    /// outcome turned on the long steps' energy error (docs/validation.md §8:
    /// a tractor overturning 6.7° early), where the rigid axles and tracks
    /// kept every angle.
    pub fn long_step_factor(&self) -> Option<f64> {
        let o = &self.options;
        (o.mode == TiltMode::Increments && o.long_step_factor >= 2.0 && self.model.front.is_none())
            .then_some(o.long_step_factor)
    }

    fn new_sim(&self, side: Side) -> Result<Simulation<TiltTable>, Rigid3dError> {
        // Falling to the right (−y): the +y side rises, hinge beyond the right side.
        let sense = match side {
            Side::Right => 1.0,
            Side::Left => -1.0,
        };
        let hinge_y = -sense * 0.6 * self.envelope_width;
        let table = TiltTable::new(hinge_y, sense);
        let mut model = self.model.clone();
        // The parking brake holds the rear wheels (and the tracks); the front
        // wheels roll freely, so that the front axle can follow the rear
        // body's roll about the line from its downslope wheel to the pivot.
        for c in &mut model.contacts {
            c.drive = match (self.kind, c.end) {
                (TractorKind::Wheeled, overturn_model::End::Front) => WheelDrive::FreeRolling,
                _ => WheelDrive::Braked,
            };
        }
        Simulation::with_default_step(model, table, 0.0, 0.0, 0.0, self.options.step_s, TILT_DEFAULT_STEP)
    }

    /// Run one side; returns the result, the step and ω_max.
    pub fn run_side(&self, side: Side) -> Result<(SideResult, f64, f64), Rigid3dError> {
        let mut sim = self.new_sim(side)?;
        // Every move to rest (the predictor, the corrector) is followed by a step.
        sim.defer_ground_work(true);
        let (omega_min, omega, _) = sim.contact_modes();
        let h = sim.step;
        let o = &self.options;
        let g = sim.model.gravity;
        // The same oscillation amplitude in the slowest contact mode bounds
        // the speed and the acceleration.
        let a_tol = o.settle_tolerance * g;
        let v_tol = a_tol / omega_min.max(1e-9);
        let upslope = side.other();
        let mut ctx = RunCtx {
            samples: Vec::new(),
            times: Vec::new(),
            unsettled: 0,
            consecutive_unsettled: 0,
            stopped_unsettled: None,
            overturn: None,
            fell_upslope: None,
            at_overturn: None,
            at_first_lift: None,
            last_settled: None,
            upslope_loaded: Vec::new(),
            start_up: Vec::new(),
            slid_off: None,
            history: Vec::new(),
            scratch: Configuration::default(),
            hinge_y: sim.terrain.hinge_y,
            sense: sim.terrain.sense,
            upslope,
            long: match self.long_step_factor() {
                Some(factor) => LongSteps {
                    after: (std::f64::consts::PI / (omega_min * h)).ceil().clamp(10.0, 1e6) as u32,
                    factor,
                },
                None => LongSteps::NONE,
            },
            rotation_memo: Cell::new((f64::NAN, Matrix3::identity())),
        };
        // Settle on the level table.
        // No long steps on the level table: the tractor settles there from its start.
        let first = settle(
            &mut sim,
            (v_tol, a_tol),
            o.max_settle_s.max(1.0),
            &[],
            upslope,
            LongSteps::NONE,
        );
        ctx.start_up = sim
            .contacts()
            .iter()
            .map(|c| up_coordinate(&sim.terrain, &c.patch))
            .collect();
        ctx.record(&sim, settled_margin(&first));
        if matches!(first, Settle::Overturned) {
            // It does not stand on the level table: nothing to turn.
            ctx.tipped(&sim, 0.0);
        } else {
            match o.mode {
                TiltMode::Increments => self.run_increments(&mut sim, &mut ctx, v_tol, a_tol)?,
                TiltMode::Ramp => self.run_ramp(&mut sim, &mut ctx, v_tol, a_tol)?,
            }
        }
        // Lift-offs of upslope groups and contacts.
        let upslope_groups: Vec<(usize, &ContactGroup)> = sim
            .model
            .groups
            .iter()
            .enumerate()
            .filter(|(_, gr)| gr.side == upslope)
            .collect();
        let groups: Vec<LiftOff> = upslope_groups
            .iter()
            .map(|&(gi, gr)| LiftOff {
                label: gr.label.clone(),
                angle: lift_angle(&ctx.samples, |s| s.group_force_n[gi]),
            })
            .collect();
        let contacts: Vec<LiftOff> = sim
            .model
            .contacts
            .iter()
            .enumerate()
            .filter(|(_, c)| c.side == upslope)
            .map(|(ci, c)| LiftOff {
                label: c.label.clone(),
                angle: lift_angle(&ctx.samples, |s| s.normal_force_n[ci]),
            })
            .collect();
        let first_lift = groups
            .iter()
            .filter_map(|l| l.angle.map(|a| (a, l.label.clone())))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        let find = |end: overturn_model::End| {
            upslope_groups
                .iter()
                .zip(&groups)
                .find(|((_, gr), _)| gr.end == Some(end))
                .and_then(|(_, l)| l.angle)
        };
        let (rear_lift, front_lift) = if self.kind == TractorKind::Wheeled {
            (find(overturn_model::End::Rear), find(overturn_model::End::Front))
        } else {
            // The upslope track's rear and front ends.
            let end_lift = |end: overturn_model::End| {
                let idx: Vec<usize> = sim
                    .model
                    .contacts
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| c.side == upslope && c.end == end)
                    .map(|(i, _)| i)
                    .collect();
                let series: Vec<(f64, f64)> = ctx
                    .samples
                    .iter()
                    .map(|s| (s.angle.to_degrees(), idx.iter().map(|&i| s.normal_force_n[i]).sum()))
                    .collect();
                zero_crossing(&series).map(f64::to_radians)
            };
            (
                end_lift(overturn_model::End::Rear),
                end_lift(overturn_model::End::Front),
            )
        };
        let at_lift_off = ctx.at_first_lift.take();
        let stop_contact = sim.events().iter().find_map(|e| match e {
            ContactEvent::StopReached { time_s, .. } => Some(*time_s),
            _ => None,
        });
        let stop_angle = stop_contact.and_then(|t| ctx.angle_at_time(t));
        let sliding = ctx
            .samples
            .iter()
            .find(|s| s.settled && s.friction_utilisation > 0.999)
            .map(|s| s.angle)
            .or(ctx.slid_off);
        sim.defer_ground_work(false);
        let audit = *sim.audit();
        let result = SideResult {
            side,
            lift_off: first_lift.as_ref().map(|f| f.0),
            lift_off_group: first_lift.map(|f| f.1),
            rear_lift,
            front_lift,
            stop_contact: stop_angle,
            overturn: ctx.overturn,
            fell_upslope: ctx.fell_upslope,
            sliding,
            groups,
            contacts,
            unsettled_increments: ctx.unsettled,
            stopped_unsettled: ctx.stopped_unsettled,
            at_lift_off,
            at_overturn: ctx.at_overturn.take(),
            energy: audit,
            energy_error_fraction: audit.error_fraction(),
            steps: sim.steps(),
            simulated_s: sim.time,
            events: sim.events().to_vec(),
            samples: std::mem::take(&mut ctx.samples),
        };
        Ok((result, h, omega))
    }

    fn run_increments(
        &self,
        sim: &mut Simulation<TiltTable>,
        ctx: &mut RunCtx,
        v_tol: f64,
        a_tol: f64,
    ) -> Result<(), Rigid3dError> {
        let o = &self.options;
        let fine = self.increment_deg;
        let max = o.max_angle.to_degrees();
        let mut angle = 0.0;
        let n_fine_total = (max / fine).round() as i64;
        let mut k: i64 = 0; // fine increments done
        let coarse_k = o
            .coarse_increment
            .map(|c| ((c.to_degrees() / fine).round() as i64).max(1))
            .unwrap_or(1);
        while k < n_fine_total {
            let span = coarse_k.min(n_fine_total - k);
            if span > 1 {
                // Try a coarse increment; redo it finely if anything changes.
                let saved = sim.clone();
                let before = loaded_pattern(sim);
                let target = (k + span) as f64 * fine;
                self.move_table(sim, angle, target);
                ctx.predict(sim, target);
                let s = settle(
                    sim,
                    (v_tol, a_tol),
                    o.max_settle_s,
                    &ctx.start_up,
                    ctx.upslope,
                    ctx.long,
                );
                let after = loaded_pattern(sim);
                let eventful = !matches!(s, Settle::Settled(_)) || before != after || sim.at_stop() != saved.at_stop();
                if !eventful {
                    angle = target;
                    k += span;
                    ctx.consecutive_unsettled = 0;
                    ctx.record(sim, settled_margin(&s));
                    ctx.remember(sim, target);
                    continue;
                }
                *sim = saved;
                ctx.history.clear();
                for _ in 0..span {
                    if self.fine_increment(sim, ctx, &mut angle, &mut k, v_tol, a_tol)? {
                        return Ok(());
                    }
                }
            } else if self.fine_increment(sim, ctx, &mut angle, &mut k, v_tol, a_tol)? {
                return Ok(());
            }
        }
        Ok(())
    }

    /// One fine increment; returns `true` when the tractor overturned.
    #[allow(clippy::too_many_arguments)]
    fn fine_increment(
        &self,
        sim: &mut Simulation<TiltTable>,
        ctx: &mut RunCtx,
        angle: &mut f64,
        k: &mut i64,
        v_tol: f64,
        a_tol: f64,
    ) -> Result<bool, Rigid3dError> {
        let target = (*k + 1) as f64 * self.increment_deg;
        self.move_table(sim, *angle, target);
        ctx.predict(sim, target);
        *angle = target;
        *k += 1;
        match settle(
            sim,
            (v_tol, a_tol),
            self.options.max_settle_s,
            &ctx.start_up,
            ctx.upslope,
            ctx.long,
        ) {
            s @ Settle::Settled(_) => {
                ctx.consecutive_unsettled = 0;
                ctx.record(sim, settled_margin(&s));
                ctx.remember(sim, target);
            }
            Settle::TimedOut => {
                ctx.unsettled += 1;
                ctx.consecutive_unsettled += 1;
                ctx.record(sim, None);
                ctx.history.clear();
                if ctx.consecutive_unsettled >= MAX_CONSECUTIVE_UNSETTLED {
                    ctx.stopped_unsettled = Some(target.to_radians());
                    return Ok(true);
                }
            }
            Settle::SlidOff => {
                ctx.record(sim, None);
                ctx.slid_off = Some(target.to_radians());
                return Ok(true);
            }
            Settle::Overturned => {
                // The tipping state closes the curves: every upslope contact is clear.
                ctx.record(sim, None);
                ctx.tipped(sim, target.to_radians());
                return Ok(true);
            }
        }
        Ok(false)
    }

    /// Turn the table from `from_deg` to `to_deg`, carrying the tractor with it.
    fn move_table(&self, sim: &mut Simulation<TiltTable>, from_deg: f64, to_deg: f64) {
        let da = (to_deg - from_deg).to_radians() * sim.terrain.sense;
        let g = nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), da).into_inner();
        let pivot = Vector3::new(0.0, sim.terrain.hinge_y, 0.0);
        sim.carry_rigidly(&pivot, &g);
        sim.terrain.set(to_deg.to_radians(), 0.0);
    }

    fn run_ramp(
        &self,
        sim: &mut Simulation<TiltTable>,
        ctx: &mut RunCtx,
        v_tol: f64,
        a_tol: f64,
    ) -> Result<(), Rigid3dError> {
        let o = &self.options;
        let rate = o.ramp_rate;
        let max = o.max_angle;
        let spin_up = 0.2_f64.max(20.0 * sim.step);
        let t0 = sim.time;
        let mut next_sample = o.increment;
        let mut margin_lost: Option<f64> = None;
        let _ = (v_tol, a_tol);
        loop {
            let t = sim.time - t0;
            // Smooth start: the angle of a constant-acceleration spin-up, then constant rate.
            let (angle, w) = if t < spin_up {
                (0.5 * rate * t * t / spin_up, rate * t / spin_up)
            } else {
                (rate * (t - 0.5 * spin_up), rate)
            };
            if angle > max && margin_lost.is_none() {
                break;
            }
            let hold = margin_lost.is_some();
            if hold {
                sim.terrain.set(sim.terrain.angle, 0.0);
            } else {
                sim.terrain.set(angle, w);
            }
            sim.advance()?;
            if sim.overturned() {
                let a = margin_lost.unwrap_or(sim.terrain.angle);
                ctx.record(sim, None);
                ctx.tipped(sim, a);
                return Ok(());
            }
            let m = sim.support_margin();
            if m < 0.0 && margin_lost.is_none() && sim.steps() % 4 == 0 {
                margin_lost = Some(sim.terrain.angle);
            } else if m >= 0.0 && margin_lost.is_some() {
                // It recovered (a dynamic transient): carry on turning from where it is.
                margin_lost = None;
            }
            if !hold && sim.terrain.angle >= next_sample {
                ctx.record_ramp(sim);
                next_sample += o.increment;
            }
            if hold && sim.time - t0 > 1e6 {
                break;
            }
        }
        Ok(())
    }
}

fn loaded_pattern(sim: &Simulation<TiltTable>) -> Vec<bool> {
    sim.contacts().iter().map(|c| c.normal_force > 0.0).collect()
}

/// Up-table coordinate of a world point, m.
fn up_coordinate(table: &TiltTable, p: &Vector3<f64>) -> f64 {
    let (sn, c) = table.sin_cos();
    (p.y - table.hinge_y) * table.sense * c + p.z * sn
}

/// Largest downslope displacement of a loaded contact since the start, m.
fn downslope_displacement(sim: &Simulation<TiltTable>, start_up: &[f64]) -> f64 {
    let table = &sim.terrain;
    let (sn, c) = table.sin_cos();
    sim.contacts()
        .iter()
        .zip(start_up)
        .filter(|(c, _)| c.normal_force > 0.0)
        .map(|(ct, u0)| u0 - ((ct.patch.y - table.hinge_y) * table.sense * c + ct.patch.z * sn))
        .fold(0.0, f64::max)
}

/// Downslope displacement of the tractor's support since the start, m: each
/// loaded contact's weighted by its load. An unloading upslope tyre slides
/// as it lifts (its spring holds its side force while its load goes), and a
/// tractor falling over on laterally soft tyres moves its lightly loaded
/// contacts a long way: neither is the tractor sliding off, which moves the
/// contacts that carry it.
fn support_displacement(sim: &Simulation<TiltTable>, start_up: &[f64]) -> f64 {
    let table = &sim.terrain;
    let (sn, c) = table.sin_cos();
    let (moved, load) = sim
        .contacts()
        .iter()
        .zip(start_up)
        .filter(|(ct, _)| ct.normal_force > 0.0)
        .fold((0.0, 0.0), |(m, l), (ct, u0)| {
            let d = u0 - ((ct.patch.y - table.hinge_y) * table.sense * c + ct.patch.z * sn);
            (m + ct.normal_force * d, l + ct.normal_force)
        });
    if load > 0.0 {
        moved / load
    } else {
        0.0
    }
}

/// Whether any contact on the `upslope` side carries load.
fn upslope_loaded(sim: &Simulation<TiltTable>, upslope: Side) -> bool {
    sim.model
        .contacts
        .iter()
        .zip(sim.contacts())
        .any(|(c, ct)| c.side == upslope && ct.normal_force > 0.0)
}

/// The support margin of a settled state (`None`: not settled).
fn settled_margin(s: &Settle) -> Option<f64> {
    match s {
        Settle::Settled(m) => Some(*m),
        _ => None,
    }
}

/// Integrate with the table held until the tractor settles, overturns,
/// slides off (its support, the loaded contacts weighted by their loads, 5 %
/// of the track width downslope of where it started, while an `upslope`
/// contact is still loaded) or the time limit passes. With every upslope
/// contact off the table the tractor stands on its downslope side alone and
/// is tipping: its downslope tyres may slip as it falls, but the fall ends
/// in an overturn or back on the upslope side, so it is integrated on.
///
/// The criterion is checked after every step. An increment that starts from
/// a good prediction meets it after the first step; one that does not is
/// first moved to the static equilibrium near it by the corrector
/// ([`Simulation::correct_to_equilibrium`]), so that it does not ring down
/// from the predictor's error in a lightly damped mode (the miniature
/// standing on one track rolls on its shoe width at 34 Hz with 11 % of
/// critical damping: 200 to 1 500 steps an increment without it), and is
/// integrated on from there.
fn settle(
    sim: &mut Simulation<TiltTable>,
    tol: (f64, f64),
    max_s: f64,
    start_up: &[f64],
    upslope: Side,
    long: LongSteps,
) -> Settle {
    let (v_tol, a_tol) = tol;
    let t0 = sim.time;
    let slide_off = 0.05 * sim.model.width;
    let mut n = 0u64;
    let mut limit = max_s;
    let mut ke_at_check = f64::INFINITY;
    // Steps of rising kinetic energy, and whether the increment was found falling.
    let (mut rising, mut ke_last, mut falling) = (0u32, f64::INFINITY, false);
    let mut events_last = (sim.events().len(), sim.at_stop());
    loop {
        // A tractor that keeps gathering speed is falling, and still falling
        // when it speeds up again after an event (the axle landing on its
        // stop): long steps while nothing can switch.
        falling |= rising >= long.after;
        let long_step = if falling && rising >= RISING_WHILE_FALLING {
            match sim.advance_long(long.factor) {
                Ok(taken) => taken,
                Err(_) => return Settle::TimedOut,
            }
        } else {
            // The step after a long one keeps the springs' share (see
            // `Simulation::regular_frame`): its accelerations are not read either.
            let stiffened = sim.after_long_step();
            if sim.advance().is_err() {
                return Settle::TimedOut;
            }
            stiffened
        };
        n += 1;
        let ke = sim.kinetic_energy();
        // An event (the stop reached, a wheel lifting or landing) starts the
        // count again: the tractor may come to rest after it.
        let events = (sim.events().len(), sim.at_stop());
        rising = if ke > ke_last && events == events_last {
            rising + 1
        } else {
            0
        };
        (ke_last, events_last) = (ke, events);
        if sim.overturned() {
            return Settle::Overturned;
        }
        // A long step's accelerations are those of its stiffened matrix: the
        // settling test reads a regular step's.
        if !long_step && sim.contacts_at_rest(v_tol, a_tol) {
            let margin = sim.support_margin();
            if margin >= 0.0 {
                return Settle::Settled(margin);
            }
        }
        if n == 1 {
            // The residual force of this step is a_tol·m at most for a settled
            // state: the corrector aims at a hundredth of it.
            let target = CORRECTOR_TARGET * a_tol / sim.model.gravity;
            sim.correct_to_equilibrium(CORRECTOR_ITERATIONS, target, CORRECTOR_MAX_MOVE * sim.model.width);
            continue;
        }
        if !start_up.is_empty() && upslope_loaded(sim, upslope) && support_displacement(sim, start_up) > slide_off {
            return Settle::SlidOff;
        }
        if sim.time - t0 > limit {
            // A tractor still gathering speed is falling (onto its stop, or
            // over): hold the table until it lands, up to four times the limit.
            let ke = sim.kinetic_energy();
            if ke > ke_at_check && limit < 4.0 * max_s {
                ke_at_check = ke;
                limit += 0.25 * max_s;
                continue;
            }
            return Settle::TimedOut;
        }
        if sim.time - t0 > limit - 0.25 * max_s && ke_at_check.is_infinite() {
            ke_at_check = sim.kinetic_energy();
        }
    }
}

fn snapshot(sim: &Simulation<TiltTable>) -> TiltSnapshot {
    let mut s = TiltSnapshot {
        table_angle: 0.0,
        hinge_y_m: 0.0,
        table_sense: 0.0,
        rear_cog_m: [0.0; 3],
        rotation: [[0.0; 3]; 3],
        axle_angle_rad: 0.0,
        system_cog_m: [0.0; 3],
        contact_points_m: Vec::new(),
        normal_force_n: Vec::new(),
    };
    snapshot_into(sim, &mut s);
    s
}

/// [`snapshot`] into an existing one, reusing its buffers (taken at every
/// settled increment until the first lift).
fn snapshot_into(sim: &Simulation<TiltTable>, out: &mut TiltSnapshot) {
    let p = sim.pose();
    let m: Matrix3<f64> = p.rotation;
    let mut rot = [[0.0; 3]; 3];
    for (i, row) in rot.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = m[(i, j)];
        }
    }
    out.table_angle = sim.terrain.angle;
    out.hinge_y_m = sim.terrain.hinge_y;
    out.table_sense = sim.terrain.sense;
    out.rear_cog_m = p.rear_cog.into();
    out.rotation = rot;
    out.axle_angle_rad = p.axle_angle;
    out.system_cog_m = sim.system_cog().into();
    out.contact_points_m.clear();
    out.contact_points_m
        .extend(sim.contacts().iter().map(|c| <[f64; 3]>::from(c.patch)));
    out.normal_force_n.clear();
    out.normal_force_n.extend(sim.contacts().iter().map(|c| c.normal_force));
}

struct RunCtx {
    samples: Vec<TiltSample>,
    times: Vec<f64>,
    unsettled: usize,
    consecutive_unsettled: usize,
    stopped_unsettled: Option<f64>,
    overturn: Option<f64>,
    fell_upslope: Option<f64>,
    at_overturn: Option<TiltSnapshot>,
    at_first_lift: Option<TiltSnapshot>,
    /// The last settled state while no upslope group has lifted yet.
    last_settled: Option<TiltSnapshot>,
    upslope_loaded: Vec<bool>,
    start_up: Vec<f64>,
    slid_off: Option<f64>,
    /// The last settled states in table axes, with their angles and contact patterns.
    history: Vec<(f64, Configuration, Vec<bool>)>,
    /// The predictor's working configuration (kept to reuse its buffer).
    scratch: Configuration,
    hinge_y: f64,
    sense: f64,
    /// The side that rises.
    upslope: Side,
    /// When an increment may take long steps.
    long: LongSteps,
    /// The last table rotation and its angle, degrees ([`RunCtx::table_rotation`]).
    rotation_memo: Cell<(f64, Matrix3<f64>)>,
}

impl RunCtx {
    /// The tractor tipped over at table angle `angle`, rad: an overturn where
    /// its upslope side rose clear, else (its downslope side clear) a fall to
    /// the upslope side, which a tractor that does not stand there takes.
    fn tipped(&mut self, sim: &Simulation<TiltTable>, angle: f64) {
        self.at_overturn = Some(snapshot(sim));
        if sim.side_clearance(self.upslope.other()) > sim.side_clearance(self.upslope) {
            self.fell_upslope = Some(angle);
        } else {
            self.overturn = Some(angle);
        }
    }

    /// The table's rotation at `angle_deg`, kept for the next call: the
    /// predictor and the record of one increment ask at the same angle.
    fn table_rotation(&self, angle_deg: f64) -> Matrix3<f64> {
        let (kept_angle, kept) = self.rotation_memo.get();
        if kept_angle == angle_deg {
            return kept;
        }
        let t =
            nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), self.sense * angle_deg.to_radians()).into_inner();
        self.rotation_memo.set((angle_deg, t));
        t
    }

    /// Turn a configuration between world and table axes in place
    /// (`to_table`: world → table).
    fn transform(&self, c: &mut Configuration, angle_deg: f64, to_table: bool) {
        let mut t = self.table_rotation(angle_deg);
        let h = Vector3::new(0.0, self.hinge_y, 0.0);
        if to_table {
            t = t.transpose();
            c.rear_cog = t * (c.rear_cog - h);
        } else {
            c.rear_cog = h + t * c.rear_cog;
        }
        c.rotation = t * c.rotation;
        for d in &mut c.deflections {
            *d = t * *d;
        }
    }

    /// Keep a settled state for the predictor (the oldest entry's buffers are
    /// reused: no allocation per increment).
    fn remember(&mut self, sim: &Simulation<TiltTable>, angle_deg: f64) {
        let mut entry = if self.history.len() >= 2 {
            self.history.remove(0)
        } else {
            (0.0, sim.configuration(), Vec::new())
        };
        entry.0 = angle_deg;
        sim.configuration_into(&mut entry.1);
        self.transform(&mut entry.1, angle_deg, true);
        entry.2.clear();
        entry.2.extend(sim.contacts().iter().map(|c| c.normal_force > 0.0));
        self.history.push(entry);
    }

    /// Start the settling at `angle_deg` from the linear extrapolation of the
    /// last two equilibria (in table axes), when they are evenly spaced and
    /// no contact changed state between them: the continuation predictor
    /// that lets each increment settle from a nearby state.
    fn predict(&mut self, sim: &mut Simulation<TiltTable>, angle_deg: f64) {
        let [(a0, c0, p0), (a1, c1, p1)] = match self.history.as_slice() {
            [x, y] => [x, y],
            _ => return,
        };
        let (d_prev, d_next) = (a1 - a0, angle_deg - a1);
        if p0 != p1 || d_prev <= 0.0 || (d_next - d_prev).abs() > 1e-9 * d_prev.abs().max(1e-12) {
            return;
        }
        let mut pred = std::mem::take(&mut self.scratch);
        pred.rear_cog = c1.rear_cog * 2.0 - c0.rear_cog;
        pred.rotation = c1.rotation * c0.rotation.transpose() * c1.rotation;
        pred.axle_angle = 2.0 * c1.axle_angle - c0.axle_angle;
        pred.deflections.clear();
        pred.deflections
            .extend(c1.deflections.iter().zip(&c0.deflections).map(|(a, b)| a * 2.0 - b));
        self.transform(&mut pred, angle_deg, false);
        sim.set_configuration(&pred);
        self.scratch = pred;
    }

    /// A ramp sample: the moving state, counted as settled.
    fn record_ramp(&mut self, sim: &Simulation<TiltTable>) {
        self.record(sim, Some(sim.support_margin()));
    }

    /// Record the state; `settled`: the support margin the settling check
    /// found (`None`: not settled).
    fn record(&mut self, sim: &Simulation<TiltTable>, settled: Option<f64>) {
        let ng = sim.model.groups.len();
        let mut gf = vec![0.0; ng];
        for (c, p) in sim.contacts().iter().zip(&sim.model.contacts) {
            gf[p.group] += c.normal_force;
        }
        // The first record at which an upslope group carries nothing is the lift-off picture.
        if self.at_first_lift.is_none() {
            let mut lifted = false;
            for (gi, grp) in sim.model.groups.iter().enumerate() {
                if grp.side == self.upslope {
                    let loaded = gf[gi] > 0.0;
                    if self.upslope_loaded.len() == ng && self.upslope_loaded[gi] && !loaded {
                        lifted = true;
                    }
                }
            }
            if lifted {
                // A lift found in a state that did not settle (the tractor
                // tipping within the increment) would show the fall, not the
                // lift-off: the picture is then the last equilibrium before it,
                // one increment earlier.
                self.at_first_lift = match (settled, self.last_settled.take()) {
                    (None, Some(prev)) => Some(prev),
                    _ => Some(snapshot(sim)),
                };
            } else if settled.is_some() {
                match &mut self.last_settled {
                    Some(s) => snapshot_into(sim, s),
                    None => self.last_settled = Some(snapshot(sim)),
                }
            }
            self.upslope_loaded.clear();
            self.upslope_loaded.extend(gf.iter().map(|f| *f > 0.0));
        }
        let a = sim.terrain.angle;
        let disp = if self.start_up.is_empty() {
            0.0
        } else {
            downslope_displacement(sim, &self.start_up)
        };
        self.samples.push(TiltSample {
            angle: a,
            normal_force_n: sim.contacts().iter().map(|c| c.normal_force).collect(),
            group_force_n: gf,
            axle_angle: sim.axle_angle(),
            margin_m: settled.unwrap_or_else(|| sim.support_margin()),
            table_displacement_m: disp,
            friction_utilisation: {
                let (mut ft, mut lim) = (0.0, 0.0);
                for (c, p) in sim.contacts().iter().zip(&sim.model.contacts) {
                    ft += c.tangential_force.norm();
                    lim += p.props.friction.value * c.normal_force;
                }
                if lim > 0.0 {
                    ft / lim
                } else {
                    0.0
                }
            },
            settled: settled.is_some(),
        });
        self.times.push(sim.time);
    }

    /// Table angle of the first record at or after time `t`, degrees.
    fn angle_at_time(&self, t: f64) -> Option<f64> {
        self.times
            .iter()
            .position(|&ti| ti >= t)
            .map(|i| self.samples[i].angle)
            .or(self.overturn)
    }
}
