//! Roll-plane overturn and impact model (docs/methods.md §10, after Chisholm 1979).
//!
//! The tractor is a rigid body in the vertical plane across its direction of
//! travel — lateral position, vertical position and roll angle — touching the
//! ground at about ten points around its periphery (ROPS top corners, tyre
//! treads, tyre shoulders, rim flanges). Each point deflects in the body's
//! lateral and vertical directions along piecewise-linear force–deflection
//! characteristics with plastic memory and damping; the ground under it
//! deflects along its soil's characteristic; friction follows sliding
//! velocity (or, for a rolling tyre, slip angle with a relaxation length).
//! At every step each point's force is found from equilibrium and
//! compatibility in flexibility form (Chisholm 1979, eqs 9–14, 21–22), so rigid parts
//! have flexibility 0 and are handled exactly. A second-order Adams–Bashforth
//! integrator with variable step advances the body; the energy balance is
//! kept every step.
//!
//! The classical plastic-impulse model ([`impulse`]) runs on the same
//! tractor and terrain for comparison.
//!
//! Axes: ground X horizontal, positive in the direction the tractor rolls,
//! Z up; body axes `a` (lateral, towards the side the tractor rolls to) and
//! `b` (up through the tractor), both from the centre of gravity; the roll
//! angle θ is positive as the tractor rolls towards +X (0 upright, π inverted).
//!
//! ```
//! use overturn_rollplane::{ImpactScenario, RollPlaneModel};
//! use overturn_model::{Side, Tractor};
//! let text = include_str!("../../../examples/reference_4wd.toml");
//! let tractor = Tractor::from_toml_str(text, "reference_4wd.toml").unwrap();
//! let mut scenario = ImpactScenario::bank(3.0, 20f64.to_radians());
//! scenario.settings.duration = 0.3; // a short run for the example
//! let model = RollPlaneModel::from_tractor(&tractor, scenario.side);
//! let run = scenario.run(&model).unwrap();
//! assert!(run.outcome.energy.error_fraction.unwrap_or(0.0) < 0.01);
//! assert_eq!(model.points.len(), 12);
//! assert_eq!(model.side, Side::Right);
//! ```

pub mod characteristic;
mod file;
pub mod friction;
pub mod impulse;
pub mod scenario;
pub mod simulate;
pub mod terrain;

use nalgebra::Vector2;
use overturn_model::rollplane::{Compression, PointKind, RollPlaneData};
use overturn_model::{ModelError, Side, Tractor};

pub use characteristic::{Characteristic, CharacteristicState, Line};
pub use file::ranges;
pub use friction::{limited_cubic, FrictionLaw};
pub use impulse::{ImpulseRun, ImpulseSettings};
pub use scenario::{ImpactScenario, Start, TerrainSpec};
pub use simulate::{
    simulate, EnergySummary, ImpactEndReason, ImpactEvent, ImpactEventKind, InitialState, PointResult, RollOutcome,
    RollPlaneRun, SimulationSettings, StepControl,
};
pub use terrain::{BankProfile, DeformableSoil, Segment, TerrainProfile};

/// Error of the roll-plane model: invalid input, or a numerical failure.
#[derive(Debug, Clone, thiserror::Error)]
pub enum RollPlaneError {
    /// A scenario or model value breaks a constraint.
    #[error("`{key}` = {value}: {constraint}")]
    Invalid {
        /// Key of the offending value.
        key: String,
        /// The value.
        value: String,
        /// The constraint, in words.
        constraint: String,
    },
    /// A scenario file could not be read.
    #[error("{0}")]
    Model(#[from] ModelError),
    /// The solution failed (a contact that cannot be solved, a state that is
    /// no longer finite).
    #[error("numerical failure at t = {time:.5} s: {what}")]
    Numerical {
        /// Simulated time, s.
        time: f64,
        /// What failed.
        what: String,
    },
}

/// A contact point in body axes.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactPointModel {
    /// Name, e.g. `rops-top-right`.
    pub name: String,
    /// Kind.
    pub kind: PointKind,
    /// Undeformed position `(a, b)` relative to the CoG in body axes, m.
    pub base: Vector2<f64>,
    /// Characteristic along the body's lateral axis `a`.
    pub lateral: Characteristic,
    /// +1 or −1: the sign of `a` in which the lateral characteristic compresses.
    pub lateral_sign: f64,
    /// Characteristic along the body's vertical axis `b`.
    pub vertical: Characteristic,
    /// +1 or −1: the sign of `b` in which the vertical characteristic compresses.
    pub vertical_sign: f64,
}

impl ContactPointModel {
    /// `true` for the ROPS top corners.
    pub fn is_rops(&self) -> bool {
        self.kind == PointKind::Rops
    }
}

/// Tyre side-force parameters of the roll-plane model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TyreSideForce {
    /// Cornering stiffness `(dμ/dψ)₀`, 1/rad. Default 5 (typical of tractor tyres).
    pub cornering_stiffness: f64,
    /// Relaxation length, m. Default: the rear tyre's rolling radius.
    pub relaxation_length: f64,
}

/// The tractor as a rigid body in the roll plane.
#[derive(Debug, Clone, PartialEq)]
pub struct RollPlaneModel {
    /// Tractor name.
    pub name: String,
    /// Mass, kg.
    pub mass: f64,
    /// Roll moment of inertia about the CoG (Ixx of the tractor), kg·m².
    pub roll_inertia: f64,
    /// `true` when the inertia is an estimate.
    pub inertia_estimated: bool,
    /// Where the inertia comes from, in words.
    pub inertia_source: String,
    /// Height of the CoG above the ground with the tractor upright, m.
    pub cog_height: f64,
    /// Side the tractor rolls to.
    pub side: Side,
    /// Contact points.
    pub points: Vec<ContactPointModel>,
    /// Tyre side force.
    pub tyre: TyreSideForce,
    /// Values that are defaults, in words.
    pub defaults: Vec<String>,
}

/// Sign of the compression direction for a point at body coordinate `c`.
fn compression_sign(c: f64, compression: Compression) -> f64 {
    let inward = if c > 0.0 { -1.0 } else { 1.0 };
    match compression {
        Compression::Inward => inward,
        Compression::Outward => -inward,
    }
}

impl RollPlaneModel {
    /// The roll-plane model of `t` rolling to `side`, with the roll-plane
    /// data of its `[rollplane]` block (defaults resolved, see
    /// [`RollPlaneData::resolve`]) and its roll inertia Ixx.
    pub fn from_tractor(t: &Tractor, side: Side) -> RollPlaneModel {
        let data = RollPlaneData::resolve(t);
        let mut defaults = data.defaults.clone();
        let s = side.sign();
        let points = data
            .points
            .iter()
            .map(|p| {
                let a = s * (p.position.x - t.cog.y);
                let b = p.position.y - t.cog.z;
                ContactPointModel {
                    name: p.name.clone(),
                    kind: p.kind,
                    base: Vector2::new(a, b),
                    lateral: Characteristic::new(&p.lateral),
                    lateral_sign: compression_sign(a, p.lateral.compression),
                    vertical: Characteristic::new(&p.vertical),
                    vertical_sign: compression_sign(b, p.vertical.compression),
                }
            })
            .collect();
        let (cornering, rolling_radius) = match t.wheels() {
            Some(w) => (w.rear_tyre.cornering_stiffness, w.rear_tyre.rolling_radius),
            None => (None, t.tracks().map(|k| k.sprocket_height).unwrap_or(0.5)),
        };
        let cornering_stiffness = cornering.unwrap_or_else(|| {
            defaults.push("tyre cornering stiffness not given: 5 per rad".into());
            5.0
        });
        defaults.push(format!(
            "tyre relaxation length: {rolling_radius:.3} m (the rear tyre's rolling radius)"
        ));
        if t.inertia_source.is_estimate() {
            defaults.push(format!(
                "roll inertia Ixx = {:.1} kg m2 {}",
                t.inertia[(0, 0)],
                t.inertia_source.describe()
            ));
        }
        RollPlaneModel {
            name: t.name.clone(),
            mass: t.mass,
            roll_inertia: t.inertia[(0, 0)],
            inertia_estimated: t.inertia_source.is_estimate(),
            inertia_source: t.inertia_source.describe().into(),
            cog_height: t.cog.z,
            side,
            points,
            tyre: TyreSideForce {
                cornering_stiffness,
                relaxation_length: rolling_radius,
            },
            defaults,
        }
    }

    /// Index of the outer tread edge on the side the tractor rolls to (largest `a`).
    pub fn fall_side_tyre(&self) -> Option<usize> {
        self.points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.kind == PointKind::Tyre)
            .max_by(|a, b| a.1.base.x.total_cmp(&b.1.base.x))
            .map(|(i, _)| i)
    }

    /// Index of the outer tread edge on the other side (smallest `a`).
    pub fn far_side_tyre(&self) -> Option<usize> {
        self.points
            .iter()
            .enumerate()
            .filter(|(_, p)| p.kind == PointKind::Tyre)
            .min_by(|a, b| a.1.base.x.total_cmp(&b.1.base.x))
            .map(|(i, _)| i)
    }

    /// The outline of the section for drawings and for the impulse model:
    /// every point's undeformed position in body axes.
    pub fn outline_points(&self) -> Vec<(usize, Vector2<f64>)> {
        self.points.iter().enumerate().map(|(i, p)| (i, p.base)).collect()
    }
}

/// Body axes `(e_a, e_b)` in ground axes for roll angle θ (positive towards +X).
pub fn body_axes(theta: f64) -> (Vector2<f64>, Vector2<f64>) {
    let (s, c) = theta.sin_cos();
    (Vector2::new(c, -s), Vector2::new(s, c))
}

/// Ground position of body point `p` for a CoG at `g` and roll θ.
pub fn to_ground(g: &Vector2<f64>, theta: f64, p: &Vector2<f64>) -> Vector2<f64> {
    let (ea, eb) = body_axes(theta);
    g + ea * p.x + eb * p.y
}

/// Velocity of the body point at offset `r` (ground axes) from the CoG for a
/// CoG velocity `v` and roll rate `omega` (positive towards +X).
pub fn point_velocity(v: &Vector2<f64>, omega: f64, r: &Vector2<f64>) -> Vector2<f64> {
    v + Vector2::new(omega * r.y, -omega * r.x)
}

/// Roll moment about the CoG (positive towards +X) of force `f` applied at offset `r`.
pub fn roll_moment(r: &Vector2<f64>, f: &Vector2<f64>) -> f64 {
    r.y * f.x - r.x * f.y
}
