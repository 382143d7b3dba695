//! Reading input files: the only place the library's inputs touch the disk.

use std::path::Path;

use anyhow::Context;
use overturn_model::configuration::is_configuration;
use overturn_model::error::parse_toml;
use overturn_model::{Configuration, ModelError, Problem, Tractor, TractorFile, WeighingRecord};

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
    let name = path.display().to_string();
    let invalid = |e: ModelError| anyhow::anyhow!("{name}: invalid --position\n{}", flag_named(e));
    let chosen = conf.choose(&positions.position).map_err(invalid)?;
    conf.tractor(&chosen)
        .map_err(|e| anyhow::anyhow!("{name}: the loads cannot be carried\n{}", flag_named(e)))
}

/// The model's `position` is the command line's `--position`.
fn flag_named(e: ModelError) -> ModelError {
    match e {
        ModelError::Invalid(v) => ModelError::Invalid(
            v.into_iter()
                .map(|p| Problem {
                    key: if p.key == "position" {
                        "--position".into()
                    } else {
                        p.key
                    },
                    ..p
                })
                .collect(),
        ),
        e => e,
    }
}

/// Read a tractor file or a configuration file and the tractor file it names
/// (relative to the configuration file).
pub fn configuration(path: &Path) -> anyhow::Result<Configuration> {
    let text = read_text(path)?;
    let name = path.display().to_string();
    if !is_configuration(&text) {
        return tractor_file(&text, &name);
    }
    let invalid = |e: ModelError| anyhow::anyhow!("{name}: invalid configuration file\n{e}");
    let file = Configuration::parse(&text, &name).map_err(invalid)?;
    let tractor_path = path.parent().unwrap_or(Path::new("")).join(&file.tractor);
    if !tractor_path.is_file() {
        return Err(invalid(ModelError::invalid(
            "tractor",
            format!("{:?}", file.tractor),
            format!(
                "must name a tractor file relative to the configuration file: {} does not exist",
                tractor_path.display()
            ),
        )));
    }
    let tractor_text = read_text(&tractor_path)?;
    let base = tractor_file(&tractor_text, &tractor_path.display().to_string())?;
    base.with_file(&file).map_err(invalid)
}

fn tractor_file(text: &str, name: &str) -> anyhow::Result<Configuration> {
    let invalid = |e: ModelError| anyhow::anyhow!("{name}: invalid tractor file\n{e}");
    let file: TractorFile = parse_toml(text, name).map_err(invalid)?;
    Configuration::from_tractor_file(&file).map_err(invalid)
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
