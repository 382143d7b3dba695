//! # overturn-dynamics
//!
//! Time integration with events: the 3D multibody tilt-table and driving
//! tests (`rigid3d`), planar handling (`planar`) and the roll-plane overturn
//! and impact model (`rollplane`). Each model is a function of a validated
//! [`overturn_model::Tractor`] and a scenario, returning a result value.

pub mod planar;
mod refine;
pub mod rigid3d;
pub mod rollplane;
