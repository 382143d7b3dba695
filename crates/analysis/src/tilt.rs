//! `overturn tilt`: the dynamic tilt-table test.

use overturn_model::{Side, Tractor};
use overturn_report::statics::FallingAngleDoc;
use overturn_report::tilt::{self as report, TiltDoc};
use overturn_rigid3d::{tilt, ContactModel, ContactPreset, TiltMode, TiltOptions, TiltResult};
use overturn_stability::general::{GeneralModel, GeneralOptions};
use serde::Deserialize;

use crate::{option_key, same, AnalysisError, OptionKey};

/// The test's domain keys (`overturn_rigid3d::TiltOptions`) and the options that set them.
pub const OPTION_KEYS: &[OptionKey] = &[
    option_key("tilt.increment", "increment_deg", f64::to_degrees),
    option_key("tilt.coarse_increment", "coarse_deg", f64::to_degrees),
    option_key("tilt.ramp_rate", "ramp_deg_s", f64::to_degrees),
    option_key("tilt.max_angle", "max_angle_deg", f64::to_degrees),
    option_key("tilt.settle_tolerance", "settle_tolerance", same),
    option_key("tilt.step_s", "step_s", same),
    option_key("tilt.long_step_factor", "long_steps", same),
    option_key("track_points_per_row", "track_points", same),
];

/// [`TiltDoc::static_rigid_falling_angle`]'s contact assumption.
const RIGID_STATIC: &str = "static, rigid contacts (the general method; tyres and tracks do not deflect)";

/// Which contact values a test uses (`--contact`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ContactChoice {
    /// The tractor file's stiffness where given, the test's preset for the rest.
    #[default]
    File,
    /// Very stiff, no sideslip (the rigid-body limit).
    NoSideslip,
    /// Realistic tyre and track values.
    Realistic,
}

impl ContactChoice {
    /// The contact model, with `default` as the preset behind `file`.
    pub fn model(self, default: ContactPreset) -> ContactModel {
        match self {
            ContactChoice::File => ContactModel::from_file_or(default),
            ContactChoice::NoSideslip => ContactModel::no_sideslip(),
            ContactChoice::Realistic => ContactModel::realistic(),
        }
    }
}

/// Which side(s) the table falls to (`--side`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SideChoice {
    /// Right, then left.
    #[default]
    Both,
    /// Falling to the right (−y).
    Right,
    /// Falling to the left (+y).
    Left,
}

/// Options of `overturn tilt`, with the flags' names, units and defaults.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Options {
    /// `--side`: `both`, `right` or `left`.
    pub side: SideChoice,
    /// `--increment`, degrees.
    pub increment_deg: f64,
    /// `--coarse` increment, degrees.
    pub coarse_deg: Option<f64>,
    /// `--ramp` rate instead of increments, degrees per second.
    pub ramp_deg_s: Option<f64>,
    /// `--max-angle`, degrees.
    pub max_angle_deg: f64,
    /// `--contact`: `file`, `no-sideslip` or `realistic`.
    pub contact: ContactChoice,
    /// `--friction` of the table surface.
    pub friction: Option<f64>,
    /// `--track-points` per track row.
    pub track_points: Option<usize>,
    /// `--step`, s.
    pub step_s: Option<f64>,
    /// `--settle-tolerance`, fraction of g.
    pub settle_tolerance: f64,
    /// `--long-steps`: the longest step of a fall, in regular steps (below 2: none).
    pub long_steps: f64,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            side: SideChoice::Both,
            increment_deg: 0.01,
            coarse_deg: None,
            ramp_deg_s: None,
            max_angle_deg: 75.0,
            contact: ContactChoice::File,
            friction: None,
            track_points: None,
            step_s: None,
            settle_tolerance: 2e-5,
            long_steps: TiltOptions::default().long_step_factor,
        }
    }
}

impl Options {
    /// Checks that need no tractor (the test checks the ranges).
    pub fn check(&self) -> Result<(), AnalysisError> {
        if self.coarse_deg.is_some() && self.ramp_deg_s.is_some() {
            return Err(AnalysisError::option(
                "coarse_deg",
                self.coarse_deg.unwrap_or_default(),
                "applies to increments, not with ramp_deg_s",
            ));
        }
        Ok(())
    }
}

/// The test and its document.
#[derive(Debug, Clone)]
pub struct Run {
    /// The test's result (for the curves and drawings).
    pub result: TiltResult,
    /// The document.
    pub doc: TiltDoc,
}

impl Run {
    /// The JSON document.
    pub fn to_value(&self) -> serde_json::Value {
        crate::document_value(report::SCHEMA, &self.doc)
    }
}

/// Run `overturn tilt`.
pub fn run(t: &Tractor, o: &Options) -> Result<Run, AnalysisError> {
    o.check()?;
    let mut contacts = o
        .contact
        .model(ContactPreset::NoSideslip)
        .with_test_surface_friction()
        .with_settling_damping();
    if let Some(mu) = o.friction {
        contacts = contacts.with_friction(mu);
    }
    if let Some(n) = o.track_points {
        contacts = contacts.with_track_points_per_row(n);
    }
    let options = TiltOptions {
        mode: if o.ramp_deg_s.is_some() {
            TiltMode::Ramp
        } else {
            TiltMode::Increments
        },
        increment: o.increment_deg.to_radians(),
        coarse_increment: o.coarse_deg.map(f64::to_radians),
        ramp_rate: o.ramp_deg_s.map_or(TiltOptions::default().ramp_rate, f64::to_radians),
        max_angle: o.max_angle_deg.to_radians(),
        sides: match o.side {
            SideChoice::Both => Side::BOTH.to_vec(),
            SideChoice::Right => vec![Side::Right],
            SideChoice::Left => vec![Side::Left],
        },
        step_s: o.step_s,
        settle_tolerance: o.settle_tolerance,
        long_step_factor: o.long_steps,
        ..TiltOptions::default()
    };
    let result = tilt::tilt_table_test(t, &contacts, &options)?;
    let mut doc = report::document(t, &result);
    // `overturn static`'s answer beside this one (rigid contacts, the general method).
    let model = GeneralModel::new(t, GeneralOptions::default())?;
    let [right, left] = Side::BOTH.map(|side| model.lateral(side).overturn);
    doc.static_rigid_falling_angle = Some(FallingAngleDoc::new(RIGID_STATIC, right, left));
    Ok(Run { result, doc })
}
