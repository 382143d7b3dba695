//! The adaptive step control of the handling model's RK4 integration
//! (docs/methods.md §9): where a step may end on the grid of `step_s`, its
//! error estimate, the growth of the next step, and the checks that send a
//! long step back to the grid (an extreme or a wheel's lift and landing
//! inside it).

use super::{Integrator, StepEnd, Summary, STABLE_DECAY_STEP};
use crate::arctan::atan2_right;
use crate::model::{Evaluation, InputValues, State};

/// Where the next step may end: the grid of `step_s` counted from its last
/// anchor (a breakpoint or an event), and the times no step crosses.
#[derive(Debug, Clone, Copy)]
pub(super) struct StepBounds {
    pub(super) anchor: f64,
    pub(super) k_steps: u64,
    pub(super) h: f64,
    pub(super) breakpoint: Option<f64>,
    pub(super) end: f64,
    pub(super) next_output: f64,
}

impl StepBounds {
    /// The grid point `m` intervals on.
    pub(super) fn grid(&self, m: u64) -> f64 {
        self.anchor + (self.k_steps + m) as f64 * self.h
    }

    /// The end of a step of `m` grid intervals, moved onto the next
    /// breakpoint or the run's end where it reaches them, and whether it
    /// ends on a breakpoint.
    pub(super) fn end_of(&self, m: u64) -> (f64, bool) {
        let mut t1 = self.grid(m);
        let mut at_breakpoint = false;
        if let Some(b) = self.breakpoint {
            if b <= t1 + 1e-9 * self.h {
                t1 = b;
                at_breakpoint = true;
            }
        }
        if self.end <= t1 + 1e-9 * self.h {
            at_breakpoint = at_breakpoint && (self.end - t1).abs() <= 1e-12;
            t1 = self.end;
        }
        (t1, at_breakpoint)
    }

    /// A step of several grid intervals from `t`: at most `most`, as many as
    /// the explicit step's stability allows at the decay rate bound `rate`,
    /// and no further than the next breakpoint, output time or end. Its
    /// intervals, end and whether it ends on a breakpoint; `None` under two.
    pub(super) fn long_step(&self, t: f64, rate: f64, most: u64) -> Option<(u64, f64, bool)> {
        let mut n = 0u64;
        for m in 1..=most {
            let tm = self.grid(m);
            if rate * (tm - t) > STABLE_DECAY_STEP {
                break;
            }
            n = m;
            if self.breakpoint.is_some_and(|b| b <= tm + 1e-9 * self.h)
                || self.end <= tm + 1e-9 * self.h
                || tm >= self.next_output - 1e-9 * self.h
            {
                break;
            }
        }
        (n >= 2).then(|| {
            let (t1, at_breakpoint) = self.end_of(n);
            (n, t1, at_breakpoint)
        })
    }
}

/// The grid intervals of the step after one of `n` whose error estimate was
/// `err` (of its tolerance): the most, at most twice as many and within
/// `1 … n_max`, whose estimate, scaled as `h⁴` (its order), stays within the
/// tolerance: `m⁴ err ≤ n⁴`. No safety factor below the tolerance: the whole
/// grid intervals are the margin; with `0.9 err^(−1/4)` grid steps at `err`
/// above `(0.9/2)⁴ = 0.041` stayed on the grid although two intervals'
/// estimate, `16 err`, was within the tolerance up to 1/16 (docs/validation.md
/// §9, Speed).
pub(super) fn grown(n: u64, err: f64, n_max: u64) -> u64 {
    let n4 = (n * n * n * n) as f64;
    let fits = |m: u64| err * (m * m * m * m) as f64 <= n4;
    match (n..=(2 * n).min(n_max)).take_while(|&m| fits(m)).last() {
        Some(m) => m,
        // A grid step above the tolerance (it is taken anyway): one again.
        None if n == 1 => 1,
        None => ((n as f64 * 0.9 * err.powf(-0.25)).floor() as u64).clamp(1, n_max),
    }
}

impl Integrator<'_> {
    /// [`StepBounds::long_step`] at the decay rate bound `rate` (the trace
    /// of the tyre damping), or at its stiffest mode where the trace would
    /// hold the step (`Vehicle::stiffest_decay_rate`; the grid steps keep
    /// the trace).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn long_step(
        &self,
        bounds: &StepBounds,
        t: f64,
        y: &State,
        inp: &InputValues,
        e: &Evaluation,
        rate: f64,
        most: u64,
    ) -> Option<(u64, f64, bool)> {
        let rate = if rate * (bounds.grid(most) - t) > STABLE_DECAY_STEP {
            self.veh.stiffest_decay_rate(y, inp, e, rate)
        } else {
            rate
        };
        bounds.long_step(t, rate, most)
    }

    /// The local error estimate of the last full RK4 step from `y0` to
    /// `end` (length `h`), against `tolerance`: the embedded third-order
    /// solution `y0 + h (k1 + 2 k2 + 2 k3 + k5)/6`, whose fifth slope is the
    /// slope at the step's end (computed anyway as the next step's first),
    /// differs from RK4's by `h (k4 − k5)/6`; its largest component relative
    /// to `tolerance (1 + |y_i|)`. It is of order `h⁴`, RK4's own error of
    /// order `h⁵`, so the estimate is conservative (docs/methods.md §9).
    pub(super) fn error_norm(&self, y0: &State, end: &StepEnd, h: f64, tolerance: f64) -> f64 {
        let mut err = 0.0f64;
        for i in 0..7 {
            let estimate = h / 6.0 * (self.k4[i] - end.e.deriv[i]).abs();
            err = err.max(estimate / (tolerance * (1.0 + y0[i].abs().max(end.y[i].abs()))));
        }
        err
    }

    /// Whether the last full step, from `(y0, e0)` to `end` over `n` grid
    /// intervals (the inner grid points at the fractions `fraction(m)`,
    /// `m = 1 … n − 1`), may hold at an inner grid point a value of a
    /// tracked extreme (|a_y|, the margin, the speed, |r|, the sideslip)
    /// beyond both its ends and the value recorded so far, or a wheel's lift
    /// and landing between two ends where it is down (or up). Each quantity is
    /// taken as the parabola through its values at the step's start, at the
    /// third stage's midpoint state and at its end; the difference between
    /// the second and third stages' midpoint values (local errors of order
    /// `h²` and `h³`) is its uncertainty. Excesses below 1e-10
    /// of the value are not looked for (a plateau: the value is the same to
    /// that, only the grid point where it is reached may differ).
    pub(super) fn may_hold_extreme(
        &self,
        y0: &State,
        e0: &Evaluation,
        end: &StepEnd,
        recorded: &Summary,
        fraction: impl Fn(u64) -> f64,
        n: u64,
    ) -> bool {
        let quantities = |y: &State, a_y: f64| -> [f64; 5] {
            [
                a_y.abs(),
                -self.limit.margin(a_y),
                y[0].hypot(y[1]),
                y[2].abs(),
                // As Summary::track: the sideslip only above 0.5 m/s (the
                // arctangent of the slip angles, within one unit of the
                // last place of the platform's: this only decides a step).
                if y[0] > 0.5 {
                    atan2_right(y[1], y[0]).abs()
                } else {
                    f64::NEG_INFINITY
                },
            ]
        };
        // A wheel that may lift and land again (or land and lift) inside:
        // its load's parabola through the start, the third stage's midpoint
        // and the end, less its uncertainty, reaching zero at an inner grid
        // point, or a lifted wheel loaded at a midpoint stage.
        for w in 0..4 {
            let (a, b) = (e0.loads.four[w], end.e.loads.four[w]);
            let (mid2, mid) = (self.trace[0].2[w], self.trace[1].2[w]);
            if a <= 0.0 && b <= 0.0 {
                if mid2 > 0.0 || mid > 0.0 {
                    return true;
                }
                continue;
            }
            if a <= 0.0 || b <= 0.0 {
                continue; // an event at an end: the event search finds it
            }
            let slack = (mid2 - mid).abs();
            let lin = -3.0 * a + 4.0 * mid - b;
            let quad = 2.0 * (a + b) - 4.0 * mid;
            for m in 1..n {
                let s = fraction(m);
                if a + s * (lin + s * quad) - slack <= 0.0 {
                    return true;
                }
            }
        }
        let q0 = quantities(y0, e0.a_y);
        let q1 = quantities(&end.y, end.e.a_y);
        let q2 = quantities(&self.trace[0].0, self.trace[0].1);
        let q3 = quantities(&self.trace[1].0, self.trace[1].1);
        let record = [
            recorded.max_lateral_acceleration,
            -recorded.min_overturn_margin,
            recorded.max_speed,
            recorded.max_yaw_rate,
            recorded.max_sideslip,
        ];
        // Sizes below which a quantity is zero for this purpose (m/s², 1, m/s, rad/s, rad).
        const FLOOR: [f64; 5] = [1e-3, 1e-3, 1e-3, 1e-4, 1e-4];
        for j in 0..5 {
            let (a, b, mid2, mid) = (q0[j], q1[j], q2[j], q3[j]);
            let finite = [a, b, mid2, mid].map(f64::is_finite);
            if finite != [true; 4] {
                if finite.contains(&true) {
                    // The sideslip starts or stops being tracked inside.
                    return true;
                }
                continue;
            }
            let top = a.max(b).max(record[j]);
            let slack = (mid2 - mid).abs();
            let ignore = 1e-10 * top.abs().max(FLOOR[j]);
            let lin = -3.0 * a + 4.0 * mid - b;
            let quad = 2.0 * (a + b) - 4.0 * mid;
            for m in 1..n {
                let s = fraction(m);
                if a + s * (lin + s * quad) + slack > top + ignore {
                    return true;
                }
            }
        }
        false
    }
}
