//! Impact scenarios in SI units and radians: the terrain, the start of the
//! overturn and the solver settings, as presets (a bank fall, rolls down a long
//! slope) or read from a scenario file ([`ImpactScenario::from_toml_str`]).

use nalgebra::Vector2;
use overturn_model::tractor::fmt_num;
use overturn_model::{Froude, Side};

use super::impulse::{self, ImpulseRun, ImpulseSettings};
use super::simulate::{simulate, InitialState, RollPlaneRun, SimulationSettings, StepControl};
use super::terrain::{BankProfile, DeformableSoil, TerrainProfile};
use super::{body_axes, RollPlaneError, RollPlaneModel};

/// The schema tag of a scenario file.
pub const IMPACT_SCENARIO_SCHEMA: &str = "overturn.impact-scenario.v1";

/// Default nominal forward speed, m/s (slow field work along a bank).
pub const DEFAULT_FORWARD_SPEED: f64 = 1.5;
/// Default initial roll rate of a tipping start, rad/s (5°/s: a small push
/// off the unstable equilibrium, as when a wheel drops over the edge).
pub const DEFAULT_ROLL_RATE: f64 = 5.0 * std::f64::consts::PI / 180.0;
/// Default distance of the pivot inboard of the bank edge, m.
pub const DEFAULT_EDGE_DISTANCE: f64 = 0.05;
/// Default uniform slope of the `slope` preset, rad (25°).
pub const DEFAULT_SLOPE: f64 = 25.0 * std::f64::consts::PI / 180.0;
/// Default roll rate of the `slope` preset, rad/s (120°/s: a bump under the
/// uphill wheels that throws the tractor into a roll).
pub const DEFAULT_BUMP_ROLL_RATE: f64 = 120.0 * std::f64::consts::PI / 180.0;

/// The terrain of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub enum TerrainSpec {
    /// A bank (Chisholm 1979, Fig. 1(d)).
    Bank {
        /// Geometry.
        profile: BankProfile,
        /// Soil throughout.
        soil: DeformableSoil,
    },
    /// A long uniform slope.
    Slope {
        /// Slope, rad.
        slope: f64,
        /// Soil.
        soil: DeformableSoil,
    },
    /// Any profile.
    Profile(TerrainProfile),
}

impl TerrainSpec {
    /// Build the terrain.
    pub fn build(&self) -> Result<TerrainProfile, RollPlaneError> {
        match self {
            TerrainSpec::Bank { profile, soil } => TerrainProfile::bank(profile, soil.clone()),
            TerrainSpec::Slope { slope, soil } => TerrainProfile::uniform_slope(*slope, 10.0, 150.0, soil.clone()),
            TerrainSpec::Profile(t) => Ok(t.clone()),
        }
    }
}

/// How the overturn starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Start {
    /// Balanced on the outer tread edge of the tyre on the rolling side with
    /// the CoG vertically above it — the unstable equilibrium where the
    /// static analyses end (Watson's starting point) — with the pivot
    /// `edge_distance` m inboard of the bank edge (on a slope: at the origin),
    /// and a small roll rate.
    Tipping {
        /// Pivot inboard of the bank edge, m.
        edge_distance: f64,
        /// Roll rate, rad/s.
        roll_rate: f64,
        /// Lateral velocity of the CoG, m/s.
        lateral_velocity: f64,
    },
    /// Standing on both tyres on the surface, the outer tread edge on the
    /// rolling side `edge_distance` m inboard of the bank edge (on a slope: at
    /// the origin), rolling about that edge at `roll_rate` — as when a bump
    /// lifts the other wheel — with an added lateral velocity.
    Upright {
        /// Outer tread edge inboard of the bank edge, m.
        edge_distance: f64,
        /// Roll rate, rad/s.
        roll_rate: f64,
        /// Lateral velocity of the CoG, m/s.
        lateral_velocity: f64,
    },
    /// An explicit state (the forward speed is the scenario's).
    State {
        /// CoG `(X, Z)`, m.
        position: Vector2<f64>,
        /// Roll, rad.
        roll: f64,
        /// CoG velocity, m/s.
        velocity: Vector2<f64>,
        /// Roll rate, rad/s.
        roll_rate: f64,
    },
}

/// A complete impact scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct ImpactScenario {
    /// Name shown in outputs.
    pub name: String,
    /// Side the tractor rolls to.
    pub side: Side,
    /// Terrain.
    pub terrain: TerrainSpec,
    /// Start of the overturn.
    pub start: Start,
    /// Nominal forward speed, m/s.
    pub forward_speed: f64,
    /// Solver settings.
    pub settings: SimulationSettings,
    /// Settings of the plastic-impulse model.
    pub impulse: ImpulseSettings,
}

/// Most halvings of Chisholm's default steps in
/// [`ImpactScenario::run_refining_default_steps`] (down to 1/64: about 16 µs
/// before and 8 µs after the first impact).
pub const MAX_STEP_HALVINGS: u32 = 6;

/// Energy balance error, as a fraction of the energy absorbed at the
/// contacts, above which the default steps are halved.
pub const STEP_ENERGY_TOLERANCE: f64 = 0.01;

impl ImpactScenario {
    /// A tractor tipping off a bank of `height` m with a face
    /// `face_from_vertical` rad from the vertical (level top and lower ground,
    /// firm soil), starting at its tipping point at the edge.
    pub fn bank(height: f64, face_from_vertical: f64) -> Self {
        ImpactScenario {
            name: format!(
                "bank {height:.2} m, face {:.0}° from vertical",
                face_from_vertical.to_degrees()
            ),
            side: Side::Right,
            terrain: TerrainSpec::Bank {
                profile: BankProfile::new(height, face_from_vertical),
                soil: DeformableSoil::firm(),
            },
            start: Start::Tipping {
                edge_distance: DEFAULT_EDGE_DISTANCE,
                roll_rate: DEFAULT_ROLL_RATE,
                lateral_velocity: 0.0,
            },
            forward_speed: DEFAULT_FORWARD_SPEED,
            settings: SimulationSettings::default(),
            impulse: ImpulseSettings::default(),
        }
    }

    /// A tractor rolling down a long uniform slope of `slope` rad (firm
    /// soil): driving along the contour, thrown into a roll about its
    /// downhill tyres at [`DEFAULT_BUMP_ROLL_RATE`] (the multiple-roll case).
    pub fn slope(slope: f64) -> Self {
        ImpactScenario {
            name: format!("uniform slope {:.1}°", slope.to_degrees()),
            terrain: TerrainSpec::Slope {
                slope,
                soil: DeformableSoil::firm(),
            },
            start: Start::Upright {
                edge_distance: 0.0,
                roll_rate: DEFAULT_BUMP_ROLL_RATE,
                lateral_velocity: 0.0,
            },
            ..ImpactScenario::bank(3.0, 0.0)
        }
    }

    /// This scenario, given at full size, for a 1:n scale model (Froude
    /// similarity, docs/methods.md §7): the terrain's lengths ÷ n and its
    /// soils scaled ([`TerrainProfile::froude_scaled`]); the start's distances
    /// ÷ n, its speeds ÷ √n and its roll rate × √n; every time of the
    /// settings — steps, duration, output interval, rest time — ÷ √n, the
    /// step control's position tolerance ÷ n. The run of a Froude-scaled
    /// tractor ([`overturn_model::Tractor::scaled`]) in it is then the
    /// full-size run in dimensionless form (docs/validation.md §10).
    pub fn froude_scaled(&self, n: f64) -> Result<ImpactScenario, RollPlaneError> {
        let f = Froude::new(n);
        let l = 1.0 / n;
        let terrain = self.terrain.build()?;
        let at = format!(", Froude-scaled to 1:{}", fmt_num(n));
        let name = format!("{}{at}", terrain.name);
        let start = match self.start {
            Start::Tipping {
                edge_distance,
                roll_rate,
                lateral_velocity,
            } => Start::Tipping {
                edge_distance: f.length(edge_distance),
                roll_rate: f.rate(roll_rate),
                lateral_velocity: f.speed(lateral_velocity),
            },
            Start::Upright {
                edge_distance,
                roll_rate,
                lateral_velocity,
            } => Start::Upright {
                edge_distance: f.length(edge_distance),
                roll_rate: f.rate(roll_rate),
                lateral_velocity: f.speed(lateral_velocity),
            },
            Start::State {
                position,
                roll,
                velocity,
                roll_rate,
            } => Start::State {
                position: position.map(|x| f.length(x)),
                roll,
                velocity: velocity.map(|v| f.speed(v)),
                roll_rate: f.rate(roll_rate),
            },
        };
        let s = &self.settings;
        let settings = SimulationSettings {
            step_before_impact: f.time(s.step_before_impact),
            step_after_impact: f.time(s.step_after_impact),
            duration: f.time(s.duration),
            output_interval: s.output_interval.map(|h| f.time(h)),
            rest_speed: f.speed(s.rest_speed),
            rest_roll_rate: f.rate(s.rest_roll_rate),
            rest_time: f.time(s.rest_time),
            gravity: s.gravity,
            // The tolerance in metres ÷ n, the longest step ÷ √n.
            step_control: s.step_control.scaled(l, 1.0, f.time(1.0)),
            length_scale: s.length_scale * l,
        };
        let i = &self.impulse;
        let impulse = ImpulseSettings {
            restitution: i.restitution,
            step: f.time(i.step),
            largest_step: f.time(i.largest_step),
            duration: f.time(i.duration),
            gravity: i.gravity,
            output_interval: i.output_interval.map(|h| f.time(h)),
        };
        Ok(ImpactScenario {
            name: format!("{}{at}", self.name),
            side: self.side,
            terrain: TerrainSpec::Profile(terrain.froude_scaled(l, name)?),
            start,
            forward_speed: f.speed(self.forward_speed),
            settings,
            impulse,
        })
    }

    /// Where the pivot (tipping) or the outer tread edge (upright) is placed:
    /// `edge_distance` inboard of where the bank edge's rounding begins, or
    /// `edge_distance` behind X = 0 on terrain without a bank edge; with the
    /// surface tangent and normal there.
    fn anchor(&self, terrain: &TerrainProfile, edge_distance: f64) -> (Vector2<f64>, Vector2<f64>, Vector2<f64>) {
        let x = match terrain.edge_start {
            Some(e) => e.x - edge_distance,
            None => -edge_distance,
        };
        let (p, loc) = terrain.surface_point(x);
        (p, loc.t, loc.n)
    }

    /// The initial state of the body for `model` on `terrain`. With
    /// `deflected`, a start on the ground includes the static deflection of
    /// the supporting points (for the force–deflection model; the rigid
    /// impulse model starts undeflected).
    pub fn initial_state(
        &self,
        model: &RollPlaneModel,
        terrain: &TerrainProfile,
        deflected: bool,
    ) -> Result<InitialState, RollPlaneError> {
        let need_tyres = || -> Result<(usize, usize), RollPlaneError> {
            match (model.fall_side_tyre(), model.far_side_tyre()) {
                (Some(a), Some(b)) if a != b => Ok((a, b)),
                _ => Err(RollPlaneError::Invalid {
                    key: "rollplane.points".into(),
                    value: "(no tyre points on both sides)".into(),
                    constraint: "a tipping or upright start needs a point of kind \"tyre\" on each side".into(),
                }),
            }
        };
        let g = self.settings.gravity;
        let (position, roll, velocity, roll_rate) = match self.start {
            Start::State {
                position,
                roll,
                velocity,
                roll_rate,
            } => (position, roll, velocity, roll_rate),
            Start::Tipping {
                edge_distance,
                roll_rate,
                lateral_velocity,
            } => {
                let (fall, _) = need_tyres()?;
                let tp = &model.points[fall];
                let pivot_body = tp.base;
                let (pivot, _, normal) = self.anchor(terrain, edge_distance);
                let loc = terrain.locate(&pivot);
                let weight = model.mass * g;
                // Roll until the CoG is vertically above the pivot — the pivot as
                // the tyre deflects under the whole weight (first lines of its
                // characteristics), found by fixed-point iteration.
                let flex = |c: &super::Characteristic| if c.rigid { 0.0 } else { 1.0 / c.initial_stiffness() };
                let mut theta = pivot_body.x.atan2(-pivot_body.y);
                let mut p_def = pivot_body;
                for _ in 0..50 {
                    if !deflected {
                        break;
                    }
                    let (ea, eb) = body_axes(theta);
                    // The ground force is the weight, vertical: its body components.
                    let (fa, fb) = (weight * ea.y, weight * eb.y);
                    let xa = flex(&tp.lateral) * tp.lateral_sign * fa;
                    let xb = flex(&tp.vertical) * tp.vertical_sign * fb;
                    p_def = pivot_body + Vector2::new(tp.lateral_sign * xa, tp.vertical_sign * xb);
                    theta = p_def.x.atan2(-p_def.y);
                }
                let (ea, eb) = body_axes(theta);
                let soil = super::Characteristic::new(&terrain.soils[loc.soil].normal);
                let sink = if deflected {
                    weight * normal.y * flex(&soil)
                } else {
                    0.0
                };
                let cog = pivot - normal * sink - ea * p_def.x - eb * p_def.y;
                let r = cog - pivot;
                let v = Vector2::new(roll_rate * r.y + lateral_velocity, -roll_rate * r.x);
                (cog, theta, v, roll_rate)
            }
            Start::Upright {
                edge_distance,
                roll_rate,
                lateral_velocity,
            } => {
                let (fall, _) = need_tyres()?;
                let tp = &model.points[fall];
                let edge_body = tp.base;
                let (anchor, tangent, normal) = self.anchor(terrain, edge_distance);
                let theta = (-tangent.y).atan2(tangent.x);
                let (ea, eb) = body_axes(theta);
                let mut cog = anchor - ea * edge_body.x - eb * edge_body.y;
                if deflected {
                    // The weight shared by the tyre points standing on the surface
                    // (parallel springs): total load over total normal stiffness.
                    let on_ground: Vec<usize> = (0..model.points.len())
                        .filter(|&i| {
                            let p = &model.points[i];
                            p.kind == overturn_model::rollplane::PointKind::Tyre
                                && terrain.distance(&(cog + ea * p.base.x + eb * p.base.y)) < 1e-6
                        })
                        .collect();
                    let stiffness: f64 = on_ground
                        .iter()
                        .map(|&i| {
                            1.0 / self
                                .normal_flexibility(model, i, terrain, &normal, theta, terrain.locate(&anchor).soil)
                                .max(1e-15)
                        })
                        .sum();
                    if stiffness > 0.0 {
                        cog -= normal * (model.mass * g * normal.y / stiffness);
                    }
                }
                // A roll rate starts as a rotation about the outer tread edge on
                // the rolling side, as when a wheel is lifted by a bump.
                let r = cog - anchor;
                let v = Vector2::new(roll_rate * r.y + lateral_velocity, -roll_rate * r.x);
                (cog, theta, v, roll_rate)
            }
        };
        if !(position.x.is_finite() && position.y.is_finite() && roll.is_finite()) {
            return Err(RollPlaneError::Invalid {
                key: "start".into(),
                value: format!("[{}, {}], roll {}", position.x, position.y, roll),
                constraint: "the start must be finite".into(),
            });
        }
        Ok(InitialState {
            position,
            roll,
            velocity,
            roll_rate,
            forward_speed: self.forward_speed,
        })
    }

    /// Normal flexibility of point `i` against a surface of normal `n` at roll θ (first lines), m/N.
    fn normal_flexibility(
        &self,
        model: &RollPlaneModel,
        i: usize,
        terrain: &TerrainProfile,
        n: &Vector2<f64>,
        theta: f64,
        soil: usize,
    ) -> f64 {
        let p = &model.points[i];
        let (ea, eb) = body_axes(theta);
        let (na, nb) = (n.dot(&ea), n.dot(&eb));
        let flex = |c: &super::Characteristic| if c.rigid { 0.0 } else { 1.0 / c.initial_stiffness() };
        let soil = super::Characteristic::new(&terrain.soils[soil].normal);
        flex(&p.lateral) * na * na + flex(&p.vertical) * nb * nb + flex(&soil)
    }

    /// Run the force–deflection model.
    pub fn run(&self, model: &RollPlaneModel) -> Result<RollPlaneRun, RollPlaneError> {
        let terrain = self.terrain.build()?;
        let initial = self.initial_state(model, &terrain, true)?;
        simulate(model, &terrain, &initial, &self.settings)
    }

    /// [`ImpactScenario::run`], refining Chisholm's default steps where they
    /// do not resolve this tractor.
    ///
    /// Chisholm's fixed steps (1 ms, 0.5 ms) resolve a full-size tractor's
    /// contacts; a small or light one has faster contact and friction modes
    /// (ω = √(k/m) grows as the mass falls) and the explicit steps then feed
    /// energy into the run. Where the scenario keeps Chisholm's steps and the
    /// run reports contacts or friction stiffer than its step together with an
    /// energy balance error above [`STEP_ENERGY_TOLERANCE`], both steps are
    /// halved until the error is below it, at most [`MAX_STEP_HALVINGS`]
    /// times; the run with the smallest error is kept (the error need not
    /// fall at every halving, and an error the steps do not cause, e.g. from
    /// the friction limiting, stays as it is) and `self.settings` is left at
    /// its steps.
    pub fn run_refining_default_steps(&mut self, model: &RollPlaneModel) -> Result<RollPlaneRun, RollPlaneError> {
        // Chisholm's steps, or a scale model's Froude-scaled steps (the
        // scale's √(1/n) rounds either way in the last bit).
        let time_scale = self.settings.length_scale.sqrt();
        let seed = SimulationSettings::seed();
        let same = |h: f64, seed: f64| (h - seed * time_scale).abs() <= 1e-12 * seed;
        let defaults = same(self.settings.step_before_impact, seed.step_before_impact)
            && same(self.settings.step_after_impact, seed.step_after_impact);
        let mut rescued = false;
        let best = match self.run(model) {
            Ok(r) => r,
            // Diverged at the default steps (a light tractor whose contacts
            // are stiffer than the step): halve until a run completes, then
            // refine from there as below.
            Err(e @ RollPlaneError::Numerical { .. }) if defaults => {
                let mut settings = self.settings;
                let mut found = None;
                for _ in 0..MAX_STEP_HALVINGS {
                    settings = settings.refined(2.0);
                    let mut trial = self.clone();
                    trial.settings = settings;
                    if let Ok(r) = trial.run(model) {
                        found = Some(r);
                        break;
                    }
                }
                match found {
                    Some(r) => {
                        self.settings = settings;
                        rescued = true;
                        r
                    }
                    None => return Err(e),
                }
            }
            Err(e) => return Err(e),
        };
        // A run that absorbed nothing or put energy in has no error fraction:
        // it counts as failing the balance.
        let error = |r: &RollPlaneRun| r.outcome.energy.error_fraction.unwrap_or(f64::INFINITY);
        // Under the adaptive control friction is implicit and never stiffer
        // than the step: the balance alone tells (a 6 kg model tumbling down
        // a 45° bank top: 2.0 % at the default steps, 0.14 % at an eighth).
        let step_limited = |r: &RollPlaneRun| {
            r.stiff_contact_steps + r.stiff_friction_steps > 0 || r.step_control != StepControl::Fixed
        };
        if !(defaults && (rescued || step_limited(&best)) && error(&best) > STEP_ENERGY_TOLERANCE) {
            return Ok(best);
        }
        // The stiffness counters can fall to zero one halving before the
        // balance converges (a 0.28 kg model: 33 % there, 0.02 % two halvings
        // on), so only the balance ends the refinement.
        let (best, refined) = overturn_numerics::halve_until_balanced(
            best,
            &self.settings,
            MAX_STEP_HALVINGS,
            STEP_ENERGY_TOLERANCE,
            |s: &SimulationSettings| s.refined(2.0),
            |s| {
                let mut trial = self.clone();
                trial.settings = *s;
                trial.run(model)
            },
            error,
        );
        if let Some(s) = refined {
            self.settings = s;
        }
        Ok(best)
    }

    /// Run the plastic-impulse model on the same tractor, terrain and start.
    pub fn run_impulse(&self, model: &RollPlaneModel) -> Result<ImpulseRun, RollPlaneError> {
        let terrain = self.terrain.build()?;
        let initial = self.initial_state(model, &terrain, false)?;
        let settings = ImpulseSettings {
            duration: self.settings.duration,
            gravity: self.settings.gravity,
            output_interval: self.settings.output_interval,
            ..self.impulse
        };
        impulse::simulate(model, &terrain, &initial, &settings)
    }
}
