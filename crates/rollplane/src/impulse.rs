//! The classical plastic-impulse model of overturning (Watson 1967,
//! Schwanghart 1973; docs/methods.md §11), on the same tractor section and terrain as
//! the force–deflection model, so that the two can be compared.
//!
//! The tractor is rigid; its outline is the contact points' undeformed
//! positions (both tread edges of a tyre). Between impacts it either flies
//! freely or moves on one ground point — rotating about it while friction
//! holds (`|R_t| ≤ μ R_n`), sliding along the surface otherwise. When another
//! point strikes the ground the impact is an instantaneous impulse through
//! that point: with restitution 0 and enough friction the point stops, so the
//! body then rotates about it with its angular momentum about the point
//! conserved, `I_P ω⁺ = I_G ω⁻ + m (r × v_G⁻)`. The kinetic energy lost is
//! what the classical analysis charges to the struck part (the ROPS, when the
//! ROPS strikes).
//!
//! Between events the motion is integrated with the classical fourth-order
//! Runge–Kutta method (it is smooth there), at a fixed step near the ground
//! and at longer steps where no vertex can reach it within the step
//! (`Run::next_step`); impacts are located by bisection of the step.

use nalgebra::{Matrix2, Vector2};
use overturn_model::rollplane::PointKind;
use overturn_model::STANDARD_GRAVITY;

use super::simulate::{EnergySummary, ImpactEndReason, ImpactEvent, ImpactEventKind, InitialState, RollOutcome};
use super::terrain::{Location, TerrainProfile};
use super::{body_axes, point_velocity, roll_moment, RollPlaneError, RollPlaneModel};

/// Settings of the impulse model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImpulseSettings {
    /// `impact.restitution`: coefficient of restitution of the normal velocity
    /// at an impact, in [0, 1]. Default 0 (plastic).
    pub restitution: f64,
    /// `impact.impulse_step`: Runge–Kutta step between impacts, s, in (0, 0.01].
    /// Default 0.5 ms. The shortest step when `largest_step` is longer.
    pub step: f64,
    /// Longest step, s: in flight and while the body rotates about a
    /// sticking contact the step grows up to this where no other vertex
    /// can reach the ground within it (docs/methods.md §11); `step` or less
    /// keeps every step at `step` (the model before 2026-12). Default 10 ms.
    pub largest_step: f64,
    /// Longest simulated time, s. Default 8.
    pub duration: f64,
    /// Gravity, m/s². Default 9.80665.
    pub gravity: f64,
    /// Interval of the recorded time series, s (`None`: none). Default 0.01.
    pub output_interval: Option<f64>,
}

impl Default for ImpulseSettings {
    fn default() -> Self {
        ImpulseSettings {
            restitution: 0.0,
            step: 5e-4,
            largest_step: 0.01,
            duration: 8.0,
            gravity: STANDARD_GRAVITY,
            output_interval: Some(0.01),
        }
    }
}

/// One impact of the impulse model.
#[derive(Debug, Clone, PartialEq)]
pub struct Impact {
    /// Time, s.
    pub time: f64,
    /// Index of the contact point (in [`RollPlaneModel::points`]).
    pub point: usize,
    /// Kinetic energy lost, J.
    pub energy: f64,
    /// Normal impulse, N·s.
    pub normal_impulse: f64,
    /// Tangential (friction) impulse, N·s.
    pub tangential_impulse: f64,
    /// `true` when friction stopped the point's sliding (rotation about it follows).
    pub sticking: bool,
    /// Offset of the struck point from the CoG at the impact, ground axes, m.
    pub offset: [f64; 2],
    /// Outward surface normal at the struck point.
    pub normal: [f64; 2],
    /// CoG velocity and roll rate before.
    pub before: ([f64; 2], f64),
    /// … and after.
    pub after: ([f64; 2], f64),
}

/// A sample of the impulse model's time series.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpulseSample {
    /// Time, s.
    pub time: f64,
    /// CoG `(X, Z)`, m.
    pub position: [f64; 2],
    /// Roll, rad.
    pub roll: f64,
    /// Kinetic energy, J.
    pub kinetic: f64,
    /// Potential energy, J.
    pub potential: f64,
    /// Energy lost in impacts and friction so far, J.
    pub absorbed: f64,
}

/// Result of the impulse model.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpulseRun {
    /// How it ended, the rolls and the energy balance (integration error
    /// only: the impacts are exact).
    pub outcome: RollOutcome,
    /// Every impact.
    pub impacts: Vec<Impact>,
    /// Energy lost at each contact point (impacts and sliding friction), J.
    pub point_energy: Vec<f64>,
    /// Kinetic energy lost in the impacts of the ROPS points, J.
    pub rops_energy: f64,
    /// Energy the projection of the contact vertex back onto the ground
    /// took out of the body over the run (part of `energy.absorbed`), J: the
    /// drift of the rotation about a ground point, which grows with the
    /// number of impacts when a rocking body settles by many small ones.
    pub projection_work: f64,
    /// Time series.
    pub samples: Vec<ImpulseSample>,
}

/// The velocity change of a rigid body of mass `m` and roll inertia `inertia`
/// struck at offset `r` (ground axes, from the CoG) on a surface with outward
/// normal `n` and tangent `t`: the normal velocity of the point becomes
/// `−e v_n`; its tangential velocity becomes zero if that needs no more
/// friction than `mu`, else friction `μ` opposes it. Returns the new CoG
/// velocity, roll rate and the impulse on the body.
#[allow(clippy::too_many_arguments)]
pub fn impulse_at(
    m: f64,
    inertia: f64,
    v: &Vector2<f64>,
    omega: f64,
    r: &Vector2<f64>,
    n: &Vector2<f64>,
    t: &Vector2<f64>,
    restitution: f64,
    mu: f64,
) -> (Vector2<f64>, f64, Vector2<f64>) {
    let vp = point_velocity(v, omega, r);
    let vn = vp.dot(n);
    let k = compliance(m, inertia, r);
    let target = n * (-restitution * vn);
    let j = k
        .try_inverse()
        .map(|ki| ki * (target - vp))
        .unwrap_or_else(Vector2::zeros);
    let (jn, jt) = (j.dot(n), j.dot(t));
    let j = if jt.abs() <= mu * jn {
        j
    } else {
        let vt = vp.dot(t);
        let dir = if vt != 0.0 { -vt.signum() } else { jt.signum() };
        let c = n + t * (mu * dir);
        let jn = -(1.0 + restitution) * vn / n.dot(&(k * c));
        c * jn
    };
    (v + j / m, omega + roll_moment(r, &j) / inertia, j)
}

/// `K` with `Δv_P = K J` for an impulse `J` at offset `r`.
fn compliance(m: f64, inertia: f64, r: &Vector2<f64>) -> Matrix2<f64> {
    let q = Vector2::new(r.y, -r.x);
    Matrix2::identity() / m + q * q.transpose() / inertia
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Mode {
    Flight,
    /// On vertex `v`; `slide` = signed μ along the surface tangent, 0 when sticking.
    Contact {
        v: usize,
        slide: f64,
    },
}

#[derive(Debug, Clone, Copy)]
struct Body {
    g: Vector2<f64>,
    theta: f64,
    v: Vector2<f64>,
    omega: f64,
}

/// Distance from the ground beyond which a vertex need not be located, m:
/// far above the impact loop's 1 µm and the bisection's 1 nm, and above the
/// round-off of the distances (about 1e-14 m).
const CLEAR: f64 = 1e-3;

/// The vertices at one pose of the body: their ground positions (one sin/cos
/// for all) and the locations of those that may be near the ground.
///
/// A vertex is located unless it is certainly more than [`CLEAR`] from the
/// ground: its distance there, less how far it has moved since (exactly,
/// from the two positions), exceeds `CLEAR`. That bound is the one the
/// force–deflection model's idle points use (the located distance of a
/// point in the air is its distance to the surface, which changes no faster
/// than the point moves). Every decision of the model reads only distances
/// below 1 µm, so it is the same as with every vertex located. Kept by the
/// run and reused while the pose is unchanged (an impact changes only the
/// velocities).
struct Survey {
    /// The pose surveyed (`None`: none yet).
    pose: Option<(Vector2<f64>, f64)>,
    /// Ground positions of the vertices at it.
    pos: Vec<Vector2<f64>>,
    /// Their locations; `None` for a vertex farther than [`CLEAR`] from the ground.
    loc: Vec<Option<Location>>,
    /// Per vertex: where it was last located and its distance there.
    reference: Vec<(Vector2<f64>, f64)>,
    /// The last roll whose body axes were computed, and those axes (the
    /// projection and the survey after it share one sin/cos).
    axes: (f64, (Vector2<f64>, Vector2<f64>)),
}

impl Survey {
    fn new(n: usize) -> Survey {
        Survey {
            pose: None,
            pos: vec![Vector2::zeros(); n],
            loc: vec![None; n],
            reference: vec![(Vector2::zeros(), f64::NEG_INFINITY); n],
            axes: (f64::NAN, body_axes(0.0)),
        }
    }

    /// The body axes at roll `theta` (those of the last call if it was the same roll).
    fn axes(&mut self, theta: f64) -> (Vector2<f64>, Vector2<f64>) {
        if self.axes.0 != theta {
            self.axes = (theta, body_axes(theta));
        }
        self.axes.1
    }

    /// Survey the vertices at `b`'s pose (nothing to do if it is the last one).
    fn at(&mut self, sim: &Sim, b: &Body) {
        if self.pose == Some((b.g, b.theta)) {
            return;
        }
        self.pose = Some((b.g, b.theta));
        let axes = self.axes(b.theta);
        for k in 0..self.pos.len() {
            let p = sim.world_in(&b.g, &axes, k);
            self.pos[k] = p;
            let (q, d) = self.reference[k];
            self.loc[k] = if d - (p - q).norm() > CLEAR {
                None
            } else {
                let l = sim.terrain.locate(&p);
                self.reference[k] = (p, l.distance);
                Some(l)
            };
        }
    }

    /// The location of vertex `k` at the surveyed pose, located now if the
    /// survey passed over it.
    fn location(&mut self, sim: &Sim, k: usize) -> Location {
        match self.loc[k] {
            Some(l) => l,
            None => {
                let l = sim.terrain.locate(&self.pos[k]);
                self.loc[k] = Some(l);
                l
            }
        }
    }
}

struct Sim<'a> {
    model: &'a RollPlaneModel,
    terrain: &'a TerrainProfile,
    vertices: Vec<(usize, Vector2<f64>)>,
    g: f64,
    /// Height of the potential energy's zero: the terrain's lowest point, m.
    datum: f64,
}

impl Sim<'_> {
    fn world(&self, b: &Body, k: usize) -> Vector2<f64> {
        self.world_in(&b.g, &body_axes(b.theta), k)
    }

    /// [`Sim::world`] with the body axes already computed (the same operations).
    fn world_in(&self, g: &Vector2<f64>, axes: &(Vector2<f64>, Vector2<f64>), k: usize) -> Vector2<f64> {
        let p = self.vertices[k].1;
        g + axes.0 * p.x + axes.1 * p.y
    }

    fn mu(&self, k: usize, soil: usize) -> f64 {
        let s = &self.terrain.soils[soil];
        match self.model.points[self.vertices[k].0].kind {
            PointKind::Tyre | PointKind::TyreSide => s.tyre_friction,
            _ => s.friction,
        }
    }

    /// Accelerations `(a_G, α)` and the reaction `(R_n, R_t)` in a mode.
    fn accel(&self, b: &Body, mode: Mode) -> (Vector2<f64>, f64, f64, f64) {
        match mode {
            Mode::Flight => (Vector2::new(0.0, -self.g), 0.0, 0.0, 0.0),
            Mode::Contact { v, .. } => {
                let p = self.world(b, v);
                self.accel_on(b, mode, &p, &self.terrain.locate(&p))
            }
        }
    }

    /// The reaction of a sticking contact at offset `r` from the CoG: the
    /// point does not accelerate, `K R = −(g − ω² r)`.
    fn sticking_reaction(&self, b: &Body, r: &Vector2<f64>) -> Vector2<f64> {
        let (m, i) = (self.model.mass, self.model.roll_inertia);
        let grav = Vector2::new(0.0, -self.g);
        let free = grav - r * (b.omega * b.omega);
        compliance(m, i, r)
            .try_inverse()
            .map(|ki| -(ki * free))
            .unwrap_or_else(Vector2::zeros)
    }

    /// The accelerations alone, for the Runge–Kutta stages: a sticking
    /// contact's reaction does not depend on the surface's direction, so
    /// the contact vertex is not located (the same values as [`Sim::accel`]).
    fn rates(&self, b: &Body, mode: Mode) -> (Vector2<f64>, f64) {
        match mode {
            Mode::Contact { v, slide: 0.0 } => {
                let (m, i) = (self.model.mass, self.model.roll_inertia);
                let r = self.world(b, v) - b.g;
                let react = self.sticking_reaction(b, &r);
                (react / m + Vector2::new(0.0, -self.g), roll_moment(&r, &react) / i)
            }
            _ => {
                let (a, al, _, _) = self.accel(b, mode);
                (a, al)
            }
        }
    }

    /// [`Sim::accel`] in a contact mode with the contact vertex's ground
    /// position `p` and its location `s` known.
    fn accel_on(&self, b: &Body, mode: Mode, p: &Vector2<f64>, s: &Location) -> (Vector2<f64>, f64, f64, f64) {
        let (m, i) = (self.model.mass, self.model.roll_inertia);
        let grav = Vector2::new(0.0, -self.g);
        match mode {
            Mode::Flight => (grav, 0.0, 0.0, 0.0),
            Mode::Contact { slide, .. } => {
                let r = p - b.g;
                let (n, t) = (s.n, s.t);
                let react = if slide == 0.0 {
                    self.sticking_reaction(b, &r)
                } else {
                    let c = n + t * slide;
                    let tc = roll_moment(&r, &c);
                    let tn = roll_moment(&r, &n);
                    let rn = (self.g * n.y + b.omega * b.omega * n.dot(&r)) / (1.0 / m + tc * tn / i);
                    c * rn
                };
                (
                    react / m + grav,
                    roll_moment(&r, &react) / i,
                    react.dot(&n),
                    react.dot(&t),
                )
            }
        }
    }

    fn rk4(&self, b: &Body, mode: Mode, h: f64) -> Body {
        let d = |x: &Body| {
            let (a, al) = self.rates(x, mode);
            (x.v, x.omega, a, al)
        };
        let add = |x: &Body, k: &(Vector2<f64>, f64, Vector2<f64>, f64), s: f64| Body {
            g: x.g + k.0 * s,
            theta: x.theta + k.1 * s,
            v: x.v + k.2 * s,
            omega: x.omega + k.3 * s,
        };
        let k1 = d(b);
        let k2 = d(&add(b, &k1, 0.5 * h));
        let k3 = d(&add(b, &k2, 0.5 * h));
        let k4 = d(&add(b, &k3, h));
        Body {
            g: b.g + (k1.0 + (k2.0 + k3.0) * 2.0 + k4.0) * (h / 6.0),
            theta: b.theta + (k1.1 + 2.0 * (k2.1 + k3.1) + k4.1) * (h / 6.0),
            v: b.v + (k1.2 + (k2.2 + k3.2) * 2.0 + k4.2) * (h / 6.0),
            omega: b.omega + (k1.3 + 2.0 * (k2.3 + k3.3) + k4.3) * (h / 6.0),
        }
    }

    /// Deepest penetration among the vertices other than the contact vertex
    /// (which is held on the surface): `(vertex, distance)`. A vertex the
    /// survey finds clear of the ground is not in it.
    fn deepest(&self, survey: &mut Survey, b: &Body, mode: Mode, ignore: &[bool]) -> Option<(usize, f64)> {
        survey.at(self, b);
        let mut best: Option<(usize, f64)> = None;
        for (k, &skip) in ignore.iter().enumerate() {
            if skip || matches!(mode, Mode::Contact { v, .. } if v == k) {
                continue;
            }
            let Some(l) = &survey.loc[k] else { continue };
            let d = l.distance;
            if d < 0.0 && best.is_none_or(|b| d < b.1) {
                best = Some((k, d));
            }
        }
        best
    }

    /// Keep the contact vertex on its segment (and in place when sticking).
    fn project(&self, survey: &mut Survey, b: &mut Body, mode: Mode, anchor: &Vector2<f64>) {
        if let Mode::Contact { v, slide } = mode {
            // The roll is not changed here: one set of body axes serves both positions.
            let axes = survey.axes(b.theta);
            let p = self.world_in(&b.g, &axes, v);
            let s = self.terrain.locate(&p);
            b.g -= s.n * s.distance;
            if slide == 0.0 {
                b.g -= s.t * (p - anchor).dot(&s.t);
            }
            // Remove the point's normal (and, sticking, tangential) velocity by
            // an impulse through it: the correction of least kinetic energy, so
            // that the drift correction does not feed the energy balance.
            let r = self.world_in(&b.g, &axes, v) - b.g;
            let vp = point_velocity(&b.v, b.omega, &r);
            let k = compliance(self.model.mass, self.model.roll_inertia, &r);
            let j = if slide == 0.0 {
                k.try_inverse().map(|ki| -(ki * vp)).unwrap_or_else(Vector2::zeros)
            } else {
                s.n * (-vp.dot(&s.n) / s.n.dot(&(k * s.n)))
            };
            b.v += j / self.model.mass;
            b.omega += roll_moment(&r, &j) / self.model.roll_inertia;
        }
    }

    fn kinetic(&self, b: &Body) -> f64 {
        0.5 * self.model.mass * b.v.norm_squared() + 0.5 * self.model.roll_inertia * b.omega * b.omega
    }

    fn potential(&self, b: &Body) -> f64 {
        self.model.mass * self.g * (b.g.y - self.datum)
    }

    /// The vertices on the ground (within 1 µm), with where they touch, into
    /// `out` (a vertex the survey finds clear of the ground is not).
    fn touching(&self, survey: &mut Survey, b: &Body, out: &mut Vec<(usize, Location)>) {
        survey.at(self, b);
        out.clear();
        out.extend(
            survey
                .loc
                .iter()
                .enumerate()
                .filter_map(|(k, l)| l.filter(|l| l.distance <= 1e-6).map(|l| (k, l))),
        );
    }

    /// Power of the friction force of a sliding contact (positive when it
    /// takes energy out) and the vertex it acts at.
    fn friction_power(&self, survey: &mut Survey, b: &Body, mode: Mode) -> (f64, usize) {
        if let Mode::Contact { v, slide } = mode {
            if slide != 0.0 {
                survey.at(self, b);
                let (p, s) = (survey.pos[v], survey.location(self, v));
                let (_, _, rn, rt) = self.accel_on(b, mode, &p, &s);
                let r = p - b.g;
                let vt = point_velocity(&b.v, b.omega, &r).dot(&s.t);
                return (-rt * vt * f64::from(rn > 0.0), v);
            }
        }
        (0.0, 0)
    }

    fn sample(&self, t: f64, b: &Body, absorbed: f64) -> ImpulseSample {
        ImpulseSample {
            time: t,
            position: [b.g.x, b.g.y],
            roll: b.theta,
            kinetic: self.kinetic(b),
            potential: self.potential(b),
            absorbed,
        }
    }

    /// The motion that follows from rest or an impact with `touching` vertices on the ground:
    /// flight, one vertex (sticking or sliding), or `None` for rest on two or more.
    /// `still` is a buffer (the vertices among them that do not separate).
    fn choose_mode(
        &self,
        survey: &Survey,
        b: &Body,
        touching: &[(usize, Location)],
        still: &mut Vec<(usize, Location)>,
    ) -> Option<Mode> {
        // The vertices' positions are the survey's (taken at `b`'s pose), their
        // locations the touching list's: what `world` and `locate` give there.
        let pos = &survey.pos;
        let sep = |k: usize, l: &Location| {
            let r = pos[k] - b.g;
            point_velocity(&b.v, b.omega, &r).dot(&l.n)
        };
        still.clear();
        still.extend(touching.iter().copied().filter(|(k, l)| sep(*k, l) <= 1e-6));
        let still = &*still;
        if still.is_empty() {
            return Some(Mode::Flight);
        }
        let ok_others = |mode: Mode, a: Vector2<f64>, al: f64| {
            still.iter().all(|(j, l)| {
                let j = *j;
                if let Mode::Contact { v, .. } = mode {
                    if v == j {
                        return true;
                    }
                }
                let r = pos[j] - b.g;
                let ap = a + Vector2::new(al * r.y, -al * r.x) - r * (b.omega * b.omega);
                ap.dot(&l.n) >= -1e-9
            })
        };
        // Free flight if no touching point would be driven into the ground.
        let (a, al, _, _) = self.accel(b, Mode::Flight);
        if ok_others(Mode::Flight, a, al) {
            return Some(Mode::Flight);
        }
        for (k, l) in still {
            let k = *k;
            let stick = Mode::Contact { v: k, slide: 0.0 };
            let (a, al, rn, rt) = self.accel_on(b, stick, &pos[k], l);
            if rn < 0.0 {
                continue;
            }
            let mu = self.mu(k, l.soil);
            let mode = if rt.abs() <= mu * rn {
                stick
            } else {
                let m = Mode::Contact {
                    v: k,
                    slide: mu * rt.signum(),
                };
                let (_, _, rn2, _) = self.accel_on(b, m, &pos[k], l);
                if rn2 < 0.0 {
                    continue;
                }
                m
            };
            let (a2, al2, _, _) = self.accel_on(b, mode, &pos[k], l);
            let _ = (a, al);
            if ok_others(mode, a2, al2) {
                return Some(mode);
            }
        }
        None
    }
}

/// The state a step starts from, bit for bit: the body, the motion, the
/// anchor and the step size.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct StepKey([u64; 11]);

impl StepKey {
    fn of(run: &Run, h: f64) -> StepKey {
        let b = &run.b;
        let (kind, v, slide) = match run.mode {
            Mode::Flight => (0, 0, 0.0),
            Mode::Contact { v, slide } => (1, v as u64, slide),
        };
        StepKey([
            b.g.x.to_bits(),
            b.g.y.to_bits(),
            b.theta.to_bits(),
            b.v.x.to_bits(),
            b.v.y.to_bits(),
            b.omega.to_bits(),
            kind | (v << 1),
            slide.to_bits(),
            run.anchor.x.to_bits(),
            run.anchor.y.to_bits(),
            h.to_bits(),
        ])
    }

    fn slot(&self) -> usize {
        let mut x = 0u64;
        for w in self.0 {
            x = (x ^ w).wrapping_mul(0x9E37_79B9_7F4A_7C15);
        }
        (x >> 57) as usize
    }
}

/// What a step did, as a function of the state it started from.
#[derive(Debug, Clone)]
struct StepRecord {
    key: Option<StepKey>,
    /// The body at the step's end (before its impacts), the step taken and
    /// the projection's work.
    end: Body,
    step: f64,
    projection_work: f64,
    /// The friction power at the step's end and its vertex.
    friction: (f64, usize),
    /// The impacts (their times are the step's).
    impacts: Vec<Impact>,
    /// The body after the impacts and the motion chosen: mode, anchor and
    /// friction power.
    after: Body,
    motion: (Mode, Vector2<f64>, f64),
}

/// The outcomes of recent steps cut short by an impact, by their starting
/// state (128 slots, the last step in a slot kept).
///
/// A step is a function of the state it starts from (the body, the motion,
/// the anchor, the step size): everything else the run keeps is booked from
/// its outcome. A rigid body settling by many small impacts falls into a
/// cycle of states that repeat bit for bit (in the reference tractor's 8-s
/// bank fall, 5098 of 5167 impacts are at a state of the previous 50 steps);
/// from a state seen before, the step's outcome is taken from here and booked
/// by the same operations in the same order, instead of computed again.
struct StepMemo {
    records: Vec<StepRecord>,
}

impl StepMemo {
    const SLOTS: usize = 128;

    fn new() -> StepMemo {
        let empty = || StepRecord {
            key: None,
            end: Body {
                g: Vector2::zeros(),
                theta: 0.0,
                v: Vector2::zeros(),
                omega: 0.0,
            },
            step: 0.0,
            projection_work: 0.0,
            friction: (0.0, 0),
            // Room for the usual one or two impacts of a step; a record of
            // more grows once (a step strikes at most 32, `Run::strike_impacts`).
            impacts: Vec::with_capacity(4),
            after: Body {
                g: Vector2::zeros(),
                theta: 0.0,
                v: Vector2::zeros(),
                omega: 0.0,
            },
            motion: (Mode::Flight, Vector2::zeros(), 0.0),
        };
        StepMemo {
            records: (0..Self::SLOTS).map(|_| empty()).collect(),
        }
    }

    fn get(&self, key: &StepKey) -> Option<&StepRecord> {
        let r = &self.records[key.slot()];
        (r.key.as_ref() == Some(key)).then_some(r)
    }

    #[allow(clippy::too_many_arguments)]
    fn put(
        &mut self,
        key: StepKey,
        end: Body,
        step: f64,
        projection_work: f64,
        friction: (f64, usize),
        run: &Run,
        impacts: &[Impact],
    ) {
        let r = &mut self.records[key.slot()];
        r.key = Some(key);
        r.end = end;
        r.step = step;
        r.projection_work = projection_work;
        r.friction = friction;
        r.impacts.clear();
        r.impacts.extend_from_slice(impacts);
        r.after = run.b;
        r.motion = (run.mode, run.anchor, run.friction_power_prev);
    }
}

/// Run the plastic-impulse model from `initial` (undeflected) on `terrain`.
pub fn simulate(
    model: &RollPlaneModel,
    terrain: &TerrainProfile,
    initial: &InitialState,
    settings: &ImpulseSettings,
) -> Result<ImpulseRun, RollPlaneError> {
    check_settings(settings)?;
    let sim = Sim {
        model,
        terrain,
        vertices: model.outline_points(),
        g: settings.gravity,
        datum: terrain.lowest(),
    };
    let mut run = Run::start(&sim, initial, settings);
    let mut memo = StepMemo::new();
    while run.t < settings.duration - 1e-12 {
        let mut h = run.next_step(&sim, settings);
        let mut key = StepKey::of(&run, h);
        if let Some(rec) = memo.get(&key) {
            // The step from this state was taken before: its outcome again.
            run.book_step_work_with(&sim, rec.step, rec.projection_work, rec.friction.0, rec.friction.1);
            let theta_old = run.b.theta;
            run.b = rec.end;
            run.t += rec.step;
            run.count_half_rolls(theta_old, rec.step);
            run.replay_impacts(&sim, &rec.impacts);
            run.b = rec.after;
            (run.mode, run.anchor, run.friction_power_prev) = rec.motion;
        } else {
            let mut taken = run.step_to_first_contact(&sim, h);
            // A long step over which the sticking contact would have begun to
            // slide or lift is taken again at the shortest step, so that the
            // change of motion is found as before.
            let short = settings.step.min(settings.duration - run.t);
            if h > short && taken.1 == h && run.leaves_motion(&sim, &taken.0) {
                h = short;
                key = StepKey::of(&run, h);
                taken = run.step_to_first_contact(&sim, h);
            }
            let (nb, step, projection_work) = taken;
            let friction = run.book_step_work(&sim, &nb, step, projection_work);
            let theta_old = run.b.theta;
            run.b = nb;
            run.t += step;
            run.count_half_rolls(theta_old, step);
            let before = run.impacts.len();
            let any_impact = run.strike_impacts(&sim, settings.restitution);
            run.choose_motion(&sim, any_impact);
            // Only steps cut short by an impact are kept (the costly ones:
            // 31 Runge–Kutta steps each), and none that ended at rest.
            if step < h && run.end != ImpactEndReason::Rest {
                memo.put(key, nb, step, projection_work, friction, &run, &run.impacts[before..]);
            }
        }
        let e = sim.kinetic(&run.b) + sim.potential(&run.b);
        run.max_error = run.max_error.max((e + run.absorbed - run.e0).abs());
        run.record_sample(&sim, settings);
        if run.end == ImpactEndReason::Rest || run.rocked_to_rest() {
            break;
        }
        if run.impacts.len() > 100_000 {
            return Err(RollPlaneError::Numerical {
                time: run.t,
                what: "more than 100000 impacts: the impulse model does not settle".into(),
            });
        }
    }
    Ok(run.finish(&sim))
}

fn check_settings(settings: &ImpulseSettings) -> Result<(), RollPlaneError> {
    if !(settings.step > 0.0 && settings.step <= 0.01) {
        return Err(RollPlaneError::Invalid {
            key: "impact.impulse_step".into(),
            value: settings.step.to_string(),
            constraint: "must lie in (0, 0.01] s".into(),
        });
    }
    if !(0.0..=1.0).contains(&settings.restitution) {
        return Err(RollPlaneError::Invalid {
            key: "impact.restitution".into(),
            value: settings.restitution.to_string(),
            constraint: "must lie between 0 and 1".into(),
        });
    }
    Ok(())
}

/// The state of one impulse run between its phases: the body and its
/// motion, and everything booked so far.
struct Run {
    b: Body,
    mode: Mode,
    /// The ground point of the contact vertex while it sticks.
    anchor: Vector2<f64>,
    t: f64,
    e0: f64,
    point_energy: Vec<f64>,
    friction_power_prev: f64,
    absorbed: f64,
    /// Energy the projection onto the contact took out (positive) or put in.
    projection_total: f64,
    impacts: Vec<Impact>,
    events: Vec<ImpactEvent>,
    samples: Vec<ImpulseSample>,
    next_output: f64,
    half_rolls: u32,
    half_rolls_at_rops: Option<u32>,
    max_roll: f64,
    max_error: f64,
    rops_energy: f64,
    end: ImpactEndReason,
    slow_since: Option<f64>,
    /// Buffers reused by every step: the touching vertices, those of them
    /// that do not separate, the vertices in the ground at a step's start.
    touching: Vec<(usize, Location)>,
    still: Vec<(usize, Location)>,
    ignore: Vec<bool>,
    /// The vertices at the last pose looked at.
    survey: Survey,
}

impl Run {
    fn start(sim: &Sim, initial: &InitialState, settings: &ImpulseSettings) -> Run {
        let b = Body {
            g: initial.position,
            theta: initial.roll,
            v: initial.velocity,
            omega: initial.roll_rate,
        };
        let mut anchor = Vector2::zeros();
        // Buffers of every step's touching vertices (sized for all of them: no allocation after this).
        let n = sim.vertices.len();
        let (mut touching, mut still) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let mut survey = Survey::new(n);
        sim.touching(&mut survey, &b, &mut touching);
        let mode = sim
            .choose_mode(&survey, &b, &touching, &mut still)
            .unwrap_or(Mode::Flight);
        if let Mode::Contact { v, .. } = mode {
            anchor = survey.pos[v];
        }
        let mut run = Run {
            b,
            mode,
            anchor,
            t: 0.0,
            e0: sim.kinetic(&b) + sim.potential(&b),
            point_energy: vec![0.0; sim.model.points.len()],
            friction_power_prev: 0.0,
            absorbed: 0.0,
            projection_total: 0.0,
            impacts: Vec::new(),
            events: Vec::new(),
            samples: Vec::new(),
            next_output: 0.0,
            half_rolls: 0,
            half_rolls_at_rops: None,
            max_roll: b.theta,
            max_error: 0.0,
            rops_energy: 0.0,
            end: ImpactEndReason::Duration,
            slow_since: None,
            touching,
            still,
            ignore: vec![false; n],
            survey,
        };
        if let Some(dt) = settings.output_interval {
            run.samples.push(sim.sample(0.0, &b, 0.0));
            run.next_output = dt;
        }
        run
    }

    /// The next step: `settings.step`, or longer (up to
    /// `settings.largest_step`) in flight and while rotating about a
    /// sticking contact where no other vertex can reach the ground within
    /// it — its distance (located, or a lower bound from where it was last
    /// located) against its speed and a bound on its acceleration — so that
    /// every impact is still met by a step of `settings.step` and located by
    /// the same bisection; a long step lands on the next output time.
    fn next_step(&mut self, sim: &Sim, settings: &ImpulseSettings) -> f64 {
        let shortest = settings.step.min(settings.duration - self.t);
        let longest = settings.largest_step.min(settings.duration - self.t);
        if longest <= shortest {
            return shortest;
        }
        let b = self.b;
        let held = match self.mode {
            Mode::Flight => None,
            Mode::Contact { v, slide: 0.0 } => Some(v),
            // Sliding: the friction work is booked by the trapezoidal rule
            // over the step; kept at the step it was checked at.
            Mode::Contact { .. } => return shortest,
        };
        self.survey.at(sim, &b);
        let grav = Vector2::new(0.0, -sim.g);
        let (a_g, alpha) = match held {
            None => (grav, 0.0),
            Some(v) => {
                let r = self.survey.pos[v] - b.g;
                let react = sim.sticking_reaction(&b, &r);
                (
                    react / sim.model.mass + grav,
                    roll_moment(&r, &react) / sim.model.roll_inertia,
                )
            }
        };
        let (accel, spin) = (a_g.norm(), alpha.abs() + b.omega * b.omega);
        let mut h = longest;
        for k in 0..self.survey.pos.len() {
            if held == Some(k) {
                continue;
            }
            let p = self.survey.pos[k];
            let d = match &self.survey.loc[k] {
                Some(l) => l.distance,
                None => {
                    let (q, d) = self.survey.reference[k];
                    d - (p - q).norm()
                }
            };
            let r = p - b.g;
            let c = point_velocity(&b.v, b.omega, &r).norm();
            // Twice the acceleration's bound now: the roll rate and the
            // reaction change over the step.
            let a = 2.0 * (accel + spin * r.norm());
            let room = d.max(0.0);
            // c h + a h²/2 = room, the root written without cancellation.
            h = h.min(2.0 * room / (c + (c * c + 2.0 * a * room).sqrt()));
        }
        if h <= shortest {
            return shortest;
        }
        // Land on the next output time (a step that would leave less than
        // itself before it is halved), never below the shortest step.
        if settings.output_interval.is_some() {
            let left = self.next_output - self.t;
            if left > 0.0 && left <= h {
                h = left;
            } else if left > h && left < 2.0 * h {
                h = 0.5 * left;
            }
        }
        h.max(shortest)
    }

    /// Whether the sticking contact of the current motion would slide or
    /// lift at `nb` (the test of [`Run::choose_motion`]).
    fn leaves_motion(&mut self, sim: &Sim, nb: &Body) -> bool {
        let Mode::Contact { v, slide } = self.mode else {
            return false;
        };
        if slide != 0.0 {
            return false;
        }
        self.survey.at(sim, nb);
        let (p, s) = (self.survey.pos[v], self.survey.location(sim, v));
        let (_, _, rn, rt) = sim.accel_on(nb, self.mode, &p, &s);
        rn < 0.0 || rt.abs() > sim.mu(v, s.soil) * rn
    }

    /// One Runge–Kutta step of `h` in the current motion, projected onto the
    /// contact, cut short at the first new contact (located by bisection).
    /// Returns the body, the step taken and the projection's work (the
    /// energy it took out).
    fn step_to_first_contact(&mut self, sim: &Sim, h: f64) -> (Body, f64, f64) {
        let (saved, mode, anchor) = (self.b, self.mode, &self.anchor.clone());
        let projected = |survey: &mut Survey, step: f64| {
            let mut nb = sim.rk4(&saved, mode, step);
            let mut work = sim.kinetic(&nb) + sim.potential(&nb);
            sim.project(survey, &mut nb, mode, anchor);
            work -= sim.kinetic(&nb) + sim.potential(&nb);
            (nb, work)
        };
        let (nb, work) = projected(&mut self.survey, h);
        // Points already in the ground at the start of the step (within the
        // contact tolerance) are the impact loop's business, not the bisection's.
        self.survey.at(sim, &saved);
        for (skip, l) in self.ignore.iter_mut().zip(&self.survey.loc) {
            *skip = l.is_some_and(|l| l.distance < -1e-9);
        }
        let ignore = &self.ignore;
        match sim.deepest(&mut self.survey, &nb, mode, ignore) {
            Some((_, d)) if d < -1e-7 => {
                let (mut lo, mut hi) = (0.0, h);
                // 30 halvings locate the contact to 0.5 ms / 2³⁰, below a nanosecond.
                for _ in 0..30 {
                    let mid = 0.5 * (lo + hi);
                    let mut trial = sim.rk4(&saved, mode, mid);
                    sim.project(&mut self.survey, &mut trial, mode, anchor);
                    match sim.deepest(&mut self.survey, &trial, mode, ignore) {
                        Some((_, d)) if d < -1e-9 => hi = mid,
                        _ => lo = mid,
                    }
                }
                let step = hi.max(1e-9);
                let (nb, work) = projected(&mut self.survey, step);
                (nb, step, work)
            }
            _ => (nb, h, work),
        }
    }

    /// The projection's work (booked at the contact vertex: it is the
    /// ground's work on the body, so that the balance measures the
    /// integration alone) and the friction work over the step (trapezoidal).
    fn book_step_work(&mut self, sim: &Sim, nb: &Body, step: f64, projection_work: f64) -> (f64, usize) {
        let (pw, fv) = sim.friction_power(&mut self.survey, nb, self.mode);
        self.book_step_work_with(sim, step, projection_work, pw, fv);
        (pw, fv)
    }

    /// [`Run::book_step_work`] with the friction power at the step's end and its vertex known.
    fn book_step_work_with(&mut self, sim: &Sim, step: f64, projection_work: f64, pw: f64, fv: usize) {
        if let Mode::Contact { v, .. } = self.mode {
            if projection_work != 0.0 {
                self.point_energy[sim.vertices[v].0] += projection_work;
                self.absorbed += projection_work;
                self.projection_total += projection_work;
            }
        }
        let dw = 0.5 * (pw + self.friction_power_prev) * step;
        if dw != 0.0 {
            self.point_energy[sim.vertices[fv].0] += dw;
            self.absorbed += dw;
        }
        self.friction_power_prev = pw;
    }

    /// Half rolls completed in the step just taken (from roll `theta_old`).
    fn count_half_rolls(&mut self, theta_old: f64, step: f64) {
        let b = &self.b;
        // Either way, as the force–deflection model counts them.
        while b.theta.abs() >= f64::from(self.half_rolls + 1) * std::f64::consts::PI {
            self.half_rolls += 1;
            let target = b.theta.signum() * f64::from(self.half_rolls) * std::f64::consts::PI;
            let frac = ((target - theta_old) / (b.theta - theta_old)).clamp(0.0, 1.0);
            self.events.push(ImpactEvent {
                time: self.t - step + frac * step,
                kind: ImpactEventKind::HalfRoll { k: self.half_rolls },
            });
        }
        // The roll of largest magnitude, either way (as the force–deflection model).
        if b.theta.abs() > self.max_roll.abs() {
            self.max_roll = b.theta;
        }
    }

    /// Impacts: every touching vertex that approaches the ground is struck
    /// in turn (the fastest first). Returns whether any was.
    fn strike_impacts(&mut self, sim: &Sim, restitution: f64) -> bool {
        let model = sim.model;
        let mut any_impact = false;
        let mut touching = std::mem::take(&mut self.touching);
        for _ in 0..32 {
            let b = &mut self.b;
            sim.touching(&mut self.survey, b, &mut touching);
            let mut struck = None;
            let mut worst = -1e-6;
            for (k, l) in &touching {
                let r = self.survey.pos[*k] - b.g;
                let vn = point_velocity(&b.v, b.omega, &r).dot(&l.n);
                if vn < worst {
                    worst = vn;
                    struck = Some((*k, *l));
                }
            }
            let Some((k, s)) = struck else { break };
            any_impact = true;
            let r = self.survey.pos[k] - b.g;
            let ke = sim.kinetic(b);
            let before = ([b.v.x, b.v.y], b.omega);
            let (v, w, j) = impulse_at(
                model.mass,
                model.roll_inertia,
                &b.v,
                b.omega,
                &r,
                &s.n,
                &s.t,
                restitution,
                sim.mu(k, s.soil),
            );
            b.v = v;
            b.omega = w;
            let loss = (ke - sim.kinetic(b)).max(0.0);
            let after = ([b.v.x, b.v.y], b.omega);
            let pi = sim.vertices[k].0;
            self.point_energy[pi] += loss;
            self.absorbed += loss;
            if model.points[pi].is_rops() {
                self.rops_energy += loss;
                if self.half_rolls_at_rops.is_none() {
                    self.half_rolls_at_rops = Some(self.half_rolls);
                    self.events.push(ImpactEvent {
                        time: self.t,
                        kind: ImpactEventKind::FirstRopsContact { point: pi },
                    });
                }
            }
            let (jn, jt) = (j.dot(&s.n), j.dot(&s.t));
            self.impacts.push(Impact {
                time: self.t,
                point: pi,
                energy: loss,
                normal_impulse: jn,
                tangential_impulse: jt,
                sticking: jt.abs() < sim.mu(k, s.soil) * jn * (1.0 - 1e-12),
                offset: [r.x, r.y],
                normal: [s.n.x, s.n.y],
                before,
                after,
            });
        }
        self.touching = touching;
        any_impact
    }

    /// The bookkeeping of [`Run::strike_impacts`] for impacts already
    /// computed (`rec`, their times to be this step's): the same additions in
    /// the same order.
    fn replay_impacts(&mut self, sim: &Sim, rec: &[Impact]) {
        for i in rec {
            let pi = i.point;
            self.point_energy[pi] += i.energy;
            self.absorbed += i.energy;
            if sim.model.points[pi].is_rops() {
                self.rops_energy += i.energy;
                if self.half_rolls_at_rops.is_none() {
                    self.half_rolls_at_rops = Some(self.half_rolls);
                    self.events.push(ImpactEvent {
                        time: self.t,
                        kind: ImpactEventKind::FirstRopsContact { point: pi },
                    });
                }
            }
            self.impacts.push(Impact {
                time: self.t,
                ..i.clone()
            });
        }
    }

    /// The motion that follows: chosen anew after an impact or at a
    /// transition within the contact (lift-off, stick ↔ slide, leaving the
    /// segment); rest when nothing moves the body on two or more points.
    fn choose_motion(&mut self, sim: &Sim, any_impact: bool) {
        let mut touching = std::mem::take(&mut self.touching);
        let b = &self.b;
        sim.touching(&mut self.survey, b, &mut touching);
        let need_choice = any_impact || {
            match self.mode {
                Mode::Flight => false,
                Mode::Contact { v, slide } => {
                    let (p, s) = (self.survey.pos[v], self.survey.location(sim, v));
                    let (_, _, rn, rt) = sim.accel_on(b, self.mode, &p, &s);
                    let r = p - b.g;
                    let vt = point_velocity(&b.v, b.omega, &r).dot(&s.t);
                    rn < 0.0
                        || (slide == 0.0 && rt.abs() > sim.mu(v, s.soil) * rn)
                        || (slide != 0.0 && vt * slide > 0.0)
                }
            }
        };
        if !need_choice {
            self.touching = touching;
            return;
        }
        let old = self.mode;
        let mut still = std::mem::take(&mut self.still);
        match sim.choose_mode(&self.survey, b, &touching, &mut still) {
            Some(m) => self.mode = m,
            None => self.stop_on(sim, &touching),
        }
        self.touching = touching;
        self.still = still;
        if let Mode::Contact { v, slide, .. } = self.mode {
            if old != self.mode || slide == 0.0 {
                self.anchor = self.survey.pos[v];
            }
        }
        self.friction_power_prev = sim.friction_power(&mut self.survey, &self.b, self.mode).0;
    }

    /// Supported on two or more points with nothing to move it: rest.
    /// Whatever motion is left is stopped there (a plastic stop on the
    /// supporting points): its kinetic energy is charged to them in equal
    /// shares so that the energy balance holds.
    fn stop_on(&mut self, sim: &Sim, touching: &[(usize, Location)]) {
        let ke = sim.kinetic(&self.b);
        if ke > 0.0 && !touching.is_empty() {
            let share = ke / touching.len() as f64;
            for (k, _) in touching {
                let pi = sim.vertices[*k].0;
                self.point_energy[pi] += share;
                if sim.model.points[pi].is_rops() {
                    self.rops_energy += share;
                }
            }
            self.absorbed += ke;
        }
        self.b.v = Vector2::zeros();
        self.b.omega = 0.0;
        self.events.push(ImpactEvent {
            time: self.t,
            kind: ImpactEventKind::Rest,
        });
        self.end = ImpactEndReason::Rest;
    }

    fn record_sample(&mut self, sim: &Sim, settings: &ImpulseSettings) {
        if let Some(dt) = settings.output_interval {
            if self.t >= self.next_output - 1e-12 || self.end == ImpactEndReason::Rest {
                self.samples.push(sim.sample(self.t, &self.b, self.absorbed));
                self.next_output += dt;
            }
        }
    }

    /// Rest while rocking on one point: slow for 0.3 s after an impact.
    fn rocked_to_rest(&mut self) -> bool {
        let slow = self.b.v.norm() < 0.05 && self.b.omega.abs() < 0.05;
        if slow && !self.impacts.is_empty() {
            let since = *self.slow_since.get_or_insert(self.t);
            if self.t - since >= 0.3 {
                self.events.push(ImpactEvent {
                    time: since,
                    kind: ImpactEventKind::Rest,
                });
                self.end = ImpactEndReason::Rest;
                return true;
            }
        } else {
            self.slow_since = None;
        }
        false
    }

    fn finish(self, sim: &Sim) -> ImpulseRun {
        let stops = self.half_rolls_at_rops.map(|k| k == self.half_rolls);
        let ke = sim.kinetic(&self.b);
        ImpulseRun {
            outcome: RollOutcome {
                end: self.end,
                end_time: self.t,
                events: self.events,
                half_rolls: self.half_rolls,
                half_rolls_at_first_rops_contact: self.half_rolls_at_rops,
                stops_after_first_rops_impact: stops,
                max_roll: self.max_roll,
                final_roll: self.b.theta,
                energy: EnergySummary::new(self.e0, ke, sim.potential(&self.b), self.absorbed, self.max_error),
            },
            impacts: self.impacts,
            point_energy: self.point_energy,
            rops_energy: self.rops_energy,
            projection_work: self.projection_total,
            samples: self.samples,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plastic_impulse_conserves_angular_momentum_about_the_point() {
        let (m, i) = (4000.0, 2500.0);
        let v = Vector2::new(1.2, -2.5);
        let omega = 1.7;
        let r = Vector2::new(0.9, -0.4);
        let n = Vector2::new(0.0, 1.0);
        let t = Vector2::new(1.0, 0.0);
        let (v2, w2, _) = impulse_at(m, i, &v, omega, &r, &n, &t, 0.0, 10.0);
        // H_P = I ω + m (r_GP × v)·(roll sign): with p = G − P = −r.
        let p = -r;
        let h = i * omega + m * (p.y * v.x - p.x * v.y);
        let w_expected = h / (i + m * p.norm_squared());
        // 1e-12 relative: round-off of the 2×2 solve.
        assert!(
            (w2 - w_expected).abs() < 1e-12 * w_expected.abs(),
            "{w2} vs {w_expected}"
        );
        let vp = point_velocity(&v2, w2, &r);
        assert!(vp.norm() < 1e-12);
    }
}
