//! # overturn-numerics
//!
//! Small numerical routines that the overturn models share and that know
//! nothing of tractors: the fixed-size linear solve and step refinement of a
//! simulation against its energy balance, and the largest eigenvalue of a
//! symmetric 3×3 matrix.

mod eigen;
mod linear;
mod refine;

pub use eigen::largest_symmetric_eigenvalue3;
pub use linear::{solve, solve_with_determinant, Pivoting, RowFactor};
pub use refine::halve_until_balanced;
