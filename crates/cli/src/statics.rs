//! `overturn static TRACTOR`.

use std::path::PathBuf;

use overturn_analysis::statics::{self, Options};

use crate::output::{emit_document, OutputArgs};

/// Static lateral stability by the classical closed forms and the general
/// quasi-static method: per side the rear-lift, stop-contact and overturn
/// angles; upslope contact forces against slope; the critical slope for every
/// heading (polar plot with --out); longitudinal tipping.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Tractor file (`overturn.tractor.v1`) or configuration file (`overturn.configuration.v1`).
    pub tractor: PathBuf,
    #[command(flatten)]
    pub positions: crate::input::PositionArgs,
    /// Include tyre (track) vertical and lateral compliance; needs the stiffness keys.
    #[arg(long)]
    pub compliance: bool,
    /// Heading step of the critical-slope sweep, degrees.
    #[arg(long, default_value_t = 1.0, value_name = "DEG", allow_negative_numbers = true)]
    pub heading_step: f64,
    /// Slope step of the contact-force curves, degrees.
    #[arg(long, default_value_t = 0.25, value_name = "DEG", allow_negative_numbers = true)]
    pub curve_step: f64,
    /// Largest slope searched, degrees.
    #[arg(long, default_value_t = 89.0, value_name = "DEG", allow_negative_numbers = true)]
    pub max_slope: f64,
    /// Gravity, m/s² (contact forces, and the deflections under --compliance).
    #[arg(long, default_value_t = overturn_model::STANDARD_GRAVITY, value_name = "M_S2", allow_negative_numbers = true)]
    pub gravity: f64,
    #[command(flatten)]
    pub output: OutputArgs,
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let t = crate::input::tractor(&a.tractor, &a.positions)?;
    let options = Options {
        compliance: a.compliance,
        heading_step_deg: a.heading_step,
        curve_step_deg: a.curve_step,
        max_slope_deg: a.max_slope,
        gravity_m_s2: a.gravity,
        ..Options::default()
    };
    let r = statics::run(&t, &options).map_err(|e| crate::flags::rename_analysis(e, crate::flags::STATIC))?;
    emit_document(
        &r.doc,
        overturn_report::statics::SCHEMA,
        overturn_report::statics::text,
        || overturn_report::statics::artifacts(&t, &r.analysis),
        &a.output,
    )
}
