//! `overturn turn`: lateral overturn in a steady turn.

use overturn_model::Tractor;
use overturn_report::turn::{self as report, TurnDoc};
use overturn_stability::general::GeneralOptions;
use overturn_stability::turn::{self, SlopeState, TurnDirection};
use serde::Deserialize;

use crate::{heading_needs_slope, AnalysisError};

/// The library's domain keys and the options that set them.
pub const OPTION_KEYS: &[crate::OptionKey] = &[
    crate::option_key("turn.slope", "slope_deg", f64::to_degrees),
    crate::option_key("turn.heading", "heading_deg", f64::to_degrees),
    crate::option_key("general.gravity", "gravity_m_s2", crate::same),
];

/// Options of `overturn turn`, with the flags' names, units and defaults.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Options {
    /// `--radius`: turning radius of the CoG for the critical speed, m.
    pub radius_m: Option<f64>,
    /// `--slope`, degrees (0: level).
    pub slope_deg: f64,
    /// `--heading` on the slope, degrees.
    pub heading_deg: f64,
    /// `--radii`: smallest and largest radius of the critical-speed curve, m
    /// (default 0.5 to 15 wheelbases).
    pub radii_m: Option<[f64; 2]>,
    /// `--gravity`, m/s².
    pub gravity_m_s2: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            radius_m: None,
            slope_deg: 0.0,
            heading_deg: 0.0,
            radii_m: None,
            gravity_m_s2: overturn_model::STANDARD_GRAVITY,
        }
    }
}

impl Options {
    /// Checks that need no tractor.
    pub fn check(&self) -> Result<(), AnalysisError> {
        heading_needs_slope(self.slope_deg, self.heading_deg)?;
        if let Some(r) = self.radius_m {
            if !(r > 0.0 && r <= 1e5) {
                return Err(AnalysisError::option(
                    "radius_m",
                    r,
                    "must be a positive radius in metres, at most 100 km",
                ));
            }
        }
        let gravity = overturn_model::plausible::GRAVITY;
        if !gravity.contains(self.gravity_m_s2) {
            return Err(AnalysisError::option(
                "gravity_m_s2",
                self.gravity_m_s2,
                gravity.constraint(),
            ));
        }
        if let Some([lo, hi]) = self.radii_m {
            // The same upper end as radius_m; a millimetre is a 1:50 model's smallest turn.
            if !(lo >= 1e-3 && hi > lo && hi <= 1e5) {
                return Err(AnalysisError::option(
                    "radii_m",
                    format!("[{lo}, {hi}]"),
                    "must be [MIN_M, MAX_M] with 0.001 <= MIN_M < MAX_M <= 100000 (100 km)",
                ));
            }
        }
        Ok(())
    }
}

/// The document and the radii of the critical-speed curve.
#[derive(Debug, Clone)]
pub struct Run {
    /// The document.
    pub doc: TurnDoc,
    /// The radii of the critical-speed curve, m.
    pub radii: Vec<f64>,
}

impl Run {
    /// The JSON document.
    pub fn to_value(&self) -> serde_json::Value {
        crate::document_value(report::SCHEMA, &self.doc)
    }
}

/// Run `overturn turn`.
pub fn run(t: &Tractor, o: &Options) -> Result<Run, AnalysisError> {
    o.check()?;
    let slope = (o.slope_deg != 0.0).then(|| SlopeState {
        slope: o.slope_deg.to_radians(),
        heading: o.heading_deg.to_radians(),
    });
    let opts = GeneralOptions {
        gravity: o.gravity_m_s2,
        ..GeneralOptions::default()
    };
    let left = turn::analyse(t, TurnDirection::Left, slope, &opts)?;
    let right = turn::analyse(t, TurnDirection::Right, slope, &opts)?;
    let doc = report::document(
        t,
        &[left, right],
        o.radius_m,
        slope.map(|s| (s.slope, s.heading)),
        o.gravity_m_s2,
    );
    let (r0, r1) = match o.radii_m {
        Some([lo, hi]) => (lo, hi),
        None => (0.5 * t.base_length(), 15.0 * t.base_length()),
    };
    let radii = (0..=200).map(|k| r0 + (r1 - r0) * k as f64 / 200.0).collect();
    Ok(Run { doc, radii })
}
