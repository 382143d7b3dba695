//! Long steps over a slow motion.
//!
//! A tractor held a hundredth of a degree past its tipping angle leaves its
//! unstable equilibrium at a few per second: seconds of simulated time in
//! which nothing switches, at a step the stiffest contact mode holds to
//! `0.5/ω_max` (thousands of steps on the reference 4WD, most of a tilt
//! test's work). The stiff modes are at rest then; the slow motion is what
//! moves. A long step lets the springs of the contacts in their linear range
//! (pressing, sticking) and of the engaged stop act at the trapezoidal
//! position `q(n) + β·h²·a`, `β = ¼`: the step's matrix becomes
//! `M + h/2·C + h²/4·K`, the Newmark average-acceleration rule, stable for
//! any step on linear springs. For the slow motion the step is then limited
//! by its accuracy alone.
//!
//! A long step is taken only where no contact can change its state within
//! it (a loaded one keeps its load, sticks and cannot rebound off the
//! ground, one in the air stays there, the stop stays engaged or free, each
//! with a safety factor on its approach at the current velocity and
//! acceleration), where no contact slides, and where the body turns by at
//! most a few milliradians. Where any of these fails, and where a damper of
//! the long step leaves its linear range, the step is a regular one: every
//! switch is met at the regular step as before. The first regular-length
//! step after a long one keeps the springs' share (its kick spans half the
//! long step).

use super::contact_law::StepLoads;
use super::step::StepFrame;
use super::Simulation;
use crate::terrain::Terrain;
use crate::Rigid3dError;

/// Safety factor on a contact's approach to its switch over a long step.
const SAFETY: f64 = 4.0;
/// Largest turn of the body over a long step, rad.
const MAX_TURN: f64 = 2e-3;
/// Largest long step, s: the slow motion of a tipping tractor grows at a few
/// per second, so 5 ms keeps `h·λ` near 0.02.
const MAX_LONG_STEP_S: f64 = 5e-3;
/// A step whose drift exceeds this many regular steps was a long one.
const TRANSITION: f64 = 1.5;

impl<T: Terrain> Simulation<T> {
    /// One step of up to `factor` regular steps where nothing can switch
    /// within it (see the module documentation), else a regular one.
    /// Returns whether the step's matrix was stiffened (a long step, or the
    /// regular-length step right after one): its accelerations are then
    /// those of the stiffened matrix, which a settling test must not read.
    pub fn advance_long(&mut self, factor: f64) -> Result<bool, Rigid3dError> {
        let Some(h) = self.long_step(factor) else {
            return self.regular_step(None);
        };
        let frame = self.step_frame_with(h, 0.5 * h, true);
        let mut loads = self.contact_forces(&frame);
        self.book_pending_ground_work(&frame.rot);
        let mut stop = self.axle_stop(&frame, &mut loads);
        let (m_rows, b) = self.mass_rows(&frame);
        let (acc, switched) = self.accelerations(&frame, &mut loads, &mut stop, &m_rows, &b)?;
        if switched {
            // A damper left its linear range: a regular step instead.
            return self.regular_step(Some(loads));
        }
        self.complete_step(&frame, &m_rows, &acc, &mut loads, stop.as_ref())?;
        Ok(true)
    }

    /// The frame of a regular-length step. Right after a long step it keeps
    /// the springs' share in its matrix: its kick spans half the long step,
    /// which with explicit springs would set the stiff modes ringing.
    #[inline(always)]
    pub(super) fn regular_frame(&self) -> StepFrame {
        if self.after_long_step() {
            self.step_frame_with(self.step, 0.5 * self.step, true)
        } else {
            self.step_frame()
        }
    }

    /// Was the last step a long one?
    #[inline(always)]
    pub fn after_long_step(&self) -> bool {
        self.last_drift > TRANSITION * self.step
    }

    /// A regular-length step ([`Simulation::regular_frame`]); returns
    /// whether its matrix was stiffened. `given_up`: the loads of a long step
    /// given up (the contact pass books the elastic energy of a contact that
    /// left the ground once: it is carried over).
    fn regular_step(&mut self, given_up: Option<StepLoads>) -> Result<bool, Rigid3dError> {
        let after_long = self.after_long_step();
        let frame = self.regular_frame();
        let mut loads = self.contact_forces(&frame);
        self.book_pending_ground_work(&frame.rot);
        loads.slide_diss += given_up.map_or(0.0, |g| g.slide_diss);
        let mut stop = self.axle_stop(&frame, &mut loads);
        let (m_rows, b) = self.mass_rows(&frame);
        let (acc, _) = self.accelerations(&frame, &mut loads, &mut stop, &m_rows, &b)?;
        self.complete_step(&frame, &m_rows, &acc, &mut loads, stop.as_ref())?;
        Ok(after_long)
    }

    /// The long step's length, or `None` where a regular step is needed.
    fn long_step(&self, factor: f64) -> Option<f64> {
        // `factor` below 2 (or NaN) asks for no long steps.
        if self.steps == 0 || !self.audit_started || factor.is_nan() || factor < 2.0 {
            return None;
        }
        let u = &self.u_half;
        let w = nalgebra::Vector3::new(u[3], u[4], u[5]).norm() + u[6].abs();
        let mut h = (factor * self.step).min(MAX_LONG_STEP_S);
        if w > 0.0 {
            h = h.min(MAX_TURN / w);
        }
        if h < 2.0 * self.step {
            return None;
        }
        let margins = (h, self.last_drift, SAFETY);
        let (u7, a7): ([f64; 7], [f64; 7]) = ((*u).into(), self.acc.into());
        let rot = self.q.to_rotation_matrix().into_inner();
        for ((kin, st), p) in self.kin.iter().zip(&self.contacts).zip(&self.model.contacts) {
            let keeps = if kin.active {
                kin.keeps_regime((&u7, &a7), &p.props, st.deflection.norm(), self.omega_min, margins)
            } else {
                kin.stays_clear((u, &self.acc), &rot, st.gap, margins)
            };
            if !keeps {
                return None;
            }
        }
        if let Some(f) = &self.model.front {
            // The stop engaged stays engaged, pressing and clear of its
            // rebound, as a loaded contact; a free axle stays free.
            let reach = h * SAFETY;
            let e = self.phi.abs() - f.limit;
            let rate = self.phi.signum() * u[6];
            let drift = 0.5 * self.acc[6].abs() * reach * reach;
            let stays = if e > 0.0 {
                let e_min = e + rate.min(0.0) * reach - drift;
                let omega = self.omega_min.max(1e-9);
                e_min > SAFETY * rate.abs() / omega && f.stop.stiffness * e_min > SAFETY * f.stop.damping * rate.abs()
            } else {
                e + rate.max(0.0) * reach + drift < 0.0
            };
            if !stays {
                return None;
            }
        }
        Some(h)
    }
}
