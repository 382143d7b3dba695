//! The fifth-order step of the adaptive control's long steps where RK4 is
//! held to the grid by its error estimate (docs/methods.md §9): the
//! Dormand–Prince 5(4) pair (J. R. Dormand and P. J. Prince, "A family of
//! embedded Runge–Kutta formulae", J. Comput. Appl. Math. 6 (1980) 19–26),
//! its seventh slope the slope at the step's end, computed anyway as the
//! next step's first.

use super::Integrator;
use crate::model::{State, StepInputs};
use crate::PlanarError;

/// The stages' times as fractions of the step.
pub(super) const C: [f64; 6] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0];

/// The stages' coefficients `a_ij` (row `i` for stage `i + 1`).
#[rustfmt::skip]
const A: [[f64; 5]; 6] = [
    [0.0; 5],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0],
];

/// The fifth-order weights (the second slope's is zero).
#[rustfmt::skip]
const B: [f64; 6] = [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0];

/// The fifth-order weights less the embedded fourth-order ones, the last
/// for the slope at the step's end.
pub(super) const E: [f64; 7] = [
    71.0 / 57600.0,
    0.0,
    -71.0 / 16695.0,
    71.0 / 1920.0,
    -17253.0 / 339200.0,
    22.0 / 525.0,
    -1.0 / 40.0,
];

/// The stages whose states serve as the look inside the step
/// (`Integrator::may_hold_extreme`): the third and the fourth, at 3/10 and
/// 4/5 of the step, both of second order.
pub(super) const TRACE_STAGES: [usize; 2] = [2, 3];

impl Integrator<'_> {
    /// One Dormand–Prince step of length `h` from `(t, y)` with the known
    /// first slope `k1`, as [`Integrator::rk4`]: `false` where a stage's
    /// loads were unresolved. Keeps the error estimate's sum of the first
    /// six slopes (`dp_error`) and the trace stages' states.
    #[inline(never)]
    pub(super) fn dp5(
        &mut self,
        t: f64,
        y: &State,
        h: f64,
        p: &StepInputs,
        k1: &State,
    ) -> Result<(State, bool), PlanarError> {
        let mut k = [[0.0; 7]; 6];
        k[0] = *k1;
        // The stages start their load solves from the loads extrapolated
        // from the last stage's over the time between them.
        let rate = self.load_rate;
        for i in 1..6 {
            if let Some(rate) = &rate {
                let dt = (C[i] - C[i - 1]) * h;
                let guess = self.guess;
                self.guess = std::array::from_fn(|w| (guess[w] + dt * rate[w]).max(0.0));
            }
            let mut yi = *y;
            for (j, kj) in k.iter().enumerate().take(i) {
                let a = h * A[i][j];
                if a != 0.0 {
                    for (x, d) in yi.iter_mut().zip(kj) {
                        *x += a * d;
                    }
                }
            }
            let Some(ki) = self.stage(t + C[i] * h, &yi, p)? else {
                return Ok((*y, false));
            };
            if let Some(slot) = TRACE_STAGES.iter().position(|&s| s == i) {
                self.trace[slot] = (yi, self.scratch.a_y, self.scratch.loads.four);
            }
            k[i] = ki;
        }
        let mut o = *y;
        let mut err = [0.0; 7];
        for (j, kj) in k.iter().enumerate() {
            for c in 0..7 {
                o[c] += h * B[j] * kj[c];
                err[c] += E[j] * kj[c];
            }
        }
        self.dp_error = err;
        Ok((o, true))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The tableau as printed: each row sums to its time, the weights meet
    /// the quadrature conditions to fifth order (`Σ b c^k = 1/(k+1)`) and
    /// two of the tree conditions, and the embedded weights `B − E` to
    /// fourth order (a typo in a coefficient breaks one of these).
    #[test]
    fn the_tableau_meets_its_order_conditions() {
        for i in 0..6 {
            let row: f64 = A[i].iter().sum();
            assert!((row - C[i]).abs() < 1e-14, "row {i}: {row} against {}", C[i]);
        }
        // The seventh slope is taken at the end (time 1) with the weights B.
        let c7 = |j: usize| if j < 6 { C[j] } else { 1.0 };
        for k in 0..5 {
            let b: f64 = (0..6).map(|j| B[j] * C[j].powi(k)).sum();
            let embedded: f64 = (0..7)
                .map(|j| (if j < 6 { B[j] } else { 0.0 } - E[j]) * c7(j).powi(k))
                .sum();
            let exact = 1.0 / (k + 1) as f64;
            assert!((b - exact).abs() < 1e-14, "fifth order, c^{k}: {b}");
            if k < 4 {
                assert!((embedded - exact).abs() < 1e-14, "fourth order, c^{k}: {embedded}");
            }
        }
        // Σ b_i a_ij c_j = 1/6 and Σ b_i a_ij c_j² = 1/12.
        for (k, exact) in [(1, 1.0 / 6.0), (2, 1.0 / 12.0)] {
            let s: f64 = (0..6)
                .map(|i| B[i] * (0..5).map(|j| A[i][j] * C[j].powi(k)).sum::<f64>())
                .sum();
            assert!((s - exact).abs() < 1e-14, "tree condition c^{k}: {s}");
        }
    }
}
