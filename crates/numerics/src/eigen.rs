//! The largest eigenvalue of a symmetric 3×3 matrix in closed form, for step
//! bounds that need the stiffest mode of a small damping matrix once a step:
//! an iterative decomposition costs several times as much at this size.

/// The largest eigenvalue of the symmetric matrix `a` (its upper triangle is
/// read), by the trigonometric solution of the characteristic cubic (O. K.
/// Smith, "Eigenvalues of a symmetric 3 × 3 matrix", Communications of the
/// ACM 4(4), 168, 1961). Accurate to about 1e-12 of the largest magnitude
/// of `a` (the cancellation near a double root), far more than a step bound
/// needs; never below the largest diagonal entry.
pub fn largest_symmetric_eigenvalue3(a: &[[f64; 3]; 3]) -> f64 {
    let off = a[0][1] * a[0][1] + a[0][2] * a[0][2] + a[1][2] * a[1][2];
    let diag_max = a[0][0].max(a[1][1]).max(a[2][2]);
    if off == 0.0 {
        return diag_max;
    }
    let q = (a[0][0] + a[1][1] + a[2][2]) / 3.0;
    let (d0, d1, d2) = (a[0][0] - q, a[1][1] - q, a[2][2] - q);
    let p = ((d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * off) / 6.0).sqrt();
    // det((a − q I)/p) / 2, the cosine of three times the angle of the roots.
    let det = d0 * (d1 * d2 - a[1][2] * a[1][2]) - a[0][1] * (a[0][1] * d2 - a[1][2] * a[0][2])
        + a[0][2] * (a[0][1] * a[1][2] - d1 * a[0][2]);
    let r = (det / (2.0 * p * p * p)).clamp(-1.0, 1.0);
    let top = q + 2.0 * p * (r.acos() / 3.0).cos();
    // Never below the largest diagonal entry (Rayleigh quotient of a unit vector).
    top.max(diag_max)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Matrix3;

    /// Against nalgebra's iterative symmetric eigen-decomposition on random
    /// symmetric matrices (PSD ones, as damping matrices are, and
    /// indefinite ones), near-degenerate ones and diagonal ones. Tolerance
    /// 1e-12 of the largest magnitude: the closed form's cancellation in
    /// `det` and `acos` near r = ±1 costs a few thousand units in the last
    /// place at worst; a step bound needs far less.
    #[test]
    fn the_closed_form_is_the_decomposition() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        let mut worst = 0.0f64;
        for case in 0..20_000 {
            let mut m = [[0.0; 3]; 3];
            for i in 0..3 {
                for j in i..3 {
                    m[i][j] = next() * 10f64.powi(case % 7 - 3);
                    m[j][i] = m[i][j];
                }
            }
            if case % 3 == 0 {
                // A damping matrix: a sum of three rank-one terms.
                let mut d = [[0.0; 3]; 3];
                for _ in 0..3 {
                    let (k, g) = (next().abs() * 500.0, [next(), next(), next()]);
                    for i in 0..3 {
                        for j in 0..3 {
                            d[i][j] += k * g[i] * g[j];
                        }
                    }
                }
                m = d;
            }
            if case % 5 == 0 {
                // Nearly a double root.
                m[1][1] = m[0][0] * (1.0 + 1e-9 * next());
                m[0][1] = 1e-9 * m[0][0];
                m[1][0] = m[0][1];
            }
            let exact = Matrix3::from_fn(|i, j| m[i][j]).symmetric_eigenvalues().max();
            let scale = m.iter().flatten().fold(0.0f64, |s, x| s.max(x.abs()));
            let err = (largest_symmetric_eigenvalue3(&m) - exact).abs() / scale;
            worst = worst.max(err);
            assert!(
                err <= 1e-12,
                "case {case}: {m:?}: {} against {exact}",
                largest_symmetric_eigenvalue3(&m)
            );
        }
        assert!(worst > 0.0, "the comparison compared nothing");
        let diag = [[3.0, 0.0, 0.0], [0.0, 7.0, 0.0], [0.0, 0.0, -1.0]];
        assert_eq!(largest_symmetric_eigenvalue3(&diag), 7.0);
    }
}
