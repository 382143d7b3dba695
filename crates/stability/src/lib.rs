//! # overturn-stability
//!
//! Every stability figure that needs no time integration (docs/methods.md §2–7): the
//! centre of gravity from weighings, static lateral stability by the classical
//! closed forms and by a general quasi-static rigid-body method for any
//! heading, lateral overturn in a steady turn (also on a slope), backward
//! rollover and front-axle unloading, and scale models.
//!
//! ```
//! use overturn_model::{Side, Tractor};
//! use overturn_stability::general::{self, GeneralOptions};
//! let t = Tractor::from_toml_str(overturn_testkit::RIGID_BOX, "box.toml").unwrap();
//! let r = general::lateral(&t, Side::Right, &GeneralOptions::default()).unwrap();
//! // atan((1.6/2)/0.8) = 45°
//! assert!((r.overturn.unwrap().to_degrees() - 45.0).abs() < 1e-9);
//! ```

pub mod backward;
pub mod ballast;
pub mod classical;
pub mod cog;
pub mod general;
mod linalg;
pub mod scale;
pub mod statics;
pub mod tip_over;
pub mod turn;

use overturn_model::ModelError;

/// Check a gravity option (domain key `general.gravity`): inside
/// [`overturn_model::plausible::GRAVITY`], m/s².
pub fn check_gravity(g: f64) -> Result<(), StabilityError> {
    let range = overturn_model::plausible::GRAVITY;
    if range.contains(g) {
        Ok(())
    } else {
        Err(StabilityError::option("general.gravity", g, range.constraint()))
    }
}

/// Error of a stability analysis: invalid input, missing data, or a numerical failure.
#[derive(Debug, Clone, thiserror::Error)]
pub enum StabilityError {
    /// The input file is invalid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The analysis needs a key the tractor file does not give.
    #[error("`{key}` is missing: it is needed for {needed_for}")]
    MissingData {
        /// The missing key.
        key: String,
        /// What needs it.
        needed_for: String,
    },
    /// An option has an impossible value.
    #[error("`{option}` = {value}: {constraint}")]
    InvalidOption {
        /// The option's domain key (`static.heading_step`), its value and
        /// the constraint in the option's unit (SI, rad).
        option: String,
        /// Its value.
        value: String,
        /// The constraint.
        constraint: String,
    },
    /// The numerics failed (with the numbers that show why).
    #[error("numerical failure: {0}")]
    Numerical(String),
}

impl StabilityError {
    /// An invalid option: its domain key, value and constraint.
    pub fn option(key: &str, value: impl std::fmt::Display, constraint: impl Into<String>) -> Self {
        StabilityError::InvalidOption {
            option: key.into(),
            value: value.to_string(),
            constraint: constraint.into(),
        }
    }
}
