//! Reading input files: the only place the library's inputs touch the disk.

use std::path::Path;

use anyhow::Context;
use overturn_model::{Tractor, WeighingRecord};

/// Read a file to a string, naming it in the error.
pub fn read_text(path: &Path) -> anyhow::Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// Read and validate a tractor file.
pub fn tractor(path: &Path) -> anyhow::Result<Tractor> {
    let text = read_text(path)?;
    let name = path.display().to_string();
    Tractor::from_toml_str(&text, &name).map_err(|e| anyhow::anyhow!("{name}: invalid tractor file\n{e}"))
}

/// Read and validate a weighing record.
pub fn weighing(path: &Path) -> anyhow::Result<WeighingRecord> {
    let text = read_text(path)?;
    let name = path.display().to_string();
    WeighingRecord::from_toml_str(&text, &name).map_err(|e| anyhow::anyhow!("{name}: invalid weighing file\n{e}"))
}

/// A heading other than 0 means nothing on level ground: refuse it rather than
/// ignore it.
pub fn heading_needs_slope(slope_deg: f64, heading_deg: f64) -> anyhow::Result<()> {
    if slope_deg == 0.0 && heading_deg != 0.0 {
        anyhow::bail!("--heading = {heading_deg}: a heading needs a slope; give --slope (degrees) as well");
    }
    Ok(())
}
