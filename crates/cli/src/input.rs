//! Reading input files: the only place the library's inputs touch the disk.

use std::path::Path;

use anyhow::Context;
use overturn_analysis::input::{self, ReadError};
use overturn_model::{Configuration, Tractor, WeighingRecord};

/// `--position`: where the loads of a configuration stand.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct PositionArgs {
    /// Position of a load of the configuration: `LOAD=POSITION`, or
    /// `POSITION` alone when exactly one load defines a position of that name
    /// (repeatable). Loads not named stand at their file position.
    #[arg(long = "position", value_name = "LOAD=POS")]
    pub position: Vec<String>,
}

/// Read a file to a string, naming it in the error.
pub fn read_text(path: &Path) -> anyhow::Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// Read and validate a tractor file or a configuration file (told apart by
/// `schema`), with its loads at the positions chosen.
pub fn tractor(path: &Path, positions: &PositionArgs) -> anyhow::Result<Tractor> {
    let conf = configuration(path)?;
    Ok(input::tractor(
        &conf,
        &positions.position,
        &path.display().to_string(),
        "--position",
    )?)
}

/// Read a tractor file or a configuration file and the tractor file it names
/// (relative to the configuration file).
pub fn configuration(path: &Path) -> anyhow::Result<Configuration> {
    let text = read_text(path)?;
    input::configuration(
        path,
        &text,
        |p| if p.is_file() { read_text(p).map(Some) } else { Ok(None) },
    )
    .map_err(|e| match e {
        ReadError::Read(e) => e,
        ReadError::Invalid(e) => e.into(),
    })
}

/// Read and validate a weighing record.
pub fn weighing(path: &Path) -> anyhow::Result<WeighingRecord> {
    let text = read_text(path)?;
    Ok(input::weighing(&text, &path.display().to_string())?)
}

/// A heading other than 0 means nothing on level ground: refuse it rather than
/// ignore it.
pub fn heading_needs_slope(slope_deg: f64, heading_deg: f64) -> anyhow::Result<()> {
    if slope_deg == 0.0 && heading_deg != 0.0 {
        anyhow::bail!("--heading = {heading_deg}: a heading needs a slope; give --slope (degrees) as well");
    }
    Ok(())
}
