//! `overturn drive`: a driving test on a plane.

use overturn_model::{Tractor, TractorKind};
use overturn_report::drive::{self as report, DriveDoc};
use overturn_rigid3d::drive::{self, KMH};
use overturn_rigid3d::{ContactPreset, DriveCommand, DriveOptions, DriveResult};
use serde::Deserialize;

use crate::tilt::ContactChoice;
use crate::{heading_needs_slope, AnalysisError};
use crate::{option_key, same, OptionKey};

/// Named driving tests (`--test`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DriveTest {
    /// Minimum turning radius (tracks counter-rotating at 0.04 km/h, or full lock at 2 km/h).
    MinTurningRadius,
}

fn km_h(v: f64) -> f64 {
    v / KMH
}

/// The test's domain keys (`overturn_rigid3d::DriveOptions`) and the options that set them.
pub const OPTION_KEYS: &[OptionKey] = &[
    // The pairs first: a constraint naming `drive.left_track/right_track` is
    // renamed whole, before `drive.left_track` alone.
    option_key("drive.left_track/right_track", "left_track_kmh, right_track_kmh", same),
    option_key("drive.speed/steer", "speed_kmh, steer_deg", same),
    option_key("drive.slope", "slope_deg", f64::to_degrees),
    option_key("drive.heading", "heading_deg", f64::to_degrees),
    option_key("drive.steer", "steer_deg", f64::to_degrees),
    option_key("drive.speed", "speed_kmh", km_h),
    option_key("drive.left_track", "left_track_kmh", km_h),
    option_key("drive.right_track", "right_track_kmh", km_h),
    option_key("drive.duration_s", "duration_s", same),
    option_key("drive.ramp_s", "ramp_s", same),
    option_key("drive.fit_after_s", "fit_after_s", same),
    option_key("drive.step_s", "step_s", same),
    option_key("track_points_per_row", "track_points", same),
];

/// Options of `overturn drive`, with the flags' names, units and defaults.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Options {
    /// `--test`: a named test instead of explicit speeds.
    pub test: Option<DriveTest>,
    /// `--left-track` speed, km/h.
    pub left_track_kmh: Option<f64>,
    /// `--right-track` speed, km/h.
    pub right_track_kmh: Option<f64>,
    /// `--speed` of the driven rear wheels, km/h.
    pub speed_kmh: Option<f64>,
    /// `--steer` angle of the inner front wheel, degrees, + = left.
    pub steer_deg: Option<f64>,
    /// `--full-lock` to the left.
    pub full_lock: bool,
    /// `--duration` after the ramp, s.
    pub duration_s: f64,
    /// `--ramp` time, s.
    pub ramp_s: f64,
    /// `--fit-after`, s after the start of driving.
    pub fit_after_s: Option<f64>,
    /// `--slope` of the ground plane, degrees.
    pub slope_deg: f64,
    /// `--heading` on the slope, degrees.
    pub heading_deg: f64,
    /// `--contact`: `file`, `no-sideslip` or `realistic`.
    pub contact: ContactChoice,
    /// `--friction` of the ground.
    pub friction: Option<f64>,
    /// `--track-points` per track row.
    pub track_points: Option<usize>,
    /// `--step`, s.
    pub step_s: Option<f64>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            test: None,
            left_track_kmh: None,
            right_track_kmh: None,
            speed_kmh: None,
            steer_deg: None,
            full_lock: false,
            duration_s: 20.0,
            ramp_s: 1.0,
            fit_after_s: None,
            slope_deg: 0.0,
            heading_deg: 0.0,
            contact: ContactChoice::File,
            friction: None,
            track_points: None,
            step_s: None,
        }
    }
}

impl Options {
    /// Checks that need no tractor.
    pub fn check(&self) -> Result<(), AnalysisError> {
        heading_needs_slope(self.slope_deg, self.heading_deg)?;
        let tracks = self.left_track_kmh.is_some() || self.right_track_kmh.is_some();
        let wheels = self.speed_kmh.is_some() || self.steer_deg.is_some() || self.full_lock;
        let bad = |key: &str, constraint: &str| Err(AnalysisError::option(key, "(given)", constraint));
        if self.test.is_some() && (tracks || wheels) {
            return bad(
                "test",
                "sets the speeds itself: leave out left_track_kmh, right_track_kmh, speed_kmh, steer_deg and full_lock",
            );
        }
        if tracks && wheels {
            return bad(
                "left_track_kmh, right_track_kmh",
                "give track speeds or a wheel speed and steer, not both",
            );
        }
        if tracks && (self.left_track_kmh.is_none() || self.right_track_kmh.is_none()) {
            return bad("left_track_kmh, right_track_kmh", "give both track speeds (km/h)");
        }
        let missing = |key: &str, constraint: &str| Err(AnalysisError::option(key, "(none)", constraint));
        if wheels && self.speed_kmh.is_none() {
            return missing("speed_kmh", "give a wheel speed (km/h) with steer_deg or full_lock");
        }
        if self.full_lock && self.steer_deg.is_some() {
            return bad("steer_deg", "give steer_deg or full_lock, not both");
        }
        if self.test.is_none() && !tracks && !wheels {
            return missing("test", "nothing to drive: give test = \"min-turning-radius\", or left_track_kmh and right_track_kmh, or speed_kmh with steer_deg or full_lock");
        }
        Ok(())
    }

    fn command(&self, t: &Tractor) -> DriveCommand {
        match (self.test, self.left_track_kmh, self.right_track_kmh, self.speed_kmh) {
            (Some(DriveTest::MinTurningRadius), ..) => match t.kind() {
                TractorKind::Tracked => DriveCommand::min_turning_radius_tracked(),
                TractorKind::Wheeled => DriveCommand::full_lock_wheeled(t),
            },
            (None, Some(l), Some(r), _) => DriveCommand::Tracks {
                left_m_s: l * KMH,
                right_m_s: r * KMH,
            },
            (_, _, _, v) => {
                let steer = if self.full_lock {
                    t.wheels().map(|w| w.max_steer).unwrap_or(0.0)
                } else {
                    self.steer_deg.unwrap_or(0.0).to_radians()
                };
                DriveCommand::Wheels {
                    speed_m_s: v.unwrap_or(0.0) * KMH,
                    steer_rad: steer,
                }
            }
        }
    }
}

/// The test and its document.
#[derive(Debug, Clone)]
pub struct Run {
    /// The test's result (for the path and plots).
    pub result: DriveResult,
    /// The document.
    pub doc: DriveDoc,
}

impl Run {
    /// The JSON document.
    pub fn to_value(&self) -> serde_json::Value {
        crate::document_value(report::SCHEMA, &self.doc)
    }
}

/// Run `overturn drive`; `with_path` puts the sampled path into the document
/// (the command does so when it writes files).
pub fn run(t: &Tractor, o: &Options, with_path: bool) -> Result<Run, AnalysisError> {
    o.check()?;
    let mut contacts = o.contact.model(ContactPreset::Realistic);
    if let Some(mu) = o.friction {
        contacts = contacts.with_friction(mu);
    }
    if let Some(n) = o.track_points {
        contacts = contacts.with_track_points_per_row(n);
    }
    let mut options = DriveOptions::new(o.command(t));
    options.duration_s = o.duration_s;
    options.ramp_s = o.ramp_s;
    options.fit_after_s = o.fit_after_s;
    options.slope = o.slope_deg.to_radians();
    options.heading = o.heading_deg.to_radians();
    options.step_s = o.step_s;
    let result = drive::driving_test(t, &contacts, &options)?;
    let doc = report::document(t, &result, with_path);
    Ok(Run { result, doc })
}
