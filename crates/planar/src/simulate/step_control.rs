//! The adaptive step control of the handling model's RK4 integration
//! (docs/methods.md §9): where a step may end on the grid of `step_s`, its
//! error estimate, the growth of the next step, and the checks that send a
//! long step back to the grid (an extreme or a wheel's lift and landing
//! inside it).

use super::dormand_prince::{C, E, TRACE_STAGES};
use super::{Integrator, StepEnd, Summary, Trial, STABLE_DECAY_STEP};
use crate::arctan::atan2_right;
use crate::model::{Evaluation, InputValues, State, StepInputs};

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
/// `err` (of its tolerance), for an estimate of order `h^order` (4: RK4's,
/// 5: Dormand–Prince's): the most, at most twice as many and within
/// `1 … n_max`, whose estimate, so scaled, stays within the tolerance:
/// `m⁴ err ≤ n⁴` for RK4. No safety factor below the tolerance: the whole
/// grid intervals are the margin; with `0.9 err^(−1/4)` grid steps at `err`
/// above `(0.9/2)⁴ = 0.041` stayed on the grid although two intervals'
/// estimate, `16 err`, was within the tolerance up to 1/16 (docs/validation.md
/// §9, Speed).
#[inline]
pub(super) fn grown(n: u64, err: f64, n_max: u64, order: u32) -> u64 {
    let power = |m: u64| (m * m * m * m * if order == 5 { m } else { 1 }) as f64;
    let fits = |m: u64| err * power(m) <= power(n);
    match (n..=(2 * n).min(n_max)).take_while(|&m| fits(m)).last() {
        Some(m) => m,
        // A grid step above the tolerance (it is taken anyway): one again.
        None if n == 1 => 1,
        None => ((n as f64 * 0.9 * err.powf(-1.0 / order as f64)).floor() as u64).clamp(1, n_max),
    }
}

/// The grid intervals to try after a step of `n` whose estimate `err` was
/// above the tolerance: `0.9 err^(−1/order)` of it, at least one and fewer
/// than `n`.
pub(super) fn shrunk(n: u64, err: f64, order: u32) -> u64 {
    ((n as f64 * 0.9 * err.powf(-1.0 / order as f64)).floor() as u64).clamp(1, n - 1)
}

/// The adaptive control's plan: the next long step's grid intervals, the
/// grid steps to take before it, and its method. A Dormand–Prince step
/// costs six evaluations, RK4's four: RK4 is kept where its estimate lets
/// it take two thirds of the intervals or more (docs/methods.md §9).
#[derive(Debug, Clone, Copy)]
pub(super) struct Plan {
    /// The grid intervals the next long step asks for.
    pub(super) n: u64,
    /// Grid steps still to take before a long step may be asked for.
    pub(super) nominal_left: u64,
    /// Whether the long steps are Dormand–Prince ones.
    pub(super) fifth: bool,
    /// Grid steps before the fifth-order step is tried again after one
    /// that could not take two grid intervals (doubled on each).
    backoff: u64,
    /// Fifth-order steps of the longest length before RK4 is tried at it
    /// again, and that wait's next length (doubled after each try RK4
    /// could not take).
    rk4_wait: u64,
    rk4_gap: u64,
}

impl Default for Plan {
    fn default() -> Self {
        Plan {
            n: 1,
            nominal_left: 0,
            fifth: false,
            backoff: 2,
            rk4_wait: 0,
            rk4_gap: 2,
        }
    }
}

impl Plan {
    /// After an RK4 grid step whose estimate was `err`: RK4's growth, or,
    /// where RK4 cannot take two grid intervals, a fifth-order step of two.
    pub(super) fn after_grid_step(&mut self, err: f64, n_max: u64) {
        self.n = grown(1, err, n_max, 4);
        self.fifth = self.n == 1 && n_max >= 2;
        if self.fifth {
            self.n = 2;
        }
    }

    #[inline]
    /// After a long step of `n` accepted at `err`; a fifth-order step of
    /// the longest length tries RK4 at it (after a wait).
    fn accepted(&mut self, n: u64, err: f64, n_max: u64) {
        if self.fifth {
            self.n = grown(n, err, n_max, 5);
            self.backoff = 2;
            if n == n_max && self.n == n_max {
                if self.rk4_wait == 0 {
                    self.fifth = false;
                } else {
                    self.rk4_wait -= 1;
                }
            }
        } else {
            self.n = grown(n, err, n_max, 4);
            self.rk4_gap = 2;
        }
    }

    /// After a long step of `n` rejected at `err`. An RK4 step whose next
    /// try would be below two thirds of it gives way to a fifth-order step
    /// of `n`; a fifth-order one that could not take two grid intervals
    /// waits `backoff` grid steps.
    #[cold]
    fn rejected(&mut self, n: u64, err: f64) {
        if self.fifth {
            let m = ((n as f64 * 0.9 * err.powf(-0.2)).floor() as u64).min(n - 1);
            if m >= 2 {
                self.n = m;
            } else {
                self.n = 2;
                self.nominal_left = self.backoff;
                self.backoff = (2 * self.backoff).min(64);
            }
        } else {
            let m = shrunk(n, err, 4);
            if 3 * m < 2 * n {
                self.fifth = true;
                self.n = n;
                self.rk4_wait = self.rk4_gap;
                self.rk4_gap = (2 * self.rk4_gap).min(64);
            } else {
                self.n = m;
            }
        }
    }
}

impl Integrator<'_> {
    /// A long step of `n` grid intervals from `(t, y)` (evaluated as `e`)
    /// to `t1` by the plan's method: its end where its estimate is within
    /// `tolerance` and it holds no event, failure or possible extreme inside;
    /// else `None`, with the plan changed (a shorter step, or grid steps).
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    pub(super) fn long_trial(
        &mut self,
        plan: &mut Plan,
        bounds: &StepBounds,
        (t, y, e, p): (f64, &State, &Evaluation, &StepInputs),
        t1: f64,
        n: u64,
        (tolerance, n_max): (f64, u64),
        recorded: &Summary,
    ) -> Option<StepEnd> {
        let f0 = self.flags(y, e);
        self.start_loads = e.loads.active;
        let h = t1 - t;
        // Until the next grid step (`Integrator::step_or_part`).
        self.fifth_order = plan.fifth;
        match self.try_step(t, y, h, 1.0, p, &e.deriv) {
            Trial::Reached(end, f) if !f0.eventful(&f) => {
                let err = if plan.fifth {
                    self.error_norm::<true>(y, &end, h, tolerance)
                } else {
                    self.error_norm::<false>(y, &end, h, tolerance)
                };
                if err > 1.0 {
                    plan.rejected(n, err);
                    None
                } else if self.may_hold_extreme(y, e, &end, recorded, |m| (bounds.grid(m) - t) / h, n) {
                    plan.nominal_left = n;
                    None
                } else {
                    plan.accepted(n, err, n_max);
                    Some(end)
                }
            }
            // An event, a tip-over or a failure inside: the grid steps
            // find it as the fixed steps do.
            _ => {
                plan.nominal_left = n;
                None
            }
        }
    }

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
    /// `FIFTH`: the last Dormand–Prince step's, its fifth-order solution
    /// against the embedded fourth-order one (`h Σ e_i k_i`, of order `h⁵`).
    #[inline(always)]
    pub(super) fn error_norm<const FIFTH: bool>(&self, y0: &State, end: &StepEnd, h: f64, tolerance: f64) -> f64 {
        let mut err = 0.0f64;
        let scale = |i: usize| tolerance * (1.0 + y0[i].abs().max(end.y[i].abs()));
        if FIFTH {
            for i in 0..7 {
                let estimate = h * (self.dp_error[i] + E[6] * end.e.deriv[i]).abs();
                err = err.max(estimate / scale(i));
            }
        } else {
            for i in 0..7 {
                let estimate = h / 6.0 * (self.k4[i] - end.e.deriv[i]).abs();
                err = err.max(estimate / scale(i));
            }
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
        if self.fifth_order {
            self.may_hold::<true>(y0, e0, end, recorded, fraction, n)
        } else {
            self.may_hold::<false>(y0, e0, end, recorded, fraction, n)
        }
    }

    /// [`Integrator::may_hold_extreme`] for a Dormand–Prince step (`FIFTH`)
    /// or an RK4 one.
    fn may_hold<const FIFTH: bool>(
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
            let inside = Inside::new::<FIFTH>(a, b, mid2, mid);
            for m in 1..n {
                if inside.at::<FIFTH>(fraction(m)).0 <= 0.0 {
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
            let ignore = 1e-10 * top.abs().max(FLOOR[j]);
            let inside = Inside::new::<FIFTH>(a, b, mid2, mid);
            for m in 1..n {
                if inside.at::<FIFTH>(fraction(m)).1 > top + ignore {
                    return true;
                }
            }
        }
        false
    }
}

/// A quantity's quadratics over a step (`Integrator::may_hold_extreme`),
/// from its values `a` at the start and `b` at the end and at the two
/// traced stages (`first`, `second`). RK4: the parabola through the second
/// midpoint stage, give or take the two midpoint values' difference.
/// Dormand–Prince (`FIFTH`): the parabolas through either traced stage (at
/// 3/10 and 4/5 of the step, `TRACE_STAGES`), from the lower less their
/// difference to the higher plus it.
struct Inside {
    a: f64,
    lin: [f64; 2],
    quad: [f64; 2],
    /// RK4's uncertainty.
    slack: f64,
}

impl Inside {
    fn new<const FIFTH: bool>(a: f64, b: f64, first: f64, second: f64) -> Inside {
        if FIFTH {
            let parabola = |mid: f64, c: f64| {
                let curve = (mid - a - (b - a) * c) / (c * (c - 1.0));
                (b - a - curve, curve)
            };
            let (p, q) = (
                parabola(first, C[TRACE_STAGES[0]]),
                parabola(second, C[TRACE_STAGES[1]]),
            );
            Inside {
                a,
                lin: [p.0, q.0],
                quad: [p.1, q.1],
                slack: 0.0,
            }
        } else {
            let lin = -3.0 * a + 4.0 * second - b;
            let quad = 2.0 * (a + b) - 4.0 * second;
            Inside {
                a,
                lin: [lin; 2],
                quad: [quad; 2],
                slack: (first - second).abs(),
            }
        }
    }

    /// The lowest and highest value at the fraction `s` of the step.
    fn at<const FIFTH: bool>(&self, s: f64) -> (f64, f64) {
        let p = self.a + s * (self.lin[0] + s * self.quad[0]);
        if FIFTH {
            let q = self.a + s * (self.lin[1] + s * self.quad[1]);
            let d = (p - q).abs();
            (p.min(q) - d, p.max(q) + d)
        } else {
            (p - self.slack, p + self.slack)
        }
    }
}
