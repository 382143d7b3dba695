//! Ballast and axle loads of a configuration (docs/methods.md §12): for each
//! combination of load positions the mass properties of the whole, the axle
//! loads against the permissible ones and the tyres' capacity, the
//! operator-manual rules (front axle at least 20 % of the unladen mass with a
//! rear implement, rear axle at least 45 % with a front implement) with the
//! minimum front and rear ballast by the manual formulas and, as a check, by
//! the general moment balance, and the stability against the bare tractor.
//!
//! The manual formulas (as in the ballasting sections of tractor operator
//! manuals; b the wheelbase, a the front mass's CoG ahead of the front axle,
//! c + d the rear mass's CoG behind the rear axle, T_L, T_V, T_H the unladen
//! mass and its front and rear axle loads, G_V, G_H the front and rear masses):
//!
//! - front ballast, minimum: `G_V,min = (G_H (c+d) − T_V b + 0.2 T_L b) / (a + b)`
//! - rear ballast, minimum: `G_H,min = (G_V a − T_H b + 0.45 T_L b) / (b + c + d)`
//! - front axle load: `T_V,act = (G_V (a+b) + T_V b − G_H (c+d)) / b`
//! - total: `G_act = G_V + T_L + G_H`; rear axle load `T_H,act = G_act − T_V,act`.

use overturn_model::configuration::Positions;
use overturn_model::{Configuration, LoadKind, MassProperties, Side, Tractor};

use crate::backward::pitch_body;
use crate::general::{GeneralModel, GeneralOptions};
use crate::tip_over::critical_limit;
use crate::StabilityError;

/// Share of the unladen mass the front axle must carry with a rear implement.
pub const FRONT_AXLE_MIN_SHARE: f64 = 0.20;
/// Share of the unladen mass the rear axle must carry with a front implement.
pub const REAR_AXLE_MIN_SHARE: f64 = 0.45;

/// Options of the ballast analysis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BallastOptions {
    /// Gravity, m/s² (the critical lateral acceleration and pitch rate).
    pub gravity: f64,
}

impl Default for BallastOptions {
    fn default() -> Self {
        BallastOptions {
            gravity: overturn_model::STANDARD_GRAVITY,
        }
    }
}

/// One axle's load against its limits, kg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxleLoad {
    /// Static load on level ground, kg.
    pub load: f64,
    /// Permissible axle load, kg.
    pub permissible: Option<f64>,
    /// Capacity of the axle's two tyres, kg.
    pub tyre_capacity: Option<f64>,
    /// The speed the tyres' capacity is rated at, m/s.
    pub tyre_capacity_speed: Option<f64>,
}

impl AxleLoad {
    /// `Some(true)` where the load exceeds the permissible axle load.
    pub fn over_permissible(&self) -> Option<bool> {
        self.permissible.map(|p| self.load > p)
    }
    /// `Some(true)` where the load exceeds the tyres' capacity.
    pub fn over_tyre_capacity(&self) -> Option<bool> {
        self.tyre_capacity.map(|p| self.load > p)
    }
}

/// The inputs of the manual formulas, kg and m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManualInputs {
    /// Unladen mass T_L: the tractor with its wheel ballast, payload and operator, kg.
    pub unladen: f64,
    /// Its front axle load T_V, kg.
    pub unladen_front: f64,
    /// Its rear axle load T_H, kg.
    pub unladen_rear: f64,
    /// Wheelbase b, m.
    pub wheelbase: f64,
    /// Front mass G_V (front implements and front ballast), kg.
    pub front_mass: f64,
    /// Its CoG ahead of the front axle a, m.
    pub front_distance: f64,
    /// `true` when there is no front mass and a is the front of the envelope.
    pub front_distance_assumed: bool,
    /// Rear mass G_H (rear implements, rear ballast, hitch loads), kg.
    pub rear_mass: f64,
    /// Its CoG behind the rear axle c + d, m.
    pub rear_distance: f64,
    /// `true` when there is no rear mass and c + d is the rear of the envelope.
    pub rear_distance_assumed: bool,
}

/// What a rule's minimum ballast comes to at its position.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BallastNeed {
    /// The rule is met without any mass at that position (the formula's
    /// minimum is zero or negative).
    NoneNeeded,
    /// At least this mass at that position, kg.
    AtLeast(f64),
    /// A mass at that position puts no load on the axle, or takes load off
    /// it (a front mass at or behind the rear axle, a rear mass at or ahead
    /// of the front axle): no mass there meets the rule.
    Impossible,
}

impl BallastNeed {
    /// From the moment about the other axle that the mass must supply,
    /// kg·m, and its lever, m: `m·lever ≥ moment`.
    fn of(moment: f64, lever: f64) -> Self {
        if moment <= 0.0 {
            BallastNeed::NoneNeeded
        } else if lever <= 0.0 {
            BallastNeed::Impossible
        } else {
            BallastNeed::AtLeast(moment / lever)
        }
    }
}

/// The manual formulas' results, kg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ManualResults {
    /// G_V,min: the front mass at a that gives the front axle 20 % of T_L
    /// (negative: none needed; see `front_ballast`).
    pub front_ballast_min: f64,
    /// G_H,min: the rear mass at c + d that gives the rear axle 45 % of T_L.
    pub rear_ballast_min: f64,
    /// What G_V,min comes to: a negative mass is none, and a mass at or
    /// behind the rear axle cannot load the front axle whatever the sign.
    pub front_ballast: BallastNeed,
    /// What G_H,min comes to.
    pub rear_ballast: BallastNeed,
    /// T_V,act.
    pub front_axle_load: f64,
    /// T_H,act.
    pub rear_axle_load: f64,
    /// G_act.
    pub total: f64,
}

impl ManualInputs {
    /// The four formulas.
    pub fn results(&self) -> ManualResults {
        let (b, a, cd) = (self.wheelbase, self.front_distance, self.rear_distance);
        let (tl, tv, th) = (self.unladen, self.unladen_front, self.unladen_rear);
        let (gv, gh) = (self.front_mass, self.rear_mass);
        let front_axle_load = (gv * (a + b) + tv * b - gh * cd) / b;
        let total = gv + tl + gh;
        let front_moment = gh * cd - tv * b + FRONT_AXLE_MIN_SHARE * tl * b;
        let rear_moment = gv * a - th * b + REAR_AXLE_MIN_SHARE * tl * b;
        ManualResults {
            front_ballast_min: front_moment / (a + b),
            rear_ballast_min: rear_moment / (b + cd),
            front_ballast: BallastNeed::of(front_moment, a + b),
            rear_ballast: BallastNeed::of(rear_moment, b + cd),
            front_axle_load,
            rear_axle_load: total - front_axle_load,
            total,
        }
    }
}

/// Which way a combination tips over an axle standing on level ground.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tipping {
    /// Over the rear axle: the CoG lies this far behind it, m (`rear_body`:
    /// the rear body's CoG, which stands on the rear wheels and the pivot of
    /// a pivoting front axle).
    Backwards {
        /// Distance behind the rear axle, m.
        behind: f64,
        /// Whether it is the rear body's CoG.
        rear_body: bool,
    },
    /// Over the front axle: the CoG lies this far ahead of it, m.
    Forwards {
        /// Distance ahead of the front axle, m.
        ahead: f64,
    },
}

/// The same from the general moment balance of the combination's mass properties, kg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalanceResults {
    /// Front mass at a for 20 % of T_L on the front axle.
    pub front_ballast_min: f64,
    /// Rear mass at c + d for 45 % of T_L on the rear axle.
    pub rear_ballast_min: f64,
}

/// The stability numbers compared with the bare tractor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StabilityFigures {
    /// Static falling angle (general method, rigid) to the right and to the left, rad.
    pub falling_angle: [Option<f64>; 2],
    /// Critical lateral acceleration of a level steady turn, turning left
    /// (overturn to the right) and turning right, m/s² (`None`: none below 10 g).
    pub critical_lateral_acceleration: [Option<f64>; 2],
    /// Critical pitch rate of backward rollover on level ground, rad/s.
    pub backward_pitch_rate: f64,
}

/// One combination of positions.
#[derive(Debug, Clone, PartialEq)]
pub struct Combination {
    /// The positions of the loads that have them.
    pub positions: Positions,
    /// Mass, CoG and inertia of the whole.
    pub mass: MassProperties,
    /// Front axle.
    pub front: AxleLoad,
    /// Rear axle.
    pub rear: AxleLoad,
    /// Permissible total mass, kg.
    pub permissible_total: Option<f64>,
    /// Manual formulas' inputs.
    pub manual: ManualInputs,
    /// Their results.
    pub results: ManualResults,
    /// The moment balance's results.
    pub balance: BalanceResults,
    /// Stability; `Err` with the reason where the loaded tractor cannot stand.
    pub stability: Result<StabilityFigures, String>,
    /// Where its CoG lies beyond an axle: the way it tips standing.
    pub tips: Option<Tipping>,
}

impl Combination {
    /// Front axle load over the unladen mass.
    pub fn front_share(&self) -> f64 {
        self.front.load / self.manual.unladen
    }
    /// Rear axle load over the unladen mass.
    pub fn rear_share(&self) -> f64 {
        self.rear.load / self.manual.unladen
    }
    /// `Some(true)` above the permissible total.
    pub fn over_permissible_total(&self) -> Option<bool> {
        self.permissible_total.map(|p| self.mass.mass > p)
    }
}

/// The analysis of every combination.
#[derive(Debug, Clone, PartialEq)]
pub struct BallastAnalysis {
    /// The bare tractor's numbers.
    pub bare: StabilityFigures,
    /// The bare tractor's mass properties.
    pub bare_mass: MassProperties,
    /// Every combination of positions.
    pub combinations: Vec<Combination>,
    /// The options used.
    pub options: BallastOptions,
}

/// The stability figures of a tractor.
pub fn stability(t: &Tractor, gravity: f64) -> Result<StabilityFigures, StabilityError> {
    let model = GeneralModel::new(
        t,
        GeneralOptions {
            gravity,
            ..GeneralOptions::default()
        },
    )?;
    let limit = critical_limit(t, gravity)?;
    let finite = |a: f64| a.is_finite().then_some(a);
    Ok(StabilityFigures {
        falling_angle: Side::BOTH.map(|s| model.lateral(s).overturn),
        critical_lateral_acceleration: [finite(limit.left_turn), finite(limit.right_turn)],
        backward_pitch_rate: pitch_body(t).critical_pitch_rate(0.0, 0.0, gravity),
    })
}

fn is_front(k: Option<LoadKind>) -> bool {
    matches!(k, Some(LoadKind::FrontImplement | LoadKind::FrontBallast))
}

fn is_rear(k: Option<LoadKind>) -> bool {
    // A hitch load (no kind) is behind the rear axle with the rear implements.
    matches!(k, None | Some(LoadKind::RearImplement | LoadKind::RearBallast))
}

/// The ballast analysis of every combination of a wheeled configuration.
pub fn analyse(conf: &Configuration, options: &BallastOptions) -> Result<BallastAnalysis, StabilityError> {
    crate::check_gravity(options.gravity)?;
    let bare = &conf.bare;
    let Some(w) = bare.wheels() else {
        return Err(StabilityError::MissingData {
            key: "wheels".into(),
            needed_for: "the ballast rules, which are about the axle loads of a wheeled tractor".into(),
        });
    };
    let b = w.wheelbase;
    let bare_figures = stability(bare, options.gravity)?;
    let mut combinations = Vec::new();
    for positions in conf.combinations() {
        let t = conf.loaded(&positions)?;
        let m = t.mass_properties();
        let front_load = m.mass * m.cog.x / b;
        // An axle's two tyres.
        let (fc, rc) = (t.limits.front_tyre, t.limits.rear_tyre);
        let front = AxleLoad {
            load: front_load,
            permissible: t.limits.front_axle,
            tyre_capacity: fc.map(|c| 2.0 * c.load),
            tyre_capacity_speed: fc.and_then(|c| c.speed),
        };
        let rear = AxleLoad {
            load: m.mass - front_load,
            permissible: t.limits.rear_axle,
            tyre_capacity: rc.map(|c| 2.0 * c.load),
            tyre_capacity_speed: rc.and_then(|c| c.speed),
        };
        // Groups of the manual formulas: moments about the rear axle, kg·m.
        let (mut tl, mut tl_x) = (bare.mass, bare.mass * bare.cog.x);
        let (mut gv, mut gv_x, mut gh, mut gh_x) = (0.0, 0.0, 0.0, 0.0);
        for l in &t.loads {
            if is_front(l.kind) {
                gv += l.mass;
                gv_x += l.mass * l.cog.x;
            } else if is_rear(l.kind) {
                gh += l.mass;
                gh_x += l.mass * l.cog.x;
            } else {
                tl += l.mass;
                tl_x += l.mass * l.cog.x;
            }
        }
        let env = &t.envelope;
        let (front_distance, front_distance_assumed) = if gv > 0.0 {
            (gv_x / gv - b, false)
        } else {
            (env.x_max() - b, true)
        };
        let (rear_distance, rear_distance_assumed) = if gh > 0.0 {
            (-gh_x / gh, false)
        } else {
            (-env.x_min(), true)
        };
        let tv = tl_x / b;
        let manual = ManualInputs {
            unladen: tl,
            unladen_front: tv,
            unladen_rear: tl - tv,
            wheelbase: b,
            front_mass: gv,
            front_distance,
            front_distance_assumed,
            rear_mass: gh,
            rear_distance,
            rear_distance_assumed,
        };
        // The moment balance about the rear axle of the whole, less the group
        // whose minimum is sought, plus that group's mass at its distance.
        let x_front = b + front_distance;
        let x_rear = -rear_distance;
        let moment = m.mass * m.cog.x;
        let balance = BalanceResults {
            front_ballast_min: (FRONT_AXLE_MIN_SHARE * tl * b - (moment - gv_x)) / x_front,
            rear_ballast_min: {
                // Rear axle load = M − moment/b; a mass at x_rear adds m (1 − x_rear/b).
                let rear_without = (m.mass - gh) - (moment - gh_x) / b;
                (REAR_AXLE_MIN_SHARE * tl - rear_without) / (1.0 - x_rear / b)
            },
        };
        let stability = match conf.tractor(&positions) {
            Ok(t) => Ok(stability(&t, options.gravity)?),
            Err(e) => Err(e.to_string()),
        };
        // An oscillating front axle holds the rear body on its pivot alone
        // (the standing check's triangle).
        let rear_body_x = t.front_axle.filter(|a| a.limit > 0.0).map(|_| t.rear_body().cog.x);
        let tips = match rear_body_x {
            _ if m.cog.x <= 0.0 => Some(Tipping::Backwards {
                behind: -m.cog.x,
                rear_body: false,
            }),
            Some(x) if x <= 0.0 => Some(Tipping::Backwards {
                behind: -x,
                rear_body: true,
            }),
            _ if m.cog.x >= b => Some(Tipping::Forwards { ahead: m.cog.x - b }),
            _ => None,
        };
        combinations.push(Combination {
            positions,
            mass: m,
            front,
            rear,
            permissible_total: t.limits.total,
            manual,
            results: manual.results(),
            balance,
            stability,
            tips,
        });
    }
    Ok(BallastAnalysis {
        bare: bare_figures,
        bare_mass: bare.mass_properties(),
        combinations,
        options: *options,
    })
}
