//! The headline numbers of a report and the standards they are read against.

use serde::Serialize;

use super::{non_continuous_rolling_slope_deg, not_run_sentence, AnalysisDoc, Dossier, OECD_TILT_TABLE_DEG};
use crate::impact::ImpactDoc;
use crate::statics::StaticDoc;
use crate::text::sig;
use overturn_model::tractor::fmt_num;
use overturn_model::Froude;

/// A value per side the tractor falls to.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SidesDoc {
    /// Falling to the right.
    pub right: Option<f64>,
    /// Falling to the left.
    pub left: Option<f64>,
}

/// A value per direction of a turn. Named apart from [`SidesDoc`]: a left turn
/// overturns the tractor to the right, so `right` alone would read both ways.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct TurnsDoc {
    /// Turning left (overturning to the right).
    pub left_turn: Option<f64>,
    /// Turning right (overturning to the left).
    pub right_turn: Option<f64>,
}

impl SidesDoc {
    fn least(&self) -> Option<f64> {
        match (self.right, self.left) {
            (Some(r), Some(l)) => Some(r.min(l)),
            (r, l) => r.or(l),
        }
    }
}

/// How the tilt-table test ended on the sides that did not overturn.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct TiltEndDoc {
    /// The tractor slid down the table, degrees.
    pub sliding: SidesDoc,
    /// The test stopped after increments in a row that did not settle, degrees.
    pub stopped_unsettled: SidesDoc,
    /// The tractor tipped over to the upslope side, degrees (0: it does not
    /// stand on the level table).
    pub fell_upslope: SidesDoc,
}

impl TiltEndDoc {
    fn of(t: &crate::tilt::TiltDoc) -> Self {
        fn not_over(s: &Option<crate::tilt::TiltSideDoc>) -> Option<&crate::tilt::TiltSideDoc> {
            s.as_ref().filter(|s| s.overturn_deg.is_none())
        }
        let [r, l] = [not_over(&t.sides.right), not_over(&t.sides.left)];
        TiltEndDoc {
            sliding: SidesDoc {
                right: r.and_then(|s| s.sliding_deg),
                left: l.and_then(|s| s.sliding_deg),
            },
            stopped_unsettled: SidesDoc {
                right: r.and_then(|s| s.stopped_unsettled_deg),
                left: l.and_then(|s| s.stopped_unsettled_deg),
            },
            fell_upslope: SidesDoc {
                right: r.and_then(|s| s.fell_upslope_deg),
                left: l.and_then(|s| s.fell_upslope_deg),
            },
        }
    }

    /// Per side, why there is no overturn angle, when the test did not end standing.
    fn side(&self, right: bool) -> Option<String> {
        let pick = |s: &SidesDoc| if right { s.right } else { s.left };
        match (
            pick(&self.sliding),
            pick(&self.stopped_unsettled),
            pick(&self.fell_upslope),
        ) {
            (Some(a), _, _) => Some(format!("slid at {a:.1}°")),
            (None, Some(a), _) => Some(format!("unsettled at {a:.1}°")),
            (None, None, Some(a)) => Some(format!("fell uphill at {a:.1}°")),
            (None, None, None) => None,
        }
    }
}

/// The ROPS energy of one roll-plane scenario.
#[derive(Debug, Clone, Serialize)]
pub struct RopsDoc {
    /// The entry id.
    pub id: String,
    /// The scenario.
    pub scenario: String,
    /// Energy absorbed by the ROPS, J.
    pub rops_energy_j: f64,
    /// Over the OECD Code 4 side-load energy 1.75·M J.
    pub over_oecd_side_load_energy: f64,
    /// Whether the roll stops after the first ROPS impact.
    pub stops_after_first_rops_impact: Option<bool>,
    /// Half-rolls.
    pub half_rolls: u32,
}

/// The headline numbers (None: the analysis was skipped or found no value).
#[derive(Debug, Clone, Serialize)]
pub struct HeadlineDoc {
    /// Total mass, kg.
    pub mass_kg: f64,
    /// Static falling angle (general method), rigid tyres, degrees.
    pub falling_angle_rigid_deg: Option<SidesDoc>,
    /// Static falling angle with tyre (track) compliance, degrees.
    pub falling_angle_compliant_deg: Option<SidesDoc>,
    /// Overturn angle of the simulated tilt-table test, degrees.
    pub tilt_table_overturn_deg: Option<SidesDoc>,
    /// Where the tilt-table test ended without an overturn: the table angle
    /// at which the tractor slid, or at which it stopped unsettled, degrees
    /// (null for a side that overturned or stood at the largest angle).
    pub tilt_table_ended_without_overturn_deg: Option<TiltEndDoc>,
    /// Heading of the least critical slope, degrees (0: contour, slope falling to the right; 90: facing uphill).
    pub least_stable_heading_deg: Option<f64>,
    /// The critical slope at that heading, degrees.
    pub least_stable_heading_critical_slope_deg: Option<f64>,
    /// Critical lateral acceleration of a level turn, m/s² (left and right turns).
    pub critical_lateral_accel_m_s2: Option<TurnsDoc>,
    /// The radius of the CoG's circle the critical speed is given at, m.
    pub min_turning_radius_m: Option<f64>,
    /// Where that radius comes from (with no radius: why, where the drive test ran).
    pub min_turning_radius_source: Option<String>,
    /// Critical speed at that radius, km/h (left and right turns).
    pub critical_speed_at_min_turning_radius_km_h: Option<TurnsDoc>,
    /// Critical pitch rate for backward rollover on level ground, degrees per second.
    pub critical_pitch_rate_deg_s: Option<f64>,
    /// The OECD Code 4 side-load energy 1.75·M, J; for a 1:n scale model
    /// the full-size tractor's demand ÷ n⁴ (1.75·M/n).
    pub oecd_side_load_energy_j: f64,
    /// Scale denominator n of a 1:n scale model (`[scale_model] ratio`): the
    /// impact presets are the full-size scenarios Froude-scaled (null: full size).
    pub model_scale: Option<f64>,
    /// The 3 m bank fall.
    pub bank_3m: Option<RopsDoc>,
    /// The roll down the 1:1.5 slope.
    pub slope_1_in_1_5: Option<RopsDoc>,
}

/// A summary row: a headline number, read against a standard's figure where there is one.
#[derive(Debug, Clone, Serialize)]
pub struct StandardDoc {
    /// What it is.
    pub quantity: String,
    /// The value as shown (units included).
    pub value: String,
    /// The entry that computed it.
    pub source: String,
    /// The standard and its figure, as context (None: no standard applies).
    pub standard: Option<String>,
    /// The value read against that figure, in words.
    pub verdict: String,
    /// Whether the value is on the safe side of that figure.
    pub within: Option<bool>,
}

fn sides_of(s: &StaticDoc) -> SidesDoc {
    SidesDoc {
        right: s.sides.right.general.overturn_deg,
        left: s.sides.left.general.overturn_deg,
    }
}

fn rops(id: &str, i: &ImpactDoc) -> RopsDoc {
    RopsDoc {
        id: id.into(),
        scenario: i.scenario.clone(),
        rops_energy_j: i.rops_energy_j,
        over_oecd_side_load_energy: i.rops_energy_over_oecd_side_load_energy,
        stops_after_first_rops_impact: i.stops_after_first_rops_impact,
        half_rolls: i.half_rolls,
    }
}

pub(crate) fn headline(d: &Dossier<'_>) -> HeadlineDoc {
    let doc = |id: &str| d.entry(id).and_then(|e| e.doc());
    let statics = match doc("static") {
        Some(AnalysisDoc::Static(s)) => Some(s.as_ref()),
        _ => None,
    };
    let least = statics.and_then(|s| {
        s.by_heading
            .iter()
            .filter_map(|h| h.critical_slope_deg.map(|c| (h.heading_deg, c)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
    });
    let turn = match doc("turn") {
        Some(AnalysisDoc::Turn(t)) => Some(t.as_ref()),
        _ => None,
    };
    HeadlineDoc {
        mass_kg: d.tractor.mass,
        falling_angle_rigid_deg: statics.map(sides_of),
        falling_angle_compliant_deg: match doc("static_compliance") {
            Some(AnalysisDoc::Static(s)) => Some(sides_of(s)),
            _ => None,
        },
        tilt_table_overturn_deg: match doc("tilt") {
            Some(AnalysisDoc::Tilt(t)) => Some(SidesDoc {
                right: t.sides.right.as_ref().and_then(|s| s.overturn_deg),
                left: t.sides.left.as_ref().and_then(|s| s.overturn_deg),
            }),
            _ => None,
        },
        tilt_table_ended_without_overturn_deg: match doc("tilt") {
            Some(AnalysisDoc::Tilt(t)) => Some(TiltEndDoc::of(t)),
            _ => None,
        },
        least_stable_heading_deg: least.map(|l| l.0),
        least_stable_heading_critical_slope_deg: least.map(|l| l.1),
        critical_lateral_accel_m_s2: turn.map(|t| TurnsDoc {
            left_turn: t.directions.left.critical_lateral_accel_m_s2,
            right_turn: t.directions.right.critical_lateral_accel_m_s2,
        }),
        min_turning_radius_m: d.turn_radius.as_ref().map(|r| r.radius_m),
        min_turning_radius_source: match &d.turn_radius {
            Some(r) => Some(r.source.clone()),
            // The drive test ran and gave no circle: say so, not that it did not run.
            None if d.entries.iter().any(|e| matches!(e.doc(), Some(AnalysisDoc::Drive(_)))) => Some(
                "none: the drive test ran but found no circle of the CoG (it turned on the spot, or too little arc; see its entry)"
                    .into(),
            ),
            None => None,
        },
        critical_speed_at_min_turning_radius_km_h: turn.filter(|t| t.radius_m.is_some()).map(|t| TurnsDoc {
            left_turn: t.directions.left.critical_speed_km_h,
            right_turn: t.directions.right.critical_speed_km_h,
        }),
        critical_pitch_rate_deg_s: match doc("backward") {
            Some(AnalysisDoc::Backward(b)) => Some(b.critical_pitch_rate_deg_s),
            _ => None,
        },
        oecd_side_load_energy_j: crate::impact::oecd_side_energy_of(d.tractor.mass, d.tractor.model_scale),
        model_scale: d.tractor.model_scale,
        bank_3m: match doc(super::BANK_ID) {
            Some(AnalysisDoc::Impact(i)) => Some(rops(super::BANK_ID, i)),
            _ => None,
        },
        slope_1_in_1_5: match doc(super::SLOPE_ID) {
            Some(AnalysisDoc::Impact(i)) => Some(rops(super::SLOPE_ID, i)),
            _ => None,
        },
    }
}

fn deg(v: Option<f64>) -> String {
    v.map_or("—".into(), |v| format!("{v:.1}°"))
}

fn sides(s: &SidesDoc, f: impl Fn(Option<f64>) -> String) -> String {
    format!("{} right, {} left", f(s.right), f(s.left))
}

/// The tilt row where a side slid or stopped unsettled: that side has no
/// overturn angle, and is not "stable up to the largest angle searched".
fn tilt_ended_otherwise_row(q: &str, s: &SidesDoc, end: &TiltEndDoc, tilt_std: &str) -> StandardDoc {
    // A side that did overturn is still held to the standard: below it,
    // the row fails whatever the other side did.
    let side = |right: bool, v: Option<f64>| end.side(right).unwrap_or_else(|| deg(v));
    let below: Vec<String> = [(true, "right", s.right), (false, "left", s.left)]
        .into_iter()
        .filter_map(|(right, name, v)| match (end.side(right), v) {
            (None, Some(a)) if a < OECD_TILT_TABLE_DEG => Some(format!(
                "{:.1}° below {OECD_TILT_TABLE_DEG:.0}° to the {name}",
                OECD_TILT_TABLE_DEG - a
            )),
            _ => None,
        })
        .collect();
    let otherwise = "no overturn angle where the test ended otherwise: the tractor slid on the table, stopped settling, or tipped over to the upslope side (see the tilt entry)";
    StandardDoc {
        quantity: q.into(),
        value: format!("{} right, {} left", side(true, s.right), side(false, s.left)),
        source: "tilt".into(),
        standard: Some(tilt_std.into()),
        verdict: if below.is_empty() {
            otherwise.into()
        } else {
            format!(
                "{}; the other side has no overturn angle: the tractor slid on the table, stopped settling, or tipped over to the upslope side (see the tilt entry)",
                below.join(", ")
            )
        },
        within: if below.is_empty() { None } else { Some(false) },
    }
}

/// The summary rows, in the page's order. `not_run`: for an entry id without
/// a result, the words that say why ([`super::Entry::not_run`]).
pub(crate) fn standards(h: &HeadlineDoc, not_run: &dyn Fn(&str) -> Option<String>) -> Vec<StandardDoc> {
    let mut out = Vec::new();
    let tilt_std = format!("OECD Codes 6/7: lateral stability {OECD_TILT_TABLE_DEG:.0}° on the tilt table");
    let angle_row = |quantity: &str, source: &str, s: &SidesDoc| {
        let least = s.least();
        StandardDoc {
            quantity: quantity.into(),
            value: sides(s, deg),
            source: source.into(),
            standard: Some(tilt_std.clone()),
            verdict: match least {
                Some(a) if a >= OECD_TILT_TABLE_DEG => format!("both sides at or above {OECD_TILT_TABLE_DEG:.0}°"),
                Some(a) => format!("{:.1}° below {OECD_TILT_TABLE_DEG:.0}°", OECD_TILT_TABLE_DEG - a),
                None => "stable up to the largest angle searched".into(),
            },
            within: Some(least.is_none_or(|a| a >= OECD_TILT_TABLE_DEG)),
        }
    };
    let missing = |quantity: &str, source: &str| StandardDoc {
        quantity: quantity.into(),
        value: "not computed".into(),
        source: source.into(),
        standard: None,
        verdict: not_run(source).unwrap_or_else(|| "the analysis did not run (see its entry)".into()),
        within: None,
    };
    let q = "static falling angle, rigid tyres (general method)";
    out.push(match &h.falling_angle_rigid_deg {
        Some(s) => angle_row(q, "static", s),
        None => missing(q, "static"),
    });
    let q = "static falling angle with tyre compliance";
    out.push(match &h.falling_angle_compliant_deg {
        Some(s) => angle_row(q, "static_compliance", s),
        None => missing(q, "static_compliance"),
    });
    let q = "tilt-table test, simulated in 3D: overturn angle";
    out.push(
        match (&h.tilt_table_overturn_deg, &h.tilt_table_ended_without_overturn_deg) {
            (Some(s), Some(end)) if end.side(true).is_some() || end.side(false).is_some() => {
                tilt_ended_otherwise_row(q, s, end, &tilt_std)
            }
            (Some(s), _) => angle_row(q, "tilt", s),
            (None, _) => missing(q, "tilt"),
        },
    );
    let q = "least stable heading on a slope";
    out.push(
        match (h.least_stable_heading_deg, h.least_stable_heading_critical_slope_deg) {
            (Some(hd), Some(c)) => StandardDoc {
                quantity: q.into(),
                value: format!("{hd:.0}°: critical slope {c:.1}°"),
                source: "static".into(),
                standard: None,
                verdict: "heading 0°: along the contour, slope falling to the right; 90°: facing uphill".into(),
                within: None,
            },
            _ => missing(q, "static"),
        },
    );
    let q = "critical lateral acceleration, level turn";
    out.push(match &h.critical_lateral_accel_m_s2 {
        Some(s) => StandardDoc {
            quantity: q.into(),
            value: format!(
                "{} left turn, {} right turn",
                s.left_turn.map_or("—".into(), |a| format!(
                    "{:.2} g",
                    a / overturn_model::STANDARD_GRAVITY
                )),
                s.right_turn.map_or("—".into(), |a| format!(
                    "{:.2} g",
                    a / overturn_model::STANDARD_GRAVITY
                ))
            ),
            source: "turn".into(),
            standard: None,
            verdict: "the steady-state limit; transients (the handling scenarios) reach it earlier".into(),
            within: None,
        },
        None => missing(q, "turn"),
    });
    let q = "critical speed at the minimum turning radius";
    out.push(
        match (&h.critical_speed_at_min_turning_radius_km_h, h.min_turning_radius_m) {
            (Some(s), Some(r)) => StandardDoc {
                quantity: q.into(),
                value: format!(
                    "{} left turn, {} right turn (R = {} m){}",
                    s.left_turn.map_or("—".into(), |v| format!("{v:.1} km/h")),
                    s.right_turn.map_or("—".into(), |v| format!("{v:.1} km/h")),
                    sig(r, 3),
                    match (h.model_scale.map(Froude::new), s.left_turn.or(s.right_turn)) {
                        // Froude similarity (docs/methods.md §7).
                        (Some(f), Some(_)) => format!(
                            "; at full size {} left, {} right (R = {} m)",
                            s.left_turn
                                .map_or("—".into(), |v| format!("{:.1} km/h", f.full_size_speed(v))),
                            s.right_turn
                                .map_or("—".into(), |v| format!("{:.1} km/h", f.full_size_speed(v))),
                            sig(f.full_size_length(r), 3)
                        ),
                        _ => String::new(),
                    }
                ),
                source: "turn".into(),
                standard: None,
                verdict: h.min_turning_radius_source.clone().unwrap_or_default(),
                within: None,
            },
            (_, None) if h.critical_lateral_accel_m_s2.is_some() => StandardDoc {
                quantity: q.into(),
                value: "not computed".into(),
                source: "turn".into(),
                standard: None,
                verdict: match &h.min_turning_radius_source {
                    Some(why) => format!("no minimum turning radius: {}", why.trim_start_matches("none: ")),
                    None => match not_run("drive") {
                        Some(why) => format!(
                            "no minimum turning radius: {}",
                            not_run_sentence("the drive test", &why)
                        ),
                        None => "no minimum turning radius: the drive test did not run (see its entry)".into(),
                    },
                },
                within: None,
            },
            _ => missing(q, "turn"),
        },
    );
    let q = "critical pitch rate, backward rollover (level)";
    out.push(match h.critical_pitch_rate_deg_s {
        Some(r) => StandardDoc {
            quantity: q.into(),
            value: match h.model_scale {
                Some(n) => format!("{r:.1}°/s ({:.1}°/s at full size)", Froude::new(n).full_size_rate(r)),
                None => format!("{r:.1}°/s"),
            },
            source: "backward".into(),
            standard: None,
            verdict: "a sudden clutch engagement faster than this rolls the tractor over backwards".into(),
            within: None,
        },
        None => missing(q, "backward"),
    });
    rops_energy_rows(h, &missing, &mut out);
    let q = "roll stops after the first ROPS impact on the 1:1.5 slope";
    let ncr = format!(
        "non-continuous-rolling test: a 1:1.5 slope ({:.1}°), the roll must stop after the first ROPS impact",
        non_continuous_rolling_slope_deg()
    );
    out.push(match &h.slope_1_in_1_5 {
        Some(r) => StandardDoc {
            quantity: q.into(),
            value: match r.stops_after_first_rops_impact {
                Some(true) => "yes".into(),
                Some(false) => "no".into(),
                None => "no ROPS impact".into(),
            },
            source: super::SLOPE_ID.into(),
            standard: Some(ncr),
            verdict: format!("{} half-roll{}", r.half_rolls, if r.half_rolls == 1 { "" } else { "s" }),
            within: r.stops_after_first_rops_impact.or(Some(true)),
        },
        None => missing(q, super::SLOPE_ID),
    });
    out
}

/// The rows of the ROPS energies of the bank fall and the slope roll against
/// OECD Code 4 (for a scale model, at its scale and at full size).
fn rops_energy_rows(h: &HeadlineDoc, missing: &dyn Fn(&str, &str) -> StandardDoc, out: &mut Vec<StandardDoc>) {
    let oecd = h.oecd_side_load_energy_j;
    let froude = h.model_scale.map(Froude::new);
    let (code4, at_scale) = match h.model_scale {
        None => (
            format!("OECD Code 4: ROPS side-load energy 1.75·M = {} J", sig(oecd, 3)),
            String::new(),
        ),
        Some(n) => (
            format!(
                "OECD Code 4: ROPS side-load energy 1.75·M of the full-size tractor, ÷ n⁴ at 1:{0} = {1} J",
                fmt_num(n),
                sig(oecd, 3)
            ),
            format!(" (Froude-scaled to 1:{})", fmt_num(n)),
        ),
    };
    for (q, r, id) in [
        (
            format!("ROPS energy, fall off a 3 m bank{at_scale}"),
            &h.bank_3m,
            super::BANK_ID,
        ),
        (
            format!("ROPS energy, roll down a 1:1.5 slope{at_scale}"),
            &h.slope_1_in_1_5,
            super::SLOPE_ID,
        ),
    ] {
        out.push(match r {
            Some(r) => StandardDoc {
                quantity: q.clone(),
                value: match froude {
                    Some(f) => format!(
                        "{} J ({} kJ at full size)",
                        sig(r.rops_energy_j, 3),
                        sig(f.full_size_energy(r.rops_energy_j) / 1000.0, 3)
                    ),
                    None => format!("{} J", sig(r.rops_energy_j, 3)),
                },
                source: id.into(),
                standard: Some(code4.clone()),
                verdict: if r.over_oecd_side_load_energy <= 1.0 {
                    format!(
                        "{:.0} % of the test energy: within what the test demands",
                        100.0 * r.over_oecd_side_load_energy
                    )
                } else {
                    format!(
                        "{:.2} × the test energy: beyond what the test demands",
                        r.over_oecd_side_load_energy
                    )
                },
                within: Some(r.over_oecd_side_load_energy <= 1.0),
            },
            None => missing(&q, id),
        });
    }
}
