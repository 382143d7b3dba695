//! The integration of a step: the step size from the contact modes, the
//! solve for the accelerations (with the implicit dampers' passes), the kick
//! of the half-step velocities, the energy audit and the drift.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use overturn_model::Body;

use super::contact_law::{ContactPowers, StepLoads, StopState};
use super::linalg::{axpy7, dot7, solve_definite, M7, V7};
use super::{Simulation, STEP_FACTOR_DAMPING, STEP_FACTOR_DAMPING_IMPLICIT, STEP_FACTOR_STIFFNESS};
use crate::model::{point_velocity, ContactShape, FrontState, Mat7, Model, Vec7};
use crate::terrain::Terrain;
use crate::Rigid3dError;

/// What every phase of a step reads: the step, the pose's rotations and the
/// lagging half-step velocity.
pub(super) struct StepFrame {
    /// The kick's step, s: the mean of the last step and this one (the
    /// velocities live at half steps), `h` itself while the step is constant.
    pub(super) h: f64,
    /// This step's drift, s: the time from `q(n)` to `q(n+1)`.
    pub(super) h_drift: f64,
    /// The last step's drift, s: the time from `q(n−1)` to `q(n)`, over which
    /// the audit's powers are summed.
    pub(super) h_prev: f64,
    /// The springs of the contacts in their linear range and of the engaged
    /// stop act at the trapezoidal position of a long step (0 on a regular
    /// step): each adds `κ·k` to its damper's coefficient in the step's
    /// matrix, `κ = h_drift/2` ([`Simulation::advance_long`]).
    pub(super) kappa: f64,
    /// Rotation from vehicle to world axes.
    pub(super) rot: Matrix3<f64>,
    /// Its transpose.
    pub(super) rot_t: Matrix3<f64>,
    /// The front body's kinematics (a pivoting axle).
    pub(super) front: Option<FrontState>,
    /// The front body's rotation about the pivot (identity without one).
    pub(super) rx: Matrix3<f64>,
    /// `u(n−½)`.
    pub(super) u_lag: V7,
    /// The dampers act implicitly ([`Simulation::implicit_damping`]).
    pub(super) implicit: bool,
}

/// The rotation by the rotation vector `a` as a unit quaternion; below 1e-3
/// rad by the series of `cos(θ/2)` and `sin(θ/2)/θ` (exact to 1e-15), which
/// spares the trigonometric calls of the quasi-static steps.
#[inline]
pub(super) fn rotation_increment(a: &Vector3<f64>) -> UnitQuaternion<f64> {
    let t2 = a.norm_squared();
    if t2 < 1e-6 {
        let c = 1.0 - t2 / 8.0 + t2 * t2 / 384.0;
        let s = 0.5 - t2 / 48.0;
        UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(c, s * a.x, s * a.y, s * a.z))
    } else {
        UnitQuaternion::from_scaled_axis(*a)
    }
}

impl<T: Terrain> Simulation<T> {
    /// The step chosen from the contact stiffness and damping and the masses
    /// (see the module documentation): [`Simulation::stable_step_with`] the
    /// default [`STEP_FACTOR_STIFFNESS`], s.
    pub fn stable_step(&self) -> Result<f64, Rigid3dError> {
        self.stable_step_with(STEP_FACTOR_STIFFNESS)
    }

    /// `min(factor/ω_max, 4/γ_max)`, s: the stiffest contact mode limits the
    /// step; the dampers act implicitly wherever the explicit limit `0.8/γ_max`
    /// is smaller.
    pub fn stable_step_with(&self, factor: f64) -> Result<f64, Rigid3dError> {
        let (omega, gamma) = self.fastest_modes();
        if !(omega.is_finite() && omega > 0.0) {
            return Err(Rigid3dError::Numerical(format!(
                "cannot choose a time step: the stiffest contact mode has ω = {omega} rad/s"
            )));
        }
        if !(factor.is_finite() && factor > 0.0 && factor < 2.0) {
            return Err(Rigid3dError::invalid("step_factor", factor, "must lie in (0, 2)"));
        }
        let mut h = factor / omega;
        if gamma > 0.0 {
            h = h.min(STEP_FACTOR_DAMPING_IMPLICIT / gamma);
        }
        Ok(h)
    }

    /// Do the dampers act implicitly at the current step (`h·γ_max > 0.8`,
    /// beyond the explicit scheme's damping limit)?
    pub fn implicit_damping(&self) -> bool {
        self.step * self.gamma_max > STEP_FACTOR_DAMPING
    }

    /// Largest natural frequency ω (rad/s) and largest damping rate γ (1/s)
    /// of the model with every contact and the stop engaged, at the current pose.
    pub fn fastest_modes(&self) -> (f64, f64) {
        let (_, w, g) = self.contact_modes();
        (w, g)
    }

    /// Smallest and largest natural frequency (rad/s) of the contact modes
    /// with every contact and the stop engaged at the current pose, and the
    /// largest damping rate γ (1/s).
    pub fn contact_modes(&self) -> (f64, f64, f64) {
        let rot = self.q.to_rotation_matrix().into_inner();
        let (m, _) = self.model.mass_and_bias(&rot, self.phi, &Vec7::zeros());
        let mut k = Mat7::zeros();
        let mut c = Mat7::zeros();
        let rx = Model::front_rotation(self.phi);
        for p in &self.model.contacts {
            let (rho, sigma) = self.lever_arms_static(p.body, &p.shape, &rx);
            let n = rot * Vector3::z();
            // Jacobian of the point velocity.
            let mut j = nalgebra::SMatrix::<f64, 3, 7>::zeros();
            for col in 0..7 {
                let mut e = Vec7::zeros();
                e[col] = 1.0;
                let v = point_velocity(&e, &rot, &rho, sigma.as_ref());
                j.set_column(col, &v);
            }
            let nn = n * n.transpose();
            let tt = Matrix3::identity() - nn;
            let pr = &p.props;
            let ks = nn * pr.normal_stiffness.value + tt * pr.tangential_stiffness.value;
            let cs = nn * pr.normal_damping.value + tt * pr.tangential_damping.value;
            k += j.transpose() * ks * j;
            c += j.transpose() * cs * j;
        }
        if let Some(f) = &self.model.front {
            k[(6, 6)] += f.stop.stiffness;
            c[(6, 6)] += f.stop.damping;
        }
        let Some(chol) = m.cholesky() else {
            return (f64::NAN, f64::NAN, f64::NAN);
        };
        let l = chol.l();
        let Some(linv) = l.try_inverse() else {
            return (f64::NAN, f64::NAN, f64::NAN);
        };
        let a = linv * k * linv.transpose();
        let b = linv * c * linv.transpose();
        let ea = a.symmetric_eigen().eigenvalues;
        // The locked 7th coordinate of a rigid axle has no stiffness: skip it.
        let lowest = ea
            .iter()
            .copied()
            .filter(|&e| e > 1e-9 * ea.max())
            .fold(f64::INFINITY, f64::min);
        let eb = b.symmetric_eigen().eigenvalues.max();
        (lowest.max(0.0).sqrt(), ea.max().max(0.0).sqrt(), eb.max(0.0))
    }

    fn lever_arms_static(
        &self,
        body: Body,
        shape: &ContactShape,
        rx: &Matrix3<f64>,
    ) -> (Vector3<f64>, Option<Vector3<f64>>) {
        let p = match shape {
            ContactShape::Wheel { centre, radius, .. } => centre - Vector3::z() * *radius,
            ContactShape::TrackPoint { position } => *position,
        };
        match (body, &self.model.front) {
            (Body::Front, Some(f)) => {
                let sigma = rx * (p - f.pivot);
                (f.pivot - self.model.rear_cog + sigma, Some(sigma))
            }
            _ => (p - self.model.rear_cog, None),
        }
    }

    /// The frame of the step from the current state.
    #[inline(always)]
    pub(super) fn step_frame(&self) -> StepFrame {
        self.step_frame_with(self.step, 0.0, self.implicit_damping())
    }

    /// The frame of a step of `h_drift` seconds with the springs' share
    /// `kappa` in its matrix (see [`StepFrame::kappa`]).
    #[inline(always)]
    pub(super) fn step_frame_with(&self, h_drift: f64, kappa: f64, implicit: bool) -> StepFrame {
        let rot = self.q.to_rotation_matrix().into_inner();
        let front = self.model.front_state(self.phi);
        let rx = front.as_ref().map(|f| f.rx).unwrap_or_else(Matrix3::identity);
        let h_prev = if self.last_drift > 0.0 {
            self.last_drift
        } else {
            h_drift
        };
        StepFrame {
            h: 0.5 * (h_prev + h_drift),
            h_drift,
            h_prev,
            kappa,
            rot,
            rot_t: rot.transpose(),
            front,
            rx,
            u_lag: self.u_half.into(),
            implicit,
        }
    }

    /// The accelerations `M⁻¹(Q − b)`; with implicit damping
    /// `(M + h/2·C)⁻¹(Q − b)`, solved again while a damper leaves its linear
    /// range at `ū` (a contact only ever leaves the linear set, so this ends).
    /// Also returns whether any did.
    #[inline(never)]
    pub(super) fn accelerations(
        &mut self,
        frame: &StepFrame,
        loads: &mut StepLoads,
        stop: &mut Option<StopState>,
        m_rows: &M7,
        b: &V7,
    ) -> Result<(V7, bool), Rigid3dError> {
        let (h, u_lag) = (frame.h, frame.u_lag);
        let nc = self.model.contacts.len();
        let mut passes = 0;
        loop {
            let mut rhs = loads.q;
            for i in 0..7 {
                rhs[i] -= b[i];
            }
            let Some(acc) = self.solve_step(frame, m_rows, &loads.c, &rhs) else {
                return Err(Rigid3dError::Numerical(format!(
                    "the mass matrix is singular at t = {:.6} s",
                    self.time
                )));
            };
            if !frame.implicit {
                return Ok((acc, false));
            }
            let mut u_bar = u_lag;
            axpy7(&mut u_bar, 0.5 * h, &acc);
            let changed = self.settle_implicit_dampers(&u_bar, &u_lag, stop, frame.kappa);
            passes += 1;
            if !changed || passes > 2 * nc + 3 {
                return Ok((acc, passes > 1));
            }
            self.reassemble(stop.as_ref(), loads, frame.kappa);
        }
    }

    /// One solve of the step's system for the right-hand side `rhs`.
    #[inline(always)]
    fn solve_step(&self, frame: &StepFrame, m_rows: &M7, c: &M7, rhs: &V7) -> Option<V7> {
        if frame.implicit {
            let h = frame.h;
            let mut a = *m_rows;
            for i in 0..7 {
                for j in 0..7 {
                    a[i][j] += 0.5 * h * c[i][j];
                }
            }
            if self.model.front.is_some() {
                solve_definite(&a, rhs)
            } else {
                // Rigid front axle: the locked seventh coordinate drops out.
                let mut a6 = [[0.0; 6]; 6];
                let mut r6 = [0.0; 6];
                for i in 0..6 {
                    a6[i].copy_from_slice(&a[i][..6]);
                    r6[i] = rhs[i];
                }
                solve_definite(&a6, &r6).map(|x| [x[0], x[1], x[2], x[3], x[4], x[5], 0.0])
            }
        } else if let Some(inv) = &self.rigid_inverse {
            // Rigid front axle: the mass matrix is block-diagonal and constant.
            let im = 1.0 / self.model.rear_mass;
            let w = inv * Vector3::new(rhs[3], rhs[4], rhs[5]);
            Some([rhs[0] * im, rhs[1] * im, rhs[2] * im, w.x, w.y, w.z, 0.0])
        } else {
            solve_definite(m_rows, rhs)
        }
    }

    /// The kick: `u(n+½) = u(n−½) + h·a` and the full-step `u(n)`, kept
    /// (with the accelerations) unless they are not finite. Returns both.
    #[inline(always)]
    pub(super) fn kick(&mut self, frame: &StepFrame, acc: &V7) -> Result<(V7, V7), Rigid3dError> {
        let (h, u_lag) = (frame.h, frame.u_lag);
        let mut u_lead = u_lag;
        axpy7(&mut u_lead, h, acc);
        let mut u_now = u_lag;
        axpy7(&mut u_now, 0.5 * frame.h_prev, acc);
        if !u_lead.iter().all(|v| v.is_finite()) {
            return Err(Rigid3dError::Numerical(format!(
                "the velocities became non-finite at t = {:.6} s (step {:.3e} s too large for the contact stiffness?)",
                self.time, h
            )));
        }
        self.u_now = Vec7::from(u_now);
        self.u_half = Vec7::from(u_lead);
        self.acc = Vec7::from(*acc);
        Ok((u_lead, u_now))
    }

    /// The energy audit at this step (velocities at the full step).
    /// The kinetic energy of the leapfrog is the product of the two half-step
    /// velocities: with it the scheme conserves KE + U exactly for linear
    /// springs, so the audit sees the real errors (switching, nonlinearity,
    /// the lag of the dampers) rather than the scheme's bounded O((hω)²)
    /// oscillation of ½·u(n)ᵀ·M·u(n).
    #[inline(always)]
    pub(super) fn book_energy(
        &mut self,
        frame: &StepFrame,
        m_rows: &M7,
        u_lead: &V7,
        loads: &StepLoads,
        powers: &ContactPowers,
        stop: Option<&StopState>,
    ) {
        let (h, u_lag) = (frame.h_prev, frame.u_lag);
        let (elastic, slide_diss) = (loads.elastic, loads.slide_diss);
        let (p_in, p_diss, p_patch) = (powers.input, powers.dissipated, powers.patch);
        let mut ke = 0.0;
        for i in 0..7 {
            ke += u_lag[i] * dot7(&m_rows[i], u_lead);
        }
        ke *= 0.5;
        if frame.kappa > 0.0 {
            ke += self.stiffened_kinetic_energy(0.5 * frame.kappa * frame.h, &u_lag, u_lead, stop);
        }
        let pe = self
            .model
            .potential_energy_with(&self.r, &frame.rot, frame.front.as_ref());
        if !self.audit_started {
            self.audit.restart(ke, pe, elastic);
            self.audit_started = true;
        } else {
            let w_in = 0.5 * h * (self.last_in_power + p_in);
            self.audit.input_work_j += w_in;
            self.audit.input_work_abs_j += w_in.abs();
            self.audit.damping_dissipated_j += 0.5 * h * (self.last_diss_power + p_diss);
            self.audit.patch_offset_work_j += 0.5 * h * (self.last_patch_power + p_patch);
            self.audit.friction_dissipated_j += slide_diss;
            self.audit.record(ke, pe, elastic);
        }
        self.last_in_power = p_in;
        self.last_diss_power = p_diss;
        self.last_patch_power = p_patch;
    }

    /// The drift: `q(n+1) = q(n) + h·u(n+½)` (the orientation by the exact
    /// rotation for the constant angular velocity), and the clock.
    #[inline(always)]
    pub(super) fn drift(&mut self, u_lead: &V7, h: f64) {
        self.r += Vector3::new(u_lead[0], u_lead[1], u_lead[2]) * h;
        let w = Vector3::new(u_lead[3], u_lead[4], u_lead[5]);
        self.q *= rotation_increment(&(w * h));
        self.q.renormalize_fast();
        self.phi += u_lead[6] * h;
        self.time += h;
        self.last_drift = h;
        self.steps += 1;
    }
}
