//! `overturn tilt TRACTOR`.

use std::path::PathBuf;

use overturn_analysis::tilt;

use crate::output::{emit_document, OutputArgs};

/// Which contact values a test uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ContactChoice {
    /// The tractor file's values where it gives them, the test's preset for
    /// the rest (tilt: the file's stiffness only; see --contact).
    File,
    /// Very stiff, no sideslip (the rigid-body limit; Yang et al. 2024, table 5).
    NoSideslip,
    /// Realistic tyre and track values (Yang et al. 2024, table 6).
    Realistic,
}

impl ContactChoice {
    /// The library's choice.
    pub fn choice(self) -> tilt::ContactChoice {
        match self {
            ContactChoice::File => tilt::ContactChoice::File,
            ContactChoice::NoSideslip => tilt::ContactChoice::NoSideslip,
            ContactChoice::Realistic => tilt::ContactChoice::Realistic,
        }
    }
}

/// Which side(s) the table falls to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum SideChoice {
    /// Slope falling to the right, then to the left.
    Both,
    /// Slope falling to the right (−y).
    Right,
    /// Slope falling to the left (+y).
    Left,
}

/// The dynamic tilt-table test (static sidelong falling angle): the table
/// turns about a hinge line under the tractor by increments with settling
/// (Yang et al. 2024: 0.01°) or as a slow ramp. For each side: the angle at which
/// each upslope contact unloads, at which the pivoting axle reaches its
/// stop, and at which the tractor overturns; the normal force of every
/// contact against the table angle (CSV and SVG with --out) and a picture of
/// the tractor on the table at lift-off and at overturn.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Tractor file (`overturn.tractor.v1`) or configuration file (`overturn.configuration.v1`).
    pub tractor: PathBuf,
    #[command(flatten)]
    pub positions: crate::input::PositionArgs,
    /// Side the table falls to.
    #[arg(long, value_enum, default_value_t = SideChoice::Both)]
    pub side: SideChoice,
    /// Table increment, degrees (also the sampling interval of a ramp).
    #[arg(long, default_value_t = 0.01, value_name = "DEG", allow_negative_numbers = true)]
    pub increment: f64,
    /// Coarse increment, degrees, used while no contact changes state; an
    /// interval in which something happens is redone with --increment.
    /// From --increment to 10°. Default: none (every step at --increment).
    #[arg(long, value_name = "DEG", conflicts_with = "ramp", allow_negative_numbers = true)]
    pub coarse: Option<f64>,
    /// Turn the table as a slow ramp at this rate instead of by increments, degrees per second.
    #[arg(long, value_name = "DEG_PER_S", allow_negative_numbers = true)]
    pub ramp: Option<f64>,
    /// Stop at this table angle if the tractor still stands, degrees.
    #[arg(long, default_value_t = 75.0, value_name = "DEG", allow_negative_numbers = true)]
    pub max_angle: f64,
    /// Contact values: `file` uses the tractor file's stiffness where given and
    /// the no-sideslip preset for the rest; damping is always the preset's
    /// ratio (settled states do not depend on it) and the friction is the
    /// preset's test surface (no-sideslip 2.0, realistic 0.8), never the
    /// file's field value, unless --friction is given.
    #[arg(long, value_enum, default_value_t = ContactChoice::File)]
    pub contact: ContactChoice,
    /// Friction coefficient of the table surface.
    #[arg(long, value_name = "MU", allow_negative_numbers = true)]
    pub friction: Option<f64>,
    /// Contact points per track row (two rows per track at the shoe edges). Default: the preset's.
    #[arg(long, value_name = "N")]
    pub track_points: Option<usize>,
    /// Time step, s. Default: 0.5/ω_max of the stiffest contact mode (at most
    /// 4/γ_max of the fastest damper; the dampers act implicitly beyond 0.8/γ_max);
    /// refused above 1/ω_max.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub step: Option<f64>,
    /// Settling tolerance, fraction of g: every contact point's acceleration
    /// below tol·g and its speed below tol·g/ω_min (a force error of tol times
    /// the weight, about 180·tol degrees on a lift-off angle).
    #[arg(long, default_value_t = 2e-5, value_name = "FRACTION", allow_negative_numbers = true)]
    pub settle_tolerance: f64,
    /// The longest step of the fall at the overturn, in regular steps: the
    /// slow part of a fall is stepped over where no contact can switch, every
    /// switch still met at the regular step (docs/methods.md §8). 1: regular
    /// steps throughout, to check a fall against them. A tractor whose front
    /// axle pivots takes regular steps whatever the factor (its swing onto the
    /// stop is path sensitive).
    #[arg(long, default_value_t = 16.0, value_name = "FACTOR", allow_negative_numbers = true)]
    pub long_steps: f64,
    #[command(flatten)]
    pub output: OutputArgs,
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let t = crate::input::tractor(&a.tractor, &a.positions)?;
    let options = tilt::Options {
        side: match a.side {
            SideChoice::Both => tilt::SideChoice::Both,
            SideChoice::Right => tilt::SideChoice::Right,
            SideChoice::Left => tilt::SideChoice::Left,
        },
        increment_deg: a.increment,
        coarse_deg: a.coarse,
        ramp_deg_s: a.ramp,
        max_angle_deg: a.max_angle,
        contact: a.contact.choice(),
        friction: a.friction,
        track_points: a.track_points,
        step_s: a.step,
        settle_tolerance: a.settle_tolerance,
        long_steps: a.long_steps,
    };
    let r = tilt::run(&t, &options).map_err(|e| crate::flags::rename_analysis(e, crate::flags::TILT))?;
    emit_document(
        &r.doc,
        overturn_report::tilt::SCHEMA,
        overturn_report::tilt::text,
        || overturn_report::tilt::artifacts(&t, &r.result),
        &a.output,
    )
}
