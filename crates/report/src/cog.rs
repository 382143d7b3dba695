//! `overturn cog`: the centre of gravity from weighings.

use overturn_model::{TractorKind, WeighingRecord};
use overturn_stability::cog::CogEstimate;
use serde::Serialize;

use crate::text::{f, vec3};

/// Schema tag of the document.
pub const SCHEMA: &str = "overturn.cog.v1";

/// The `overturn cog` document.
#[derive(Debug, Clone, Serialize)]
pub struct CogDoc {
    /// Name of the weighing record.
    pub record: String,
    /// Centre of gravity in vehicle axes, m.
    pub cog_m: [f64; 3],
    /// Standard uncertainty of each coordinate, m.
    pub cog_uncertainty_m: [f64; 3],
    /// Covariance of the coordinates (x, y, z), m², rows of a symmetric 3×3
    /// matrix; a study's `covariance_from` reads it.
    pub cog_covariance_m2: [[f64; 3]; 3],
    /// Where x, y and z are measured from (docs/conventions.md §1).
    pub origin: String,
    /// x of the CoG ahead of the rear support (rear wheels or rear knife edge), m.
    pub x_from_rear_support_m: f64,
    /// x of the CoG behind the front support (front wheels or front knife edge), m.
    pub x_to_front_support_m: f64,
    /// Whether y was measured (else 0).
    pub lateral_measured: bool,
    /// Number of weighing lines for x and z.
    pub lines: usize,
    /// Residual of each line, m.
    pub residuals_m: Vec<f64>,
    /// Total weight, N.
    pub total_weight_n: f64,
    /// Standard uncertainty of each residual, m.
    pub residual_uncertainty_m: Vec<f64>,
    /// Inconsistent weighings.
    pub warnings: Vec<String>,
    /// Notes on the inputs.
    pub notes: Vec<String>,
}

/// Build the document.
pub fn document(r: &WeighingRecord, e: &CogEstimate) -> CogDoc {
    CogDoc {
        record: r.name.clone(),
        cog_m: e.cog.into(),
        cog_uncertainty_m: e.uncertainty.into(),
        cog_covariance_m2: std::array::from_fn(|i| std::array::from_fn(|j| e.covariance[(i, j)])),
        origin: origin(r.kind).to_string(),
        x_from_rear_support_m: e.cog.x - r.rear_support_x,
        x_to_front_support_m: r.rear_support_x + r.support_spacing - e.cog.x,
        lateral_measured: e.lateral_measured,
        lines: e.lines,
        residuals_m: e.residuals.clone(),
        total_weight_n: r.total_weight,
        residual_uncertainty_m: e.residual_uncertainty.clone(),
        warnings: e.warnings.clone(),
        notes: [
            (
                r.accuracy.force == 0.0,
                "scale_accuracy_n not given: 0 (the readings' uncertainty is not included)",
            ),
            (r.accuracy.length == 0.0, "length_accuracy_m not given: 0"),
            (
                r.accuracy.angle == 0.0 && !r.lifted.is_empty(),
                "angle_accuracy_deg not given: 0",
            ),
        ]
        .into_iter()
        .filter(|(c, _)| *c)
        .map(|(_, n)| n.to_string())
        .collect(),
    }
}

/// The origin of vehicle axes in words.
fn origin(kind: TractorKind) -> &'static str {
    match kind {
        TractorKind::Wheeled => "midway between the rear-wheel contact points, below the rear axle centre",
        TractorKind::Tracked => "midway between the tracks, at the rear end of their ground contact",
    }
}

/// Text for people.
pub fn text(d: &CogDoc) -> String {
    let mut s = format!("Centre of gravity from weighings: {}\n", d.record);
    let mm = |v: f64| f(1000.0 * v, 2);
    s += &format!(
        "  x = {} ± {} mm, y = {} ± {} mm{}, z = {} ± {} mm\n",
        mm(d.cog_m[0]),
        mm(d.cog_uncertainty_m[0]),
        mm(d.cog_m[1]),
        mm(d.cog_uncertainty_m[1]),
        if d.lateral_measured { "" } else { " (not measured)" },
        mm(d.cog_m[2]),
        mm(d.cog_uncertainty_m[2])
    );
    s += &format!("  origin: {} (docs/conventions.md §1)\n", d.origin);
    s += &format!(
        "  x is {} mm ahead of the rear support and {} mm behind the front support\n",
        mm(d.x_from_rear_support_m),
        mm(d.x_to_front_support_m)
    );
    s += &format!(
        "  cog_m = {}  (paste into the tractor file's [mass])\n",
        vec3(&d.cog_m, 5)
    );
    s += &format!(
        "  {} weighing lines, residuals {} mm\n",
        d.lines,
        d.residuals_m.iter().map(|r| mm(*r)).collect::<Vec<_>>().join(", ")
    );
    for w in &d.warnings {
        s += &format!("  warning: {w}\n");
    }
    for n in &d.notes {
        s += &format!("  note: {n}\n");
    }
    s
}
