//! `overturn cog WEIGHINGS`.

use std::path::PathBuf;

use crate::output::{emit_document, OutputArgs};

/// Centre of gravity from weighings (`overturn.weighing.v1`): level and any
/// number of lifted attitudes (least squares), with the uncertainty
/// propagated from the stated scale, length and angle accuracies.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Weighing record (`overturn.weighing.v1`).
    pub weighings: PathBuf,
    #[command(flatten)]
    pub output: OutputArgs,
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let r = crate::input::weighing(&a.weighings)?;
    let doc = overturn_analysis::cog::run(&r)?;
    emit_document(
        &doc.doc,
        overturn_report::cog::SCHEMA,
        overturn_report::cog::text,
        Vec::new,
        &a.output,
    )
}
