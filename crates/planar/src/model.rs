//! The tractor as the handling model sees it: four tyres at their positions,
//! the normal-load solution with longitudinal and lateral load transfer, the
//! tyre forces, and the state derivative.

use nalgebra::{Matrix3, Vector3};
use overturn_model::error::Checker;
use overturn_model::{ModelError, Side, Tractor, Wheels};
use overturn_numerics::{largest_symmetric_eigenvalue3, solve, Pivoting, RowFactor};

use super::scenario::{Axles, Differential, DriveInput, Scenario, Steering};
use super::table::LinearPiece;
use super::terramechanics::{
    dslip_dtraction, gross_traction_coefficient, rolling_resistance_ratio, slip_for_traction, DEFAULT_FRICTION,
    MAX_GROSS_TRACTION,
};
use super::PlanarError;
use crate::arctan::atan2_right;
use crate::lateral::{limited_cubic, seed_cubic, LateralForceModel, DEFAULT_CORNERING_STIFFNESS};

/// The four wheels as the tractor model names and places them
/// ([`Tractor::corners`]): labels, ground positions in vehicle axes (m) and
/// sides, in the order of every per-wheel array of the handling model
/// (rear-right, rear-left, front-right, front-left: [`overturn_model::Corner::ORDER`], on
/// which the drive, brake and steering arrays rely).
#[derive(Debug, Clone)]
pub(crate) struct WheelLayout {
    pub labels: [String; 4],
    pub pos: [(f64, f64); 4],
    pub side: [Side; 4],
}

/// The error for a tracked tractor: the planar model has no tracks.
fn not_wheeled() -> ModelError {
    ModelError::invalid(
        "kind",
        "\"tracked\"",
        "the planar handling model needs a wheeled tractor (four tyres)",
    )
}

/// The wheels of `t`.
fn wheels(t: &Tractor) -> Result<&Wheels, ModelError> {
    t.wheels().ok_or_else(not_wheeled)
}

impl WheelLayout {
    pub fn of(t: &Tractor) -> Result<WheelLayout, PlanarError> {
        let corners = t.corners().ok_or_else(not_wheeled)?;
        Ok(WheelLayout {
            labels: corners.map(|c| c.label().to_string()),
            pos: corners.map(|c| (c.position.x, c.position.y)),
            side: corners.map(|c| c.side),
        })
    }
}

/// Below this forward speed of a wheel, m/s, its slip angle is computed with
/// this speed in the denominator: the slip angle of a wheel that hardly rolls
/// is ill-defined and the lateral dynamics become too stiff for an explicit step.
pub const LOW_SPEED_REGULARISATION: f64 = 0.1;

/// Load-transfer fixed point: relative tolerance on the normal loads (of the weight).
const LOAD_TOLERANCE: f64 = 1e-12;
/// Load-transfer fixed point: the residual (of the weight) accepted as a last
/// resort where no method reaches the tolerance (1e-12 of the weight) (see `Vehicle::evaluate`):
/// 0.1 % of the weight moves the accelerations by at most about 1e-3 g in that
/// one evaluation. Every evaluation accepted this way is counted and its
/// residual reported with the run (`HandlingRun::approximate_load_evaluations`,
/// `max_load_residual`), so that no answer rests on it silently.
pub const LOAD_FALLBACK_TOLERANCE: f64 = 1e-3;
/// Load-transfer fixed point: most maps of the exact Newton phase.
const EXACT_NEWTON_ITERATIONS: usize = 6;
/// Load-transfer fixed point of an RK4 stage under the adaptive step control:
/// the largest first residual (of the weight) from which the Newton step's
/// end is taken without mapping it again, its accelerations and loads to
/// first order (`LoadProblem::exact_newton`). Newton's residual after the
/// step stayed below about `0.1 r²` in the benches' manoeuvres
/// (docs/validation.md §9, Speed), so at 1e-6 the first-order values are
/// within about 1e-13 of the weight of the mapped ones, a tenth of
/// [`LOAD_TOLERANCE`].
const LINEAR_STAGE_RESIDUAL: f64 = 1e-6;
/// The same where a tyre's side force is held at its friction circle: its
/// capacity bends with the load (`μN·c(F_x/μN)`), and Newton's residual
/// after the step reached `8 r²` (a braking turn).
const LINEAR_STAGE_RESIDUAL_CLAMPED: f64 = 1e-7;
/// How many times the Newton step's largest load change each branch of the
/// tyre model (a friction limit, a clamp, a wheel's contact) must be away
/// from switching for the first-order values to be taken (the branches'
/// quantities move by at most about twice the load change).
const LINEAR_STAGE_MARGIN: f64 = 16.0;
/// How far inside the slip limit ±1 and the traction limit an open
/// differential's slips and heavy-wheel traction ratio must be for the
/// first-order end (`Vehicle::branches_hold`).
const OPEN_SLIP_MARGIN: f64 = 1e-2;
/// Load-transfer fixed point: most accelerated iterations before switching to Newton.
const ANDERSON_ITERATIONS: usize = 30;
/// Load-transfer fixed point: most Newton iterations before the damped iteration.
const LOAD_NEWTON_ITERATIONS: usize = 40;
/// Load-transfer fixed point: most damped iterations before a numerical failure.
const LOAD_DAMPED_ITERATIONS: usize = 2000;

/// The state: forward and lateral velocity and yaw rate in vehicle axes
/// (m/s, m/s, rad/s), ground-frame position of the CoG and yaw (m, m, rad),
/// and the distance travelled by the CoG along its path (m).
pub(crate) type State = [f64; 7];

/// How the four normal loads are found besides the three rigid-body equilibrium equations.
#[derive(Debug, Clone)]
enum Support {
    /// Pivoting front axle: the front body's moment about the pivot axis fixes
    /// the front wheels' load difference.
    Pivot {
        /// Pivot height, m.
        height: f64,
        /// Front body mass, kg.
        mass: f64,
        /// Front body CoG, vehicle axes, m.
        cog: Vector3<f64>,
    },
    /// Rigid axles on tyre springs: loads follow a plane of deflection,
    /// `N_i = k_i (w + q x_i + p y_i)`; `map` takes the right-hand side
    /// `(W, ΣN x, ΣN y)` to the four loads.
    Elastic { map: [[f64; 3]; 4] },
}

/// Normal loads at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Loads {
    /// The four-contact solution (negative where a wheel would pull on the ground).
    pub four: [f64; 4],
    /// The loads acting: the four-contact solution, or a three-contact one with
    /// a lifted wheel at zero.
    pub active: [f64; 4],
    /// The lifted wheel, if one is.
    pub lifted: Option<usize>,
    /// `false` when no set of contacts carries the tractor with non-negative
    /// loads: the resultant has left the support polygon (tip-over).
    pub feasible: bool,
}

#[derive(Debug, Clone)]
struct LoadModel {
    support: Support,
    /// Inverse of the 3×3 equilibrium matrix of the three contacts left when wheel j lifts.
    three: [Matrix3<f64>; 4],
    /// [`LoadModel::compute_rates`] on four wheels and with each wheel lifted.
    rates: [[[f64; 4]; 4]; 5],
    weight: f64,
    mass: f64,
    cog: Vector3<f64>,
    front_track: f64,
    rear_track: f64,
    wheelbase: f64,
}

impl LoadModel {
    /// The load model of a wheeled tractor (positions, mass, pivot or tyre springs).
    fn new(t: &Tractor, layout: &WheelLayout, g: f64, assumptions: &mut Vec<String>) -> Result<LoadModel, PlanarError> {
        let w = wheels(t)?;
        let (l, tf, tr) = (w.wheelbase, w.front_track, w.rear_track);
        let pos = layout.pos;
        let support = match t.front_axle {
            Some(a) => Support::Pivot {
                height: a.pivot.z,
                mass: a.mass,
                cog: a.cog,
            },
            None => {
                let ks = match (w.rear_tyre.vertical_stiffness, w.front_tyre.vertical_stiffness) {
                    (Some(kr), Some(kf)) => [kr, kr, kf, kf],
                    _ => {
                        assumptions.push(
                            "rigid axles: the statically indeterminate wheel loads are shared as by equal tyre springs (no vertical stiffness in the tyre file)".into(),
                        );
                        [1.0; 4]
                    }
                };
                let mut m = Matrix3::zeros();
                for i in 0..4 {
                    let phi = Vector3::new(1.0, pos[i].0, pos[i].1);
                    m += ks[i] * phi * phi.transpose();
                }
                let inv = m.try_inverse().ok_or_else(|| PlanarError::Numerical {
                    time: 0.0,
                    what: "the wheel positions do not span the ground plane".into(),
                })?;
                let mut map = [[0.0; 3]; 4];
                for i in 0..4 {
                    let phi = Vector3::new(1.0, pos[i].0, pos[i].1);
                    let row = ks[i] * (inv * phi);
                    map[i] = [row[0], row[1], row[2]];
                }
                Support::Elastic { map }
            }
        };
        let mut three = [Matrix3::zeros(); 4];
        for (j, inv) in three.iter_mut().enumerate() {
            let mut e = Matrix3::zeros();
            let mut col = 0;
            for (i, p) in pos.iter().enumerate() {
                if i != j {
                    e[(0, col)] = 1.0;
                    e[(1, col)] = p.0;
                    e[(2, col)] = p.1;
                    col += 1;
                }
            }
            *inv = e.try_inverse().ok_or_else(|| PlanarError::Numerical {
                time: 0.0,
                what: "three wheels lie on a line".into(),
            })?;
        }
        let mut model = LoadModel {
            support,
            three,
            rates: [[[0.0; 4]; 4]; 5],
            weight: t.mass * g,
            mass: t.mass,
            cog: t.cog,
            front_track: tf,
            rear_track: tr,
            wheelbase: l,
        };
        for (k, r) in [None, Some(0), Some(1), Some(2), Some(3)].into_iter().enumerate() {
            model.rates[k] = model.compute_rates(r);
        }
        Ok(model)
    }

    /// Right-hand side of the three rigid-body equations: vertical force,
    /// moment about the y axis and about the x axis at the ground, with the
    /// d'Alembert force `−M a` at the CoG.
    #[inline]
    fn rhs(&self, a_x: f64, a_y: f64) -> [f64; 3] {
        let h = self.cog.z;
        [
            self.weight,
            self.weight * self.cog.x - self.mass * a_x * h,
            self.weight * self.cog.y - self.mass * a_y * h,
        ]
    }

    /// Rates of the acting loads of [`LoadModel::solve`] with the
    /// accelerations and the front tyres' side force, `∂N_i/∂(a_x, a_y,
    /// F_y,front, a_y,front)`, on the support of `lifted`: the loads are
    /// affine in them.
    fn compute_rates(&self, lifted: Option<usize>) -> [[f64; 4]; 4] {
        let mh = -self.mass * self.cog.z;
        let mut out = [[0.0; 4]; 4];
        match (lifted, &self.support) {
            (Some(j), _) => {
                let mut k = 0;
                for (i, row) in out.iter_mut().enumerate() {
                    if i != j {
                        *row = [self.three[j][(k, 1)] * mh, self.three[j][(k, 2)] * mh, 0.0, 0.0];
                        k += 1;
                    }
                }
            }
            (None, Support::Pivot { height, mass, cog }) => {
                let d_front = [
                    0.0,
                    0.0,
                    -2.0 * height / self.front_track,
                    -2.0 * mass * (cog.z - height) / self.front_track,
                ];
                let front = [mh / self.wheelbase, 0.0, 0.0, 0.0];
                let d_rear: [f64; 4] = std::array::from_fn(|c| {
                    let b2 = if c == 1 { mh } else { 0.0 };
                    2.0 * (b2 - 0.5 * self.front_track * d_front[c]) / self.rear_track
                });
                for c in 0..4 {
                    out[0][c] = 0.5 * (-front[c] - d_rear[c]);
                    out[1][c] = 0.5 * (-front[c] + d_rear[c]);
                    out[2][c] = 0.5 * (front[c] - d_front[c]);
                    out[3][c] = 0.5 * (front[c] + d_front[c]);
                }
            }
            (None, Support::Elastic { map }) => {
                for (row, m) in out.iter_mut().zip(map) {
                    *row = [m[1] * mh, m[2] * mh, 0.0, 0.0];
                }
            }
        }
        out
    }

    /// Loads for CoG accelerations `a_x, a_y` (vehicle axes, m/s²), the lateral
    /// force of the front tyres `fy_front` (N, vehicle y) and the lateral
    /// acceleration of the front body's CoG (m/s²).
    ///
    /// Where a wheel lifts, at most one three-wheel support is feasible: the
    /// load sets that satisfy the three rigid-body equations differ by
    /// multiples of the one twist mode `z` (Σz = Σz x = Σz y = 0, signs
    /// alternating around the four wheels), so dropping wheel j or k both
    /// leave non-negative loads only where the two coincide. The lifted wheel
    /// is therefore a function of the state; no hysteresis is needed.
    fn solve(&self, g: f64, a_x: f64, a_y: f64, fy_front: f64, a_y_front: f64) -> Loads {
        let b = self.rhs(a_x, a_y);
        let four = match &self.support {
            Support::Pivot { height, mass, cog } => {
                // Equilibrium of the front body about the pivot axis (x through the
                // pivot): normal loads, front tyre side forces acting h_p below the
                // pivot, the front body's weight and d'Alembert force.
                let moment = -height * fy_front + mass * g * cog.y - mass * a_y_front * (cog.z - height);
                let d_front = 2.0 * moment / self.front_track;
                let front = b[1] / self.wheelbase;
                let rear = b[0] - front;
                let d_rear = 2.0 * (b[2] - 0.5 * self.front_track * d_front) / self.rear_track;
                [
                    0.5 * (rear - d_rear),
                    0.5 * (rear + d_rear),
                    0.5 * (front - d_front),
                    0.5 * (front + d_front),
                ]
            }
            Support::Elastic { map } => {
                let mut n = [0.0; 4];
                for (ni, row) in n.iter_mut().zip(map) {
                    *ni = row[0] * b[0] + row[1] * b[1] + row[2] * b[2];
                }
                n
            }
        };
        if four.iter().all(|n| *n >= 0.0) {
            return Loads {
                four,
                active: four,
                lifted: None,
                feasible: true,
            };
        }
        // A wheel lifts: the other three carry the tractor as a rigid body. Of
        // the wheels the four-contact solution would pull down, drop the one
        // whose removal leaves every other load non-negative (the one leaving
        // the largest smallest load).
        let three = |j: usize| {
            let nv = self.three[j] * Vector3::new(b[0], b[1], b[2]);
            let mut active = [0.0; 4];
            let mut k = 0;
            for (i, a) in active.iter_mut().enumerate() {
                if i != j {
                    *a = nv[k];
                    k += 1;
                }
            }
            (nv.min(), active)
        };
        let mut best: Option<(f64, usize, [f64; 4])> = None;
        for j in 0..4 {
            if four[j] >= 0.0 {
                continue;
            }
            let (min, active) = three(j);
            if best.is_none_or(|(m, _, _)| min > m) {
                best = Some((min, j, active));
            }
        }
        // `four` has a negative entry, so `best` is set.
        let (min, j, active) = best.unwrap_or((f64::NEG_INFINITY, 0, four));
        Loads {
            four,
            active,
            lifted: Some(j),
            feasible: min >= 0.0,
        }
    }
}

/// Forces of one tyre at one instant (N, rad). Longitudinal and lateral are in
/// the wheel frame; `fx`, `fy` in vehicle axes.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TyreForces {
    /// Normal load, N.
    pub normal: f64,
    /// Gross traction `μ_T N`, N.
    pub traction: f64,
    /// Rolling resistance `μ_R N`, N.
    pub resistance: f64,
    /// Braking force, N.
    pub brake: f64,
    /// Net longitudinal force along the wheel, N (traction − resistance − brake, friction-limited).
    pub longitudinal: f64,
    /// Lateral force across the wheel, N (+ = to the wheel's left).
    pub lateral: f64,
    /// Force along the vehicle x axis, N.
    pub fx: f64,
    /// Force along the vehicle y axis, N.
    pub fy: f64,
    /// Slip angle, rad.
    pub slip_angle: f64,
    /// Longitudinal slip of a driven wheel (0 for a wheel without drive).
    pub slip: f64,
    /// Steer angle, rad.
    pub steer: f64,
}

/// Input values at one instant.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct InputValues {
    pub steer: [f64; 4],
    /// `(sin δ, cos δ)` of each wheel's steer angle.
    pub sin_cos: [(f64, f64); 4],
    pub brake: f64,
    pub drive: f64,
}

/// The inputs as linear pieces over one step (every step lies between two
/// breakpoints, so they are exact there).
#[derive(Debug, Clone, Copy)]
pub(crate) struct StepInputs {
    steer: [LinearPiece; 2],
    ackermann: bool,
    brake: LinearPiece,
    drive: LinearPiece,
}

/// History of the Anderson acceleration of the load iteration (depth 3), in
/// fixed arrays: the iteration runs at every evaluation and must not allocate.
#[derive(Default)]
struct Anderson {
    /// Previous loads and map values.
    last: Option<([f64; 4], [f64; 4])>,
    /// Recent changes of the residual and of the map, oldest first (`len` of them).
    df: [[f64; 4]; Anderson::DEPTH + 1],
    dg: [[f64; 4]; Anderson::DEPTH + 1],
    len: usize,
}

impl Anderson {
    const DEPTH: usize = 3;

    /// Drops the oldest change.
    fn drop_oldest(&mut self) {
        self.df.copy_within(1..self.len, 0);
        self.dg.copy_within(1..self.len, 0);
        self.len -= 1;
    }

    /// The next loads from the current loads `x` and their map `g = G(x)`.
    fn next(&mut self, x: &[f64; 4], g: &[f64; 4]) -> [f64; 4] {
        let f: [f64; 4] = std::array::from_fn(|i| g[i] - x[i]);
        if let Some((xp, gp)) = self.last {
            self.df[self.len] = std::array::from_fn(|i| f[i] - (gp[i] - xp[i]));
            self.dg[self.len] = std::array::from_fn(|i| g[i] - gp[i]);
            self.len += 1;
            if self.len > Self::DEPTH {
                self.drop_oldest();
            }
        }
        self.last = Some((*x, *g));
        // Least squares min |f − ΔF γ| by the normal equations; drop the
        // oldest columns while they are ill-conditioned.
        while self.len > 0 {
            let m = self.len;
            let mut a = [[0.0f64; 3]; 3];
            let mut b = [0.0f64; 3];
            for p in 0..m {
                for q in 0..m {
                    a[p][q] = dot4(&self.df[p], &self.df[q]);
                }
                b[p] = dot4(&self.df[p], &f);
            }
            if let Some(gamma) = solve_leading(&a, &b, m) {
                let mut out = *g;
                for (p, gm) in gamma.iter().take(m).enumerate() {
                    for (o, d) in out.iter_mut().zip(&self.dg[p]) {
                        *o -= gm * d;
                    }
                }
                return out;
            }
            self.drop_oldest();
        }
        *g
    }
}

#[inline]
fn dot4(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3]
}

/// Solve the leading `m × m` block of the normal equations (partial
/// pivoting); `None` when a pivot is below 1e-12 of the largest diagonal entry.
fn solve_leading(a: &[[f64; 3]; 3], b: &[f64; 3], m: usize) -> Option<[f64; 3]> {
    fn leading<const M: usize>(a: &[[f64; 3]; 3], b: &[f64; 3]) -> Option<[f64; 3]> {
        let block: [[f64; M]; M] = std::array::from_fn(|i| std::array::from_fn(|j| a[i][j]));
        let rhs: [f64; M] = std::array::from_fn(|i| b[i]);
        let x = solve(
            &block,
            &rhs,
            Pivoting::Partial { min_pivot: 1e-12 },
            RowFactor::Quotient,
        )?;
        Some(std::array::from_fn(|i| if i < M { x[i] } else { 0.0 }))
    }
    match m {
        1 => leading::<1>(a, b),
        2 => leading::<2>(a, b),
        _ => leading::<3>(a, b),
    }
}

/// Load-independent wheel kinematics of one evaluation.
struct Kinematics {
    /// Forward speed of each wheel along its heading, m/s.
    u_w: [f64; 4],
    /// `(sin δ, cos δ)`.
    sin_cos: [(f64, f64); 4],
    /// Slip angle, rad.
    alpha: [f64; 4],
    /// Lateral force coefficient `μ_c(α)`.
    mu_c: [f64; 4],
}

/// Result of one evaluation of the model.
#[derive(Debug, Clone)]
pub(crate) struct Evaluation {
    pub deriv: State,
    pub a_x: f64,
    pub a_y: f64,
    pub loads: Loads,
    pub tyres: [TyreForces; 4],
    pub iterations: usize,
    /// Residual of the accepted loads, as a fraction of the weight, where the
    /// last resort of `Vehicle::evaluate` was taken; 0 where the iteration
    /// reached [`LOAD_TOLERANCE`].
    pub load_residual: f64,
    /// `false` when the load-transfer problem has no solution because the
    /// support changes under it (two wheels unloading together, the
    /// three-wheel support giving way): the tractor is tipping over. The other
    /// fields then hold the last trial and must not be integrated.
    pub resolved: bool,
}

impl Evaluation {
    /// A placeholder to be filled by [`Vehicle::evaluate_into`].
    pub fn empty() -> Evaluation {
        Evaluation {
            deriv: [0.0; 7],
            a_x: 0.0,
            a_y: 0.0,
            loads: Loads {
                four: [0.0; 4],
                active: [0.0; 4],
                lifted: None,
                feasible: true,
            },
            tyres: [TyreForces::default(); 4],
            iterations: 0,
            load_residual: 0.0,
            resolved: false,
        }
    }
}

/// The handling model of one tractor in one scenario.
#[derive(Debug, Clone)]
pub(crate) struct Vehicle {
    pub mass: f64,
    pub izz: f64,
    pub g: f64,
    pub cog: Vector3<f64>,
    pub wheelbase: f64,
    pub front_track: f64,
    /// Wheel positions relative to the CoG, m.
    rho: [(f64, f64); 4],
    /// Labels, ground positions and sides of the wheels.
    pub layout: WheelLayout,
    /// `CI·b·d` of each tyre: the wheel numeric is this over the load.
    numeric_scale: [f64; 4],
    /// The front body's CoG ahead of the tractor's, m (0 for rigid axles).
    front_dx: f64,
    rolling_radius: [f64; 4],
    cornering: [f64; 4],
    pub friction: [f64; 4],
    driven: [bool; 4],
    braked: [bool; 4],
    n_braked: f64,
    n_driven: f64,
    loads: LoadModel,
    lateral: LateralForceModel,
    drive_kind: DriveKind,
    differential: Differential,
    /// Warm start of each axle's open-differential solve (rear, front): the
    /// last solution's wheel speed over the equal-slip one.
    differential_guess: [std::cell::Cell<f64>; 2],
    /// The last input's steer key (Ackermann angle, or left and right), the
    /// four steer angles and their `(sin, cos)` (see [`Vehicle::input_values`]).
    #[allow(clippy::type_complexity)]
    steer_cache: std::cell::Cell<Option<([f64; 3], [f64; 4], [(f64, f64); 4])>>,
    /// The last heading whose sine and cosine were computed, with them
    /// (see [`Vehicle::heading_sin_cos`]).
    heading_cache: std::cell::Cell<(f64, f64, f64)>,
    pub static_loads: [f64; 4],
    pub assumptions: Vec<String>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum DriveKind {
    None,
    WheelSpeed,
    Slip,
    Torque,
}

impl Vehicle {
    pub fn new(t: &Tractor, s: &Scenario) -> Result<Vehicle, PlanarError> {
        let w = wheels(t)?;
        let mut assumptions = Vec::new();
        let (l, tf) = (w.wheelbase, w.front_track);
        let layout = WheelLayout::of(t)?;
        let rho = layout.pos.map(|(x, y)| (x - t.cog.x, y - t.cog.y));
        let tyres = [w.rear_tyre, w.rear_tyre, w.front_tyre, w.front_tyre];
        let izz = t.inertia[(2, 2)];
        if t.inertia_source.is_estimate() {
            assumptions.push(format!(
                "yaw inertia Izz = {izz:.1} kg·m² {}",
                t.inertia_source.describe()
            ));
        }
        // Friction: the scenario's soil, else each tyre's, else the default.
        let friction = tyres.map(|ty| s.soil.friction.or(ty.friction).unwrap_or(DEFAULT_FRICTION));
        if s.soil.friction.is_none() {
            for (axle, ty) in [("front", w.front_tyre), ("rear", w.rear_tyre)] {
                if ty.friction.is_none() {
                    assumptions.push(format!(
                        "{axle} tyre–ground friction {DEFAULT_FRICTION} assumed (neither the scenario nor the tyre file gives one)"
                    ));
                }
            }
        }
        let cornering = match &s.lateral {
            LateralForceModel::LimitedCubic { cornering_stiffness } => {
                if cornering_stiffness.is_none() {
                    for (axle, ty) in [("front", w.front_tyre), ("rear", w.rear_tyre)] {
                        if ty.cornering_stiffness.is_none() {
                            assumptions.push(format!(
                                "{axle} cornering stiffness {DEFAULT_CORNERING_STIFFNESS} per rad (per unit load) assumed"
                            ));
                        }
                    }
                }
                tyres.map(|ty| {
                    cornering_stiffness
                        .or(ty.cornering_stiffness)
                        .unwrap_or(DEFAULT_CORNERING_STIFFNESS)
                })
            }
            LateralForceModel::SeedCubic { coefficients, .. } => [coefficients[1]; 4],
        };
        for (axle, ty) in [("front", w.front_tyre), ("rear", w.rear_tyre)] {
            let ratio = ty.width / (2.0 * ty.radius);
            if !(0.2..=0.4).contains(&ratio) {
                assumptions.push(format!(
                    "{axle} tyre width/diameter = {ratio:.2}: outside the range (about 0.3) the Wismer–Luth relations were fitted on"
                ));
            }
        }
        let driven = match s.drive.axles {
            Axles::Rear => [true, true, false, false],
            Axles::All => [true; 4],
        };
        let braked = match s.braking.axles {
            Axles::Rear => [true, true, false, false],
            Axles::All => [true; 4],
        };
        let drive_kind = match s.drive.input {
            DriveInput::None => DriveKind::None,
            DriveInput::WheelSpeed(_) => DriveKind::WheelSpeed,
            DriveInput::Slip(_) => DriveKind::Slip,
            DriveInput::Torque(_) => DriveKind::Torque,
        };
        let mut c = Checker::new();
        if s.drive.differential == Differential::Locked && drive_kind != DriveKind::WheelSpeed {
            c.push(
                "drive.differential",
                "\"locked\"",
                "a locked differential applies to a wheel_speed_m_s drive (a slip drive gives every wheel the same slip; a torque drive shares the torque equally)",
            );
        }
        // Steering lock.
        let max = w.max_steer + 1e-9;
        let k = 0.5 * tf / l;
        match &s.steering {
            Steering::Ackermann(a) => {
                for (i, p) in a.points().iter().enumerate() {
                    let (dl, dr) = ackermann(p.1, k);
                    let inner = dl.abs().max(dr.abs());
                    if 1.0 - k * p.1.abs().tan() <= 0.0 || inner > max {
                        c.push(
                            format!("steering.angle_deg[{i}][1]"),
                            format!("{:.3}", p.1.to_degrees()),
                            format!(
                                "gives an inner-wheel angle of {:.1} deg, beyond the tractor's steering lock of {:.1} deg (wheels.max_steer_angle_deg)",
                                if 1.0 - k * p.1.abs().tan() <= 0.0 { 90.0 } else { inner.to_degrees() },
                                w.max_steer.to_degrees()
                            ),
                        );
                    }
                }
            }
            Steering::Individual { left, right } => {
                for (key, f) in [("steering.left_deg", left), ("steering.right_deg", right)] {
                    for (i, p) in f.points().iter().enumerate() {
                        if p.1.abs() > max {
                            c.push(
                                format!("{key}[{i}][1]"),
                                format!("{:.3}", p.1.to_degrees()),
                                format!(
                                    "beyond the tractor's steering lock of {:.1} deg (wheels.max_steer_angle_deg)",
                                    w.max_steer.to_degrees()
                                ),
                            );
                        }
                    }
                }
            }
        }
        c.finish()?;

        let g = s.gravity;
        let loads = LoadModel::new(t, &layout, g, &mut assumptions)?;
        let static_loads = loads.solve(g, 0.0, 0.0, 0.0, 0.0).active;
        let count = |b: [bool; 4]| b.iter().filter(|x| **x).count() as f64;
        Ok(Vehicle {
            mass: t.mass,
            izz,
            g,
            cog: t.cog,
            wheelbase: l,
            front_track: tf,
            rho,
            layout,
            // As `wheel_numeric` multiplies them, so that C_n is the same to the bit.
            numeric_scale: tyres.map(|ty| s.soil.cone_index * ty.width * (2.0 * ty.radius)),
            front_dx: match t.front_axle {
                Some(a) => a.cog.x - t.cog.x,
                None => 0.0,
            },
            rolling_radius: tyres.map(|ty| ty.rolling_radius),
            cornering,
            friction,
            driven,
            braked,
            n_braked: count(braked),
            n_driven: count(driven),
            loads,
            lateral: s.lateral.clone(),
            drive_kind,
            differential: s.drive.differential,
            differential_guess: [std::cell::Cell::new(1.0), std::cell::Cell::new(1.0)],
            steer_cache: std::cell::Cell::new(None),
            heading_cache: std::cell::Cell::new((0.0, 0.0, 1.0)),
            static_loads,
            assumptions,
        })
    }

    /// The inputs as linear pieces valid just after `t`.
    pub fn step_inputs(&self, s: &Scenario, t: f64) -> StepInputs {
        let (steer, ackermann) = match &s.steering {
            Steering::Ackermann(a) => ([a.piece_after(t), LinearPiece::constant(0.0)], true),
            Steering::Individual { left, right } => ([left.piece_after(t), right.piece_after(t)], false),
        };
        let drive = match &s.drive.input {
            DriveInput::None => LinearPiece::constant(0.0),
            DriveInput::WheelSpeed(f) | DriveInput::Slip(f) | DriveInput::Torque(f) => f.piece_after(t),
        };
        StepInputs {
            steer,
            ackermann,
            brake: s.braking.force.piece_after(t),
            drive,
        }
    }

    /// Input values at time `t` on the step whose pieces are `p`.
    #[inline]
    pub fn input_values(&self, p: &StepInputs, t: f64) -> InputValues {
        // The steer angles and their sines and cosines are kept for the last
        // input: steering is held constant over most of a manoeuvre, and the
        // same input gives the same values (no need for tan, atan2, sin, cos).
        // The last entry tells Ackermann steering (1) from a steer per side (0).
        let key = if p.ackermann {
            [p.steer[0].at(t), 0.0, 1.0]
        } else {
            [p.steer[0].at(t), p.steer[1].at(t), 0.0]
        };
        let (steer, sin_cos) = match self.steer_cache.get() {
            // Bit for bit (a steer of −0 keeps its sign in the outputs).
            Some((k, steer, sc)) if k.map(f64::to_bits) == key.map(f64::to_bits) => (steer, sc),
            _ => {
                let (dl, dr) = if p.ackermann {
                    ackermann(key[0], 0.5 * self.front_track / self.wheelbase)
                } else {
                    (key[0], key[1])
                };
                let steer = [0.0, 0.0, dr, dl];
                let sc = steer.map(f64::sin_cos);
                self.steer_cache.set(Some((key, steer, sc)));
                (steer, sc)
            }
        };
        InputValues {
            steer,
            sin_cos,
            brake: p.brake.at(t).max(0.0),
            drive: p.drive.at(t),
        }
    }

    /// The load map of the load-transfer problem: tyre forces for the loads
    /// `n`, the accelerations they give, and the loads those accelerations give.
    fn load_map(&self, y: &State, k: &Kinematics, inp: &InputValues, n: &[f64; 4]) -> Trial {
        let mut tyres = [TyreForces::default(); 4];
        let (loads, acc) = self.load_map_into(y, k, inp, n, &mut tyres);
        (loads, tyres, acc)
    }

    /// [`Vehicle::load_map`] with the tyre forces written to `tyres` (no copies in the hot loop).
    #[inline]
    fn load_map_into(
        &self,
        y: &State,
        k: &Kinematics,
        inp: &InputValues,
        n: &[f64; 4],
        tyres: &mut [TyreForces; 4],
    ) -> (Loads, [f64; 3]) {
        let [u, v, r, ..] = *y;
        self.tyre_forces(k, inp, n, tyres);
        let (mut fx, mut fy, mut mz) = (0.0, 0.0, 0.0);
        for (tf, rho) in tyres.iter().zip(&self.rho) {
            fx += tf.fx;
            fy += tf.fy;
            mz += rho.0 * tf.fy - rho.1 * tf.fx;
        }
        let mut a_x = fx / self.mass;
        // At rest (exactly, as at a standing start) the resistances and brakes
        // are static: they hold the tractor but cannot push it backwards, so
        // the forward acceleration is at least zero, and the loads carry that
        // acceleration, not the one the sliding forces would give. A moving
        // tractor is not clamped, so that an RK4 stage past the standstill
        // continues the motion and the standstill event is found.
        if u == 0.0 {
            a_x = (a_x + v * r).max(0.0) - v * r;
        }
        let a_y = fy / self.mass;
        let r_dot = mz / self.izz;
        let loads = self.loads_for(r, a_x, a_y, r_dot, tyres[2].fy + tyres[3].fy);
        (loads, [a_x, a_y, r_dot])
    }

    /// The loads for the accelerations and the front tyres' side force `fy_front` at yaw rate `r`.
    #[inline]
    fn loads_for(&self, r: f64, a_x: f64, a_y: f64, r_dot: f64, fy_front: f64) -> Loads {
        match &self.loads.support {
            Support::Pivot { cog, .. } => {
                let (dx, dy) = (cog.x - self.cog.x, cog.y - self.cog.y);
                let a_y_front = a_y + r_dot * dx - r * r * dy;
                self.loads.solve(self.g, a_x, a_y, fy_front, a_y_front)
            }
            Support::Elastic { .. } => self.loads.solve(self.g, a_x, a_y, 0.0, 0.0),
        }
    }

    /// Whether an RK4 stage's load solve may end to first order
    /// ([`Vehicle::evaluate_into`]): not for a torque drive, whose limit by
    /// the wheel with less grip [`Vehicle::branches_hold`] does not check.
    pub fn first_order_stages(&self) -> bool {
        self.drive_kind != DriveKind::Torque
    }

    /// Whether a tyre's side force is held at its friction circle at the
    /// loads `n`, whose trial gave `tyres` (see [`LINEAR_STAGE_RESIDUAL_CLAMPED`]).
    fn side_force_clamped(&self, k: &Kinematics, n: &[f64; 4], tyres: &[TyreForces; 4]) -> bool {
        (0..4).any(|i| {
            n[i] > 0.0 && {
                let limit = self.friction[i] * n[i];
                (k.mu_c[i] * n[i]).abs() > limit * side_force_capacity(tyres[i].longitudinal / limit)
            }
        })
    }

    /// Whether no branch of the tyre model can switch between the loads `n`,
    /// whose trial gave `tyres`, and `n + step`: every wheel's contact, its
    /// friction limit, brake limit, friction-circle pieces and side-force
    /// clamp at least [`LINEAR_STAGE_MARGIN`] times the largest load change
    /// away (N), and the tractor not at rest (its forward acceleration held).
    #[allow(clippy::too_many_arguments)]
    fn branches_hold(
        &self,
        y: &State,
        k: &Kinematics,
        inp: &InputValues,
        n: &[f64; 4],
        step: &[f64; 4],
        loads: &Loads,
        tyres: &[TyreForces; 4],
    ) -> bool {
        if y[0] == 0.0 {
            return false;
        }
        let m = LINEAR_STAGE_MARGIN * norm(step);
        let away = |a: f64, b: f64| (a - b).abs() > m;
        // The support: a lifted wheel's four-contact load stays negative
        // (the loads of the three others stay positive, below).
        if loads.lifted.is_some_and(|j| loads.four[j] >= -m) {
            return false;
        }
        // An open differential at a wheel speed: the lighter wheel stays the
        // lighter, and the loads move by at most a thousandth of their own,
        // so the slips, which move by about as much of their size, stay
        // below the limits where the traction's rates branch (methods.md §9).
        let open = self.drive_kind == DriveKind::WheelSpeed && self.differential == Differential::Open;
        let inside = |s: f64| s.abs() < 1.0 - OPEN_SLIP_MARGIN;
        for [a, b] in [[0usize, 1], [2, 3]] {
            if !(open && self.driven[a] && k.u_w[a] > 0.0 && k.u_w[b] > 0.0 && inp.drive > 0.0) {
                continue;
            }
            if n[a].min(n[b]) <= 0.0 {
                // Off the ground, the axle drives nothing: the contacts below.
                continue;
            }
            let h = if n[a] <= n[b] { b } else { a };
            let f = tyres[h].traction.abs() / (MAX_GROSS_TRACTION * n[h]);
            if !(away(n[a], n[b])
                && n[a].min(n[b]) > 1e3 * norm(step)
                && inside(tyres[a].slip)
                && inside(tyres[b].slip)
                && inside(f))
            {
                return false;
            }
        }
        (0..4).all(|i| {
            if n[i] <= 0.0 {
                return n[i] + step[i] <= 0.0;
            }
            let tf = &tyres[i];
            let limit = self.friction[i] * n[i];
            let raw = tf.traction - tf.resistance - tf.brake;
            let lat_limit = limit * side_force_capacity(tf.longitudinal / limit);
            n[i] > m
                && away(raw.abs(), limit)
                && (!self.braked[i] || away(inp.brake / self.n_braked, limit))
                && away(tf.longitudinal.abs(), CIRCLE_CHORD_START * limit)
                && away((k.mu_c[i] * n[i]).abs(), lat_limit)
        })
    }

    /// The state derivative with loads and tyre forces. The loads depend on
    /// the accelerations, which depend on the tyre forces, which depend on the
    /// loads: the fixed point is found from `guess` (which is updated) by
    /// Newton's method with the Jacobian in closed form
    /// (`LoadProblem::exact_newton`, docs/methods.md §9), and where that finds
    /// none, from `guess` again in phases, each taken only where the one
    /// before found none: Anderson
    /// acceleration of the plain iteration, Newton's method with a
    /// finite-difference Jacobian and backtracking (needed where a driven
    /// wheel works on its friction circle and plain iteration oscillates), a
    /// damped iteration, and the closest trial within
    /// [`LOAD_FALLBACK_TOLERANCE`] of the weight (`LoadProblem`).
    ///
    /// When no fixed point is found and the trials saw
    /// the support change (a trial without a feasible support, or the lifted
    /// wheel differing between trials), the load map has no fixed point
    /// because the tractor is leaving its support: the evaluation is returned
    /// unresolved (a tip-over) rather than as an error.
    pub fn evaluate(
        &self,
        time: f64,
        y: &State,
        inp: &InputValues,
        guess: &mut [f64; 4],
    ) -> Result<Evaluation, PlanarError> {
        let mut e = Evaluation::empty();
        self.evaluate_into(time, y, inp, guess, false, &mut e)?;
        Ok(e)
    }

    /// [`Vehicle::evaluate`] into `out` (an evaluation is large; the
    /// integrator keeps one for its stages instead of moving a new one).
    /// With `stage` (an RK4 stage of the adaptive step control, or a step's
    /// end that is no sample of the time series: their slope, accelerations
    /// and loads alone are used) the Newton step's end may be taken to first
    /// order (`LoadProblem::exact_newton`): its tyre forces and four-contact
    /// loads are then those of the step's start.
    pub fn evaluate_into(
        &self,
        time: f64,
        y: &State,
        inp: &InputValues,
        guess: &mut [f64; 4],
        stage: bool,
        out: &mut Evaluation,
    ) -> Result<(), PlanarError> {
        let mut problem = LoadProblem::new(self, y, inp);
        let mut n = *guess;
        let (loads, [a_x, a_y, r_dot], resolved, load_residual) = if let Some((loads, acc)) =
            problem.exact_newton(&mut n, &mut out.tyres, stage)
        {
            *guess = loads.active;
            (loads, acc, true, 0.0)
        } else {
            // The iteration phases from the same start, as if the exact
            // Newton step had not been tried (its maps are counted).
            problem.restart();
            n = *guess;
            let mut solved = problem.anderson(&mut n);
            if solved.is_none() {
                solved = problem.newton(&mut n);
            }
            if solved.is_none() {
                solved = problem.damped(&mut n);
            }
            let mut fallback_residual = None;
            if solved.is_none() && !problem.support_changed {
                if let Some((size, trial)) = problem.closest_within(LOAD_FALLBACK_TOLERANCE * self.loads.weight) {
                    fallback_residual = Some(size / self.loads.weight);
                    solved = Some(trial);
                }
            }
            let resolved = solved.is_some();
            let (loads, tyres, acc) = match solved {
                Some(x) => {
                    *guess = x.0.active;
                    x
                }
                None if problem.support_changed => problem.map(&n),
                None => {
                    let [u, v, r, ..] = *y;
                    return Err(PlanarError::Numerical {
                            time,
                            what: format!(
                                "the load-transfer iteration did not converge (u = {u:.4} m/s, v = {v:.4} m/s, r = {r:.4} rad/s; residual {:.1e} of the weight)",
                                problem.closest.0 / self.loads.weight
                            ),
                        });
                }
            };
            out.tyres = tyres;
            (loads, acc, resolved, fallback_residual.unwrap_or(0.0))
        };
        // An adaptive stage (or a step's end that is no sample) takes the
        // heading's sine and cosine and the speed the cheap way: they move the
        // path (X, Y, s) only, by round-off.
        let (heading, speed) = if stage {
            (self.heading_sin_cos(y[5]), (y[0] * y[0] + y[1] * y[1]).sqrt())
        } else {
            (y[5].sin_cos(), y[0].hypot(y[1]))
        };
        out.deriv = state_derivative(y, a_x, a_y, r_dot, heading, speed);
        out.a_x = a_x;
        out.a_y = a_y;
        out.loads = loads;
        out.iterations = problem.iterations + problem.exact_iterations;
        out.load_residual = load_residual;
        out.resolved = resolved;
        Ok(())
    }

    /// Upper bound of the fastest decay rate `λ` of the tyre dynamics at this
    /// state, 1/s, for the stability of the explicit step (RK4 is stable for
    /// real decay rates while `λ h < 2.785`). A side force `C α N` with
    /// `α ≈ v_w/u_w` damps the lateral and yaw velocities at
    /// `C N/u_w · (1/M + x²/I_zz)` per wheel, and a wheel driven at an
    /// imposed circumferential speed `rω` damps the forward velocity at
    /// `∂T/∂u_w · (1/M + y²/I_zz)`, `∂T/∂u_w = 0.225 C_n N e^(−0.3 C_n |s|)/(rω)`
    /// `= 0.3 C_n (0.75 N − |T|)/(rω)` (Wismer–Luth); the sum over the wheels bounds the largest eigenvalue
    /// (the trace of the damping). Wheel speeds below
    /// [`LOW_SPEED_REGULARISATION`] count as that speed, as in the slip angle.
    pub fn decay_rate_bound(&self, y: &State, inp: &InputValues, e: &Evaluation) -> f64 {
        let mut rate = 0.0;
        for i in 0..4 {
            let Some((side, drive)) = self.wheel_damping(y, inp, e, i) else {
                continue;
            };
            let (rx, ry) = self.rho[i];
            rate += side * (1.0 / self.mass + rx * rx / self.izz);
            if let Some(dt) = drive {
                rate += dt * (1.0 / self.mass + ry * ry / self.izz);
            }
        }
        rate
    }

    /// The largest eigenvalue of the same damping, 1/s, given its trace
    /// `trace` ([`Vehicle::decay_rate_bound`], which it never exceeds): much
    /// less where two modes share the trace — a locked axle's two driven
    /// wheels damp the forward and the yaw velocity in two modes,
    /// `2 ∂T/∂u_w/M` and `2 ∂T/∂u_w y²/I_zz`, which the trace adds. Each
    /// wheel's side force acts along `(0, 1, x)` and its traction along
    /// `(1, 0, −y)` in `(u, v, r)`; the damping `Σ k g gᵀ` in the coordinates
    /// `(√M u, √M v, √I_zz r)`, where the mass matrix is the identity, is a
    /// symmetric 3×3 matrix.
    pub fn stiffest_decay_rate(&self, y: &State, inp: &InputValues, e: &Evaluation, trace: f64) -> f64 {
        let (sm, si) = (1.0 / self.mass.sqrt(), 1.0 / self.izz.sqrt());
        let mut d = [[0.0; 3]; 3];
        let mut add = |k: f64, g: [f64; 3]| {
            for (row, gi) in d.iter_mut().zip(g) {
                for (x, gj) in row.iter_mut().zip(g) {
                    *x += k * gi * gj;
                }
            }
        };
        for i in 0..4 {
            let Some((side, drive)) = self.wheel_damping(y, inp, e, i) else {
                continue;
            };
            let (rx, ry) = self.rho[i];
            add(side, [0.0, sm, rx * si]);
            if let Some(dt) = drive {
                add(dt, [sm, 0.0, -ry * si]);
            }
        }
        largest_symmetric_eigenvalue3(&d).min(trace)
    }

    /// A loaded wheel's damping coefficients of [`Vehicle::decay_rate_bound`]:
    /// its side force's `C N/u_w` and, where it is driven at an imposed
    /// speed, its traction's `∂T/∂u_w`; `None` off the ground.
    fn wheel_damping(&self, y: &State, inp: &InputValues, e: &Evaluation, i: usize) -> Option<(f64, Option<f64>)> {
        let n = e.loads.active[i];
        if n <= 0.0 {
            return None;
        }
        let u_w = self.wheel_speed(y, inp, i).max(LOW_SPEED_REGULARISATION);
        let side = self.cornering[i] * n / u_w;
        let drive = (self.drive_kind == DriveKind::WheelSpeed && self.driven[i] && inp.drive > 0.0).then(|| {
            // `0.225 C_n N e^(−0.3 C_n |s|)` from the gross traction at that
            // slip, `|T| = 0.75 N (1 − e^(−0.3 C_n |s|))`: no exponential.
            let cn = self.numeric_scale[i] / n;
            let room = (MAX_GROSS_TRACTION * n - e.tyres[i].traction.abs()).max(0.0);
            0.3 * cn * room / inp.drive.max(LOW_SPEED_REGULARISATION)
        });
        Some((side, drive))
    }

    /// Wheel kinematics: they do not depend on the loads, so they are
    /// computed once per evaluation, outside the load iteration.
    /// Forward speed of wheel `i` along its heading, m/s (as in [`Vehicle::kinematics`]).
    #[inline]
    fn wheel_speed(&self, y: &State, inp: &InputValues, i: usize) -> f64 {
        let [u, v, r, ..] = *y;
        let (sd, cd) = inp.sin_cos[i];
        (u - r * self.rho[i].1) * cd + (v + r * self.rho[i].0) * sd
    }

    /// `(sin ψ, cos ψ)` of the heading `psi`, within a few units of the
    /// last place: rotated from the last heading computed in full where it is
    /// within 0.02 rad (an RK4 stage moves it by `h r/2`), by the sine's and
    /// cosine's series to `δ⁷` and `δ⁸` (the next terms below 1e-21), else
    /// computed and kept. About a fifth of the cost of `sin_cos`.
    fn heading_sin_cos(&self, psi: f64) -> (f64, f64) {
        let (psi0, s0, c0) = self.heading_cache.get();
        let d = psi - psi0;
        if d.abs() > 0.02 {
            let (s, c) = psi.sin_cos();
            self.heading_cache.set((psi, s, c));
            return (s, c);
        }
        let d2 = d * d;
        let sd = d * (1.0 - d2 / 6.0 * (1.0 - d2 / 20.0 * (1.0 - d2 / 42.0)));
        let cd = 1.0 - d2 / 2.0 * (1.0 - d2 / 12.0 * (1.0 - d2 / 30.0 * (1.0 - d2 / 56.0)));
        (s0 * cd + c0 * sd, c0 * cd - s0 * sd)
    }

    fn kinematics(&self, y: &State, inp: &InputValues) -> Kinematics {
        let [u, v, r, ..] = *y;
        let mut k = Kinematics {
            u_w: [0.0; 4],
            sin_cos: [(0.0, 1.0); 4],
            alpha: [0.0; 4],
            mu_c: [0.0; 4],
        };
        for i in 0..4 {
            let (sd, cd) = inp.sin_cos[i];
            let vx = u - r * self.rho[i].1;
            let vy = v + r * self.rho[i].0;
            let u_w = vx * cd + vy * sd;
            let v_w = -vx * sd + vy * cd;
            let alpha = atan2_right(v_w, u_w.max(LOW_SPEED_REGULARISATION));
            let mu = self.friction[i];
            k.u_w[i] = u_w;
            k.sin_cos[i] = (sd, cd);
            k.alpha[i] = alpha;
            k.mu_c[i] = match &self.lateral {
                LateralForceModel::LimitedCubic { .. } => limited_cubic(alpha, self.cornering[i], mu),
                LateralForceModel::SeedCubic { coefficients, valid_to } => {
                    seed_cubic(alpha, coefficients, *valid_to, mu)
                }
            };
        }
        k
    }

    /// Tyre forces for given normal loads.
    fn tyre_forces(&self, k: &Kinematics, inp: &InputValues, n: &[f64; 4], out: &mut [TyreForces; 4]) {
        let mut cn = [0.0; 4];
        for i in 0..4 {
            cn[i] = if n[i] > 0.0 {
                self.numeric_scale[i] / n[i]
            } else {
                f64::INFINITY
            };
        }
        let (traction, slip) = self.drive_forces(inp.drive, &k.u_w, n, &cn);
        for i in 0..4 {
            let ni = n[i].max(0.0);
            let tf = &mut out[i];
            tf.normal = n[i];
            tf.steer = inp.steer[i];
            tf.slip_angle = k.alpha[i];
            tf.slip = slip[i];
            if ni <= 0.0 {
                // A wheel off the ground carries nothing.
                tf.traction = 0.0;
                tf.resistance = 0.0;
                tf.brake = 0.0;
                tf.longitudinal = 0.0;
                tf.lateral = 0.0;
                tf.fx = 0.0;
                tf.fy = 0.0;
                continue;
            }
            let limit = self.friction[i] * ni;
            tf.resistance = rolling_resistance_ratio(cn[i]) * ni;
            tf.traction = traction[i];
            tf.brake = if self.braked[i] {
                (inp.brake / self.n_braked).min(limit)
            } else {
                0.0
            };
            // Resistance and brake act backwards along the wheel: the model
            // covers forward motion and a run ends at standstill, so an RK4
            // stage just past the standstill continues the deceleration
            // (flipping them there would stall the motion short of zero).
            let fxw = (tf.traction - tf.resistance - tf.brake).clamp(-limit, limit);
            // Friction circle, longitudinal force first: what remains of μN
            // is available across the wheel (a locked wheel cannot steer).
            let lat_limit = limit * side_force_capacity(fxw / limit);
            let fyw = (-k.mu_c[i] * ni).clamp(-lat_limit, lat_limit);
            let (sd, cd) = k.sin_cos[i];
            tf.longitudinal = fxw;
            tf.lateral = fyw;
            tf.fx = fxw * cd - fyw * sd;
            tf.fy = fxw * sd + fyw * cd;
        }
    }

    /// The Jacobian `∂G_i/∂n_k` of the load map at `n`, whose trial gave
    /// `loads` and `tyres`: the tyre forces' rates (`Vehicle::tyre_rates`)
    /// carried through the accelerations to the loads, which are affine in
    /// them (`LoadModel::rates`). On a friction limit or a clamp the rate of
    /// the side the value was taken on.
    fn load_jacobian(
        &self,
        y: &State,
        k: &Kinematics,
        inp: &InputValues,
        n: &[f64; 4],
        loads: &Loads,
        tyres: &[TyreForces; 4],
    ) -> ([[f64; 4]; 4], [[f64; 4]; 4]) {
        let [u, v, r, ..] = *y;
        let (dfx, dfy) = self.tyre_rates(k, inp, n, tyres);
        // The forward acceleration held at zero at rest (see `load_map`).
        let held = u == 0.0 && {
            let fx: f64 = tyres.iter().map(|t| t.fx).sum();
            fx / self.mass + v * r < 0.0
        };
        let rates = &self.loads.rates[loads.lifted.map_or(0, |j| j + 1)];
        let mut jac = [[0.0; 4]; 4];
        // Each load's rates of `[a_x, a_y, ṙ, F_y,front]`.
        let mut acc = [[0.0; 4]; 4];
        for c in 0..4 {
            // A load moves the forces of its own tyre and of the other
            // wheel of its axle (a differential).
            let o = c ^ 1;
            let fx = dfx[c][0] + dfx[o][1];
            let fy = dfy[c][0] + dfy[o][1];
            let mz = self.rho[c].0 * dfy[c][0] - self.rho[c].1 * dfx[c][0] + self.rho[o].0 * dfy[o][1]
                - self.rho[o].1 * dfx[o][1];
            let a_x = if held { 0.0 } else { fx / self.mass };
            let a_y = fy / self.mass;
            let r_dot = mz / self.izz;
            let front = if c >= 2 { fy } else { 0.0 };
            let q = [a_x, a_y, front, a_y + r_dot * self.front_dx];
            for (row, rate) in jac.iter_mut().zip(rates) {
                row[c] = rate[0] * q[0] + rate[1] * q[1] + rate[2] * q[2] + rate[3] * q[3];
            }
            acc[c] = [a_x, a_y, r_dot, front];
        }
        (jac, acc)
    }

    /// Rates of the tyre forces in vehicle axes with the loads at the trial
    /// `tyres` of the loads `n` (the same branches as `Vehicle::tyre_forces`):
    /// `(∂F_x,i/∂n_i, ∂F_x,i/∂n_o)` and the same of `F_y,i`, `o` the other
    /// wheel of the axle.
    fn tyre_rates(
        &self,
        k: &Kinematics,
        inp: &InputValues,
        n: &[f64; 4],
        tyres: &[TyreForces; 4],
    ) -> ([[f64; 2]; 4], [[f64; 2]; 4]) {
        let dt = self.traction_rates(k, inp, n, tyres);
        let mut dfx = [[0.0; 2]; 4];
        let mut dfy = [[0.0; 2]; 4];
        for i in 0..4 {
            let ni = n[i].max(0.0);
            if ni <= 0.0 {
                continue;
            }
            let tf = &tyres[i];
            let mu = self.friction[i];
            let limit = mu * ni;
            // R = (1.2/C_n + 0.04) N with C_n ∝ 1/N: ∂R/∂N = 2.4/C_n + 0.04.
            let dr = 2.4 * ni / self.numeric_scale[i] + 0.04;
            let db = if self.braked[i] && inp.brake / self.n_braked > limit {
                mu
            } else {
                0.0
            };
            let raw = tf.traction - tf.resistance - tf.brake;
            let dfxw = if raw > limit {
                [mu, 0.0]
            } else if raw < -limit {
                [-mu, 0.0]
            } else {
                [dt[i][0] - dr - db, dt[i][1]]
            };
            // Side-force capacity `limit·c(|x|)`, x = F_x,w/limit.
            let x = tf.longitudinal / limit;
            let a = x.abs();
            let capacity = side_force_capacity(x);
            let slope = if a >= 1.0 {
                0.0
            } else if a <= CIRCLE_CHORD_START {
                -a / capacity
            } else {
                -(1.0 - CIRCLE_CHORD_START * CIRCLE_CHORD_START).sqrt() / (1.0 - CIRCLE_CHORD_START)
            } * x.signum();
            let lat_limit = limit * capacity;
            let free = -k.mu_c[i] * ni;
            let dlat = [mu * capacity + slope * (dfxw[0] - x * mu), slope * dfxw[1]];
            let dfyw = if free > lat_limit {
                dlat
            } else if free < -lat_limit {
                [-dlat[0], -dlat[1]]
            } else {
                [-k.mu_c[i], 0.0]
            };
            let (sd, cd) = k.sin_cos[i];
            for m in 0..2 {
                dfx[i][m] = dfxw[m] * cd - dfyw[m] * sd;
                dfy[i][m] = dfxw[m] * sd + dfyw[m] * cd;
            }
        }
        (dfx, dfy)
    }

    /// Rates of the gross tractions with the loads at the trial `tyres` of
    /// the loads `n` (the same branches as `Vehicle::drive_forces`):
    /// `(∂T_i/∂n_i, ∂T_i/∂n_o)`, `o` the other wheel of the axle.
    fn traction_rates(
        &self,
        k: &Kinematics,
        inp: &InputValues,
        n: &[f64; 4],
        tyres: &[TyreForces; 4],
    ) -> [[f64; 2]; 4] {
        let mut dt = [[0.0; 2]; 4];
        // T = μ_T(C_n, s) N at a fixed slip, C_n ∝ 1/N:
        // ∂T/∂N = T/N − 0.3 s C_n (0.75 − |T|/N).
        let at_slip = |i: usize, s: f64, t: f64| {
            let cn = self.numeric_scale[i] / n[i];
            t / n[i] - 0.3 * s * cn * (MAX_GROSS_TRACTION - t.abs() / n[i])
        };
        match self.drive_kind {
            DriveKind::None => {}
            DriveKind::Slip => {
                for i in 0..4 {
                    if self.driven[i] && n[i] > 0.0 {
                        dt[i][0] = at_slip(i, inp.drive, tyres[i].traction);
                    }
                }
            }
            DriveKind::Torque => {
                for axle in [[0usize, 1], [2, 3]] {
                    if !self.driven[axle[0]] {
                        continue;
                    }
                    // Limited by the wheel with less grip: the rate of its limit.
                    let per_wheel = inp.drive / self.n_driven;
                    let mut cap = (f64::INFINITY, None);
                    for &i in &axle {
                        let c = if n[i] > 0.0 {
                            gross_traction_coefficient(self.numeric_scale[i] / n[i], 1.0)
                                * n[i]
                                * self.rolling_radius[i]
                        } else {
                            0.0
                        };
                        if c < cap.0 {
                            cap = (c, (n[i] > 0.0).then_some(i));
                        }
                    }
                    if let (true, Some(m)) = (per_wheel.abs() > cap.0, cap.1) {
                        let t = cap.0 / self.rolling_radius[m];
                        let dq = per_wheel.signum() * at_slip(m, 1.0, t) * self.rolling_radius[m];
                        for &i in &axle {
                            if n[i] > 0.0 {
                                dt[i][usize::from(i != m)] = dq / self.rolling_radius[i];
                            }
                        }
                    }
                }
            }
            DriveKind::WheelSpeed => {
                for axle in [[0usize, 1], [2, 3]] {
                    if !self.driven[axle[0]] {
                        continue;
                    }
                    let [a, b] = axle;
                    let open = self.differential == Differential::Open;
                    if open && k.u_w[a] > 0.0 && k.u_w[b] > 0.0 {
                        if n[a] <= 0.0 || n[b] <= 0.0 || inp.drive <= 0.0 {
                            continue;
                        }
                        // Both wheels carry the traction of the light one, `l`.
                        let (l, h) = if n[a] <= n[b] { (a, b) } else { (b, a) };
                        let (sl, sh) = (tyres[l].slip, tyres[h].slip);
                        let t = tyres[l].traction;
                        // The light wheel's traction at its fixed slip.
                        let tl_n = at_slip(l, sl, t);
                        let (t_l, t_h) = if sl.abs() >= 1.0 {
                            // At the slip limit (or skidding): its speed does not move the traction.
                            (tl_n, 0.0)
                        } else {
                            let ch = self.numeric_scale[h] / n[h];
                            let cl = self.numeric_scale[l] / n[l];
                            // Ground speeds; the light wheel's circumferential speed w = v/(1 − s).
                            let (v_l, v_h) = (k.u_w[l], k.u_w[h]);
                            let w = v_l / (1.0 - sl);
                            // dT/dw of the light wheel.
                            let tw = 0.3 * cl * (MAX_GROSS_TRACTION - t.abs() / n[l]) * n[l] * v_l / (w * w);
                            // The heavy wheel's speed V_H(T, N_h) = v_h/(1 − s_h).
                            let one_minus = (1.0 - sh).max(1e-12);
                            let f = t.abs() / (MAX_GROSS_TRACTION * n[h]);
                            let (v_t, v_n) = if f >= 1.0 || sh.abs() >= 1.0 {
                                (0.0, 0.0)
                            } else {
                                let ds_dt = dslip_dtraction(ch, t / n[h]) / n[h];
                                let ds_dn = (sh - (f / (0.3 * ch * (1.0 - f))).copysign(t)) / n[h];
                                let k = v_h / (one_minus * one_minus);
                                (k * ds_dt, k * ds_dn)
                            };
                            // g(w) = (w + V_H(T_L(w)))/2 − rω = 0 moves w with the loads.
                            let g_w = 0.5 * (1.0 + v_t * tw);
                            let w_l = -0.5 * v_t * tl_n / g_w;
                            let w_h = -0.5 * v_n / g_w;
                            (tl_n + tw * w_l, tw * w_h)
                        };
                        dt[l] = [t_l, t_h];
                        dt[h] = [t_h, t_l];
                    } else {
                        for i in [a, b] {
                            if n[i] > 0.0 {
                                dt[i][0] = at_slip(i, tyres[i].slip, tyres[i].traction);
                            }
                        }
                    }
                }
            }
        }
        dt
    }

    /// Gross traction and slip of each wheel.
    fn drive_forces(&self, value: f64, u_w: &[f64; 4], n: &[f64; 4], cn: &[f64; 4]) -> ([f64; 4], [f64; 4]) {
        let mut t = [0.0; 4];
        let mut s = [0.0; 4];
        match self.drive_kind {
            DriveKind::None => {}
            DriveKind::Slip => {
                for i in 0..4 {
                    if self.driven[i] && n[i] > 0.0 {
                        s[i] = value;
                        t[i] = gross_traction_coefficient(cn[i], value) * n[i];
                    }
                }
            }
            DriveKind::Torque => {
                for axle in [[0usize, 1], [2, 3]] {
                    if !self.driven[axle[0]] {
                        continue;
                    }
                    // Open differential: equal torque, limited by the wheel with less grip.
                    let per_wheel = value / self.n_driven;
                    let cap = axle
                        .iter()
                        .map(|&i| {
                            if n[i] > 0.0 {
                                gross_traction_coefficient(cn[i], 1.0) * n[i] * self.rolling_radius[i]
                            } else {
                                0.0
                            }
                        })
                        .fold(f64::INFINITY, f64::min);
                    let q = per_wheel.clamp(-cap, cap);
                    for &i in &axle {
                        if n[i] > 0.0 {
                            t[i] = q / self.rolling_radius[i];
                            s[i] = slip_for_traction(cn[i], t[i] / n[i]);
                        }
                    }
                }
            }
            DriveKind::WheelSpeed => {
                for axle in [[0usize, 1], [2, 3]] {
                    if !self.driven[axle[0]] {
                        continue;
                    }
                    let open = self.differential == Differential::Open;
                    let (ta, sa) = if open && u_w[axle[0]] > 0.0 && u_w[axle[1]] > 0.0 {
                        open_differential(
                            value,
                            [u_w[axle[0]], u_w[axle[1]]],
                            [n[axle[0]], n[axle[1]]],
                            [cn[axle[0]], cn[axle[1]]],
                            &self.differential_guess[axle[0] / 2],
                        )
                    } else {
                        // Locked (or a wheel not rolling forward): each wheel at the imposed speed.
                        let mut ta = [0.0; 2];
                        let mut sa = [0.0; 2];
                        for k in 0..2 {
                            let i = axle[k];
                            if n[i] > 0.0 {
                                sa[k] = wheel_speed_slip(u_w[i], value);
                                ta[k] = gross_traction_coefficient(cn[i], sa[k]) * n[i];
                            }
                        }
                        (ta, sa)
                    };
                    for k in 0..2 {
                        t[axle[k]] = ta[k];
                        s[axle[k]] = sa[k];
                    }
                }
            }
        }
        (t, s)
    }
}

/// The state derivative from the accelerations in vehicle axes.
fn state_derivative(y: &State, a_x: f64, a_y: f64, r_dot: f64, (s, c): (f64, f64), speed: f64) -> State {
    let [u, v, r, ..] = *y;
    // `a_x` is already held at zero or above at rest (see `load_map`).
    [a_x + v * r, a_y - u * r, r_dot, u * c - v * s, u * s + v * c, r, speed]
}

/// One trial of the load map: the loads it gives, the tyre forces and the
/// accelerations `[a_x, a_y, ṙ]`.
type Trial = (Loads, [TyreForces; 4], [f64; 3]);

/// The largest difference of two load vectors.
fn max_change(a: &[f64; 4], b: &[f64; 4]) -> f64 {
    a.iter().zip(b).fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
}

/// The largest entry of a residual.
fn norm(f: &[f64; 4]) -> f64 {
    f.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// The load-transfer problem of one evaluation of [`Vehicle::evaluate`]: the
/// load map at one state with the record its trials keep (the map calls
/// counted, the trial closest to a fixed point, whether the support changed
/// between trials). Each solution phase continues from the loads the one
/// before stopped at.
struct LoadProblem<'a> {
    vehicle: &'a Vehicle,
    y: &'a State,
    kin: Kinematics,
    inp: &'a InputValues,
    /// The convergence tolerance on the loads, N.
    tol: f64,
    /// Iterations of every phase together (after the exact Newton phase).
    iterations: usize,
    /// Maps of the exact Newton phase.
    exact_iterations: usize,
    /// The open differentials' warm starts at the start of the evaluation.
    differential_start: [f64; 2],
    /// The lifted wheel of the first trial.
    first_lifted: Option<Option<usize>>,
    /// A trial had no feasible support, or its lifted wheel differed from the first's.
    support_changed: bool,
    /// The trial with the smallest residual and that residual, N, for the last resort.
    closest: (f64, Option<Trial>),
}

impl<'a> LoadProblem<'a> {
    fn new(vehicle: &'a Vehicle, y: &'a State, inp: &'a InputValues) -> LoadProblem<'a> {
        LoadProblem {
            vehicle,
            y,
            kin: vehicle.kinematics(y, inp),
            inp,
            tol: LOAD_TOLERANCE * vehicle.loads.weight,
            iterations: 0,
            exact_iterations: 0,
            differential_start: vehicle.differential_guess.each_ref().map(|c| c.get()),
            first_lifted: None,
            support_changed: false,
            closest: (f64::INFINITY, None),
        }
    }

    /// The load map at `n`, recorded.
    fn map(&mut self, n: &[f64; 4]) -> Trial {
        let out = self.vehicle.load_map(self.y, &self.kin, self.inp, n);
        let size = max_change(&out.0.active, n);
        if size < self.closest.0 {
            self.closest = (size, Some(out));
        }
        match self.first_lifted {
            None => self.first_lifted = Some(out.0.lifted),
            Some(l) if l != out.0.lifted => self.support_changed = true,
            _ => {}
        }
        if !out.0.feasible {
            self.support_changed = true;
        }
        out
    }

    /// Newton's method with the Jacobian of the load map in closed form
    /// (`Vehicle::load_jacobian`): the loads are affine in the accelerations
    /// and the front tyres' side force, and each tyre's forces are smooth in
    /// its own load away from the friction limits, so from the last
    /// evaluation's loads it reaches the tolerance in two maps in nearly
    /// every evaluation, where the accelerated iteration took three or four
    /// (docs/validation.md §9, Speed). `None` (the other
    /// phases then start afresh) where the support changes, a step does not
    /// halve the residual (a friction limit's kink) or the iterations run out.
    fn exact_newton(
        &mut self,
        n: &mut [f64; 4],
        tyres: &mut [TyreForces; 4],
        stage: bool,
    ) -> Option<(Loads, [f64; 3])> {
        let v = self.vehicle;
        let mut lifted = None;
        let mut last = f64::INFINITY;
        for _ in 0..EXACT_NEWTON_ITERATIONS {
            self.exact_iterations += 1;
            let (loads, acc) = v.load_map_into(self.y, &self.kin, self.inp, n, tyres);
            if !loads.feasible || lifted.is_some_and(|l| l != loads.lifted) {
                return None;
            }
            lifted = Some(loads.lifted);
            let change = max_change(&loads.active, n);
            if change <= self.tol {
                return Some((loads, acc));
            }
            if !change.is_finite() || change > 0.5 * last {
                return None;
            }
            last = change;
            let (jac, rates) = v.load_jacobian(self.y, &self.kin, self.inp, n, &loads, tyres);
            let a: [[f64; 4]; 4] =
                std::array::from_fn(|i| std::array::from_fn(|k| if i == k { 1.0 } else { 0.0 } - jac[i][k]));
            let b: [f64; 4] = std::array::from_fn(|i| loads.active[i] - n[i]);
            let step = solve(&a, &b, Pivoting::Partial { min_pivot: 1e-12 }, RowFactor::Quotient)?;
            let w = v.loads.weight;
            if stage
                && change <= LINEAR_STAGE_RESIDUAL * w
                && (change <= LINEAR_STAGE_RESIDUAL_CLAMPED * w || !v.side_force_clamped(&self.kin, n, tyres))
                && v.branches_hold(self.y, &self.kin, self.inp, n, &step, &loads, tyres)
            {
                // The step's end to first order: the map is smooth on the
                // way, so what mapping it again would give differs by the
                // residual it would show, about `0.1 r²` (see
                // LINEAR_STAGE_RESIDUAL). The loads there are `n + step` (the
                // map's value to first order); the four-contact loads and the
                // tyre forces stay those of `n` (a stage uses neither).
                let ahead = |k: usize| acc[k] + (0..4).map(|c| rates[c][k] * step[c]).sum::<f64>();
                for (x, d) in n.iter_mut().zip(step) {
                    *x += d;
                }
                let ahead_loads = Loads { active: *n, ..loads };
                return Some((ahead_loads, [ahead(0), ahead(1), ahead(2)]));
            }
            for (x, d) in n.iter_mut().zip(step) {
                *x += d;
            }
        }
        None
    }

    /// Forget the trials of the exact Newton phase (see [`LoadProblem::exact_newton`]):
    /// the record, the iteration count and the differentials' warm starts
    /// are those of a fresh problem.
    fn restart(&mut self) {
        self.iterations = 0;
        self.first_lifted = None;
        self.support_changed = false;
        self.closest = (f64::INFINITY, None);
        for (c, v) in self.vehicle.differential_guess.iter().zip(self.differential_start) {
            c.set(v);
        }
    }

    /// The residual `G(n) − n` and the trial at `n`.
    fn residual(&mut self, n: &[f64; 4]) -> ([f64; 4], Trial) {
        let (l, t, a) = self.map(n);
        let f = [
            l.active[0] - n[0],
            l.active[1] - n[1],
            l.active[2] - n[2],
            l.active[3] - n[3],
        ];
        (f, (l, t, a))
    }

    /// Anderson acceleration (depth 3) of the iteration n ← G(n): the next
    /// loads combine the last maps so as to cancel the residual f = G(n) − n
    /// in the span of its recent changes. On this four-unknown problem it
    /// converges in a few maps where plain iteration contracts slowly or
    /// oscillates (a driven wheel on its friction circle).
    fn anderson(&mut self, n: &mut [f64; 4]) -> Option<Trial> {
        let mut anderson = Anderson::default();
        let mut best = f64::INFINITY;
        while self.iterations < ANDERSON_ITERATIONS {
            self.iterations += 1;
            let (loads, tyres, acc) = self.map(n);
            let change = max_change(&loads.active, n);
            if change <= self.tol {
                return Some((loads, tyres, acc));
            }
            if !change.is_finite() {
                break;
            }
            if change > 4.0 * best {
                // Diverging: forget the history and take a plain step.
                anderson = Anderson::default();
            }
            best = best.min(change);
            *n = anderson.next(n, &loads.active);
        }
        None
    }

    /// Newton's method with a finite-difference Jacobian and backtracking.
    fn newton(&mut self, n: &mut [f64; 4]) -> Option<Trial> {
        let weight = self.vehicle.loads.weight;
        let (mut f, mut at) = self.residual(n);
        let mut best = norm(&f);
        let mut stalled = 0;
        for _ in 0..LOAD_NEWTON_ITERATIONS {
            self.iterations += 1;
            let size = norm(&f);
            if size <= self.tol {
                return Some(at);
            }
            // A kink of the map (a brake reaching its friction limit, the
            // friction circle) can leave the Jacobian wrong on one side and
            // Newton creeping: hand over to the damped iteration.
            if size < 0.5 * best {
                best = size;
                stalled = 0;
            } else {
                stalled += 1;
                if stalled >= 4 {
                    break;
                }
            }
            let eps = if stalled > 0 { 1e-4 } else { 1e-7 } * weight;
            let mut jac = nalgebra::Matrix4::<f64>::zeros();
            for k in 0..4 {
                let mut np = *n;
                np[k] += eps;
                let (fp, _) = self.residual(&np);
                for i in 0..4 {
                    jac[(i, k)] = (fp[i] - f[i]) / eps;
                }
            }
            let rhs = nalgebra::Vector4::new(-f[0], -f[1], -f[2], -f[3]);
            let step = jac.lu().solve(&rhs)?;
            let f0 = norm(&f);
            let mut lambda = 1.0;
            loop {
                let trial = [
                    n[0] + lambda * step[0],
                    n[1] + lambda * step[1],
                    n[2] + lambda * step[2],
                    n[3] + lambda * step[3],
                ];
                let (ft, att) = self.residual(&trial);
                if norm(&ft) < (1.0 - 1e-4 * lambda) * f0 || lambda < 1.0 / 64.0 {
                    *n = trial;
                    f = ft;
                    at = att;
                    break;
                }
                lambda *= 0.5;
            }
        }
        None
    }

    /// Damped iteration n ← n + ω (G(n) − n) with the relaxation halved
    /// whenever the residual grows: it converges for a continuous map whose
    /// slopes plain iteration or Newton cannot handle.
    fn damped(&mut self, n: &mut [f64; 4]) -> Option<Trial> {
        let (mut f, mut at) = self.residual(n);
        let mut omega = 0.5;
        for _ in 0..LOAD_DAMPED_ITERATIONS {
            self.iterations += 1;
            let size = norm(&f);
            if size <= self.tol {
                return Some(at);
            }
            let trial = [
                n[0] + omega * f[0],
                n[1] + omega * f[1],
                n[2] + omega * f[2],
                n[3] + omega * f[3],
            ];
            let (ft, att) = self.residual(&trial);
            if norm(&ft) < size || omega < 1e-3 {
                *n = trial;
                f = ft;
                at = att;
                omega = (1.5 * omega).min(1.0);
            } else {
                omega *= 0.5;
            }
        }
        None
    }

    /// Last resort: a tyre working right at its friction limit puts a kink
    /// into the map next to a fixed point that plain iteration is repelled
    /// from (the outer tyres' side force feeding its own load transfer
    /// through the pivot), and Newton then stalls a little above the
    /// tolerance. The closest trial, with its residual (N), while that is
    /// within `limit`.
    fn closest_within(&self, limit: f64) -> Option<(f64, Trial)> {
        match self.closest {
            (size, Some(trial)) if size <= limit => Some((size, trial)),
            _ => None,
        }
    }
}

/// Wheel loads in a steady level turn, N, in the order of
/// [`Tractor::corners`] (rear-right, rear-left, front-right, front-left):
/// the load-transfer model of the handling run with a lateral acceleration
/// `a_y` at the CoG (m/s², + = turning left), no longitudinal or yaw
/// acceleration, and the tyre side forces shared between the axles as their
/// static loads (the yaw balance of a steady turn). The four-contact
/// solution, negative past a wheel's lift. `g` in m/s².
///
/// ```
/// # let text = r#"
/// # schema = "overturn.tractor.v1"
/// # name = "box"
/// # kind = "wheeled"
/// # [mass]
/// # total_kg = 3000.0
/// # cog_m = [0.9, 0.0, 0.9]
/// # [envelope]
/// # length_m = 3.6
/// # width_m = 2.0
/// # height_m = 2.5
/// # [wheels]
/// # wheelbase_m = 2.2
/// # front_track_m = 1.6
/// # rear_track_m = 1.6
/// # front_tyre = { radius_m = 0.45, width_m = 0.3 }
/// # rear_tyre = { radius_m = 0.75, width_m = 0.45 }
/// # "#;
/// let t = overturn_model::Tractor::from_toml_str(text, "box.toml").unwrap();
/// // Rigid axles, equal tracks: the inner side's total load vanishes at
/// // a_y = g (t/2)/h; with equal tyre springs the lighter front axle's inner
/// // wheel has lifted before.
/// let a = 9.81 * 0.8 / 0.9;
/// let n = overturn_planar::steady_turn_loads(&t, a, 9.81).unwrap();
/// assert!((n[1] + n[3]).abs() < 1e-9 && n[3] < 0.0);
/// ```
pub fn steady_turn_loads(tractor: &Tractor, a_y: f64, g: f64) -> Result<[f64; 4], PlanarError> {
    let loads = LoadModel::new(tractor, &WheelLayout::of(tractor)?, g, &mut Vec::new())?;
    let front_share = tractor.cog.x / loads.wheelbase;
    let fy_front = tractor.mass * a_y * front_share;
    Ok(loads.solve(g, 0.0, a_y, fy_front, a_y).four)
}

/// Where the friction circle's edge is replaced by its chord (fraction of μN).
const CIRCLE_CHORD_START: f64 = 0.95;

/// Side-force capacity per `μN` left by a longitudinal force `x·μN`: the
/// friction circle `√(1 − x²)`, with its last 5 % (`|x| > 0.95`) replaced by
/// the chord down to zero at `|x| = 1`. The circle's edge has an infinite
/// slope, which leaves the load-transfer problem without a usable derivative
/// when a brake works right at its friction limit; the chord lowers the
/// capacity there by at most 0.16 μN·(1 − |x|)/0.05 (under 5 % of μN) and keeps
/// the slope below 6.3.
#[inline]
fn side_force_capacity(x: f64) -> f64 {
    let a = x.abs().min(1.0);
    if a <= CIRCLE_CHORD_START {
        (1.0 - a * a).sqrt()
    } else {
        (1.0 - CIRCLE_CHORD_START * CIRCLE_CHORD_START).sqrt() * (1.0 - a) / (1.0 - CIRCLE_CHORD_START)
    }
}

/// Front-wheel angles `(left, right)` for an Ackermann reference angle `delta`
/// with `k = t_f/(2L)`: `tan δ_l = tan δ/(1 − k tan δ)`, `tan δ_r = tan δ/(1 + k tan δ)`.
#[inline]
pub(crate) fn ackermann(delta: f64, k: f64) -> (f64, f64) {
    let t = delta.tan();
    (t.atan2(1.0 - k * t), t.atan2(1.0 + k * t))
}

/// Slip `s = 1 − v/(r ω)` of a wheel rolling forward at `v` with
/// circumferential speed `rw`, limited to `[−1, 1]`; a wheel speed of zero
/// means the clutch is disengaged and the wheel rolls freely (slip 0).
#[inline]
fn wheel_speed_slip(v: f64, rw: f64) -> f64 {
    if rw > 0.0 {
        (1.0 - v / rw).clamp(-1.0, 1.0)
    } else {
        0.0
    }
}

/// Open differential with the mean circumferential speed `rw` imposed: both
/// wheels carry the same gross traction `T`. The unknown is the
/// circumferential speed `w` of the wheel with less grip (`L`); its traction
/// `T_L(w)` fixes the other wheel's slip and speed `V_H(T)`, and
/// `g(w) = (w + V_H(T_L(w)))/2 − rw` rises with slope at least 1/2 from
/// small slip up to wheel spin, so Newton (bisection-safeguarded) converges in
/// a few steps, to round-off: the outer load iteration needs this solve free
/// of noise. A wheel off the ground spins freely and the axle drives nothing.
fn open_differential(
    rw: f64,
    v: [f64; 2],
    n: [f64; 2],
    cn: [f64; 2],
    guess: &std::cell::Cell<f64>,
) -> ([f64; 2], [f64; 2]) {
    if n[0] <= 0.0 || n[1] <= 0.0 || rw <= 0.0 {
        return ([0.0; 2], [0.0; 2]);
    }
    // Both wheels of an axle have the same tyre on the same soil, so the one
    // with less grip (the lower spin limit μ_T(1)·N) is the one with less load.
    let (l, h) = if n[0] <= n[1] { (0, 1) } else { (1, 0) };
    // The light wheel at speed w: traction and dT/dw (one exponential).
    let light = |w: f64| -> (f64, f64, f64) {
        let s = (1.0 - v[l] / w).clamp(-1.0, 1.0);
        let c = 0.3 * cn[l];
        let em = (-c * s.abs()).exp_m1();
        let t = (-0.75 * em * n[l]).copysign(s);
        let dt = if s.abs() < 1.0 {
            0.75 * c * (1.0 + em) * n[l] * v[l] / (w * w)
        } else {
            0.0
        };
        (t, dt, s)
    };
    // The heavy wheel at traction t: slip, speed and dV/dT.
    let heavy = |t: f64| -> (f64, f64, f64) {
        let s = slip_for_traction(cn[h], t / n[h]);
        let one_minus = (1.0 - s).max(1e-12);
        let speed = v[h] / one_minus;
        let dv = v[h] / (one_minus * one_minus) * dslip_dtraction(cn[h], t / n[h]) / n[h];
        (s, speed, dv)
    };
    // g(w), g'(w), the traction, the slips, dT/dw.
    let g = |w: f64| -> (f64, f64, f64, [f64; 2], f64) {
        let (t, dt, sl) = light(w);
        let (sh, vh, dv) = heavy(t);
        let mut slips = [0.0; 2];
        slips[l] = sl;
        slips[h] = sh;
        (0.5 * (w + vh) - rw, 0.5 * (1.0 + dv * dt), t, slips, dt)
    };
    let (mut lo, mut hi) = (0.5 * v[l], 2.0 * rw);
    // Skidding at the slip limit is possible only when the wheels turn well
    // below the ground speed (at lo the heavy wheel is slower than the ground).
    if hi <= lo || rw < 0.5 * (0.5 * v[l] + v[h]) {
        let (g_lo, _, t_lo, s_lo, _) = g(lo);
        if hi <= lo || g_lo >= 0.0 {
            return ([t_lo; 2], s_lo);
        }
    }
    // Start from equal slips, exact for equal wheels.
    // Start from the last solution's ratio to equal slips (1 for equal wheels).
    let equal = rw * 2.0 * v[l] / (v[0] + v[1]);
    let mut w = (equal * guess.get()).clamp(lo, hi);
    let mut out = g(w);
    for _ in 0..100 {
        let (val, der, t, slips, dt) = out;
        if val == 0.0 {
            break;
        }
        if val > 0.0 {
            hi = w;
        } else {
            lo = w;
        }
        let mut next = w - val / der;
        let newton = next.is_finite() && next >= lo && next <= hi;
        if !newton {
            next = 0.5 * (lo + hi);
        }
        let step = next - w;
        if newton && step.abs() <= 1e-8 * rw {
            // After a Newton step below 1e-8 of the speed the error, of the
            // order of its square, is at round-off, and so is that of the
            // traction and slips taken there to first order (no exponential
            // and logarithm more).
            let t1 = t + dt * step;
            let mut s1 = slips;
            s1[l] = (1.0 - v[l] / next).clamp(-1.0, 1.0);
            if slips[h].abs() < 1.0 {
                s1[h] = (slips[h] + dslip_dtraction(cn[h], t / n[h]) / n[h] * (t1 - t)).clamp(-1.0, 1.0);
            }
            w = next;
            out = (0.0, der, t1, s1, dt);
            break;
        }
        w = next;
        out = g(w);
        if hi - lo <= 4.0 * f64::EPSILON * rw {
            break;
        }
    }
    guess.set(w / equal);
    ([out.2; 2], out.3)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ackermann_geometry() {
        // Turn centre on the rear axle line: cot δ_l − cot δ_r = −t_f/L.
        let (l, tf) = (2.3, 1.85);
        let d = 0.3f64;
        let (dl, dr) = ackermann(d, 0.5 * tf / l);
        assert!(dl > d && dr < d);
        assert!(((1.0 / dr.tan() - 1.0 / dl.tan()) - tf / l).abs() < 1e-12);
        let (ml, mr) = ackermann(-d, 0.5 * tf / l);
        assert!((ml + dr).abs() < 1e-15 && (mr + dl).abs() < 1e-15);
    }

    #[test]
    fn at_most_one_three_wheel_support_carries_the_tractor() {
        // Pivoting front axle, left turns with braking and driving: wherever
        // the four-wheel solution pulls both inner wheels down, dropping
        // either leaves a negative load on the other except on one of them
        // at most (see `LoadModel::solve`): the lifted wheel cannot jump
        // between two feasible supports.
        let text = include_str!("../../../examples/narrow_track_4wd.toml");
        let t = Tractor::from_toml_str(text, "narrow_track_4wd.toml").unwrap();
        let g = 9.80665;
        let m = LoadModel::new(&t, &WheelLayout::of(&t).unwrap(), g, &mut Vec::new()).unwrap();
        let mut both_negative = 0;
        for i in 0..60 {
            let a_y = 3.0 + 0.1 * i as f64;
            for j in 0..21 {
                let a_x = -5.0 + 0.5 * j as f64;
                for k in 0..41 {
                    // Front tyres' share of the side force, from none to twice all of it.
                    let fy_front = t.mass * a_y * 0.05 * k as f64;
                    let l = m.solve(g, a_x, a_y, fy_front, a_y);
                    if l.four[1] < 0.0 && l.four[3] < 0.0 {
                        both_negative += 1;
                        let feasible = [1usize, 3]
                            .iter()
                            .filter(|&&j| {
                                let nv = m.three[j] * Vector3::from(m.rhs(a_x, a_y));
                                nv.min() >= 0.0
                            })
                            .count();
                        assert!(feasible <= 1, "a_y {a_y}, a_x {a_x}, front {fy_front}");
                        assert_eq!(l.feasible, feasible == 1);
                    }
                }
            }
        }
        assert!(both_negative > 100, "{both_negative}");
    }

    /// The closed-form Jacobian of the load map against central differences
    /// of the map, at the fixed point of states in turns: every drive
    /// (none, slip, torque, wheel speed with a locked and an open
    /// differential, one and both axles), braking, both supports, on four
    /// wheels and on three (a wheel lifted).
    #[test]
    fn load_jacobian_matches_differences() {
        use crate::scenario::{Axles, Differential, DriveInput, Preset, PresetOptions};
        use crate::table::PiecewiseLinear;
        use crate::terramechanics::TractionSoil;
        let mut worst: f64 = 0.0;
        let (mut compared, mut lifted) = (0, 0);
        for (file, text) in [
            (
                "reference_4wd.toml",
                include_str!("../../../examples/reference_4wd.toml"),
            ),
            ("rigid_box.toml", include_str!("../../../examples/rigid_box.toml")),
            (
                "narrow_track_4wd.toml",
                include_str!("../../../examples/narrow_track_4wd.toml"),
            ),
        ] {
            let t = Tractor::from_toml_str(text, file).unwrap();
            for case in 0..12 {
                let mut s = Scenario::preset(Preset::JTurn, &t, &PresetOptions::default());
                s.soil = TractionSoil::preset(if case % 2 == 0 { "firm_soil" } else { "tilled_soil" }).unwrap();
                let (input, differential) = match case / 2 {
                    0 => (
                        DriveInput::WheelSpeed(PiecewiseLinear::constant(6.3)),
                        Differential::Locked,
                    ),
                    1 => (
                        DriveInput::WheelSpeed(PiecewiseLinear::constant(6.3)),
                        Differential::Open,
                    ),
                    2 => (DriveInput::Slip(PiecewiseLinear::constant(0.08)), Differential::Open),
                    3 => (
                        DriveInput::Torque(PiecewiseLinear::constant(9000.0)),
                        Differential::Open,
                    ),
                    4 => (
                        DriveInput::Torque(PiecewiseLinear::constant(90000.0)),
                        Differential::Open,
                    ),
                    _ => (DriveInput::None, Differential::Open),
                };
                s.drive.input = input;
                s.drive.differential = differential;
                s.drive.axles = if case % 3 == 0 { Axles::All } else { Axles::Rear };
                if case == 10 || case == 11 {
                    s.braking.force = PiecewiseLinear::constant(0.2 * t.mass * 9.81);
                }
                let veh = Vehicle::new(&t, &s).unwrap();
                let p = veh.step_inputs(&s, 2.0);
                let inp = veh.input_values(&p, 2.0);
                for (u, v, r) in [
                    (6.0, -0.2, 0.5),
                    (6.2, 0.1, -0.3),
                    (4.0, -0.4, 0.9),
                    (8.0, -1.6, 1.4),
                    (9.0, 1.8, -1.5),
                ] {
                    let y: State = [u, v, r, 0.0, 0.0, 0.0, 0.0];
                    let mut guess = veh.static_loads;
                    let e = veh.evaluate(0.0, &y, &inp, &mut guess).unwrap();
                    let kin = veh.kinematics(&y, &inp);
                    // Just off the fixed point.
                    let n: [f64; 4] = std::array::from_fn(|i| e.loads.active[i] * (1.0 + 1e-4 * (i as f64 - 1.5)));
                    let (loads, tyres, _) = veh.load_map(&y, &kin, &inp, &n);
                    if loads.lifted.is_some() {
                        lifted += 1;
                    }
                    let (jac, _) = veh.load_jacobian(&y, &kin, &inp, &n, &loads, &tyres);
                    let scale = 1.0 + jac.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
                    // A lifted wheel's load is zero at the fixed point, where its
                    // tyre's forces have a kink (none below zero load): the
                    // differences across it are no derivative, so its column is
                    // not compared.
                    for k in (0..4).filter(|&k| loads.lifted != Some(k)) {
                        let h = 1e-3;
                        let at = |d: f64| {
                            let mut m = n;
                            m[k] += d;
                            veh.load_map(&y, &kin, &inp, &m).0.active
                        };
                        let (plus, minus) = (at(h), at(-h));
                        for i in 0..4 {
                            let fd = (plus[i] - minus[i]) / (2.0 * h);
                            let d = (fd - jac[i][k]).abs() / scale;
                            // 1e-6 of the largest entry: the differences' round-off is
                            // about 1e-16 of a load (3e4 N) over h (1e-3 N), 3e-9, and
                            // their truncation smaller (obtained 4.8e-9); a wrong
                            // term of the Jacobian shows at 1e-4 or more.
                            assert!(
                                d < 1e-6,
                                "{file} case {case} ({u}, {v}, {r}): J[{i}][{k}] {} vs {fd}",
                                jac[i][k]
                            );
                            worst = worst.max(d);
                        }
                    }
                    compared += 1;
                }
            }
        }
        // 180 states compared, 20 of them on three wheels (validation.md §9): a
        // change of the cases shows as other counts.
        assert_eq!(
            (compared, lifted),
            (180, 20),
            "states compared, lifted; largest difference {worst:.1e}"
        );
    }

    /// The stiffest mode of the tyre damping against the closed form of a
    /// decoupled case, and between the trace's third and the trace in turns.
    /// Straight running on a locked rear axle driven at a wheel speed: both
    /// rear wheels carry the same load and slip, so the traction's yaw terms
    /// cancel and the forward mode `Σ ∂T/∂u_w / M` stands alone beside the
    /// lateral–yaw pair (a 2×2 eigenvalue).
    #[test]
    fn the_stiffest_decay_rate_is_the_damping_eigenvalue() {
        let t = Tractor::from_toml_str(
            include_str!("../../../examples/reference_4wd.toml"),
            "reference_4wd.toml",
        )
        .unwrap();
        // Its J-turn at 9 m/s on high grip, the rear differential locked.
        let s = Scenario::from_toml_str(
            include_str!("../../../examples/handling_j_turn.toml"),
            "handling_j_turn.toml",
        )
        .unwrap();
        let veh = Vehicle::new(&t, &s).unwrap();
        let p = veh.step_inputs(&s, 0.0);
        let inp = veh.input_values(&p, 0.0);
        let y: State = [9.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        let mut guess = veh.static_loads;
        let e = veh.evaluate(0.0, &y, &inp, &mut guess).unwrap();
        let (mut forward, mut vv, mut vr, mut rr) = (0.0, 0.0, 0.0, 0.0);
        for i in 0..4 {
            let (side, drive) = veh.wheel_damping(&y, &inp, &e, i).unwrap();
            let (rx, ry) = veh.rho[i];
            vv += side / veh.mass;
            vr += side * rx / (veh.mass * veh.izz).sqrt();
            rr += side * rx * rx / veh.izz;
            if let Some(dt) = drive {
                forward += dt / veh.mass;
                rr += dt * ry * ry / veh.izz;
            }
        }
        let pair = 0.5 * (vv + rr) + (0.25 * (vv - rr) * (vv - rr) + vr * vr).sqrt();
        let exact = forward.max(pair);
        let trace = veh.decay_rate_bound(&y, &inp, &e);
        let stiffest = veh.stiffest_decay_rate(&y, &inp, &e, trace);
        // 1e-9 relative: the rear loads and slips agree to round-off, not
        // exactly, which couples the modes by about 1e-16 of their rates.
        assert!((stiffest - exact).abs() <= 1e-9 * exact, "{stiffest} against {exact}");
        // The case the eigenvalue is for: the trace adds the forward and the yaw mode.
        assert!(
            forward > 100.0 && stiffest < 0.7 * trace,
            "{forward}, {stiffest}, {trace}"
        );
        // The J-turn example's straight run (docs/validation.md §9): the
        // trace 768/s, its stiffest mode 452/s (±1/s: quoted to the unit).
        assert!(
            (trace - 768.0).abs() < 1.0 && (stiffest - 452.0).abs() < 1.0,
            "{trace}, {stiffest}"
        );
        // In turns, with or without the drive: the largest eigenvalue of the
        // damping matrix built here from the wheels' coefficients, by
        // nalgebra's symmetric eigensolver (1e-9 relative), which the trace
        // bounds from above and a third of it from below (the coefficients'
        // sum over the modes: `decay_rate_bound` sums the same terms).
        for (u, v, r) in [(6.0, -0.2, 0.5), (4.0, -0.4, 0.9), (8.0, -1.6, 1.4), (0.05, 0.01, 0.02)] {
            let y: State = [u, v, r, 0.0, 0.0, 0.0, 0.0];
            let e = veh.evaluate(0.0, &y, &inp, &mut guess).unwrap();
            let trace = veh.decay_rate_bound(&y, &inp, &e);
            let stiffest = veh.stiffest_decay_rate(&y, &inp, &e, f64::INFINITY);
            let mut d = nalgebra::Matrix3::<f64>::zeros();
            for i in 0..4 {
                let Some((side, drive)) = veh.wheel_damping(&y, &inp, &e, i) else {
                    continue;
                };
                let (rx, ry) = veh.rho[i];
                let g = nalgebra::Vector3::new(0.0, 1.0 / veh.mass.sqrt(), rx / veh.izz.sqrt());
                d += side * g * g.transpose();
                if let Some(dt) = drive {
                    let g = nalgebra::Vector3::new(1.0 / veh.mass.sqrt(), 0.0, -ry / veh.izz.sqrt());
                    d += dt * g * g.transpose();
                }
            }
            let exact = d.symmetric_eigenvalues().max();
            assert!(
                (stiffest - exact).abs() <= 1e-9 * exact,
                "({u}, {v}, {r}): {stiffest} against {exact}"
            );
            assert!(
                (d.trace() - trace).abs() <= 1e-9 * trace
                    && stiffest <= trace
                    && stiffest >= trace / 3.0 * (1.0 - 1e-12),
                "({u}, {v}, {r}): {stiffest}, {trace}, {}",
                d.trace()
            );
        }
    }

    /// The first-order end of an RK4 stage's Newton step against the mapped
    /// solve, from the same guesses a little off the fixed point (first
    /// residuals of 1e-9 to about 5e-7 of the weight), on the states and drives
    /// of `load_jacobian_matches_differences` that allow it (a locked and an
    /// open axle at a wheel speed, a slip drive, none, braking).
    #[test]
    fn first_order_stage_loads_match_the_mapped_solve() {
        use crate::scenario::{Differential, DriveInput, Preset, PresetOptions};
        use crate::table::PiecewiseLinear;
        let mut worst: f64 = 0.0;
        let (mut compared, mut first_order) = (0, 0);
        for (file, text) in [
            (
                "reference_4wd.toml",
                include_str!("../../../examples/reference_4wd.toml"),
            ),
            ("rigid_box.toml", include_str!("../../../examples/rigid_box.toml")),
        ] {
            let t = Tractor::from_toml_str(text, file).unwrap();
            for case in 0..5 {
                let mut s = Scenario::preset(Preset::JTurn, &t, &PresetOptions::default());
                s.drive.input = match case {
                    0 | 4 => DriveInput::WheelSpeed(PiecewiseLinear::constant(6.3)),
                    1 => DriveInput::Slip(PiecewiseLinear::constant(0.08)),
                    _ => DriveInput::None,
                };
                // The wheel speed on a locked axle and on an open one.
                s.drive.differential = if case == 0 {
                    Differential::Locked
                } else {
                    Differential::Open
                };
                if case == 3 {
                    s.braking.force = PiecewiseLinear::constant(0.2 * t.mass * 9.81);
                }
                let veh = Vehicle::new(&t, &s).unwrap();
                assert!(veh.first_order_stages());
                let p = veh.step_inputs(&s, 2.0);
                let inp = veh.input_values(&p, 2.0);
                let w = veh.loads.weight;
                for (u, v, r) in [(6.0, -0.2, 0.5), (6.2, 0.1, -0.3), (4.0, -0.4, 0.9), (8.0, -1.6, 1.4)] {
                    let y: State = [u, v, r, 0.0, 0.0, 0.0, 0.0];
                    let mut fixed = veh.static_loads;
                    veh.evaluate(0.0, &y, &inp, &mut fixed).unwrap();
                    for off in [1e-9, 1e-8, 3e-8, 3e-7] {
                        let start: [f64; 4] = std::array::from_fn(|i| (fixed[i] + off * w * (i as f64 - 1.5)).max(0.0));
                        let (mut g1, mut g2) = (start, start);
                        let mut e1 = Evaluation::empty();
                        let mut e2 = Evaluation::empty();
                        veh.evaluate_into(0.0, &y, &inp, &mut g1, true, &mut e1).unwrap();
                        veh.evaluate_into(0.0, &y, &inp, &mut g2, false, &mut e2).unwrap();
                        if e1.iterations < e2.iterations {
                            first_order += 1;
                        }
                        // Both within the load tolerance (1e-12 of the weight) of the
                        // fixed point, the first-order one by the residual the next map
                        // would show (about 0.1 r², 1e-14 at r = 3e-7): accelerations
                        // within 1e-11 g, loads within 1e-11 of the weight (obtained
                        // 2.2e-15, in 117 of the 160 starts).
                        let acc = (0..3).map(|k| (e1.deriv[k] - e2.deriv[k]).abs() / 9.81);
                        let load = (0..4).map(|i| (g1[i] - g2[i]).abs() / w);
                        let d = acc.chain(load).fold(0.0f64, f64::max);
                        assert!(d < 1e-11, "{file} case {case} ({u}, {v}, {r}) off {off:e}: {d:e}");
                        worst = worst.max(d);
                        compared += 1;
                    }
                }
            }
        }
        assert_eq!(compared, 160);
        // Most starts take the first-order end (a wheel's contact or a limit
        // too close to the step may keep the mapped solve).
        assert!(
            first_order >= 100,
            "first order in {first_order} of 160; largest difference {worst:.1e}"
        );
    }

    #[test]
    fn open_differential_shares_torque_and_speed() {
        let (v, n, cn) = ([3.0, 3.4], [12000.0, 8000.0], [40.0, 60.0]);
        let rw = 3.5;
        let (t, s) = open_differential(rw, v, n, cn, &std::cell::Cell::new(1.0));
        assert_eq!(t[0], t[1]);
        let mean = 0.5 * (v[0] / (1.0 - s[0]) + v[1] / (1.0 - s[1]));
        assert!((mean - rw).abs() < 1e-10, "{mean}");
        for k in 0..2 {
            assert!((gross_traction_coefficient(cn[k], s[k]) * n[k] - t[0]).abs() < 1e-8);
        }
    }
}
