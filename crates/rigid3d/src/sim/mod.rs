//! The time integration of the multibody model on a terrain.
//!
//! # Why an own integrator
//!
//! The contacts switch on and off, stick and slip, and the tests need
//! events (lift-off, the axle stop, overturn) and an energy audit at every
//! step. A general ODE library would treat the Coulomb cap and the stiction
//! anchors (state that jumps when a contact slides) as a smooth right-hand
//! side and spend its error control on those kinks; a fixed-step explicit
//! scheme with the step taken from the stiffest contact mode costs one force
//! evaluation per step and gives bit-identical results on every machine.
//!
//! The scheme is semi-implicit (symplectic) Euler in leapfrog form: the
//! velocities live at half steps, `u(n+½) = u(n−½) + h M⁻¹(Q − b)` with the
//! forces at `q(n)`, then `q(n+1) = q(n) + h u(n+½)` (the orientation by the
//! exact rotation for a constant angular velocity over the step). For the
//! conservative forces this is second order and keeps the energy error
//! bounded (no drift), which the audit checks; dampers and friction use the
//! half-step velocity `u(n−½)`, which is first order but dissipative in the
//! right sense. The step is `0.3/ω_max` from the largest eigenvalue of `M⁻¹K`
//! of the contact springs (the tilt test takes `0.5/ω_max`), at most
//! `0.8/γ_max` from that of `M⁻¹C` of the dampers, well inside the stability
//! limit of the damped scheme.
//!
//! # Implicit damping
//!
//! Stiff, critically damped contacts (the tilt test's) have overdamped modes
//! whose rate `γ_max` limits the explicit step well below the stiffness
//! limit: by a factor 2.7 on the reference 4WD, whose light front axle rolls
//! against its stop damper. Beyond `h·γ_max = 0.8` the dampers in their
//! linear range (a pressing normal damper, a sticking tangential one, the
//! engaged stop) act with the mid-step velocity instead (trapezoidal rule:
//! one 7×7 solve of `M + h/2·C` per step), which is stable for any damping
//! while `h·ω_max < 2`; the step is then limited to `4/γ_max`. The settled
//! states do not depend on it (the dampers carry nothing at rest); measured
//! on the tilt test: the same angles to 10⁻⁵° and energy errors of the same
//! size, at 2.7 times the step on the 4WD. Where the damping limit does not
//! bind (the realistic driving presets) the scheme stays explicit.
//!
//! # The phases of a step
//!
//! [`Simulation::advance`] calls them by name, each in its own file:
//! `contact_law` (the contact forces, the axle stop, the implicit dampers'
//! settling and, after the solve, the forces that acted and the update of
//! the anchors), `step` (the step size, the solve, the kick, the energy
//! audit, the drift), `events` (lift-off, touch-down, the stop, the
//! overturn), `linalg` (the fixed-size vectors and solves), `long_step`
//! (long steps over the slow part of a fall, docs/methods.md §8),
//! `quasi_static` (configurations, the static residual and its Newton
//! correction) and `support` (the support margin).

mod contact_law;
mod events;
mod linalg;
mod long_step;
mod quasi_static;
mod step;
mod support;

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use overturn_model::Body;

use self::contact_law::{GenVectors, Kin, StepLoads, StopState};
use self::linalg::{rows7, M7, V7};
use self::step::StepFrame;
use super::audit::EnergyAudit;
use super::model::{point_velocity, Model, Vec7, WheelDrive};
use super::terrain::Terrain;
use super::Rigid3dError;

/// Inputs that can change during a run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Inputs {
    /// Rim or belt speeds of the drive channels, m/s (tracks: right, left;
    /// wheels: rear-right, rear-left).
    pub channel_speed: [f64; 2],
    /// Steer angles of the front-right and front-left wheels, rad (positive
    /// to the left, about the vehicle z axis).
    pub steer: [f64; 2],
    /// Split the mean of the two channel speeds between them so that their
    /// longitudinal forces stay equal (an ideal open differential).
    pub open_differential: bool,
}

/// State of one contact point after the last step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ContactState {
    /// Contact point in world axes, m.
    pub point: Vector3<f64>,
    /// Gap to the surface, m (negative: penetration).
    pub gap: f64,
    /// Normal force, N.
    pub normal_force: f64,
    /// Tangential force on the tractor, world axes, N.
    pub tangential_force: Vector3<f64>,
    /// Tangential spring deflection (anchored stiction spring), world axes, m.
    pub deflection: Vector3<f64>,
    /// At the Coulomb limit in the last step.
    pub sliding: bool,
    /// Slip velocity (tangential), m/s.
    pub slip_velocity: Vector3<f64>,
    /// Tangential spring energy counted at the last force evaluation, J.
    pub stored_tangential: f64,
    /// Where the load acts on the ground, world axes, m: the contact patch
    /// of a tyre (the rim point less the tyre's deflection), the shoe point of
    /// a track.
    pub patch: Vector3<f64>,
}

/// A discrete event of a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactEvent {
    /// Every point of a contact group lost its load.
    GroupLift {
        /// Time, s.
        time_s: f64,
        /// Group index.
        group: usize,
    },
    /// A group took load again.
    GroupTouch {
        /// Time, s.
        time_s: f64,
        /// Group index.
        group: usize,
    },
    /// The pivoting axle reached an oscillation stop.
    StopReached {
        /// Time, s.
        time_s: f64,
        /// Oscillation angle, rad.
        angle: f64,
    },
    /// The tractor overturned: every contact of one side or end lifted clear.
    Overturn {
        /// Time, s.
        time_s: f64,
    },
}

/// Pose of the tractor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// World position of the rear body's CoG, m.
    pub rear_cog: Vector3<f64>,
    /// Rotation from vehicle to world axes.
    pub rotation: Matrix3<f64>,
    /// Front axle oscillation, rad.
    pub axle_angle: f64,
}

/// The positional state of a simulation (no velocities).
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    /// World position of the rear body's CoG, m.
    pub rear_cog: Vector3<f64>,
    /// Rotation from vehicle to world axes.
    pub rotation: Matrix3<f64>,
    /// Front axle oscillation, rad.
    pub axle_angle: f64,
    /// Anchored tangential spring deflections, world axes, m.
    pub deflections: Vec<Vector3<f64>>,
}

impl Default for Configuration {
    fn default() -> Self {
        Configuration {
            rear_cog: Vector3::zeros(),
            rotation: Matrix3::identity(),
            axle_angle: 0.0,
            deflections: Vec::new(),
        }
    }
}

/// A running simulation.
#[derive(Debug, Clone)]
pub struct Simulation<T: Terrain> {
    /// The model.
    pub model: Model,
    /// The ground.
    pub terrain: T,
    /// Inputs (speeds, steer).
    pub inputs: Inputs,
    /// Time step, s.
    pub step: f64,
    /// Time, s.
    pub time: f64,
    r: Vector3<f64>,
    q: UnitQuaternion<f64>,
    phi: f64,
    u_half: Vec7,
    u_now: Vec7,
    acc: Vec7,
    contacts: Vec<ContactState>,
    kin: Vec<Kin>,
    /// The contacts' generalised vectors (implicit damping only).
    gen: Vec<GenVectors>,
    gamma_max: f64,
    /// The slowest contact mode's natural frequency, rad/s (the long steps'
    /// bound on a contact's rebound).
    omega_min: f64,
    rigid_inverse: Option<Matrix3<f64>>,
    group_loaded: Vec<bool>,
    at_stop: bool,
    overturned: bool,
    events: Vec<ContactEvent>,
    steps: u64,
    audit: EnergyAudit,
    last_in_power: f64,
    last_diss_power: f64,
    last_patch_power: f64,
    audit_started: bool,
    overturn_clearance: f64,
    /// The last step's drift, s (0 before the first step).
    last_drift: f64,
    /// The static corrector's saved configurations (its start, and the state
    /// before a trial iteration), kept so that a correction allocates nothing.
    corrector_saved: [Configuration; 2],
    /// Book a move to rest as ground work at the next contact pass instead
    /// of at once ([`Simulation::defer_ground_work`]).
    defer_ground_work: bool,
    /// The energy before a move to rest whose ground work is not booked yet
    /// (kinetic plus stored, J).
    pending_ground_work: Option<f64>,
}

/// Safety factor on the stiffest contact mode: `h = 0.3/ω_max` (the default
/// step). Larger steps let a parked tyre near its sliding limit creep (a
/// lightly damped tangential mode ratchets its anchor downhill: at
/// 0.35/ω_max the box on its file tyres 2° below atan μ creeps 0.5 m in
/// 60 s), so the general default stays here.
pub const STEP_FACTOR_STIFFNESS: f64 = 0.3;

/// Largest `h·ω_max` a step given by the user may have: half the leapfrog's
/// stability limit of 2.
pub const MAX_STEP_OMEGA: f64 = 1.0;

/// How far below the default step a given step may go: the default already
/// resolves the stiffest contact mode, so a step 100 times shorter changes no
/// answer and only multiplies the run's work (a step of 1e-12 s would take
/// years).
pub const MAX_STEP_REDUCTION: f64 = 100.0;

/// The default step of a test, `min(factor/ω_max, 4/γ_max, cap)`: the step
/// taken when none is given, and the one a given step's bounds name and
/// are read against.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DefaultStep {
    /// `h·ω_max` of the stiffest contact mode.
    pub factor: f64,
    /// Longest step, s (`f64::INFINITY`: none).
    pub cap: f64,
}

impl DefaultStep {
    /// The general default, `0.3/ω_max` ([`STEP_FACTOR_STIFFNESS`]).
    pub const GENERAL: DefaultStep = DefaultStep {
        factor: STEP_FACTOR_STIFFNESS,
        cap: f64::INFINITY,
    };
}

/// Explicit (lagged) damping is used while `h·γ_max ≤ 0.8`; beyond it the
/// dampers act implicitly (see [`Simulation::advance`]).
pub const STEP_FACTOR_DAMPING: f64 = 0.8;
/// With implicit damping the scheme is stable for any damping while
/// `h·ω_max < 2`; `h ≤ 4/γ_max` keeps the fastest overdamped mode from
/// overshooting its rest by more than a third in a step.
pub const STEP_FACTOR_DAMPING_IMPLICIT: f64 = 4.0;

impl<T: Terrain> Simulation<T> {
    /// Place the tractor on the terrain with its vehicle origin above the
    /// world point `(x, y)`, heading `heading` rad from the world x axis, its
    /// vehicle z axis along the surface normal, every contact just touching.
    /// `step`: time step, s (`None`: chosen from the contact stiffness, the
    /// general [`DefaultStep::GENERAL`]).
    pub fn new(
        model: Model,
        terrain: T,
        x: f64,
        y: f64,
        heading: f64,
        step: Option<f64>,
    ) -> Result<Self, Rigid3dError> {
        Self::with_default_step(model, terrain, x, y, heading, step, DefaultStep::GENERAL)
    }

    /// [`Simulation::new`] with the default step of a test: taken where
    /// `step` is `None`, and named by the refusal of a given step beyond
    /// its bounds (at most `1/ω_max`, at least a hundredth of the default).
    pub fn with_default_step(
        model: Model,
        terrain: T,
        x: f64,
        y: f64,
        heading: f64,
        step: Option<f64>,
        default: DefaultStep,
    ) -> Result<Self, Rigid3dError> {
        let guess = Vector3::new(x, y, 0.0);
        let s = terrain.surface(&guess);
        let n = s.normal;
        let origin = guess - Vector3::z() * (s.gap / n.z.max(1e-9));
        let hx = Vector3::new(heading.cos(), heading.sin(), 0.0);
        let xa = (hx - n * hx.dot(&n)).normalize();
        let ya = n.cross(&xa);
        let rot = Matrix3::from_columns(&[xa, ya, n]);
        let q = UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(rot));
        // Start sunk by the mean static deflection, so that settling is a small transient.
        let k_total: f64 = model.contacts.iter().map(|c| c.props.normal_stiffness.value).sum();
        let sink = if k_total > 0.0 {
            model.total_mass() * model.gravity * n.z / k_total
        } else {
            0.0
        };
        let r = origin + rot * model.rear_cog - n * sink;
        let nc = model.contacts.len();
        let ng = model.groups.len();
        let clearance = 0.25 * model.width.min(model.length);
        let mut sim = Simulation {
            model,
            terrain,
            inputs: Inputs::default(),
            step: 0.0,
            time: 0.0,
            r,
            q,
            phi: 0.0,
            u_half: Vec7::zeros(),
            u_now: Vec7::zeros(),
            acc: Vec7::zeros(),
            contacts: vec![ContactState::default(); nc],
            kin: vec![Kin::default(); nc],
            gen: vec![[[0.0; 7]; 6]; nc],
            gamma_max: 0.0,
            omega_min: 0.0,
            rigid_inverse: None,
            group_loaded: vec![true; ng],
            at_stop: false,
            overturned: false,
            events: Vec::new(),
            steps: 0,
            audit: EnergyAudit::default(),
            last_in_power: 0.0,
            last_diss_power: 0.0,
            last_patch_power: 0.0,
            audit_started: false,
            overturn_clearance: clearance,
            last_drift: 0.0,
            corrector_saved: Default::default(),
            defer_ground_work: false,
            pending_ground_work: None,
        };
        if sim.model.front.is_none() {
            sim.rigid_inverse = Some(
                sim.model
                    .rear_inertia
                    .try_inverse()
                    .ok_or_else(|| Rigid3dError::Numerical("the inertia tensor is singular".into()))?,
            );
        }
        let (omega_min, _, gamma_max) = sim.contact_modes();
        sim.gamma_max = gamma_max.max(0.0);
        sim.omega_min = omega_min;
        if let Some(h) = step.filter(|h| !(h.is_finite() && *h > 0.0)) {
            return Err(Rigid3dError::invalid("step_s", h, "must be a positive number"));
        }
        let default_step = sim.stable_step_with(default.factor)?.min(default.cap);
        let h = match step {
            Some(h) => {
                // The leapfrog is stable below 2/ω_max; half of that keeps the
                // contact-switching energy error O((hω)²) in bounds.
                let (omega, _) = sim.fastest_modes();
                if omega.is_finite() && omega > 0.0 && h * omega > MAX_STEP_OMEGA {
                    return Err(Rigid3dError::invalid(
                        "step_s",
                        h,
                        format!(
                            "must not exceed {:.3e} s ({MAX_STEP_OMEGA}/ω_max, half the integrator's stability limit, with the stiffest contact mode ω_max = {omega:.1} rad/s; the default is {default_step:.3e} s)",
                            MAX_STEP_OMEGA / omega,
                        ),
                    ));
                }
                if h < default_step / MAX_STEP_REDUCTION {
                    return Err(Rigid3dError::invalid(
                        "step_s",
                        h,
                        format!(
                            "must be at least {:.3e} s: a step more than {MAX_STEP_REDUCTION} times below the default ({default_step:.3e} s) changes no answer and multiplies the work",
                            default_step / MAX_STEP_REDUCTION
                        ),
                    ));
                }
                h
            }
            None => default_step,
        };
        sim.step = h;
        Ok(sim)
    }

    /// Current pose.
    pub fn pose(&self) -> Pose {
        Pose {
            rear_cog: self.r,
            rotation: self.q.to_rotation_matrix().into_inner(),
            axle_angle: self.phi,
        }
    }

    /// Front axle oscillation, rad.
    pub fn axle_angle(&self) -> f64 {
        self.phi
    }

    /// Generalised velocities at the last full step `[v, ω (vehicle axes), φ̇]`.
    pub fn velocities(&self) -> Vec7 {
        self.u_now
    }

    /// Contact states after the last step.
    pub fn contacts(&self) -> &[ContactState] {
        &self.contacts
    }

    /// Events so far (at most 10 000 are kept).
    pub fn events(&self) -> &[ContactEvent] {
        &self.events
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The energy audit.
    pub fn audit(&self) -> &EnergyAudit {
        &self.audit
    }

    /// Has the overturn event fired?
    pub fn overturned(&self) -> bool {
        self.overturned
    }

    /// Has the axle reached a stop (currently engaged)?
    pub fn at_stop(&self) -> bool {
        self.at_stop
    }

    /// System CoG, world axes, m.
    pub fn system_cog(&self) -> Vector3<f64> {
        let p = self.pose();
        self.model.system_cog(&p.rear_cog, &p.rotation, p.axle_angle)
    }

    /// Kinetic energy now, J.
    pub fn kinetic_energy(&self) -> f64 {
        self.audit.kinetic_j
    }

    /// World position of a vehicle-axes point of the rear body, m.
    pub fn rear_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.r + self.q.to_rotation_matrix() * (p - self.model.rear_cog)
    }

    /// World position of a contact group's reference point (wheel centre,
    /// or the centre of a track's ground run), m.
    pub fn group_centre(&self, g: usize) -> Vector3<f64> {
        let grp = &self.model.groups[g];
        let c = grp.centre;
        match (&self.model.front, grp.body) {
            (Some(f), Body::Front) => {
                let rx = Model::front_rotation(self.phi);
                self.r + self.q.to_rotation_matrix() * (f.pivot - self.model.rear_cog + rx * (c - f.pivot))
            }
            _ => self.rear_point(&c),
        }
    }

    /// Largest speed of any contact point relative to the surface under it, m/s.
    pub fn max_contact_speed(&self) -> f64 {
        let rot = self.q.to_rotation_matrix().into_inner();
        let mut vmax: f64 = 0.0;
        for k in &self.kin {
            let v = point_velocity(&self.u_now, &rot, &k.rho, k.sigma.as_ref()) - k.surface_velocity;
            vmax = vmax.max(v.norm());
        }
        vmax
    }

    /// Largest acceleration of any loaded contact point in the last step
    /// (from the generalised accelerations, without the velocity terms), m/s².
    pub fn max_contact_acceleration(&self) -> f64 {
        let rot = self.q.to_rotation_matrix().into_inner();
        let mut amax: f64 = 0.0;
        for k in self.kin.iter().filter(|k| k.active) {
            amax = amax.max(point_velocity(&self.acc, &rot, &k.rho, k.sigma.as_ref()).norm());
        }
        amax
    }

    /// Whether every contact point moves slower than `v_tol` (m/s) relative
    /// to the surface and every loaded one accelerates less than `a_tol`
    /// (m/s²): [`Simulation::max_contact_speed`] `< v_tol` and
    /// [`Simulation::max_contact_acceleration`] `< a_tol`, the same answer,
    /// stopping at the first point that fails (a settling test asks it
    /// every step, and a falling tractor fails at once).
    pub fn contacts_at_rest(&self, v_tol: f64, a_tol: f64) -> bool {
        // The maxima start at 0 and pass over NaN: so do these tests.
        if !(0.0 < v_tol && 0.0 < a_tol) {
            return false;
        }
        let rot = self.q.to_rotation_matrix().into_inner();
        for k in &self.kin {
            let v = point_velocity(&self.u_now, &rot, &k.rho, k.sigma.as_ref()) - k.surface_velocity;
            if v.norm() >= v_tol {
                return false;
            }
        }
        for k in self.kin.iter().filter(|k| k.active) {
            if point_velocity(&self.acc, &rot, &k.rho, k.sigma.as_ref()).norm() >= a_tol {
                return false;
            }
        }
        true
    }

    /// Restart the energy audit from the current state.
    pub fn restart_audit(&mut self) {
        self.audit_started = false;
    }

    /// Integrate `n` steps (stops early, returning `false`, if the state
    /// stops being finite).
    pub fn run_steps(&mut self, n: u64) -> Result<(), Rigid3dError> {
        for _ in 0..n {
            self.advance()?;
        }
        Ok(())
    }

    /// Integrate for `duration` seconds.
    pub fn run_for(&mut self, duration: f64) -> Result<(), Rigid3dError> {
        let n = (duration / self.step).round().max(0.0) as u64;
        self.run_steps(n)
    }

    /// One step of the integrator (right after a long step,
    /// [`Simulation::advance_long`], with the springs' share kept, see
    /// `Simulation::regular_frame`).
    ///
    /// One pass over the contacts evaluates the forces with the lagging
    /// half-step velocity, in each contact's own axes (normal, lateral,
    /// forward), and keeps the generalised vectors of those axes at the rim
    /// point (velocities) and at the contact patch (forces). With implicit
    /// damping ([`Simulation::implicit_damping`]) the dampers of the contacts
    /// in their linear range (pressing, sticking) and of the stop act with the
    /// mid-step velocity `ū = (u(n−½) + u(n+½))/2` (trapezoidal rule): the
    /// solve is `(M + h/2·C)·Δu = h·(Q(u(n−½)) − b)`, `C = Σ c·g_patch·g_rimᵀ`.
    /// A damper whose implicit force would pull, or exceed the Coulomb limit,
    /// is switched to its clamped or capped force and the step is solved
    /// again (a contact only ever leaves the linear set, so this ends).
    ///
    /// The three large phases (the contact pass, the solve, the contact
    /// update) and the events stay out of line (`#[inline(never)]`), the
    /// small ones are inlined: measured by instruction counts, one fully
    /// inlined step spends more on moving its state around the stack.
    pub fn advance(&mut self) -> Result<(), Rigid3dError> {
        let frame = self.regular_frame();
        let mut loads = self.contact_forces(&frame);
        self.book_pending_ground_work(&frame.rot);
        let mut stop = self.axle_stop(&frame, &mut loads);
        let (m_rows, b) = self.mass_rows(&frame);
        let (acc, _) = self.accelerations(&frame, &mut loads, &mut stop, &m_rows, &b)?;
        self.complete_step(&frame, &m_rows, &acc, &mut loads, stop.as_ref())
    }

    /// The mass matrix (as rows) and the velocity terms at `u(n−½)`.
    #[inline(always)]
    fn mass_rows(&self, frame: &StepFrame) -> (M7, V7) {
        let (m, b) = self
            .model
            .mass_and_bias_with(&frame.rot, frame.front.as_ref(), &self.u_half);
        (rows7(&m), b.into())
    }

    /// The phases after the solve: the kick, the contacts' update, the audit,
    /// the events and the drift.
    #[inline(always)]
    fn complete_step(
        &mut self,
        frame: &StepFrame,
        m_rows: &M7,
        acc: &V7,
        loads: &mut StepLoads,
        stop: Option<&StopState>,
    ) -> Result<(), Rigid3dError> {
        let (u_lead, u_now) = self.kick(frame, acc)?;
        // Open differential: equal longitudinal spring deflection on the two channels.
        if self.inputs.open_differential {
            self.update_differential(&u_lead, frame.h_drift);
        }
        let powers = self.update_contacts(frame, stop, &u_lead, &u_now, loads);
        self.book_energy(frame, m_rows, &u_lead, loads, &powers, stop);
        self.detect_events();
        self.drift(&u_lead, frame.h_drift);
        Ok(())
    }

    /// Set the drive of every contact of a group.
    pub fn set_group_drive(&mut self, group: usize, drive: WheelDrive) {
        for p in &mut self.model.contacts {
            if p.group == group {
                p.drive = drive;
            }
        }
    }
}
