//! The contact law of a step: the spring–damper normal force that never
//! pulls, the anchored tangential spring capped by Coulomb friction (the
//! slider), the axle stop, and, after the solve, the forces that acted and
//! the update of the anchored deflections (slip, relaxation with the
//! distance rolled).

use nalgebra::{Matrix3, Vector3};
use overturn_model::Body;

use super::linalg::{dot7, generalised_axis, ger_terms, M7, V7};
use super::step::StepFrame;
use super::Simulation;
use crate::contact::PointProperties;
use crate::model::{ContactPoint, ContactShape, Model, WheelDrive};
use crate::terrain::Terrain;

/// Per-step state of one contact, kept between the force pass, the solve and
/// the update of the deflections. Forces and velocities are held in the
/// contact's own axes: normal, lateral, forward (index 0, 1, 2).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Kin {
    pub(super) rho: Vector3<f64>,
    pub(super) sigma: Option<Vector3<f64>>,
    normal: Vector3<f64>,
    forward: Vector3<f64>,
    lateral: Vector3<f64>,
    pub(super) surface_velocity: Vector3<f64>,
    rim_speed: f64,
    pub(super) active: bool,
    /// A wheel (its load acts at the contact patch).
    wheel: bool,
    /// A free-rolling wheel (lateral force only).
    free: bool,
    /// The contact axes in vehicle axes.
    axes: [Vector3<f64>; 3],
    /// Surface velocity along the axes, m/s.
    surf: [f64; 3],
    /// Velocity relative to the surface at the lagging half step, m/s.
    v_lag: [f64; 3],
    /// Penetration, m.
    delta: f64,
    /// Tangential deflection (lateral, forward) at the start of the step, m.
    d_in: [f64; 2],
    /// The same after the slider, m.
    defl: [f64; 2],
    /// Rim point less the point where the force acts, vehicle axes, m.
    shift: Vector3<f64>,
    /// Force at the lagging velocity (the explicit part), N.
    force_x: [f64; 3],
    /// Force that acted over the step, N.
    force: [f64; 3],
    /// Spring part of the force, N.
    spring: [f64; 3],
    /// Anchor slip dissipation of the step, J.
    slide: f64,
    /// The normal damper is in its linear range and treated implicitly.
    lin_n: bool,
    /// The tangential damper is in its linear range (sticking) and treated implicitly.
    lin_t: bool,
    /// The implicit normal force would pull: the normal force is zero.
    clamp: bool,
    /// At the Coulomb limit this step.
    sliding: bool,
    /// The implicit tangential force would exceed the Coulomb limit: the
    /// limit and the force's direction (lateral, forward).
    cap: Option<(f64, [f64; 2])>,
}

impl Kin {
    /// Forces at the lagging velocity (or with the clamp or cap decided by
    /// the implicit pass); returns whether the normal and tangential dampers
    /// act linearly.
    #[inline(always)]
    fn explicit_forces(&mut self, pr: &PointProperties) -> (bool, bool) {
        let (kn, cn) = (pr.normal_stiffness.value, pr.normal_damping.value);
        let (kt, ct) = (pr.tangential_stiffness.value, pr.tangential_damping.value);
        let fn_spring = kn * self.delta;
        let trial = fn_spring - cn * self.v_lag[0];
        let (fnorm, lin_n) = if self.clamp {
            (0.0, false)
        } else {
            (trial.max(0.0), trial > 0.0)
        };
        let vs = self.slip(&self.v_lag);
        let fsp = [-kt * self.d_in[0], -kt * self.d_in[1]];
        let trial_t = [fsp[0] - ct * vs[0], fsp[1] - ct * vs[1]];
        let (limit, ft, lin_t) = match self.cap {
            Some((limit, dir)) => (limit, [dir[0] * limit, dir[1] * limit], false),
            None => {
                let limit = pr.friction.value * fnorm;
                let ftn = (trial_t[0] * trial_t[0] + trial_t[1] * trial_t[1]).sqrt();
                if ftn > limit {
                    let s = if ftn > 0.0 { limit / ftn } else { 0.0 };
                    (limit, [trial_t[0] * s, trial_t[1] * s], false)
                } else {
                    (limit, trial_t, true)
                }
            }
        };
        self.defl = self.d_in;
        self.slide = 0.0;
        let fsn = (fsp[0] * fsp[0] + fsp[1] * fsp[1]).sqrt();
        if !lin_t && fsn > limit {
            // The slider: the anchor slips by what the spring cannot hold,
            // dissipating the limit force times the slip distance.
            let s = limit / fsn;
            self.defl = [self.d_in[0] * s, self.d_in[1] * s];
            let dn = (self.defl[0] * self.defl[0] + self.defl[1] * self.defl[1]).sqrt();
            let (e0, e1) = (self.d_in[0] - self.defl[0], self.d_in[1] - self.defl[1]);
            self.slide = kt * dn * (e0 * e0 + e1 * e1).sqrt();
        }
        self.spring = [fn_spring, -kt * self.defl[0], -kt * self.defl[1]];
        self.force_x = [fnorm, ft[0], ft[1]];
        self.sliding = !lin_t;
        (lin_n, lin_t)
    }

    /// Does this loaded contact stay in its regime (pressing, sticking)
    /// over a long step of `h` seconds taken `h_last` after its last force
    /// evaluation, at the generalised velocity `u` and acceleration `acc`?
    /// The penetration may not close, nor the tangential force reach 90 % of
    /// the Coulomb limit, within `safety` times what the velocity and the
    /// acceleration give over the step, and the contact's rebound at the
    /// slowest contact mode `omega_min` (amplitude `|v|/ω`) may not take it
    /// off the ground; `deflection` is its anchored deflection now.
    pub(super) fn keeps_regime(
        &self,
        (u, acc): (&V7, &V7),
        pr: &PointProperties,
        deflection: f64,
        omega_min: f64,
        (h, h_last, safety): (f64, f64, f64),
    ) -> bool {
        if self.sliding {
            return false;
        }
        let v = self.velocity(u);
        // The point's acceleration along the normal (the surface's velocity
        // that `velocity` takes off added back).
        let a_n = self.velocity(acc)[0] + self.surf[0];
        let (kn, cn) = (pr.normal_stiffness.value, pr.normal_damping.value);
        let (kt, ct) = (pr.tangential_stiffness.value, pr.tangential_damping.value);
        // The least penetration over the step and the least normal force.
        let reach = h * safety;
        let delta = self.delta - v[0] * h_last - v[0].max(0.0) * reach - 0.5 * a_n.abs() * reach * reach;
        let rebound = safety * v[0].abs() / omega_min.max(1e-9);
        let fnorm = kn * delta - cn * v[0].abs() * safety;
        if delta <= rebound || fnorm <= 0.0 {
            return false;
        }
        let vs = self.slip(&v);
        let slip = (vs[0] * vs[0] + vs[1] * vs[1]).sqrt();
        let ft = kt * (deflection + slip * (h_last + reach)) + ct * slip * safety;
        ft <= LONG_STEP_FRICTION_MARGIN * pr.friction.value * fnorm
    }

    /// Does this contact, clear of the ground by `gap` at its last force
    /// evaluation `h_last` ago, stay clear over a long step of `h` seconds
    /// with `safety` times its approach at the velocity `u` and the
    /// acceleration `acc`?
    pub(super) fn stays_clear(
        &self,
        (u, acc): (&crate::model::Vec7, &crate::model::Vec7),
        rot: &Matrix3<f64>,
        gap: f64,
        (h, h_last, safety): (f64, f64, f64),
    ) -> bool {
        let v = super::point_velocity(u, rot, &self.rho, self.sigma.as_ref()) - self.surface_velocity;
        let a = super::point_velocity(acc, rot, &self.rho, self.sigma.as_ref());
        let (rate, a_n) = (self.normal.dot(&v), self.normal.dot(&a));
        let reach = h * safety;
        gap + rate * h_last + rate.min(0.0) * reach - 0.5 * a_n.abs() * reach * reach > 0.0
    }

    /// Slip velocity (lateral, forward): the tangential velocity less the rim's.
    #[inline]
    fn slip(&self, v: &[f64; 3]) -> [f64; 2] {
        if self.free {
            [v[1], 0.0]
        } else {
            [v[1], v[2] - self.rim_speed]
        }
    }

    /// The generalised vectors where the force acts: a tyre's load acts at
    /// its contact patch on the ground, which the anchored deflection leaves
    /// behind the rim and the compression above it: lateral tyre deflection
    /// shortens the tipping lever, and the side force acts at ground level,
    /// not at the depth of the penetration. A track's acts at the shoe.
    #[inline(always)]
    fn patch_axes(&mut self, g: Option<&mut GenVectors>) {
        let a = &self.axes;
        self.shift = if self.wheel {
            a[1] * self.defl[0] + a[2] * self.defl[1] - a[0] * self.delta
        } else {
            Vector3::zeros()
        };
        let Some(g) = g else {
            return;
        };
        let (rim, patch) = g.split_at_mut(3);
        patch.copy_from_slice(rim);
        if !self.wheel {
            return;
        }
        let sh = self.shift;
        for k in 0..3 {
            let m = sh.cross(&a[k]);
            let gp = &mut patch[k];
            gp[3] -= m.x;
            gp[4] -= m.y;
            gp[5] -= m.z;
            if self.sigma.is_some() {
                gp[6] -= sh.y * a[k].z - sh.z * a[k].y;
            }
        }
    }

    /// Add the explicit generalised force (at the patch) and the linear
    /// dampers' matrix `Σ c·g_patch·g_rimᵀ` (on a long step `Σ (c + κ·k)·…`,
    /// [`StepFrame::kappa`]).
    #[inline]
    fn add_to(&self, q: &mut V7, c: &mut M7, g: Option<&GenVectors>, pr: &PointProperties, kappa: f64) {
        let f = &self.force_x;
        let fw = self.normal * f[0] + self.lateral * f[1] + self.forward * f[2];
        let fb = self.axes[0] * f[0] + self.axes[1] * f[1] + self.axes[2] * f[2];
        let rho_p = self.rho - self.shift;
        let m = rho_p.cross(&fb);
        q[0] += fw.x;
        q[1] += fw.y;
        q[2] += fw.z;
        q[3] += m.x;
        q[4] += m.y;
        q[5] += m.z;
        if let Some(s) = &self.sigma {
            let sp = s - self.shift;
            q[6] += sp.y * fb.z - sp.z * fb.y;
        }
        let Some(g) = g else {
            return;
        };
        if !(self.lin_n || self.lin_t) {
            return;
        }
        // A rear-body point does not move with the axle: its vectors end in 0.
        if self.sigma.is_some() {
            self.add_dampers::<7>(c, g, pr, kappa);
        } else {
            self.add_dampers::<6>(c, g, pr, kappa);
        }
    }

    /// The linear dampers' rank-one terms `(c + κ·k)·g_patch·g_rimᵀ`
    /// (normal, lateral, forward) on the leading `N × N` block of `c`.
    #[inline(never)]
    fn add_dampers<const N: usize>(&self, c: &mut M7, g: &GenVectors, pr: &PointProperties, kappa: f64) {
        let cn = pr.normal_damping.value + kappa * pr.normal_stiffness.value;
        let ct = pr.tangential_damping.value + kappa * pr.tangential_stiffness.value;
        match (self.lin_n, self.lin_t, self.free) {
            (true, true, false) => ger_terms::<N, 3>(c, [cn, ct, ct], [&g[3], &g[4], &g[5]], [&g[0], &g[1], &g[2]]),
            (true, true, true) => ger_terms::<N, 2>(c, [cn, ct], [&g[3], &g[4]], [&g[0], &g[1]]),
            (true, false, _) => ger_terms::<N, 1>(c, [cn], [&g[3]], [&g[0]]),
            (false, true, false) => ger_terms::<N, 2>(c, [ct, ct], [&g[4], &g[5]], [&g[1], &g[2]]),
            (false, true, true) => ger_terms::<N, 1>(c, [ct], [&g[4]], [&g[1]]),
            (false, false, _) => {}
        }
    }

    /// Velocity along the axes, relative to the surface, for the generalised
    /// velocity `u` (`ω × ρ` in vehicle axes projected on the contact axes
    /// there, the CoG velocity in world axes).
    #[inline(always)]
    fn velocity(&self, u: &V7) -> [f64; 3] {
        let mut rel = Vector3::new(u[3], u[4], u[5]).cross(&self.rho);
        if let Some(s) = &self.sigma {
            rel.y -= u[6] * s.z;
            rel.z += u[6] * s.y;
        }
        let v = Vector3::new(u[0], u[1], u[2]);
        let a = &self.axes;
        [
            self.normal.dot(&v) + a[0].dot(&rel) - self.surf[0],
            self.lateral.dot(&v) + a[1].dot(&rel) - self.surf[1],
            self.forward.dot(&v) + a[2].dot(&rel) - self.surf[2],
        ]
    }

    /// The implicit forces at `ū` (on a long step with the springs' share,
    /// `κ·k`): returns true (and switches the damper to its clamped or capped
    /// force) if the normal one would pull or the tangential one exceed the
    /// Coulomb limit.
    fn settle_implicit(&mut self, u_bar: &V7, g: &mut GenVectors, pr: &PointProperties, kappa: f64) -> bool {
        let v = self.velocity(u_bar);
        let fnorm = if self.lin_n {
            self.force_x[0] - (pr.normal_damping.value + kappa * pr.normal_stiffness.value) * (v[0] - self.v_lag[0])
        } else {
            self.force_x[0]
        };
        if self.lin_n && fnorm < 0.0 {
            self.clamp = true;
            self.cap = None;
        } else if self.lin_t {
            let ct = pr.tangential_damping.value + kappa * pr.tangential_stiffness.value;
            let (vs, vl) = (self.slip(&v), self.slip(&self.v_lag));
            let ft = [
                self.force_x[1] - ct * (vs[0] - vl[0]),
                self.force_x[2] - ct * (vs[1] - vl[1]),
            ];
            let limit = pr.friction.value * fnorm.max(0.0);
            let ftn = (ft[0] * ft[0] + ft[1] * ft[1]).sqrt();
            if ftn <= limit {
                return false;
            }
            let dir = if ftn > 0.0 {
                [ft[0] / ftn, ft[1] / ftn]
            } else {
                [0.0, 0.0]
            };
            self.cap = Some((limit, dir));
        } else {
            return false;
        }
        let (lin_n, lin_t) = self.explicit_forces(pr);
        self.lin_n = lin_n;
        self.lin_t = lin_t;
        self.patch_axes(Some(g));
        true
    }

    /// The forces that acted over the step, with the linear dampers at `ū`.
    #[inline(always)]
    fn applied_forces(&mut self, u_bar: &V7, pr: &PointProperties) {
        self.force = self.force_x;
        if !(self.lin_n || self.lin_t) {
            return;
        }
        let v = self.velocity(u_bar);
        if self.lin_n {
            self.force[0] -= pr.normal_damping.value * (v[0] - self.v_lag[0]);
        }
        if self.lin_t {
            let ct = pr.tangential_damping.value;
            self.force[1] -= ct * (v[1] - self.v_lag[1]);
            if !self.free {
                self.force[2] -= ct * (v[2] - self.v_lag[2]);
            }
        }
    }
}

/// The share of the Coulomb limit a sticking contact may reach over a long
/// step (the rest keeps it sticking against what the estimate leaves out).
const LONG_STEP_FRICTION_MARGIN: f64 = 0.9;

/// The generalised vectors of one contact's axes (normal, lateral, forward)
/// at the rim point (velocities: `g·u`) and then where its force acts (the
/// tyre's patch), for the implicit dampers' matrix.
pub(super) type GenVectors = [V7; 6];

/// The engaged axle stop in one step.
#[derive(Debug, Clone, Copy)]
pub(super) struct StopState {
    /// Sign of the axle angle.
    sgn: f64,
    /// Spring torque, N·m.
    spring: f64,
    /// Torque at the lagging velocity (or zero when clamped), N·m.
    tau: f64,
    /// Its damper acts linearly (treated implicitly).
    lin: bool,
    /// The stop's damping, N·m·s/rad.
    damping: f64,
    /// Its coefficient in the step's matrix: the damping, on a long step
    /// plus `κ` times the stiffness, N·m·s/rad.
    coeff: f64,
}

impl StopState {
    /// Add the stop's torque and, acting linearly, its damper to `q` and `c`.
    #[inline]
    fn add_to(&self, q: &mut V7, c: &mut M7) {
        q[6] -= self.sgn * self.tau;
        if self.lin {
            c[6][6] += self.coeff;
        }
    }
}

/// The generalised forces of a step before the solve (at the lagging
/// velocity, with the implicit dampers' matrix) and the energies the contacts
/// booked on the way.
pub(super) struct StepLoads {
    /// Gravity alone (the start of every reassembly).
    q_gravity: V7,
    /// Generalised force, `[F world, M vehicle axes, axle torque]`.
    pub(super) q: V7,
    /// The linear dampers' matrix `C` (implicit damping).
    pub(super) c: M7,
    /// Elastic energy of the contacts and the stop, J.
    pub(super) elastic: f64,
    /// Energy dissipated by sliding anchors and lost with lifting contacts, J.
    pub(super) slide_diss: f64,
}

/// Power of the step's contact forces, W.
pub(super) struct ContactPowers {
    /// Dissipated in the dampers (contacts and stop).
    pub(super) dissipated: f64,
    /// Put in by the moving surface and the driven rims.
    pub(super) input: f64,
    /// Of the offset between a tyre's rim point and its patch.
    pub(super) patch: f64,
}

impl<T: Terrain> Simulation<T> {
    /// World contact point, lever arm from the rear CoG (vehicle axes), lever
    /// arm from the pivot (front-body points) and forward direction hint.
    #[inline(always)]
    pub(super) fn contact_geometry(
        &self,
        p: &ContactPoint,
        rot: &Matrix3<f64>,
        rx: &Matrix3<f64>,
    ) -> (Vector3<f64>, Vector3<f64>, Option<Vector3<f64>>, Vector3<f64>) {
        let front = &self.model.front;
        let rear_cog = self.model.rear_cog;
        let on_front = matches!((p.body, front), (Body::Front, Some(_)));
        let (point, rho, fwd) = match p.shape {
            ContactShape::TrackPoint { position } => {
                let rho = position - rear_cog;
                (self.r + rot * rho, rho, rot * Vector3::x())
            }
            ContactShape::Wheel {
                centre,
                radius,
                steer: sidx,
            } => {
                let (sd, cd) = match sidx {
                    Some(s) if self.inputs.steer[s] != 0.0 => self.inputs.steer[s].sin_cos(),
                    _ => (0.0, 1.0),
                };
                let axis_b0 = Vector3::new(-sd, cd, 0.0);
                let (c_rel, axis_b) = match (on_front, front) {
                    (true, Some(f)) => (f.pivot - rear_cog + rx * (centre - f.pivot), rx * axis_b0),
                    _ => (centre - rear_cog, axis_b0),
                };
                let c_w = self.r + rot * c_rel;
                let axis = rot * axis_b;
                let n = self.terrain.normal_near(&c_w);
                let down = n - axis * n.dot(&axis);
                let len = down.norm();
                let point = if len > 1e-6 { c_w - down * (radius / len) } else { c_w };
                let rho = rot.transpose() * (point - self.r);
                (point, rho, axis.cross(&n))
            }
        };
        let sigma = match (on_front, front) {
            (true, Some(f)) => Some(rho - (f.pivot - rear_cog)),
            _ => None,
        };
        (point, rho, sigma, fwd)
    }

    /// The contact pass of a step: each contact's geometry on the terrain,
    /// its axes (normal, lateral, forward) and generalised vectors, and its
    /// forces at the lagging velocity, summed with gravity into the
    /// generalised force (and, with implicit damping, the dampers' matrix).
    /// A contact clear of the ground is reset and drops out of the step.
    #[inline(never)]
    pub(super) fn contact_forces(&mut self, frame: &StepFrame) -> StepLoads {
        let (rot, rot_t, rx, u_lag, implicit) = (&frame.rot, &frame.rot_t, &frame.rx, &frame.u_lag, frame.implicit);
        let q_gravity: V7 = self.model.gravity_force_with(rot, frame.front.as_ref()).into();
        let mut q = q_gravity;
        let mut c_mat: M7 = [[0.0; 7]; 7];
        let mut slide_diss = 0.0;
        let speeds = self.inputs.channel_speed;
        let nc = self.model.contacts.len();
        for i in 0..nc {
            let p = &self.model.contacts[i];
            let (point, rho, sigma, forward_hint) = self.contact_geometry(p, rot, rx);
            let surf = self.terrain.surface(&point);
            let st = &mut self.contacts[i];
            let kin = &mut self.kin[i];
            let n = surf.normal;
            st.point = point;
            st.gap = surf.gap;
            kin.rho = rho;
            kin.sigma = sigma;
            kin.normal = n;
            kin.surface_velocity = surf.velocity;
            let fwd = (forward_hint - n * forward_hint.dot(&n))
                .try_normalize(1e-12)
                .unwrap_or_else(Vector3::x);
            let lat = n.cross(&fwd);
            kin.forward = fwd;
            kin.lateral = lat;
            kin.rim_speed = match p.drive {
                WheelDrive::Channel(c) => speeds[c.min(1)],
                _ => 0.0,
            };
            if surf.gap >= 0.0 {
                // A contact leaves the ground with its deflection: the elastic
                // energy the audit last counted in it is lost.
                slide_diss += st.stored_tangential;
                st.stored_tangential = 0.0;
                st.deflection = Vector3::zeros();
                st.patch = point;
                st.normal_force = 0.0;
                st.tangential_force = Vector3::zeros();
                st.sliding = false;
                st.slip_velocity = Vector3::zeros();
                kin.active = false;
                continue;
            }
            let free = p.drive == WheelDrive::FreeRolling;
            let nb = rot_t * n;
            let fb = rot_t * fwd;
            kin.axes = [nb, nb.cross(&fb), fb];
            let dirs = [n, lat, fwd];
            for k in 0..3 {
                kin.surf[k] = dirs[k].dot(&surf.velocity);
                if implicit {
                    self.gen[i][k] = generalised_axis(&dirs[k], &kin.axes[k], &rho, sigma.as_ref());
                }
            }
            kin.v_lag = kin.velocity(u_lag);
            kin.delta = -surf.gap;
            kin.wheel = matches!(p.shape, ContactShape::Wheel { .. });
            kin.free = free;
            kin.d_in = [
                st.deflection.dot(&lat),
                if free { 0.0 } else { st.deflection.dot(&fwd) },
            ];
            kin.clamp = false;
            kin.cap = None;
            kin.active = true;
            let (lin_n, lin_t) = kin.explicit_forces(&p.props);
            kin.lin_n = lin_n && implicit;
            kin.lin_t = lin_t && implicit;
            let g = if implicit { Some(&mut self.gen[i]) } else { None };
            kin.patch_axes(g);
            kin.add_to(
                &mut q,
                &mut c_mat,
                implicit.then(|| &self.gen[i]),
                &p.props,
                frame.kappa,
            );
            let vs = kin.slip(&kin.v_lag);
            st.slip_velocity = lat * vs[0] + fwd * vs[1];
        }
        StepLoads {
            q_gravity,
            q,
            c: c_mat,
            elastic: 0.0,
            slide_diss,
        }
    }

    /// Book a deferred move to rest ([`Simulation::defer_ground_work`]) from
    /// the gaps the contact pass just found and the anchored deflections it
    /// left alone on the loaded contacts: `Simulation::stored_energy`'s terms
    /// in its order.
    #[inline(always)]
    pub(super) fn book_pending_ground_work(&mut self, rot: &Matrix3<f64>) {
        if let Some(e0) = self.pending_ground_work.take() {
            self.book_pending_ground_work_now(e0, rot);
        }
    }

    #[cold]
    #[inline(never)]
    fn book_pending_ground_work_now(&mut self, e0: f64, rot: &Matrix3<f64>) {
        let mut e = self
            .model
            .potential_energy_at(&self.r, rot, Model::axle_sin_cos(self.phi));
        for (p, st) in self.model.contacts.iter().zip(&self.contacts) {
            if st.gap < 0.0 {
                let kt = p.props.tangential_stiffness.value;
                e += 0.5 * p.props.normal_stiffness.value * st.gap * st.gap;
                e += 0.5 * kt * st.deflection.norm_squared();
            }
        }
        if let Some(f) = &self.model.front {
            let ex = self.phi.abs() - f.limit;
            if ex > 0.0 {
                e += 0.5 * f.stop.stiffness * ex * ex;
            }
        }
        self.book_ground_work(e0, e);
    }

    /// The axle stop: engaged beyond the oscillation limit, a spring–damper
    /// that never pulls, added to the step's loads (and its engagement noted
    /// as an event).
    #[inline(always)]
    pub(super) fn axle_stop(&mut self, frame: &StepFrame, loads: &mut StepLoads) -> Option<StopState> {
        let f = self.model.front.as_ref()?;
        let (limit, stiffness, damping) = (f.limit, f.stop.stiffness, f.stop.damping);
        let e = self.phi.abs() - limit;
        let was = self.at_stop;
        self.at_stop = e > 0.0;
        if e <= 0.0 {
            return None;
        }
        let sgn = self.phi.signum();
        let spring = stiffness * e;
        let trial = spring + damping * sgn * frame.u_lag[6];
        loads.elastic += 0.5 * stiffness * e * e;
        let stop = StopState {
            sgn,
            spring,
            tau: trial.max(0.0),
            lin: frame.implicit && trial > 0.0,
            damping,
            coeff: damping + frame.kappa * stiffness,
        };
        self.note_stop(was);
        stop.add_to(&mut loads.q, &mut loads.c);
        Some(stop)
    }

    /// The implicit forces at `ū`: a damper that would pull or exceed the
    /// Coulomb limit takes its clamped or capped force (the stop's is
    /// clamped alike). Returns whether any did (the loads are then
    /// assembled again).
    #[inline(always)]
    pub(super) fn settle_implicit_dampers(
        &mut self,
        u_bar: &V7,
        u_lag: &V7,
        stop: &mut Option<StopState>,
        kappa: f64,
    ) -> bool {
        let mut changed = false;
        for ((kin, g), p) in self.kin.iter_mut().zip(&mut self.gen).zip(&self.model.contacts) {
            if kin.active && (kin.lin_n || kin.lin_t) && kin.settle_implicit(u_bar, g, &p.props, kappa) {
                changed = true;
            }
        }
        if let Some(s) = stop {
            if s.lin && s.tau + s.coeff * s.sgn * (u_bar[6] - u_lag[6]) < 0.0 {
                s.lin = false;
                s.tau = 0.0;
                changed = true;
            }
        }
        changed
    }

    /// The springs' share of a long step's kinetic energy in the audit:
    /// the scheme with the stiffened matrix `M + β·K` conserves
    /// `½·u(n−½)ᵀ(M + β·K)·u(n+½)` plus the stored energy on linear springs,
    /// so this is `½·β·Σ k·(g_rim·u(n−½))·(g_patch·u(n+½))` over the springs
    /// in the matrix (`β = κ·h/2 = h_drift·h/4`, [`StepFrame::kappa`]), J.
    pub(super) fn stiffened_kinetic_energy(&self, beta: f64, u_lag: &V7, u_lead: &V7, stop: Option<&StopState>) -> f64 {
        let mut e = 0.0;
        for ((kin, g), p) in self.kin.iter().zip(&self.gen).zip(&self.model.contacts) {
            if !kin.active {
                continue;
            }
            let pr = &p.props;
            if kin.lin_n {
                e += pr.normal_stiffness.value * dot7(&g[0], u_lag) * dot7(&g[3], u_lead);
            }
            if kin.lin_t {
                let kt = pr.tangential_stiffness.value;
                e += kt * dot7(&g[1], u_lag) * dot7(&g[4], u_lead);
                if !kin.free {
                    e += kt * dot7(&g[2], u_lag) * dot7(&g[5], u_lead);
                }
            }
        }
        if let (Some(s), Some(f)) = (stop, &self.model.front) {
            if s.lin {
                e += f.stop.stiffness * u_lag[6] * u_lead[6];
            }
        }
        0.5 * beta * e
    }

    /// Assemble the step's loads again from gravity, the active contacts'
    /// explicit forces and the stop (after [`Simulation::settle_implicit_dampers`]).
    #[inline(always)]
    pub(super) fn reassemble(&self, stop: Option<&StopState>, loads: &mut StepLoads, kappa: f64) {
        loads.q = loads.q_gravity;
        loads.c = [[0.0; 7]; 7];
        for ((kin, g), p) in self.kin.iter().zip(&self.gen).zip(&self.model.contacts) {
            if kin.active {
                kin.add_to(&mut loads.q, &mut loads.c, Some(g), &p.props, kappa);
            }
        }
        if let Some(s) = stop {
            s.add_to(&mut loads.q, &mut loads.c);
        }
    }

    /// Open differential: the channel speeds that make the longitudinal
    /// spring deflections of the two channels equal after the step.
    #[inline(always)]
    pub(super) fn update_differential(&mut self, u_lead: &V7, h: f64) {
        let mut idx = [None, None];
        for (i, p) in self.model.contacts.iter().enumerate() {
            if let WheelDrive::Channel(c) = p.drive {
                if c < 2 && self.kin[i].active {
                    idx[c] = Some(i);
                }
            }
        }
        let mean = 0.5 * (self.inputs.channel_speed[0] + self.inputs.channel_speed[1]);
        let (Some(a), Some(b)) = (idx[0], idx[1]) else {
            self.inputs.channel_speed = [mean, mean];
            return;
        };
        // The forward deflection after the slider and the forward velocity.
        let along = |i: usize| {
            let k = &self.kin[i];
            (k.defl[1], k.velocity(u_lead)[2])
        };
        let (da, va) = along(a);
        let (db, vb) = along(b);
        // Channel speeds V_a − V_b that make the two deflections equal after the step.
        let diff = ((da - db) / h + (va - vb)).clamp(-4.0 * mean.abs() - 1e-3, 4.0 * mean.abs() + 1e-3);
        self.inputs.channel_speed = [mean + 0.5 * diff, mean - 0.5 * diff];
    }

    /// After the solve: the forces that acted (the linear dampers at the
    /// full-step velocity), the contacts' states for the outputs, their
    /// energies and powers with the full-step velocity and the rim speeds,
    /// and the tangential update of the anchors with the leading half-step
    /// velocity (slip, then relaxation with the distance rolled).
    #[inline(never)]
    pub(super) fn update_contacts(
        &mut self,
        frame: &StepFrame,
        stop: Option<&StopState>,
        u_lead: &V7,
        u_now: &V7,
        loads: &mut StepLoads,
    ) -> ContactPowers {
        let (h, rot, u_lag) = (frame.h_drift, frame.rot, frame.u_lag);
        let mut stop_extra = 0.0;
        if let Some(s) = stop {
            let tau = if s.lin {
                s.tau + s.damping * s.sgn * (u_now[6] - u_lag[6])
            } else {
                s.tau
            };
            stop_extra = (tau - s.spring) * s.sgn;
        }
        let mut p_diss = stop_extra * u_now[6];
        let mut p_in = 0.0;
        let mut p_patch = 0.0;
        let mut relax_diss = 0.0;
        // The relaxation factor of the last rolling distance (the points of a
        // track share it).
        let mut keep_memo = (f64::NAN, 1.0);
        let w_now = Vector3::new(u_now[3], u_now[4], u_now[5]);
        for (i, p) in self.model.contacts.iter().enumerate() {
            let kin = &mut self.kin[i];
            if !kin.active {
                continue;
            }
            let props = &p.props;
            kin.applied_forces(u_now, props);
            let st = &mut self.contacts[i];
            let (lat, fwd) = (kin.lateral, kin.forward);
            let kt = props.tangential_stiffness.value;
            let d2 = kin.defl[0] * kin.defl[0] + kin.defl[1] * kin.defl[1];
            loads.elastic += 0.5 * props.normal_stiffness.value * kin.delta * kin.delta + 0.5 * kt * d2;
            loads.slide_diss += kin.slide;
            st.stored_tangential = 0.5 * kt * d2;
            st.sliding = kin.sliding;
            st.normal_force = kin.force[0];
            st.tangential_force = lat * kin.force[1] + fwd * kin.force[2];
            // A tyre's contact patch lies on the ground: behind the rim point by
            // the anchored tangential deflection and above it by the compression.
            st.patch = if kin.wheel {
                st.point - rot * kin.shift
            } else {
                st.point
            };
            let rim = match p.drive {
                WheelDrive::Channel(c) => self.inputs.channel_speed[c.min(1)],
                _ => 0.0,
            };
            let v_lead = kin.velocity(u_lead);
            let v_now = [
                0.5 * (kin.v_lag[0] + v_lead[0]),
                0.5 * (kin.v_lag[1] + v_lead[1]),
                0.5 * (kin.v_lag[2] + v_lead[2]),
            ];
            let f = &kin.force;
            let sp = &kin.spring;
            // Normal compression rate −v_n; slip = the tangential velocity less the rim's.
            p_diss += (f[0] - sp[0]) * (-v_now[0]) - (f[1] - sp[1]) * v_now[1] - (f[2] - sp[2]) * (v_now[2] - rim);
            p_in += f[0] * kin.surf[0] + f[1] * kin.surf[1] + f[2] * (kin.surf[2] + rim);
            if kin.wheel {
                // The patch moves with the body relative to the rim point by ω × (−shift).
                let mut rel = kin.shift.cross(&w_now);
                if kin.sigma.is_some() {
                    rel += kin.shift.cross(&Vector3::new(u_now[6], 0.0, 0.0));
                }
                let fb = kin.axes[0] * f[0] + kin.axes[1] * f[1] + kin.axes[2] * f[2];
                p_patch += fb.dot(&rel);
            }
            // Tangential update: the anchor's deflection follows the slip.
            let free = kin.free;
            let mut d = [kin.defl[0] + v_lead[1] * h, kin.defl[1]];
            if !free {
                d[1] += (v_lead[2] - rim) * h;
            }
            // Relaxation with the distance rolled (or the belt travel): the tread
            // passing through the contact leaves with its deflection.
            let rolling = if free { (v_lead[2] - rim).abs() } else { rim.abs() };
            let sigma = props.relaxation_length.value;
            if rolling > 0.0 && sigma > 0.0 {
                let x = rolling * h / sigma;
                if x != keep_memo.0 {
                    keep_memo = (x, (-x).exp());
                }
                let keep = keep_memo.1;
                relax_diss += 0.5 * kt * (d[0] * d[0] + d[1] * d[1]) * (1.0 - keep * keep);
                d[0] *= keep;
                d[1] *= keep;
            }
            st.deflection = lat * d[0] + fwd * d[1];
        }
        loads.slide_diss += relax_diss;
        ContactPowers {
            dissipated: p_diss,
            input: p_in,
            patch: p_patch,
        }
    }
}
