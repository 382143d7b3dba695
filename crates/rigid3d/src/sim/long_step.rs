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
//! it (a loaded one keeps its load and sticks, one in the air stays there,
//! the stop stays as it is, each with a safety factor on its approach at
//! the current velocity), where no contact slides, and where the body turns
//! by at most a few milliradians. Where any of these fails, and where a
//! damper of the long step leaves its linear range, the step is a regular
//! one: every switch is met at the regular step as before.

use super::contact_law::StepLoads;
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

impl<T: Terrain> Simulation<T> {
    /// One step of up to `factor` regular steps where nothing can switch
    /// within it (see the module documentation), else a regular step.
    /// Returns whether the step was long. A long step's accelerations are
    /// those of the stiffened matrix: a settling test must not read them.
    pub fn advance_long(&mut self, factor: f64) -> Result<bool, Rigid3dError> {
        let Some(h) = self.long_step(factor) else {
            self.advance()?;
            return Ok(false);
        };
        let frame = self.step_frame_with(h, 0.5 * h, true);
        let mut loads = self.contact_forces(&frame);
        let mut stop = self.axle_stop(&frame, &mut loads);
        let (m_rows, b) = self.mass_rows(&frame);
        let (acc, switched) = self.accelerations(&frame, &mut loads, &mut stop, &m_rows, &b)?;
        if switched {
            // A damper left its linear range: the regular step, with what the
            // contact pass booked for the contacts that left the ground.
            self.regular_step_after(loads)?;
            return Ok(false);
        }
        self.complete_step(&frame, &m_rows, &acc, &mut loads, stop.as_ref())?;
        Ok(true)
    }

    /// A regular step after a long one was given up: the contact pass books
    /// the elastic energy of a contact that left the ground once, so the
    /// given-up pass's booking is carried over.
    fn regular_step_after(&mut self, given_up: StepLoads) -> Result<(), Rigid3dError> {
        let frame = self.step_frame();
        let mut loads = self.contact_forces(&frame);
        loads.slide_diss += given_up.slide_diss;
        let mut stop = self.axle_stop(&frame, &mut loads);
        let (m_rows, b) = self.mass_rows(&frame);
        let (acc, _) = self.accelerations(&frame, &mut loads, &mut stop, &m_rows, &b)?;
        self.complete_step(&frame, &m_rows, &acc, &mut loads, stop.as_ref())
    }

    /// The long step's length, or `None` where a regular step is needed.
    fn long_step(&self, factor: f64) -> Option<f64> {
        if self.steps == 0 || !self.audit_started {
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
        let u7: [f64; 7] = (*u).into();
        let rot = self.q.to_rotation_matrix().into_inner();
        for ((kin, st), p) in self.kin.iter().zip(&self.contacts).zip(&self.model.contacts) {
            let keeps = if kin.active {
                kin.keeps_regime(&u7, &p.props, st.deflection.norm(), margins)
            } else {
                kin.stays_clear(u, &rot, st.gap, margins)
            };
            if !keeps {
                return None;
            }
        }
        if let Some(f) = &self.model.front {
            // The stop engaged stays engaged (and pressing), a free axle free.
            let e = self.phi.abs() - f.limit;
            let rate = self.phi.signum() * u[6];
            let e_next = e + rate * (h * SAFETY);
            if (e > 0.0) != (e_next > 0.0) || (e > 0.0 && f.stop.stiffness * e_next + f.stop.damping * rate <= 0.0) {
                return None;
            }
        }
        Some(h)
    }
}
