//! `overturn check FILE`.

use std::path::PathBuf;

use crate::output::{emit_document, OutputArgs};

/// Validate a tractor file and print its derived properties: mass, CoG, axle
/// loads and weight distribution, rear/front body split for a pivoting axle,
/// inertia (and whether estimated), the support polygon.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Tractor file (`overturn.tractor.v1`) or configuration file (`overturn.configuration.v1`).
    pub tractor: PathBuf,
    #[command(flatten)]
    pub positions: crate::input::PositionArgs,
    #[command(flatten)]
    pub output: OutputArgs,
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let t = crate::input::tractor(&a.tractor, &a.positions)?;
    let r = overturn_analysis::check::run(&t);
    emit_document(
        &r.doc,
        overturn_report::check::SCHEMA,
        overturn_report::check::text,
        Vec::new,
        &a.output,
    )
}
