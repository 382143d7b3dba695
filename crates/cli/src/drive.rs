//! `overturn drive TRACTOR`.

use std::path::PathBuf;

use anyhow::bail;
use overturn_analysis::drive;

use crate::output::{emit_document, OutputArgs};
use crate::tilt::ContactChoice;

/// Named driving tests.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DriveTest {
    /// Minimum turning radius: a tracked tractor counter-rotates its tracks
    /// (left backward, right forward) at 0.04 km/h (Yang et al. 2024); a wheeled one
    /// turns left at full steering lock at 2 km/h.
    MinTurningRadius,
}

/// A driving test on a plane: prescribed track speeds (skid steering) or a
/// rear-wheel speed with a steer angle, for a duration. Outputs the path of
/// the CoG and of every track or wheel centre, the turning radius of the
/// outer track's (outer front wheel's) centre fitted by least squares after
/// the start-up transient, the contact forces and the energy balance.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Tractor file (`overturn.tractor.v1`) or configuration file (`overturn.configuration.v1`).
    pub tractor: PathBuf,
    #[command(flatten)]
    pub positions: crate::input::PositionArgs,
    /// A named test instead of explicit speeds.
    #[arg(long, value_enum)]
    pub test: Option<DriveTest>,
    /// Left track speed, km/h (positive forward; tracked tractors).
    #[arg(long, value_name = "KMH", allow_hyphen_values = true)]
    pub left_track: Option<f64>,
    /// Right track speed, km/h (positive forward; tracked tractors).
    #[arg(long, value_name = "KMH", allow_hyphen_values = true)]
    pub right_track: Option<f64>,
    /// Mean rim speed of the driven rear wheels, km/h (wheeled tractors).
    #[arg(long, value_name = "KMH", allow_hyphen_values = true)]
    pub speed: Option<f64>,
    /// Steer angle of the inner front wheel, degrees, positive to the left (wheeled).
    #[arg(long, value_name = "DEG", allow_hyphen_values = true)]
    pub steer: Option<f64>,
    /// Steer to full lock to the left (wheels.max_steer_angle_deg).
    #[arg(long)]
    pub full_lock: bool,
    /// Driving time after the speed ramp, s.
    #[arg(long, default_value_t = 20.0, value_name = "S")]
    pub duration: f64,
    /// Time to ramp the speeds up from rest, s.
    #[arg(long, default_value_t = 1.0, value_name = "S")]
    pub ramp: f64,
    /// Start of the circle fit, s after the start of driving. Default: the ramp plus 20 % of the duration.
    #[arg(long, value_name = "S")]
    pub fit_after: Option<f64>,
    /// Slope of the ground plane, degrees.
    #[arg(long, default_value_t = 0.0, value_name = "DEG")]
    pub slope: f64,
    /// Heading on the slope, degrees (0: contour, ground falling to the right; 90: facing uphill).
    #[arg(long, default_value_t = 0.0, value_name = "DEG", allow_hyphen_values = true)]
    pub heading: f64,
    /// Contact values: `file` uses the tractor file's stiffness, damping and friction where given
    /// and the realistic preset for the rest.
    #[arg(long, value_enum, default_value_t = ContactChoice::File)]
    pub contact: ContactChoice,
    /// Friction coefficient of the ground, overriding file and preset.
    #[arg(long, value_name = "MU")]
    pub friction: Option<f64>,
    /// Contact points per track row. Default: the preset's.
    #[arg(long, value_name = "N")]
    pub track_points: Option<usize>,
    /// Time step, s. Default: from the stiffest contact mode, at most 2 ms.
    #[arg(long, value_name = "S")]
    pub step: Option<f64>,
    #[command(flatten)]
    pub output: OutputArgs,
}

/// The flags' combinations, checked with the flags' names (the library checks
/// the same on its options).
fn check(a: &Args) -> anyhow::Result<()> {
    let tracks = a.left_track.is_some() || a.right_track.is_some();
    let wheels = a.speed.is_some() || a.steer.is_some() || a.full_lock;
    if a.test.is_some() {
        if tracks || wheels {
            bail!("--test min-turning-radius sets the speeds itself: leave out --left-track, --right-track, --speed, --steer and --full-lock");
        }
        return Ok(());
    }
    if tracks && wheels {
        bail!("give track speeds (--left-track, --right-track) or a wheel speed and steer (--speed, --steer or --full-lock), not both");
    }
    if tracks {
        if a.left_track.is_none() || a.right_track.is_none() {
            bail!("give both --left-track and --right-track (km/h)");
        }
        return Ok(());
    }
    if wheels {
        if a.speed.is_none() {
            bail!("give --speed (km/h) with --steer or --full-lock");
        }
        if a.full_lock && a.steer.is_some() {
            bail!("give --steer or --full-lock, not both");
        }
        return Ok(());
    }
    bail!("nothing to drive: give --test min-turning-radius, or --left-track and --right-track (km/h), or --speed (km/h) with --steer (deg) or --full-lock")
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let t = crate::input::tractor(&a.tractor, &a.positions)?;
    crate::input::heading_needs_slope(a.slope, a.heading)?;
    check(a)?;
    let options = drive::Options {
        test: a
            .test
            .map(|DriveTest::MinTurningRadius| drive::DriveTest::MinTurningRadius),
        left_track_kmh: a.left_track,
        right_track_kmh: a.right_track,
        speed_kmh: a.speed,
        steer_deg: a.steer,
        full_lock: a.full_lock,
        duration_s: a.duration,
        ramp_s: a.ramp,
        fit_after_s: a.fit_after,
        slope_deg: a.slope,
        heading_deg: a.heading,
        contact: a.contact.choice(),
        friction: a.friction,
        track_points: a.track_points,
        step_s: a.step,
    };
    let with_path = a.output.out.is_some();
    let r = drive::run(&t, &options, with_path).map_err(|e| crate::flags::rename_analysis(e, crate::flags::DRIVE))?;
    emit_document(
        &r.doc,
        overturn_report::drive::SCHEMA,
        overturn_report::drive::text,
        || {
            if with_path {
                overturn_report::drive::artifacts(&t, &r.result)
            } else {
                Vec::new()
            }
        },
        &a.output,
    )
}
