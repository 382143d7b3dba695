//! The validated tractor: SI units and radians, every default resolved and
//! named, with the derived properties every analysis needs.

use nalgebra::{Matrix3, Vector2, Vector3};

use crate::configuration::AppliedLoad;
use crate::error::{parse_toml_schema, ModelError};
use crate::file::*;
use crate::geometry::{Body, ContactGroup, End, GroundContact, SupportPolygon};
use crate::layout::{track_label, TrackRow};
use crate::mass::{self, BallastSolution, MassProperties, Part};
use crate::validate;

/// Default steering lock of the inner front wheel, rad (35°).
pub const DEFAULT_MAX_STEER: f64 = 35.0 * std::f64::consts::PI / 180.0;

/// Where the inertia tensor came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InertiaSource {
    /// Given in `[mass]`.
    Given,
    /// Computed from `[[parts]]`.
    Parts,
    /// Estimated as a uniform box of the envelope.
    EnvelopeBox,
}

impl InertiaSource {
    /// `true` unless the file gave the inertia.
    pub fn is_estimate(self) -> bool {
        self != InertiaSource::Given
    }

    /// Words for outputs.
    pub fn describe(self) -> &'static str {
        match self {
            InertiaSource::Given => "given in the tractor file",
            InertiaSource::Parts => "estimated from the parts",
            InertiaSource::EnvelopeBox => "estimated as a uniform box of the envelope",
        }
    }
}

/// Overall dimensions, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    /// Length, m.
    pub length: f64,
    /// Width, m (centred on y = 0).
    pub width: f64,
    /// Height above ground, m.
    pub height: f64,
    /// Distance from the rearmost point forward to the origin, m.
    pub rear_overhang: f64,
}

impl Envelope {
    /// x of the rearmost point.
    pub fn x_min(&self) -> f64 {
        -self.rear_overhang
    }
    /// x of the foremost point.
    pub fn x_max(&self) -> f64 {
        self.length - self.rear_overhang
    }
    /// Centre of the envelope box.
    pub fn centre(&self) -> Vector3<f64> {
        Vector3::new(0.5 * (self.x_min() + self.x_max()), 0.0, 0.5 * self.height)
    }
    /// Is the point inside the box (with a tolerance)?
    pub fn contains(&self, p: &Vector3<f64>, tol: f64) -> bool {
        p.x >= self.x_min() - tol
            && p.x <= self.x_max() + tol
            && p.y.abs() <= 0.5 * self.width + tol
            && p.z >= -tol
            && p.z <= self.height + tol
    }
}

/// A tyre, SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tyre {
    /// Unloaded radius, m.
    pub radius: f64,
    /// Section width, m.
    pub width: f64,
    /// Radial stiffness, N/m.
    pub vertical_stiffness: Option<f64>,
    /// Radial damping, N·s/m.
    pub vertical_damping: Option<f64>,
    /// Lateral stiffness, N/m.
    pub lateral_stiffness: Option<f64>,
    /// Friction coefficient.
    pub friction: Option<f64>,
    /// Cornering stiffness per unit load, 1/rad.
    pub cornering_stiffness: Option<f64>,
    /// Rolling radius, m.
    pub rolling_radius: f64,
}

/// The load capacity of one tyre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TyreCapacity {
    /// Load capacity of one tyre, kg.
    pub load: f64,
    /// The speed it is rated at, m/s.
    pub speed: Option<f64>,
}

/// Permissible masses (`[mass]`), kg; `None` where the file gives none.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Limits {
    /// Permissible total mass, kg.
    pub total: Option<f64>,
    /// Permissible front axle load, kg.
    pub front_axle: Option<f64>,
    /// Permissible rear axle load, kg.
    pub rear_axle: Option<f64>,
    /// Load capacity of one front tyre.
    pub front_tyre: Option<TyreCapacity>,
    /// Load capacity of one rear tyre.
    pub rear_tyre: Option<TyreCapacity>,
}

/// Four-wheel running gear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wheels {
    /// Wheelbase, m.
    pub wheelbase: f64,
    /// Front track, m.
    pub front_track: f64,
    /// Rear track, m.
    pub rear_track: f64,
    /// Front tyre.
    pub front_tyre: Tyre,
    /// Rear tyre.
    pub rear_tyre: Tyre,
    /// Mass of both rear wheels, kg (`None` when not given).
    pub rear_wheels_mass: Option<f64>,
    /// Steering lock of the inner front wheel, rad.
    pub max_steer: f64,
}

/// Two-track running gear.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tracks {
    /// Gauge, centre to centre, m.
    pub gauge: f64,
    /// Ground contact length, m.
    pub contact_length: f64,
    /// Shoe width, m.
    pub shoe_width: f64,
    /// Sprocket axle height, m.
    pub sprocket_height: f64,
    /// Idler axle height, m.
    pub idler_height: f64,
    /// Normal stiffness per unit length, N/m².
    pub stiffness_per_length: Option<f64>,
    /// Normal damping per unit length, N·s/m².
    pub damping_per_length: Option<f64>,
    /// Friction coefficient.
    pub friction: Option<f64>,
}

/// Wheels or tracks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RunningGear {
    /// Four wheels.
    Wheeled(Wheels),
    /// Two tracks.
    Tracked(Tracks),
}

/// A pivoting (oscillating) front axle: revolute joint about the chassis x axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PivotingAxle {
    /// A point on the pivot axis (x = pivot x, y = 0, z = pivot height), m.
    pub pivot: Vector3<f64>,
    /// Oscillation limit each way, rad.
    pub limit: f64,
    /// Mass of the front body (axle with wheels), kg.
    pub mass: f64,
    /// CoG of the front body, m.
    pub cog: Vector3<f64>,
}

/// Published or measured results (SI units, radians).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Measured {
    /// Static sidelong falling angle, rad.
    pub falling_angle: Option<f64>,
    /// Its standard deviation, rad.
    pub falling_angle_std: Option<f64>,
    /// Side the slope fell to in the test.
    pub falling_side: Option<Side>,
    /// Upslope rear wheel lift angle, rad.
    pub rear_lift_angle: Option<f64>,
    /// Upslope front wheel lift angle, rad.
    pub front_lift_angle: Option<f64>,
    /// Fraction of weight on the front axle.
    pub front_axle_load_fraction: Option<f64>,
    /// Front axle load, N.
    pub front_axle_load: Option<f64>,
    /// Rear axle load, N.
    pub rear_axle_load: Option<f64>,
    /// Minimum turning radius, m.
    pub minimum_turning_radius: Option<f64>,
    /// Falling angle of the source's own simulation, rad.
    pub reference_simulation_falling_angle: Option<f64>,
    /// Turning radius of the source's own simulation, m.
    pub reference_simulation_turning_radius: Option<f64>,
    /// Free text.
    pub note: Option<String>,
}

/// A validated tractor. Build it with [`Tractor::from_toml_str`] or
/// [`Tractor::from_file`].
///
/// ```
/// let text = r#"
/// schema = "overturn.tractor.v1"
/// name = "box"
/// kind = "wheeled"
/// [mass]
/// total_kg = 1000.0
/// cog_m = [1.0, 0.0, 0.8]
/// [envelope]
/// length_m = 3.0
/// width_m = 1.6
/// height_m = 2.0
/// [wheels]
/// wheelbase_m = 2.0
/// front_track_m = 1.4
/// rear_track_m = 1.4
/// front_tyre = { radius_m = 0.4, width_m = 0.2 }
/// rear_tyre = { radius_m = 0.5, width_m = 0.3 }
/// "#;
/// let t = overturn_model::Tractor::from_toml_str(text, "box.toml").unwrap();
/// assert!((t.front_axle_load_fraction() - 0.5).abs() < 1e-12);
/// assert!(t.inertia_source.is_estimate());
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Tractor {
    /// Name.
    pub name: String,
    /// Where the numbers come from.
    pub source: Option<String>,
    /// Total mass, kg.
    pub mass: f64,
    /// Centre of gravity, m.
    pub cog: Vector3<f64>,
    /// Inertia tensor about the CoG, kg·m².
    pub inertia: Matrix3<f64>,
    /// Where the inertia came from.
    pub inertia_source: InertiaSource,
    /// Overall dimensions.
    pub envelope: Envelope,
    /// Wheels or tracks.
    pub gear: RunningGear,
    /// Pivoting front axle, if any.
    pub front_axle: Option<PivotingAxle>,
    /// Parts, with the solved ballast among them.
    pub parts: Vec<Part>,
    /// The solved ballast, if a part is marked `ballast = true`.
    pub ballast: Option<BallastSolution>,
    /// Published or measured results.
    pub measured: Measured,
    /// Defaults and estimates that were applied, in words.
    pub assumptions: Vec<String>,
    /// The `[rollplane]` block as given (roll-plane impact model, docs/methods.md §10);
    /// resolve its defaults with [`crate::rollplane::RollPlaneData::resolve`].
    pub rollplane: Option<crate::rollplane::RollPlaneSpec>,
    /// Permissible total mass and axle loads.
    pub limits: Limits,
    /// The loads on this tractor, already in its mass properties (empty: the bare tractor).
    pub loads: Vec<AppliedLoad>,
    /// The name of the configuration file this tractor comes from, if any.
    pub configuration: Option<String>,
    /// Scale denominator n of a 1:n scale model (`[scale_model] ratio`);
    /// `None` at full size. What is given at full size is scaled to it by
    /// [`Froude`](crate::Froude) (docs/methods.md §7).
    pub model_scale: Option<f64>,
}

impl Tractor {
    /// Parse and validate a tractor file. `what` names the file in messages.
    pub fn from_toml_str(text: &str, what: &str) -> Result<Tractor, ModelError> {
        let file: TractorFile = parse_toml_schema(text, what, TRACTOR_SCHEMA)?;
        Tractor::from_file(&file)
    }

    /// Validate a parsed tractor file: the bare tractor of its tables, then
    /// its `[[load]]` and `[[hitch_load]]` entries in their file positions.
    pub fn from_file(f: &TractorFile) -> Result<Tractor, ModelError> {
        if f.loads.is_empty() && f.hitch_loads.is_empty() {
            return Tractor::bare_from_file(f);
        }
        crate::configuration::Configuration::from_tractor_file(f)?.tractor(&Default::default())
    }

    /// [`Tractor::from_file`] of a file whose tables other than `[mass]` and
    /// `[[parts]]` are those `massless` was made of
    /// ([`MasslessTables::of`](crate::MasslessTables::of)): the same tractor,
    /// or the same problems, from the checks of only what those two tables
    /// meet (a study's cases that edit only them).
    pub fn from_file_with(f: &TractorFile, massless: &crate::MasslessTables) -> Result<Tractor, ModelError> {
        if f.loads.is_empty() && f.hitch_loads.is_empty() {
            validate::tractor_with(f, Some(massless))
        } else {
            Tractor::from_file(f)
        }
    }

    /// The tractor of a file's tables without its loads.
    pub fn bare_from_file(f: &TractorFile) -> Result<Tractor, ModelError> {
        validate::tractor(f)
    }

    /// `wheeled` or `tracked`.
    pub fn kind(&self) -> TractorKind {
        match self.gear {
            RunningGear::Wheeled(_) => TractorKind::Wheeled,
            RunningGear::Tracked(_) => TractorKind::Tracked,
        }
    }

    /// The wheels, if wheeled.
    pub fn wheels(&self) -> Option<&Wheels> {
        match &self.gear {
            RunningGear::Wheeled(w) => Some(w),
            RunningGear::Tracked(_) => None,
        }
    }

    /// The tracks, if tracked.
    pub fn tracks(&self) -> Option<&Tracks> {
        match &self.gear {
            RunningGear::Tracked(t) => Some(t),
            RunningGear::Wheeled(_) => None,
        }
    }

    /// Whole-tractor mass properties.
    pub fn mass_properties(&self) -> MassProperties {
        MassProperties {
            mass: self.mass,
            cog: self.cog,
            inertia: self.inertia,
        }
    }

    /// The front body (pivoting axle assembly); zero mass when the axle is rigid.
    /// Its inertia is always an estimate ([`mass::front_axle_inertia_estimate`]).
    pub fn front_body(&self) -> MassProperties {
        match (self.front_axle, self.wheels()) {
            (Some(a), Some(w)) => MassProperties {
                mass: a.mass,
                cog: a.cog,
                inertia: mass::front_axle_inertia_estimate(a.mass, w.front_track, w.front_tyre.radius),
            },
            _ => MassProperties::zero(),
        }
    }

    /// The rear body: the tractor without the front axle assembly
    /// (`m_R = total − m_F`, CoG from the two). Its inertia is the tractor's
    /// less the front body's (estimated) and both parallel-axis terms; where
    /// that is not positive definite (an inconsistent estimate), the whole
    /// tractor's inertia is kept and the second value of the pair is `false`.
    /// Equals the whole tractor when the front axle is rigid.
    pub fn rear_body_with_flag(&self) -> (MassProperties, bool) {
        let f = self.front_body();
        if f.mass == 0.0 {
            return (self.mass_properties(), true);
        }
        let mass = self.mass - f.mass;
        let cog = rear_cog(self, f.cog, f.mass, mass);
        let ir = self.inertia
            - f.inertia
            - mass::parallel_axis(f.mass, f.cog - self.cog)
            - mass::parallel_axis(mass, cog - self.cog);
        let ir = 0.5 * (ir + ir.transpose());
        let ok = mass::is_positive_definite(&ir);
        (
            MassProperties {
                mass,
                cog,
                inertia: if ok { ir } else { self.inertia },
            },
            ok,
        )
    }

    /// The rear body's CoG ([`Tractor::rear_body`]'s), without its inertia.
    pub(crate) fn rear_body_cog(&self) -> Vector3<f64> {
        // The front body's mass and CoG as `front_body` gives them, without its inertia.
        match (self.front_axle, self.wheels()) {
            (Some(a), Some(_)) if a.mass != 0.0 => rear_cog(self, a.cog, a.mass, self.mass - a.mass),
            _ => self.cog,
        }
    }

    /// The rear body (see [`Tractor::rear_body_with_flag`]).
    pub fn rear_body(&self) -> MassProperties {
        self.rear_body_with_flag().0
    }

    /// Fore-and-aft reference length: wheelbase, or track contact length.
    pub fn base_length(&self) -> f64 {
        match self.gear {
            RunningGear::Wheeled(w) => w.wheelbase,
            RunningGear::Tracked(t) => t.contact_length,
        }
    }

    /// Fraction of the weight on the front axle (front end of the track
    /// contact) on level ground, from the CoG position.
    pub fn front_axle_load_fraction(&self) -> f64 {
        self.cog.x / self.base_length()
    }

    /// Fraction of the weight on the left wheels or track on level ground.
    /// For a wheeled tractor with unequal tracks, front and rear shares are
    /// each split by their own track.
    pub fn left_load_fraction(&self) -> f64 {
        match self.gear {
            RunningGear::Wheeled(w) => {
                let ff = self.front_axle_load_fraction();
                // Lateral split per axle: the CoG offset carried in proportion to each axle's load.
                ff * (0.5 + self.cog.y / w.front_track) + (1.0 - ff) * (0.5 + self.cog.y / w.rear_track)
            }
            RunningGear::Tracked(t) => 0.5 + self.cog.y / t.gauge,
        }
    }

    /// The ground contacts for the quasi-static methods, with the tractor level.
    ///
    /// Wheels are point contacts under the tyre centre planes. A track is the
    /// rectangle of its ground contact, represented by its four corners (two
    /// rows at the shoe edges): its corners define the support polygon exactly,
    /// and equal corner stiffnesses share load as a uniform elastic track would
    /// across its width to first order.
    pub fn ground_contacts(&self) -> Vec<GroundContact> {
        if let Some(corners) = self.corners() {
            // Relative stiffnesses share load between the four wheels: the
            // tyres' where both axles give one, else equal (a ratio of one
            // given stiffness to an assumed one would mean nothing).
            let both = self
                .wheels()
                .is_some_and(|w| w.front_tyre.vertical_stiffness.is_some() && w.rear_tyre.vertical_stiffness.is_some());
            return corners
                .iter()
                .enumerate()
                .map(|(group, c)| GroundContact {
                    label: c.label().into(),
                    position: c.position,
                    body: c.body,
                    side: c.side,
                    end: c.end,
                    group,
                    stiffness: if both {
                        c.tyre.vertical_stiffness.unwrap_or(1.0)
                    } else {
                        1.0
                    },
                })
                .collect();
        }
        let rows: Vec<TrackRow> = self.track_rows().into_iter().flatten().collect();
        // Per track: the rear end's outer and inner corner, then the front end's.
        let mut out = Vec::new();
        for (group, side) in Side::BOTH.into_iter().enumerate() {
            for end in [End::Rear, End::Front] {
                for row in rows.iter().filter(|r| r.side == side) {
                    out.push(GroundContact {
                        label: row.end_label(end),
                        position: row.end_point(end),
                        body: Body::Rear,
                        side,
                        end,
                        group,
                        stiffness: 1.0,
                    });
                }
            }
        }
        out
    }

    /// The named contact groups, indexed by [`GroundContact::group`]: the four
    /// wheels in the order of [`Tractor::corners`], or the right and the left track.
    pub fn contact_groups(&self) -> Vec<ContactGroup> {
        match self.gear {
            RunningGear::Wheeled(_) => self
                .corners()
                .into_iter()
                .flatten()
                .map(|c| ContactGroup {
                    label: c.label().into(),
                    side: c.side,
                    end: Some(c.end),
                    body: c.body,
                    centre: c.centre(),
                })
                .collect(),
            RunningGear::Tracked(t) => Side::BOTH
                .into_iter()
                .map(|side| ContactGroup {
                    label: track_label(side),
                    side,
                    end: None,
                    body: Body::Rear,
                    centre: Vector3::new(0.5 * t.contact_length, side.sign() * 0.5 * t.gauge, 0.0),
                })
                .collect(),
        }
    }

    /// Support polygon on level ground (convex hull of the ground contacts).
    pub fn support_polygon(&self) -> SupportPolygon {
        // The wheels' corners are the ground contacts' points, in their order,
        // without the contacts' labels (every case of a study validates this).
        if let Some(corners) = self.corners() {
            return SupportPolygon::from_points(&corners.map(|c| Vector2::new(c.position.x, c.position.y)));
        }
        let pts: Vec<Vector2<f64>> = self
            .ground_contacts()
            .iter()
            .map(|c| Vector2::new(c.position.x, c.position.y))
            .collect();
        SupportPolygon::from_points(&pts)
    }

    /// The same tractor with every length divided by `n` and every mass by
    /// `n³` (same materials): the geometric similarity of docs/methods.md §7. Inertia
    /// scales by `n⁵`; stiffnesses by `n²` so that every deflection scales
    /// with the lengths; damping by `n^2.5` (Froude time scale).
    pub fn scaled(&self, n: f64) -> Tractor {
        let l = 1.0 / n;
        let mscale = l.powi(3);
        let k = l * l;
        let cdamp = l.powf(2.5);
        let tyre = |t: Tyre| Tyre {
            radius: t.radius * l,
            width: t.width * l,
            vertical_stiffness: t.vertical_stiffness.map(|v| v * k),
            vertical_damping: t.vertical_damping.map(|v| v * cdamp),
            lateral_stiffness: t.lateral_stiffness.map(|v| v * k),
            friction: t.friction,
            cornering_stiffness: t.cornering_stiffness,
            rolling_radius: t.rolling_radius * l,
        };
        let gear = match self.gear {
            RunningGear::Wheeled(w) => RunningGear::Wheeled(Wheels {
                wheelbase: w.wheelbase * l,
                front_track: w.front_track * l,
                rear_track: w.rear_track * l,
                front_tyre: tyre(w.front_tyre),
                rear_tyre: tyre(w.rear_tyre),
                rear_wheels_mass: w.rear_wheels_mass.map(|m| m * mscale),
                max_steer: w.max_steer,
            }),
            RunningGear::Tracked(t) => RunningGear::Tracked(Tracks {
                gauge: t.gauge * l,
                contact_length: t.contact_length * l,
                shoe_width: t.shoe_width * l,
                sprocket_height: t.sprocket_height * l,
                idler_height: t.idler_height * l,
                // Per-length stiffness: total stiffness ∝ n⁻², length ∝ n⁻¹.
                stiffness_per_length: t.stiffness_per_length.map(|v| v * l),
                damping_per_length: t.damping_per_length.map(|v| v * l.powf(1.5)),
                friction: t.friction,
            }),
        };
        Tractor {
            name: format!("{} (1:{} scale)", self.name, fmt_num(n)),
            source: self.source.clone(),
            mass: self.mass * mscale,
            cog: self.cog * l,
            inertia: self.inertia * mscale * l * l,
            inertia_source: self.inertia_source,
            envelope: Envelope {
                length: self.envelope.length * l,
                width: self.envelope.width * l,
                height: self.envelope.height * l,
                rear_overhang: self.envelope.rear_overhang * l,
            },
            gear,
            front_axle: self.front_axle.map(|a| PivotingAxle {
                pivot: a.pivot * l,
                limit: a.limit,
                mass: a.mass * mscale,
                cog: a.cog * l,
            }),
            parts: self
                .parts
                .iter()
                .map(|p| Part {
                    name: p.name.clone(),
                    solid: p.solid.scaled(l),
                    centre: p.centre * l,
                    mass: p.mass * mscale,
                    density: p.density,
                    infill: p.infill,
                    ballast: p.ballast,
                })
                .collect(),
            ballast: self.ballast.as_ref().map(|b| BallastSolution {
                mass: b.mass * mscale,
                centre: b.centre * l,
            }),
            measured: Measured::default(),
            assumptions: self.assumptions.clone(),
            rollplane: self.rollplane.as_ref().map(|r| r.scaled(l)),
            limits: Limits {
                total: self.limits.total.map(|m| m * mscale),
                front_axle: self.limits.front_axle.map(|m| m * mscale),
                rear_axle: self.limits.rear_axle.map(|m| m * mscale),
                front_tyre: self.limits.front_tyre.map(|c| TyreCapacity {
                    load: c.load * mscale,
                    speed: c.speed.map(|v| v * l.sqrt()),
                }),
                rear_tyre: self.limits.rear_tyre.map(|c| TyreCapacity {
                    load: c.load * mscale,
                    speed: c.speed.map(|v| v * l.sqrt()),
                }),
            },
            loads: self.loads.iter().map(|a| a.scaled(l)).collect(),
            configuration: self.configuration.clone(),
            model_scale: Some(self.model_scale.unwrap_or(1.0) * n).filter(|&n| n != 1.0),
        }
    }

    /// The mirror image in the x–z plane (left and right swapped).
    pub fn mirrored(&self) -> Tractor {
        let flip = |v: Vector3<f64>| Vector3::new(v.x, -v.y, v.z);
        let s = Matrix3::from_diagonal(&Vector3::new(1.0, -1.0, 1.0));
        let mut t = self.clone();
        t.name = format!("{} (mirrored)", self.name);
        t.cog = flip(self.cog);
        t.inertia = s * self.inertia * s;
        t.front_axle = self.front_axle.map(|a| PivotingAxle {
            pivot: flip(a.pivot),
            cog: flip(a.cog),
            ..a
        });
        for p in &mut t.parts {
            p.centre = flip(p.centre);
        }
        if let Some(b) = &mut t.ballast {
            b.centre = flip(b.centre);
        }
        t.measured.falling_side = self.measured.falling_side.map(Side::other);
        t.rollplane = self.rollplane.as_ref().map(|r| r.mirrored());
        for a in &mut t.loads {
            a.cog = flip(a.cog);
        }
        t
    }
}

/// A number without trailing zeros.
pub fn fmt_num(v: f64) -> String {
    // Fixed notation of 1e300 is 301 digits.
    if v.is_finite() && v.abs() >= 1e12 {
        return format!("{v:e}");
    }
    let s = format!("{v:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// The rear body's CoG: the tractor's less the front body's (`front_cog`,
/// `front_mass`); `mass` is the rear body's.
fn rear_cog(t: &Tractor, front_cog: Vector3<f64>, front_mass: f64, mass: f64) -> Vector3<f64> {
    (t.cog * t.mass - front_cog * front_mass) / mass
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A minimal valid wheeled tractor; tests append blocks to it.
    pub(crate) const BASE: &str = r#"
schema = "overturn.tractor.v1"
name = "t"
kind = "wheeled"
[mass]
total_kg = 1000.0
cog_m = [0.8, 0.0, 0.7]
[envelope]
length_m = 3.0
width_m = 1.6
height_m = 2.0
[wheels]
wheelbase_m = 2.0
front_track_m = 1.4
rear_track_m = 1.4
front_tyre = { radius_m = 0.4, width_m = 0.2 }
rear_tyre = { radius_m = 0.5, width_m = 0.3 }
"#;

    fn err(text: &str) -> String {
        Tractor::from_toml_str(text, "t.toml").unwrap_err().to_string()
    }

    #[test]
    fn base_is_valid() {
        let t = Tractor::from_toml_str(BASE, "t.toml").unwrap();
        assert!((t.front_axle_load_fraction() - 0.4).abs() < 1e-12);
        assert_eq!(t.ground_contacts().len(), 4);
        assert!((t.support_polygon().area() - 2.8).abs() < 1e-12);
    }

    #[test]
    fn corners_groups_and_contacts_share_one_layout() {
        let t = Tractor::from_toml_str(BASE, "t.toml").unwrap();
        let corners = t.corners().unwrap();
        let labels = corners.map(|c| c.label());
        assert_eq!(labels, ["rear-right", "rear-left", "front-right", "front-left"]);
        for ((c, g), p) in corners.iter().zip(t.contact_groups()).zip(t.ground_contacts()) {
            assert_eq!((g.label.as_str(), g.side, g.end), (c.label(), c.side, Some(c.end)));
            assert_eq!(
                (p.label.as_str(), p.side, p.end, p.position),
                (c.label(), c.side, c.end, c.position)
            );
            assert_eq!(c.position.y.signum(), c.side.sign());
        }
        assert!(t.track_rows().is_none());
    }

    #[test]
    fn negative_mass_is_named() {
        let e = err(&BASE.replace("total_kg = 1000.0", "total_kg = -5.0"));
        assert!(
            e.contains("mass.total_kg") && e.contains("-5") && e.contains("greater than zero"),
            "{e}"
        );
    }

    #[test]
    fn nan_is_rejected() {
        let e = err(&BASE.replace("cog_m = [0.8, 0.0, 0.7]", "cog_m = [nan, 0.0, 0.7]"));
        assert!(e.contains("mass.cog_m[0]") && e.contains("finite"), "{e}");
    }

    #[test]
    fn cog_outside_envelope() {
        let e = err(&BASE.replace("cog_m = [0.8, 0.0, 0.7]", "cog_m = [0.8, 0.0, 2.5]"));
        assert!(e.contains("inside the envelope"), "{e}");
    }

    #[test]
    fn cog_outside_support_polygon() {
        let e = err(&BASE.replace("cog_m = [0.8, 0.0, 0.7]", "cog_m = [2.3, 0.0, 0.7]"));
        assert!(e.contains("support polygon"), "{e}");
    }

    #[test]
    fn heavy_front_axle() {
        let text = format!(
            "{BASE}[front_axle]\npivot_height_m = 0.5\noscillation_limit_deg = 10.0\nmass_kg = 1200.0\ncog_m = [2.0, 0.0, 0.4]\n"
        );
        let e = err(&text);
        assert!(e.contains("front_axle.mass_kg") && e.contains("lighter"), "{e}");
    }

    #[test]
    fn missing_wheels_block() {
        let text = BASE.split("[wheels]").next().unwrap().to_string();
        let e = err(&text);
        assert!(e.contains("`wheels`") && e.contains("requires"), "{e}");
    }

    #[test]
    fn rear_body_split() {
        let text = format!(
            "{BASE}[front_axle]\npivot_height_m = 0.5\noscillation_limit_deg = 10.0\nmass_kg = 200.0\ncog_m = [2.0, 0.0, 0.4]\n"
        );
        let t = Tractor::from_toml_str(&text, "t.toml").unwrap();
        let r = t.rear_body();
        assert!((r.mass - 800.0).abs() < 1e-12);
        assert!((r.cog.x - (800.0 - 400.0) / 800.0).abs() < 1e-12);
    }

    #[test]
    fn parts_with_ballast() {
        let text = format!(
            "{BASE}[[parts]]\nname = \"body\"\nshape = \"box\"\nsize_m = [2.0, 1.0, 1.0]\ncentre_m = [1.0, 0.0, 1.0]\nmaterial = \"pla\"\ninfill = 0.1\n[[parts]]\nname = \"ballast\"\nshape = \"point\"\nballast = true\n"
        );
        let t = Tractor::from_toml_str(&text, "t.toml").unwrap();
        let b = t.ballast.as_ref().unwrap();
        assert!((b.mass - (1000.0 - 248.0)).abs() < 1e-9);
        assert_eq!(t.inertia_source, InertiaSource::Parts);
    }

    #[test]
    fn axle_loads_give_the_cogs_x() {
        let text = BASE.replace(
            "cog_m = [0.8, 0.0, 0.7]",
            "front_axle_load_kg = 400.0\nrear_axle_load_kg = 600.0\ncog_height_m = 0.7",
        );
        let t = Tractor::from_toml_str(&text, "t.toml").unwrap();
        // x = 2.0 m × 400 / 1000, the CoG of BASE.
        assert!((t.cog - Vector3::new(0.8, 0.0, 0.7)).norm() < 1e-12, "{}", t.cog);
        assert!(t.assumptions.iter().any(|a| a.contains("from the axle loads")));
        // Both given and agreeing within 0.5 % of the mass (4 kg of 1000 kg) is fine.
        let both = BASE.replace(
            "cog_m = [0.8, 0.0, 0.7]",
            "cog_m = [0.8, 0.0, 0.7]\nfront_axle_load_kg = 404.0\nrear_axle_load_kg = 596.0",
        );
        assert!(Tractor::from_toml_str(&both, "t.toml").is_ok());
    }

    #[test]
    fn inconsistent_axle_loads_are_named() {
        // 410 kg against the 400 kg of cog_m: 1 % of the total.
        let e = err(&BASE.replace(
            "cog_m = [0.8, 0.0, 0.7]",
            "cog_m = [0.8, 0.0, 0.7]\nfront_axle_load_kg = 410.0\nrear_axle_load_kg = 590.0",
        ));
        assert!(
            e.contains("mass.front_axle_load_kg, mass.cog_m") && e.contains("410") && e.contains("0.5 %"),
            "{e}"
        );
        let e = err(&BASE.replace(
            "cog_m = [0.8, 0.0, 0.7]",
            "front_axle_load_kg = 400.0\nrear_axle_load_kg = 700.0\ncog_height_m = 0.7",
        ));
        assert!(
            e.contains("mass.front_axle_load_kg + mass.rear_axle_load_kg")
                && e.contains("1100")
                && e.contains("mass.total_kg"),
            "{e}"
        );
        let e = err(&BASE.replace(
            "cog_m = [0.8, 0.0, 0.7]",
            "front_axle_load_kg = 400.0\ncog_height_m = 0.7",
        ));
        assert!(e.contains("mass.rear_axle_load_kg") && e.contains("missing"), "{e}");
        let e = err(&BASE.replace(
            "cog_m = [0.8, 0.0, 0.7]",
            "front_axle_load_kg = 400.0\nrear_axle_load_kg = 600.0",
        ));
        assert!(e.contains("mass.cog_height_m") && e.contains("missing"), "{e}");
        let e = err(&BASE.replace("cog_m = [0.8, 0.0, 0.7]", ""));
        assert!(e.contains("mass.cog_m") && e.contains("missing"), "{e}");
    }

    #[test]
    fn limits_and_tyre_capacities() {
        let text = BASE
            .replace(
                "total_kg = 1000.0",
                "total_kg = 1000.0\npermissible_total_kg = 1500.0\npermissible_front_axle_load_kg = 700.0",
            )
            .replace(
                "front_tyre = { radius_m = 0.4, width_m = 0.2 }",
                "front_tyre = { radius_m = 0.4, width_m = 0.2, load_capacity_kg = 450.0, load_capacity_speed_km_h = 40.0 }",
            );
        let t = Tractor::from_toml_str(&text, "t.toml").unwrap();
        assert_eq!(t.limits.total, Some(1500.0));
        assert_eq!(t.limits.rear_axle, None);
        let front = t.limits.front_tyre.unwrap();
        assert_eq!(front.load, 450.0);
        assert!((front.speed.unwrap() - 40.0 / 3.6).abs() < 1e-12);
        let e = err(&BASE.replace(
            "front_tyre = { radius_m = 0.4, width_m = 0.2 }",
            "front_tyre = { radius_m = 0.4, width_m = 0.2, load_capacity_speed_km_h = 40.0 }",
        ));
        assert!(
            e.contains("wheels.front_tyre.load_capacity_speed_km_h") && e.contains("load_capacity_kg"),
            "{e}"
        );
        let e = err(&BASE.replace("total_kg = 1000.0", "total_kg = 1000.0\npermissible_total_kg = -1.0"));
        assert!(
            e.contains("mass.permissible_total_kg") && e.contains("greater than zero"),
            "{e}"
        );
    }

    #[test]
    fn scaled_halves_lengths() {
        let t = Tractor::from_toml_str(BASE, "t.toml").unwrap();
        let s = t.scaled(2.0);
        assert!((s.mass - 125.0).abs() < 1e-12);
        assert!((s.cog.z - 0.35).abs() < 1e-12);
        // The scaled tractor is a 1:2 model; scaled back it is full size.
        assert_eq!(s.model_scale, Some(2.0));
        assert_eq!(s.scaled(0.5).model_scale, None);
    }

    /// `[scale_model]`: the ratio's range (a reciprocal named as such), its
    /// full-size tractor a tractor's mass, 1:1 as full size.
    #[test]
    fn scale_model_is_checked() {
        let with = |ratio: &str| BASE.replace("[mass]", &format!("[scale_model]\nratio = {ratio}\n[mass]"));
        let t = Tractor::from_toml_str(&with("2"), "t.toml").unwrap();
        assert_eq!(t.model_scale, Some(2.0));
        assert_eq!(Tractor::from_toml_str(&with("1"), "t.toml").unwrap().model_scale, None);
        let e = err(&with("0.05"));
        assert!(
            e.contains("`scale_model.ratio` = 0.05") && e.contains("a 1:20 model is ratio = 20"),
            "{e}"
        );
        let e = err(&with("nan"));
        assert!(e.contains("scale_model.ratio") && e.contains("from 1 to 1000"), "{e}");
        // 1000 kg at 1:100 would be a 1e9 kg tractor.
        let e = err(&with("100"));
        assert!(
            e.contains("`scale_model.ratio` = 100") && e.contains("1000000000 kg"),
            "{e}"
        );
        let e = err(&with("2").replace("ratio = 2", "ratio = 2\nscale = 3"));
        assert!(e.contains("unknown key `scale`, expected `ratio`"), "{e}");
    }
}
