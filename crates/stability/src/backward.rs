//! Backward rollover (docs/methods.md §6; Yang et al. 2024, eq 6), static rear overturn, and
//! front-axle unloading under drawbar pull and acceleration (Nigeria thesis).
//!
//! The body (the tractor without its rear wheels) pitching about the rear
//! axle at θ̇ reaches the balance point, its CoG above the axle, when its
//! kinetic energy covers the rise of the CoG:
//!
//! `θ̇_s = sqrt( 2 W_c h₁c (1 − sin(θ₁c + β + θ_s)) / (I_yyc + m_c h₁c²) )`
//!
//! with `h₁c` the distance from the rear wheel centre to the body's CoG and
//! `θ₁c` the angle of that line to the x axis. The rear wheels (mass from
//! `wheels.rear_wheels_mass_kg`, default 0) stay on the ground; their own
//! pitch inertia is taken as that of uniform discs (`m r²/2`).

use overturn_model::{Tractor, STANDARD_GRAVITY};

use crate::general::{GeneralModel, GeneralOptions};
use crate::StabilityError;

/// The pitching body, seen from the rear axle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PitchBody {
    /// Mass of the body including the front wheels, kg.
    pub mass: f64,
    /// Distance from the rear wheel centre to the body's CoG, m.
    pub h1c: f64,
    /// Angle of that line above the x axis, rad.
    pub theta1c: f64,
    /// Pitch inertia of the body about its CoG, kg·m².
    pub iyy_cog: f64,
    /// Height of the rear axle (pitch centre) above the ground, m.
    pub axle_height: f64,
    /// `true` when the inertia is an estimate.
    pub inertia_estimated: bool,
    /// `true` when the body's inertia had to be floored because the rear wheels'
    /// share exceeded the tractor's given inertia.
    pub inertia_floored: bool,
}

/// Options of the backward-rollover analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BackwardOptions {
    /// Gravity, m/s². Default 9.80665.
    pub gravity: f64,
    /// Height of the drawbar (line of pull, horizontal) above the ground, m.
    /// Default: the rear axle height.
    /// Domain key `backward.drawbar_height`.
    pub drawbar_height: Option<f64>,
}

impl Default for BackwardOptions {
    fn default() -> Self {
        BackwardOptions {
            gravity: STANDARD_GRAVITY,
            drawbar_height: None,
        }
    }
}

/// The pitching body of a tractor.
pub fn pitch_body(t: &Tractor) -> PitchBody {
    let (axle_height, m_w) = match (t.wheels(), t.tracks()) {
        (Some(w), _) => (w.rear_tyre.radius, w.rear_wheels_mass.unwrap_or(0.0)),
        // A tracked tractor pitches about its rear sprocket/idler axle.
        (None, Some(tr)) => (tr.sprocket_height, 0.0),
        _ => (0.0, 0.0),
    };
    let m_c = t.mass - m_w;
    let axle = nalgebra::Vector3::new(0.0, 0.0, axle_height);
    let g_c = (t.cog * t.mass - axle * m_w) / m_c;
    // Parallel axes in the x–z plane: I_tractor = I_c + m_c d_c² + I_wheels + m_w d_w².
    let d_c2 = (g_c.x - t.cog.x).powi(2) + (g_c.z - t.cog.z).powi(2);
    let d_w2 = (axle.x - t.cog.x).powi(2) + (axle.z - t.cog.z).powi(2);
    let i_wheels = 0.5 * m_w * axle_height * axle_height;
    let raw = t.inertia[(1, 1)] - m_c * d_c2 - i_wheels - m_w * d_w2;
    let floor = 0.05 * t.inertia[(1, 1)];
    let dx = g_c.x;
    let dz = g_c.z - axle_height;
    PitchBody {
        mass: m_c,
        h1c: (dx * dx + dz * dz).sqrt(),
        theta1c: dz.atan2(dx),
        iyy_cog: raw.max(floor),
        axle_height,
        inertia_estimated: t.inertia_source.is_estimate(),
        inertia_floored: raw < floor,
    }
}

impl PitchBody {
    /// Critical pitch rate (rad/s) on a slope `beta` (rad, facing uphill) with
    /// the body already pitched by `theta_s` (rad); 0 when the CoG is already
    /// at or past the balance point.
    pub fn critical_pitch_rate(&self, beta: f64, theta_s: f64, gravity: f64) -> f64 {
        let rise = self.h1c * (1.0 - (self.theta1c + beta + theta_s).sin());
        let angle = self.theta1c + beta + theta_s;
        if angle >= std::f64::consts::FRAC_PI_2 {
            return 0.0;
        }
        (2.0 * self.mass * gravity * rise / (self.iyy_cog + self.mass * self.h1c * self.h1c)).sqrt()
    }

    /// Slope (facing uphill) at which the body, unpitched, has its CoG above the
    /// rear axle: `90° − θ₁c`, rad.
    pub fn balance_slope(&self) -> f64 {
        std::f64::consts::FRAC_PI_2 - self.theta1c
    }
}

/// Front-axle unloading on level ground and on a slope facing uphill.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontUnloading {
    /// Drawbar height used, m.
    pub drawbar_height: f64,
    /// Static front axle load on level ground, N.
    pub front_load: f64,
    /// Forward acceleration that unloads the front axle on level ground, m/s².
    pub unloading_acceleration: f64,
    /// Horizontal drawbar pull that unloads the front axle on level ground, N.
    pub unloading_pull: f64,
}

/// Front axle load (N) with forward acceleration `a_x`, horizontal drawbar
/// pull `pull` at `drawbar_height`, facing uphill on slope `beta`:
/// `N_f = [W (x cos β − z sin β) − m a_x z − P h_d] / L` (docs/methods.md §6, Nigeria thesis).
pub fn front_axle_load(t: &Tractor, beta: f64, a_x: f64, pull: f64, drawbar_height: f64, gravity: f64) -> f64 {
    let w = t.mass * gravity;
    (w * (t.cog.x * beta.cos() - t.cog.z * beta.sin()) - t.mass * a_x * t.cog.z - pull * drawbar_height)
        / t.base_length()
}

/// The whole backward analysis.
#[derive(Debug, Clone, PartialEq)]
pub struct BackwardAnalysis {
    /// The pitching body.
    pub body: PitchBody,
    /// Static rear overturn: slope facing uphill at which the tractor tips
    /// backward over its rear contacts (general method), rad.
    pub static_rear_overturn: Option<f64>,
    /// Front-axle unloading.
    pub front: FrontUnloading,
}

/// Run the backward analysis.
pub fn analyse(t: &Tractor, options: &BackwardOptions) -> Result<BackwardAnalysis, StabilityError> {
    let g = options.gravity;
    crate::check_gravity(g)?;
    let body = pitch_body(t);
    if !(body.mass > 0.0 && body.h1c > 0.0) {
        return Err(StabilityError::Numerical(format!(
            "the pitching body (tractor without its rear wheels) has mass {:.4} kg and lever {:.4} m: check wheels.rear_wheels_mass_kg",
            body.mass, body.h1c
        )));
    }
    let hd = options.drawbar_height.unwrap_or(body.axle_height);
    if !(hd > 0.0 && hd.is_finite()) {
        return Err(StabilityError::InvalidOption {
            option: "backward.drawbar_height".into(),
            value: format!("{hd}"),
            constraint: "must be a positive height in metres".into(),
        });
    }
    let model = GeneralModel::new(t, GeneralOptions::default())?;
    let w = t.mass * g;
    Ok(BackwardAnalysis {
        body,
        static_rear_overturn: model.critical_slope(std::f64::consts::FRAC_PI_2),
        front: FrontUnloading {
            drawbar_height: hd,
            front_load: front_axle_load(t, 0.0, 0.0, 0.0, hd, g),
            unloading_acceleration: g * t.cog.x / t.cog.z,
            unloading_pull: w * t.cog.x / hd,
        },
    })
}
