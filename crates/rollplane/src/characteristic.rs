//! Piecewise-linear force–deflection characteristics with plastic memory, in
//! the flexibility form of Chisholm 1979, eqs 5a–7a and 21–22.
//!
//! A characteristic works in its compression coordinate ξ (deflection in the
//! non-linear direction, m) and compressive force P (N). Each straight line
//! of the curve is written `ξ = ξ_f0 + P / K` — flexibility `1/K` — so that a
//! rigid element is flexibility 0 and never needs a division by zero. The
//! lines are:
//!
//! * **tension** (ξ below the permanent set): linear elastic with the first
//!   stiffness, as Chisholm 1979 does for deflection opposite to the non-linear
//!   direction;
//! * **recovery** (between the set and the previous maximum after plastic
//!   loading): unloading and reloading with the recovery stiffness;
//! * **loading** segments of the virgin curve above the previous maximum;
//!   the maximum advances only on plastic segments, so elastic segments are
//!   retraced on unloading.
//!
//! Damping (eqs 20–22) is folded into the line: with the deflection rate
//! taken as `(ξ − ξ_b)/Δt` the total force `P = K(ξ − ξ_f0) + C(ξ − ξ_b)/Δt`
//! is again a straight line in ξ with flexibility `1/(K + C/Δt)`.

use overturn_model::rollplane::{Compression, ForceDeflectionSpec};

/// The line a characteristic is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Line {
    /// Below the permanent set: linear elastic with the first stiffness.
    Tension,
    /// Between the permanent set and the previous maximum.
    Recovery,
    /// Segment `j` of the loading curve.
    Loading(usize),
}

/// The memory of a characteristic: previous plastic maximum and current line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CharacteristicState {
    /// Largest compression reached on a plastic line, m.
    pub xi_max: f64,
    /// Spring force at `xi_max`, N.
    pub p_max: f64,
    /// Permanent set: compression at zero force on the recovery line, m.
    pub xi_set: f64,
    /// Current line.
    pub line: Line,
}

impl Default for CharacteristicState {
    fn default() -> Self {
        CharacteristicState {
            xi_max: 0.0,
            p_max: 0.0,
            xi_set: 0.0,
            line: Line::Loading(0),
        }
    }
}

/// A straight line of a characteristic, valid for `lo <= ξ <= hi`:
/// `ξ = xi_f0 + P / stiffness`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineData {
    /// Lower end of validity, m.
    pub lo: f64,
    /// Upper end of validity, m.
    pub hi: f64,
    /// Compression at zero spring force, m.
    pub xi_f0: f64,
    /// Stiffness, N/m.
    pub stiffness: f64,
}

/// A characteristic ready for the solver (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct Characteristic {
    /// Breakpoint deflections, m (`d[0] = 0`).
    d: Vec<f64>,
    /// Breakpoint forces, N (`f[0] = 0`).
    f: Vec<f64>,
    /// Segment stiffnesses, N/m (segment j from `d[j]` to `d[j+1]`; the last continues).
    k: Vec<f64>,
    /// Compression at zero force of each segment's line, `d[j] − f[j]/k[j]`, m.
    f0: Vec<f64>,
    /// Per segment: plastic?
    plastic: Vec<bool>,
    /// Recovery stiffness, N/m.
    recovery: f64,
    /// Damping, N·s/m.
    pub damping: f64,
    /// No deflection at all.
    pub rigid: bool,
    /// Which way compression points in the sign convention of the caller: −1 or +1.
    pub compression: Compression,
}

/// Tolerance on a line's validity range, m: a deflection this close to a
/// breakpoint belongs to both lines, which agree there (continuity), so that
/// the line tests of Chisholm 1979, Fig. 7 cannot oscillate.
pub const LINE_TOLERANCE: f64 = 1e-9;

impl Characteristic {
    /// Deflection of the last breakpoint, m: beyond it the last line is
    /// extrapolated (0 for a rigid direction).
    pub fn last_breakpoint(&self) -> f64 {
        self.d.last().copied().unwrap_or(0.0)
    }

    /// Build from a validated specification.
    pub fn new(s: &ForceDeflectionSpec) -> Self {
        if s.is_rigid() {
            return Characteristic {
                d: vec![0.0],
                f: vec![0.0],
                k: vec![f64::INFINITY],
                f0: vec![0.0],
                plastic: vec![false],
                recovery: f64::INFINITY,
                damping: 0.0,
                rigid: true,
                compression: s.compression,
            };
        }
        let mut d = vec![0.0];
        let mut f = vec![0.0];
        let mut k = Vec::new();
        for p in &s.breakpoints {
            k.push((p[1] - f[f.len() - 1]) / (p[0] - d[d.len() - 1]));
            d.push(p[0]);
            f.push(p[1]);
        }
        let f0 = (0..k.len()).map(|j| d[j] - f[j] / k[j]).collect();
        Characteristic {
            d,
            f,
            k,
            f0,
            plastic: s.plastic.clone(),
            recovery: s.recovery_stiffness,
            damping: s.damping,
            rigid: false,
            compression: s.compression,
        }
    }

    /// First (elastic) stiffness, N/m.
    pub fn initial_stiffness(&self) -> f64 {
        self.k[0]
    }

    fn segments(&self) -> usize {
        self.k.len()
    }

    /// Segment index containing compression `x` on the loading curve (the
    /// lower one at a breakpoint).
    fn segment_of(&self, x: f64) -> usize {
        let n = self.segments();
        (0..n).find(|&j| j + 1 == n || x < self.d[j + 1]).unwrap_or(n - 1)
    }

    /// The first loading segment above the previous maximum.
    fn first_loading(&self, st: &CharacteristicState) -> usize {
        let n = self.segments();
        (0..n)
            .find(|&j| j + 1 == n || st.xi_max < self.d[j + 1] - LINE_TOLERANCE)
            .unwrap_or(n - 1)
    }

    fn has_recovery(&self, st: &CharacteristicState) -> bool {
        st.xi_max > st.xi_set + LINE_TOLERANCE
    }

    /// The data of a line for the given memory.
    #[inline]
    pub fn line(&self, st: &CharacteristicState, line: Line) -> LineData {
        if self.rigid {
            return LineData {
                lo: f64::NEG_INFINITY,
                hi: f64::INFINITY,
                xi_f0: 0.0,
                stiffness: f64::INFINITY,
            };
        }
        match line {
            Line::Tension => LineData {
                lo: f64::NEG_INFINITY,
                hi: st.xi_set,
                xi_f0: st.xi_set,
                stiffness: self.k[0],
            },
            Line::Recovery => LineData {
                lo: st.xi_set,
                hi: st.xi_max,
                xi_f0: st.xi_set,
                stiffness: self.recovery_stiffness(st),
            },
            Line::Loading(j) => {
                let lo = if j == self.first_loading(st) {
                    st.xi_max.max(self.d[j])
                } else {
                    self.d[j]
                };
                let hi = if j + 1 == self.segments() {
                    f64::INFINITY
                } else {
                    self.d[j + 1]
                };
                LineData {
                    lo,
                    hi,
                    xi_f0: self.f0[j],
                    stiffness: self.k[j],
                }
            }
        }
    }

    /// Recovery stiffness used for the current memory: at least the secant to
    /// the previous maximum, so that the permanent set is never negative.
    fn recovery_stiffness(&self, st: &CharacteristicState) -> f64 {
        if st.xi_max > 0.0 {
            self.recovery.max(st.p_max / st.xi_max)
        } else {
            self.recovery
        }
    }

    /// The line next to `line` in the direction of increasing compression.
    pub fn line_above(&self, st: &CharacteristicState, line: Line) -> Option<Line> {
        let first = self.first_loading(st);
        match line {
            Line::Tension if self.has_recovery(st) => Some(Line::Recovery),
            Line::Tension | Line::Recovery => Some(Line::Loading(first)),
            Line::Loading(j) if j + 1 < self.segments() => Some(Line::Loading(j + 1)),
            Line::Loading(_) => None,
        }
    }

    /// The line next to `line` in the direction of decreasing compression.
    pub fn line_below(&self, st: &CharacteristicState, line: Line) -> Option<Line> {
        let first = self.first_loading(st);
        match line {
            Line::Tension => None,
            Line::Recovery => Some(Line::Tension),
            Line::Loading(j) if j > first => Some(Line::Loading(j - 1)),
            Line::Loading(_) if self.has_recovery(st) => Some(Line::Recovery),
            Line::Loading(_) => Some(Line::Tension),
        }
    }

    /// The line that contains compression `x` for the given memory.
    pub fn line_containing(&self, st: &CharacteristicState, x: f64) -> Line {
        if self.rigid {
            return Line::Loading(0);
        }
        if x <= st.xi_set {
            Line::Tension
        } else if x <= st.xi_max && self.has_recovery(st) {
            Line::Recovery
        } else {
            let j = self.segment_of(x).max(self.first_loading(st));
            Line::Loading(j)
        }
    }

    /// The damped line for a step of `dt` s from the previous compression
    /// `xi_b`: `ξ = offset + flexibility · P_total`. Rigid: `(0, 0)`.
    pub fn damped(&self, line: &LineData, xi_b: f64, dt: f64) -> (f64, f64) {
        if self.rigid {
            return (0.0, 0.0);
        }
        let ct = if dt > 0.0 { self.damping / dt } else { 0.0 };
        let kt = line.stiffness + ct;
        ((line.stiffness * line.xi_f0 + ct * xi_b) / kt, 1.0 / kt)
    }

    /// Spring force (without damping) at compression `x` on the given memory, N.
    pub fn spring_force(&self, st: &CharacteristicState, x: f64) -> f64 {
        if self.rigid {
            return 0.0;
        }
        let l = self.line(st, self.line_containing(st, x));
        l.stiffness * (x - l.xi_f0)
    }

    /// Accept compression `x` on `line` as the converged state of a step:
    /// advance the plastic maximum when on a plastic loading line.
    pub fn commit(&self, st: &mut CharacteristicState, line: Line, x: f64) {
        st.line = line;
        if self.rigid {
            return;
        }
        if let Line::Loading(j) = line {
            if self.plastic[j] && x > st.xi_max {
                let l = self.line(st, line);
                st.xi_max = x;
                st.p_max = l.stiffness * (x - l.xi_f0);
                st.xi_set = st.xi_max - st.p_max / self.recovery_stiffness(st);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ep() -> Characteristic {
        // Elastic 1000 N/m to 0.1 m (100 N), plastic 200 N/m beyond; recovery 2000 N/m.
        let mut s = ForceDeflectionSpec::elastic_plastic(0.1, 100.0, 0.6, 200.0, 0.0);
        s.recovery_stiffness = 2000.0;
        Characteristic::new(&s)
    }

    #[test]
    fn loading_unloading_reloading() {
        let c = ep();
        let mut st = CharacteristicState::default();
        assert!((c.spring_force(&st, 0.05) - 50.0).abs() < 1e-12);
        // Load to 0.3 m on the plastic line: 100 + 200·0.2 = 140 N.
        let line = c.line_containing(&st, 0.3);
        assert_eq!(line, Line::Loading(1));
        c.commit(&mut st, line, 0.3);
        assert!((st.p_max - 140.0).abs() < 1e-9);
        // Permanent set: 0.3 − 140/2000 = 0.23 m.
        assert!((st.xi_set - 0.23).abs() < 1e-12);
        // Unloading follows the recovery line.
        assert_eq!(c.line_containing(&st, 0.25), Line::Recovery);
        assert!((c.spring_force(&st, 0.25) - 40.0).abs() < 1e-9);
        // Below the set: tension with the first stiffness.
        assert!((c.spring_force(&st, 0.20) + 30.0).abs() < 1e-9);
        // Reloading past the previous maximum resumes the loading curve.
        assert_eq!(c.line_containing(&st, 0.35), Line::Loading(1));
        assert!((c.spring_force(&st, 0.35) - 150.0).abs() < 1e-9);
        // Neighbours.
        assert_eq!(c.line_below(&st, Line::Loading(1)), Some(Line::Recovery));
        assert_eq!(c.line_above(&st, Line::Recovery), Some(Line::Loading(1)));
    }

    #[test]
    fn damped_line_is_eq_21() {
        let c = ep();
        let st = CharacteristicState::default();
        let mut s = ForceDeflectionSpec::elastic(1000.0, 50.0);
        s.compression = Compression::Inward;
        let d = Characteristic::new(&s);
        let l = d.line(&st, Line::Loading(0));
        // x = (x_f0 + C_t k x_b)/(1 + C_t k) + k/(1 + C_t k) F with k = 1/1000, C_t = 50/0.01.
        let (off, flex) = d.damped(&l, 0.02, 0.01);
        let (k, ct) = (1e-3, 5000.0);
        assert!((off - ct * k * 0.02 / (1.0 + ct * k)).abs() < 1e-15);
        assert!((flex - k / (1.0 + ct * k)).abs() < 1e-15);
        let _ = c;
    }
}
