//! 3D rigid multibody model: the tilt-table test and the driving (turning)
//! test, wheeled and tracked (docs/methods.md §8).
//!
//! The rear body (chassis) has six degrees of freedom; a pivoting front axle
//! is a revolute joint about the chassis x axis with torsional stops at its
//! oscillation limit. Wheels touch the ground at the lowest point of a thin
//! disk in their centre plane; tracks touch it at two rows of points (the
//! inner and outer shoe edges) along each ground run, through which the
//! belt moves. Every contact has a normal spring–damper that never pulls and
//! an anchored tangential spring capped by Coulomb friction
//! ([`contact`]). The ground is any [`terrain::Terrain`]: a fixed plane at
//! any slope or the tilt table. Time integration is the project's own
//! fixed-step leapfrog ([`sim`]) with events and an energy audit
//! ([`audit`]).
//!
//! ```
//! use overturn_rigid3d::{tilt, ContactModel, TiltOptions};
//! let text = include_str!("../../../examples/rigid_box.toml");
//! let tractor = overturn_model::Tractor::from_toml_str(text, "rigid_box.toml").unwrap();
//! // A coarse 1° increment keeps the doctest quick; the default is 0.01°.
//! let opts = TiltOptions { increment: 1f64.to_radians(), ..TiltOptions::default() };
//! let r = tilt::tilt_table_test(&tractor, &ContactModel::no_sideslip(), &opts).unwrap();
//! let right = &r.sides[0];
//! // The rigid symmetric box tips at atan(0.8/0.8) = 45°.
//! assert!((right.overturn.unwrap().to_degrees() - 45.0).abs() <= 1.0);
//! ```

pub mod audit;
pub mod contact;
pub mod drive;
pub mod model;
pub mod sim;
pub mod terrain;
pub mod tilt;

pub use audit::EnergyAudit;
pub use contact::{ContactModel, ContactPreset, PointProperties, ResolvedContacts, Sourced, ValueSource};
pub use drive::{DriveCommand, DriveOptions, DriveResult, DrivingTest};
pub use model::{ContactPoint, Model, WheelDrive};
pub use sim::{ContactEvent, DefaultStep, Inputs, Pose, Simulation};
pub use terrain::{FixedPlane, SurfacePoint, Terrain, TiltTable};
pub use tilt::{TiltMode, TiltOptions, TiltResult, TiltTableTest};

/// Error of the 3D simulation: invalid options or a numerical failure.
/// (An overturn or a lift-off is a result, never an error.)
#[derive(Debug, Clone, thiserror::Error)]
pub enum Rigid3dError {
    /// An option breaks a constraint.
    #[error("{0}")]
    Invalid(overturn_model::Problem),
    /// The integration failed (non-finite state, singular mass matrix).
    #[error("numerical failure: {0}")]
    Numerical(String),
}

impl Rigid3dError {
    /// An invalid option, naming the key, the value and the constraint.
    pub fn invalid(key: &str, value: impl std::fmt::Display, constraint: impl Into<String>) -> Self {
        Rigid3dError::Invalid(overturn_model::Problem::new(key, value, constraint))
    }
}
