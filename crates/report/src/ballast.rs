//! `overturn ballast`: axle loads, the ballast rules and the stability of
//! every combination of a configuration's load positions, against the bare tractor.

use std::collections::BTreeMap;

use overturn_model::{Configuration, MassProperties};
use overturn_stability::ballast::{
    AxleLoad, BallastAnalysis, BallastNeed, Combination, StabilityFigures, Tipping, FRONT_AXLE_MIN_SHARE,
    REAR_AXLE_MIN_SHARE,
};
use serde::Serialize;

use crate::text::{f, fo, vec3};
use crate::{Artifact, Table};

/// Schema tag of the document.
pub const SCHEMA: &str = "overturn.ballast.v1";

/// One load of the configuration.
#[derive(Debug, Clone, Serialize)]
pub struct LoadDoc {
    /// Name.
    pub name: String,
    /// `rear_implement`, `front_ballast`, ... or `hitch_load`.
    pub kind: &'static str,
    /// `rear_body`, `front_axle` or `rear_wheels`.
    pub carried_by: &'static str,
    /// Mass, kg (a hitch load's F/g₀).
    pub mass_kg: f64,
    /// CoG without a position chosen, m.
    pub cog_m: [f64; 3],
    /// Named positions and their CoGs, m.
    pub positions_m: BTreeMap<String, [f64; 3]>,
}

/// The stability numbers of a tractor or a combination.
#[derive(Debug, Clone, Serialize)]
pub struct StabilityDoc {
    /// Static falling angle (general method, rigid contacts), slope falling to the right, degrees.
    pub falling_angle_right_deg: Option<f64>,
    /// The same, slope falling to the left, degrees.
    pub falling_angle_left_deg: Option<f64>,
    /// Critical lateral acceleration of a level steady turn to the left (overturn to the right), m/s².
    pub critical_lateral_acceleration_left_turn_m_s2: Option<f64>,
    /// The same turning right, m/s².
    pub critical_lateral_acceleration_right_turn_m_s2: Option<f64>,
    /// Critical pitch rate of backward rollover on level ground, rad/s.
    pub backward_pitch_rate_rad_s: f64,
}

/// A combination's stability numbers less the bare tractor's.
#[derive(Debug, Clone, Serialize)]
pub struct StabilityChangeDoc {
    /// Change of the falling angle to the right, degrees.
    pub falling_angle_right_change_deg: Option<f64>,
    /// Change of the falling angle to the left, degrees.
    pub falling_angle_left_change_deg: Option<f64>,
    /// Change of the critical lateral acceleration turning left, m/s².
    pub critical_lateral_acceleration_left_turn_change_m_s2: Option<f64>,
    /// Change turning right, m/s².
    pub critical_lateral_acceleration_right_turn_change_m_s2: Option<f64>,
    /// Change of the critical backward pitch rate, rad/s.
    pub backward_pitch_rate_change_rad_s: f64,
}

/// One axle.
#[derive(Debug, Clone, Serialize)]
pub struct AxleDoc {
    /// Static load on level ground, kg.
    pub load_kg: f64,
    /// Load over the unladen mass T_L.
    pub share_of_unladen: f64,
    /// Permissible axle load, kg.
    pub permissible_kg: Option<f64>,
    /// `true` above the permissible load.
    pub over_permissible: Option<bool>,
    /// Capacity of the axle's two tyres, kg.
    pub tyre_capacity_kg: Option<f64>,
    /// The speed it is rated at, km/h.
    pub tyre_capacity_speed_km_h: Option<f64>,
    /// `true` above the tyres' capacity.
    pub over_tyre_capacity: Option<bool>,
}

/// The inputs of the operator-manual formulas.
#[derive(Debug, Clone, Serialize)]
pub struct ManualInputsDoc {
    /// T_L: the tractor with its wheel ballast, payload and operator, kg.
    pub unladen_kg: f64,
    /// T_V: its front axle load, kg.
    pub unladen_front_axle_kg: f64,
    /// T_H: its rear axle load, kg.
    pub unladen_rear_axle_kg: f64,
    /// b: wheelbase, m.
    pub wheelbase_m: f64,
    /// G_V: front implements and front ballast, kg.
    pub front_mass_kg: f64,
    /// a: their CoG ahead of the front axle, m.
    pub front_distance_m: f64,
    /// `true` when there is no front mass and a is the front of the envelope.
    pub front_distance_assumed: bool,
    /// G_H: rear implements, rear ballast and hitch loads, kg.
    pub rear_mass_kg: f64,
    /// c + d: their CoG behind the rear axle, m.
    pub rear_distance_m: f64,
    /// `true` when there is no rear mass and c + d is the rear of the envelope.
    pub rear_distance_assumed: bool,
}

/// The ballast rules of one combination.
#[derive(Debug, Clone, Serialize)]
pub struct RulesDoc {
    /// The front axle's minimum share of T_L.
    pub front_axle_min_share: f64,
    /// `true` with a rear mass (the rule is for a rear implement).
    pub front_rule_applies: bool,
    /// `true` when the front axle carries at least its share.
    pub front_rule_met: bool,
    /// The rear axle's minimum share of T_L.
    pub rear_axle_min_share: f64,
    /// `true` with a front mass.
    pub rear_rule_applies: bool,
    /// `true` when the rear axle carries at least its share.
    pub rear_rule_met: bool,
    /// What the minimum front ballast comes to: `needed` (at least G_V,min
    /// at a), `none_needed` (the rule is met without any front mass; G_V,min
    /// is then zero or negative) or `impossible` (a mass at a, at or behind
    /// the rear axle, puts no load on the front axle).
    pub front_ballast_need: &'static str,
    /// The same for the rear ballast at c + d (`impossible`: at or ahead of the front axle).
    pub rear_ballast_need: &'static str,
    /// G_V,min by the manual formula, kg (negative: none needed).
    pub front_ballast_min_manual_kg: f64,
    /// The same by the moment balance of the mass properties, kg.
    pub front_ballast_min_moment_balance_kg: f64,
    /// G_H,min by the manual formula, kg.
    pub rear_ballast_min_manual_kg: f64,
    /// The same by the moment balance, kg.
    pub rear_ballast_min_moment_balance_kg: f64,
    /// Front mass to add at a, kg: max(0, G_V,min − G_V) (0 also where
    /// `front_ballast_need` is `impossible`).
    pub front_ballast_to_add_kg: f64,
    /// Rear mass to add at c + d, kg: max(0, G_H,min − G_H) (0 also where
    /// `rear_ballast_need` is `impossible`).
    pub rear_ballast_to_add_kg: f64,
    /// T_V,act by the manual formula, kg.
    pub front_axle_load_manual_kg: f64,
    /// T_H,act by the manual formula, kg.
    pub rear_axle_load_manual_kg: f64,
    /// G_act, kg.
    pub total_manual_kg: f64,
}

/// One combination of positions.
#[derive(Debug, Clone, Serialize)]
pub struct CombinationDoc {
    /// The loads' positions (load → position).
    pub positions: BTreeMap<String, String>,
    /// Mass of the whole, kg.
    pub mass_kg: f64,
    /// CoG of the whole, m.
    pub cog_m: [f64; 3],
    /// Inertia tensor of the whole about its CoG, kg·m².
    pub inertia_kg_m2: [[f64; 3]; 3],
    /// Permissible total mass, kg.
    pub permissible_total_kg: Option<f64>,
    /// `true` above the permissible total (a result, not an error).
    pub over_permissible_total: Option<bool>,
    /// Front axle.
    pub front_axle: AxleDoc,
    /// Rear axle.
    pub rear_axle: AxleDoc,
    /// The manual formulas' inputs.
    pub manual_inputs: ManualInputsDoc,
    /// The rules and the minimum ballast.
    pub rules: RulesDoc,
    /// `backwards` where the CoG (on an oscillating front axle also the rear
    /// body's) lies at or behind the rear axle, `forwards` where it lies at
    /// or ahead of the front axle: the tractor tips over that axle standing.
    pub tips_over: Option<&'static str>,
    /// Stability; absent where the combination cannot stand on level ground.
    pub stability: Option<StabilityDoc>,
    /// Its change against the bare tractor.
    pub change_against_bare: Option<StabilityChangeDoc>,
    /// Why there are no stability numbers.
    pub not_standing: Option<String>,
}

/// The bare tractor.
#[derive(Debug, Clone, Serialize)]
pub struct BareDoc {
    /// Name.
    pub name: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// CoG, m.
    pub cog_m: [f64; 3],
    /// Stability.
    pub stability: StabilityDoc,
}

/// The `overturn ballast` document.
#[derive(Debug, Clone, Serialize)]
pub struct BallastDoc {
    /// Configuration name (the tractor's for a tractor file with loads).
    pub configuration: String,
    /// The tractor file as the configuration names it.
    pub tractor_file: Option<String>,
    /// Gravity, m/s².
    pub gravity_m_s2: f64,
    /// The loads.
    pub loads: Vec<LoadDoc>,
    /// The bare tractor.
    pub bare: BareDoc,
    /// Every combination of positions.
    pub combinations: Vec<CombinationDoc>,
    /// Defaults and estimates applied.
    pub assumptions: Vec<String>,
}

fn stability_doc(s: &StabilityFigures) -> StabilityDoc {
    StabilityDoc {
        falling_angle_right_deg: s.falling_angle[0].map(f64::to_degrees),
        falling_angle_left_deg: s.falling_angle[1].map(f64::to_degrees),
        critical_lateral_acceleration_left_turn_m_s2: s.critical_lateral_acceleration[0],
        critical_lateral_acceleration_right_turn_m_s2: s.critical_lateral_acceleration[1],
        backward_pitch_rate_rad_s: s.backward_pitch_rate,
    }
}

fn diff(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    Some(a? - b?)
}

fn change_doc(s: &StabilityFigures, bare: &StabilityFigures) -> StabilityChangeDoc {
    StabilityChangeDoc {
        falling_angle_right_change_deg: diff(s.falling_angle[0], bare.falling_angle[0]).map(f64::to_degrees),
        falling_angle_left_change_deg: diff(s.falling_angle[1], bare.falling_angle[1]).map(f64::to_degrees),
        critical_lateral_acceleration_left_turn_change_m_s2: diff(
            s.critical_lateral_acceleration[0],
            bare.critical_lateral_acceleration[0],
        ),
        critical_lateral_acceleration_right_turn_change_m_s2: diff(
            s.critical_lateral_acceleration[1],
            bare.critical_lateral_acceleration[1],
        ),
        backward_pitch_rate_change_rad_s: s.backward_pitch_rate - bare.backward_pitch_rate,
    }
}

fn axle_doc(a: &AxleLoad, unladen: f64) -> AxleDoc {
    AxleDoc {
        load_kg: a.load,
        share_of_unladen: a.load / unladen,
        permissible_kg: a.permissible,
        over_permissible: a.over_permissible(),
        tyre_capacity_kg: a.tyre_capacity,
        tyre_capacity_speed_km_h: a.tyre_capacity_speed.map(|v| v * 3.6),
        over_tyre_capacity: a.over_tyre_capacity(),
    }
}

fn matrix(m: &MassProperties) -> [[f64; 3]; 3] {
    let mut out = [[0.0; 3]; 3];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = m.inertia[(i, j)];
        }
    }
    out
}

/// The mass to add to `have` for a rule, kg (none where none is needed or
/// none can meet it).
fn to_add(n: BallastNeed, have: f64) -> f64 {
    match n {
        BallastNeed::AtLeast(min) => (min - have).max(0.0),
        BallastNeed::NoneNeeded | BallastNeed::Impossible => 0.0,
    }
}

fn need_name(n: BallastNeed) -> &'static str {
    match n {
        BallastNeed::NoneNeeded => "none_needed",
        BallastNeed::AtLeast(_) => "needed",
        BallastNeed::Impossible => "impossible",
    }
}

/// Where the CoG lies beyond an axle: which way the tractor tips standing,
/// and what the other end's ballast rule does about it, in words.
fn tipping(c: &Combination) -> Option<(&'static str, String)> {
    let m = &c.manual;
    let r = &c.results;
    let (way, cog, beyond, end, other, load, at, have, need, share) = match c.tips? {
        Tipping::Backwards { behind, rear_body } => (
            "backwards",
            if rear_body {
                "the rear body's CoG (on the rear wheels and the front axle's pivot)"
            } else {
                "the CoG"
            },
            format!("{behind:.3} m behind the rear axle"),
            "front",
            "behind the rear axle",
            c.front.load,
            format!("a = {:.3} m", m.front_distance),
            m.front_mass,
            r.front_ballast,
            FRONT_AXLE_MIN_SHARE,
        ),
        Tipping::Forwards { ahead } => (
            "forwards",
            "the CoG",
            format!("{ahead:.3} m ahead of the front axle"),
            "rear",
            "ahead of the front axle",
            c.rear.load,
            format!("c+d = {:.3} m", m.rear_distance),
            m.rear_mass,
            r.rear_ballast,
            REAR_AXLE_MIN_SHARE,
        ),
    };
    let cure = match need {
        BallastNeed::AtLeast(min) => format!(
            "the {end} rule asks for {:.1} kg more {end} ballast at {at} ({min:.1} kg of {end} mass in all), which gives the {end} axle {:.0} % of T_L",
            to_add(need, have),
            100.0 * share
        ),
        BallastNeed::NoneNeeded => format!(
            "the {end} mass at {at} takes load off the {end} axle: without it the {end} axle would carry {:.0} % of T_L",
            100.0 * share
        ),
        BallastNeed::Impossible => format!(
            "no {end} ballast at {at} can put load back on the {end} axle: that position lies at or {other}"
        ),
    };
    Some((
        way,
        format!("it tips over {way}: {cog} lies {beyond} (the {end} axle load is {load:.1} kg); {cure}"),
    ))
}

fn combination_doc(c: &Combination, bare: &StabilityFigures) -> CombinationDoc {
    let m = &c.manual;
    let r = &c.results;
    let rules = RulesDoc {
        front_axle_min_share: FRONT_AXLE_MIN_SHARE,
        front_rule_applies: m.rear_mass > 0.0,
        front_rule_met: c.front_share() >= FRONT_AXLE_MIN_SHARE,
        rear_axle_min_share: REAR_AXLE_MIN_SHARE,
        rear_rule_applies: m.front_mass > 0.0,
        rear_rule_met: c.rear_share() >= REAR_AXLE_MIN_SHARE,
        front_ballast_need: need_name(r.front_ballast),
        rear_ballast_need: need_name(r.rear_ballast),
        front_ballast_min_manual_kg: r.front_ballast_min,
        front_ballast_min_moment_balance_kg: c.balance.front_ballast_min,
        rear_ballast_min_manual_kg: r.rear_ballast_min,
        rear_ballast_min_moment_balance_kg: c.balance.rear_ballast_min,
        front_ballast_to_add_kg: to_add(r.front_ballast, m.front_mass),
        rear_ballast_to_add_kg: to_add(r.rear_ballast, m.rear_mass),
        front_axle_load_manual_kg: r.front_axle_load,
        rear_axle_load_manual_kg: r.rear_axle_load,
        total_manual_kg: r.total,
    };
    let tips = tipping(c);
    let (stability, change, not_standing) = match (&c.stability, &tips) {
        (Ok(s), _) => (Some(stability_doc(s)), Some(change_doc(s, bare)), None),
        (Err(e), Some((_, why))) => (None, None, Some(format!("{why}. {e}"))),
        (Err(e), None) => (None, None, Some(e.clone())),
    };
    CombinationDoc {
        positions: c.positions.clone(),
        mass_kg: c.mass.mass,
        cog_m: c.mass.cog.into(),
        inertia_kg_m2: matrix(&c.mass),
        permissible_total_kg: c.permissible_total,
        over_permissible_total: c.over_permissible_total(),
        front_axle: axle_doc(&c.front, m.unladen),
        rear_axle: axle_doc(&c.rear, m.unladen),
        manual_inputs: ManualInputsDoc {
            unladen_kg: m.unladen,
            unladen_front_axle_kg: m.unladen_front,
            unladen_rear_axle_kg: m.unladen_rear,
            wheelbase_m: m.wheelbase,
            front_mass_kg: m.front_mass,
            front_distance_m: m.front_distance,
            front_distance_assumed: m.front_distance_assumed,
            rear_mass_kg: m.rear_mass,
            rear_distance_m: m.rear_distance,
            rear_distance_assumed: m.rear_distance_assumed,
        },
        rules,
        tips_over: tips.map(|t| t.0),
        stability,
        change_against_bare: change,
        not_standing,
    }
}

/// Build the document.
pub fn document(conf: &Configuration, a: &BallastAnalysis) -> BallastDoc {
    let mut loads: Vec<LoadDoc> = conf
        .loads
        .iter()
        .map(|l| LoadDoc {
            name: l.name.clone(),
            kind: l.kind.name(),
            carried_by: l.carrier.name(),
            mass_kg: l.mass,
            cog_m: l.cog.into(),
            positions_m: l.positions.iter().map(|(n, p)| (n.clone(), (*p).into())).collect(),
        })
        .collect();
    loads.extend(conf.hitch_loads.iter().map(|h| LoadDoc {
        name: h.name.clone(),
        kind: "hitch_load",
        carried_by: "rear_body",
        mass_kg: h.force / overturn_model::STANDARD_GRAVITY,
        cog_m: h.point.into(),
        positions_m: BTreeMap::new(),
    }));
    let mut assumptions = conf.bare.assumptions.clone();
    assumptions.push(
        "axle loads are static on level ground from the CoG's x (F = m x_G / wheelbase); T_L is the tractor with its wheel ballast, payload and operator loads, G_V the front implements and ballast, G_H the rear implements, ballast and hitch loads".into(),
    );
    if let Some(c) = a.combinations.first() {
        if c.manual.front_distance_assumed {
            assumptions.push(format!(
                "no front implement or ballast: the minimum front ballast is placed at the front of the envelope, a = {:.4} m ahead of the front axle",
                c.manual.front_distance
            ));
        }
        if c.manual.rear_distance_assumed {
            assumptions.push(format!(
                "no rear implement, ballast or hitch load: the minimum rear ballast is placed at the rear of the envelope, c + d = {:.4} m behind the rear axle",
                c.manual.rear_distance
            ));
        }
    }
    BallastDoc {
        configuration: conf.name.clone().unwrap_or_else(|| conf.bare.name.clone()),
        tractor_file: conf.tractor_file.clone(),
        gravity_m_s2: a.options.gravity,
        loads,
        bare: BareDoc {
            name: conf.bare.name.clone(),
            mass_kg: a.bare_mass.mass,
            cog_m: a.bare_mass.cog.into(),
            stability: stability_doc(&a.bare),
        },
        combinations: a.combinations.iter().map(|c| combination_doc(c, &a.bare)).collect(),
        assumptions,
    }
}

fn positions_text(p: &BTreeMap<String, String>) -> String {
    if p.is_empty() {
        "file positions".into()
    } else {
        p.iter().map(|(l, q)| format!("{l}={q}")).collect::<Vec<_>>().join(", ")
    }
}

fn flag(v: Option<bool>) -> &'static str {
    match v {
        Some(true) => "EXCEEDED",
        Some(false) => "ok",
        None => "—",
    }
}

/// A rule's minimum ballast in words; `kg`: the manual formula's minimum,
/// the moment balance's and the mass to add. A minimum of zero or below is
/// no ballast, not a negative mass.
fn ballast_text(end: End, need: &str, at: &str, kg: [f64; 3]) -> String {
    let name = end.name();
    match need {
        "none_needed" => format!("no {name} ballast needed (the rule is met without any {name} mass)"),
        "impossible" => format!(
            "no {name} ballast at {at} can meet the rule: that position lies at or {} and puts no load on the {name} axle",
            match end {
                End::Front => "behind the rear axle",
                End::Rear => "ahead of the front axle",
            }
        ),
        _ => format!(
            "minimum {name} ballast {} kg at {at} (moment balance {} kg), add {} kg",
            f(kg[0], 1),
            f(kg[1], 1),
            f(kg[2], 1)
        ),
    }
}

/// One end of the tractor, for the rows that read alike at both.
#[derive(Clone, Copy, PartialEq)]
enum End {
    Front,
    Rear,
}

impl End {
    fn name(self) -> &'static str {
        match self {
            End::Front => "front",
            End::Rear => "rear",
        }
    }

    /// The way the tractor tips when this end's axle lifts (`tips_over`).
    fn lifted_by(self) -> &'static str {
        match self {
            End::Front => "backwards",
            End::Rear => "forwards",
        }
    }
}

/// An axle's load and limits. Where the combination tips over the other
/// axle, this one is lifted (its load negative, or a pivoting axle raised
/// with the rear body): no limit is met or exceeded, and the row says so
/// instead of "ok".
fn axle_row(c: &CombinationDoc, end: End) -> String {
    let a = match end {
        End::Front => &c.front_axle,
        End::Rear => &c.rear_axle,
    };
    let limits = if c.tips_over == Some(end.lifted_by()) {
        format!(
            ": LIFTED, it tips over {} (permissible {} kg, tyres {} kg)",
            end.lifted_by(),
            fo(a.permissible_kg, 0),
            fo(a.tyre_capacity_kg, 0)
        )
    } else {
        format!(
            "; permissible {} kg: {}; tyres {} kg: {}",
            fo(a.permissible_kg, 0),
            flag(a.over_permissible),
            fo(a.tyre_capacity_kg, 0),
            flag(a.over_tyre_capacity)
        )
    };
    format!(
        "    {:<5} axle {} kg ({} % of T_L){limits}\n",
        end.name(),
        f(a.load_kg, 1),
        f(100.0 * a.share_of_unladen, 1)
    )
}

/// An axle's minimum share of T_L, whether it is met, and the ballast at the
/// end's position that the rule asks for.
fn rule_row(c: &CombinationDoc, end: End) -> String {
    let r = &c.rules;
    let m = &c.manual_inputs;
    let (share, met, applies, need, at, kg, other) = match end {
        End::Front => (
            r.front_axle_min_share,
            r.front_rule_met,
            r.front_rule_applies,
            r.front_ballast_need,
            format!("a = {} m", f(m.front_distance_m, 3)),
            [
                r.front_ballast_min_manual_kg,
                r.front_ballast_min_moment_balance_kg,
                r.front_ballast_to_add_kg,
            ],
            End::Rear,
        ),
        End::Rear => (
            r.rear_axle_min_share,
            r.rear_rule_met,
            r.rear_rule_applies,
            r.rear_ballast_need,
            format!("c+d = {} m", f(m.rear_distance_m, 3)),
            [
                r.rear_ballast_min_manual_kg,
                r.rear_ballast_min_moment_balance_kg,
                r.rear_ballast_to_add_kg,
            ],
            End::Front,
        ),
    };
    format!(
        "    {:<5} ≥ {} % of T_L: {}{}; {}\n",
        end.name(),
        f(100.0 * share, 0),
        if met { "met" } else { "NOT MET" },
        if applies {
            String::new()
        } else {
            format!(" (no {} implement)", other.name())
        },
        ballast_text(end, need, &at, kg)
    )
}

/// Text for people.
pub fn text(d: &BallastDoc) -> String {
    let mut s = String::new();
    s += &format!("{}: ballast and axle loads\n", d.configuration);
    for l in &d.loads {
        s += &format!(
            "  load {:<14} {:<16} {} kg on the {} at {} m",
            l.name,
            l.kind,
            f(l.mass_kg, 1),
            l.carried_by.replace('_', " "),
            vec3(&l.cog_m, 3)
        );
        for (n, p) in &l.positions_m {
            s += &format!("; {n} {}", vec3(p, 3));
        }
        s += "\n";
    }
    let b = &d.bare.stability;
    s += &format!(
        "  bare tractor        {} kg at {} m; falling angle right {} / left {} deg; a_crit left turn {} / right turn {} m/s²; pitch rate {} rad/s\n",
        f(d.bare.mass_kg, 1),
        vec3(&d.bare.cog_m, 4),
        fo(b.falling_angle_right_deg, 2),
        fo(b.falling_angle_left_deg, 2),
        fo(b.critical_lateral_acceleration_left_turn_m_s2, 3),
        fo(b.critical_lateral_acceleration_right_turn_m_s2, 3),
        f(b.backward_pitch_rate_rad_s, 3)
    );
    for c in &d.combinations {
        s += &format!("\n  {}\n", positions_text(&c.positions));
        s += &format!(
            "    mass {} kg at {} m (permissible total {} kg: {})\n",
            f(c.mass_kg, 1),
            vec3(&c.cog_m, 4),
            fo(c.permissible_total_kg, 0),
            flag(c.over_permissible_total)
        );
        s += &axle_row(c, End::Front);
        s += &axle_row(c, End::Rear);
        s += &rule_row(c, End::Front);
        s += &rule_row(c, End::Rear);
        match (&c.stability, &c.change_against_bare) {
            (Some(st), Some(ch)) => {
                s += &format!(
                    "    falling angle right {} (change {}) / left {} (change {}) deg\n",
                    fo(st.falling_angle_right_deg, 2),
                    fo(ch.falling_angle_right_change_deg, 2),
                    fo(st.falling_angle_left_deg, 2),
                    fo(ch.falling_angle_left_change_deg, 2),
                );
                s += &format!(
                    "    a_crit left turn {} / right turn {} m/s² (change {} / {}); pitch rate {} rad/s (change {})\n",
                    fo(st.critical_lateral_acceleration_left_turn_m_s2, 3),
                    fo(st.critical_lateral_acceleration_right_turn_m_s2, 3),
                    fo(ch.critical_lateral_acceleration_left_turn_change_m_s2, 3),
                    fo(ch.critical_lateral_acceleration_right_turn_change_m_s2, 3),
                    f(st.backward_pitch_rate_rad_s, 3),
                    f(ch.backward_pitch_rate_change_rad_s, 3)
                );
            }
            _ => {
                s += &format!(
                    "    cannot stand on level ground: {}\n",
                    c.not_standing.as_deref().unwrap_or("")
                );
            }
        }
    }
    s += "\n";
    for a in &d.assumptions {
        s += &format!("  assumption: {a}\n");
    }
    s
}

/// A minimum ballast in the CSV: 0 where none is needed, empty where none
/// can meet the rule.
fn csv_minimum(need: &str, kg: f64) -> f64 {
    match need {
        "none_needed" => 0.0,
        "impossible" => f64::NAN,
        _ => kg,
    }
}

/// `--out` files: one row per combination.
pub fn artifacts(d: &BallastDoc) -> Vec<Artifact> {
    let mut t = Table::new(&[
        "combination",
        "mass_kg",
        "cog_x_m",
        "cog_z_m",
        "front_axle_kg",
        "rear_axle_kg",
        "front_ballast_min_kg",
        "rear_ballast_min_kg",
        "falling_angle_right_deg",
        "falling_angle_left_deg",
        "critical_lateral_acceleration_left_turn_m_s2",
        "critical_lateral_acceleration_right_turn_m_s2",
        "backward_pitch_rate_rad_s",
    ]);
    for (i, c) in d.combinations.iter().enumerate() {
        let st = c.stability.as_ref();
        let o = |v: Option<f64>| v.unwrap_or(f64::NAN);
        t.push(vec![
            i as f64,
            c.mass_kg,
            c.cog_m[0],
            c.cog_m[2],
            c.front_axle.load_kg,
            c.rear_axle.load_kg,
            csv_minimum(c.rules.front_ballast_need, c.rules.front_ballast_min_manual_kg),
            csv_minimum(c.rules.rear_ballast_need, c.rules.rear_ballast_min_manual_kg),
            o(st.and_then(|s| s.falling_angle_right_deg)),
            o(st.and_then(|s| s.falling_angle_left_deg)),
            o(st.and_then(|s| s.critical_lateral_acceleration_left_turn_m_s2)),
            o(st.and_then(|s| s.critical_lateral_acceleration_right_turn_m_s2)),
            o(st.map(|s| s.backward_pitch_rate_rad_s)),
        ]);
    }
    vec![Artifact::new("ballast/combinations.csv", t.to_csv())]
}
