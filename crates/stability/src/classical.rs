//! The classical closed forms for a tractor with a pivoting front axle on a
//! slope along the contour (docs/methods.md §3; Yang et al. 2024, eqs 1–3; Jang et al. 2022, eqs 1–7).
//!
//! With `d` the track, `L` the wheelbase, `h` the pivot height, the rear body
//! (mass `m_R` at `L₁` ahead of the rear axle, `A_Rx` to the downhill side,
//! `A_Ry` above the pivot height) and the front body (`m_F`, `A_Fx`, `A_Fy`):
//!
//! * upslope rear wheel lifts: `tan θ_R = [d_R (L − L₁) − 2 A_Rx L] / (2 [(h + A_Ry) L − h L₁])`
//! * upslope front wheel lifts: `tan θ_F = [m_R d_F L₁ + m_F (d_F − 2 A_Fx) L] / (2 [m_R h L₁ + m_F (h + A_Fy) L])`
//!
//! The rear track enters the rear-lift angle and the front track the
//! front-lift angle. The pivot is taken above the front axle (x = L), as the
//! formulas assume. Departure from the source: Yang et al. 2024, eq 1 prints
//! `(d/2 + A_Rx) cos θ`; with `A_Rx` measured to the downhill side (as in
//! eq 3) the consistent term is `(d/2 − A_Rx) cos θ`, which is used here so
//! that `F_R(θ_R) = 0`.

use nalgebra::Vector2;
use overturn_model::{Side, Tractor};

use crate::StabilityError;

/// The classical figures for one side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassicalSide {
    /// Side the slope falls to.
    pub side: Side,
    /// Upslope rear wheel lifts, rad.
    pub rear_lift: f64,
    /// Upslope front wheel lifts, rad.
    pub front_lift: f64,
    /// The slope at which the whole tractor's CoG passes over the outer edges
    /// of the downhill tyres ([`rigid_body_bound`]), rad.
    pub rigid_body_bound: f64,
    /// Static sidelong falling angle: the later of the two lifts, rad.
    pub falling_angle: f64,
}

/// The geometric inputs of the classical formulas, for one side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassicalInputs {
    /// Rear track, m.
    pub d_rear: f64,
    /// Front track, m.
    pub d_front: f64,
    /// Wheelbase, m.
    pub l: f64,
    /// Pivot height, m.
    pub h: f64,
    /// Rear body mass, kg.
    pub m_r: f64,
    /// Front body mass, kg.
    pub m_f: f64,
    /// Rear body CoG ahead of the rear axle, m.
    pub l1: f64,
    /// Rear body CoG toward the downhill side, m.
    pub a_rx: f64,
    /// Rear body CoG above the pivot height, m.
    pub a_ry: f64,
    /// Front body CoG toward the downhill side, m.
    pub a_fx: f64,
    /// Front body CoG above the pivot height, m.
    pub a_fy: f64,
}

impl ClassicalInputs {
    /// Inputs for the slope falling to `side`; `None` for a tractor without a
    /// pivoting front axle (the formulas do not apply).
    pub fn of(t: &Tractor, side: Side) -> Option<ClassicalInputs> {
        if not_applicable(t).is_some() {
            return None;
        }
        let w = t.wheels()?;
        let a = t.front_axle?;
        let r = t.rear_body();
        let down = side.sign();
        Some(ClassicalInputs {
            d_rear: w.rear_track,
            d_front: w.front_track,
            l: w.wheelbase,
            h: a.pivot.z,
            m_r: r.mass,
            m_f: a.mass,
            l1: r.cog.x,
            a_rx: down * r.cog.y,
            a_ry: r.cog.z - a.pivot.z,
            a_fx: down * a.cog.y,
            a_fy: a.cog.z - a.pivot.z,
        })
    }

    /// `θ_R`, rad.
    pub fn rear_lift(&self) -> f64 {
        let c = self;
        ((c.d_rear * (c.l - c.l1) - 2.0 * c.a_rx * c.l) / (2.0 * ((c.h + c.a_ry) * c.l - c.h * c.l1))).atan()
    }

    /// `θ_F`, rad.
    pub fn front_lift(&self) -> f64 {
        let c = self;
        ((c.m_r * c.d_front * c.l1 + c.m_f * (c.d_front - 2.0 * c.a_fx) * c.l)
            / (2.0 * (c.m_r * c.h * c.l1 + c.m_f * (c.h + c.a_fy) * c.l)))
            .atan()
    }

    /// Contact force of the upslope rear wheel at slope `theta` (Yang et al. 2024, eq 1), N.
    pub fn rear_force(&self, theta: f64, g: f64) -> f64 {
        let (s, co) = theta.sin_cos();
        self.rear_force_sin_cos(s, co, g)
    }

    /// [`ClassicalInputs::rear_force`] from the slope's sine and cosine.
    pub fn rear_force_sin_cos(&self, s: f64, co: f64, g: f64) -> f64 {
        let c = self;
        c.m_r * g / c.d_rear
            * ((c.l1 / c.l) * (c.h * s - 0.5 * c.d_rear * co) - (c.h + c.a_ry) * s + (0.5 * c.d_rear - c.a_rx) * co)
    }

    /// Contact force of the upslope front wheel at slope `theta` (Yang et al. 2024, eq 2), N.
    pub fn front_force(&self, theta: f64, g: f64) -> f64 {
        let (s, co) = theta.sin_cos();
        self.front_force_sin_cos(s, co, g)
    }

    /// [`ClassicalInputs::front_force`] from the slope's sine and cosine.
    pub fn front_force_sin_cos(&self, s: f64, co: f64, g: f64) -> f64 {
        let c = self;
        c.m_r * g / c.d_front * (c.l1 / c.l) * (0.5 * c.d_front * co - c.h * s)
            + c.m_f * g / c.d_front * ((0.5 * c.d_front - c.a_fx) * co - (c.h + c.a_fy) * s)
    }
}

/// Why the classical formulas do not apply to a tractor (`None`: they apply):
/// they need a pivoting front axle with a non-zero oscillation range, the
/// pivot above the front axle, and the rear body's CoG above the axis through
/// the rear wheel contacts and the pivot.
pub fn not_applicable(t: &Tractor) -> Option<&'static str> {
    match (t.front_axle, t.wheels()) {
        (None, _) | (_, None) => Some("no pivoting front axle"),
        (Some(a), _) if a.limit == 0.0 => Some("the front axle's oscillation limit is 0 (a rigid axle)"),
        (Some(a), Some(w)) if (a.pivot.x - w.wheelbase).abs() > 1e-9 * w.wheelbase => {
            Some("the pivot is not above the front axle (front_axle.pivot_x_m differs from the wheelbase)")
        }
        // θ_R's denominator `(h + A_Ry) L − h L₁` is the rear body CoG's height
        // above the axis through the rear contact and the pivot (times L). At or
        // below that axis the rear body hangs from it: the upslope rear wheel is
        // loaded more as the slope steepens and θ_R has no root below 90°.
        (Some(a), Some(w)) if {
            let r = t.rear_body();
            r.cog.z * w.wheelbase <= a.pivot.z * r.cog.x
        } =>
        {
            Some("the rear body's CoG is not above the axis through the rear wheel contacts and the pivot (the pivot is too high): the closed form's rear wheel never lifts")
        }
        _ => None,
    }
}

/// The classical analysis for one side; `Ok(None)` when the formulas do not
/// apply (see [`not_applicable`]).
pub fn lateral(t: &Tractor, side: Side) -> Result<Option<ClassicalSide>, StabilityError> {
    let Some(c) = ClassicalInputs::of(t, side) else {
        return Ok(None);
    };
    let rear_lift = c.rear_lift();
    let front_lift = c.front_lift();
    if !(rear_lift.is_finite() && front_lift.is_finite()) {
        return Err(StabilityError::Numerical(format!(
            "classical lift angles are not finite (rear {rear_lift}, front {front_lift}): check the pivot height and CoG heights"
        )));
    }
    Ok(Some(ClassicalSide {
        side,
        rigid_body_bound: rigid_body_bound(t, side).unwrap_or(f64::NAN),
        rear_lift,
        front_lift,
        falling_angle: rear_lift.max(front_lift),
    }))
}

/// The slope falling to `side` at which the whole tractor's CoG passes over the
/// line through the outer edges of the downhill rear and front tyres, rad
/// (`None` for a tracked tractor). No tractor on rigid tyres stands beyond it,
/// whatever its front axle does: a classical falling angle above it is an
/// artefact of the closed forms, which let the rear body turn about the pivot
/// without limit (docs/methods.md §3).
pub fn rigid_body_bound(t: &Tractor, side: Side) -> Option<f64> {
    let w = t.wheels()?;
    let s = side.sign();
    let rear = Vector2::new(0.0, s * 0.5 * (w.rear_track + w.rear_tyre.width));
    let front = Vector2::new(w.wheelbase, s * 0.5 * (w.front_track + w.front_tyre.width));
    let along = (front - rear).normalize();
    let to_cog = Vector2::new(t.cog.x, t.cog.y) - rear;
    // Distance from the CoG's ground projection to the edge line, toward uphill.
    let uphill = -s * (along.x * to_cog.y - along.y * to_cog.x);
    Some(uphill.atan2(t.cog.z))
}
