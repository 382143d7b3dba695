//! `overturn scale`: a 1:n miniature's mass properties, ballast, expected
//! angles and weight distribution, and the differences from measured results.

use overturn_model::Tractor;
use overturn_stability::scale::{Comparison, ScaleAnalysis};
use serde::Serialize;

use crate::text::{f, fo, vec3};

/// Schema tag of the document.
pub const SCHEMA: &str = "overturn.scale.v1";

/// The printed model and its ballast.
#[derive(Debug, Clone, Serialize)]
pub struct PrintedDoc {
    /// Mass of the printed parts, kg.
    pub printed_mass_kg: f64,
    /// Their CoG, m.
    pub printed_cog_m: [f64; 3],
    /// Target mass of the finished model, kg.
    pub target_mass_kg: f64,
    /// Ballast mass, kg.
    pub ballast_mass_kg: f64,
    /// Ballast centre, m.
    pub ballast_centre_m: [f64; 3],
    /// Whether the ballast fits inside the model's envelope.
    pub ballast_inside_envelope: bool,
}

/// A measured-versus-expected row.
#[derive(Debug, Clone, Serialize)]
pub struct ComparisonDoc {
    /// Quantity.
    pub quantity: String,
    /// Expected value.
    pub expected: f64,
    /// Measured value.
    pub measured: f64,
    /// Standard deviation of the measurement, when published.
    pub measured_std: Option<f64>,
    /// Difference, measured − expected.
    pub difference: f64,
    /// Relative difference, %.
    pub difference_percent: f64,
}

/// The `overturn scale` document.
#[derive(Debug, Clone, Serialize)]
pub struct ScaleDoc {
    /// Full-size tractor.
    pub tractor: String,
    /// Scale denominator n.
    pub scale: f64,
    /// Miniature mass with full-size materials (total ÷ n³), kg.
    pub model_mass_kg: f64,
    /// Miniature CoG, m.
    pub model_cog_m: [f64; 3],
    /// Miniature envelope [length, width, height], m.
    pub model_envelope_m: [f64; 3],
    /// Miniature inertia about the CoG (diagonal), kg·m².
    pub model_inertia_kg_m2: [f64; 3],
    /// Front axle load share expected on the miniature.
    pub front_axle_load_fraction: f64,
    /// Expected static sidelong falling angle (both scales), degrees.
    pub falling_angle_deg: Option<f64>,
    /// The same computed on the scaled tractor (similarity check), degrees.
    pub model_falling_angle_deg: Option<f64>,
    /// Expected upslope rear lift angle, degrees.
    pub rear_lift_deg: Option<f64>,
    /// Expected upslope front lift angle, degrees.
    pub front_lift_deg: Option<f64>,
    /// Printed model and ballast.
    pub printed: Option<PrintedDoc>,
    /// Why no ballast was computed.
    pub printed_note: Option<String>,
    /// Measured against expected.
    pub comparisons: Vec<ComparisonDoc>,
    /// Notes.
    pub notes: Vec<String>,
}

fn row(q: &str, c: Option<Comparison>, k: f64, std: Option<f64>) -> Option<ComparisonDoc> {
    c.map(|c| ComparisonDoc {
        quantity: q.into(),
        expected: c.expected * k,
        measured: c.measured * k,
        measured_std: std.map(|s| s * k),
        difference: (c.measured - c.expected) * k,
        difference_percent: 100.0 * c.relative,
    })
}

/// Build the document.
pub fn document(t: &Tractor, n: f64, a: &ScaleAnalysis) -> ScaleDoc {
    let m = &a.model;
    let deg = 180.0 / std::f64::consts::PI;
    let mut notes = Vec::new();
    if t.front_axle.is_some() {
        notes.push(format!(
            "the front axle assembly must keep its mass share m_F/m = {:.4} and its CoG at the scaled position: ballast it separately",
            t.front_body().mass / t.mass
        ));
    }
    if t.inertia_source.is_estimate() {
        notes.push(format!("inertia {}", t.inertia_source.describe()));
    }
    ScaleDoc {
        tractor: t.name.clone(),
        scale: n,
        model_mass_kg: m.mass,
        model_cog_m: m.cog.into(),
        model_envelope_m: [m.envelope.length, m.envelope.width, m.envelope.height],
        model_inertia_kg_m2: [m.inertia[(0, 0)], m.inertia[(1, 1)], m.inertia[(2, 2)]],
        front_axle_load_fraction: a.front_axle_load_fraction,
        falling_angle_deg: a.falling_angle.map(|v| v * deg),
        model_falling_angle_deg: a.model_falling_angle.map(|v| v * deg),
        rear_lift_deg: a.rear_lift.map(|v| v * deg),
        front_lift_deg: a.front_lift.map(|v| v * deg),
        printed: a.printed.as_ref().map(|p| PrintedDoc {
            printed_mass_kg: p.printed_mass,
            printed_cog_m: p.printed_cog.into(),
            target_mass_kg: p.target_mass,
            ballast_mass_kg: p.ballast_mass,
            ballast_centre_m: p.ballast_centre.into(),
            ballast_inside_envelope: p.ballast_inside_envelope,
        }),
        printed_note: a.printed_note.clone(),
        comparisons: [
            row("front axle load share, %", a.weight_distribution, 100.0, None),
            row(
                "static sidelong falling angle (model), deg",
                a.falling_angle_comparison,
                deg,
                a.measured_falling_angle_std,
            ),
            row(
                "falling angle against the full-size measurement, deg",
                a.falling_angle_vs_full_size_measured,
                deg,
                a.measured_falling_angle_std,
            ),
            row("upslope rear lift angle, deg", a.rear_lift_comparison, deg, None),
            row("upslope front lift angle, deg", a.front_lift_comparison, deg, None),
        ]
        .into_iter()
        .flatten()
        .collect(),
        notes,
    }
}

/// Text for people.
pub fn text(d: &ScaleDoc) -> String {
    let mut s = format!(
        "1:{} miniature of {}\n",
        crate::text::f(d.scale, 3).trim_end_matches('0').trim_end_matches('.'),
        d.tractor
    );
    s += &format!(
        "  envelope {} x {} x {} m, CoG {} m\n",
        f(d.model_envelope_m[0], 4),
        f(d.model_envelope_m[1], 4),
        f(d.model_envelope_m[2], 4),
        vec3(&d.model_cog_m, 5)
    );
    s += &format!("  mass with full-size materials {} kg (÷ n³)\n", f(d.model_mass_kg, 5));
    s += &format!(
        "  expected: front/rear {} / {} %, falling angle {} deg (computed on the model: {} deg), rear lift {} deg, front lift {} deg\n",
        f(100.0 * d.front_axle_load_fraction, 2),
        f(100.0 * (1.0 - d.front_axle_load_fraction), 2),
        fo(d.falling_angle_deg, 3),
        fo(d.model_falling_angle_deg, 3),
        fo(d.rear_lift_deg, 2),
        fo(d.front_lift_deg, 2)
    );
    if let Some(p) = &d.printed {
        s += &format!(
            "  printed parts {} kg at {} m; ballast {} kg at {} m{}\n",
            f(p.printed_mass_kg, 5),
            vec3(&p.printed_cog_m, 5),
            f(p.ballast_mass_kg, 5),
            vec3(&p.ballast_centre_m, 5),
            if p.ballast_inside_envelope {
                ""
            } else {
                " (outside the envelope!)"
            }
        );
    }
    if let Some(n) = &d.printed_note {
        s += &format!("  ballast: {n}\n");
    }
    if !d.comparisons.is_empty() {
        s += "\n  measured on the miniature                              expected        measured  difference  (%)\n";
        for c in &d.comparisons {
            let meas = match c.measured_std {
                Some(sd) => format!("{} ± {}", f(c.measured, 2), f(sd, 2)),
                None => f(c.measured, 2),
            };
            s += &format!(
                "  {:<52}{:>9} {:>15} {:>11} {:>6}\n",
                c.quantity,
                f(c.expected, 2),
                meas,
                f(c.difference, 2),
                f(c.difference_percent, 2)
            );
        }
    }
    for n in &d.notes {
        s += &format!("  note: {n}\n");
    }
    s
}
