//! `overturn scale TRACTOR --scale N`.

use std::path::PathBuf;

use anyhow::bail;
use overturn_analysis::scale::{self, Options};

use crate::output::{emit_document, OutputArgs};

/// Design and check a scale model: the miniature's mass properties, the
/// ballast it needs for a printing material, the expected angles and weight
/// distribution, and, with a measured miniature, the differences.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Full-size tractor file (`overturn.tractor.v1`) or configuration file (`overturn.configuration.v1`).
    pub tractor: PathBuf,
    #[command(flatten)]
    pub positions: crate::input::PositionArgs,
    /// Scale denominator n, 1 to 1000: the model is 1:n (11 for a 1:11 model).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    pub scale: f64,
    /// Printing material of the model (e.g. pla, abs, petg, steel); needs `[[parts]]` for the ballast.
    #[arg(long, value_name = "NAME", conflicts_with = "density")]
    pub material: Option<String>,
    /// Density of the printing material instead of a name, kg/m³.
    #[arg(long, value_name = "KG_M3", allow_negative_numbers = true)]
    pub density: Option<f64>,
    /// Infill (solid fraction) of the print, 0–1 (with --material or --density).
    #[arg(long, default_value_t = 1.0, value_name = "FRACTION", allow_negative_numbers = true)]
    pub infill: f64,
    /// Target mass of the finished model, kg (with --material or --density). Default: full-size mass ÷ n³.
    #[arg(long, value_name = "KG", allow_negative_numbers = true)]
    pub model_mass_kg: Option<f64>,
    /// Tractor file of the built miniature whose `[measured]` block holds its measured
    /// axle loads and angles.
    #[arg(long, value_name = "FILE")]
    pub measured: Option<PathBuf>,
    #[command(flatten)]
    pub output: OutputArgs,
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let t = crate::input::tractor(&a.tractor, &a.positions)?;
    if a.material.is_none() && a.density.is_none() && (a.model_mass_kg.is_some() || a.infill != 1.0) {
        bail!("--model-mass-kg and --infill describe the printed model: give --material or --density with them");
    }
    if a.material.is_some() && a.density.is_some() {
        bail!("give --material or --density, not both");
    }
    let measured = match &a.measured {
        Some(p) => match scale::measurements(&crate::input::tractor(p, &Default::default())?) {
            Some(m) => Some(m),
            None => bail!("{}: has no [measured] block to compare with", p.display()),
        },
        None => None,
    };
    let options = Options {
        scale: Some(a.scale),
        material: a.material.clone(),
        density_kg_m3: a.density,
        infill: Some(a.infill),
        model_mass_kg: a.model_mass_kg,
    };
    let doc = scale::run(&t, &options, measured.as_ref())
        .map_err(|e| crate::flags::rename_analysis(e, crate::flags::SCALE))?
        .doc;
    emit_document(
        &doc,
        overturn_report::scale::SCHEMA,
        overturn_report::scale::text,
        Vec::new,
        &a.output,
    )
}
