//! The step's fixed-size linear algebra: generalised vectors and 7×7
//! matrices as plain arrays, and the two solves of the step.

use nalgebra::Vector3;
use overturn_numerics::{solve, Pivoting, RowFactor};

#[cfg(doc)]
use crate::model::direction_jacobian;
use crate::model::Mat7;

/// A generalised vector as a plain array (the step's inner loops work on
/// these: fixed-size loops the compiler unrolls, without bounds checks).
pub(super) type V7 = [f64; 7];
/// A 7×7 matrix as rows.
pub(super) type M7 = [[f64; 7]; 7];

#[inline(always)]
pub(super) fn dot7(a: &V7, b: &V7) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3] + a[4] * b[4] + a[5] * b[5] + a[6] * b[6]
}

#[inline(always)]
pub(super) fn axpy7(y: &mut V7, a: f64, x: &V7) {
    for i in 0..7 {
        y[i] += a * x[i];
    }
}

/// `m += a₁·x₁·y₁ᵀ + … + a_T·x_T·y_Tᵀ` on the leading `N × N` block (`N`
/// = 6 for vectors whose last entry is zero), the terms added to each entry
/// in order: the same sums as `T` rank-one updates one after the other, in
/// one pass over `m` (a contact's two or three dampers).
#[inline(always)]
pub(super) fn ger_terms<const N: usize, const T: usize>(m: &mut M7, a: [f64; T], x: [&V7; T], y: [&V7; T]) {
    let mut ax = [[0.0; N]; T];
    for t in 0..T {
        for i in 0..N {
            ax[t][i] = a[t] * x[t][i];
        }
    }
    for i in 0..N {
        for j in 0..N {
            let mut v = m[i][j];
            for t in 0..T {
                v += ax[t][i] * y[t][j];
            }
            m[i][j] = v;
        }
    }
}

/// The generalised vector of the world direction `a` (`ab` in vehicle axes)
/// at a point with lever arms `rho`, `sigma` (see [`direction_jacobian`]).
#[inline(always)]
pub(super) fn generalised_axis(
    a: &Vector3<f64>,
    ab: &Vector3<f64>,
    rho: &Vector3<f64>,
    sigma: Option<&Vector3<f64>>,
) -> V7 {
    let m = rho.cross(ab);
    let s6 = match sigma {
        Some(s) => s.y * ab.z - s.z * ab.y,
        None => 0.0,
    };
    [a.x, a.y, a.z, m.x, m.y, m.z, s6]
}

/// Solve `a·x = b` by Gaussian elimination without pivoting, for the step's
/// `M + h/2·C`: the mass matrix plus a positive semi-definite damping matrix
/// (up to the small asymmetry of the tyre patch lever), for which
/// elimination in order is stable. `None` if a pivot is not positive.
#[inline]
pub(super) fn solve_definite<const N: usize>(a: &[[f64; N]; N], b: &[f64; N]) -> Option<[f64; N]> {
    solve(a, b, Pivoting::InOrder, RowFactor::Reciprocal)
}

/// Solve the 7×7 system `a·x = b` with partial pivoting (`None` if singular).
pub(super) fn solve7(a: &M7, b: &V7) -> Option<V7> {
    solve(a, b, Pivoting::Partial { min_pivot: 1e-14 }, RowFactor::Reciprocal)
}

/// Rows of a nalgebra 7×7 matrix.
#[inline]
pub(super) fn rows7(m: &Mat7) -> M7 {
    let mut r = [[0.0; 7]; 7];
    for (j, col) in m.data.0.iter().enumerate() {
        for i in 0..7 {
            r[i][j] = col[i];
        }
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fixed_size_solvers_solve() {
        let mut a = [[0.0; 7]; 7];
        for i in 0..7 {
            for j in 0..7 {
                a[i][j] = if i == j {
                    10.0 + i as f64
                } else {
                    1.0 / (1.0 + (i + 2 * j) as f64)
                };
            }
        }
        let x = [1.0, -2.0, 3.0, -4.0, 5.0, -6.0, 7.0];
        let mut b = [0.0; 7];
        for i in 0..7 {
            b[i] = dot7(&a[i], &x);
        }
        for sol in [solve7(&a, &b).unwrap(), solve_definite(&a, &b).unwrap()] {
            for i in 0..7 {
                // 1e-12: round-off of a well-conditioned 7×7 system.
                assert!((sol[i] - x[i]).abs() < 1e-12, "{sol:?}");
            }
        }
        // A zero pivot: partial pivoting copes, elimination in order refuses.
        let mut p = a;
        p[0][0] = 0.0;
        assert!(solve7(&p, &b).is_some());
        assert!(solve_definite(&p, &b).is_none());
    }
}
