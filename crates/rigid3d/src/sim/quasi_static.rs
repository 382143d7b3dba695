//! The quasi-static side of a simulation: configurations without
//! velocities, the static residual and its Newton correction, the rigid
//! carrying by a moving ground, each booking its energy change as work of
//! the ground.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use super::linalg::{solve7, M7};
use super::step::rotation_increment;
use super::{Configuration, Simulation};
use crate::model::{add_point_force, direction_jacobian, point_velocity, ContactShape, Mat7, Model, Vec7, WheelDrive};
use crate::terrain::Terrain;

impl<T: Terrain> Simulation<T> {
    /// Turn the tractor rigidly by the world rotation `g` about the point
    /// `pivot` (positions, orientation, velocities and the anchored spring
    /// deflections turn with it). This is what a slow motion of the ground
    /// does to a tractor that does not slip, without the (negligible)
    /// inertial forces of that motion; the change of potential energy is
    /// booked as work put in by the ground.
    pub fn carry_rigidly(&mut self, pivot: &Vector3<f64>, g: &Matrix3<f64>) {
        self.flush_ground_work();
        let rot = self.q.to_rotation_matrix().into_inner();
        // The axle angle does not change: one sine and cosine for both energies.
        let sc = Model::axle_sin_cos(self.phi);
        let pe0 = self.model.potential_energy_at(&self.r, &rot, sc);
        self.r = pivot + g * (self.r - pivot);
        let gq = UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(*g));
        self.q = gq * self.q;
        self.q.renormalize_fast();
        for u in [&mut self.u_half, &mut self.u_now] {
            let v = g * Vector3::new(u[0], u[1], u[2]);
            u[0] = v.x;
            u[1] = v.y;
            u[2] = v.z;
        }
        for c in &mut self.contacts {
            c.deflection = g * c.deflection;
            c.point = pivot + g * (c.point - pivot);
            c.patch = pivot + g * (c.patch - pivot);
        }
        let rot = self.q.to_rotation_matrix().into_inner();
        let pe1 = self.model.potential_energy_at(&self.r, &rot, sc);
        if self.audit_started {
            self.audit.input_work_j += pe1 - pe0;
            self.audit.input_work_abs_j += (pe1 - pe0).abs();
        }
    }

    /// The current configuration.
    pub fn configuration(&self) -> Configuration {
        Configuration {
            rear_cog: self.r,
            rotation: self.q.to_rotation_matrix().into_inner(),
            axle_angle: self.phi,
            deflections: self.contacts.iter().map(|c| c.deflection).collect(),
        }
    }

    /// The current configuration into `c` (reusing its buffer).
    pub(crate) fn configuration_into(&self, c: &mut Configuration) {
        c.rear_cog = self.r;
        c.rotation = self.q.to_rotation_matrix().into_inner();
        c.axle_angle = self.phi;
        c.deflections.clear();
        c.deflections.extend(self.contacts.iter().map(|c| c.deflection));
    }

    /// Put the tractor at rest in configuration `c` (an initial guess for a
    /// quasi-static step, e.g. extrapolated from the last two equilibria).
    /// The change of kinetic, potential and elastic energy is booked as work
    /// put in by the ground, which is the work a slow motion of the ground
    /// does on a tractor that follows it quasi-statically.
    pub fn set_configuration(&mut self, c: &Configuration) {
        self.flush_ground_work();
        let e0 = self.audit.kinetic_j + self.stored_energy();
        self.restore(c);
        self.q.renormalize();
        self.come_to_rest_by_ground_work(e0);
    }

    /// Stop the tractor where it is and book the change from the energy `e0`
    /// (kinetic plus stored, J) to the stored energy now as work of the ground
    /// (deferred to the next contact pass, [`Simulation::defer_ground_work`]).
    fn come_to_rest_by_ground_work(&mut self, e0: f64) {
        self.u_half = Vec7::zeros();
        self.u_now = Vec7::zeros();
        if !self.audit_started {
            return;
        }
        self.flush_ground_work();
        if self.defer_ground_work {
            self.pending_ground_work = Some(e0);
            self.audit.kinetic_j = 0.0;
            return;
        }
        let e1 = self.stored_energy();
        self.book_ground_work(e0, e1);
    }

    /// Book the change from `e0` to the stored energy `e1` at rest as work of the ground.
    #[inline]
    pub(super) fn book_ground_work(&mut self, e0: f64, e1: f64) {
        self.audit.input_work_j += e1 - e0;
        self.audit.input_work_abs_j += (e1 - e0).abs();
        self.audit.kinetic_j = 0.0;
    }

    /// Book a deferred move to rest now (the stored energy computed on its own).
    pub(super) fn flush_ground_work(&mut self) {
        if let Some(e0) = self.pending_ground_work.take() {
            let e1 = self.stored_energy();
            self.book_ground_work(e0, e1);
        }
    }

    /// A quasi-static test that steps right after each move to rest
    /// ([`Simulation::set_configuration`], the corrector) may have the move's
    /// ground work booked at the next step's contact pass, which finds the
    /// same gaps: one pass over the contacts fewer per move, the same
    /// numbers booked in the same order. Until that step the audit lacks the
    /// move's work.
    pub(crate) fn defer_ground_work(&mut self, on: bool) {
        self.defer_ground_work = on;
        if !on {
            self.flush_ground_work();
        }
    }

    /// Potential energy plus the elastic energy of the contacts and the stop
    /// at the current configuration, J.
    pub fn stored_energy(&self) -> f64 {
        let rot = self.q.to_rotation_matrix().into_inner();
        let sc = Model::axle_sin_cos(self.phi);
        let rx = Model::front_rotation_at(self.phi, sc);
        let mut e = self.model.potential_energy_at(&self.r, &rot, sc);
        for (p, st) in self.model.contacts.iter().zip(&self.contacts) {
            let (point, _, _, _) = self.contact_geometry(p, &rot, &rx);
            let gap = self.terrain.surface(&point).gap;
            let kt = p.props.tangential_stiffness.value;
            if gap < 0.0 {
                e += 0.5 * p.props.normal_stiffness.value * gap * gap;
                e += 0.5 * kt * st.deflection.norm_squared();
            }
        }
        if let Some(f) = &self.model.front {
            let ex = self.phi.abs() - f.limit;
            if ex > 0.0 {
                e += 0.5 * f.stop.stiffness * ex * ex;
            }
        }
        e
    }

    /// Static residual and tangent stiffness at the current configuration
    /// with the tractor at rest: the generalised force of gravity, the
    /// contact springs (with the Coulomb cap of the anchored springs, as in
    /// [`Simulation::advance`] at zero velocity) and the axle stop, and
    /// `K = −∂Q/∂q` of the springs (the material stiffness of the loaded
    /// contacts; sliding contacts contribute no tangential stiffness). The
    /// geometric terms (the turning of the forces with the body, gravity
    /// about the pivot) are left out: they are below 10⁻³ of the material
    /// stiffness for stiff contacts and a few per cent for soft tyres, so a
    /// Newton iteration with this `K` still converges, linearly.
    pub fn static_residual(&self) -> (Vec7, Mat7) {
        let (q, k) = self.static_residual_rows(true);
        (q, Mat7::from_fn(|i, j| k[i][j]))
    }

    /// [`Simulation::static_residual`] with the stiffness as rows (what the
    /// corrector's solve takes; the outer products written out, the same
    /// operations as nalgebra's); `with_k: false` leaves the stiffness zero
    /// (the corrector's test of a trial needs the residual alone).
    fn static_residual_rows(&self, with_k: bool) -> (Vec7, M7) {
        self.static_residual_and_energy(with_k, None)
    }

    /// [`Simulation::static_residual_rows`], and with `stored` the stored
    /// energy ([`Simulation::stored_energy`]: the same terms in its order)
    /// from the same gaps.
    fn static_residual_and_energy(&self, with_k: bool, mut stored: Option<&mut f64>) -> (Vec7, M7) {
        let rot = self.q.to_rotation_matrix().into_inner();
        let sc = Model::axle_sin_cos(self.phi);
        let rx = Model::front_rotation_at(self.phi, sc);
        if let Some(e) = stored.as_deref_mut() {
            *e = self.model.potential_energy_at(&self.r, &rot, sc);
        }
        let mut q = self.model.gravity_force(&rot, self.phi);
        let mut k: M7 = [[0.0; 7]; 7];
        for (p, st) in self.model.contacts.iter().zip(&self.contacts) {
            let (point, rho, sigma, forward_hint) = self.contact_geometry(p, &rot, &rx);
            let surf = self.terrain.surface(&point);
            if surf.gap >= 0.0 {
                continue;
            }
            if let Some(e) = stored.as_deref_mut() {
                let kt = p.props.tangential_stiffness.value;
                *e += 0.5 * p.props.normal_stiffness.value * surf.gap * surf.gap;
                *e += 0.5 * kt * st.deflection.norm_squared();
            }
            let n = surf.normal;
            let fwd = (forward_hint - n * forward_hint.dot(&n))
                .try_normalize(1e-12)
                .unwrap_or_else(Vector3::x);
            let lat = n.cross(&fwd);
            let free = p.drive == WheelDrive::FreeRolling;
            let pr = &p.props;
            let (kn, kt) = (pr.normal_stiffness.value, pr.tangential_stiffness.value);
            let delta = -surf.gap;
            let mut d = st.deflection - n * st.deflection.dot(&n);
            if free {
                d = lat * d.dot(&lat);
            }
            let fnorm = kn * delta;
            let limit = pr.friction.value * fnorm;
            let f_spring = -d * kt;
            let fsn = f_spring.norm();
            let capped = fsn > limit;
            if capped {
                d *= limit / fsn;
            }
            let force = n * fnorm - d * kt;
            let (rho_p, sigma_p) = if matches!(p.shape, ContactShape::Wheel { .. }) {
                let shift = rot.transpose() * (d - n * delta);
                (rho - shift, sigma.map(|s| s - shift))
            } else {
                (rho, sigma)
            };
            add_point_force(&mut q, &rot, &rho_p, sigma_p.as_ref(), &force);
            if !with_k {
                continue;
            }
            let mut stiffen = |a: &Vector3<f64>, c: f64| {
                let gp = direction_jacobian(a, &rot, &rho_p, sigma_p.as_ref());
                let gr = direction_jacobian(a, &rot, &rho, sigma.as_ref());
                outer_add(&mut k, &gp, &gr, c);
            };
            stiffen(&n, kn);
            if !capped {
                stiffen(&lat, kt);
                if !free {
                    stiffen(&fwd, kt);
                }
            } else if let Some(dh) = d.try_normalize(1e-300) {
                // At the Coulomb limit the force −μ·F_n·d̂ keeps the spring's
                // stiffness across the slip direction and follows the normal
                // force along it.
                if !free {
                    stiffen(&n.cross(&dh), kt);
                }
                let gp = direction_jacobian(&dh, &rot, &rho_p, sigma_p.as_ref());
                let gr = direction_jacobian(&n, &rot, &rho, sigma.as_ref());
                outer_add(&mut k, &gp, &gr, -(pr.friction.value * kn));
            }
        }
        if let (Some(e), Some(f)) = (stored, &self.model.front) {
            let ex = self.phi.abs() - f.limit;
            if ex > 0.0 {
                *e += 0.5 * f.stop.stiffness * ex * ex;
            }
        }
        match &self.model.front {
            Some(f) => {
                let e = self.phi.abs() - f.limit;
                if e > 0.0 {
                    q[6] -= self.phi.signum() * f.stop.stiffness * e;
                    if with_k {
                        k[6][6] += f.stop.stiffness;
                    }
                }
            }
            // The locked coordinate of a rigid axle.
            None => k[6][6] = 1.0,
        }
        (q, k)
    }

    /// Size of a static residual as a fraction of the weight (forces) and of
    /// the weight times the track width (moments).
    fn residual_size(&self, q: &Vec7) -> f64 {
        let w = self.model.total_mass() * self.model.gravity;
        let wl = w * self.model.width;
        let f = Vector3::new(q[0], q[1], q[2]).norm() / w;
        let m = Vector3::new(q[3], q[4], q[5]).norm() / wl;
        let j = if self.model.front.is_some() {
            q[6].abs() / wl
        } else {
            0.0
        };
        f.max(m).max(j)
    }

    /// Move the tractor by the generalised displacement `dq` (`[Δr world,
    /// Δθ vehicle axes, Δφ]`), the anchored spring deflections following the
    /// tangential displacement of their points (what the integrator's drift
    /// does with `dq = h·u`).
    fn displace(&mut self, dq: &Vec7) {
        let rot = self.q.to_rotation_matrix().into_inner();
        let rx = Model::front_rotation(self.phi);
        for i in 0..self.model.contacts.len() {
            let p = &self.model.contacts[i];
            let (point, rho, sigma, forward_hint) = self.contact_geometry(p, &rot, &rx);
            let n = self.terrain.surface(&point).normal;
            let mut dp = point_velocity(dq, &rot, &rho, sigma.as_ref());
            dp -= n * dp.dot(&n);
            if p.drive == WheelDrive::FreeRolling {
                let fwd = (forward_hint - n * forward_hint.dot(&n))
                    .try_normalize(1e-12)
                    .unwrap_or_else(Vector3::x);
                let lat = n.cross(&fwd);
                dp = lat * dp.dot(&lat);
            }
            self.contacts[i].deflection += dp;
        }
        self.r += Vector3::new(dq[0], dq[1], dq[2]);
        self.q *= rotation_increment(&Vector3::new(dq[3], dq[4], dq[5]));
        self.q.renormalize_fast();
        self.phi += dq[6];
    }

    /// Move the tractor, at rest, toward its static equilibrium on the
    /// loaded contacts by Newton iterations on [`Simulation::static_residual`]
    /// (at most `max_iterations`, until the residual is below `target` as a
    /// fraction of the weight, see `residual_size`). A quasi-static test uses
    /// it to correct its continuation predictor: the increment then starts in
    /// equilibrium instead of ringing down from the predictor's error. An
    /// iteration that does not reduce the residual, or that moves a point by
    /// more than `max_move` (m), is undone and ends the correction. The
    /// change of stored energy is booked as work of the ground, as in
    /// [`Simulation::set_configuration`]. Returns the residual reached.
    pub fn correct_to_equilibrium(&mut self, max_iterations: usize, target: f64, max_move: f64) -> f64 {
        self.flush_ground_work();
        let mut stored = 0.0;
        let (q, k) = self.static_residual_and_energy(true, Some(&mut stored));
        let r0 = self.residual_size(&q);
        if r0 < target || max_iterations == 0 {
            return r0;
        }
        let [mut start, mut before] = std::mem::take(&mut self.corrector_saved);
        self.configuration_into(&mut start);
        let e0 = self.audit.kinetic_j + stored;
        let r = self.correct_from(&start, &mut before, (q, k, r0), e0, (max_iterations, target, max_move));
        self.corrector_saved = [start, before];
        r
    }

    /// [`Simulation::correct_to_equilibrium`] from the configuration `start`
    /// with its residual `(q, k, r0)` and energy `e0` (kinetic plus stored,
    /// J); `before` holds each trial's starting state.
    fn correct_from(
        &mut self,
        start: &Configuration,
        before: &mut Configuration,
        (mut q, mut k, r0): (Vec7, M7, f64),
        e0: f64,
        (max_iterations, target, max_move): (usize, f64, f64),
    ) -> f64 {
        let mut r = r0;
        for it in 0..max_iterations {
            let Some(dq) = solve7(&k, &q.into()).map(Vec7::from) else {
                break;
            };
            let reach = Vector3::new(dq[0], dq[1], dq[2]).norm()
                + Vector3::new(dq[3], dq[4], dq[5]).norm() * (self.model.width + self.model.length)
                + dq[6].abs() * self.model.width;
            if !reach.is_finite() || reach > max_move {
                break;
            }
            self.configuration_into(before);
            self.displace(&dq);
            // The trial's stiffness only where another iteration reads it
            // (the residual again with it: the same numbers).
            let (q1, _) = self.static_residual_rows(false);
            let r1 = self.residual_size(&q1);
            if !(r1.is_finite() && r1 < r) {
                self.restore(before);
                break;
            }
            r = r1;
            if r < target || it + 1 == max_iterations {
                break;
            }
            (q, k) = self.static_residual_rows(true);
        }
        if r >= r0 {
            self.restore(start);
            return r0;
        }
        self.come_to_rest_by_ground_work(e0);
        r
    }

    /// Put back a configuration without booking anything (undoing a trial move).
    fn restore(&mut self, c: &Configuration) {
        self.r = c.rear_cog;
        self.q = UnitQuaternion::from_rotation_matrix(&nalgebra::Rotation3::from_matrix_unchecked(c.rotation));
        self.phi = c.axle_angle;
        for (st, d) in self.contacts.iter_mut().zip(&c.deflections) {
            st.deflection = *d;
        }
    }
}

/// `k += (g_p·g_rᵀ)·c` entry by entry: `(g_p[i]·g_r[j])·c`, nalgebra's
/// order for `g_p * g_r.transpose() * c` (a subtraction is `c` negated, exact).
#[inline(always)]
fn outer_add(k: &mut M7, gp: &Vec7, gr: &Vec7, c: f64) {
    for i in 0..7 {
        for j in 0..7 {
            k[i][j] += gp[i] * gr[j] * c;
        }
    }
}
