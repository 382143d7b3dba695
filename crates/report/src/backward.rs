//! `overturn backward`: critical pitch rate, static rear overturn, front-axle unloading.

use overturn_model::Tractor;
use overturn_stability::backward::BackwardAnalysis;
use serde::Serialize;

use crate::text::{f, fo};
use crate::{Artifact, LinePlot, Series, Table};

/// Schema tag of the document.
pub const SCHEMA: &str = "overturn.backward.v1";

/// The pitching body.
#[derive(Debug, Clone, Serialize)]
pub struct BodyDoc {
    /// Mass of the body including the front wheels, kg.
    pub mass_kg: f64,
    /// Distance from the rear wheel centre to its CoG, m.
    pub h1c_m: f64,
    /// Angle of that line above the x axis, degrees.
    pub theta1c_deg: f64,
    /// Pitch inertia about its CoG, kg·m².
    pub iyy_kg_m2: f64,
    /// Whether the inertia is an estimate.
    pub inertia_estimated: bool,
    /// Whether the body's inertia was floored (5 % of the tractor's) because the
    /// rear wheels' share exceeded the given inertia.
    pub inertia_floored: bool,
    /// Pitch centre (rear axle) height, m.
    pub axle_height_m: f64,
}

/// The `overturn backward` document.
#[derive(Debug, Clone, Serialize)]
pub struct BackwardDoc {
    /// Tractor name.
    pub tractor: String,
    /// Slope for the pitch rate (facing uphill), degrees.
    pub slope_deg: f64,
    /// Initial pitch of the body, degrees.
    pub pitch_deg: f64,
    /// Critical pitch rate at that slope and pitch, rad/s.
    pub critical_pitch_rate_rad_s: f64,
    /// The same in deg/s.
    pub critical_pitch_rate_deg_s: f64,
    /// Slope at which the unpitched body balances over the rear axle, degrees.
    pub balance_slope_deg: f64,
    /// Static rear overturn (tipping over the rear contacts), facing uphill, degrees.
    pub static_rear_overturn_deg: Option<f64>,
    /// The pitching body.
    pub body: BodyDoc,
    /// Front axle load on level ground, N.
    pub front_axle_load_n: f64,
    /// Forward acceleration that unloads the front axle, m/s².
    pub front_unloading_accel_m_s2: f64,
    /// Drawbar height used, m.
    pub drawbar_height_m: f64,
    /// Horizontal drawbar pull that unloads the front axle on level ground, N.
    pub front_unloading_pull_n: f64,
    /// Defaults and estimates applied.
    pub assumptions: Vec<String>,
}

/// Build the document.
pub fn document(t: &Tractor, a: &BackwardAnalysis, slope: f64, pitch: f64, g: f64) -> BackwardDoc {
    let rate = a.body.critical_pitch_rate(slope, pitch, g);
    let mut assumptions = t.assumptions.clone();
    if t.tracks().is_some() {
        assumptions.push(format!(
            "tracked: the body pitches about an axle at the rear end of the track contact, {:.4} m high (tracks.sprocket_height_m: the sprocket is taken to be at the rear)",
            a.body.axle_height
        ));
    }
    if a.front.drawbar_height == a.body.axle_height {
        assumptions.push(format!(
            "drawbar height {:.4} m: the default, the rear axle height (--drawbar-height)",
            a.front.drawbar_height
        ));
    }
    if a.body.inertia_floored {
        assumptions.push("the body's pitch inertia (the tractor's less the rear wheels') came out below 5 % of the tractor's: floored at 5 %".into());
    }
    if t.wheels().is_some_and(|w| w.rear_wheels_mass.is_none()) {
        assumptions.push(
            "wheels.rear_wheels_mass_kg not given: the rear wheels pitch with the body (m_c = total mass)".into(),
        );
    }
    BackwardDoc {
        tractor: t.name.clone(),
        slope_deg: slope.to_degrees(),
        pitch_deg: pitch.to_degrees(),
        critical_pitch_rate_rad_s: rate,
        critical_pitch_rate_deg_s: rate.to_degrees(),
        balance_slope_deg: a.body.balance_slope().to_degrees(),
        static_rear_overturn_deg: a.static_rear_overturn.map(f64::to_degrees),
        body: BodyDoc {
            mass_kg: a.body.mass,
            h1c_m: a.body.h1c,
            theta1c_deg: a.body.theta1c.to_degrees(),
            iyy_kg_m2: a.body.iyy_cog,
            inertia_estimated: a.body.inertia_estimated,
            inertia_floored: a.body.inertia_floored,
            axle_height_m: a.body.axle_height,
        },
        front_axle_load_n: a.front.front_load,
        front_unloading_accel_m_s2: a.front.unloading_acceleration,
        drawbar_height_m: a.front.drawbar_height,
        front_unloading_pull_n: a.front.unloading_pull,
        assumptions,
    }
}

/// Text for people.
pub fn text(d: &BackwardDoc) -> String {
    let mut s = format!("Backward rollover: {}\n", d.tractor);
    s += &format!(
        "  critical pitch rate on a {} deg slope, pitched {} deg: {} rad/s ({} deg/s)\n",
        f(d.slope_deg, 2),
        f(d.pitch_deg, 2),
        f(d.critical_pitch_rate_rad_s, 4),
        f(d.critical_pitch_rate_deg_s, 2)
    );
    if d.slope_deg + d.pitch_deg >= d.balance_slope_deg {
        // The zero above is not a tractor that needs no push: it is already over.
        s += &format!(
            "  the body is at or past its balance over the rear axle (slope + pitch {} deg ≥ {} deg): it rolls over backwards without any pitch rate\n",
            f(d.slope_deg + d.pitch_deg, 2),
            f(d.balance_slope_deg, 2)
        );
    }
    s += &format!(
        "  body: {} kg, h1c {} m at {} deg, Iyy {} kg·m²{}\n",
        f(d.body.mass_kg, 2),
        f(d.body.h1c_m, 4),
        f(d.body.theta1c_deg, 2),
        f(d.body.iyy_kg_m2, 3),
        if d.body.inertia_estimated { " (estimated)" } else { "" }
    );
    s += &format!(
        "  body balances over the rear axle on a {} deg slope\n",
        f(d.balance_slope_deg, 2)
    );
    s += &format!(
        "  static rear overturn (facing uphill): {} deg\n",
        fo(d.static_rear_overturn_deg, 2)
    );
    s += &format!(
        "  front axle: {} N on level ground; unloads at {} m/s² forward acceleration, or {} N pull at {} m\n",
        f(d.front_axle_load_n, 1),
        f(d.front_unloading_accel_m_s2, 3),
        f(d.front_unloading_pull_n, 1),
        f(d.drawbar_height_m, 3)
    );
    for a in &d.assumptions {
        s += &format!("  assumption: {a}\n");
    }
    s
}

/// Critical pitch rate against slope for several initial pitches.
pub fn artifacts(t: &Tractor, a: &BackwardAnalysis, g: f64) -> Vec<Artifact> {
    let pitches = [0.0f64, 5.0, 10.0, 15.0, 20.0];
    let slopes: Vec<f64> = (0..=40).map(|k| k as f64).collect();
    let mut cols = vec!["slope_deg".to_string()];
    cols.extend(
        pitches
            .iter()
            .map(|p| format!("critical_pitch_rate_pitch_{p:.0}deg_rad_s")),
    );
    let mut table = Table::with_columns(cols);
    for &sl in &slopes {
        let mut row = vec![sl];
        row.extend(
            pitches
                .iter()
                .map(|p| a.body.critical_pitch_rate(sl.to_radians(), p.to_radians(), g)),
        );
        table.push(row);
    }
    let mut plot = LinePlot::new(
        format!("{}: critical pitch rate for backward rollover", t.name),
        "slope, facing uphill (deg)",
        "critical pitch rate (rad/s)",
    );
    for (k, p) in pitches.iter().enumerate() {
        plot = plot.with_series(Series::new(
            format!("initial pitch {p:.0}°"),
            table.rows.iter().map(|r| (r[0], r[k + 1])).collect(),
        ));
    }
    vec![
        Artifact::new("backward/critical_pitch_rate.csv", table.to_csv()),
        Artifact::new("backward/critical_pitch_rate.svg", plot.to_svg()),
    ]
}
