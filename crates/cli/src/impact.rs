//! `overturn impact TRACTOR --scenario bank|slope|FILE`.

use std::path::PathBuf;

use anyhow::bail;
use overturn_analysis::{impact, ScenarioText};
use overturn_report::impact as report;
use overturn_rollplane::DeformableSoil;

use crate::output::{emit_document, OutputArgs};

/// Side the tractor rolls to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum RollTo {
    /// Towards −y.
    Right,
    /// Towards +y.
    Left,
}

/// How the overturn starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StartKind {
    /// Balanced on the downhill tyre's outer tread edge at the bank edge
    /// (on a slope: on the slope), CoG above it, pushed over at the roll rate.
    Tipping,
    /// Standing on both tyres, rolled about the downhill tread edge at the
    /// roll rate (as by a bump under the uphill wheels).
    Upright,
}

/// Roll-plane overturn and impact (Chisholm 1979): the tractor as a rigid
/// body in the plane across its travel, touching the ground at its ROPS
/// corners, tyres and rims through non-linear force–deflection
/// characteristics. Prints per contact point the peak force, peak deflection
/// and energy absorbed; the ROPS energy beside the OECD/ISO side-load energy
/// 1.75·M J; whether the roll stops after the first ROPS impact; the number
/// of half-rolls; and the energy balance error.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Tractor file (`overturn.tractor.v1`) or configuration file (`overturn.configuration.v1`); its optional `[rollplane]` block
    /// gives the contact points, else defaults from the main dimensions.
    pub tractor: PathBuf,
    #[command(flatten)]
    pub positions: crate::input::PositionArgs,
    /// `bank` (tipping off a bank at its edge), `slope` (thrown into a roll on
    /// a long uniform slope: the multiple-roll case), or a scenario file
    /// (`overturn.impact-scenario.v1`). For a 1:n scale model (`[scale_model]`
    /// in the tractor file) a preset and the flags below are full-size
    /// values, Froude-scaled to the model; a scenario file is the model's own.
    #[arg(long, default_value = "bank", value_name = "bank|slope|FILE")]
    pub scenario: String,
    /// Bank height, m [bank; default 3].
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub bank_height: Option<f64>,
    /// Angle of the bank face from the vertical, degrees [bank; default 20].
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub face_angle: Option<f64>,
    /// Slope of the top surface, falling towards the edge, degrees [bank; default 0].
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub top_slope: Option<f64>,
    /// Slope of the lower ground, falling away from the bank, degrees [bank; default 0].
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub lower_slope: Option<f64>,
    /// Uniform slope, degrees [slope; default 25].
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    pub slope: Option<f64>,
    /// Soil of a preset terrain: firm, soft or hard [default firm].
    #[arg(long, value_name = "NAME")]
    pub soil: Option<String>,
    /// Side the tractor rolls to [default right, or the scenario file's].
    #[arg(long, value_enum)]
    pub roll_to: Option<RollTo>,
    /// How the overturn starts [default: tipping for bank, upright for slope, or the scenario file's].
    #[arg(long, value_enum)]
    pub start: Option<StartKind>,
    /// Initial roll rate, degrees per second [default: 5 for bank, 120 for slope, or the scenario file's].
    #[arg(long, value_name = "DEG_S", allow_negative_numbers = true)]
    pub roll_rate: Option<f64>,
    /// Nominal forward speed for the tyre slip angle, m/s [default 1.5].
    #[arg(long, value_name = "M_S", allow_negative_numbers = true)]
    pub forward_speed: Option<f64>,
    /// Longest simulated time, s [default 8]; the run ends earlier at rest.
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub duration: Option<f64>,
    /// Step before the first impact, s [default 0.001, after Chisholm 1979; the shortest step of the
    /// adaptive step control, the step itself with `integration.step_control = "fixed"` in a scenario
    /// file; with both steps left to their defaults they are halved (at most 6 times) while the run
    /// reports contacts stiffer than its step and an energy balance error above 1 %].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub step_before: Option<f64>,
    /// Step once the first impact approaches (a point within 0.1 m of the ground), s [default 0.0005, after Chisholm 1979; see --step-before].
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub step_after: Option<f64>,
    /// Also run the classical plastic-impulse model on the same case.
    #[arg(long)]
    pub compare_impulse: bool,
    /// Coefficient of restitution of the impulse model [default 0: plastic].
    #[arg(long, value_name = "E", allow_negative_numbers = true, requires = "compare_impulse")]
    pub restitution: Option<f64>,
    #[command(flatten)]
    pub output: OutputArgs,
}

pub fn run(a: &Args) -> anyhow::Result<()> {
    let tractor = crate::input::tractor(&a.tractor, &a.positions)?;
    let bank_opts =
        a.bank_height.is_some() || a.face_angle.is_some() || a.top_slope.is_some() || a.lower_slope.is_some();
    if let Some(n) = &a.soil {
        if DeformableSoil::named(n).is_none() {
            bail!("--soil {n:?}: must be one of {}", DeformableSoil::PRESETS.join(", "));
        }
    }
    let preset = matches!(a.scenario.as_str(), "bank" | "slope");
    match a.scenario.as_str() {
        "bank" if a.slope.is_some() => bail!("--slope applies to --scenario slope, not bank"),
        "slope" if bank_opts => {
            bail!("--bank-height, --face-angle, --top-slope and --lower-slope apply to --scenario bank, not slope")
        }
        _ if !preset && (bank_opts || a.slope.is_some() || a.soil.is_some()) => {
            bail!("terrain options (--bank-height, --face-angle, --top-slope, --lower-slope, --slope, --soil) apply to the presets; a scenario file gives its own [terrain]")
        }
        _ => {}
    }
    let text = if preset {
        None
    } else {
        let path = PathBuf::from(&a.scenario);
        if !path.exists() {
            bail!(
                "--scenario {}: neither a preset (bank, slope) nor an existing scenario file",
                a.scenario
            );
        }
        Some(crate::input::read_text(&path)?)
    };
    let name = PathBuf::from(&a.scenario).display().to_string();
    let file = text.as_deref().map(|text| ScenarioText { text, name: &name });
    let options = impact::Options {
        scenario: if preset { a.scenario.clone() } else { "bank".into() },
        bank_height_m: a.bank_height,
        face_angle_deg: a.face_angle,
        top_slope_deg: a.top_slope,
        lower_slope_deg: a.lower_slope,
        slope_deg: a.slope,
        soil: a.soil.clone(),
        roll_to: a.roll_to.map(|r| match r {
            RollTo::Right => impact::RollTo::Right,
            RollTo::Left => impact::RollTo::Left,
        }),
        start: a.start.map(|s| match s {
            StartKind::Tipping => impact::StartKind::Tipping,
            StartKind::Upright => impact::StartKind::Upright,
        }),
        roll_rate_deg_s: a.roll_rate,
        forward_speed_m_s: a.forward_speed,
        duration_s: a.duration,
        step_before_s: a.step_before,
        step_after_s: a.step_after,
        compare_impulse: a.compare_impulse,
        restitution: a.restitution,
    };
    let r =
        impact::run(&tractor, &options, file).map_err(|e| crate::flags::rename_analysis(e, crate::flags::IMPACT))?;
    let input = r.input(&tractor);
    emit_document(
        &r.doc,
        report::SCHEMA,
        report::text,
        || report::artifacts(&input, &r.run, r.impulse.as_ref()),
        &a.output,
    )
}
