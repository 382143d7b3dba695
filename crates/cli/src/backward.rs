//! `overturn backward TRACTOR`.

use std::path::PathBuf;

use overturn_analysis::backward::{self, Options};

use crate::output::{emit_document, OutputArgs};

/// Backward rollover: the critical pitch rate about the rear axle for a slope
/// and an initial pitch (curves against slope with --out); static rear
/// overturn; front-axle unloading under forward acceleration and drawbar pull.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Tractor file (`overturn.tractor.v1`) or configuration file (`overturn.configuration.v1`).
    pub tractor: PathBuf,
    #[command(flatten)]
    pub positions: crate::input::PositionArgs,
    /// Slope, facing uphill, degrees.
    #[arg(long, default_value_t = 0.0, value_name = "DEG", allow_negative_numbers = true)]
    pub slope: f64,
    /// Initial pitch of the body (nose up), degrees.
    #[arg(long, default_value_t = 0.0, value_name = "DEG", allow_negative_numbers = true)]
    pub pitch: f64,
    /// Drawbar height (horizontal line of pull), m. Default: the rear axle height.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub drawbar_height: Option<f64>,
    /// Gravity, m/s².
    #[arg(long, default_value_t = overturn_model::STANDARD_GRAVITY, value_name = "M_S2", allow_negative_numbers = true)]
    pub gravity: f64,
    #[command(flatten)]
    pub output: OutputArgs,
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let t = crate::input::tractor(&a.tractor, &a.positions)?;
    for (name, v) in [("--slope", a.slope), ("--pitch", a.pitch)] {
        if !(v.is_finite() && (-89.0..=89.0).contains(&v)) {
            anyhow::bail!("{name} = {v}: must lie between -89 and 89 degrees");
        }
    }
    let options = Options {
        slope_deg: a.slope,
        pitch_deg: a.pitch,
        drawbar_height_m: a.drawbar_height,
        gravity_m_s2: a.gravity,
    };
    let r = backward::run(&t, &options).map_err(|e| crate::flags::rename_analysis(e, crate::flags::BACKWARD))?;
    emit_document(
        &r.doc,
        overturn_report::backward::SCHEMA,
        overturn_report::backward::text,
        || overturn_report::backward::artifacts(&t, &r.analysis, a.gravity),
        &a.output,
    )
}
