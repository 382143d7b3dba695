//! Small dense solves used on the hot path (3×3 and 4×4), without allocation.

use overturn_numerics::{solve_with_determinant, Pivoting, RowFactor};

/// Solve `a x = b` for a 4×4 system by Gaussian elimination with partial
/// pivoting. Returns the solution and the determinant (0 solution when singular).
pub fn solve4(a: [[f64; 4]; 4], b: [f64; 4]) -> ([f64; 4], f64) {
    solve_with_determinant(&a, &b, Pivoting::Partial { min_pivot: 0.0 }, RowFactor::Quotient).unwrap_or(([0.0; 4], 0.0))
}

/// [`solve4`] for systems whose first three rows are fixed and whose last
/// row is zero in its first two columns (the phase-0 statics of a pivoting
/// axle: rows 1–3 the contact layout, row 4 the moment about the pivot, on the
/// front contacts only): the elimination of the first two columns, which
/// does not involve the last row, is done once. Each solve then performs the
/// remaining operations of [`solve4`]'s elimination in the same order, so
/// that its results are [`solve4`]'s bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solve4FixedTop {
    /// The three fixed rows after the exchanges and eliminations of columns 0 and 1.
    upper: [[f64; 4]; 3],
    /// The row chosen as pivot of columns 0 and 1.
    piv: [usize; 2],
    /// Elimination factors of column 0 (rows 1, 2) and column 1 (row 2).
    f0: [f64; 2],
    f1: f64,
    /// Row exchanges so far are odd.
    odd: bool,
    /// A zero or non-finite pivot in column 0 or 1: every system is singular.
    singular: bool,
}

impl Solve4FixedTop {
    /// Prepare for the fixed rows `top`.
    pub fn new(top: [[f64; 4]; 3]) -> Solve4FixedTop {
        let mut m = [top[0], top[1], top[2], [0.0; 4]];
        let mut piv = [0; 2];
        let mut f0 = [0.0; 2];
        let mut f1 = 0.0;
        let mut odd = false;
        let mut singular = false;
        for col in 0..2 {
            let mut p = col;
            let mut best = m[col][col].abs();
            for r in col + 1..4 {
                if m[r][col].abs() > best {
                    best = m[r][col].abs();
                    p = r;
                }
            }
            if !(best.is_finite() && best > 0.0) {
                singular = true;
                break;
            }
            if p != col {
                m.swap(col, p);
                odd = !odd;
            }
            piv[col] = p;
            for r in col + 1..3 {
                let f = m[r][col] / m[col][col];
                if col == 0 {
                    f0[r - 1] = f;
                } else {
                    f1 = f;
                }
                if f != 0.0 {
                    for c in col + 1..4 {
                        m[r][c] -= f * m[col][c];
                    }
                }
            }
        }
        Solve4FixedTop {
            upper: [m[0], m[1], m[2]],
            piv,
            f0,
            f1,
            odd,
            singular,
        }
    }

    /// [`solve4`] of the fixed rows and the last row `[0, 0, a2, a3]`, right-hand side `b`.
    pub fn solve(&self, a2: f64, a3: f64, b: [f64; 4]) -> ([f64; 4], f64) {
        if self.singular {
            return ([0.0; 4], 0.0);
        }
        let [u0, u1, u2] = self.upper;
        let mut m = [u0, u1, u2, [0.0, 0.0, a2, a3]];
        let mut x = b;
        let mut odd = self.odd;
        // Column 0: the last row's factor is zero, so it is skipped.
        x.swap(0, self.piv[0]);
        for r in 1..3 {
            let f = self.f0[r - 1];
            if f != 0.0 {
                x[r] -= f * x[0];
            }
        }
        // Column 1, likewise.
        x.swap(1, self.piv[1]);
        if self.f1 != 0.0 {
            x[2] -= self.f1 * x[1];
        }
        // Column 2: the pivot between the fixed row and the last.
        let (mut p, mut best) = (2, m[2][2].abs());
        if m[3][2].abs() > best {
            best = m[3][2].abs();
            p = 3;
        }
        if !(best.is_finite() && best > 0.0) {
            return ([0.0; 4], 0.0);
        }
        if p != 2 {
            m.swap(2, 3);
            x.swap(2, 3);
            odd = !odd;
        }
        let f = m[3][2] / m[2][2];
        if f != 0.0 {
            m[3][3] -= f * m[2][3];
            x[3] -= f * x[2];
        }
        // Column 3.
        let best = m[3][3].abs();
        if !(best.is_finite() && best > 0.0) {
            return ([0.0; 4], 0.0);
        }
        for i in (0..4).rev() {
            let mut s = x[i];
            for j in i + 1..4 {
                s -= m[i][j] * x[j];
            }
            x[i] = s / m[i][i];
        }
        if !x.iter().all(|v| v.is_finite()) {
            return ([0.0; 4], 0.0);
        }
        let mut det = if odd { -1.0 } else { 1.0 };
        for (i, row) in m.iter().enumerate() {
            det *= row[i];
        }
        (x, det)
    }
}

/// Solve a symmetric 3×3 system by Cramer's rule; `None` when (nearly) singular
/// relative to the matrix scale.
pub fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> Option<[f64; 3]> {
    let det = det3(&a);
    let scale = a.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max).powi(3);
    if det.abs() <= 1e-14 * scale || !det.is_finite() {
        return None;
    }
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut m = a;
        for r in 0..3 {
            m[r][k] = b[r];
        }
        *xk = det3(&m) / det;
    }
    Some(x)
}

fn det3(m: &[[f64; 3]; 3]) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// Real roots of `c0 + c1 s + c2 s²` (numerically stable form).
pub fn quadratic_roots(c0: f64, c1: f64, c2: f64) -> [Option<f64>; 2] {
    let scale = c0.abs().max(c1.abs()).max(c2.abs());
    if scale == 0.0 {
        return [None, None];
    }
    if c2.abs() <= 1e-13 * scale {
        if c1.abs() <= 1e-13 * scale {
            return [None, None];
        }
        return [Some(-c0 / c1), None];
    }
    let disc = c1 * c1 - 4.0 * c2 * c0;
    if disc < 0.0 {
        return [None, None];
    }
    let q = -0.5 * (c1 + c1.signum() * disc.sqrt());
    if q == 0.0 {
        return [Some(0.0), None];
    }
    [Some(q / c2), Some(c0 / q)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solve4_matches_known_solution() {
        let a = [
            [2.0, 1.0, 0.0, 0.0],
            [1.0, 3.0, 1.0, 0.0],
            [0.0, 1.0, 4.0, 1.0],
            [0.0, 0.0, 1.0, 5.0],
        ];
        let x = [1.0, -2.0, 3.0, 0.5];
        let mut b = [0.0; 4];
        for r in 0..4 {
            b[r] = (0..4).map(|c| a[r][c] * x[c]).sum();
        }
        let (y, det) = solve4(a, b);
        for k in 0..4 {
            assert!((y[k] - x[k]).abs() < 1e-12);
        }
        assert!(det.abs() > 1.0);
    }

    /// SplitMix64: a reproducible stream of uniform numbers in [-1, 1).
    fn uniform(state: &mut u64) -> f64 {
        *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = *state;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    #[test]
    fn solve4_fixed_top_is_solve4_bit_for_bit() {
        // Exact: the same operations in the same order; the layouts of a
        // pivoting-axle tractor (ones, x, y of four contacts), random ones,
        // and ones that exchange rows in every column or are singular.
        let mut st = 7u64;
        for case in 0..20_000 {
            let mut top = [[1.0; 4], [0.0; 4], [0.0; 4]];
            for c in 0..4 {
                top[1][c] = 2.0 * uniform(&mut st);
                top[2][c] = uniform(&mut st);
            }
            if case % 3 == 1 {
                top[0] = [0.0; 4].map(|_: f64| 3.0 * uniform(&mut st));
            }
            if case % 7 == 2 {
                top[1] = top[0]; // singular in column 1
            }
            let solver = Solve4FixedTop::new(top);
            let (a2, a3) = (3.0 * uniform(&mut st), 3.0 * uniform(&mut st));
            let (a2, a3) = if case % 11 == 3 { (0.0, 0.0) } else { (a2, a3) };
            let b = [0.0; 4].map(|_: f64| 1e3 * uniform(&mut st));
            let a = [top[0], top[1], top[2], [0.0, 0.0, a2, a3]];
            let (x, det) = solve4(a, b);
            let (y, dety) = solver.solve(a2, a3, b);
            assert_eq!(x.map(f64::to_bits), y.map(f64::to_bits), "case {case}");
            assert_eq!(det.to_bits(), dety.to_bits(), "case {case}");
        }
    }

    #[test]
    fn quadratic_roots_are_roots() {
        let r = quadratic_roots(6.0, -5.0, 1.0);
        let mut v: Vec<f64> = r.iter().flatten().copied().collect();
        v.sort_by(f64::total_cmp);
        assert!((v[0] - 2.0).abs() < 1e-12 && (v[1] - 3.0).abs() < 1e-12);
    }
}
