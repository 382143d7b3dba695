//! # overturn-model
//!
//! The tractor description of `overturn`: the `overturn.tractor.v1` and
//! `overturn.weighing.v1` file formats, their validation (every problem names
//! the key, the value and the constraint), mass properties from parts with a
//! solved ballast, and the contact geometry and support polygons that every
//! analysis builds on.
//!
//! This crate knows no solver and opens no file: callers pass the text in.
//! Inside, everything is SI (m, kg, s, N) and radians; files use units in the
//! key names and degrees, and are converted once, here.
//!
//! Vehicle axes follow ISO 8855: x forward, y left, z up. A wheeled tractor's
//! origin is on the ground midway between the rear-wheel contacts; a tracked
//! tractor's is midway between the tracks at the rear end of their ground
//! contact.

mod analysis;
pub mod configuration;
pub mod error;
pub mod exact;
pub mod file;
pub mod file_edit;
mod froude;
pub mod geometry;
mod layout;
pub mod mass;
pub mod plausible;
pub mod rollplane;
mod tip_over;
pub mod tractor;
mod validate;
pub mod weighing;

pub use analysis::Analysis;
pub use configuration::{AppliedLoad, Configuration, Load, Positions};
pub use error::{ModelError, Problem};
pub use file::{Carrier, ConfigurationFile, LoadKind, Side, TractorFile, TractorKind};
pub use froude::Froude;
pub use geometry::{Body, ContactGroup, End, GroundContact, SupportPolygon, STANDARD_GRAVITY};
pub use layout::{track_label, Corner, TrackEdge, TrackRow};
pub use mass::MassProperties;
pub use tip_over::{OverturnLimit, TiltVector, TipOverCriterion};
pub use tractor::{InertiaSource, Limits, PivotingAxle, RunningGear, Tracks, Tractor, Tyre, TyreCapacity, Wheels};
pub use validate::MasslessTables;
pub use weighing::WeighingRecord;
