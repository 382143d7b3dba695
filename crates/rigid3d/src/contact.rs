//! Contact properties: the named presets, their resolution against the
//! tractor file, and the record of where every value came from.
//!
//! A contact point carries a radial (normal) spring–damper that never pulls
//! and a tangential spring anchored to the ground while it sticks, capped by
//! Coulomb friction (the spring-and-slider model of Cundall and Strack used
//! in discrete-element codes). The anchored spring is what lets a parked
//! tractor stand on a slope without creeping: below the friction limit the
//! tangential force is an elastic restoring force, not a velocity-dependent
//! drag that would let the tractor slide slowly.

use overturn_model::{PivotingAxle, RunningGear, Tracks, Tractor, Tyre, STANDARD_GRAVITY};

use super::Rigid3dError;

/// The named contact presets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ContactPreset {
    /// "Very stiff, no sideslip" (Yang et al. 2024, table 5, for the tilt-table test):
    /// every contact point deflects by 2·10⁻⁵ of the narrowest track width
    /// under its share of the weight, the tangential stiffness equals the
    /// normal one, damping is critical for each point's share of the mass,
    /// friction 2.0 (no sliding below 63°), and the axle stop deflects 10⁻⁴ rad
    /// under the full roll moment. The compliance then changes tipping angles
    /// by about 0.003°.
    NoSideslip,
    /// Realistic values for driving (Yang et al. 2024, table 6, for the turning test):
    /// tyres deflect 4 % of their radius under the static load (lateral
    /// stiffness 60 % of the radial one, damping ratio 0.1, friction 0.8);
    /// tracks sink 1 % of the shoe width (tangential stiffness half the normal
    /// one, damping ratio 0.3, friction 0.7); the axle stop deflects 10⁻³ rad
    /// under the full roll moment.
    Realistic,
}

impl ContactPreset {
    /// The preset's points per track row.
    pub fn track_points_per_row(self) -> usize {
        match self {
            ContactPreset::NoSideslip => NO_SIDESLIP_TRACK_POINTS_PER_ROW,
            ContactPreset::Realistic => REALISTIC_TRACK_POINTS_PER_ROW,
        }
    }

    /// `no-sideslip` or `realistic`.
    pub fn name(self) -> &'static str {
        match self {
            ContactPreset::NoSideslip => "no-sideslip",
            ContactPreset::Realistic => "realistic",
        }
    }
}

/// Static deflection of a no-sideslip contact as a fraction of the narrowest
/// track width (see [`ContactPreset::NoSideslip`]).
pub const NO_SIDESLIP_DEFLECTION_FRACTION: f64 = 2e-5;
/// Friction coefficient of the no-sideslip preset (tilt-table surface).
pub const NO_SIDESLIP_FRICTION: f64 = 2.0;
/// Static tyre deflection of the realistic preset, fraction of the radius.
pub const REALISTIC_TYRE_DEFLECTION_FRACTION: f64 = 0.04;
/// Static track sinkage of the realistic preset, fraction of the shoe width.
pub const REALISTIC_TRACK_SINKAGE_FRACTION: f64 = 0.01;
/// Contact points per track row of the no-sideslip preset: the two ends of
/// each row, i.e. the four corners of the ground contact, the layout of the
/// quasi-static methods (a track carried by its sprocket and idler).
pub const NO_SIDESLIP_TRACK_POINTS_PER_ROW: usize = 2;
/// Contact points per track row of the realistic preset (points equally
/// spaced from the rear to the front end of the ground run, as under a row
/// of road wheels), so that the skid-steer friction is spread along the track.
pub const REALISTIC_TRACK_POINTS_PER_ROW: usize = 9;

/// How to choose the contact properties of a test.
///
/// ```
/// use overturn_rigid3d::{ContactModel, ContactPreset};
/// let m = ContactModel::no_sideslip();
/// assert_eq!(m.preset, ContactPreset::NoSideslip);
/// assert!(!m.use_file_values);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct ContactModel {
    /// Preset that supplies every value the tractor file does not give (or
    /// every value, when `use_file_values` is false).
    pub preset: ContactPreset,
    /// Take stiffness, damping and friction from the tractor file where it gives them.
    pub use_file_values: bool,
    /// With `use_file_values`, take the friction coefficient from the file too
    /// (the field ground); false: the preset's (a test surface such as the
    /// rubber-padded tilt table). Default true.
    pub file_friction: bool,
    /// With `use_file_values`, take the damping from the file too; false: the
    /// preset's damping ratio on the file's stiffness (a quasi-static test,
    /// whose settled states do not depend on damping). Default true.
    pub file_damping: bool,
    /// Friction coefficient of the test surface, overriding file and preset.
    /// Default `None`.
    pub friction: Option<f64>,
    /// Contact points per track row (two rows per track, at the shoe edges);
    /// at least 2 (the ends of the ground run). Default: the preset's,
    /// [`NO_SIDESLIP_TRACK_POINTS_PER_ROW`] or [`REALISTIC_TRACK_POINTS_PER_ROW`].
    pub track_points_per_row: usize,
}

impl ContactModel {
    /// The tilt-table preset: very stiff, no sideslip, file values ignored,
    /// so that the result is the rigid-body limit.
    pub fn no_sideslip() -> Self {
        ContactModel {
            preset: ContactPreset::NoSideslip,
            use_file_values: false,
            file_friction: false,
            file_damping: false,
            friction: None,
            track_points_per_row: NO_SIDESLIP_TRACK_POINTS_PER_ROW,
        }
    }

    /// The driving preset: realistic values, file values ignored.
    pub fn realistic() -> Self {
        ContactModel {
            preset: ContactPreset::Realistic,
            use_file_values: false,
            file_friction: false,
            file_damping: false,
            friction: None,
            track_points_per_row: REALISTIC_TRACK_POINTS_PER_ROW,
        }
    }

    /// The tractor file's values where it gives them, `preset` for the rest.
    pub fn from_file_or(preset: ContactPreset) -> Self {
        ContactModel {
            preset,
            use_file_values: true,
            file_friction: true,
            file_damping: true,
            friction: None,
            track_points_per_row: preset.track_points_per_row(),
        }
    }

    /// The same model with the preset's friction instead of the file's (a
    /// prepared test surface).
    pub fn with_test_surface_friction(mut self) -> Self {
        self.file_friction = false;
        self
    }

    /// The same model with the preset's damping ratio instead of the file's
    /// damping (for quasi-static tests: the settled states do not depend on
    /// it, and critical damping settles fastest).
    pub fn with_settling_damping(mut self) -> Self {
        self.file_damping = false;
        self
    }

    /// The same model with a test-surface friction coefficient.
    pub fn with_friction(mut self, mu: f64) -> Self {
        self.friction = Some(mu);
        self
    }

    /// The same model with `n` points per track row.
    pub fn with_track_points_per_row(mut self, n: usize) -> Self {
        self.track_points_per_row = n;
        self
    }
}

/// Where a contact value came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ValueSource {
    /// The tractor file.
    TractorFile,
    /// The named preset.
    Preset,
    /// The test's options (command line or scenario).
    Option,
}

/// A resolved value with its source.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sourced {
    /// The value (SI units).
    pub value: f64,
    /// Where it came from.
    pub source: ValueSource,
}

impl Sourced {
    fn preset(value: f64) -> Self {
        Sourced {
            value,
            source: ValueSource::Preset,
        }
    }
}

/// Properties of one contact point, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointProperties {
    /// Normal stiffness, N/m.
    pub normal_stiffness: Sourced,
    /// Normal damping, N·s/m.
    pub normal_damping: Sourced,
    /// Tangential (stiction spring) stiffness, N/m; lateral for a free-rolling wheel.
    pub tangential_stiffness: Sourced,
    /// Tangential damping while sticking, N·s/m.
    pub tangential_damping: Sourced,
    /// Coulomb friction coefficient.
    pub friction: Sourced,
    /// Relaxation length, m: the tangential deflection relaxes over this
    /// distance of rolling (or of belt travel), so that a rolling tyre builds
    /// a steady side force `k·σ·tan α` at slip angle `α` (cornering stiffness
    /// `C_α = k·σ`) while a parked one stays anchored.
    pub relaxation_length: Sourced,
}

/// Torsional stop of a pivoting front axle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopProperties {
    /// Torsional stiffness beyond the oscillation limit, N·m/rad.
    pub stiffness: f64,
    /// Torsional damping while engaged, N·m·s/rad.
    pub damping: f64,
}

/// The contact properties a run used, per contact kind.
#[derive(Debug, Clone, PartialEq)]
pub struct ResolvedContacts {
    /// The model asked for.
    pub model: ContactModel,
    /// Front tyre point (wheeled).
    pub front_tyre: Option<PointProperties>,
    /// Rear tyre point (wheeled).
    pub rear_tyre: Option<PointProperties>,
    /// One track contact point (tracked).
    pub track_point: Option<PointProperties>,
    /// Points per track row.
    pub track_points_per_row: usize,
    /// Normal stiffness per unit track length, N/m² (tracked).
    pub track_stiffness_per_length: Option<Sourced>,
    /// Axle stop (pivoting front axle).
    pub stop: Option<StopProperties>,
    /// How preset values were derived, in words.
    pub notes: Vec<String>,
}

fn critical(ratio: f64, k: f64, m: f64) -> f64 {
    2.0 * ratio * (k * m).sqrt()
}

/// Resolve the contact properties for a tractor.
pub fn resolve(t: &Tractor, model: &ContactModel) -> Result<ResolvedContacts, Rigid3dError> {
    check_options(model)?;
    let w = t.mass * STANDARD_GRAVITY;
    let mut notes = Vec::new();
    let values = ValueChoice {
        model,
        friction_override: model.friction.map(|mu| Sourced {
            value: mu,
            source: ValueSource::Option,
        }),
    };
    let min_width = match t.gear {
        RunningGear::Wheeled(w) => w.front_track.min(w.rear_track),
        RunningGear::Tracked(tr) => tr.gauge - tr.shoe_width,
    };
    let stiff_deflection = NO_SIDESLIP_DEFLECTION_FRACTION * min_width;
    let mut out = ResolvedContacts {
        model: model.clone(),
        front_tyre: None,
        rear_tyre: None,
        track_point: None,
        track_points_per_row: model.track_points_per_row,
        track_stiffness_per_length: None,
        stop: None,
        notes: Vec::new(),
    };
    match t.gear {
        RunningGear::Wheeled(wh) => {
            let ff = t.front_axle_load_fraction().clamp(0.05, 0.95);
            let tyre = |tyre: &Tyre, load: f64, name: &str, notes: &mut Vec<String>| {
                tyre_properties(&values, tyre, load, w, stiff_deflection, name, notes)
            };
            out.front_tyre = Some(tyre(&wh.front_tyre, 0.5 * ff * w, "front", &mut notes));
            out.rear_tyre = Some(tyre(&wh.rear_tyre, 0.5 * (1.0 - ff) * w, "rear", &mut notes));
            notes.push(
                "tyre longitudinal stiffness taken equal to the lateral one; tangential damping from the damping ratio of the preset; relaxation length from the cornering stiffness (C_α = c_α·F_z = k_lat·σ) or, without it, 0.6 × the tyre radius".into(),
            );
        }
        RunningGear::Tracked(tr) => {
            let (point, per_length) = track_properties(&values, t, &tr, w, stiff_deflection, &mut notes);
            out.track_point = Some(point);
            out.track_stiffness_per_length = Some(per_length);
        }
    }
    if let Some(a) = t.front_axle {
        out.stop = Some(axle_stop_properties(t, &a, model.preset, w, &mut notes));
    }
    out.notes = notes;
    Ok(out)
}

/// The contact model's own options: the friction override and the track points.
fn check_options(model: &ContactModel) -> Result<(), Rigid3dError> {
    if let Some(mu) = model.friction {
        if !(mu.is_finite() && mu > 0.0 && mu <= 3.0) {
            return Err(Rigid3dError::invalid("friction", mu, "must lie in (0, 3]"));
        }
    }
    if model.track_points_per_row < 2 || model.track_points_per_row > 200 {
        return Err(Rigid3dError::invalid(
            "track_points_per_row",
            model.track_points_per_row,
            "must lie between 2 and 200",
        ));
    }
    Ok(())
}

/// Which of the tractor file's contact values the model uses (and the
/// friction option that overrides them all).
struct ValueChoice<'a> {
    model: &'a ContactModel,
    friction_override: Option<Sourced>,
}

impl ValueChoice<'_> {
    /// A stiffness or length from the file, if file values are used.
    fn file(&self, v: Option<f64>) -> Option<Sourced> {
        self.read(v, true)
    }

    /// A damping value from the file, if file dampings are used.
    fn damping(&self, v: Option<f64>) -> Option<Sourced> {
        self.read(v, self.model.file_damping)
    }

    /// The friction: the option, else the file's (if file frictions are
    /// used), else the preset's.
    fn friction(&self, v: Option<f64>, preset: f64) -> Sourced {
        self.friction_override
            .or(self.read(v, self.model.file_friction))
            .unwrap_or(Sourced::preset(preset))
    }

    fn read(&self, v: Option<f64>, kind_used: bool) -> Option<Sourced> {
        if self.model.use_file_values && kind_used {
            v.map(|value| Sourced {
                value,
                source: ValueSource::TractorFile,
            })
        } else {
            None
        }
    }
}

/// One tyre's contact properties under its static `load` (N; `w` the
/// tractor's weight, `stiff_deflection` the no-sideslip preset's deflection, m).
fn tyre_properties(
    values: &ValueChoice,
    tyre: &Tyre,
    load: f64,
    w: f64,
    stiff_deflection: f64,
    name: &str,
    notes: &mut Vec<String>,
) -> PointProperties {
    let model = values.model;
    let m_share = load / STANDARD_GRAVITY;
    let (k_preset, kt_preset, ratio, mu_preset) = match model.preset {
        ContactPreset::NoSideslip => {
            // Equal stiffness at every wheel, as the quasi-static method shares load.
            let k = 0.25 * w / stiff_deflection;
            (k, k, 1.0, NO_SIDESLIP_FRICTION)
        }
        ContactPreset::Realistic => {
            let k = load / (REALISTIC_TYRE_DEFLECTION_FRACTION * tyre.radius);
            (k, 0.6 * k, 0.1, 0.8)
        }
    };
    let kn = values
        .file(tyre.vertical_stiffness)
        .unwrap_or(Sourced::preset(k_preset));
    let cn = values
        .damping(tyre.vertical_damping)
        .unwrap_or(Sourced::preset(critical(ratio, kn.value, m_share)));
    let kt = values
        .file(tyre.lateral_stiffness)
        .unwrap_or(Sourced::preset(kt_preset));
    let ct = Sourced::preset(critical(ratio, kt.value, m_share));
    let mu = values.friction(tyre.friction, mu_preset);
    // Cornering stiffness per unit load c_α gives C_α = c_α·F_z and σ = C_α / k_lat.
    let sigma = match values.file(tyre.cornering_stiffness) {
        Some(c) => Sourced {
            value: c.value * load / kt.value,
            source: ValueSource::TractorFile,
        },
        None => Sourced::preset(0.6 * tyre.radius),
    };
    if kn.source == ValueSource::Preset {
        notes.push(match model.preset {
            ContactPreset::NoSideslip => format!(
                "{name} tyre: normal stiffness {:.4e} N/m so that a quarter of the weight deflects it {:.3e} m (2e-5 of the narrowest track)",
                kn.value, stiff_deflection
            ),
            ContactPreset::Realistic => format!(
                "{name} tyre: normal stiffness {:.4e} N/m so that its static load {:.1} N deflects it 4 % of its radius",
                kn.value, load
            ),
        });
    }
    PointProperties {
        normal_stiffness: kn,
        normal_damping: cn,
        tangential_stiffness: kt,
        tangential_damping: ct,
        friction: mu,
        relaxation_length: sigma,
    }
}

/// The properties of one track point and the track's stiffness per length
/// (the weight `w`, N, shared by every point of the four rows).
fn track_properties(
    values: &ValueChoice,
    t: &Tractor,
    tr: &Tracks,
    w: f64,
    stiff_deflection: f64,
    notes: &mut Vec<String>,
) -> (PointProperties, Sourced) {
    let model = values.model;
    let n = model.track_points_per_row;
    let points = 4 * n;
    let per_point_length = tr.contact_length / (2 * n) as f64; // two rows share a track's length
    let load = w / points as f64;
    let m_share = t.mass / points as f64;
    let (k_point, kt_ratio, ratio, mu_preset) = match model.preset {
        ContactPreset::NoSideslip => (load / stiff_deflection, 1.0, 1.0, NO_SIDESLIP_FRICTION),
        ContactPreset::Realistic => (load / (REALISTIC_TRACK_SINKAGE_FRACTION * tr.shoe_width), 0.5, 0.3, 0.7),
    };
    let per_length = values
        .file(tr.stiffness_per_length)
        .unwrap_or(Sourced::preset(k_point / per_point_length));
    let kn = Sourced {
        value: per_length.value * per_point_length,
        source: per_length.source,
    };
    let cn = match values.damping(tr.damping_per_length) {
        Some(c) => Sourced {
            value: c.value * per_point_length,
            source: c.source,
        },
        None => Sourced::preset(critical(ratio, kn.value, m_share)),
    };
    let kt = Sourced::preset(kt_ratio * kn.value);
    let ct = Sourced::preset(critical(ratio, kt.value, m_share));
    let mu = values.friction(tr.friction, mu_preset);
    if per_length.source == ValueSource::Preset {
        notes.push(match model.preset {
            ContactPreset::NoSideslip => format!(
                "track: {:.4e} N/m per point so that each of the {points} points deflects {:.3e} m under its share of the weight (2e-5 of the inner track width)",
                kn.value, stiff_deflection
            ),
            ContactPreset::Realistic => format!(
                "track: {:.4e} N/m per point so that the tractor sinks 1 % of the shoe width ({:.3e} m)",
                kn.value,
                REALISTIC_TRACK_SINKAGE_FRACTION * tr.shoe_width
            ),
        });
    }
    notes.push(format!(
        "track: {n} points per row at the inner and outer shoe edges, from the rear to the front end of the ground run; the points move with the belt"
    ));
    let point = PointProperties {
        normal_stiffness: kn,
        normal_damping: cn,
        tangential_stiffness: kt,
        tangential_damping: ct,
        friction: mu,
        // A shoe carries its shear deflection over the whole ground run.
        relaxation_length: Sourced::preset(tr.contact_length),
    };
    (point, per_length)
}

/// The oscillation stop of a pivoting front axle: stiff enough that the full
/// roll moment of the weight `w` (N) deflects it by a small angle, critically
/// damped against the rear body's roll inertia about the pivot axis.
fn axle_stop_properties(
    t: &Tractor,
    a: &PivotingAxle,
    preset: ContactPreset,
    w: f64,
    notes: &mut Vec<String>,
) -> StopProperties {
    let half_track = t.wheels().map(|w| 0.5 * w.front_track).unwrap_or(0.5);
    let moment = w * half_track;
    let dev = match preset {
        ContactPreset::NoSideslip => 1e-4,
        ContactPreset::Realistic => 1e-3,
    };
    let stiffness = moment / dev;
    // Critical damping against the rear body's roll inertia about the pivot axis.
    let rb = t.rear_body();
    let arm = rb.cog - a.pivot;
    let roll_inertia = t.inertia[(0, 0)] + rb.mass * (arm.y * arm.y + arm.z * arm.z);
    let damping = critical(1.0, stiffness, roll_inertia.max(1e-12));
    notes.push(format!(
        "axle stop: {stiffness:.4e} N·m/rad so that the full roll moment {moment:.1} N·m deflects it {dev:e} rad; critical damping"
    ));
    StopProperties { stiffness, damping }
}
