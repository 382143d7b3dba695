//! The general quasi-static rigid-body method (docs/methods.md §4): any heading, any
//! tractor, rigid or with a pivoting front axle and its stops.
//!
//! # Method
//!
//! Gravity enters only through its direction, written as the *tilt vector*
//! `τ = g_xy / |g_z|` in vehicle axes (a slope θ at heading β has
//! `τ = tan θ (−sin β, −cos β)`; a steady lateral acceleration adds `a/g` to
//! it). A path `τ(s) = τ₀ + s·d` is followed from `s = 0`, and the events on
//! it (each contact group unloading, the axle reaching its stop, the weight
//! line leaving the support) are found in closed form or by roots of low-order
//! polynomials, so that a complete 360-heading sweep costs well under a
//! millisecond.
//!
//! Tangential contact forces are taken parallel to the in-plane component of
//! gravity and proportional to each contact's normal force (every contact at
//! the same friction utilisation). Every reaction is then parallel to gravity
//! and the statics reduces to parallel forces: projected along gravity onto
//! the ground plane (`p̃ = p_xy + p_z τ`), it is the lever rule. This is the
//! assumption under which the classical closed forms (docs/methods.md §3) hold; the
//! lift-off of a wheel from three supports does not depend on it.
//!
//! * **Rigid tractor** (no pivot, or a zero oscillation limit): the contacts
//!   share load as equal (or tyre-stiffness-weighted) elastic supports under a
//!   rigid body, unilateral: a contact whose load would go negative lifts, one
//!   whose gap would close lands again. The tractor overturns where the
//!   projected CoG leaves the convex hull of all contacts.
//! * **Pivoting front axle**: with all four wheels down the rear body (two
//!   rear contacts) and the front axle (two front contacts) are joined by the
//!   revolute pivot, which carries force and every moment except the one about
//!   its axis; the four normal forces follow from a 4×4 system. When the
//!   first wheel unloads, the body it belongs to turns about the remaining
//!   support (the rear body about the line from its downhill contact to the
//!   pivot; the front axle about the pivot, the rear body pitching about the
//!   rear contact line to keep the downhill front wheel down) until the
//!   oscillation stop is reached: at once when that motion lowers the
//!   potential energy (the usual Phase I), or at the slope where equilibrium
//!   reaches the stop. On the stop the tractor is rigid on three contacts, in
//!   its turned configuration, and overturns where the projected CoG leaves
//!   that triangle.
//!
//! Kinematic approximation: in the rear-body phase the front axle is held
//! level (its small pitch and yaw needed to follow the rear body are absorbed
//! by the tyres); in the front-axle phase the kinematics are exact.

use std::borrow::Cow;
use std::sync::{Arc, Mutex, OnceLock};

use nalgebra::{Matrix3, Vector2, Vector3};
use overturn_model::geometry::{convex_hull, cross2, project_to_ground as project, ray_exit_convex, rotation_about};
use overturn_model::{Body, End, GroundContact, Side, Tractor};

use crate::linalg::{quadratic_roots, solve3, solve4, Solve4FixedTop};
use crate::StabilityError;

/// Options of the general method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneralOptions {
    /// Include tyre (or track) vertical and lateral compliance: the contacts
    /// deflect under their loads and the body rolls and shifts downhill.
    /// Needs the stiffness keys in the tractor file. Default `false` (rigid).
    pub compliance: bool,
    /// Largest slope searched, rad. Default 89°.
    /// Domain key `general.max_slope`.
    pub max_slope: f64,
    /// Gravity, m/s²: sets the contact loads, hence the deflections under
    /// compliance (rigid angles do not depend on it), and turns tilts into
    /// accelerations in a turn. Default 9.80665.
    /// Domain key `general.gravity`.
    pub gravity: f64,
}

impl Default for GeneralOptions {
    fn default() -> Self {
        GeneralOptions {
            compliance: false,
            max_slope: 89f64.to_radians(),
            gravity: overturn_model::STANDARD_GRAVITY,
        }
    }
}

/// A straight path in tilt space, `τ(s) = tau0 + s·dir` for `0 ≤ s ≤ s_max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltPath {
    /// Starting tilt vector.
    pub tau0: Vector2<f64>,
    /// Direction of increase.
    pub dir: Vector2<f64>,
    /// End of the path.
    pub s_max: f64,
}

impl TiltPath {
    /// Increasing slope at heading `beta` (docs/conventions.md), from level to `max_slope`:
    /// `s = tan θ`.
    pub fn slope(beta: f64, max_slope: f64) -> Self {
        TiltPath {
            tau0: Vector2::zeros(),
            dir: -Vector2::new(beta.sin(), beta.cos()),
            s_max: max_slope.tan(),
        }
    }

    /// The tilt vector at `s`.
    pub fn tau(&self, s: f64) -> Vector2<f64> {
        self.tau0 + self.dir * s
    }
}

/// A contact group (wheel or track) unloading.
#[derive(Debug, Clone, PartialEq)]
pub struct LiftEvent {
    /// Slope (or path parameter converted by the caller), rad for slope paths.
    pub angle: f64,
    /// Label of the contact group, e.g. `rear-left` or `left-track`.
    pub contact: String,
}

/// Everything that happens along a path, in the path parameter `s`.
#[derive(Debug, Clone, PartialEq)]
pub struct PathEvents {
    /// First time each contact unloads (None: never before the end or the overturn).
    pub contact_lift: Vec<Option<f64>>,
    /// First time each group has all its contacts unloaded.
    pub group_lift: Vec<Option<f64>>,
    /// With all wheels down (phase 0 of a pivoting axle), where each group
    /// would unload; for a rigid tractor the same as `group_lift`.
    pub all_down_lift: Vec<Option<f64>>,
    /// First group to unload, and where.
    pub first_lift: Option<(usize, f64)>,
    /// Where the pivoting axle reaches its stop.
    pub stop_contact: Option<f64>,
    /// Where the weight line leaves the support.
    pub overturn: Option<f64>,
    /// The groups on the tipping edge at overturn.
    pub tipping_edge: Vec<usize>,
    phase: PivotPhase,
    /// The per-contact and per-group lists may hold values (a path that
    /// books only the overturn and the first lift leaves them cleared).
    lists_written: bool,
}

impl PathEvents {
    /// Nothing happens (yet) to `contacts` contacts in `groups` groups.
    fn none(contacts: usize, groups: usize) -> PathEvents {
        PathEvents {
            contact_lift: vec![None; contacts],
            group_lift: vec![None; groups],
            all_down_lift: vec![None; groups],
            first_lift: None,
            stop_contact: None,
            overturn: None,
            // At most one entry per group: never grown on the hot path.
            tipping_edge: Vec::with_capacity(groups),
            phase: PivotPhase::None,
            lists_written: false,
        }
    }

    /// Back to nothing happening, keeping the buffers; `lists`: the path
    /// will book into the per-contact and per-group lists.
    fn reset(&mut self, lists: bool) {
        if self.lists_written {
            self.contact_lift.fill(None);
            self.group_lift.fill(None);
            self.all_down_lift.fill(None);
            self.tipping_edge.clear();
        }
        self.lists_written = lists;
        self.first_lift = None;
        self.stop_contact = None;
        self.overturn = None;
        self.phase = PivotPhase::None;
    }

    /// Contact `i` (of `group`) unloads at `s`, unless it did before.
    fn mark_lift(&mut self, i: usize, group: usize, s: f64) {
        if self.contact_lift[i].is_none() {
            self.contact_lift[i] = Some(s);
        }
        if self.group_lift[group].is_none() {
            self.group_lift[group] = Some(s);
            if self.first_lift.is_none() {
                self.first_lift = Some((group, s));
            }
        }
    }
}

/// The phase-0 reactions of a pivoting axle along a path, `q_i(s)/D(s)`.
struct Phase0Reactions {
    /// Coefficients of the quadratic `q_i(s)`, constant first.
    q: [[f64; 3]; 4],
    /// Coefficients of the linear `D(s)`.
    d: (f64, f64),
}

impl Phase0Reactions {
    /// Reaction of contact `i` at `s`, N along gravity.
    fn at(&self, i: usize, s: f64) -> f64 {
        let c = &self.q[i];
        (c[0] + c[1] * s + c[2] * s * s) / (self.d.0 + self.d.1 * s)
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum PivotPhase {
    /// No pivot, or no lift before the end.
    None,
    /// After the first lift of `wheel` at `s_lift`, on the stop from `s_stop`
    /// (`None`: standing on the three other contacts without reaching it).
    Lifted {
        wheel: usize,
        s_lift: f64,
        s_stop: Option<f64>,
    },
}

/// Result of the lateral analysis for one side (slope falling to `side`), in
/// slope angles (rad).
#[derive(Debug, Clone, PartialEq)]
pub struct LateralResult {
    /// The side the slope falls to.
    pub side: Side,
    /// First upslope contact group to unload.
    pub first_lift: Option<LiftEvent>,
    /// Upslope rear wheel (or upslope track's rear end) unloads.
    pub rear_lift: Option<f64>,
    /// Upslope front wheel (or upslope track's front end) unloads.
    pub front_lift: Option<f64>,
    /// Pivoting axle reaches its stop.
    pub stop_contact: Option<f64>,
    /// Overturn: the weight line leaves the support (None: stable to the maximum slope).
    pub overturn: Option<f64>,
    /// With all wheels down, where the upslope rear wheel would unload (rad).
    pub all_down_rear_lift: Option<f64>,
    /// With all wheels down, where the upslope front wheel would unload (rad).
    pub all_down_front_lift: Option<f64>,
    /// Every group's lift angle, by label.
    pub group_lifts: Vec<(String, Option<f64>)>,
}

#[derive(Debug, Clone)]
struct Contact {
    p: Vector2<f64>,
    k: f64,
    /// Vertical and lateral stiffness for the compliant method, N/m.
    kz: Option<f64>,
    ky: Option<f64>,
    group: usize,
    end: End,
    side: Side,
    body: Body,
}

#[derive(Debug, Clone)]
struct Geometry {
    w: f64,
    g: Vector3<f64>,
    wr: f64,
    gr: Vector3<f64>,
    wf: f64,
    gf: Vector3<f64>,
    /// Pivot point and oscillation limit (rad) of a pivoting front axle.
    pivot: Option<(Vector3<f64>, f64)>,
    contacts: Arc<[Contact]>,
}

/// Configuration on the oscillation stop: rigid on three contacts.
#[derive(Debug, Clone)]
struct StopConfig {
    cog: Vector3<f64>,
    contacts: [usize; 3],
    positions: [Vector2<f64>; 3],
    /// The same, counter-clockwise, for the weight line's exit.
    tri: Triangle,
}

/// A support triangle ordered counter-clockwise with its contacts, and its
/// edges and their lengths, which every path's exit needs.
#[derive(Debug, Clone, Copy)]
struct Triangle {
    verts: [Vector2<f64>; 3],
    idx: [usize; 3],
    edges: [Vector2<f64>; 3],
    lengths: [f64; 3],
}

impl Triangle {
    fn new(pos: [Vector2<f64>; 3], idx: [usize; 3]) -> Triangle {
        let (verts, idx) = ccw(pos, idx);
        let edges = [0, 1, 2].map(|i| verts[(i + 1) % 3] - verts[i]);
        Triangle {
            verts,
            idx,
            edges,
            lengths: edges.map(|e| e.norm()),
        }
    }

    /// `ray_exit_convex(&verts, p, d)`, by the same operations.
    fn exit(&self, p: &Vector2<f64>, d: &Vector2<f64>) -> Option<(f64, usize)> {
        let mut best: Option<(f64, usize)> = None;
        for i in 0..3 {
            let e = self.edges[i];
            let inside = cross2(&e, &(p - self.verts[i]));
            if inside < -1e-12 * self.lengths[i] {
                return None;
            }
            let rate = cross2(&e, d);
            if rate < 0.0 {
                let s = -inside / rate;
                if best.is_none_or(|(bs, _)| s < bs) {
                    best = Some((s, i));
                }
            }
        }
        best
    }

    /// The edge `p` lies farthest outside of (or least inside).
    fn nearest_edge(&self, p: &Vector2<f64>) -> usize {
        (0..3)
            .map(|i| (i, cross2(&self.edges[i], &(p - self.verts[i])) / self.lengths[i]))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, 0.0))
            .0
    }
}

/// The 1-DOF motion after the first lift of a pivoting-axle tractor.
#[derive(Debug, Clone)]
struct Mechanism {
    /// Its kinematics, from which each sample of `grad` is computed.
    kin: Kinematics,
    /// The potential's gradient with respect to the mechanism coordinate at
    /// sample points between level and the stop, `[a, b_x, b_y]`: at the tilt
    /// τ it is `a − τ_x b_x − τ_y b_y` (the bodies' weights times their CoGs'
    /// derivatives, `a = Σ W ∂z`, `b = Σ W ∂(x, y)`). Kept for a model that
    /// serves many paths; a model followed along one path (a compliant
    /// iterate) computes a sample where its path reads it, once: a path whose
    /// mechanism does not snap to the stop reads the first and the last, and
    /// the samples are most of the mechanism's cost.
    grad: Option<[[f64; 3]; MECH_SAMPLES]>,
    stop: Option<StopConfig>,
    /// The three other contacts in the level configuration.
    level: Triangle,
}

#[derive(Debug, Clone)]
struct PivotModel {
    q: Vector3<f64>,
    limit: f64,
    /// The mechanism after each wheel's lift, built when a path first needs
    /// it: a compliant fixed point rebuilds the model for every iterate and
    /// follows one wheel, a study reading the two sides needs at most two.
    /// (A vector, not four slots in place: the model is moved and copied
    /// several times an iterate, and 2.4 kB in place made the compliant
    /// analysis 1.5 times slower for 3 % fewer instructions.)
    mech: Vec<OnceLock<Option<Mechanism>>>,
    /// The phase-0 system's contact rows, eliminated once (`None`: the two
    /// first contacts are not both on the rear body; then [`solve4`]).
    phase0: Option<Solve4FixedTop>,
    /// The phase-0 reactions as functions of the tilt, fitted when a path
    /// first needs them.
    poly: OnceLock<Phase0Poly>,
    /// A deflected model of the compliant method follows one path: its
    /// phase-0 reactions are fitted along that path (three solves, not the
    /// fit's five) and solved at a single tilt, as are those of any model
    /// followed along one path only (see [`Scratch::keep`]).
    one_path: bool,
    /// Shared by a model and its deflected copies (the limit is the same).
    rolls: Arc<FrontRolls>,
}

/// The phase-0 reactions of a pivoting axle as functions of the tilt vector:
/// `R_i(τ) = N_i(τ)/D(τ_y)`. Only the moment row about the pivot depends on
/// the tilt in its matrix (through the pivot's projected `y`, linear in τ_y),
/// and the right-hand side is linear in τ, so by Cramer's rule `D` is linear
/// in τ_y and each `N_i` a quadratic without a τ_x² term:
/// `N_i = n₀ + n_x τ_x + n_y τ_y + n_xy τ_x τ_y + n_yy τ_y²`. Five solves fix
/// the coefficients once per model; a path or a tilt then needs a few
/// products instead of solves (docs/validation.md §7).
#[derive(Debug, Clone, Copy)]
struct Phase0Poly {
    /// `[n₀, n_x, n_y, n_xy, n_yy]` of each contact.
    n: [[f64; 5]; 4],
    /// `D = d.0 + d.1 τ_y`.
    d: (f64, f64),
}

impl Phase0Poly {
    /// Fit from the solve `f(τ) = (R, D)` at five tilts.
    fn fit(f: impl Fn(Vector2<f64>) -> ([f64; 4], f64)) -> Phase0Poly {
        let at = |x: f64, y: f64| {
            let (r, d) = f(Vector2::new(x, y));
            (r.map(|ri| ri * d), d)
        };
        let (q00, d00) = at(0.0, 0.0);
        let (q10, _) = at(1.0, 0.0);
        let (q01, d01) = at(0.0, 1.0);
        let (q0m, _) = at(0.0, -1.0);
        let (q11, _) = at(1.0, 1.0);
        let mut n = [[0.0; 5]; 4];
        for (i, c) in n.iter_mut().enumerate() {
            let n0 = q00[i];
            let nx = q10[i] - n0;
            let ny = 0.5 * (q01[i] - q0m[i]);
            let nyy = 0.5 * (q01[i] + q0m[i]) - n0;
            let nxy = q11[i] - n0 - nx - ny - nyy;
            *c = [n0, nx, ny, nxy, nyy];
        }
        Phase0Poly { n, d: (d00, d01 - d00) }
    }

    /// The reactions at `tau` (N along gravity).
    fn at(&self, tau: &Vector2<f64>) -> [f64; 4] {
        let d = self.d.0 + self.d.1 * tau.y;
        let (x, y) = (tau.x, tau.y);
        self.n
            .map(|c| (c[0] + c[1] * x + c[2] * y + (c[3] * x + c[4] * y) * y) / d)
    }

    /// The reactions along `path`, `q_i(s)/D(s)`.
    fn along(&self, path: &TiltPath) -> Phase0Reactions {
        let (x0, y0) = (path.tau0.x, path.tau0.y);
        let (dx, dy) = (path.dir.x, path.dir.y);
        let mut q = [[0.0; 3]; 4];
        let level = x0 == 0.0 && y0 == 0.0;
        for (qi, c) in q.iter_mut().zip(&self.n) {
            // From level (every slope path) the terms in τ₀ vanish.
            *qi = if level {
                [c[0], c[1] * dx + c[2] * dy, (c[3] * dx + c[4] * dy) * dy]
            } else {
                [
                    c[0] + c[1] * x0 + c[2] * y0 + (c[3] * x0 + c[4] * y0) * y0,
                    c[1] * dx + c[2] * dy + c[3] * (x0 * dy + y0 * dx) + 2.0 * c[4] * y0 * dy,
                    (c[3] * dx + c[4] * dy) * dy,
                ]
            };
        }
        Phase0Reactions {
            q,
            d: (self.d.0 + self.d.1 * y0, self.d.1 * dy),
        }
    }
}

impl PivotModel {
    /// The phase-0 reactions as functions of the tilt (see [`Phase0Poly`]).
    fn poly(&self, m: &GeneralModel) -> &Phase0Poly {
        self.poly
            .get_or_init(|| Phase0Poly::fit(|tau| m.pivot_phase0(self, &tau)))
    }

    /// The phase-0 reactions at `tau` (N along gravity); `many`: the model
    /// serves many paths or points (the fit pays).
    fn reactions_at(&self, m: &GeneralModel, tau: &Vector2<f64>, many: bool) -> [f64; 4] {
        if self.one_path || !many {
            m.pivot_phase0(self, tau).0
        } else {
            self.poly(m).at(tau)
        }
    }

    /// The phase-0 reactions along `path`.
    fn reactions_along(&self, m: &GeneralModel, path: &TiltPath, many: bool) -> Phase0Reactions {
        if !self.one_path && many {
            return self.poly(m).along(path);
        }
        // q_i(s) = R_i(s)·D(s) is quadratic and D(s) linear in s: three solves.
        let samples = [0.0, 1.0, 2.0].map(|s| m.pivot_phase0(self, &path.tau(s)));
        let mut q = [[0.0; 3]; 4];
        for (i, c) in q.iter_mut().enumerate() {
            let v = samples.map(|(r, d)| r[i] * d);
            c[2] = 0.5 * (v[2] - 2.0 * v[1] + v[0]);
            c[1] = v[1] - v[0] - c[2];
            c[0] = v[0];
        }
        Phase0Reactions {
            q,
            d: (samples[0].1, samples[1].1 - samples[0].1),
        }
    }

    /// The mechanism after `wheel` lifts (see [`mechanism`]).
    fn mechanism(&self, g: &Geometry, wheel: usize) -> Option<&Mechanism> {
        self.mech
            .get(wheel)?
            .get_or_init(|| mechanism(g, self.q, self.limit, wheel, !self.one_path, &self.rolls))
            .as_ref()
    }
}

/// Each contact's load rates `[v₀, a, b]` (see [`SettledStart`]) under one
/// active set, one array per rate, in lanes of [`DIRECT_INVERSES`] (those
/// past the contacts zero), each times the contact's sign in the set, `σ`
/// (+1 active, −1 lifted: the rate of the gap's closing). Turning a sign is
/// exact, so `σ·(v₀ + a τ_x + b τ_y)` is the deflection turned, bit for
/// bit, and a step tests every lane alike, an event where the signed rate
/// falls.
#[derive(Debug, Clone, Copy, Default)]
struct SetRates {
    /// `−σ v₀`.
    nv: [f64; DIRECT_INVERSES],
    /// `σ a`.
    a: [f64; DIRECT_INVERSES],
    /// `σ b`.
    b: [f64; DIRECT_INVERSES],
    /// The same rates of the solution's first coefficient (the settle's scale).
    c0: [f64; 3],
}

impl SetRates {
    /// Where each lane's load (or gap) reaches zero along `(dx, dy)` from
    /// `s` (not before it), for lanes whose load falls (active) or whose gap
    /// closes (lifted); infinite for the others.
    #[inline]
    fn zeros(&self, dx: f64, dy: f64, s: f64) -> [f64; DIRECT_INVERSES] {
        let mut at = [0.0; DIRECT_INVERSES];
        for (i, t) in at.iter_mut().enumerate() {
            let rate = self.a[i] * dx + self.b[i] * dy;
            // `−v₀/rate`: the signs cancel.
            let z = self.nv[i] / rate;
            // `z.max(s)` (a NaN lane, 0/0 past the contacts, is no event).
            let z = if z > s { z } else { s };
            *t = if rate < 0.0 { z } else { f64::INFINITY };
        }
        at
    }
}

/// The load rates of each active set of up to [`DIRECT_INVERSES`] contacts,
/// computed when a step first needs them.
#[derive(Debug, Clone)]
struct SetTable {
    /// By active set (its bits).
    rates: Vec<SetRates>,
    /// Bit per active set: its rates are in `rates`.
    done: [u64; 1 << (DIRECT_INVERSES - 6)],
    /// The active set of the last rigid loads from the table: the next
    /// one's start along a path (as [`Scratch`]'s `active` is without it).
    act: u64,
}

impl SetTable {
    /// Boxed, for `n` contacts.
    fn boxed(n: usize) -> Box<SetTable> {
        Box::new(SetTable {
            rates: vec![SetRates::default(); 1 << n],
            done: [0; 1 << (DIRECT_INVERSES - 6)],
            act: u64::MAX,
        })
    }
}

/// The least of the lanes (none is NaN), pairwise.
#[inline]
fn earliest(at: &[f64; DIRECT_INVERSES]) -> f64 {
    let lo = |a: f64, b: f64| if a < b { a } else { b };
    let m4: [f64; 4] = std::array::from_fn(|i| lo(at[i], at[i + 4]));
    lo(lo(m4[0], m4[2]), lo(m4[1], m4[3]))
}

/// Up to this many contacts a [`Scratch`] keeps the rigid inverse of every
/// active set in a slot of its own (2⁸ slots of 88 bytes).
const DIRECT_INVERSES: usize = 8;

/// Most active sets whose rigid inverse a [`Scratch`] keeps (more contacts).
const INVERSE_CACHE: usize = 32;

/// Buffers reused from one path to the next (a heading sweep, the
/// contact-force curves), so that following a path allocates nothing, and
/// what does not depend on the path's direction, computed once: the rigid
/// inverse of each active set and the settled start of a rigid tractor (a
/// pivoting one keeps its phase-0 reactions in the model, [`Phase0Poly`]).
/// Every value is the one computed without it, bit for bit (the same
/// function of the same inputs).
#[derive(Debug, Clone)]
pub(crate) struct Scratch {
    ev: PathEvents,
    active: Vec<bool>,
    flips: Vec<(usize, f64)>,
    /// Rigid inverse by active set (bit `i`: contact `i` active).
    inverses: Vec<(u64, Option<Matrix3<f64>>)>,
    /// The settled active set and solution at a start point (its bits).
    start: Option<SettledStart>,
    /// The bits of the kept start's active set (up to 64 contacts).
    start_set: u64,
    /// The hull's edges seen from a start point (see [`GeneralModel::hull_exit`]).
    hull_start: Option<HullStart>,
    /// The rates of every contact's load under each active set from the
    /// level tilt (`[v₀, a, b]` as in [`SettledStart`], up to
    /// [`DIRECT_INVERSES`] contacts): a step of a path from level (a
    /// tracked tractor's sweep heading takes three to five) or a settle at
    /// any tilt is then a few products a contact. Allocated when first
    /// needed (boxed: a compliant iterate's buffers never need it, and are
    /// moved).
    sets: Option<Box<SetTable>>,
    /// Whether to keep the start's values for a next path (not for a single
    /// one), and whether a pivoting axle's phase-0 reactions are taken from
    /// the model's fit ([`Phase0Poly`]) rather than fitted along the path.
    keep: bool,
    /// The rigid loads' active set starts from the last call's (points
    /// along one path: the settled set is the same, found in fewer steps).
    warm: bool,
    loads: Vec<f64>,
    /// The model the cached values belong to (see [`Owner`]), kept with debug assertions only.
    owner: Option<Owner>,
}

/// What a [`Scratch`]'s cached values depend on: the contacts (shared by a
/// model and its deflected copies: the rigid inverses) and the bits of the
/// weights, CoGs and pivot (the settled start, the phase-0 solve).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Owner {
    contacts: usize,
    bodies: [u64; 11],
}

impl Owner {
    fn of(m: &GeneralModel) -> Owner {
        let g = &m.geom;
        let q = g.pivot.map_or(Vector3::zeros(), |(q, _)| q);
        let v = [g.w, g.g.x, g.g.y, g.g.z, g.wf, g.gf.x, g.gf.y, g.gf.z, q.x, q.y, q.z];
        Owner {
            contacts: Arc::as_ptr(&g.contacts) as *const Contact as usize,
            bodies: v.map(f64::to_bits),
        }
    }
}

impl Scratch {
    /// From now on for `m`, a model with the same contacts as the one
    /// before (a deflected copy): forget what depended on the bodies.
    fn moved_to(&mut self, m: &GeneralModel) {
        debug_assert!(self.owner.is_none_or(|o| o.contacts == Owner::of(m).contacts));
        self.start = None;
        self.hull_start = None;
        if let Some(t) = &mut self.sets {
            t.done = [0; 1 << (DIRECT_INVERSES - 6)];
        }
        if cfg!(debug_assertions) {
            self.owner = Some(Owner::of(m));
        }
    }

    /// Back to the buffers `m.scratch().for_one_path()` would give, for a
    /// model with the same contacts (what is kept by active set, the rigid
    /// inverses, depends on the contacts alone): the same values after, bit
    /// for bit.
    fn renew(&mut self, m: &GeneralModel) {
        self.ev.reset(true);
        self.ev.lists_written = false;
        self.active.fill(true);
        self.flips.clear();
        self.moved_to(m);
        if let Some(t) = &mut self.sets {
            t.act = u64::MAX;
        }
        self.start_set = 0;
        self.keep = false;
        self.warm = false;
        self.owner = None;
    }

    /// Buffers for a model followed along one path only (a compliant
    /// iterate's): nothing kept for a next path.
    fn for_one_path(mut self) -> Scratch {
        self.keep = false;
        self
    }

    /// The rigid loads of the next calls are at points along one path:
    /// each settles from the active set of the one before, the first from
    /// every contact down.
    pub(crate) fn follow_path(&mut self) {
        self.warm = true;
        self.active.fill(true);
        if let Some(t) = &mut self.sets {
            t.act = u64::MAX;
        }
    }

    /// Checked in tests (debug assertions): the cached values are `m`'s.
    fn check_owner(&mut self, m: &GeneralModel) {
        if cfg!(debug_assertions) {
            let owner = Owner::of(m);
            assert!(self.owner.is_none_or(|o| o == owner), "scratch used for another model");
            self.owner = Some(owner);
        }
    }
}

/// How far [`GeneralModel::events_in`] follows a path.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Extent {
    /// Every event.
    All,
    /// A pivoting axle: to the first lift and every contact's phase-0 lift
    /// (`first_lift`, `all_down_lift`), without the mechanism after it; a
    /// rigid tractor: every event (its `all_down_lift` is every group's lift).
    FirstLift,
    /// The overturn and the first group lift (a heading of the sweep): a
    /// pivoting axle every event, a rigid tractor's active set only to the
    /// first group lift (its overturn is the hull's exit, found apart; from
    /// a kept start it books those two alone).
    Sweep,
    /// The first group lift alone: a pivoting axle as [`Extent::FirstLift`],
    /// a rigid tractor as [`Extent::Sweep`].
    FirstLiftOnly,
}

impl Extent {
    /// A pivoting axle's path ends at the first lift.
    fn pivot_to_first_lift(self) -> bool {
        matches!(self, Extent::FirstLift | Extent::FirstLiftOnly)
    }

    /// A rigid tractor's active set is followed only to the first group lift.
    fn rigid_to_first_lift(self) -> bool {
        matches!(self, Extent::Sweep | Extent::FirstLiftOnly)
    }
}

/// A rigid tractor's settled state at a start point: the point's bits, the active set and the solution.
/// With the rates of every contact's load at the start, `[v₀, a, b]`: the
/// load along a path from it is `v₀ + s (a d_x + b d_y)` until the first event.
type SettledStart = ([u64; 2], Vec<bool>, Option<[f64; 3]>, Vec<[f64; 3]>);

/// The hull's edges seen from a start point: its bits, whether it lies
/// outside, and each edge vector with the point's distance inside it (times
/// the edge's length).
type HullStart = ([u64; 2], bool, Vec<(Vector2<f64>, f64)>);

/// `m v`, written out (nalgebra's generic product of a 3×3 matrix and a
/// vector was half of a tracked tractor's sweep).
#[inline]
fn mul3(m: &Matrix3<f64>, v: [f64; 3]) -> [f64; 3] {
    let row = |r: usize| m[(r, 0)] * v[0] + m[(r, 1)] * v[1] + m[(r, 2)] * v[2];
    [row(0), row(1), row(2)]
}

/// Whether `n` contacts in `groups` groups have a slot per active set
/// (`slots`: the length of the inverse table).
fn masks_direct(n: usize, groups: usize, slots: usize) -> bool {
    n <= DIRECT_INVERSES && groups <= 64 && slots == 1 << n
}

/// Bit `i`: contact `i` active (at most 64 contacts).
fn active_mask(active: &[bool]) -> u64 {
    active
        .iter()
        .enumerate()
        .fold(0u64, |m, (i, a)| m | (u64::from(*a) << i))
}

/// The bits of a 2-vector, to recognise the same input exactly.
fn bits(v: &Vector2<f64>) -> [u64; 2] {
    [v.x.to_bits(), v.y.to_bits()]
}

/// The general method, prepared for one tractor (and one deflected geometry
/// when compliance is on). Cheap to query for any path.
#[derive(Debug, Clone)]
pub struct GeneralModel {
    geom: Geometry,
    // Shared, not copied, by the deflected models of the compliant method.
    labels: Arc<[String]>,
    group_end: Arc<[Option<End>]>,
    group_side: Arc<[Side]>,
    hull: Arc<[Vector2<f64>]>,
    /// Bit `i` of entry `g`: contact `i` belongs to group `g` (at most 64 contacts).
    group_masks: Arc<[u64]>,
    pivot: Option<PivotModel>,
    options: GeneralOptions,
    /// How a compliant fixed point stops (the plain iteration in tests' references).
    stopping: Stopping,
    /// The buffers of this model's compliant iterates, kept for its next
    /// fixed point (each made ten allocations, a tenth of the compliant
    /// analysis); shared by its deflected copies, which never use them.
    pool: Arc<Mutex<Vec<Scratch>>>,
}

impl GeneralModel {
    /// Prepare the rigid model of a tractor.
    pub fn new(t: &Tractor, options: GeneralOptions) -> Result<GeneralModel, StabilityError> {
        let contacts = t.ground_contacts();
        let geom = geometry_of(t, &contacts);
        let groups = t.contact_groups();
        let hull = convex_hull(&geom.contacts.iter().map(|c| c.p).collect::<Vec<_>>()).into();
        let mut group_masks = vec![0u64; groups.len()];
        if geom.contacts.len() <= 64 {
            for (i, c) in geom.contacts.iter().enumerate() {
                group_masks[c.group] |= 1 << i;
            }
        }
        let pivot = pivot_model(&geom, None, false, None);
        Ok(GeneralModel {
            labels: groups.iter().map(|g| g.label.clone()).collect(),
            group_end: groups.iter().map(|g| g.end).collect(),
            group_side: groups.iter().map(|g| g.side).collect(),
            geom,
            hull,
            group_masks: group_masks.into(),
            pivot,
            options,
            stopping: Stopping::DEFAULT,
            pool: Arc::default(),
        })
    }

    /// The model of a deflected geometry: the contacts are those of this
    /// model (only the bodies move), so are their hull and the phase-0
    /// system's contact rows.
    fn with_geometry(&self, geom: Geometry) -> GeneralModel {
        debug_assert!(Arc::ptr_eq(&geom.contacts, &self.geom.contacts));
        GeneralModel {
            labels: self.labels.clone(),
            group_end: self.group_end.clone(),
            group_side: self.group_side.clone(),
            hull: self.hull.clone(),
            group_masks: self.group_masks.clone(),
            pivot: pivot_model(
                &geom,
                self.pivot.as_ref().map(|p| p.phase0),
                true,
                self.pivot.as_ref().map(|p| p.rolls.clone()),
            ),
            geom,
            options: self.options,
            stopping: self.stopping,
            pool: self.pool.clone(),
        }
    }

    /// This deflected model moved to another deflected geometry (see
    /// [`GeneralModel::with_geometry`]), its buffers kept: the same model,
    /// the mechanisms to be built again.
    fn regeometry(&mut self, geom: Geometry) {
        debug_assert!(Arc::ptr_eq(&geom.contacts, &self.geom.contacts));
        match (&mut self.pivot, geom.pivot) {
            (Some(p), Some((q, limit))) if limit > 0.0 => {
                p.q = q;
                p.limit = limit;
                // Emptied in place (`take` would move each mechanism out to drop it).
                for m in &mut p.mech {
                    if m.get().is_some() {
                        *m = OnceLock::new();
                    }
                }
                if p.poly.get().is_some() {
                    p.poly = OnceLock::new();
                }
                p.one_path = true;
            }
            (pivot, _) => {
                *pivot = pivot_model(
                    &geom,
                    pivot.as_ref().map(|p| p.phase0),
                    true,
                    pivot.as_ref().map(|p| p.rolls.clone()),
                )
            }
        }
        self.geom = geom;
    }

    /// Labels of the contact groups, in the order of every per-group output.
    pub fn group_labels(&self) -> &[String] {
        &self.labels
    }

    /// Follow a path and find its events.
    pub fn events(&self, path: &TiltPath) -> PathEvents {
        // One path: nothing cached for a next one, no load buffer.
        let mut scratch = self.scratch_with(0, 0);
        scratch.keep = false;
        self.events_in(path, &mut scratch);
        scratch.ev
    }

    /// Buffers for a compliant iterate of this model or its deflected copies
    /// (`scratch().for_one_path()`), from the pool where it has some.
    fn iterate_scratch(&self) -> Scratch {
        match self.pool.lock().ok().and_then(|mut p| p.pop()) {
            Some(mut s) => {
                s.renew(self);
                s
            }
            None => self.scratch().for_one_path(),
        }
    }

    /// Back to the pool (at most 16: the tracks of one fixed point).
    fn keep_scratch(&self, s: Scratch) {
        if let Ok(mut p) = self.pool.lock() {
            if p.len() < 16 {
                p.push(s);
            }
        }
    }

    /// Buffers for [`GeneralModel::events_in`] and the loads, sized for this model.
    pub(crate) fn scratch(&self) -> Scratch {
        self.scratch_with(INVERSE_CACHE, self.geom.contacts.len())
    }

    /// A scratch keeping up to `inverses` rigid inverses, with `loads` load entries.
    fn scratch_with(&self, inverses: usize, loads: usize) -> Scratch {
        let n = self.geom.contacts.len();
        // The active set and its flips serve the rigid method (and its loads) only.
        let rigid = if self.pivot.is_none() || loads > 0 { n } else { 0 };
        Scratch {
            ev: PathEvents::none(n, self.labels.len()),
            active: vec![true; rigid],
            flips: Vec::with_capacity(rigid),
            // Up to DIRECT_INVERSES contacts a slot for every active set; the
            // rigid method's only (none for a pivoting axle's compliant iterates).
            inverses: match (self.pivot.is_none(), inverses > 0) {
                (true, true) if n <= DIRECT_INVERSES => vec![(u64::MAX, None); 1 << n],
                (true, _) => Vec::with_capacity(inverses),
                (false, _) => Vec::new(),
            },
            start: None,
            start_set: 0,
            hull_start: None,
            sets: None,
            keep: true,
            warm: false,
            loads: vec![0.0; loads],
            owner: None,
        }
    }

    /// [`GeneralModel::events`] into `scratch` (no allocation once its
    /// buffers exist); the events are `scratch`'s until the next call.
    pub(crate) fn events_in<'s>(&self, path: &TiltPath, scratch: &'s mut Scratch) -> &'s PathEvents {
        self.events_to(path, scratch, Extent::All)
    }

    /// [`GeneralModel::events_in`] as far as `extent`.
    pub(crate) fn events_to<'s>(&self, path: &TiltPath, scratch: &'s mut Scratch, extent: Extent) -> &'s PathEvents {
        scratch.check_owner(self);
        match &self.pivot {
            Some(p) => {
                scratch.ev.reset(true);
                self.pivot_events(p, path, scratch, extent)
            }
            None => self.rigid_events(path, scratch, extent.rigid_to_first_lift()),
        }
        &scratch.ev
    }

    /// Reaction of each contact group as a fraction of the weight (along
    /// gravity) at `s` on the path, given the events of that path. Multiply by
    /// `W cos θ` for the force normal to the slope.
    pub fn group_loads(&self, path: &TiltPath, events: &PathEvents, s: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.labels.len()];
        self.group_loads_in(path, events, s, &mut self.scratch(), &mut out);
        out
    }

    /// [`GeneralModel::group_loads`] into `out` (one entry per group), with
    /// `scratch`'s buffers: no allocation.
    pub(crate) fn group_loads_in(
        &self,
        path: &TiltPath,
        events: &PathEvents,
        s: f64,
        scratch: &mut Scratch,
        out: &mut [f64],
    ) {
        out.fill(0.0);
        let mut loads = std::mem::take(&mut scratch.loads);
        self.contact_loads_in(path, events, s, scratch, &mut loads);
        for (c, v) in self.geom.contacts.iter().zip(&loads) {
            out[c.group] += v / self.geom.w;
        }
        scratch.loads = loads;
    }

    /// Reaction of each contact into `r` (along gravity, in the units of the mass: kg·g).
    fn contact_loads_in(&self, path: &TiltPath, events: &PathEvents, s: f64, scratch: &mut Scratch, r: &mut [f64]) {
        scratch.check_owner(self);
        r.fill(0.0);
        if events.overturn.is_some_and(|so| s > so) {
            return;
        }
        let tau = path.tau(s);
        match (&self.pivot, events.phase) {
            (Some(p), PivotPhase::None) => r.copy_from_slice(&p.reactions_at(self, &tau, scratch.keep)),
            (Some(p), PivotPhase::Lifted { s_lift, .. }) if s < s_lift => {
                r.copy_from_slice(&p.reactions_at(self, &tau, scratch.keep))
            }
            (Some(p), PivotPhase::Lifted { wheel, s_stop, .. }) => {
                let on_stop = s_stop.is_some_and(|ss| s >= ss);
                let (cog, contacts, positions) = match p.mechanism(&self.geom, wheel).and_then(|m| m.stop.as_ref()) {
                    Some(stop) if on_stop => (stop.cog, stop.contacts, stop.positions),
                    _ => {
                        // Standing on the three other contacts, level configuration.
                        let o = others_of(wheel);
                        let c = &self.geom.contacts;
                        (self.geom.g, o, [c[o[0]].p, c[o[1]].p, c[o[2]].p])
                    }
                };
                let bc = barycentric(&positions, &project(&cog, &tau));
                for (k, &ci) in contacts.iter().enumerate() {
                    r[ci] = bc[k].max(0.0) * self.geom.w;
                }
            }
            (None, _) => self.rigid_loads(&tau, scratch, r),
        }
    }

    /// The lateral analysis for the slope falling to `side`.
    pub fn lateral(&self, side: Side) -> LateralResult {
        self.lateral_from(side, &self.events(&self.side_path(side)))
    }

    /// The slope path of a side (contour heading, ground falling to `side`).
    fn side_path(&self, side: Side) -> TiltPath {
        let beta = match side {
            Side::Right => 0.0,
            Side::Left => std::f64::consts::PI,
        };
        TiltPath::slope(beta, self.options.max_slope)
    }

    /// The lateral result of a side from the events of its path.
    fn lateral_from(&self, side: Side, ev: &PathEvents) -> LateralResult {
        let up = side.other();
        let angle = |s: Option<f64>| s.map(f64::atan);
        let upslope_end_lift = |end: End, all_down: bool| -> Option<f64> {
            // The upslope group at this end (a wheel), or the upslope track's contacts at this end.
            let mut latest: Option<f64> = None;
            let mut any = false;
            for (i, c) in self.geom.contacts.iter().enumerate() {
                if c.side == up && c.end == end {
                    any = true;
                    let s = if all_down {
                        ev.all_down_lift[c.group]
                    } else {
                        ev.contact_lift[i]
                    };
                    match s {
                        Some(s) => latest = Some(latest.map_or(s, |l: f64| l.max(s))),
                        None => return None,
                    }
                }
            }
            if any {
                latest
            } else {
                None
            }
        };
        let first_lift = ev.first_lift.map(|(g, s)| LiftEvent {
            angle: s.atan(),
            contact: self.labels[g].clone(),
        });
        LateralResult {
            side,
            first_lift,
            rear_lift: angle(upslope_end_lift(End::Rear, false)),
            front_lift: angle(upslope_end_lift(End::Front, false)),
            stop_contact: angle(ev.stop_contact),
            overturn: angle(ev.overturn),
            all_down_rear_lift: angle(upslope_end_lift(End::Rear, true)),
            all_down_front_lift: angle(upslope_end_lift(End::Front, true)),
            group_lifts: self
                .labels
                .iter()
                .cloned()
                .zip(ev.group_lift.iter().map(|s| angle(*s)))
                .collect(),
        }
    }

    /// Critical slope (overturn) at heading `beta`, rad; `None` when stable up
    /// to the maximum slope.
    pub fn critical_slope(&self, beta: f64) -> Option<f64> {
        self.events(&TiltPath::slope(beta, self.options.max_slope))
            .overturn
            .map(f64::atan)
    }

    /// Side and end of each group (for callers that name the upslope wheels).
    pub fn group_side_end(&self, g: usize) -> (Side, Option<End>) {
        (self.group_side[g], self.group_end[g])
    }

    // ---------------------------------------------------------------- rigid

    fn rigid_inverse(&self, active: &[bool]) -> Option<Matrix3<f64>> {
        let mut m = Matrix3::zeros();
        for (c, _) in self.geom.contacts.iter().zip(active).filter(|(_, a)| **a) {
            let phi = Vector3::new(1.0, c.p.x, c.p.y);
            m += phi * phi.transpose() * c.k;
        }
        let scale = m.abs().max();
        if m.determinant().abs() <= 1e-12 * scale.powi(3) {
            return None;
        }
        m.try_inverse()
    }

    /// [`GeneralModel::rigid_inverse`], kept in `cache` by active set.
    fn rigid_inverse_cached(
        &self,
        active: &[bool],
        cache: &mut Vec<(u64, Option<Matrix3<f64>>)>,
    ) -> Option<Matrix3<f64>> {
        if active.len() > 64 {
            return self.rigid_inverse(active);
        }
        self.rigid_inverse_of_mask(active_mask(active), active, cache)
    }

    /// [`GeneralModel::rigid_inverse_cached`] of the active set whose bits are `mask`.
    fn rigid_inverse_of_mask(
        &self,
        mask: u64,
        active: &[bool],
        cache: &mut Vec<(u64, Option<Matrix3<f64>>)>,
    ) -> Option<Matrix3<f64>> {
        if active.len() <= DIRECT_INVERSES && cache.len() == 1 << active.len() {
            // One slot per active set (empty: a key no set has).
            let slot = &mut cache[mask as usize];
            if slot.0 != mask {
                *slot = (mask, self.rigid_inverse(active));
            }
            return slot.1;
        }
        if let Some((_, inv)) = cache.iter().find(|(k, _)| *k == mask) {
            return *inv;
        }
        let inv = self.rigid_inverse(active);
        // A full cache is not grown (that would allocate on the hot path).
        if cache.len() < cache.capacity() {
            cache.push((mask, inv));
        }
        inv
    }

    fn rigid_solve(
        &self,
        active: &[bool],
        p: &Vector2<f64>,
        cache: &mut Vec<(u64, Option<Matrix3<f64>>)>,
    ) -> Option<[f64; 3]> {
        let w = self.geom.w;
        let minv = self.rigid_inverse_cached(active, cache)?;
        Some(mul3(&minv, [w, w * p.x, w * p.y]))
    }

    /// Each contact's load rates `[v₀, a, b]` at the start point `p0` under the
    /// active set whose inverse is `minv`: along a direction `d` from `p0`
    /// the load is `v₀ + s (a d_x + b d_y)` while the set holds.
    fn load_rates(&self, minv: &Matrix3<f64>, p0: &Vector2<f64>, out: &mut [[f64; 3]]) {
        let (w, gz) = (self.geom.w, self.geom.g.z);
        let c0 = minv * Vector3::new(w, w * p0.x, w * p0.y);
        let (cx, cy) = (minv.column(1) * (w * gz), minv.column(2) * (w * gz));
        let at = |c: &Vector3<f64>, q: &Vector2<f64>| c[0] + c[1] * q.x + c[2] * q.y;
        for (k, o) in self.geom.contacts.iter().zip(out) {
            *o = [at(&c0, &k.p), at(&cx, &k.p), at(&cy, &k.p)];
        }
    }

    /// The load rates from the kept start `p0` of the active set `mask`
    /// (up to [`DIRECT_INVERSES`] contacts), computed when first asked
    /// (`None`: the set cannot carry the body).
    #[inline(always)]
    fn set_rates<'t>(
        &self,
        mask: u64,
        inverses: &mut Vec<(u64, Option<Matrix3<f64>>)>,
        table: &'t mut SetTable,
        p0: &Vector2<f64>,
    ) -> Option<&'t SetRates> {
        let (word, bit) = ((mask >> 6) as usize, 1u64 << (mask & 63));
        if table.done[word] & bit == 0 {
            table.rates[mask as usize] = self.fill_set_rates(mask, inverses, p0)?;
            table.done[word] |= bit;
        }
        Some(&table.rates[mask as usize])
    }

    /// The rates of [`GeneralModel::set_rates`], computed.
    #[inline(never)]
    fn fill_set_rates(
        &self,
        mask: u64,
        inverses: &mut Vec<(u64, Option<Matrix3<f64>>)>,
        p0: &Vector2<f64>,
    ) -> Option<SetRates> {
        let n = self.geom.contacts.len();
        let flags: [bool; DIRECT_INVERSES] = std::array::from_fn(|i| mask & (1 << i) != 0);
        let minv = self.rigid_inverse_of_mask(mask, &flags[..n], inverses)?;
        let mut r = [[0.0; 3]; DIRECT_INVERSES];
        self.load_rates(&minv, p0, &mut r[..n]);
        let (w, gz) = (self.geom.w, self.geom.g.z);
        let c0 = minv.row(0) * Vector3::new(w, w * p0.x, w * p0.y);
        Some(SetRates {
            nv: std::array::from_fn(|i| if mask & (1 << i) != 0 { -r[i][0] } else { r[i][0] }),
            a: std::array::from_fn(|i| if mask & (1 << i) != 0 { r[i][1] } else { -r[i][1] }),
            b: std::array::from_fn(|i| if mask & (1 << i) != 0 { r[i][2] } else { -r[i][2] }),
            c0: [c0[0], minv[(0, 1)] * (w * gz), minv[(0, 2)] * (w * gz)],
        })
    }

    /// Consistent active set at a projected CoG `p`, starting from `active`.
    fn rigid_settle(
        &self,
        active: &mut [bool],
        p: &Vector2<f64>,
        cache: &mut Vec<(u64, Option<Matrix3<f64>>)>,
    ) -> Option<[f64; 3]> {
        let n = active.len();
        for _ in 0..4 * n {
            let c = self.rigid_solve(active, p, cache)?;
            let defl = |i: usize| {
                let q = self.geom.contacts[i].p;
                c[0] + c[1] * q.x + c[2] * q.y
            };
            // Most negative active deflection (load; the first of equals),
            // most positive inactive gap closure (the last of equals), in one pass.
            let scale = c[0].abs() + 1e-300;
            let mut worst_active: Option<(usize, f64)> = None;
            let mut worst_inactive: Option<(usize, f64)> = None;
            for (i, a) in active.iter().enumerate() {
                let d = defl(i);
                if *a {
                    if worst_active.is_none_or(|(_, m)| d.total_cmp(&m).is_lt()) {
                        worst_active = Some((i, d));
                    }
                } else if worst_inactive.is_none_or(|(_, m)| d.total_cmp(&m).is_ge()) {
                    worst_inactive = Some((i, d));
                }
            }
            if let Some((i, d)) = worst_active {
                if d < -1e-12 * scale {
                    active[i] = false;
                    continue;
                }
            }
            if let Some((j, d)) = worst_inactive {
                if d > 1e-12 * scale {
                    active[j] = true;
                    continue;
                }
            }
            return Some(c);
        }
        None
    }

    /// The projected CoG at the level tilt (the start of every slope path).
    fn level(&self) -> Vector2<f64> {
        project(&self.geom.g, &Vector2::zeros())
    }

    /// The rigid loads at `tau` into `r` (zero where lifted).
    fn rigid_loads(&self, tau: &Vector2<f64>, scratch: &mut Scratch, r: &mut [f64]) {
        if self.rigid_loads_by_set(tau, scratch, r) {
            return;
        }
        let p = project(&self.geom.g, tau);
        let active = &mut scratch.active;
        if !scratch.warm {
            active.fill(true);
        }
        let mut settled = self.rigid_settle(active, &p, &mut scratch.inverses);
        if settled.is_none() && scratch.warm {
            // From where every contact is down, as without the warm start.
            active.fill(true);
            settled = self.rigid_settle(active, &p, &mut scratch.inverses);
        }
        match settled {
            Some(c) => {
                for ((k, a), ri) in self.geom.contacts.iter().zip(active.iter()).zip(r.iter_mut()) {
                    *ri = if *a {
                        (k.k * (c[0] + c[1] * k.p.x + c[2] * k.p.y)).max(0.0)
                    } else {
                        0.0
                    };
                }
            }
            None => r.fill(0.0),
        }
    }

    /// [`GeneralModel::rigid_loads`] from the rates of each active set kept
    /// in `scratch` (up to [`DIRECT_INVERSES`] contacts): the settle's steps
    /// and choices of [`GeneralModel::rigid_settle`], each deflection `v₀ +
    /// a τ_x + b τ_y` instead of a solve. Returns whether it applied.
    fn rigid_loads_by_set(&self, tau: &Vector2<f64>, scratch: &mut Scratch, r: &mut [f64]) -> bool {
        let n = self.geom.contacts.len();
        let Scratch {
            active,
            inverses,
            keep,
            warm,
            sets,
            ..
        } = scratch;
        if !*keep || !masks_direct(n, self.labels.len(), inverses.len()) || active.len() != n || r.len() != n {
            return false;
        }
        let table = sets.get_or_insert_with(|| SetTable::boxed(n));
        let level = self.level();
        let all = (1u64 << n) - 1;
        let mut act = if *warm { table.act & all } else { all };
        let mut d = [0.0; DIRECT_INVERSES];
        let mut settled = self.settle_by_set(&mut act, tau, &mut d, inverses, table, &level);
        if !settled && *warm {
            // From where every contact is down, as without the warm start.
            act = all;
            settled = self.settle_by_set(&mut act, tau, &mut d, inverses, table, &level);
        }
        table.act = act;
        let c = &self.geom.contacts;
        for i in 0..n {
            r[i] = if settled && act & (1 << i) != 0 {
                (c[i].k * d[i]).max(0.0)
            } else {
                0.0
            };
        }
        true
    }

    /// [`GeneralModel::rigid_settle`] at `tau` of the set `act` (its bits),
    /// with each deflection from the set's rates into `d`. Returns whether
    /// it settled (else `act` is the set the steps ended on).
    #[allow(clippy::too_many_arguments)]
    fn settle_by_set(
        &self,
        act: &mut u64,
        tau: &Vector2<f64>,
        d: &mut [f64; DIRECT_INVERSES],
        inverses: &mut Vec<(u64, Option<Matrix3<f64>>)>,
        table: &mut SetTable,
        level: &Vector2<f64>,
    ) -> bool {
        let n = self.geom.contacts.len();
        let (x, y) = (tau.x, tau.y);
        for _ in 0..4 * n {
            let Some(r) = self.set_rates(*act, inverses, table, level) else {
                return false;
            };
            // The deflections, turned where lifted (see [`SetRates`]).
            for i in 0..DIRECT_INVERSES {
                d[i] = (-r.nv[i] + r.a[i] * x) + r.b[i] * y;
            }
            let scale = (r.c0[0] + r.c0[1] * x + r.c0[2] * y).abs() + 1e-300;
            // The most negative active deflection and the most positive
            // inactive one (the least turned one), over every lane (those
            // past the contacts are inactive at zero, which never flips one).
            let (mut lo, mut lo_off) = (f64::INFINITY, f64::INFINITY);
            for (i, di) in d.iter().enumerate() {
                let on = *act & (1 << i) != 0;
                lo = if on && *di < lo { *di } else { lo };
                lo_off = if !on && *di < lo_off { *di } else { lo_off };
            }
            // The contact that flips: the first of equal active ones, the
            // last of equal inactive ones (plain comparisons order as
            // `total_cmp` but for ±0, and a zero never flips a contact).
            let on = |i: &usize| *act & (1 << i) != 0;
            if lo < -1e-12 * scale {
                let i = (0..n).find(|i| on(i) && d[*i] == lo).unwrap_or(0);
                *act &= !(1 << i);
            } else if -lo_off > 1e-12 * scale {
                let j = (0..n).rev().find(|i| !on(i) && d[*i] == lo_off).unwrap_or(0);
                *act |= 1 << j;
            } else {
                return true;
            }
        }
        false
    }

    /// `ray_exit_convex(hull, p, d)`, with what depends on `p` alone (the
    /// edges, the distances inside them) kept in `cache` for the next path
    /// from the same point: the same operations, in the same order.
    fn hull_exit(&self, p: &Vector2<f64>, d: &Vector2<f64>, cache: &mut Option<HullStart>) -> Option<(f64, usize)> {
        let hull = &self.hull;
        let n = hull.len();
        if n < 3 {
            return None;
        }
        let key = bits(p);
        if cache.as_ref().is_none_or(|(k, _, _)| *k != key) {
            let mut edges = cache.take().map(|c| c.2).unwrap_or_default();
            edges.clear();
            let mut outside = false;
            for i in 0..n {
                let a = hull[i];
                let e = hull[(i + 1) % n] - a;
                // Inward normal of a CCW edge is (−e.y, e.x); distance inside = cross(e, p − a)/|e|.
                let inside = cross2(&e, &(p - a));
                outside |= inside < -1e-12 * e.norm();
                edges.push((e, inside));
            }
            *cache = Some((key, outside, edges));
        }
        let (_, outside, edges) = cache.as_ref()?;
        if *outside {
            return None;
        }
        let mut best: Option<(f64, usize)> = None;
        for (i, (e, inside)) in edges.iter().enumerate() {
            let rate = cross2(e, d); // d(inside)/ds
            if rate < 0.0 {
                let s = -inside / rate;
                if best.is_none_or(|(bs, _)| s < bs) {
                    best = Some((s, i));
                }
            }
        }
        best
    }

    /// The events of a rigid tractor; with `to_first_lift`, the active set
    /// is followed only until a group has lifted (every value found until
    /// then is the one of the whole path).
    fn rigid_events(&self, path: &TiltPath, scratch: &mut Scratch, to_first_lift: bool) {
        if to_first_lift && (self.rigid_sweep_heading(path, scratch) || self.rigid_first_step(path, scratch)) {
            return;
        }
        scratch.ev.reset(true);
        let n = self.geom.contacts.len();
        let ng = self.labels.len();
        let g = self.geom.g;
        let p_at = |s: f64| project(&g, &path.tau(s));
        let dp = path.dir * g.z;
        let Scratch {
            ev,
            active,
            flips: events,
            inverses,
            start,
            start_set,
            hull_start,
            keep,
            sets,
            ..
        } = scratch;
        // Overturn: the projected CoG leaves the hull of all contacts.
        let p0 = p_at(0.0);
        let exit = if *keep {
            self.hull_exit(&p0, &dp, hull_start)
        } else {
            ray_exit_convex(&self.hull, &p0, &dp)
        };
        let s_over = match exit {
            Some((s, _)) => s,
            None => {
                ev.overturn = Some(0.0);
                0.0
            }
        };
        active.fill(true);
        let mut s = 0.0;
        let record = |ev: &mut PathEvents, active: &[bool], s: f64| {
            // Bit `g`: group `g` has a contact down (one pass; the groups
            // one by one where there are more than 64).
            let mut down = 0u64;
            for i in 0..n {
                if !active[i] && ev.contact_lift[i].is_none() {
                    ev.contact_lift[i] = Some(s);
                }
                if active[i] && ng <= 64 {
                    down |= 1 << self.geom.contacts[i].group;
                }
            }
            for grp in 0..ng {
                let all_up = if ng <= 64 {
                    down & (1 << grp) == 0
                } else {
                    self.geom
                        .contacts
                        .iter()
                        .zip(active)
                        .all(|(c, a)| c.group != grp || !*a)
                };
                if ev.group_lift[grp].is_none() && all_up {
                    ev.group_lift[grp] = Some(s);
                    if ev.first_lift.is_none() {
                        ev.first_lift = Some((grp, s));
                    }
                }
            }
        };
        let w = self.geom.w;
        let settled = ev.overturn.is_none() && self.settle_start(&p0, active, inverses, start, start_set, *keep);
        let mut rates = match start {
            Some((_, _, _, r)) if *keep && !r.is_empty() => Some(&r[..]),
            _ => None,
        };
        // From the kept start, every active set's rates are kept too (one
        // slot per set: the direct inverse table).
        let by_set = rates.is_some() && masks_direct(n, ng, inverses.len()) && bits(&p0) == bits(&self.level());
        if by_set && sets.is_none() {
            *sets = Some(SetTable::boxed(n));
        }
        if settled {
            record(ev, active, 0.0);
        }
        // Bits of the active set and of each group's contacts (more than 64
        // contacts or groups: the active set recorded contact by contact).
        let masks = n <= 64 && ng <= 64;
        let mut act = if masks { active_mask(active) } else { 0 };
        if settled && !(to_first_lift && ev.first_lift.is_some()) {
            for _ in 0..4 * n + 8 {
                let mut s_next = f64::INFINITY;
                events.clear();
                let mut hit = |i: usize, v0: f64, slope: f64, active: &[bool]| {
                    let hits = if active[i] { slope < 0.0 } else { slope > 0.0 };
                    if hits {
                        let ds = (-v0 / slope).max(0.0);
                        events.push((i, s + ds));
                        s_next = s_next.min(s + ds);
                    }
                };
                if let Some(r) = rates.take() {
                    // The first step from the kept start: its rates along this direction.
                    for (i, [v0, a, b]) in r.iter().enumerate() {
                        hit(i, *v0, a * path.dir.x + b * path.dir.y, active);
                    }
                } else if let (true, Some(table)) = (by_set, sets.as_deref_mut()) {
                    // The active set's rates from the start: contact `i`'s
                    // load is `v₀ + s·rate` until the set changes, so it
                    // reaches zero at `−v₀/rate` (not before `s`).
                    let Some(r) = self.set_rates(act, inverses, table, &p0) else {
                        break;
                    };
                    for (i, se) in r.zeros(path.dir.x, path.dir.y, s)[..n].iter().enumerate() {
                        if *se < f64::INFINITY {
                            events.push((i, *se));
                            s_next = s_next.min(*se);
                        }
                    }
                } else {
                    // For a fixed active set the coefficients are linear in s:
                    // c(s) = M⁻¹ W [1, P(s)], one inverse per active set.
                    let minv = if masks {
                        self.rigid_inverse_of_mask(act, active, inverses)
                    } else {
                        self.rigid_inverse_cached(active, inverses)
                    };
                    let Some(minv) = minv else {
                        break;
                    };
                    let ps = p_at(s);
                    let c0 = mul3(&minv, [w, w * ps.x, w * ps.y]);
                    let c1 = mul3(&minv, [0.0, w * dp.x, w * dp.y]);
                    for i in 0..n {
                        let q = self.geom.contacts[i].p;
                        hit(
                            i,
                            c0[0] + c0[1] * q.x + c0[2] * q.y,
                            c1[0] + c1[1] * q.x + c1[2] * q.y,
                            active,
                        );
                    }
                }
                if s_next >= s_over || s_next > path.s_max {
                    break;
                }
                // Flip every contact whose event coincides (symmetric tractors).
                let tol = 1e-12 * (1.0 + s_next);
                let mut lifted = 0u64;
                for &(i, se) in events.iter() {
                    if se <= s_next + tol {
                        active[i] = !active[i];
                        if masks {
                            act ^= 1 << i;
                            if !active[i] {
                                lifted |= 1 << i;
                            }
                        }
                    }
                }
                s = s_next;
                if masks {
                    self.record_lifts(ev, act, lifted, s);
                } else {
                    record(ev, active, s);
                }
                let none_down = if masks { act == 0 } else { !active.iter().any(|a| *a) };
                if none_down || (to_first_lift && ev.first_lift.is_some()) {
                    break;
                }
            }
        }
        if ev.overturn.is_none() && s_over <= path.s_max {
            ev.overturn = Some(s_over);
        }
        let done = to_first_lift && ev.first_lift.is_some();
        if let (false, Some(so), Some((_, e))) = (done, ev.overturn, exit) {
            // Everything off the tipping edge lifts at the overturn.
            let a = self.hull[e];
            let b = self.hull[(e + 1) % self.hull.len()];
            let len = (b - a).norm();
            for (i, c) in self.geom.contacts.iter().enumerate() {
                active[i] = (cross2(&(b - a), &(c.p - a)) / len).abs() < 1e-9 * (1.0 + len);
                if active[i] && !ev.tipping_edge.contains(&c.group) {
                    ev.tipping_edge.push(c.group);
                }
            }
            record(ev, active, so);
        }
        ev.all_down_lift.clone_from(&ev.group_lift);
    }

    /// Settle a path's start `p0` into `active`; whether it settles. The
    /// settled start is the same for every path from the same point, and so
    /// are its loads' rates along any direction: with `keep` both are kept in
    /// `start` (its active set in bits in `start_set`) for the next path.
    fn settle_start(
        &self,
        p0: &Vector2<f64>,
        active: &mut [bool],
        inverses: &mut Vec<(u64, Option<Matrix3<f64>>)>,
        start: &mut Option<SettledStart>,
        start_set: &mut u64,
        keep: bool,
    ) -> bool {
        let n = self.geom.contacts.len();
        let key = bits(p0);
        match start {
            _ if !keep => self.rigid_settle(active, p0, inverses).is_some(),
            Some((k, a, c, _)) if *k == key => {
                active.copy_from_slice(a);
                c.is_some()
            }
            _ => {
                let c = self.rigid_settle(active, p0, inverses);
                let r = match (c, self.rigid_inverse_cached(active, inverses)) {
                    (Some(_), Some(minv)) => {
                        let mut r = vec![[0.0; 3]; n];
                        self.load_rates(&minv, p0, &mut r);
                        r
                    }
                    _ => Vec::new(),
                };
                *start = Some((key, active.to_vec(), c, r));
                *start_set = if n <= 64 { active_mask(active) } else { 0 };
                c.is_some()
            }
        }
    }

    /// [`GeneralModel::rigid_events`] to the first group lift from a kept
    /// start, where every active set has its slot (up to
    /// [`DIRECT_INVERSES`] contacts: every heading of a sweep after the
    /// first): the same steps by the same operations, with the active set
    /// in bits and only the overturn and the first group lift booked.
    /// Returns whether it applied (else nothing is booked).
    fn rigid_sweep_heading(&self, path: &TiltPath, scratch: &mut Scratch) -> bool {
        let (n, ng) = (self.geom.contacts.len(), self.labels.len());
        let Scratch {
            ev,
            inverses,
            start,
            start_set,
            hull_start,
            keep,
            sets,
            ..
        } = scratch;
        // From level (the start the rates are kept for).
        if !*keep || !masks_direct(n, ng, inverses.len()) || path.tau0 != Vector2::zeros() {
            return false;
        }
        let g = self.geom.g;
        let p0 = self.level();
        let Some((key, _, Some(_), rates)) = start.as_ref() else {
            return false;
        };
        if rates.is_empty() || *key != bits(&p0) {
            return false;
        }
        let dp = path.dir * g.z;
        let Some((s_over, e)) = self.hull_exit(&p0, &dp, hull_start) else {
            return false;
        };
        // Only the overturn and the first lift are booked.
        ev.reset(false);
        let table = sets.get_or_insert_with(|| SetTable::boxed(n));
        let overturn = (s_over <= path.s_max).then_some(s_over);
        ev.overturn = overturn;
        // The first group with every contact of `act` up.
        let all_up = |act: u64| self.group_masks.iter().position(|m| m & act == 0);
        let mut act = *start_set;
        let all = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
        if act != all {
            if let Some(grp) = all_up(act) {
                ev.first_lift = Some((grp, 0.0));
                return true;
            }
        }
        let (dx, dy) = (path.dir.x, path.dir.y);
        let mut s = 0.0;
        // The start's set has its rates kept with it (the same bits).
        let mut r = self.set_rates(act, inverses, table, &p0);
        for _ in 0..4 * n + 8 {
            let Some(rates) = r else {
                break;
            };
            // (The lanes past the contacts have no rates: never an event.)
            let at = rates.zeros(dx, dy, s);
            let s_next = earliest(&at);
            if s_next >= s_over || s_next > path.s_max {
                break;
            }
            // Flip every contact whose event coincides (symmetric tractors).
            let lim = s_next + 1e-12 * (1.0 + s_next);
            let mut flips = 0u64;
            for (i, t) in at.iter().enumerate() {
                flips |= u64::from(*t <= lim) << i;
            }
            act ^= flips;
            s = s_next;
            if let Some(grp) = all_up(act) {
                ev.first_lift = Some((grp, s));
                return true;
            }
            r = self.set_rates(act, inverses, table, &p0);
        }
        // No group lifts before the overturn: what is off the tipping edge lifts at it.
        if let Some(so) = overturn {
            let a = self.hull[e];
            let b = self.hull[(e + 1) % self.hull.len()];
            let len = (b - a).norm();
            let mut on_edge = 0u64;
            for (i, c) in self.geom.contacts.iter().enumerate() {
                if (cross2(&(b - a), &(c.p - a)) / len).abs() < 1e-9 * (1.0 + len) {
                    on_edge |= 1 << i;
                }
            }
            ev.first_lift = all_up(on_edge).map(|grp| (grp, so));
        }
        true
    }

    /// [`GeneralModel::rigid_events`] to the first group lift where that is
    /// the first step from a kept start with every contact down (a path
    /// not from level, or more than [`DIRECT_INVERSES`] contacts; else
    /// [`GeneralModel::rigid_sweep_heading`]): the overturn and the first
    /// lift by the same operations, without the bookkeeping of the other
    /// contacts.
    /// Returns whether it applied (else nothing is booked).
    fn rigid_first_step(&self, path: &TiltPath, scratch: &mut Scratch) -> bool {
        let g = self.geom.g;
        let p0 = project(&g, &path.tau(0.0));
        let Scratch {
            ev,
            start,
            hull_start,
            keep,
            ..
        } = scratch;
        let Some((key, a0, Some(_), rates)) = start.as_ref() else {
            return false;
        };
        let n = a0.len();
        if !*keep || n > 64 || self.labels.len() > 64 || rates.is_empty() || *key != bits(&p0) || !a0.iter().all(|a| *a)
        {
            return false;
        }
        let dp = path.dir * g.z;
        let Some((s_over, e)) = self.hull_exit(&p0, &dp, hull_start) else {
            return false;
        };
        // Only the overturn and the first lift are booked.
        ev.reset(false);
        let mut s_next = f64::INFINITY;
        for [v0, a, b] in rates {
            let slope = a * path.dir.x + b * path.dir.y;
            if slope < 0.0 {
                s_next = s_next.min((-v0 / slope).max(0.0));
            }
        }
        let overturn = (s_over <= path.s_max).then_some(s_over);
        if s_next >= s_over || s_next > path.s_max {
            // Nothing lifts before the overturn: what is off the tipping edge lifts at it.
            let Some(so) = overturn else {
                ev.overturn = None;
                return true;
            };
            let a = self.hull[e];
            let b = self.hull[(e + 1) % self.hull.len()];
            let len = (b - a).norm();
            let mut on_edge = 0u64;
            for (i, c) in self.geom.contacts.iter().enumerate() {
                if (cross2(&(b - a), &(c.p - a)) / len).abs() < 1e-9 * (1.0 + len) {
                    on_edge |= 1 << i;
                }
            }
            ev.overturn = overturn;
            ev.first_lift = (0..self.labels.len())
                .find(|&grp| self.group_masks[grp] & on_edge == 0)
                .map(|grp| (grp, so));
            return true;
        }
        let tol = 1e-12 * (1.0 + s_next);
        let mut down = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
        for (i, [v0, a, b]) in rates.iter().enumerate() {
            let slope = a * path.dir.x + b * path.dir.y;
            if slope < 0.0 && (-v0 / slope).max(0.0) <= s_next + tol {
                down &= !(1 << i);
            }
        }
        let Some(grp) = (0..self.labels.len()).find(|&grp| self.group_masks[grp] & down == 0) else {
            return false;
        };
        ev.overturn = overturn;
        ev.first_lift = Some((grp, s_next));
        true
    }

    /// The contacts of `lifted` (bits) have just unloaded at `s`, `act` the
    /// active set after it: [`rigid_events`]'s record of the active set, for
    /// the changed contacts only (a group can lift only with one of its
    /// contacts; groups are booked in their order, as there).
    fn record_lifts(&self, ev: &mut PathEvents, act: u64, lifted: u64, s: f64) {
        let mut groups = 0u64;
        let mut m = lifted;
        while m != 0 {
            let i = m.trailing_zeros() as usize;
            m &= m - 1;
            if ev.contact_lift[i].is_none() {
                ev.contact_lift[i] = Some(s);
            }
            groups |= 1 << self.geom.contacts[i].group;
        }
        while groups != 0 {
            let grp = groups.trailing_zeros() as usize;
            groups &= groups - 1;
            if ev.group_lift[grp].is_none() && self.group_masks[grp] & act == 0 {
                ev.group_lift[grp] = Some(s);
                if ev.first_lift.is_none() {
                    ev.first_lift = Some((grp, s));
                }
            }
        }
    }

    // ---------------------------------------------------------------- pivot

    /// Phase 0 of a pivoting axle: the four reactions (N, along gravity) and
    /// the determinant of the system.
    fn pivot_phase0(&self, p: &PivotModel, tau: &Vector2<f64>) -> ([f64; 4], f64) {
        let gm = &self.geom;
        let c = &gm.contacts;
        let pp = project(&gm.g, tau);
        let qy = p.q.y + p.q.z * tau.y;
        let gfy = gm.gf.y + gm.gf.z * tau.y;
        let row4 = |i: usize| if c[i].body == Body::Front { c[i].p.y - qy } else { 0.0 };
        let b = [gm.w, gm.w * pp.x, gm.w * pp.y, gm.wf * (gfy - qy)];
        if let Some(s) = &p.phase0 {
            // Rows 1–3 eliminated once; row 4 is zero on the two rear contacts.
            return s.solve(row4(2), row4(3), b);
        }
        let a = [
            [1.0, 1.0, 1.0, 1.0],
            [c[0].p.x, c[1].p.x, c[2].p.x, c[3].p.x],
            [c[0].p.y, c[1].p.y, c[2].p.y, c[3].p.y],
            [row4(0), row4(1), row4(2), row4(3)],
        ];
        solve4(a, b)
    }

    fn pivot_events(&self, p: &PivotModel, path: &TiltPath, scratch: &mut Scratch, extent: Extent) {
        let reactions = p.reactions_along(self, path, scratch.keep);
        let ev = &mut scratch.ev;
        let Some((wheel, s_lift, roots)) = self.first_pivot_lift(&reactions, path, ev) else {
            return; // stable over the whole path
        };
        ev.mark_lift(wheel, self.geom.contacts[wheel].group, s_lift);
        ev.phase = PivotPhase::Lifted {
            wheel,
            s_lift,
            s_stop: None,
        };
        if extent.pivot_to_first_lift() {
            return;
        }
        if self.body_leaves_the_ground(wheel, s_lift, &roots, ev) {
            return;
        }
        let Some(mech) = p.mechanism(&self.geom, wheel) else {
            ev.overturn = Some(s_lift);
            return;
        };
        let Some(stop) = mech.stop.as_ref() else {
            // The stop is never reached: the lifted body falls over.
            ev.overturn = Some(s_lift);
            return;
        };
        let Some(s_stop) = self.mechanism_to_stop(mech, s_lift, path, ev) else {
            return;
        };
        ev.stop_contact = Some(s_stop);
        ev.phase = PivotPhase::Lifted {
            wheel,
            s_lift,
            s_stop: Some(s_stop),
        };
        self.overturn_on_stop(stop, s_stop, path, ev);
    }

    /// The first contact to unload with all four down (`all_down_lift` of
    /// every group on the way): the wheel, where, and every contact's root.
    /// `None` when none unloads along the path.
    fn first_pivot_lift(
        &self,
        r: &Phase0Reactions,
        path: &TiltPath,
        ev: &mut PathEvents,
    ) -> Option<(usize, f64, [Option<f64>; 4])> {
        let n = self.geom.contacts.len();
        // The most negative reaction at the start (the first of equals), if any.
        let mut start_lifted: Option<(usize, f64)> = None;
        for i in 0..n {
            let r0 = r.at(i, 0.0);
            if r0 <= 0.0 && start_lifted.is_none_or(|(_, m)| r0.total_cmp(&m).is_lt()) {
                start_lifted = Some((i, r0));
            }
        }
        let mut roots = [None; 4];
        let mut first: Option<(usize, f64)> = None;
        for (i, root) in roots.iter_mut().enumerate() {
            let q = r.q[i];
            let mut cands = quadratic_roots(q[0], q[1], q[2]);
            if let [Some(a), Some(b)] = cands {
                if b < a {
                    cands = [Some(b), Some(a)];
                }
            }
            for s in cands.into_iter().flatten() {
                if s > 1e-12 && s <= path.s_max {
                    let h = 1e-7 * (1.0 + s);
                    if r.at(i, s + h) < 0.0 && r.at(i, (s - h).max(0.0)) >= -1e-12 * self.geom.w {
                        *root = Some(s);
                        break;
                    }
                }
            }
            ev.all_down_lift[self.geom.contacts[i].group] = *root;
            if let Some(s) = *root {
                if first.is_none_or(|(_, m)| s.total_cmp(&m).is_lt()) {
                    first = Some((i, s));
                }
            }
        }
        let (wheel, s_lift) = match start_lifted {
            Some((i, _)) => (i, 0.0),
            None => first?,
        };
        Some((wheel, s_lift, roots))
    }

    /// A second wheel of the same body unloading at the same slope: that body
    /// leaves the ground entirely and the tractor pitches over the other
    /// axle. Returns whether it does (the overturn is then booked).
    fn body_leaves_the_ground(&self, wheel: usize, s_lift: f64, roots: &[Option<f64>; 4], ev: &mut PathEvents) -> bool {
        let c = &self.geom.contacts;
        let n = c.len();
        let same_time = |i: usize| i != wheel && roots[i].is_some_and(|s| (s - s_lift).abs() <= 1e-9 * (1.0 + s_lift));
        let Some(other) = (0..n).find(|&i| same_time(i) && c[i].body == c[wheel].body) else {
            return false;
        };
        ev.mark_lift(other, c[other].group, s_lift);
        ev.overturn = Some(s_lift);
        ev.tipping_edge.clear();
        ev.tipping_edge
            .extend((0..n).filter(|&i| i != wheel && i != other).map(|i| c[i].group));
        true
    }

    /// The mechanism phase after the first lift: the tractor stands on the
    /// three remaining contacts while the mechanism moves toward the stop.
    /// Returns where the stop is reached, or `None` when the path ends first
    /// or the tractor overturns on the three contacts (booked in `ev`).
    fn mechanism_to_stop(&self, mech: &Mechanism, s_lift: f64, path: &TiltPath, ev: &mut PathEvents) -> Option<f64> {
        let tau_l = path.tau(s_lift);
        let du = |[a, bx, by]: [f64; 3], tau: &Vector2<f64>| a - tau.x * bx - tau.y * by;
        let nk = MECH_SAMPLES;
        // Each sample read once (a compliant iterate's mechanism computes it where read).
        let mut last = None;
        let snaps = (0..nk).all(|k| {
            let gk = mech.grad(&self.geom, k);
            if k == nk - 1 {
                last = Some(gk);
            }
            du(gk, &tau_l) < 0.0
        });
        // While the mechanism moves slowly toward the stop, the tractor stands on the
        // three remaining contacts; it overturns if its CoG leaves their triangle
        // first (positions and CoG of the level configuration: the mechanism angle
        // stays below the stop in this phase).
        let level_tri = &mech.level;
        let moving_exit = level_tri
            .exit(&project(&self.geom.g, &tau_l), &(path.dir * self.geom.g.z))
            .map(|(ds, e)| (s_lift + ds, e));
        let s_stop = if snaps {
            Some(s_lift)
        } else {
            // Equilibrium moves toward the stop as s grows: it is reached where
            // the potential gradient at the stop changes sign (linear in s).
            let g_stop = last.unwrap_or_else(|| mech.grad(&self.geom, nk - 1));
            let [_, bx, by] = g_stop;
            let a = du(g_stop, &path.tau0);
            let b = -(path.dir.x * bx + path.dir.y * by);
            (b < 0.0).then(|| (-a / b).max(s_lift)).filter(|s| *s <= path.s_max)
        };
        match (s_stop, moving_exit) {
            (Some(ss), _) if snaps => Some(ss),
            (ss, Some((se, e))) if ss.is_none_or(|ss| se < ss) => {
                if se <= path.s_max {
                    ev.overturn = Some(se);
                    let opposite = level_tri.idx[(e + 2) % 3];
                    ev.mark_lift(opposite, self.geom.contacts[opposite].group, se);
                    ev.tipping_edge.clear();
                    ev.tipping_edge.extend([
                        self.geom.contacts[level_tri.idx[e]].group,
                        self.geom.contacts[level_tri.idx[(e + 1) % 3]].group,
                    ]);
                }
                None
            }
            (ss, _) => ss,
        }
    }

    /// On the stop the tractor is rigid on three contacts: it overturns
    /// where the weight line leaves their triangle (at once if it is already
    /// outside when the stop is reached).
    fn overturn_on_stop(&self, stop: &StopConfig, s_stop: f64, path: &TiltPath, ev: &mut PathEvents) {
        let tri = &stop.tri;
        let pt = project(&stop.cog, &path.tau(s_stop));
        let dp = path.dir * stop.cog.z;
        let (so, e) = match tri.exit(&pt, &dp) {
            Some((ds, e)) if s_stop + ds <= path.s_max => (s_stop + ds, e),
            Some(_) => return,
            None => (s_stop, tri.nearest_edge(&pt)),
        };
        ev.overturn = Some(so);
        let opposite = tri.idx[(e + 2) % 3];
        ev.mark_lift(opposite, self.geom.contacts[opposite].group, so);
        ev.tipping_edge.clear();
        ev.tipping_edge.extend([
            self.geom.contacts[tri.idx[e]].group,
            self.geom.contacts[tri.idx[(e + 1) % 3]].group,
        ]);
    }
}

/// The pivoting axle of a geometry (`None`: no pivot, or a zero oscillation
/// limit), with the phase-0 system's contact rows eliminated (`phase0`:
/// those of a model with the same contacts) and its mechanisms to be built.
fn pivot_model(
    geom: &Geometry,
    phase0: Option<Option<Solve4FixedTop>>,
    one_path: bool,
    rolls: Option<Arc<FrontRolls>>,
) -> Option<PivotModel> {
    geom.pivot.filter(|(_, limit)| *limit > 0.0).map(|(q, limit)| {
        let c = &geom.contacts;
        let phase0 = phase0.unwrap_or_else(|| {
            (c.len() == 4 && c[0].body != Body::Front && c[1].body != Body::Front).then(|| {
                Solve4FixedTop::new([
                    [1.0, 1.0, 1.0, 1.0],
                    [c[0].p.x, c[1].p.x, c[2].p.x, c[3].p.x],
                    [c[0].p.y, c[1].p.y, c[2].p.y, c[3].p.y],
                ])
            })
        });
        PivotModel {
            q,
            limit,
            mech: (0..c.len()).map(|_| OnceLock::new()).collect(),
            phase0,
            poly: OnceLock::new(),
            one_path,
            rolls: rolls.unwrap_or_default(),
        }
    })
}

/// The three contacts other than `wheel` where they stand level.
fn level_triangle(c: &[Contact], wheel: usize) -> Triangle {
    let o = others_of(wheel);
    Triangle::new([c[o[0]].p, c[o[1]].p, c[o[2]].p], o)
}

/// The three contacts of a pivoting-axle tractor other than `wheel`, in order.
fn others_of(wheel: usize) -> [usize; 3] {
    let mut o = [0; 3];
    for (k, i) in (0..4).filter(|&i| i != wheel).enumerate() {
        o[k] = i;
    }
    o
}

/// Barycentric coordinates of `p` in a triangle.
fn barycentric(t: &[Vector2<f64>; 3], p: &Vector2<f64>) -> [f64; 3] {
    let area = cross2(&(t[1] - t[0]), &(t[2] - t[0]));
    let a = cross2(&(t[1] - p), &(t[2] - p)) / area;
    let b = cross2(&(t[2] - p), &(t[0] - p)) / area;
    [a, b, 1.0 - a - b]
}

/// Order a triangle counter-clockwise, carrying the contact indices along.
fn ccw(pos: [Vector2<f64>; 3], idx: [usize; 3]) -> ([Vector2<f64>; 3], [usize; 3]) {
    if cross2(&(pos[1] - pos[0]), &(pos[2] - pos[0])) >= 0.0 {
        (pos, idx)
    } else {
        ([pos[0], pos[2], pos[1]], [idx[0], idx[2], idx[1]])
    }
}

fn geometry_of(t: &Tractor, contacts: &[GroundContact]) -> Geometry {
    let rb = t.rear_body();
    let fb = t.front_body();
    Geometry {
        w: t.mass,
        g: t.cog,
        wr: rb.mass,
        gr: rb.cog,
        wf: fb.mass,
        gf: fb.cog,
        pivot: t.front_axle.map(|a| (a.pivot, a.limit)),
        contacts: contacts
            .iter()
            .map(|c| Contact {
                p: Vector2::new(c.position.x, c.position.y),
                k: c.stiffness,
                kz: contact_stiffness(t, c).0,
                ky: contact_stiffness(t, c).1,
                group: c.group,
                end: c.end,
                side: c.side,
                body: c.body,
            })
            .collect(),
    }
}

/// The first two contacts on `body`, in order (`None`: fewer).
fn first_two(c: &[Contact], body: Body) -> Option<[usize; 2]> {
    let mut on = (0..c.len()).filter(|&i| c[i].body == body);
    Some([on.next()?, on.next()?])
}

/// The potential's gradient at a sample from the rear and front CoGs' derivatives.
fn gradient(g: &Geometry, (dr, df): (Vector3<f64>, Vector3<f64>)) -> [f64; 3] {
    [
        g.wr * dr.z + g.wf * df.z,
        g.wr * dr.x + g.wf * df.x,
        g.wr * dr.y + g.wf * df.y,
    ]
}

/// The front axle's roll about `x` at the mechanism's samples (`ψ_k ± h`,
/// entries `2k` and `2k + 1`) and at the stop (the last), for `σ = +1` and
/// `−1`: a function of the oscillation limit alone, so a model and its
/// deflected copies share them (a compliant iterate rebuilds its mechanism,
/// and these were a quarter of it).
#[derive(Debug, Default)]
struct FrontRolls([OnceLock<[Matrix3<f64>; 2 * MECH_SAMPLES + 1]>; 2]);

impl FrontRolls {
    fn get(&self, sigma: f64, limit: f64) -> &[Matrix3<f64>; 2 * MECH_SAMPLES + 1] {
        self.0[usize::from(sigma < 0.0)].get_or_init(|| {
            let h = FRONT_STEP;
            std::array::from_fn(|i| {
                let psi = if i == 2 * MECH_SAMPLES {
                    limit
                } else {
                    let psi = limit * (i / 2 + 1) as f64 / MECH_SAMPLES as f64;
                    if i % 2 == 0 {
                        psi + h
                    } else {
                        psi - h
                    }
                };
                rotation_about(&Vector3::x(), sigma * psi)
            })
        })
    }
}

/// The front axle's central differences' step, rad.
const FRONT_STEP: f64 = 1e-6;

/// How the bodies move after a wheel lifts (see [`mechanism`]).
#[derive(Debug, Clone)]
enum Kinematics {
    /// The rear body turns by `φ` about the unit axis `u` through `a3`, to `end`.
    Rear {
        u: Vector3<f64>,
        a3: Vector3<f64>,
        end: f64,
    },
    /// The front axle rolls by `σψ` about the pivot `q`, to `limit`; the rear
    /// body pitches to keep the other front wheel, at `b3`, down.
    Front {
        q: Vector3<f64>,
        sigma: f64,
        b3: Vector3<f64>,
        limit: f64,
        rolls: Arc<FrontRolls>,
    },
}

/// A configuration of the front-axle mechanism: its roll, the rear body's pitch and the pitch angle.
type FrontConfig = (Matrix3<f64>, Matrix3<f64>, f64);

impl Kinematics {
    /// The configuration at the front axle's roll `rx` (`rotation_about(x, σψ)`).
    fn front_config(q: &Vector3<f64>, b3: &Vector3<f64>, rx: Matrix3<f64>) -> FrontConfig {
        let rb = q + rx * (b3 - q);
        let p = rb.z.atan2(rb.x);
        let ry = rotation_about(&Vector3::y(), p);
        (rx, ry, p)
    }

    /// A point of the front axle in a configuration.
    fn front_point(q: &Vector3<f64>, (rx, ry, _): &FrontConfig, r: &Vector3<f64>) -> Vector3<f64> {
        ry * (q + rx * (r - q))
    }

    /// A point of the rear body in a configuration.
    fn rear_point((_, ry, _): &FrontConfig, r: &Vector3<f64>) -> Vector3<f64> {
        ry * r
    }

    /// The rear and front CoGs' derivatives with respect to the mechanism
    /// coordinate at sample `k` (the front axle's by central differences).
    fn sample(&self, g: &Geometry, k: usize) -> (Vector3<f64>, Vector3<f64>) {
        match self {
            Kinematics::Rear { u, a3, end } => {
                let phi = end * (k + 1) as f64 / MECH_SAMPLES as f64;
                let r = rotation_about(u, phi);
                (u.cross(&(r * (g.gr - a3))), Vector3::zeros())
            }
            Kinematics::Front {
                q,
                sigma,
                b3,
                limit,
                rolls,
            } => {
                let h = FRONT_STEP;
                let rx = rolls.get(*sigma, *limit);
                let plus = Self::front_config(q, b3, rx[2 * k]);
                let minus = Self::front_config(q, b3, rx[2 * k + 1]);
                let dr = (Self::rear_point(&plus, &g.gr) - Self::rear_point(&minus, &g.gr)) / (2.0 * h);
                let df = (Self::front_point(q, &plus, &g.gf) - Self::front_point(q, &minus, &g.gf)) / (2.0 * h);
                (dr, df)
            }
        }
    }
}

impl Mechanism {
    /// The potential's gradient at sample `k` (see `grad`); `g`: the geometry it was built for.
    fn grad(&self, g: &Geometry, k: usize) -> [f64; 3] {
        match &self.grad {
            Some(grad) => grad[k],
            None => gradient(g, self.kin.sample(g, k)),
        }
    }
}

/// A small rigid displacement of the bodies, `[t_x, t_y, t_z, w_x, w_y, w_z]`:
/// a point `p` moves to `p + t + w × p`.
type Displacement = [f64; 6];

/// `base` with its CoGs and pivot displaced by `d` (the contacts stay).
fn displaced(base: &Geometry, d: &Displacement) -> Geometry {
    let t = Vector3::new(d[0], d[1], d[2]);
    let w = Vector3::new(d[3], d[4], d[5]);
    let moved = |p: Vector3<f64>| p + t + w.cross(&p);
    let mut g = base.clone();
    g.g = moved(base.g);
    g.gr = moved(base.gr);
    g.gf = moved(base.gf);
    g.pivot = base.pivot.map(|(q, lim)| (moved(q), lim));
    g
}

/// The displacements at the compliant fixed points of the last points of a
/// curve (equal steps in slope), from which the next point's iterates start.
/// From the rigid tractor a point takes about nine iterates (its first step
/// the whole deflection, then a contraction by about 30 a step to the
/// 1e-12 m of the stopping test); from the last four points' fixed points
/// extrapolated (cubically, 0.25° apart; quadratically from three was 4e-8 m
/// off on the reference 4WD, five iterates) it takes four. A start is kept
/// only where its iterates contract; otherwise the point is computed again
/// from the rigid tractor, and the history starts over where that does not
/// contract either (docs/validation.md §7).
#[derive(Debug, Clone, Default)]
pub(crate) struct WarmStart {
    /// The last points' displacements, the latest last (at most four).
    hist: Vec<Displacement>,
}

impl WarmStart {
    /// The next point's start: the last points' displacements extrapolated
    /// (cubically from four, quadratically from three, linearly from two),
    /// `None` without any.
    fn predict(&self) -> Option<Displacement> {
        let h = &self.hist;
        match h.len() {
            0 => None,
            1 => Some(h[0]),
            2 => Some(std::array::from_fn(|k| 2.0 * h[1][k] - h[0][k])),
            3 => Some(std::array::from_fn(|k| 3.0 * (h[2][k] - h[1][k]) + h[0][k])),
            _ => Some(std::array::from_fn(|k| {
                4.0 * (h[3][k] + h[1][k]) - 6.0 * h[2][k] - h[0][k]
            })),
        }
    }

    /// [`GeneralModel::compliant_group_loads`] at the curve's next point, into `out`.
    pub(crate) fn loads(&mut self, m: &GeneralModel, path: &TiltPath, s: f64, out: &mut [f64]) {
        let warm = self
            .predict()
            .map(|st| m.compliant_group_loads_from(path, s, Some(&st), out))
            .filter(|r| r.1);
        let (d, contracted) = warm.unwrap_or_else(|| m.compliant_group_loads_from(path, s, None, out));
        if !contracted {
            self.hist.clear();
            return;
        }
        if self.hist.len() == 4 {
            self.hist.remove(0);
        }
        self.hist.push(d);
    }
}

/// How a compliant fixed point's iterates stop: at a step below `tol` (in
/// the path parameter, relative to `1 + s`), after `steps`, and with `ends`
/// where [`fixed_point_end`] knows the end.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Stopping {
    tol: f64,
    steps: usize,
    ends: bool,
}

impl Stopping {
    const DEFAULT: Stopping = Stopping {
        tol: 1e-10,
        steps: FIXED_POINT_STEPS,
        ends: true,
    };
    /// The plain iteration to `tol` (the reference of the tests: 1e-14 in
    /// 200 steps, the same iterate of a cycle of two or three as 50).
    #[cfg(test)]
    fn plain(tol: f64, steps: usize) -> Stopping {
        Stopping {
            tol,
            steps,
            ends: false,
        }
    }
}

/// Most iterates of a compliant fixed point; a sequence that has not
/// converged by then ends at its last (a cycle between two phases, see
/// [`fixed_point_end`]).
const FIXED_POINT_STEPS: usize = 50;

/// Where a compliant fixed point's sequence of iterates ends, known before
/// it gets there: `s` the event's path parameter at the last four iterates
/// and `d` their models' displacements (the latest first, NaN before the
/// first), the latest iterate `steps`.
///
/// * A cycle: the latest iterate's model and parameter are those of two or
///   three iterates before (to round-off), so the sequence repeats and
///   ends, unconverged, at the iterate [`FIXED_POINT_STEPS`] (its value
///   read off the cycle: iterating there gives it to round-off).
/// * Unconverged at the last iterate, [`FIXED_POINT_STEPS`]: that iterate,
///   with its geometric tail where it converges slowly (a cycle's ratios
///   are −1: none). See docs/validation.md §7.
fn fixed_point_end(s: &[f64; 4], d: &[Displacement; 4], steps: usize) -> Option<f64> {
    if steps == FIXED_POINT_STEPS {
        // Unconverged at the last iterate: its tail where it converges geometrically (slowly).
        return Some(s[0] + geometric_tail(s).map_or(0.0, |t| t.0));
    }
    // The same state to round-off (1e-13 in `s`, 1e-12 m or rad in the
    // displacement; a cycle's iterates wander by 1e-15 about their states).
    let same = |a: usize, b: usize| {
        (s[a] - s[b]).abs() <= 1e-13 * (1.0 + s[a].abs()) && (0..6).all(|k| (d[a][k] - d[b][k]).abs() <= 1e-12)
    };
    for p in 2..=3 {
        if same(0, p) && steps >= p && steps <= FIXED_POINT_STEPS {
            // The iterate `FIXED_POINT_STEPS` is `steps − i` with `i ≡ steps − FIXED_POINT_STEPS` (mod p).
            return Some(s[(p - (FIXED_POINT_STEPS - steps) % p) % p]);
        }
    }
    None
}

/// The rest of a sequence converging geometrically from its last four
/// values `s` (the latest first), Aitken's `Δ₀ λ/(1 − λ)` with the ratio
/// of the last two steps `λ = Δ₀/Δ₁`, and that estimate's error: where the
/// last two ratios agree within a quarter and contract (|λ| ≤ 0.9), the
/// tail's change under their difference, and a tenth of λ more.
fn geometric_tail(s: &[f64; 4]) -> Option<(f64, f64)> {
    let (d0, d1, d2) = (s[0] - s[1], s[1] - s[2], s[2] - s[3]);
    if !(d1 != 0.0 && d2 != 0.0) {
        return None;
    }
    let (l0, l1) = (d0 / d1, d1 / d2);
    if !(l0.abs() <= 0.9 && (l0 - l1).abs() <= 0.25 * l0.abs()) {
        return None;
    }
    let error = d0.abs() * ((l0 - l1).abs() + 0.1 * l0.abs()) / ((1.0 - l0.abs()) * (1.0 - l0.abs()));
    Some((d0 * l0 / (1.0 - l0), error))
}

/// Number of sample points of the potential gradient between level and the stop.
const MECH_SAMPLES: usize = 8;

/// Kinematics of the motion after wheel `w` lifts (see the module docs).
/// `keep`: the potential's gradient computed at every sample and kept.
/// `rolls`: the front axle's rolls (see [`FrontRolls`]).
fn mechanism(
    g: &Geometry,
    q: Vector3<f64>,
    limit: f64,
    w: usize,
    keep: bool,
    rolls: &Arc<FrontRolls>,
) -> Option<Mechanism> {
    let kept = |kin: &Kinematics| keep.then(|| std::array::from_fn(|k| gradient(g, kin.sample(g, k))));
    let c = &g.contacts;
    let cw = c[w].p;
    let cw3 = Vector3::new(cw.x, cw.y, 0.0);
    match c[w].body {
        Body::Rear => {
            // The rear body turns about the line from its other contact to the pivot.
            let a_idx = (0..c.len()).find(|&i| i != w && c[i].body == Body::Rear)?;
            let a3 = Vector3::new(c[a_idx].p.x, c[a_idx].p.y, 0.0);
            let u0 = (q - a3).normalize();
            let sigma = if u0.cross(&(cw3 - a3)).z >= 0.0 { 1.0 } else { -1.0 };
            let u = u0 * sigma;
            let phi_stop = roll_stop_angle(&u, limit);
            let fronts = first_two(c, Body::Front)?;
            let end = phi_stop.unwrap_or(1.5);
            let stop = phi_stop.map(|ps| {
                let r = rotation_about(&u, ps);
                let gr = a3 + r * (g.gr - a3);
                let cog = (gr * g.wr + g.gf * g.wf) / g.w;
                let idx = [a_idx, fronts[0], fronts[1]];
                let positions = [c[idx[0]].p, c[idx[1]].p, c[idx[2]].p];
                StopConfig {
                    cog,
                    contacts: idx,
                    positions,
                    tri: Triangle::new(positions, idx),
                }
            });
            let kin = Kinematics::Rear { u, a3, end };
            let grad = kept(&kin);
            Some(Mechanism {
                kin,
                grad,
                stop,
                level: level_triangle(c, w),
            })
        }
        Body::Front => {
            // The front axle rolls about the pivot; the rear body pitches about
            // the rear contact line to keep the other front wheel down.
            let b_idx = (0..c.len()).find(|&i| i != w && c[i].body == Body::Front)?;
            let b3 = Vector3::new(c[b_idx].p.x, c[b_idx].p.y, 0.0);
            let sigma = if cw.y - q.y >= 0.0 { 1.0 } else { -1.0 };
            let at_stop = Kinematics::front_config(&q, &b3, rolls.get(sigma, limit)[2 * MECH_SAMPLES]);
            let gr = Kinematics::rear_point(&at_stop, &g.gr);
            let gf = Kinematics::front_point(&q, &at_stop, &g.gf);
            let bpos = Kinematics::front_point(&q, &at_stop, &b3);
            let [r0, r1] = first_two(c, Body::Rear)?;
            let idx = [r0, r1, b_idx];
            let kin = Kinematics::Front {
                q,
                sigma,
                b3,
                limit,
                rolls: rolls.clone(),
            };
            let grad = kept(&kin);
            Some(Mechanism {
                kin,
                grad,
                stop: Some({
                    let positions = [c[idx[0]].p, c[idx[1]].p, Vector2::new(bpos.x, bpos.y)];
                    StopConfig {
                        cog: (gr * g.wr + gf * g.wf) / g.w,
                        contacts: idx,
                        positions,
                        tri: Triangle::new(positions, idx),
                    }
                }),
                level: level_triangle(c, w),
            })
        }
    }
}

/// Smallest rotation φ in (0, 1.5] rad about the unit axis `u` whose roll
/// component (`atan2(R₂₁, R₁₁)`, the relative roll at the pivot) reaches
/// `limit` in magnitude; `None` if none does. With `R = c I + s [u]× + (1−c) u uᵀ`
/// the condition `R₂₁ = k R₁₁`, `k = ±tan(limit)`, is `A sin φ + B cos φ = C`
/// and is solved in closed form.
fn roll_stop_angle(u: &Vector3<f64>, limit: f64) -> Option<f64> {
    let roll = |phi: f64| {
        let (s, c) = phi.sin_cos();
        let r21 = s * u.x + (1.0 - c) * u.z * u.y;
        let r11 = c + (1.0 - c) * u.y * u.y;
        r21.atan2(r11).abs()
    };
    let mut best: Option<f64> = None;
    for k in [limit.tan(), -limit.tan()] {
        let a = u.x;
        let b = -(u.y * u.z + k * (1.0 - u.y * u.y));
        let c = k * u.y * u.y - u.y * u.z;
        let r = a.hypot(b);
        if r == 0.0 || (c / r).abs() > 1.0 {
            continue;
        }
        let psi0 = b.atan2(a);
        let asin = (c / r).asin();
        for phi in [asin - psi0, std::f64::consts::PI - asin - psi0] {
            let phi = phi.rem_euclid(2.0 * std::f64::consts::PI);
            if phi > 1e-12 && phi <= 1.5 && (roll(phi) - limit).abs() < 1e-9 && best.is_none_or(|b| phi < b) {
                best = Some(phi);
            }
        }
    }
    best
}

/// Vertical and lateral stiffness of a ground contact, N/m, from the tractor
/// file (a track's per-length stiffness shared by its four corners).
fn contact_stiffness(t: &Tractor, c: &GroundContact) -> (Option<f64>, Option<f64>) {
    match (t.wheels(), t.tracks()) {
        (Some(w), _) => {
            let tyre = if c.end == End::Rear {
                &w.rear_tyre
            } else {
                &w.front_tyre
            };
            (tyre.vertical_stiffness, tyre.lateral_stiffness)
        }
        (None, Some(tr)) => (tr.stiffness_per_length.map(|k| k * tr.contact_length / 4.0), None),
        _ => (None, None),
    }
}

impl GeneralModel {
    /// The geometry deflected by the contact loads of the state at `s` on
    /// `path`: each contact sinks by its normal load over its vertical
    /// stiffness and shifts with the body by its lateral load over its lateral
    /// stiffness; the least-squares rigid displacement of the whole tractor is
    /// applied to its CoGs and pivot. Contacts that lifted earlier are free.
    /// With `all_down`, the loads are those with every wheel down (phase 0 of
    /// a pivoting axle) whatever the path's events. Returns the displacement
    /// `[t, w]` (see [`displaced`]).
    fn deflection(
        &self,
        base: &Geometry,
        path: &TiltPath,
        ev: &PathEvents,
        s: f64,
        all_down: bool,
        scratch: &mut Scratch,
    ) -> Displacement {
        let n = base.contacts.len();
        let mut loads = std::mem::take(&mut scratch.loads);
        match (&self.pivot, all_down) {
            (Some(p), true) => loads.copy_from_slice(&p.reactions_at(self, &path.tau(s), false)),
            _ => self.contact_loads_in(path, ev, s, scratch, &mut loads),
        }
        let tau = path.tau(s);
        let norm = (1.0 + tau.norm_squared()).sqrt();
        let g0 = self.options.gravity;
        let touching = |i: usize| all_down || ev.contact_lift[i].is_none_or(|sl| sl >= s - 1e-12);
        // Vertical: dz_i = t_z + w_x y_i - w_y x_i.
        let mut m = [[0.0; 3]; 3];
        let mut b = [0.0; 3];
        // Lateral: dx_i = t_x - w_z y_i = 0 (longitudinally stiff), dy_i = t_y + w_z x_i.
        let mut ml = [[0.0; 3]; 3];
        let mut bl = [0.0; 3];
        for i in (0..n).filter(|&i| touching(i)) {
            let c = &base.contacts[i];
            let f = loads[i].max(0.0) * g0; // N along gravity
            let dz = -(f / norm) / c.kz.unwrap_or(f64::INFINITY);
            let phi = [1.0, c.p.y, -c.p.x];
            for r in 0..3 {
                for k in 0..3 {
                    m[r][k] += phi[r] * phi[k];
                }
                b[r] += phi[r] * dz;
            }
            let dy = match c.ky {
                Some(ky) => (f * tau.y / norm) / ky,
                None => 0.0,
            };
            // An unloaded tyre cannot hold a side force (it slides): the body's
            // lateral position is set by the loaded tyres, in proportion to their loads.
            let wgt = f + 1e-9 * g0 * self.geom.w;
            let rx = [1.0, 0.0, -c.p.y];
            let ry = [0.0, 1.0, c.p.x];
            for r in 0..3 {
                for k in 0..3 {
                    ml[r][k] += wgt * (rx[r] * rx[k] + ry[r] * ry[k]);
                }
                bl[r] += wgt * ry[r] * dy;
            }
        }
        scratch.loads = loads;
        let v = solve3(m, b).unwrap_or([0.0; 3]);
        let l = solve3(ml, bl).unwrap_or([0.0; 3]);
        [l[0], l[1], v[0], v[1], v[2], l[2]]
    }

    /// Fixed point of one event of a path under compliance: deflect the
    /// geometry by the loads just before the event, find the event again, until
    /// it moves less than 1e-10 (in the path parameter, relative). `pick`
    /// returns the event's path parameter from a model and its events.
    /// `extent`: how far the events must be followed for `pick`.
    fn compliant_event(
        &self,
        path: &TiltPath,
        all_down: bool,
        extent: Extent,
        pick: impl Fn(&GeneralModel, &PathEvents) -> Option<f64>,
    ) -> Option<f64> {
        let [s] = self.compliant_events(path, all_down, &[extent], |m, ev, out: &mut [Option<f64>; 1]| {
            out[0] = pick(m, ev)
        });
        s
    }

    /// The fixed points of several events of one path (see
    /// [`GeneralModel::compliant_event`]), `eval` giving every event's path
    /// parameter from a model and its events, `extents[j]` how far event `j`
    /// needs them. Each event's iterates are those of its own fixed point, bit
    /// for bit: events whose iterates coincide share the models and their
    /// events until they part (the first lift, the stop and the overturn of a
    /// tractor that overturns as its first wheel lifts: one sequence instead
    /// of several).
    fn compliant_events<const N: usize>(
        &self,
        path: &TiltPath,
        all_down: bool,
        extents: &[Extent; N],
        eval: impl Fn(&GeneralModel, &PathEvents, &mut [Option<f64>; N]),
    ) -> [Option<f64>; N] {
        /// Events sharing one sequence of iterates.
        struct Track<'m> {
            /// The first iterate is this model itself (its mechanisms, built
            /// once, serve every path), the next its deflected copies.
            model: Cow<'m, GeneralModel>,
            events: Scratch,
            loads: Scratch,
            /// The events' path parameter at the last iterates, the latest first.
            s: [f64; 4],
            /// The models' displacements at the last iterates, the latest first.
            d: [Displacement; 4],
            /// Bit `j`: event `j` follows this track.
            picks: u64,
            steps: usize,
        }
        // The events to follow are at most as far as the farthest any of them needs.
        let rank = |e: Extent| match e {
            Extent::FirstLiftOnly => 0,
            Extent::FirstLift | Extent::Sweep => 1,
            Extent::All => 2,
        };
        let extent_of = |picks: u64| {
            (0..N)
                .filter(|&j| picks & (1 << j) != 0)
                .map(|j| extents[j])
                .max_by_key(|e| rank(*e))
                .unwrap_or(Extent::All)
        };
        let mut out = [None; N];
        let mut vals = [None; N];
        let mut pending: Vec<Track> = Vec::new();
        // Events with the same next iterate go on together (the first group in
        // `t`), unless their sequence is known to its end (`finish`).
        fn split<'m, const N: usize>(
            t: &mut Track<'m>,
            vals: &[Option<f64>; N],
            out: &mut [Option<f64>; N],
            pending: &mut Vec<Track<'m>>,
            ends: bool,
        ) {
            let mut left = t.picks;
            let mut first = true;
            let s_last = t.s;
            while left != 0 {
                let j = left.trailing_zeros() as usize;
                let Some(next) = vals[j] else {
                    left &= !(1 << j);
                    continue;
                };
                let same: u64 = (0..N)
                    .filter(|&k| left & (1 << k) != 0 && vals[k].is_some_and(|v| v.to_bits() == next.to_bits()))
                    .fold(0, |m, k| m | (1 << k));
                left &= !same;
                let s = [next, s_last[0], s_last[1], s_last[2]];
                if let Some(end) = fixed_point_end(&s, &t.d, t.steps).filter(|_| ends) {
                    for (k, o) in out.iter_mut().enumerate() {
                        if same & (1 << k) != 0 {
                            *o = Some(end);
                        }
                    }
                } else if first {
                    t.s = s;
                    t.picks = same;
                    first = false;
                } else {
                    pending.push(Track {
                        model: t.model.clone(),
                        events: t.events.clone(),
                        loads: t.loads.clone(),
                        s,
                        d: t.d,
                        picks: same,
                        steps: t.steps,
                    });
                }
            }
            if first {
                t.picks = 0;
            }
        }
        let all: u64 = (0..N).fold(0, |m, j| m | (1 << j));
        let mut t = Track {
            model: Cow::Borrowed(self),
            events: self.iterate_scratch(),
            loads: self.iterate_scratch(),
            s: [f64::NAN; 4],
            d: [[f64::NAN; 6]; 4],
            picks: all,
            steps: 0,
        };
        t.d[0] = [0.0; 6];
        t.model.events_to(path, &mut t.events, extent_of(all));
        eval(&t.model, &t.events.ev, &mut vals);
        let stop = self.stopping;
        split(&mut t, &vals, &mut out, &mut pending, stop.ends);
        pending.push(t);
        while let Some(mut t) = pending.pop() {
            while t.picks != 0 {
                if t.steps == stop.steps {
                    for (j, o) in out.iter_mut().enumerate() {
                        if t.picks & (1 << j) != 0 {
                            *o = Some(t.s[0]);
                        }
                    }
                    break;
                }
                // The state just before the event: the loads are continuous up to it.
                let s = t.s[0];
                let at = s - 1e-9 * (1.0 + s);
                let d = t
                    .model
                    .deflection(&self.geom, path, &t.events.ev, at, all_down, &mut t.loads);
                let geom = displaced(&self.geom, &d);
                t.d = [d, t.d[0], t.d[1], t.d[2]];
                match &mut t.model {
                    Cow::Owned(m) => m.regeometry(geom),
                    Cow::Borrowed(_) => t.model = Cow::Owned(self.with_geometry(geom)),
                }
                t.events.moved_to(&t.model);
                t.loads.moved_to(&t.model);
                t.model.events_to(path, &mut t.events, extent_of(t.picks));
                eval(&t.model, &t.events.ev, &mut vals);
                t.steps += 1;
                for (j, o) in out.iter_mut().enumerate() {
                    if t.picks & (1 << j) != 0 {
                        match vals[j] {
                            None => t.picks &= !(1 << j),
                            // At the path's start: the deflected tractor is past the
                            // event on level ground (its own deflection tips it over),
                            // and so is every iterate nearer the fixed point. The next
                            // would deflect it by the loads of a state past its
                            // overturn, none, and cycle back to the undeflected
                            // tractor, ending on its rigid angle.
                            Some(next) if next <= 0.0 => {
                                *o = Some(0.0);
                                t.picks &= !(1 << j);
                            }
                            Some(next) if (next - s).abs() < stop.tol * (1.0 + s) => {
                                *o = Some(next);
                                t.picks &= !(1 << j);
                            }
                            Some(_) => {}
                        }
                    }
                }
                let mut live = vals;
                for (j, v) in live.iter_mut().enumerate() {
                    if t.picks & (1 << j) == 0 {
                        *v = None;
                    }
                }
                split(&mut t, &live, &mut out, &mut pending, stop.ends);
            }
            self.keep_scratch(t.events);
            self.keep_scratch(t.loads);
        }
        out
    }

    /// The fixed point of the compliant overturn for one side (the
    /// `overturn` of [`GeneralModel::compliant_lateral`] alone), rad.
    pub fn compliant_overturn(&self, side: Side) -> Option<f64> {
        self.compliant_event(&self.side_path(side), false, Extent::All, |_, ev| ev.overturn)
            .map(f64::atan)
    }

    /// The lateral analysis of one side with contact compliance: every angle
    /// is the fixed point of its own deflected state.
    pub fn compliant_lateral(&self, side: Side) -> LateralResult {
        let path = self.side_path(side);
        let mut r = self.lateral(side);
        let label = r.first_lift.as_ref().map(|e| e.contact.clone());
        let ng = r.group_lifts.len();
        let tan = |a: Option<f64>| a.map(f64::tan);
        let angle = |v: Option<f64>| v.map(f64::atan);
        // Every angle of the side from one lateral result of each iterate (the
        // first lift only where the rigid tractor has one), then the groups'.
        let own = |x: &LateralResult| {
            [
                label
                    .as_ref()
                    .and_then(|l| x.first_lift.as_ref().filter(|f| &f.contact == l).map(|f| f.angle.tan())),
                tan(x.rear_lift),
                tan(x.front_lift),
                tan(x.stop_contact),
                tan(x.overturn),
            ]
        };
        let extents = [Extent::FirstLift, Extent::All, Extent::All, Extent::All, Extent::All];
        let [first, rear, front, stop, over] = self.compliant_events(&path, false, &extents, |m, ev, out| {
            *out = own(&m.lateral_from(side, ev))
        });
        // A tractor that its own deflection tips over on level ground
        // overturns at 0, and what the rigid tractor lifts lifts there (the
        // lifts' own iterates end where the deflected tractor has no loads).
        let falls_at_level = over == Some(0.0);
        let lift = |own: Option<f64>, rigid: Option<f64>| {
            if falls_at_level {
                rigid.map(|_| 0.0)
            } else {
                angle(own)
            }
        };
        if let (Some(e), Some(a)) = (r.first_lift.as_mut(), angle(first)) {
            e.angle = a;
        }
        r.rear_lift = lift(rear, r.rear_lift);
        r.front_lift = lift(front, r.front_lift);
        r.stop_contact = angle(stop);
        r.overturn = angle(over);
        // The groups four at a time (a tractor has four wheels or two tracks).
        for k0 in (0..ng).step_by(4) {
            let lifts = self.compliant_events(&path, false, &[Extent::All; 4], |m, ev, out| {
                let x = m.lateral_from(side, ev);
                for (i, o) in out.iter_mut().enumerate() {
                    *o = x.group_lifts.get(k0 + i).and_then(|g| tan(g.1));
                }
            });
            for (i, a) in lifts.into_iter().enumerate() {
                if k0 + i < ng {
                    r.group_lifts[k0 + i].1 = lift(a, r.group_lifts[k0 + i].1);
                }
            }
        }
        // The phase-0 lifts are known before the mechanism moves.
        let [rear, front] = self.compliant_events(&path, true, &[Extent::FirstLift; 2], |m, ev, out| {
            let x = m.lateral_from(side, ev);
            *out = [tan(x.all_down_rear_lift), tan(x.all_down_front_lift)];
        });
        r.all_down_rear_lift = lift(rear, r.all_down_rear_lift);
        r.all_down_front_lift = lift(front, r.all_down_front_lift);
        // Each angle is its own fixed point, and a lift's may lie beyond the
        // overturn's (a soft support tips the tractor over before the upslope
        // contacts unload): that state is never reached. As in the rigid
        // analysis, everything still down off the tipping edge lifts at the
        // overturn, and a stop not reached before it is not reached at all.
        if let Some(o) = r.overturn {
            let at_most = |a: &mut Option<f64>| {
                if let Some(v) = a.as_mut() {
                    *v = v.min(o);
                }
            };
            if let Some(e) = r.first_lift.as_mut() {
                e.angle = e.angle.min(o);
            }
            at_most(&mut r.rear_lift);
            at_most(&mut r.front_lift);
            for g in &mut r.group_lifts {
                at_most(&mut g.1);
            }
            r.stop_contact = r.stop_contact.filter(|&a| a <= o);
        }
        r
    }

    /// Group loads (fractions of the weight along gravity) at `s` on `path`
    /// with contact compliance: the geometry deflected by its own loads,
    /// iterated to a fixed point (CoG moving less than 1e-12 m).
    pub fn compliant_group_loads(&self, path: &TiltPath, s: f64) -> Vec<f64> {
        let mut out = vec![0.0; self.labels.len()];
        self.compliant_group_loads_from(path, s, None, &mut out);
        out
    }

    /// [`GeneralModel::compliant_group_loads`] into `out`, its iterates
    /// from the bodies displaced by `start` (`None`: from this model
    /// itself). Returns the displacement at the fixed point, and whether
    /// the iterates contracted to it (each step at most half the one before,
    /// from the second, within [`FIXED_POINT_STEPS`]).
    pub(crate) fn compliant_group_loads_from(
        &self,
        path: &TiltPath,
        s: f64,
        start: Option<&Displacement>,
        out: &mut [f64],
    ) -> (Displacement, bool) {
        let (mut events, mut loads) = (self.iterate_scratch(), self.iterate_scratch());
        // Below the first lift the loads are those of phase 0 whatever
        // follows it: the mechanism after the lift is followed only beyond it.
        let events_at = |model: &GeneralModel, events: &mut Scratch| {
            let lifted_by = |ev: &PathEvents| matches!(ev.phase, PivotPhase::Lifted { s_lift, .. } if s >= s_lift);
            if lifted_by(model.events_to(path, events, Extent::FirstLift)) {
                model.events_to(path, events, Extent::All);
            }
        };
        // The first iterate is this model itself (its mechanisms serve every point).
        let (mut model, mut d) = match start {
            None => (Cow::Borrowed(self), [0.0; 6]),
            Some(d) => (Cow::Owned(self.with_geometry(displaced(&self.geom, d))), *d),
        };
        let mut contracted = true;
        let mut last = f64::INFINITY;
        for step in 0..FIXED_POINT_STEPS {
            events_at(&model, &mut events);
            d = model.deflection(&self.geom, path, &events.ev, s, false, &mut loads);
            let geom = displaced(&self.geom, &d);
            let moved = (geom.g - model.geom.g).norm();
            match &mut model {
                Cow::Owned(m) => m.regeometry(geom),
                Cow::Borrowed(_) => model = Cow::Owned(self.with_geometry(geom)),
            }
            events.moved_to(&model);
            loads.moved_to(&model);
            contracted &= step == 0 || moved <= 0.5 * last;
            last = moved;
            if moved < 1e-12 {
                break;
            }
        }
        contracted &= last < 1e-12;
        events_at(&model, &mut events);
        model.group_loads_in(path, &events.ev, s, &mut loads, out);
        self.keep_scratch(events);
        self.keep_scratch(loads);
        (d, contracted)
    }

    /// Critical slope and first lift at heading `beta` with contact compliance, rad.
    pub fn compliant_heading(&self, beta: f64) -> (Option<f64>, Option<f64>) {
        let path = TiltPath::slope(beta, self.options.max_slope);
        let [over, first] = self
            .compliant_events(&path, false, &[Extent::All, Extent::FirstLiftOnly], |_, ev, out| {
                *out = [ev.overturn, ev.first_lift.map(|(_, s)| s)];
            })
            .map(|s| s.map(f64::atan));
        // Nothing lifts later than the overturn, and what is still down off
        // the tipping edge lifts at it (see `compliant_lateral`): a lift whose
        // own fixed point lies beyond the overturn is the overturn.
        let first = match (first, over) {
            (Some(f), Some(o)) => Some(f.min(o)),
            (None, Some(o)) => Some(o),
            (f, None) => f,
        };
        (over, first)
    }
}

/// The general lateral analysis of a tractor for one side (slope falling to
/// `side`), rigid or with the contact compliance of the options.
pub fn lateral(t: &Tractor, side: Side, options: &GeneralOptions) -> Result<LateralResult, StabilityError> {
    let model = GeneralModel::new(t, *options)?;
    if !options.compliance {
        return Ok(model.lateral(side));
    }
    require_compliance_data(t)?;
    Ok(model.compliant_lateral(side))
}

/// Compliance needs the vertical stiffness of every contact.
pub fn require_compliance_data(t: &Tractor) -> Result<(), StabilityError> {
    if let Some(w) = t.wheels() {
        for (key, tyre) in [("wheels.front_tyre", &w.front_tyre), ("wheels.rear_tyre", &w.rear_tyre)] {
            if tyre.vertical_stiffness.is_none() {
                return Err(StabilityError::MissingData {
                    key: format!("{key}.vertical_stiffness_n_per_m"),
                    needed_for: "the tyre compliance of the static analysis".into(),
                });
            }
        }
    }
    if let Some(tr) = t.tracks() {
        if tr.stiffness_per_length.is_none() {
            return Err(StabilityError::MissingData {
                key: "tracks.stiffness_n_per_m2".into(),
                needed_for: "the track compliance of the static analysis".into(),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use overturn_testkit as tk;

    /// The fitted phase-0 reactions (`Phase0Poly`, five solves) against the
    /// 4×4 solve at each tilt, and the reactions along a path against both,
    /// at tilts up to the 89° slope in every direction, on the pivoting
    /// examples. Tolerance 1e-10 of the weight: the fit's round-off on
    /// samples at |τ| ≤ √2, grown by at most |τ|² ≈ 3 300 at 89°.
    #[test]
    fn the_phase0_fit_is_the_solve() {
        let (mut worst, mut models): (f64, usize) = (0.0, 0);
        for text in [tk::REFERENCE_4WD, tk::NARROW_TRACK_4WD, tk::FIAT_666DT] {
            let m = GeneralModel::new(&tk::tractor(text), GeneralOptions::default()).unwrap();
            let Some(p) = m.pivot.as_ref() else {
                continue;
            };
            models += 1;
            let w = m.geom.w;
            for k in 0..720 {
                let beta = f64::from(k) * 0.5f64.to_radians();
                let path = TiltPath::slope(beta, 89f64.to_radians());
                let along = p.poly(&m).along(&path);
                for j in 0..=40 {
                    let s = path.s_max * f64::from(j) / 40.0;
                    let tau = path.tau(s);
                    let solved = m.pivot_phase0(p, &tau).0;
                    let fitted = p.poly(&m).at(&tau);
                    for i in 0..4 {
                        worst = worst.max((fitted[i] - solved[i]).abs() / w);
                        worst = worst.max((along.at(i, s) - solved[i]).abs() / w);
                    }
                }
            }
        }
        assert!(models >= 2, "pivoting examples: {models}");
        assert!(worst < 1e-10, "largest difference {worst:e} of the weight");
    }

    /// The steps through the load rates kept per active set (`SetRates`)
    /// against the steps by a solve each: a sweep heading's first lift and
    /// overturn against the path followed with nothing kept, at 360
    /// headings, and the contact-force curves' loads against the settle by
    /// solves at 0.25° steps to 89° on both sides and four oblique headings,
    /// on the rigid examples of up to eight contacts. The lifting group and
    /// the overturn (the same hull exit) must be the same; tolerance 1e-12
    /// relative on a lift's `tan θ` and 1e-12 of the weight on a group's
    /// load: the same linear functions of the tilt in another order, a few
    /// units in the last place.
    #[test]
    fn the_kept_rates_are_the_solve() {
        let tractors = [tk::RIGID_BOX, tk::TRACKED_MINIATURE, tk::FIAT_666DT];
        let (mut lifts, mut worst_lift, mut worst_load) = (0, 0.0f64, 0.0f64);
        for src in tractors {
            let t = tk::tractor(src);
            let m = GeneralModel::new(&t, GeneralOptions::default()).unwrap();
            assert!(m.pivot.is_none() && m.geom.contacts.len() <= DIRECT_INVERSES);
            let max_slope = 89f64.to_radians();
            let mut kept = m.scratch();
            for k in 0..360 {
                let path = TiltPath::slope((k as f64).to_radians(), max_slope);
                let fast = m.events_to(&path, &mut kept, Extent::Sweep).clone();
                let solved = m.events(&path);
                assert_eq!(fast.overturn, solved.overturn, "{} at {k}°", t.name);
                match (fast.first_lift, solved.first_lift) {
                    (Some((g, s)), Some((gs, ss))) => {
                        assert_eq!(g, gs, "{} at {k}°", t.name);
                        worst_lift = worst_lift.max((s - ss).abs() / ss.abs().max(1e-300));
                        lifts += 1;
                    }
                    (a, b) => assert_eq!(a, b, "{} at {k}°", t.name),
                }
            }
            let ng = m.labels.len();
            for beta in [0.0f64, 180.0, 30.0, 120.0, 210.0, 300.0] {
                let path = TiltPath::slope(beta.to_radians(), max_slope);
                let ev = m.events(&path);
                let mut by_rates = m.scratch();
                by_rates.follow_path();
                let mut by_solves = m.scratch().for_one_path();
                by_solves.follow_path();
                let (mut a, mut b) = (vec![0.0; ng], vec![0.0; ng]);
                for j in 0..356 {
                    let s = (j as f64 * 0.25f64.to_radians()).tan();
                    m.group_loads_in(&path, &ev, s, &mut by_rates, &mut a);
                    m.group_loads_in(&path, &ev, s, &mut by_solves, &mut b);
                    for (x, y) in a.iter().zip(&b) {
                        worst_load = worst_load.max((x - y).abs());
                    }
                }
            }
        }
        assert!(lifts > 500, "headings with a lift: {lifts}");
        assert!(worst_lift < 1e-12, "largest lift difference {worst_lift:e}");
        assert!(
            worst_load < 1e-12,
            "largest load difference {worst_load:e} of the weight"
        );
    }

    /// Every compliant angle of the static analysis (both sides' lateral
    /// results and falling angle, 360 headings and the two longitudinal
    /// ones), in degrees.
    fn compliant_angles(m: &GeneralModel) -> Vec<Option<f64>> {
        let mut out = Vec::new();
        for side in Side::BOTH {
            let r = m.compliant_lateral(side);
            out.extend([
                r.first_lift.map(|e| e.angle),
                r.rear_lift,
                r.front_lift,
                r.stop_contact,
                r.overturn,
                r.all_down_rear_lift,
                r.all_down_front_lift,
                m.compliant_overturn(side),
            ]);
            out.extend(r.group_lifts.iter().map(|g| g.1));
        }
        let step = 1f64.to_radians();
        let headings = (0..360).map(|k| k as f64 * step);
        for beta in headings.chain([std::f64::consts::FRAC_PI_2, 1.5 * std::f64::consts::PI]) {
            let (over, first) = m.compliant_heading(beta);
            out.extend([over, first]);
        }
        out.into_iter().map(|a| a.map(f64::to_degrees)).collect()
    }

    /// The largest difference between two lists of angles (the same
    /// events: `None` in both or in neither).
    fn largest_difference(a: &[Option<f64>], b: &[Option<f64>]) -> f64 {
        assert_eq!(a.len(), b.len());
        a.iter().zip(b).fold(0.0, |worst, (x, y)| match (x, y) {
            (Some(x), Some(y)) => worst.max((x - y).abs()),
            (None, None) => worst,
            _ => panic!("an event in one list and not in the other: {x:?} {y:?}"),
        })
    }

    /// The compliant examples, configurations on the reference 4WD included.
    fn compliant_examples() -> Vec<(&'static str, Tractor)> {
        use overturn_model::{Configuration, TractorFile};
        let configured = |name: &str| {
            let base = "reference_4wd.toml";
            let file: TractorFile = overturn_model::error::parse_toml(&tk::example_text(base), base).unwrap();
            let conf = Configuration::from_tractor_file(&file)
                .unwrap()
                .with_file(&Configuration::parse(&tk::example_text(name), name).unwrap())
                .unwrap();
            conf.tractor(&conf.choose(&[]).unwrap()).unwrap()
        };
        let mut v: Vec<(&str, Tractor)> = [
            "reference_4wd.toml",
            "reference_4wd_rops.toml",
            "narrow_track_4wd.toml",
            "rigid_box.toml",
        ]
        .into_iter()
        .map(|n| (n, tk::example_tractor(n)))
        .collect();
        for n in [
            "reference_4wd_front_loader.toml",
            "reference_4wd_mower.toml",
            "reference_4wd_sprayer.toml",
        ] {
            v.push((n, configured(n)));
        }
        v
    }

    /// The compliant fixed points (the cycles' ends and the extrapolated
    /// tails of `fixed_point_end`) against the plain iteration stopped at a
    /// step below 1e-14 (200 steps at most: a cycle of two or three ends at
    /// the same iterate as after 50), at every compliant angle of the static
    /// analysis of every compliant example. Tolerance 1e-7°: the accuracy
    /// asked of the compliant angles (docs/validation.md §7; largest 6.5e-8°,
    /// the front loader at heading 351°, a plain sequence stopped at a step
    /// below 1e-10). The plain iteration capped at 50 steps left 2.1e-7° (the
    /// front loader at heading 56°, contracting by 0.75 a step), the capped
    /// sequence's geometric tail takes it to within 1e-13°.
    #[test]
    fn the_compliant_fixed_points_are_converged() {
        for (name, t) in compliant_examples() {
            let options = GeneralOptions {
                compliance: true,
                ..Default::default()
            };
            let m = GeneralModel::new(&t, options).unwrap();
            let mut reference = m.clone();
            reference.stopping = Stopping::plain(1e-14, 200);
            let (now, converged) = (compliant_angles(&m), compliant_angles(&reference));
            let worst = largest_difference(&now, &converged);
            assert!(worst <= 1e-7, "{name}: {worst:e} deg from the converged fixed points");
        }
    }
}
