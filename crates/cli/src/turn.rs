//! `overturn turn TRACTOR`.

use std::path::PathBuf;

use anyhow::bail;
use overturn_analysis::turn::{self, Options};

use crate::output::{emit_document, OutputArgs};

/// Lateral overturn in a steady turn: critical lateral acceleration for both
/// turn directions, critical speed against turning radius (curve with --out)
/// and at --radius; on a slope (--slope, --heading) for turns uphill and downhill.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Tractor file (`overturn.tractor.v1`) or configuration file (`overturn.configuration.v1`).
    pub tractor: PathBuf,
    #[command(flatten)]
    pub positions: crate::input::PositionArgs,
    /// Turning radius of the CoG for the critical speed, m.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub radius: Option<f64>,
    /// Slope of the ground, degrees (0: level).
    #[arg(long, default_value_t = 0.0, value_name = "DEG", allow_negative_numbers = true)]
    pub slope: f64,
    /// Heading on the slope, degrees (0: contour with the ground falling to the right; 90: facing uphill).
    #[arg(long, default_value_t = 0.0, value_name = "DEG", allow_negative_numbers = true)]
    pub heading: f64,
    /// Smallest and largest radius of the critical-speed curve, m (default: 0.5 to 15 wheelbases).
    #[arg(long, num_args = 2, value_names = ["MIN_M", "MAX_M"], allow_negative_numbers = true)]
    pub radii: Option<Vec<f64>>,
    /// Gravity, m/s².
    #[arg(long, default_value_t = overturn_model::STANDARD_GRAVITY, value_name = "M_S2", allow_negative_numbers = true)]
    pub gravity: f64,
    #[command(flatten)]
    pub output: OutputArgs,
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let t = crate::input::tractor(&a.tractor, &a.positions)?;
    crate::input::heading_needs_slope(a.slope, a.heading)?;
    if let Some(r) = a.radius {
        if !(r > 0.0 && r <= 1e5) {
            bail!("--radius = {r}: must be a positive radius in metres, at most 100 km");
        }
    }
    if !(a.gravity > 0.0 && a.gravity.is_finite()) {
        bail!("--gravity = {}: must be a positive number of m/s²", a.gravity);
    }
    let radii_m = match a.radii.as_deref() {
        Some([lo, hi]) if *lo > 0.0 && hi > lo && hi.is_finite() => Some([*lo, *hi]),
        Some(v) => bail!("--radii = {v:?}: give MIN_M MAX_M with 0 < MIN_M < MAX_M"),
        None => None,
    };
    let options = Options {
        radius_m: a.radius,
        slope_deg: a.slope,
        heading_deg: a.heading,
        radii_m,
        gravity_m_s2: a.gravity,
    };
    let r = turn::run(&t, &options).map_err(|e| crate::flags::rename_analysis(e, crate::flags::TURN))?;
    emit_document(
        &r.doc,
        overturn_report::turn::SCHEMA,
        overturn_report::turn::text,
        || overturn_report::turn::artifacts(&r.doc, &r.radii),
        &a.output,
    )
}
