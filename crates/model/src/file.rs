//! The `overturn.tractor.v1` file format, exactly as written in TOML.
//!
//! These structs mirror the file one to one (units in the key names, angles in
//! degrees); [`crate::Tractor::from_file`] validates them and converts to SI
//! units and radians once. Unknown keys are an error everywhere.

use serde::Deserialize;

/// The schema tag every tractor file must carry.
pub const TRACTOR_SCHEMA: &str = "overturn.tractor.v1";

/// Running gear of the tractor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TractorKind {
    /// Four wheels; optional pivoting front axle.
    Wheeled,
    /// Two tracks.
    Tracked,
}

/// A whole tractor file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TractorFile {
    /// Must be `overturn.tractor.v1`.
    pub schema: String,
    /// Name shown in every output.
    pub name: String,
    /// `wheeled` or `tracked`.
    pub kind: TractorKind,
    /// Where the numbers come from (free text).
    #[serde(default)]
    pub source: Option<String>,
    /// Total mass, centre of gravity, optional inertia.
    pub mass: MassBlock,
    /// Overall dimensions.
    pub envelope: EnvelopeBlock,
    /// Wheels (`kind = "wheeled"`).
    #[serde(default)]
    pub wheels: Option<WheelsBlock>,
    /// Tracks (`kind = "tracked"`).
    #[serde(default)]
    pub tracks: Option<TracksBlock>,
    /// Pivoting (oscillating) front axle; absent = rigid front axle.
    #[serde(default)]
    pub front_axle: Option<FrontAxleBlock>,
    /// The tractor built from parts (`[[parts]]`), for inertia and ballast.
    #[serde(default)]
    pub parts: Vec<PartBlock>,
    /// Published or measured results to compare against.
    #[serde(default)]
    pub measured: Option<MeasuredBlock>,
    /// Roll-plane contact points and their force–deflection characteristics.
    #[serde(default)]
    pub rollplane: Option<crate::rollplane::RollPlaneBlock>,
    /// Implements, ballast and payloads carried (`[[load]]`); absent: the bare tractor.
    #[serde(default, rename = "load")]
    pub loads: Vec<LoadBlock>,
    /// Vertical loads on the hitch or drawbar (`[[hitch_load]]`), e.g. a trailer's.
    #[serde(default, rename = "hitch_load")]
    pub hitch_loads: Vec<HitchLoadBlock>,
    /// The file describes a 1:n scale model of a full-size tractor; absent: full size.
    #[serde(default)]
    pub scale_model: Option<ScaleModelBlock>,
}

/// `[scale_model]`: the tractor of this file is a 1:`ratio` scale model (a
/// miniature built for tilt-table tests). Its own numbers stay those of the
/// model; what is given at full size — the impact presets, the OECD side
/// energy — is scaled to it by Froude similarity (docs/methods.md §7).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScaleModelBlock {
    /// Scale denominator n, 1 to 1000: the model is 1:n (11 for a 1:11 model).
    pub ratio: f64,
}

impl TractorFile {
    /// The file with its top-level key `key` read from `value` instead: what
    /// parsing the whole file with that entry replaced gives, since each
    /// top-level entry is read on its own (a study edits a few blocks of a
    /// file and reads only those again). `None` where `key` is not one of the
    /// file's keys; an error as the entry's own parse gives it.
    pub fn with_entry(self, key: &str, value: toml::Value) -> Option<Result<TractorFile, toml::de::Error>> {
        fn read<T: serde::de::DeserializeOwned>(v: toml::Value, field: &mut T) -> Result<(), toml::de::Error> {
            *field = T::deserialize(v)?;
            Ok(())
        }
        let mut f = self;
        let r = match key {
            "schema" => read(value, &mut f.schema),
            "name" => read(value, &mut f.name),
            "kind" => read(value, &mut f.kind),
            "source" => read(value, &mut f.source),
            "mass" => read(value, &mut f.mass),
            "envelope" => read(value, &mut f.envelope),
            "wheels" => read(value, &mut f.wheels),
            "tracks" => read(value, &mut f.tracks),
            "front_axle" => read(value, &mut f.front_axle),
            "parts" => read(value, &mut f.parts),
            "measured" => read(value, &mut f.measured),
            "rollplane" => read(value, &mut f.rollplane),
            "load" => read(value, &mut f.loads),
            "hitch_load" => read(value, &mut f.hitch_loads),
            "scale_model" => read(value, &mut f.scale_model),
            _ => return None,
        };
        Some(r.map(|()| f))
    }
}

/// The schema tag of a configuration file.
pub const CONFIGURATION_SCHEMA: &str = "overturn.configuration.v1";

/// A whole configuration file (`overturn.configuration.v1`): a tractor file
/// and the loads it carries.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfigurationFile {
    /// Must be `overturn.configuration.v1`.
    pub schema: String,
    /// Name shown in every output.
    pub name: String,
    /// The tractor file, relative to the configuration file.
    pub tractor: String,
    /// Free text.
    #[serde(default)]
    pub source: Option<String>,
    /// The loads (`[[load]]`), added to any the tractor file has.
    #[serde(default, rename = "load")]
    pub loads: Vec<LoadBlock>,
    /// Vertical hitch loads (`[[hitch_load]]`).
    #[serde(default, rename = "hitch_load")]
    pub hitch_loads: Vec<HitchLoadBlock>,
}

/// What a load is (the ballast rules tell front from rear implements and ballast).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LoadKind {
    /// On the rear three-point hitch (mower, plough, sprayer).
    RearImplement,
    /// On the front hitch or a front loader.
    FrontImplement,
    /// Front weights.
    FrontBallast,
    /// Rear weights (on the hitch or the chassis).
    RearBallast,
    /// Wheel weights or liquid ballast in the tyres.
    WheelBallast,
    /// Tank contents, a load on the tractor.
    Payload,
    /// The driver.
    Operator,
}

impl LoadKind {
    /// The name in files and outputs.
    pub fn name(self) -> &'static str {
        match self {
            LoadKind::RearImplement => "rear_implement",
            LoadKind::FrontImplement => "front_implement",
            LoadKind::FrontBallast => "front_ballast",
            LoadKind::RearBallast => "rear_ballast",
            LoadKind::WheelBallast => "wheel_ballast",
            LoadKind::Payload => "payload",
            LoadKind::Operator => "operator",
        }
    }
}

/// Which body of the model carries a load.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Carrier {
    /// The chassis (the whole tractor when the front axle is rigid).
    RearBody,
    /// The pivoting front axle (the chassis when the front axle is rigid).
    FrontAxle,
    /// The rear wheels: turns with them (wheel weights, liquid ballast).
    RearWheels,
}

impl Carrier {
    /// The name in files and outputs.
    pub fn name(self) -> &'static str {
        match self {
            Carrier::RearBody => "rear_body",
            Carrier::FrontAxle => "front_axle",
            Carrier::RearWheels => "rear_wheels",
        }
    }
}

/// One `[[load]]` entry.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadBlock {
    /// Name, unique in the configuration (`--position NAME=POSITION` uses it).
    pub name: String,
    /// What the load is.
    pub kind: LoadKind,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Centre of gravity in tractor axes, m (used when no position is chosen).
    #[serde(deserialize_with = "crate::exact::array")]
    pub cog_m: [f64; 3],
    /// Principal moments `[Ixx, Iyy, Izz]` about the load's own CoG, along the
    /// tractor axes, kg·m². Absent: a box of `size_m`, or a point mass.
    #[serde(default, deserialize_with = "crate::exact::moments")]
    pub inertia_kg_m2: Option<[f64; 3]>,
    /// Overall size `[x, y, z]`, m: the envelope check's allowance and, without
    /// `inertia_kg_m2`, the inertia of a uniform box.
    #[serde(default, deserialize_with = "crate::exact::option")]
    pub size_m: Option<[f64; 3]>,
    /// The body that carries it.
    pub carried_by: Carrier,
    /// Named positions, each with its own CoG, m (a loader's `lowered` and
    /// `raised`, a hitch's `work` and `transport`).
    #[serde(default, deserialize_with = "crate::exact::map")]
    pub positions: std::collections::BTreeMap<String, [f64; 3]>,
    /// The position used unless the command line chooses another. Default: `cog_m`.
    #[serde(default)]
    pub position: Option<String>,
}

/// One `[[hitch_load]]` entry: a vertical force on the tractor at a point.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HitchLoadBlock {
    /// Name, unique in the configuration.
    pub name: String,
    /// Where the force acts (hitch or drawbar point), tractor axes, m.
    #[serde(deserialize_with = "crate::exact::array")]
    pub point_m: [f64; 3],
    /// The vertical force, downwards, N.
    pub force_n: f64,
}

/// `[mass]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MassBlock {
    /// Total mass, kg.
    pub total_kg: f64,
    /// Centre of gravity `[x forward, y left, z up]` in vehicle axes, m.
    /// May be left out when the axle loads and `cog_height_m` are given.
    #[serde(default, deserialize_with = "crate::exact::option")]
    pub cog_m: Option<[f64; 3]>,
    /// Static front axle load on level ground, kg (as published); with
    /// `rear_axle_load_kg` it gives the CoG's x.
    #[serde(default)]
    pub front_axle_load_kg: Option<f64>,
    /// Static rear axle load on level ground, kg (as published).
    #[serde(default)]
    pub rear_axle_load_kg: Option<f64>,
    /// CoG height, m, when `cog_m` is left out.
    #[serde(default)]
    pub cog_height_m: Option<f64>,
    /// CoG lateral offset (y, left positive), m, when `cog_m` is left out. Default 0.
    #[serde(default)]
    pub cog_lateral_m: Option<f64>,
    /// Permissible total mass, kg (a configuration above it is flagged).
    #[serde(default)]
    pub permissible_total_kg: Option<f64>,
    /// Permissible front axle load, kg.
    #[serde(default)]
    pub permissible_front_axle_load_kg: Option<f64>,
    /// Permissible rear axle load, kg.
    #[serde(default)]
    pub permissible_rear_axle_load_kg: Option<f64>,
    /// Principal moments `[Ixx, Iyy, Izz]` about the CoG, kg·m². Absent: estimated.
    #[serde(default, deserialize_with = "crate::exact::moments")]
    pub inertia_kg_m2: Option<[f64; 3]>,
    /// Products of inertia `[Ixy, Ixz, Iyz] = [∫xy dm, ∫xz dm, ∫yz dm]` about the
    /// CoG, kg·m² (the inertia tensor holds their negatives off the diagonal). Default 0.
    #[serde(default, deserialize_with = "crate::exact::option")]
    pub inertia_products_kg_m2: Option<[f64; 3]>,
}

/// `[envelope]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvelopeBlock {
    /// Overall length, m.
    pub length_m: f64,
    /// Overall width, m (the envelope is centred on y = 0).
    pub width_m: f64,
    /// Overall height above the ground, m.
    pub height_m: f64,
    /// Distance from the rearmost point of the tractor forward to the origin, m.
    /// Default: the rear tyre radius (wheeled), or half the length not covered by
    /// the track ground contact (tracked).
    #[serde(default)]
    pub rear_overhang_m: Option<f64>,
}

/// `[wheels]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WheelsBlock {
    /// Distance between the axles, m.
    pub wheelbase_m: f64,
    /// Front track, centre to centre of the tyres, m.
    pub front_track_m: f64,
    /// Rear track, centre to centre of the tyres, m.
    pub rear_track_m: f64,
    /// Front tyre.
    pub front_tyre: TyreBlock,
    /// Rear tyre.
    pub rear_tyre: TyreBlock,
    /// Mass of both rear wheels together, kg (used by the backward-rollover
    /// analysis, where the body pitches about the rear axle). Default 0: the
    /// whole tractor pitches.
    #[serde(default)]
    pub rear_wheels_mass_kg: Option<f64>,
    /// Steering lock of the inner front wheel, degrees (0 to 90, exclusive). Default 35.
    #[serde(default)]
    pub max_steer_angle_deg: Option<f64>,
}

/// A tyre (inline table inside `[wheels]`).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TyreBlock {
    /// Unloaded radius, m.
    pub radius_m: f64,
    /// Section width, m.
    pub width_m: f64,
    /// Radial stiffness of one tyre, N/m.
    #[serde(default)]
    pub vertical_stiffness_n_per_m: Option<f64>,
    /// Radial damping of one tyre, N·s/m.
    #[serde(default)]
    pub vertical_damping_n_s_per_m: Option<f64>,
    /// Lateral stiffness of one tyre at the contact, N/m.
    #[serde(default)]
    pub lateral_stiffness_n_per_m: Option<f64>,
    /// Tyre–ground friction coefficient (at most 3).
    #[serde(default)]
    pub friction: Option<f64>,
    /// Cornering stiffness as lateral force per unit load per radian of slip, 1/rad.
    #[serde(default)]
    pub cornering_stiffness_per_rad: Option<f64>,
    /// Rolling radius, m (default: the unloaded radius).
    #[serde(default)]
    pub rolling_radius_m: Option<f64>,
    /// Load capacity of one tyre, kg (at `load_capacity_speed_km_h`).
    #[serde(default)]
    pub load_capacity_kg: Option<f64>,
    /// The speed the load capacity is rated at, km/h.
    #[serde(default)]
    pub load_capacity_speed_km_h: Option<f64>,
}

/// `[tracks]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TracksBlock {
    /// Track gauge, centre to centre of the tracks, m.
    pub gauge_m: f64,
    /// Length of the ground contact of each track, m (origin at its rear end).
    pub contact_length_m: f64,
    /// Width of the track shoes, m.
    pub shoe_width_m: f64,
    /// Height of the sprocket axle above the ground, m.
    pub sprocket_height_m: f64,
    /// Height of the idler axle above the ground, m.
    pub idler_height_m: f64,
    /// Normal stiffness of the track–ground contact per unit track length, N/m per m.
    #[serde(default)]
    pub stiffness_n_per_m2: Option<f64>,
    /// Normal damping per unit track length, N·s/m per m.
    #[serde(default)]
    pub damping_n_s_per_m2: Option<f64>,
    /// Track–ground friction coefficient (at most 3).
    #[serde(default)]
    pub friction: Option<f64>,
}

/// `[front_axle]`: a pivoting (oscillating) front axle.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrontAxleBlock {
    /// Height of the pivot axis above the ground, m.
    pub pivot_height_m: f64,
    /// Oscillation limit (stop) angle each way, degrees (0 to 45).
    pub oscillation_limit_deg: f64,
    /// Mass of the axle with its wheels (the front body), kg.
    pub mass_kg: f64,
    /// Centre of gravity of the front body, m.
    #[serde(deserialize_with = "crate::exact::array")]
    pub cog_m: [f64; 3],
    /// Longitudinal position of the pivot, m. Default: the wheelbase.
    #[serde(default)]
    pub pivot_x_m: Option<f64>,
}

/// Shape of a part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PartShape {
    /// Solid box with edges along the vehicle axes (`size_m`).
    Box,
    /// Solid cylinder (`radius_m`, `length_m`, `axis`).
    Cylinder,
    /// Solid sphere (`radius_m`).
    Sphere,
    /// Point mass (`mass_kg` required).
    Point,
}

/// Axis of a cylinder part.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PartAxis {
    /// Longitudinal.
    X,
    /// Lateral (wheels).
    Y,
    /// Vertical.
    Z,
}

/// One `[[parts]]` entry.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartBlock {
    /// Name of the part.
    pub name: String,
    /// `box`, `cylinder`, `sphere` or `point`.
    pub shape: PartShape,
    /// Centre of the part in vehicle axes, m. For the solved ballast part this is
    /// an output and may be omitted.
    #[serde(default, deserialize_with = "crate::exact::option")]
    pub centre_m: Option<[f64; 3]>,
    /// Box edge lengths `[x, y, z]`, m.
    #[serde(default, deserialize_with = "crate::exact::option")]
    pub size_m: Option<[f64; 3]>,
    /// Cylinder or sphere radius, m.
    #[serde(default)]
    pub radius_m: Option<f64>,
    /// Cylinder length, m.
    #[serde(default)]
    pub length_m: Option<f64>,
    /// Cylinder axis (`x`, `y` or `z`).
    #[serde(default)]
    pub axis: Option<PartAxis>,
    /// Mass, kg (or give a material or density).
    #[serde(default)]
    pub mass_kg: Option<f64>,
    /// Named material: `steel`, `alloy_steel`, `stainless_steel`, `cast_iron`, `aluminium`,
    /// `aluminium_alloy`, `rubber`, `pla`, `abs`, `petg`, `wood`, `water` or `lead`.
    #[serde(default)]
    pub material: Option<String>,
    /// Density, kg/m³ (instead of a named material).
    #[serde(default)]
    pub density_kg_m3: Option<f64>,
    /// Solid fraction, 0–1 (3D-printing infill). Default 1.
    #[serde(default)]
    pub infill: Option<f64>,
    /// This part is the ballast: its mass and centre are solved so that the
    /// totals match `[mass]`. At most one part may be the ballast.
    #[serde(default)]
    pub ballast: bool,
}

/// `[measured]`: published or measured results, for model-versus-measurement tables.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeasuredBlock {
    /// Static sidelong falling angle (tilt-table overturn), degrees.
    #[serde(default)]
    pub static_sidelong_falling_angle_deg: Option<f64>,
    /// Standard deviation of the repeated falling-angle measurements, degrees.
    #[serde(default)]
    pub static_sidelong_falling_angle_std_deg: Option<f64>,
    /// The side the table fell to in the measurement (`right` or `left`); default: the lower prediction is compared.
    #[serde(default)]
    pub falling_side: Option<Side>,
    /// Slope at which the upslope rear wheel lifted, degrees.
    #[serde(default)]
    pub upslope_rear_lift_angle_deg: Option<f64>,
    /// Slope at which the upslope front wheel lifted, degrees.
    #[serde(default)]
    pub upslope_front_lift_angle_deg: Option<f64>,
    /// Fraction of the weight on the front axle (0–1).
    #[serde(default)]
    pub front_axle_load_fraction: Option<f64>,
    /// Load on the front axle, N.
    #[serde(default)]
    pub front_axle_load_n: Option<f64>,
    /// Load on the rear axle, N.
    #[serde(default)]
    pub rear_axle_load_n: Option<f64>,
    /// Minimum turning radius, m.
    #[serde(default)]
    pub minimum_turning_radius_m: Option<f64>,
    /// Falling angle obtained by the source's own simulation, degrees.
    #[serde(default)]
    pub reference_simulation_falling_angle_deg: Option<f64>,
    /// Minimum turning radius obtained by the source's own simulation, m.
    #[serde(default)]
    pub reference_simulation_turning_radius_m: Option<f64>,
    /// Free text about the measurements.
    #[serde(default)]
    pub note: Option<String>,
}

/// A side of the tractor, or the side the slope falls to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    /// −y.
    Right,
    /// +y.
    Left,
}

impl Side {
    /// Both sides, right first (the order of every output).
    pub const BOTH: [Side; 2] = [Side::Right, Side::Left];

    /// Sign of y on this side: −1 for right, +1 for left.
    pub fn sign(self) -> f64 {
        match self {
            Side::Right => -1.0,
            Side::Left => 1.0,
        }
    }

    /// The other side.
    pub fn other(self) -> Side {
        match self {
            Side::Right => Side::Left,
            Side::Left => Side::Right,
        }
    }

    /// `"right"` or `"left"`.
    pub fn name(self) -> &'static str {
        match self {
            Side::Right => "right",
            Side::Left => "left",
        }
    }
}
