//! The impact-scenario file format (`schema = "overturn.impact-scenario.v1"`),
//! read into a validated [`ImpactScenario`] in SI units and radians. Only this
//! module sees the file's units (degrees, degrees per second) and key names.
//!
//! ```toml
//! schema = "overturn.impact-scenario.v1"
//! name = "Bank 3 m, face 20 degrees from vertical"
//! roll_to = "right"              # side the tractor rolls to; default right
//! forward_speed_m_s = 1.5        # for the tyre slip angle; default 1.5
//! duration_s = 8.0               # default 8
//!
//! [terrain]
//! kind = "bank"                  # bank | slope | profile
//! bank_height_m = 3.0            # bank: default 3
//! face_from_vertical_deg = 20.0  # bank: default 20
//! top_slope_deg = 0.0            # bank: top surface falling towards the edge; default 0
//! lower_slope_deg = 0.0          # bank: lower ground falling away; default 0
//! # slope_deg = 25.0             # slope: default 25
//! # points_m = [[-10.0, 0.0], [0.0, 0.0], [0.0, -2.0], [20.0, -2.0]]  # profile
//! # segment_soils = ["firm", "firm", "soft"]                        # profile: one per segment
//! soil = "firm"                  # firm | soft | hard | a [soils.NAME] table; default firm
//!
//! [start]
//! attitude = "tipping"           # tipping | upright | state; default tipping
//! edge_distance_m = 0.05         # pivot (tipping) or outer tread edge (upright) inboard of the bank edge
//! roll_rate_deg_s = 5.0          # default 5
//! lateral_velocity_m_s = 0.0
//!
//! [integration]
//! step_control = "adaptive"      # adaptive | fixed (Chisholm's steps throughout); default adaptive
//! step_before_impact_s = 0.001   # adaptive: the shortest step before the first impact
//! step_after_impact_s = 0.0005   # adaptive: the shortest step after it
//!
//! [impulse_model]
//! restitution = 0.0
//! ```

use std::collections::BTreeMap;

use nalgebra::Vector2;
use overturn_model::error::{parse_toml_schema, Checker};
use overturn_model::rollplane::{check_characteristic, CharacteristicBlock};
use overturn_model::Side;
use serde::Deserialize;

use crate::scenario::{
    ImpactScenario, Start, TerrainSpec, DEFAULT_EDGE_DISTANCE, DEFAULT_FORWARD_SPEED, DEFAULT_ROLL_RATE, DEFAULT_SLOPE,
    IMPACT_SCENARIO_SCHEMA,
};
use crate::{
    BankProfile, DeformableSoil, ImpulseSettings, RollPlaneError, SimulationSettings, StepControl, TerrainProfile,
};

/// The ranges of a scenario's quantities, `(lowest, highest)` in the file's
/// units: the file's keys and the command-line options that override them
/// (`overturn impact --bank-height`) are checked against the same numbers.
pub mod ranges {
    /// `terrain.bank_height_m`, m.
    pub const BANK_HEIGHT_M: (f64, f64) = (0.05, 50.0);
    /// `terrain.face_from_vertical_deg`, degrees.
    pub const FACE_FROM_VERTICAL_DEG: (f64, f64) = (0.0, 80.0);
    /// `terrain.top_slope_deg` and `lower_slope_deg`, degrees.
    pub const BANK_SLOPES_DEG: (f64, f64) = (-45.0, 45.0);
    /// `terrain.slope_deg`, degrees.
    pub const SLOPE_DEG: (f64, f64) = (0.0, 60.0);
    /// `start.roll_rate_deg_s`, degrees per second.
    pub const ROLL_RATE_DEG_S: (f64, f64) = (-3600.0, 3600.0);
    /// `forward_speed_m_s`, m/s.
    pub const FORWARD_SPEED_M_S: (f64, f64) = (0.0, 30.0);
    /// `duration_s`, s.
    pub const DURATION_S: (f64, f64) = (0.001, 600.0);
    /// `integration.step_before_impact_s`, `step_after_impact_s` and `impulse_model.step_s`, s.
    pub const STEP_S: (f64, f64) = (1e-6, 0.01);
    /// `impulse_model.restitution`.
    pub const RESTITUTION: (f64, f64) = (0.0, 1.0);
}
use ranges::*;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ScenarioFile {
    /// Must be `overturn.impact-scenario.v1`.
    schema: String,
    /// Name shown in the outputs. Default from the terrain.
    #[serde(default)]
    name: Option<String>,
    /// The side the tractor rolls to. Default right.
    #[serde(default)]
    roll_to: Option<Side>,
    /// Forward speed, m/s, for the tyres' slip angle (0 to 30). Default 1.5.
    #[serde(default)]
    forward_speed_m_s: Option<f64>,
    /// Longest simulated time, s (0.001 to 600); the run ends earlier at rest. Default 8.
    #[serde(default)]
    duration_s: Option<f64>,
    /// The ground the tractor rolls onto.
    terrain: TerrainBlock,
    /// Named soil characteristics (`[soils.NAME]`), used by `terrain.soil` and `segment_soils`; `firm`, `soft` and `hard` are built in.
    #[serde(default)]
    soils: BTreeMap<String, SoilBlock>,
    /// How the overturn starts. Default tipping at the bank edge.
    #[serde(default)]
    start: Option<StartBlock>,
    /// The steps. Default Chisholm (1979): 1 ms, then 0.5 ms once the first impact approaches.
    #[serde(default)]
    integration: Option<IntegrationBlock>,
    /// Settings of the plastic-impulse model (`--compare-impulse`).
    #[serde(default)]
    impulse_model: Option<ImpulseBlock>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
enum TerrainKind {
    Bank,
    Slope,
    Profile,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct TerrainBlock {
    /// A bank, a uniform slope or a profile of points.
    kind: TerrainKind,
    /// Bank height, m (bank; 0.05 to 50). Default 3.
    #[serde(default)]
    bank_height_m: Option<f64>,
    /// The bank face's angle from the vertical, degrees (bank; 0 to 80). Default 20.
    #[serde(default)]
    face_from_vertical_deg: Option<f64>,
    /// The top surface falling towards the edge, degrees (bank; -45 to 45). Default 0.
    #[serde(default)]
    top_slope_deg: Option<f64>,
    /// The lower ground falling away from the bank, degrees (bank; -45 to 45). Default 0.
    #[serde(default)]
    lower_slope_deg: Option<f64>,
    /// The slope, degrees (slope; 0 to 60). Default 25.
    #[serde(default)]
    slope_deg: Option<f64>,
    /// `[[x_m, z_m], …]`: the ground profile across the roll in ground axes (X positive in the
    /// direction the tractor rolls, Z up; docs/conventions.md §9), m, X not decreasing (profile).
    #[serde(default, deserialize_with = "overturn_model::exact::option_rows")]
    points_m: Option<Vec<[f64; 2]>>,
    /// One soil name per profile segment (profile). Default `soil` for all.
    #[serde(default)]
    segment_soils: Option<Vec<String>>,
    /// The soil: `firm`, `soft`, `hard` or a `[soils.NAME]`. Default firm.
    #[serde(default)]
    soil: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SoilBlock {
    /// `[[deflection_m, force_n], …]`: the soil's force against penetration, N, increasing.
    #[serde(deserialize_with = "overturn_model::exact::rows")]
    deflection_m_force_n: Vec<[f64; 2]>,
    /// Per segment of the characteristic, whether unloading keeps the set (true) or returns along it. Default all plastic.
    #[serde(default)]
    plastic: Option<Vec<bool>>,
    /// The unloading stiffness of a plastic segment, N/m.
    #[serde(default)]
    recovery_stiffness_n_per_m: Option<f64>,
    /// Damping, N·s/m. Default 0.
    #[serde(default)]
    damping_n_s_per_m: Option<f64>,
    /// Friction coefficient of the structure (ROPS, body) on this soil (0 to 3).
    friction: f64,
    /// Friction coefficient of the tyres on this soil (0 to 3).
    tyre_friction: f64,
    /// Sliding speed at which friction reaches its full value, m/s. Default 0.5.
    #[serde(default)]
    full_slip_velocity_m_s: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
enum Attitude {
    Tipping,
    Upright,
    State,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StartBlock {
    /// `tipping`: balanced on the downhill tyre's outer tread edge; `upright`: on both tyres; `state`: a given position and roll. Default tipping.
    #[serde(default)]
    attitude: Option<Attitude>,
    /// The pivot (tipping) or outer tread edge (upright) inboard of the bank edge, m. Default 0.05 on a bank, 0 elsewhere.
    #[serde(default)]
    edge_distance_m: Option<f64>,
    /// Initial roll rate, degrees per second (-3600 to 3600). Default 5.
    #[serde(default)]
    roll_rate_deg_s: Option<f64>,
    /// Initial lateral velocity (along X, positive in the direction the tractor rolls), m/s
    /// (-50 to 50). Default 0.
    #[serde(default)]
    lateral_velocity_m_s: Option<f64>,
    /// Initial vertical velocity, m/s (-50 to 50). Default 0.
    #[serde(default)]
    vertical_velocity_m_s: Option<f64>,
    /// `[x_m, z_m]`: the CoG's position (state) in ground axes (docs/conventions.md §9), m.
    #[serde(default, deserialize_with = "overturn_model::exact::option")]
    cog_m: Option<[f64; 2]>,
    /// The roll angle (state), degrees (-360 to 720).
    #[serde(default)]
    roll_deg: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct IntegrationBlock {
    /// Step before the first impact, s (1e-6 to 0.01). Default 0.001; the
    /// shortest under the adaptive step control.
    #[serde(default)]
    step_before_impact_s: Option<f64>,
    /// Step once the first impact approaches, s (1e-6 to 0.01). Default
    /// 0.0005; the shortest under the adaptive step control.
    #[serde(default)]
    step_after_impact_s: Option<f64>,
    /// Interval of the recorded time series, s (1e-4 to 10). Default 0.01.
    #[serde(default)]
    output_interval_s: Option<f64>,
    /// `adaptive`: steps of their own length where the motion allows, the
    /// steps above the shortest (docs/methods.md §10); `fixed`: the steps above
    /// throughout (Chisholm 1979). Default adaptive.
    #[serde(default)]
    step_control: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ImpulseBlock {
    /// Coefficient of restitution of each impact (0 to 1). Default 0: plastic.
    #[serde(default)]
    restitution: Option<f64>,
    /// The impulse model's step between impacts, s (1e-6 to 0.01).
    #[serde(default)]
    step_s: Option<f64>,
}

impl ImpactScenario {
    /// Parse a scenario file (`what` names it in messages).
    pub fn from_toml_str(text: &str, what: &str) -> Result<Self, RollPlaneError> {
        let f: ScenarioFile = parse_toml_schema(text, what, IMPACT_SCENARIO_SCHEMA)?;
        let mut c = Checker::new();
        c.schema(&f.schema, IMPACT_SCENARIO_SCHEMA);
        let soils = soils(&mut c, &f.soils);
        let tb = &f.terrain;
        let soil = soil_named(&mut c, &soils, "terrain.soil", tb.soil.as_deref().unwrap_or("firm"));
        let terrain = terrain(&mut c, tb, &soils, soil)?;
        let start = start(&mut c, f.start.as_ref(), tb.kind);
        let (settings, imp) = settings(&mut c, &f);
        let forward_speed = f.forward_speed_m_s.unwrap_or(DEFAULT_FORWARD_SPEED);
        c.in_range(
            "forward_speed_m_s",
            forward_speed,
            FORWARD_SPEED_M_S.0,
            FORWARD_SPEED_M_S.1,
        );
        c.finish()?;
        let name = f.name.unwrap_or_else(|| default_name(&terrain));
        Ok(ImpactScenario {
            name,
            side: f.roll_to.unwrap_or(Side::Right),
            terrain,
            start,
            forward_speed,
            settings,
            impulse: imp,
        })
    }
}

/// `[soils.NAME]`: the presets plus the file's own soils.
fn soils(c: &mut Checker, file_soils: &BTreeMap<String, SoilBlock>) -> BTreeMap<String, DeformableSoil> {
    let mut soils: BTreeMap<String, DeformableSoil> = DeformableSoil::PRESETS
        .iter()
        .filter_map(|n| DeformableSoil::named(n).map(|s| (n.to_string(), s)))
        .collect();
    for (name, b) in file_soils {
        let key = format!("soils.{name}");
        let normal = check_characteristic(
            c,
            &key,
            &CharacteristicBlock {
                rigid: None,
                deflection_m_force_n: Some(b.deflection_m_force_n.clone()),
                plastic: b.plastic.clone(),
                recovery_stiffness_n_per_m: b.recovery_stiffness_n_per_m,
                damping_n_s_per_m: b.damping_n_s_per_m,
                compression: None,
            },
        );
        for (k, v) in [("friction", b.friction), ("tyre_friction", b.tyre_friction)] {
            c.in_range(format_args!("{key}.{k}"), v, 0.0, 3.0);
        }
        let v = b
            .full_slip_velocity_m_s
            .unwrap_or(super::terrain::DEFAULT_FULL_SLIP_VELOCITY);
        c.positive(format_args!("{key}.full_slip_velocity_m_s"), v);
        soils.insert(
            name.clone(),
            DeformableSoil {
                name: name.clone(),
                normal,
                friction: b.friction,
                tyre_friction: b.tyre_friction,
                full_slip_velocity: v,
            },
        );
    }
    soils
}

/// The soil `name` (a preset or a `[soils.NAME]` table) for `key`.
fn soil_named(c: &mut Checker, soils: &BTreeMap<String, DeformableSoil>, key: &str, name: &str) -> DeformableSoil {
    match soils.get(name) {
        Some(s) => s.clone(),
        None => {
            let names: Vec<&str> = soils.keys().map(|s| s.as_str()).collect();
            c.push(key, format!("{name:?}"), format!("must be one of {}", names.join(", ")));
            DeformableSoil::firm()
        }
    }
}

/// `[terrain]`: a bank, a uniform slope or a profile of points, with its
/// soil (`soil`, or one per segment of a profile).
fn terrain(
    c: &mut Checker,
    tb: &TerrainBlock,
    soils: &BTreeMap<String, DeformableSoil>,
    soil: DeformableSoil,
) -> Result<TerrainSpec, RollPlaneError> {
    let only = |c: &mut Checker, key: &str, given: bool, kinds: &str| {
        if given {
            c.push(
                format!("terrain.{key}"),
                "(given)",
                format!("applies only to kind = {kinds}"),
            );
        }
    };
    let rad = |c: &mut Checker, key: &str, v: Option<f64>, default: f64, lo: f64, hi: f64| -> f64 {
        match v {
            Some(v) => {
                c.in_range(format_args!("terrain.{key}"), v, lo, hi);
                v.to_radians()
            }
            None => default.to_radians(),
        }
    };
    only(
        c,
        "bank_height_m / face_from_vertical_deg / top_slope_deg / lower_slope_deg",
        tb.kind != TerrainKind::Bank
            && (tb.bank_height_m.is_some()
                || tb.face_from_vertical_deg.is_some()
                || tb.top_slope_deg.is_some()
                || tb.lower_slope_deg.is_some()),
        "\"bank\"",
    );
    only(
        c,
        "slope_deg",
        tb.kind != TerrainKind::Slope && tb.slope_deg.is_some(),
        "\"slope\"",
    );
    only(
        c,
        "points_m / segment_soils",
        tb.kind != TerrainKind::Profile && (tb.points_m.is_some() || tb.segment_soils.is_some()),
        "\"profile\"",
    );
    let terrain = match tb.kind {
        TerrainKind::Bank => {
            let height = tb.bank_height_m.unwrap_or(3.0);
            c.in_range("terrain.bank_height_m", height, BANK_HEIGHT_M.0, BANK_HEIGHT_M.1);
            let mut p = BankProfile::new(
                height,
                rad(
                    c,
                    "face_from_vertical_deg",
                    tb.face_from_vertical_deg,
                    20.0,
                    FACE_FROM_VERTICAL_DEG.0,
                    FACE_FROM_VERTICAL_DEG.1,
                ),
            );
            p.top_slope = rad(
                c,
                "top_slope_deg",
                tb.top_slope_deg,
                0.0,
                BANK_SLOPES_DEG.0,
                BANK_SLOPES_DEG.1,
            );
            p.lower_slope = rad(
                c,
                "lower_slope_deg",
                tb.lower_slope_deg,
                0.0,
                BANK_SLOPES_DEG.0,
                BANK_SLOPES_DEG.1,
            );
            TerrainSpec::Bank { profile: p, soil }
        }
        TerrainKind::Slope => TerrainSpec::Slope {
            slope: rad(
                c,
                "slope_deg",
                tb.slope_deg,
                DEFAULT_SLOPE.to_degrees(),
                SLOPE_DEG.0,
                SLOPE_DEG.1,
            ),
            soil,
        },
        TerrainKind::Profile => match &tb.points_m {
            None => {
                c.push(
                    "terrain.points_m",
                    "(missing)",
                    "kind = \"profile\" needs points_m = [[x, z], ...]",
                );
                TerrainSpec::Slope { slope: 0.0, soil }
            }
            Some(pts) => {
                let vertices: Vec<Vector2<f64>> = pts.iter().map(|p| Vector2::new(p[0], p[1])).collect();
                let nseg = vertices.len().saturating_sub(1);
                let mut list: Vec<DeformableSoil> = Vec::new();
                let mut idx = Vec::new();
                match &tb.segment_soils {
                    Some(names) => {
                        if names.len() != nseg {
                            c.push(
                                "terrain.segment_soils",
                                format!("{} entries", names.len()),
                                format!("needs one soil per segment ({nseg})"),
                            );
                        }
                        for (i, n) in names.iter().enumerate() {
                            let s = soil_named(c, soils, &format!("terrain.segment_soils[{i}]"), n);
                            match list.iter().position(|x| x.name == s.name) {
                                Some(j) => idx.push(j),
                                None => {
                                    list.push(s);
                                    idx.push(list.len() - 1);
                                }
                            }
                        }
                    }
                    None => {
                        list.push(soil);
                        idx = vec![0; nseg];
                    }
                }
                c.checkpoint()?;
                let name = format!("profile of {} points", vertices.len());
                TerrainSpec::Profile(TerrainProfile::profile(name, vertices, list, &idx)?)
            }
        },
    };
    Ok(terrain)
}

/// `[start]`: the attitude (tipping at the edge, upright, or a given state)
/// and the initial velocities.
fn start(c: &mut Checker, sb: Option<&StartBlock>, kind: TerrainKind) -> Start {
    // Start.
    let attitude = sb.and_then(|s| s.attitude).unwrap_or(Attitude::Tipping);
    let roll_rate = sb
        .and_then(|s| s.roll_rate_deg_s)
        .map(|v| {
            c.in_range("start.roll_rate_deg_s", v, ROLL_RATE_DEG_S.0, ROLL_RATE_DEG_S.1);
            v.to_radians()
        })
        .unwrap_or(DEFAULT_ROLL_RATE);
    let lateral_velocity = sb.and_then(|s| s.lateral_velocity_m_s).unwrap_or(0.0);
    c.in_range("start.lateral_velocity_m_s", lateral_velocity, -50.0, 50.0);
    let vertical_velocity = sb.and_then(|s| s.vertical_velocity_m_s).unwrap_or(0.0);
    c.in_range("start.vertical_velocity_m_s", vertical_velocity, -50.0, 50.0);
    let default_edge = if kind == TerrainKind::Bank {
        DEFAULT_EDGE_DISTANCE
    } else {
        0.0
    };
    let edge_distance = sb.and_then(|s| s.edge_distance_m).unwrap_or(default_edge);
    c.in_range("start.edge_distance_m", edge_distance, -5.0, 10.0);
    if attitude != Attitude::State {
        if let Some(s) = sb {
            if s.cog_m.is_some() || s.roll_deg.is_some() {
                c.push(
                    "start.cog_m / start.roll_deg",
                    "(given)",
                    "apply only to attitude = \"state\"",
                );
            }
        }
    }
    if attitude != Attitude::Tipping && attitude != Attitude::State && vertical_velocity != 0.0 {
        c.push(
            "start.vertical_velocity_m_s",
            vertical_velocity,
            "applies only to attitude = \"state\"",
        );
    }
    match attitude {
        Attitude::Tipping => Start::Tipping {
            edge_distance,
            roll_rate,
            lateral_velocity,
        },
        Attitude::Upright => Start::Upright {
            edge_distance,
            roll_rate,
            lateral_velocity,
        },
        Attitude::State => {
            let cog = sb.and_then(|s| s.cog_m);
            let roll = sb.and_then(|s| s.roll_deg);
            if cog.is_none() {
                c.push("start.cog_m", "(missing)", "attitude = \"state\" needs cog_m = [x, z]");
            }
            if roll.is_none() {
                c.push("start.roll_deg", "(missing)", "attitude = \"state\" needs roll_deg");
            }
            let cog = cog.unwrap_or([0.0, 1.0]);
            c.finite_vec("start.cog_m", &cog);
            let roll = roll.unwrap_or(0.0);
            c.in_range("start.roll_deg", roll, -360.0, 720.0);
            Start::State {
                position: Vector2::new(cog[0], cog[1]),
                roll: roll.to_radians(),
                velocity: Vector2::new(lateral_velocity, vertical_velocity),
                roll_rate,
            }
        }
    }
}

/// `duration_s`, `[integration]` and `[impulse_model]`.
fn settings(c: &mut Checker, f: &ScenarioFile) -> (SimulationSettings, ImpulseSettings) {
    let mut settings = SimulationSettings::default();
    if let Some(d) = f.duration_s {
        c.in_range("duration_s", d, DURATION_S.0, DURATION_S.1);
        settings.duration = d;
    }
    if let Some(ib) = &f.integration {
        if let Some(h) = ib.step_before_impact_s {
            c.in_range("integration.step_before_impact_s", h, STEP_S.0, STEP_S.1);
            settings.step_before_impact = h;
        }
        if let Some(h) = ib.step_after_impact_s {
            c.in_range("integration.step_after_impact_s", h, STEP_S.0, STEP_S.1);
            settings.step_after_impact = h;
        }
        if let Some(o) = ib.output_interval_s {
            c.in_range("integration.output_interval_s", o, 1e-4, 10.0);
            settings.output_interval = Some(o);
        }
        match ib.step_control.as_deref() {
            None | Some("adaptive") => {}
            Some("fixed") => settings.step_control = StepControl::Fixed,
            Some(other) => c.push(
                "integration.step_control",
                format!("{other:?}"),
                "must be one of adaptive, fixed",
            ),
        }
    }
    let mut imp = ImpulseSettings::default();
    if let Some(b) = &f.impulse_model {
        if let Some(e) = b.restitution {
            c.in_range("impulse_model.restitution", e, RESTITUTION.0, RESTITUTION.1);
            imp.restitution = e;
        }
        if let Some(h) = b.step_s {
            c.in_range("impulse_model.step_s", h, STEP_S.0, STEP_S.1);
            imp.step = h;
        }
    }
    (settings, imp)
}

/// The scenario's name when the file gives none.
fn default_name(terrain: &TerrainSpec) -> String {
    match terrain {
        TerrainSpec::Bank { profile, .. } => format!(
            "bank {:.2} m, face {:.0}° from vertical",
            profile.height,
            profile.face_from_vertical.to_degrees()
        ),
        TerrainSpec::Slope { slope, .. } => format!("uniform slope {:.1}°", slope.to_degrees()),
        TerrainSpec::Profile(t) => t.name.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parse_bank_file() {
        let text = r#"
schema = "overturn.impact-scenario.v1"
name = "b"
[terrain]
kind = "bank"
bank_height_m = 2.5
face_from_vertical_deg = 30.0
soil = "clay"
[soils.clay]
deflection_m_force_n = [[0.01, 10000.0], [0.1, 50000.0]]
friction = 0.5
tyre_friction = 0.6
[start]
roll_rate_deg_s = 10.0
"#;
        let s = ImpactScenario::from_toml_str(text, "s.toml").unwrap();
        match &s.terrain {
            TerrainSpec::Bank { profile, soil } => {
                assert!((profile.height - 2.5).abs() < 1e-12);
                assert_eq!(soil.name, "clay");
            }
            _ => panic!("not a bank"),
        }
        assert!(matches!(s.start, Start::Tipping { roll_rate, .. } if (roll_rate - 10f64.to_radians()).abs() < 1e-12));
    }

    #[test]
    fn bad_values_are_named() {
        let e = ImpactScenario::from_toml_str(
            "schema = \"overturn.impact-scenario.v1\"\n[terrain]\nkind = \"bank\"\nbank_height_m = -1.0\nsoil = \"mud\"\n",
            "s.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("terrain.bank_height_m") && e.contains("-1"), "{e}");
        assert!(
            e.contains("terrain.soil") && e.contains("mud") && e.contains("firm"),
            "{e}"
        );
        let e = ImpactScenario::from_toml_str(
            "schema = \"overturn.impact-scenario.v1\"\n[terrain]\nkind = \"slope\"\nheight_m = 3.0\n",
            "s.toml",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("unknown key"), "{e}");
    }

    #[test]
    fn the_step_control_is_adaptive_unless_fixed_is_asked() {
        let file = |extra: &str| {
            format!("schema = \"overturn.impact-scenario.v1\"\n[terrain]\nkind = \"bank\"\n[integration]\n{extra}\n")
        };
        let s = ImpactScenario::from_toml_str(&file(""), "s.toml").unwrap();
        assert_eq!(s.settings.step_control, StepControl::adaptive());
        let s = ImpactScenario::from_toml_str(&file("step_control = \"fixed\""), "s.toml").unwrap();
        assert_eq!(s.settings.step_control, StepControl::Fixed);
        let e = ImpactScenario::from_toml_str(&file("step_control = \"rk45\""), "s.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("integration.step_control") && e.contains("rk45") && e.contains("adaptive, fixed"),
            "{e}"
        );
    }
}
