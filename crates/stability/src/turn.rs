//! Lateral overturn in a steady turn (docs/methods.md §5; Yang et al. 2024, eqs 4–5).
//!
//! A tractor turning at speed `u` on radius `R` carries `m u²/R` at its CoG.
//! In the quasi-static picture this d'Alembert force tilts the effective
//! gravity, so the turn is the general method of §2.2 b along a path in tilt
//! space: on level ground `τ = (0, ∓a/g)`, on a slope `τ = τ_slope + (0,
//! ∓a/(g cos θ))`. The same support-polygon and pivot logic as the static
//! analysis then gives the lateral acceleration at which the inner wheels lift
//! and the tractor overturns, for any tractor. The closed form of Yang et al. 2024
//! eq 5, `m (u²/R) cos γ z = W A`, is given beside it for a rigid four-wheel
//! tractor.

use nalgebra::Vector2;
use overturn_model::{Side, Tractor};

use crate::general::{GeneralModel, GeneralOptions, TiltPath};
use crate::StabilityError;

/// Direction of the turn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TurnDirection {
    /// Turning left (centre on +y): overturns to the right.
    Left,
    /// Turning right (centre on −y): overturns to the left.
    Right,
}

impl TurnDirection {
    /// Both directions, left first.
    pub const BOTH: [TurnDirection; 2] = [TurnDirection::Left, TurnDirection::Right];

    /// Sign of y of the turn centre.
    pub fn sign(self) -> f64 {
        match self {
            TurnDirection::Left => 1.0,
            TurnDirection::Right => -1.0,
        }
    }

    /// The side of the turn centre: the inner side.
    pub fn centre_side(self) -> Side {
        match self {
            TurnDirection::Left => Side::Left,
            TurnDirection::Right => Side::Right,
        }
    }

    /// `"left"` or `"right"`.
    pub fn name(self) -> &'static str {
        match self {
            TurnDirection::Left => "left",
            TurnDirection::Right => "right",
        }
    }
}

/// A slope on which the turn is made.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlopeState {
    /// Inclination θ, rad.
    /// Domain key `turn.slope`.
    pub slope: f64,
    /// Heading β, rad (docs/conventions.md).
    /// Domain key `turn.heading`.
    pub heading: f64,
}

/// The turning analysis for one direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnResult {
    /// Direction of the turn.
    pub direction: TurnDirection,
    /// `false` when the tractor cannot stand on the slope even without turning
    /// (the critical acceleration is then 0).
    pub stands: bool,
    /// Lateral acceleration at which the tractor overturns, m/s² (`None`: not below the search limit).
    pub critical_lateral_accel: Option<f64>,
    /// Lateral acceleration at which the first wheel (or track) on the inner
    /// side of the turn unloads, m/s².
    pub inner_lift_lateral_accel: Option<f64>,
    /// Closed form of Yang et al. 2024, eq 5 for a rigid four-wheel tractor on level
    /// ground (tipping about the outer front–outer rear contact line), m/s².
    pub closed_form_lateral_accel: Option<f64>,
    /// `true` when the turn is toward the upslope side (on a slope).
    pub uphill: Option<bool>,
}

impl TurnResult {
    /// Critical speed on a turning radius `r` (of the CoG), m/s.
    pub fn critical_speed(&self, r: f64) -> Option<f64> {
        self.critical_lateral_accel.map(|a| (a * r).sqrt())
    }
}

/// Largest lateral acceleration searched, in g.
const MAX_ACCEL_G: f64 = 10.0;

fn path(direction: TurnDirection, slope: Option<SlopeState>) -> TiltPath {
    let (tau0, cos_theta) = match slope {
        Some(s) => (
            Vector2::new(-s.heading.sin(), -s.heading.cos()) * s.slope.tan(),
            s.slope.cos(),
        ),
        None => (Vector2::zeros(), 1.0),
    };
    TiltPath {
        tau0,
        // The centrifugal force points away from the turn centre.
        dir: Vector2::new(0.0, -direction.sign() / cos_theta),
        s_max: MAX_ACCEL_G,
    }
}

/// Analyse a turn in one direction, on level ground or on a slope, under the
/// gravity of `options` (which also sets the contact loads under compliance).
pub fn analyse(
    t: &Tractor,
    direction: TurnDirection,
    slope: Option<SlopeState>,
    options: &GeneralOptions,
) -> Result<TurnResult, StabilityError> {
    let gravity = options.gravity;
    crate::check_gravity(gravity)?;
    if let Some(s) = slope {
        if !(s.slope >= 0.0 && s.slope < std::f64::consts::FRAC_PI_2) {
            return Err(StabilityError::option(
                "turn.slope",
                s.slope,
                format!("must lie in [0 rad, {} rad)", std::f64::consts::FRAC_PI_2),
            ));
        }
        if !s.heading.is_finite() {
            return Err(StabilityError::option(
                "turn.heading",
                s.heading,
                "must be a finite angle",
            ));
        }
    }
    let model = GeneralModel::new(t, *options)?;
    let p = path(direction, slope);
    let ev = model.events(&p);
    // Upslope side: opposite to the in-plane gravity; the turn centre on that
    // side. Facing up or down the slope (no lateral component) a turn is neither.
    let uphill = slope
        .filter(|s| p.tau0.y.abs() > 1e-9 * s.slope.tan())
        .map(|_| p.tau0.y * direction.sign() < 0.0);
    // The inner side is the side of the turn centre; its first group to lift.
    let inner = (0..model.group_labels().len())
        .filter(|&g| model.group_side_end(g).0 == direction.centre_side())
        .filter_map(|g| ev.group_lift[g])
        .reduce(f64::min);
    Ok(TurnResult {
        direction,
        stands: ev.overturn.is_none_or(|s| s > 0.0),
        critical_lateral_accel: ev.overturn.map(|s| s * gravity),
        inner_lift_lateral_accel: inner.map(|s| s * gravity),
        closed_form_lateral_accel: if slope.is_none_or(|s| s.slope == 0.0) {
            closed_form(t, direction, gravity)
        } else {
            None
        },
        uphill,
    })
}

/// Critical lateral acceleration (overturn) on level ground, m/s².
pub fn critical_lateral_acceleration(
    t: &Tractor,
    direction: TurnDirection,
    gravity: f64,
) -> Result<f64, StabilityError> {
    let options = GeneralOptions {
        gravity,
        ..GeneralOptions::default()
    };
    analyse(t, direction, None, &options)?
        .critical_lateral_accel
        .ok_or_else(|| StabilityError::Numerical(format!("no overturn below {MAX_ACCEL_G} g of lateral acceleration")))
}

/// Yang et al. 2024, eq 5 for a rigid four-wheel tractor: `a = g A / (z cos γ)` with
/// `A` the horizontal distance from the CoG to the outer front–outer rear
/// contact line and `tan γ = y₁/L` its skew (`y₁` the difference of the half
/// tracks). `None` for tracked tractors and pivoting front axles.
pub fn closed_form(t: &Tractor, direction: TurnDirection, gravity: f64) -> Option<f64> {
    let w = t.wheels()?;
    if t.front_axle.is_some() {
        return None;
    }
    let outer = -direction.sign();
    let rear = Vector2::new(0.0, outer * 0.5 * w.rear_track);
    let front = Vector2::new(w.wheelbase, outer * 0.5 * w.front_track);
    let e = front - rear;
    let g = Vector2::new(t.cog.x, t.cog.y);
    let a_dist = ((g - rear).x * e.y - (g - rear).y * e.x).abs() / e.norm();
    let y1 = 0.5 * (w.rear_track - w.front_track);
    let gamma = (y1 / w.wheelbase).atan();
    Some(gravity * a_dist / (t.cog.z * gamma.cos()))
}
