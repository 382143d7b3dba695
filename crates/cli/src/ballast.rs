//! `overturn ballast CONFIG`.

use std::path::PathBuf;

use overturn_analysis::ballast::{self, Options};

use crate::output::{emit_document, OutputArgs};

/// Ballast and axle loads of a configuration, for every combination of its
/// loads' positions: mass, CoG and inertia of the whole; each axle's load
/// against the permissible load and the tyres' capacity; the operator-manual
/// rules (front axle at least 20 % of the unladen mass, rear axle at least
/// 45 %) with the minimum front and rear ballast; the falling angle, the
/// critical lateral acceleration and the backward pitch rate against the
/// bare tractor.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Configuration file (`overturn.configuration.v1`), or a tractor file with `[[load]]` entries.
    pub configuration: PathBuf,
    /// Gravity, m/s².
    #[arg(long, default_value_t = overturn_model::STANDARD_GRAVITY, value_name = "M_S2", allow_negative_numbers = true)]
    pub gravity: f64,
    #[command(flatten)]
    pub output: OutputArgs,
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let conf = crate::input::configuration(&a.configuration)?;
    let r = ballast::run(
        &conf,
        &Options {
            gravity_m_s2: a.gravity,
        },
    )?;
    emit_document(
        &r.doc,
        overturn_report::ballast::SCHEMA,
        overturn_report::ballast::text,
        || overturn_report::ballast::artifacts(&r.doc),
        &a.output,
    )
}
