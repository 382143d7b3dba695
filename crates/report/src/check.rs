//! `overturn check`: the validated tractor and its derived properties.

use overturn_model::{Tractor, STANDARD_GRAVITY};
use serde::Serialize;

use crate::text::{f, vec3};

/// Schema tag of the document.
pub const SCHEMA: &str = "overturn.check.v1";

/// Mass and CoG of one body.
#[derive(Debug, Clone, Serialize)]
pub struct BodyDoc {
    /// Mass, kg.
    pub mass_kg: f64,
    /// CoG, m.
    pub cog_m: [f64; 3],
}

/// The `overturn check` document.
#[derive(Debug, Clone, Serialize)]
pub struct CheckDoc {
    /// Tractor name.
    pub name: String,
    /// `wheeled` or `tracked`.
    pub kind: &'static str,
    /// Total mass, kg.
    pub mass_kg: f64,
    /// Centre of gravity, m.
    pub cog_m: [f64; 3],
    /// Share of the weight on the front axle (front end of the tracks), level ground.
    pub front_axle_load_fraction: f64,
    /// Front axle load, N.
    pub front_axle_load_n: f64,
    /// Rear axle load, N.
    pub rear_axle_load_n: f64,
    /// Share of the weight on the left wheels or track.
    pub left_load_fraction: f64,
    /// Rear body (pivoting front axle only).
    pub rear_body: Option<BodyDoc>,
    /// Front body (pivoting front axle only).
    pub front_body: Option<BodyDoc>,
    /// Inertia tensor about the CoG, kg·m².
    pub inertia_kg_m2: [[f64; 3]; 3],
    /// `true` when the inertia is an estimate.
    pub inertia_estimated: bool,
    /// Where the inertia comes from.
    pub inertia_source: String,
    /// Support polygon on level ground, counter-clockwise, m.
    pub support_polygon_m: Vec<[f64; 2]>,
    /// Margin of the CoG inside the support polygon, m.
    pub cog_margin_in_support_polygon_m: f64,
    /// Solved ballast part.
    pub ballast: Option<BodyDoc>,
    /// Defaults and estimates applied.
    pub assumptions: Vec<String>,
    /// Measured front axle load fraction, for comparison.
    pub measured_front_axle_load_fraction: Option<f64>,
    /// Scale denominator n when the file describes a 1:n scale model
    /// (`[scale_model]`); null at full size.
    pub model_scale: Option<f64>,
}

/// Build the document.
pub fn document(t: &Tractor) -> CheckDoc {
    let w = t.mass * STANDARD_GRAVITY;
    let ff = t.front_axle_load_fraction();
    let body = |m: overturn_model::MassProperties| BodyDoc {
        mass_kg: m.mass,
        cog_m: m.cog.into(),
    };
    let poly = t.support_polygon();
    let mut inertia = [[0.0; 3]; 3];
    for (i, row) in inertia.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = t.inertia[(i, j)];
        }
    }
    CheckDoc {
        name: t.name.clone(),
        kind: crate::kind_name(t.kind()),
        mass_kg: t.mass,
        cog_m: t.cog.into(),
        front_axle_load_fraction: ff,
        front_axle_load_n: ff * w,
        rear_axle_load_n: (1.0 - ff) * w,
        left_load_fraction: t.left_load_fraction(),
        rear_body: t.front_axle.map(|_| body(t.rear_body())),
        front_body: t.front_axle.map(|_| body(t.front_body())),
        inertia_kg_m2: inertia,
        inertia_estimated: t.inertia_source.is_estimate(),
        inertia_source: t.inertia_source.describe().into(),
        support_polygon_m: poly.vertices.iter().map(|v| [v.x, v.y]).collect(),
        cog_margin_in_support_polygon_m: poly.signed_distance(&nalgebra::Vector2::new(t.cog.x, t.cog.y)),
        ballast: t.ballast.as_ref().map(|b| BodyDoc {
            mass_kg: b.mass,
            cog_m: b.centre.into(),
        }),
        assumptions: t.assumptions.clone(),
        measured_front_axle_load_fraction: t.measured.front_axle_load_fraction.or(
            match (t.measured.front_axle_load, t.measured.rear_axle_load) {
                (Some(f), Some(r)) => Some(f / (f + r)),
                _ => None,
            },
        ),
        model_scale: t.model_scale,
    }
}

/// Text for people.
pub fn text(d: &CheckDoc) -> String {
    let mut s = String::new();
    s += &format!("{} ({}): valid\n", d.name, d.kind);
    s += &format!("  mass                 {} kg\n", f(d.mass_kg, 3));
    if let Some(n) = d.model_scale {
        s += &format!(
            "  scale model          1:{} of a {} t tractor (impact presets and the OECD side energy scaled to it)\n",
            overturn_model::tractor::fmt_num(n),
            f(overturn_model::Froude::new(n).full_size_mass(d.mass_kg) / 1000.0, 2)
        );
    }
    s += &format!("  centre of gravity    {} m\n", vec3(&d.cog_m, 4));
    s += &format!(
        "  axle loads           front {} N ({} %), rear {} N ({} %)\n",
        f(d.front_axle_load_n, 1),
        f(100.0 * d.front_axle_load_fraction, 2),
        f(d.rear_axle_load_n, 1),
        f(100.0 * (1.0 - d.front_axle_load_fraction), 2)
    );
    if let Some(m) = d.measured_front_axle_load_fraction {
        s += &format!(
            "  measured front share {} % (difference {} points)\n",
            f(100.0 * m, 2),
            f(100.0 * (d.front_axle_load_fraction - m), 2)
        );
    }
    s += &format!(
        "  left/right share     {} % / {} %\n",
        f(100.0 * d.left_load_fraction, 2),
        f(100.0 * (1.0 - d.left_load_fraction), 2)
    );
    if let (Some(r), Some(fb)) = (&d.rear_body, &d.front_body) {
        s += &format!(
            "  rear body            {} kg at {} m\n",
            f(r.mass_kg, 3),
            vec3(&r.cog_m, 4)
        );
        s += &format!(
            "  front body (axle)    {} kg at {} m\n",
            f(fb.mass_kg, 3),
            vec3(&fb.cog_m, 4)
        );
    }
    let i = &d.inertia_kg_m2;
    s += &format!(
        "  inertia about CoG    Ixx {} Iyy {} Izz {} kg·m² ({})\n",
        f(i[0][0], 4),
        f(i[1][1], 4),
        f(i[2][2], 4),
        d.inertia_source
    );
    if let Some(b) = &d.ballast {
        s += &format!(
            "  solved ballast       {} kg at {} m\n",
            f(b.mass_kg, 4),
            vec3(&b.cog_m, 4)
        );
    }
    s += "  support polygon      ";
    let pts: Vec<String> = d
        .support_polygon_m
        .iter()
        .map(|p| format!("({}, {})", f(p[0], 4), f(p[1], 4)))
        .collect();
    s += &pts.join(" ");
    s += &format!(
        "\n  CoG margin inside    {} m\n",
        f(d.cog_margin_in_support_polygon_m, 4)
    );
    for a in &d.assumptions {
        s += &format!("  assumption: {a}\n");
    }
    s
}
