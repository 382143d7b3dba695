//! Planar 3-DOF handling model (docs/methods.md §9, after the Nigeria thesis).
//!
//! Forward velocity `u`, lateral velocity `v` and yaw rate `r` of the CoG in
//! vehicle axes (x forward, y left), integrated by fourth-order Runge–Kutta
//! together with the ground-frame path `Ẋ = u cos ψ − v sin ψ`,
//! `Ẏ = u sin ψ + v cos ψ`, `ψ̇ = r`:
//!
//! `M (u̇ − v r) = ΣF_x`, `M (v̇ + u r) = ΣF_y`, `I_zz ṙ = ΣM_z`,
//!
//! with the forces of four tyres at their positions, resolved through their
//! steer angles. Per tyre:
//! - normal load `N` from the rigid-body equilibrium with the d'Alembert force
//!   `−M a` at the CoG: longitudinal transfer `N_f = W (l_r/L − a_x h/(g L))`
//!   and lateral transfer `M a_y h` shared between the axles by the front
//!   axle's pivot (or, for rigid axles, by the tyre springs); a wheel whose
//!   load would become negative lifts, and the other three carry the tractor;
//! - rolling resistance `R = μ_R N`, `μ_R = 1.2/C_n + 0.04`, and gross traction
//!   `T = μ_T N`, `μ_T = 0.75 (1 − e^(−0.3 C_n s))` (Wismer–Luth), wheel numeric
//!   `C_n = CI·b·d/N`;
//! - braking force on the braked wheels, limited to `μ N`;
//! - lateral force `−μ_c(α) N` from the slip angle
//!   `α = atan2(v + r x_i, u − r y_i) − δ_i` (the limited odd cubic by default,
//!   or the thesis's cubic), within what the friction circle leaves.
//!
//! The overturn margin is the lateral acceleration against the critical one of
//! the statics ([`OverturnLimit`]); the run also reports when a wheel unloads,
//! and ends where the tractor begins to tip over: where the resultant leaves
//! the rigid three-wheel support after a lift, or, with
//! [`simulate_with_criterion`], where a quasi-static criterion supplied by the
//! caller (the statics, for a pivoting front axle) says it overturns.
//!
//! ```
//! use overturn_planar::{simulate, OverturnLimit, Preset, PresetOptions, Scenario};
//! # let text = r#"
//! # schema = "overturn.tractor.v1"
//! # name = "box"
//! # kind = "wheeled"
//! # [mass]
//! # total_kg = 3000.0
//! # cog_m = [0.9, 0.0, 0.9]
//! # [envelope]
//! # length_m = 3.6
//! # width_m = 2.0
//! # height_m = 2.5
//! # [wheels]
//! # wheelbase_m = 2.2
//! # front_track_m = 1.6
//! # rear_track_m = 1.6
//! # front_tyre = { radius_m = 0.45, width_m = 0.3 }
//! # rear_tyre = { radius_m = 0.75, width_m = 0.45 }
//! # "#;
//! let tractor = overturn_model::Tractor::from_toml_str(text, "box.toml").unwrap();
//! let limit = OverturnLimit::support_axis(&tractor, 9.80665).unwrap();
//! let options = PresetOptions { speed: Some(3.0), ..Default::default() };
//! let run = simulate(&tractor, &Scenario::preset(Preset::JTurn, &tractor, &options), &limit).unwrap();
//! assert!(run.summary.max_lateral_acceleration > 0.0);
//! assert!(run.summary.inner_wheel_lift.is_none());
//! ```

mod arctan;
mod braking_fit;
mod file;
mod lateral;
mod model;
mod scenario;
mod simulate;
mod table;
pub mod terramechanics;

pub use braking_fit::{
    fit_braking_tests, BrakingFit, BrakingSurface, BrakingTests, RunResidual, SurfaceFit, BRAKING_TESTS_SCHEMA,
};
pub use lateral::{LateralForceModel, DEFAULT_CORNERING_STIFFNESS};
// The tip-over question of the signatures below, defined in overturn-model
// (shared with the statics, which answer it).
pub use model::{steady_turn_loads, TyreForces, LOAD_FALLBACK_TOLERANCE, LOW_SPEED_REGULARISATION};
pub use overturn_model::{OverturnLimit, TiltVector, TipOverCriterion};
pub use scenario::{
    Axles, Braking, Differential, DriveInput, Driveline, Preset, PresetOptions, Scenario, Steering, StepControl,
    DEFAULT_OUTPUT_INTERVAL, DEFAULT_STEP, DEFAULT_STEP_TOLERANCE, HANDLING_SCENARIO_SCHEMA, MAX_STEP,
};
pub use simulate::{
    simulate, simulate_with_criterion, BrakingResult, HandlingEndReason, HandlingEvent, HandlingEventKind, HandlingRun,
    HandlingSample, Summary, TipOver, TipOverCause, WheelLift, STABLE_DECAY_STEP,
};
pub use table::{LinearPiece, PiecewiseLinear};
pub use terramechanics::{TractionSoil, DEFAULT_FRICTION, SOIL_PRESETS};

/// Error of a handling run: invalid input, or a numerical failure.
#[derive(Debug, Clone, thiserror::Error)]
pub enum PlanarError {
    /// The tractor, scenario or test file breaks a constraint.
    #[error(transparent)]
    Invalid(#[from] overturn_model::ModelError),
    /// The integration failed.
    #[error("numerical failure at t = {time:.6} s: {what}")]
    Numerical {
        /// Time of the failure, s.
        time: f64,
        /// What failed.
        what: String,
    },
}
