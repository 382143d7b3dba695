//! Configurations: the tractor with its implements, ballast and payloads
//! (`[[load]]`) and hitch loads (`[[hitch_load]]`), from the tractor file
//! itself or from an `overturn.configuration.v1` file that names one.
//!
//! A load joins the mass properties of the body that carries it
//! (docs/methods.md §12): every load the whole tractor's mass, CoG and
//! inertia (parallel-axis theorem); a load `carried_by = "front_axle"` also
//! the pivoting front axle's mass and CoG; `carried_by = "rear_wheels"` also
//! `wheels.rear_wheels_mass_kg` where the file gives it (wheel weights turn
//! with the wheels). A hitch load's vertical force `F` is a point mass
//! `F/g₀` on the rear body. With no loads the tractor is the bare one, bit
//! for bit.

use std::collections::BTreeMap;

use nalgebra::{Matrix3, Vector3};

use crate::error::{parse_toml_schema, Checker, ModelError};
use crate::file::{Carrier, ConfigurationFile, HitchLoadBlock, LoadBlock, LoadKind, TractorFile, CONFIGURATION_SCHEMA};
use crate::geometry::STANDARD_GRAVITY;
use crate::mass::{MassProperties, Solid};
use crate::tractor::{Envelope, Measured, RunningGear, Tractor};
use crate::validate;

/// Bulk density that sizes a load given neither `size_m` nor `inertia_kg_m2`
/// for the envelope check, kg/m³ (a mower or a sprayer is mostly air).
pub const NOMINAL_LOAD_DENSITY: f64 = 250.0;

/// The positions chosen for the loads: load name → position name. A load
/// not named here stands at its file position (`position`, else `cog_m`).
pub type Positions = BTreeMap<String, String>;

/// Where a load's inertia came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LoadInertia {
    /// `inertia_kg_m2`.
    Given,
    /// A uniform box of `size_m`.
    SizeBox,
    /// A point mass (neither given).
    Point,
}

/// A validated `[[load]]` entry, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Load {
    /// Name, unique in the configuration.
    pub name: String,
    /// What it is.
    pub kind: LoadKind,
    /// Mass, kg.
    pub mass: f64,
    /// CoG when no position is chosen (`cog_m`), m.
    pub cog: Vector3<f64>,
    /// Inertia tensor about its own CoG, kg·m².
    pub inertia: Matrix3<f64>,
    /// Where the inertia came from.
    pub inertia_source: LoadInertia,
    /// The body that carries it.
    pub carrier: Carrier,
    /// Named positions and their CoGs, m (alphabetical).
    pub positions: Vec<(String, Vector3<f64>)>,
    /// The position the file chooses (`position`), if any.
    pub position: Option<String>,
    /// `true` for a load of the configuration file (not of the tractor file).
    pub from_configuration: bool,
}

impl Load {
    /// The CoG at a position (`None`: the file's choice, else `cog_m`).
    pub fn cog_at(&self, position: Option<&str>) -> Option<Vector3<f64>> {
        match position.or(self.position.as_deref()) {
            None => Some(self.cog),
            Some(p) => self.positions.iter().find(|(n, _)| n == p).map(|(_, c)| *c),
        }
    }

    /// The names of its positions.
    pub fn position_names(&self) -> Vec<&str> {
        self.positions.iter().map(|(n, _)| n.as_str()).collect()
    }
}

/// A validated `[[hitch_load]]`, SI.
#[derive(Debug, Clone, PartialEq)]
pub struct HitchLoad {
    /// Name, unique in the configuration.
    pub name: String,
    /// Where the vertical force acts, m.
    pub point: Vector3<f64>,
    /// The force, downwards, N.
    pub force: f64,
    /// `true` for a hitch load of the configuration file.
    pub from_configuration: bool,
}

/// A load as it is on a [`Tractor`]: already part of its mass properties.
#[derive(Debug, Clone, PartialEq)]
pub struct AppliedLoad {
    /// Name.
    pub name: String,
    /// What it is; `None` for a hitch load.
    pub kind: Option<LoadKind>,
    /// The body that carries it in the model (a front-axle load on a rigid
    /// axle is on the rear body, the one body).
    pub carrier: Carrier,
    /// Mass, kg (a hitch load's `F/g₀`).
    pub mass: f64,
    /// CoG, m.
    pub cog: Vector3<f64>,
    /// The position chosen, if any.
    pub position: Option<String>,
}

impl AppliedLoad {
    /// Scaled by the length factor `l` (mass by `l³`).
    pub fn scaled(&self, l: f64) -> AppliedLoad {
        AppliedLoad {
            mass: self.mass * l.powi(3),
            cog: self.cog * l,
            ..self.clone()
        }
    }
}

/// A bare tractor and the loads it may carry, each in one of its positions.
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    /// The configuration file's `name` (`None`: the loads of a tractor file).
    pub name: Option<String>,
    /// The configuration file's `tractor` as written.
    pub tractor_file: Option<String>,
    /// The tractor without any load.
    pub bare: Tractor,
    /// The loads of the tractor file, then those of the configuration file.
    pub loads: Vec<Load>,
    /// Hitch loads, in the same order.
    pub hitch_loads: Vec<HitchLoad>,
}

/// `true` when a TOML text says `schema = "overturn.configuration.v1"`.
pub fn is_configuration(text: &str) -> bool {
    text.parse::<toml::Table>()
        .ok()
        .and_then(|t| {
            t.get("schema")
                .and_then(|s| s.as_str().map(|s| s == CONFIGURATION_SCHEMA))
        })
        .unwrap_or(false)
}

impl Configuration {
    /// Parse a configuration file (its tractor is read by the caller:
    /// [`ConfigurationFile::tractor`], relative to the configuration file).
    pub fn parse(text: &str, what: &str) -> Result<ConfigurationFile, ModelError> {
        parse_toml_schema(text, what, CONFIGURATION_SCHEMA)
    }

    /// The bare tractor of a tractor file and the file's own loads.
    pub fn from_tractor_file(f: &TractorFile) -> Result<Configuration, ModelError> {
        let bare = Tractor::bare_from_file(f)?;
        let mut c = Checker::new();
        let mut conf = Configuration {
            name: None,
            tractor_file: None,
            bare,
            loads: Vec::new(),
            hitch_loads: Vec::new(),
        };
        conf.add_blocks(&mut c, &f.loads, &f.hitch_loads, false);
        c.finish()?;
        Ok(conf)
    }

    /// Add a configuration file's loads (errors name its keys).
    pub fn with_file(mut self, f: &ConfigurationFile) -> Result<Configuration, ModelError> {
        let mut c = Checker::new();
        c.schema(&f.schema, CONFIGURATION_SCHEMA);
        if f.name.trim().is_empty() {
            c.push("name", "\"\"", "must not be empty");
        }
        self.add_blocks(&mut c, &f.loads, &f.hitch_loads, true);
        c.finish()?;
        self.name = Some(f.name.clone());
        self.tractor_file = Some(f.tractor.clone());
        Ok(self)
    }

    fn add_blocks(&mut self, c: &mut Checker, loads: &[LoadBlock], hitch: &[HitchLoadBlock], from_configuration: bool) {
        let envelope = self.bare.envelope;
        for (i, b) in loads.iter().enumerate() {
            let key = format!("load[{i}]");
            if let Some(l) = load_block(c, &key, b, &envelope, from_configuration) {
                self.unique_name(c, &key, &l.name);
                self.loads.push(l);
            }
        }
        for (i, b) in hitch.iter().enumerate() {
            let key = format!("hitch_load[{i}]");
            if let Some(h) = hitch_load_block(c, &key, b, &envelope, from_configuration) {
                self.unique_name(c, &key, &h.name);
                self.hitch_loads.push(h);
            }
        }
    }

    fn unique_name(&self, c: &mut Checker, key: &str, name: &str) {
        let taken = self
            .loads
            .iter()
            .map(|l| &l.name)
            .chain(self.hitch_loads.iter().map(|h| &h.name));
        if taken.filter(|n| *n == name).count() > 0 {
            c.push(
                format!("{key}.name"),
                format!("{name:?}"),
                "must be unique among the loads and hitch loads of the tractor and configuration files",
            );
        }
    }

    /// `true` without loads and hitch loads.
    pub fn is_bare(&self) -> bool {
        self.loads.is_empty() && self.hitch_loads.is_empty()
    }

    /// The load named `name`.
    pub fn load(&self, name: &str) -> Option<&Load> {
        self.loads.iter().find(|l| l.name == name)
    }

    /// Positions from the command line's choices: `LOAD=POSITION`, or
    /// `POSITION` alone where exactly one load defines a position of that
    /// name. Errors name the key `position`.
    pub fn choose(&self, choices: &[String]) -> Result<Positions, ModelError> {
        let mut c = Checker::new();
        let mut out = Positions::new();
        for choice in choices {
            let (load, position) = match choice.split_once('=') {
                Some((l, p)) => (l.trim().to_string(), p.trim().to_string()),
                None => {
                    let p = choice.trim();
                    let having: Vec<&Load> = self.loads.iter().filter(|l| l.cog_at(Some(p)).is_some()).collect();
                    match having.as_slice() {
                        [l] => (l.name.clone(), p.to_string()),
                        [] => {
                            c.push(
                                "position",
                                format!("{choice:?}"),
                                format!("no load defines this position ({})", self.position_list()),
                            );
                            continue;
                        }
                        many => {
                            let names: Vec<&str> = many.iter().map(|l| l.name.as_str()).collect();
                            c.push(
                                "position",
                                format!("{choice:?}"),
                                format!(
                                    "is ambiguous: loads {} all define it; write LOAD=POSITION",
                                    names.join(", ")
                                ),
                            );
                            continue;
                        }
                    }
                }
            };
            match self.load(&load) {
                None => c.push(
                    "position",
                    format!("{choice:?}"),
                    format!("names no load of the configuration ({})", self.position_list()),
                ),
                Some(l) if l.cog_at(Some(&position)).is_none() => c.push(
                    "position",
                    format!("{choice:?}"),
                    if l.positions.is_empty() {
                        format!("load \"{}\" defines no positions", l.name)
                    } else {
                        format!(
                            "load \"{}\" defines the positions {}",
                            l.name,
                            l.position_names().join(", ")
                        )
                    },
                ),
                Some(_) => {
                    if out.insert(load.clone(), position).is_some() {
                        c.push(
                            "position",
                            format!("{choice:?}"),
                            format!("load \"{load}\" is given a position twice"),
                        );
                    }
                }
            }
        }
        c.finish()?;
        Ok(out)
    }

    fn position_list(&self) -> String {
        let with: Vec<String> = self
            .loads
            .iter()
            .filter(|l| !l.positions.is_empty())
            .map(|l| format!("{}: {}", l.name, l.position_names().join(", ")))
            .collect();
        if with.is_empty() {
            "no load has named positions".into()
        } else {
            format!("positions: {}", with.join("; "))
        }
    }

    /// Every combination of the named positions (loads in file order, the
    /// first varying slowest; positions alphabetical); one empty choice when
    /// no load has positions.
    pub fn combinations(&self) -> Vec<Positions> {
        let mut out = vec![Positions::new()];
        for l in self.loads.iter().filter(|l| !l.positions.is_empty()) {
            out = out
                .into_iter()
                .flat_map(|p| {
                    l.positions.iter().map(move |(name, _)| {
                        let mut q = p.clone();
                        q.insert(l.name.clone(), name.clone());
                        q
                    })
                })
                .collect();
        }
        out
    }

    /// The tractor with every load on, at the positions chosen (others at
    /// their file positions). Errors: a position that is not the load's, or
    /// a combination that cannot stand on level ground.
    pub fn tractor(&self, positions: &Positions) -> Result<Tractor, ModelError> {
        let t = self.loaded(positions)?;
        if self.is_bare() {
            return Ok(t);
        }
        let mut c = Checker::new();
        let names: Vec<&str> = self
            .loads
            .iter()
            .map(|l| l.name.as_str())
            .chain(self.hitch_loads.iter().map(|h| h.name.as_str()))
            .collect();
        validate::standing(
            &mut c,
            &t,
            "load",
            format_args!(
                "{} (the loaded tractor's CoG [{:.4}, {:.4}, {:.4}] m)",
                names.join(", "),
                t.cog.x,
                t.cog.y,
                t.cog.z
            ),
            validate::Cause::Loads,
        );
        // The loaded tractor within the plausible ranges of a tractor file's
        // (docs/files.md): its mass, and its tyres or tracks under their loads.
        if !crate::plausible::MASS.contains(t.mass) {
            c.push(
                "load",
                format_args!("{} (the loaded tractor's mass {} kg)", names.join(", "), t.mass),
                crate::plausible::MASS.constraint(),
            );
        }
        validate::contact_deflection(&mut c, &t);
        c.finish()?;
        Ok(t)
    }

    /// [`Configuration::tractor`] without the check that it can stand: the
    /// mass properties of any combination, for the axle-load arithmetic.
    pub fn loaded(&self, positions: &Positions) -> Result<Tractor, ModelError> {
        let mut c = Checker::new();
        for (load, position) in positions {
            match self.load(load) {
                None => c.push(
                    "position",
                    format!("\"{load}={position}\""),
                    "names no load of the configuration",
                ),
                Some(l) if l.cog_at(Some(position)).is_none() => c.push(
                    "position",
                    format!("\"{load}={position}\""),
                    format!(
                        "load \"{load}\" defines the positions {}",
                        l.position_names().join(", ")
                    ),
                ),
                Some(_) => {}
            }
        }
        c.checkpoint()?;
        let mut t = self.bare.clone();
        if let Some(name) = &self.name {
            t.assumptions.push(format!(
                "configuration \"{name}\": the tractor \"{}\" ({}) with {} load(s) and {} hitch load(s)",
                self.bare.name,
                self.tractor_file.as_deref().unwrap_or("?"),
                self.loads.len(),
                self.hitch_loads.len()
            ));
            t.name = name.clone();
            t.configuration = Some(name.clone());
        }
        if self.is_bare() {
            return Ok(t);
        }
        let mut whole = vec![self.bare.mass_properties()];
        let mut on_front = Vec::new();
        let mut on_wheels = 0.0;
        let mut changed = false;
        let pivoting = t.front_axle.is_some();
        let wheels_mass = t.wheels().and_then(|w| w.rear_wheels_mass).is_some();
        for l in &self.loads {
            let chosen = positions.get(&l.name).map(String::as_str);
            let position = chosen.or(l.position.as_deref()).map(str::to_string);
            let cog = l.cog_at(chosen).expect("checked above");
            changed |= l.from_configuration || (chosen.is_some() && chosen != l.position.as_deref());
            let mp = MassProperties {
                mass: l.mass,
                cog,
                inertia: l.inertia,
            };
            whole.push(mp);
            let carrier = match l.carrier {
                Carrier::FrontAxle if pivoting => {
                    on_front.push(mp);
                    Carrier::FrontAxle
                }
                Carrier::FrontAxle => {
                    t.assumptions.push(format!(
                        "load \"{}\" is carried by the front axle, which is rigid: on the tractor's one body",
                        l.name
                    ));
                    Carrier::RearBody
                }
                Carrier::RearWheels => {
                    if wheels_mass {
                        on_wheels += l.mass;
                    } else {
                        t.assumptions.push(format!(
                            "load \"{}\" turns with the rear wheels, but wheels.rear_wheels_mass_kg is not given: it pitches with the body in the backward-rollover analysis",
                            l.name
                        ));
                    }
                    Carrier::RearWheels
                }
                Carrier::RearBody => Carrier::RearBody,
            };
            t.assumptions.push(format!(
                "load \"{}\" ({}, {} kg) on the {} at [{:.4}, {:.4}, {:.4}] m{}; inertia {}",
                l.name,
                l.kind.name(),
                l.mass,
                carrier.name().replace('_', " "),
                cog.x,
                cog.y,
                cog.z,
                position
                    .as_ref()
                    .map(|p| format!(" (position {p})"))
                    .unwrap_or_default(),
                match l.inertia_source {
                    LoadInertia::Given => "given",
                    LoadInertia::SizeBox => "of a uniform box of its size_m (estimate)",
                    LoadInertia::Point => "none (a point mass: no inertia_kg_m2 or size_m)",
                }
            ));
            t.loads.push(AppliedLoad {
                name: l.name.clone(),
                kind: Some(l.kind),
                carrier,
                mass: l.mass,
                cog,
                position,
            });
        }
        for h in &self.hitch_loads {
            changed |= h.from_configuration;
            let m = h.force / STANDARD_GRAVITY;
            whole.push(MassProperties {
                mass: m,
                cog: h.point,
                inertia: Matrix3::zeros(),
            });
            t.assumptions.push(format!(
                "hitch load \"{}\": {} N down at [{:.4}, {:.4}, {:.4}] m, a point mass of F/g0 = {m:.3} kg on the rear body (exact in the quasi-static analyses; the dynamic models move it with the tractor)",
                h.name, h.force, h.point.x, h.point.y, h.point.z
            ));
            t.loads.push(AppliedLoad {
                name: h.name.clone(),
                kind: None,
                carrier: Carrier::RearBody,
                mass: m,
                cog: h.point,
                position: None,
            });
        }
        let sum = MassProperties::sum(whole.iter());
        t.mass = sum.mass;
        t.cog = sum.cog;
        t.inertia = sum.inertia;
        if let Some(a) = t.front_axle.as_mut() {
            let front = MassProperties::sum(
                std::iter::once(&MassProperties {
                    mass: a.mass,
                    cog: a.cog,
                    inertia: Matrix3::zeros(),
                })
                .chain(on_front.iter()),
            );
            a.mass = front.mass;
            a.cog = front.cog;
        }
        if let RunningGear::Wheeled(w) = &mut t.gear {
            if let Some(m) = w.rear_wheels_mass.as_mut() {
                *m += on_wheels;
            }
        }
        if changed && t.measured != Measured::default() {
            t.measured = Measured::default();
            t.assumptions
                .push("the tractor file's measured values describe it without these loads: not compared".into());
        }
        Ok(t)
    }
}

/// The load's size for the envelope check: `size_m`, the box of equal
/// principal moments, or a cube of [`NOMINAL_LOAD_DENSITY`].
fn load_size(b: &LoadBlock) -> Vector3<f64> {
    if let Some(s) = b.size_m {
        return Vector3::from(s);
    }
    if let (Some(i), true) = (b.inertia_kg_m2, b.mass_kg > 0.0) {
        // A box's Ixx = m (sy² + sz²)/12, so sx² = 6 (Iyy + Izz − Ixx)/m.
        let m = b.mass_kg;
        let s = |a: f64, p: f64, q: f64| (6.0 * (p + q - a) / m).max(0.0).sqrt();
        return Vector3::new(s(i[0], i[1], i[2]), s(i[1], i[0], i[2]), s(i[2], i[0], i[1]));
    }
    Vector3::repeat((b.mass_kg.max(0.0) / NOMINAL_LOAD_DENSITY).cbrt())
}

/// How far `p` lies outside the envelope along each axis, m (0 inside).
fn outside(envelope: &Envelope, p: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(
        (envelope.x_min() - p.x).max(p.x - envelope.x_max()).max(0.0),
        (p.y.abs() - 0.5 * envelope.width).max(0.0),
        (p.z - envelope.height).max(0.0),
    )
}

fn point_in_reach(c: &mut Checker, key: &str, p: &[f64; 3], size: &Vector3<f64>, envelope: &Envelope) {
    if !c.finite_vec(key, p) {
        return;
    }
    let v = Vector3::from(*p);
    if v.z < 0.0 {
        c.push(key, format!("{p:?}"), "lies below the ground (z < 0)");
        return;
    }
    let out = outside(envelope, &v);
    let tol = validate::envelope_tolerance(envelope);
    if (0..3).any(|k| out[k] > size[k] + tol) {
        c.push(
            key,
            format!("{p:?}"),
            format!(
                "lies outside the envelope (x in [{:.4}, {:.4}], |y| <= {:.4}, z <= {:.4} m) by [{:.4}, {:.4}, {:.4}] m, more than the load's own size [{:.4}, {:.4}, {:.4}] m",
                envelope.x_min(),
                envelope.x_max(),
                0.5 * envelope.width,
                envelope.height,
                out.x,
                out.y,
                out.z,
                size.x,
                size.y,
                size.z
            ),
        );
    }
}

/// One `[[load]]`.
fn load_block(
    c: &mut Checker,
    key: &str,
    b: &LoadBlock,
    envelope: &Envelope,
    from_configuration: bool,
) -> Option<Load> {
    let ok_before = c.is_ok();
    if b.name.trim().is_empty() {
        c.push(format!("{key}.name"), "\"\"", "must not be empty");
    }
    c.non_negative(format_args!("{key}.mass_kg"), b.mass_kg);
    if let Some(s) = b.size_m {
        for (j, v) in s.iter().enumerate() {
            c.positive(format_args!("{key}.size_m[{j}]"), *v);
        }
    }
    if let Some(i) = b.inertia_kg_m2 {
        for (k, v) in ["Ixx", "Iyy", "Izz"].iter().zip(i) {
            c.non_negative(format_args!("{key}.inertia_kg_m2 ({k})"), v);
        }
        if i[0] + i[1] < i[2] || i[0] + i[2] < i[1] || i[1] + i[2] < i[0] {
            c.push(
                format!("{key}.inertia_kg_m2"),
                format!("{i:?}"),
                "principal moments must satisfy the triangle inequality (each at most the sum of the other two)",
            );
        }
    }
    if !c.is_ok() {
        return None;
    }
    // The reach guards against a point typed in the wrong unit. A load of
    // no mass (the first value of a mass sweep) changes nothing wherever it
    // is, and its size from the nominal density would be zero, so that a
    // point that its heavier self may reach would be refused.
    if b.mass_kg > 0.0 || b.size_m.is_some() {
        let size = load_size(b);
        point_in_reach(c, &format!("{key}.cog_m"), &b.cog_m, &size, envelope);
        for (name, p) in &b.positions {
            point_in_reach(c, &format!("{key}.positions.{name}"), p, &size, envelope);
        }
    }
    if let Some(p) = &b.position {
        if !b.positions.contains_key(p) {
            let names: Vec<&str> = b.positions.keys().map(String::as_str).collect();
            c.push(
                format!("{key}.position"),
                format!("{p:?}"),
                if names.is_empty() {
                    "the load defines no positions (give `positions`)".to_string()
                } else {
                    format!("must be one of the load's positions: {}", names.join(", "))
                },
            );
        }
    }
    if !c.is_ok() && ok_before {
        return None;
    }
    let (inertia, inertia_source) = match (b.inertia_kg_m2, b.size_m) {
        (Some(i), _) => (Matrix3::from_diagonal(&Vector3::from(i)), LoadInertia::Given),
        (None, Some(s)) => (Solid::Box(Vector3::from(s)).inertia(b.mass_kg), LoadInertia::SizeBox),
        (None, None) => (Matrix3::zeros(), LoadInertia::Point),
    };
    Some(Load {
        name: b.name.clone(),
        kind: b.kind,
        mass: b.mass_kg,
        cog: Vector3::from(b.cog_m),
        inertia,
        inertia_source,
        carrier: b.carried_by,
        positions: b
            .positions
            .iter()
            .map(|(n, p)| (n.clone(), Vector3::from(*p)))
            .collect(),
        position: b.position.clone(),
        from_configuration,
    })
}

/// One `[[hitch_load]]`.
fn hitch_load_block(
    c: &mut Checker,
    key: &str,
    b: &HitchLoadBlock,
    envelope: &Envelope,
    from_configuration: bool,
) -> Option<HitchLoad> {
    if b.name.trim().is_empty() {
        c.push(format!("{key}.name"), "\"\"", "must not be empty");
    }
    let ok = c.non_negative(format_args!("{key}.force_n"), b.force_n);
    // A hitch is at the tractor: its point within a tenth of the length of the envelope.
    let reach = Vector3::repeat(0.1 * envelope.length);
    point_in_reach(c, &format!("{key}.point_m"), &b.point_m, &reach, envelope);
    ok.then(|| HitchLoad {
        name: b.name.clone(),
        point: Vector3::from(b.point_m),
        force: b.force_n,
        from_configuration,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tractor::tests::BASE;

    const MOWER: &str = r#"
[[load]]
name = "mower"
kind = "rear_implement"
mass_kg = 200.0
carried_by = "rear_body"
cog_m = [-0.8, 0.0, 0.5]
positions = { work = [-0.8, 0.0, 0.3], transport = [-0.9, 0.0, 0.8] }
"#;

    fn conf(text: &str) -> Result<Configuration, ModelError> {
        Configuration::from_tractor_file(&crate::error::parse_toml(text, "t.toml")?)
    }

    fn err(text: &str) -> String {
        match conf(text) {
            Ok(c) => c.tractor(&Positions::new()).unwrap_err().to_string(),
            Err(e) => e.to_string(),
        }
    }

    fn config_file(loads: &str) -> ConfigurationFile {
        let text = format!("schema = \"overturn.configuration.v1\"\nname = \"c\"\ntractor = \"t.toml\"\n{loads}");
        Configuration::parse(&text, "c.toml").unwrap()
    }

    #[test]
    fn no_loads_is_the_bare_tractor_exactly() {
        let bare = Tractor::from_toml_str(BASE, "t.toml").unwrap();
        let c = conf(BASE).unwrap();
        assert!(c.is_bare());
        assert_eq!(c.tractor(&Positions::new()).unwrap(), bare);
        // Adding the mower and taking it away again (a configuration without it).
        let with = conf(&format!("{BASE}{MOWER}")).unwrap();
        assert_ne!(with.tractor(&Positions::new()).unwrap().mass, bare.mass);
        let without = conf(BASE).unwrap().with_file(&config_file("")).unwrap();
        let t = without.tractor(&Positions::new()).unwrap();
        assert_eq!((t.mass, t.cog, t.inertia), (bare.mass, bare.cog, bare.inertia));
        assert_eq!(t.front_axle, bare.front_axle);
    }

    /// A load of no mass (a mass sweep's first value) is accepted where its
    /// heavier self is, though its size from the nominal density is zero,
    /// and leaves the mass properties the bare tractor's bit for bit.
    #[test]
    fn a_load_of_no_mass_is_accepted_where_a_heavier_one_is() {
        let far = MOWER
            .replace("-0.8, 0.0, 0.5", "-1.2, 0.0, 0.5")
            .replace("-0.8, 0.0, 0.3", "-1.2, 0.0, 0.3");
        let bare = Tractor::from_toml_str(BASE, "t.toml").unwrap();
        let heavy = conf(&format!("{BASE}{far}")).unwrap();
        assert_ne!(heavy.tractor(&Positions::new()).unwrap().mass, bare.mass);
        let empty = conf(&format!("{BASE}{}", far.replace("mass_kg = 200.0", "mass_kg = 0.0")))
            .unwrap_or_else(|e| panic!("{e}"));
        let t = empty.tractor(&Positions::new()).unwrap();
        assert_eq!((t.mass, t.cog, t.inertia), (bare.mass, bare.cog, bare.inertia));
        // A light one there is still refused: its own size does not reach.
        let light = far.replace("mass_kg = 200.0", "mass_kg = 0.5");
        assert!(err(&format!("{BASE}{light}")).contains("lies outside the envelope"));
    }

    #[test]
    fn a_load_joins_the_mass_properties_at_its_position() {
        let c = conf(&format!("{BASE}{MOWER}")).unwrap();
        let p = c.choose(&["transport".to_string()]).unwrap();
        assert_eq!(p.get("mower").map(String::as_str), Some("transport"));
        let t = c.tractor(&p).unwrap();
        assert_eq!(t.mass, 1200.0);
        // (1000·0.8 − 200·0.9)/1200 and (1000·0.7 + 200·0.8)/1200, to rounding.
        assert!((t.cog.x - 620.0 / 1200.0).abs() < 1e-12, "{}", t.cog.x);
        assert!((t.cog.z - 860.0 / 1200.0).abs() < 1e-12, "{}", t.cog.z);
        assert_eq!(c.combinations().len(), 2);
        assert!(t
            .assumptions
            .iter()
            .any(|a| a.contains("\"mower\"") && a.contains("transport")));
    }

    #[test]
    fn front_axle_and_wheel_loads_join_their_bodies() {
        let text = format!(
            "{}[front_axle]\npivot_height_m = 0.5\noscillation_limit_deg = 10.0\nmass_kg = 200.0\ncog_m = [2.0, 0.0, 0.4]\n[[load]]\nname = \"front wheel weights\"\nkind = \"wheel_ballast\"\nmass_kg = 100.0\ncarried_by = \"front_axle\"\ncog_m = [2.0, 0.0, 0.4]\n[[load]]\nname = \"rear wheel weights\"\nkind = \"wheel_ballast\"\nmass_kg = 150.0\ncarried_by = \"rear_wheels\"\ncog_m = [0.0, 0.0, 0.5]\n",
            BASE.replace(
                "rear_tyre = { radius_m = 0.5, width_m = 0.3 }",
                "rear_tyre = { radius_m = 0.5, width_m = 0.3 }\nrear_wheels_mass_kg = 100.0"
            )
        );
        let t = conf(&text).unwrap().tractor(&Positions::new()).unwrap();
        let a = t.front_axle.unwrap();
        assert_eq!(a.mass, 300.0);
        assert_eq!(t.wheels().unwrap().rear_wheels_mass, Some(250.0));
        assert_eq!(t.mass, 1250.0);
    }

    #[test]
    fn a_load_at_the_cog_changes_only_the_mass() {
        let text = format!(
            "{BASE}[[load]]\nname = \"p\"\nkind = \"payload\"\nmass_kg = 300.0\ncarried_by = \"rear_body\"\ncog_m = [0.8, 0.0, 0.7]\n"
        );
        let t = conf(&text).unwrap().tractor(&Positions::new()).unwrap();
        assert!((t.cog - Vector3::new(0.8, 0.0, 0.7)).norm() < 1e-15);
    }

    #[test]
    fn bad_loads_are_named() {
        let e = err(&format!("{BASE}{}", MOWER.replace("mass_kg = 200.0", "mass_kg = -1.0")));
        assert!(
            e.contains("load[0].mass_kg") && e.contains("-1") && e.contains("negative"),
            "{e}"
        );
        // 200 kg at 250 kg/m³ is a 0.93 m cube: 1.5 m behind the envelope is too far.
        let e = err(&format!(
            "{BASE}{}",
            MOWER.replace("cog_m = [-0.8, 0.0, 0.5]", "cog_m = [-2.0, 0.0, 0.5]")
        ));
        assert!(
            e.contains("load[0].cog_m") && e.contains("-2.0") && e.contains("own size"),
            "{e}"
        );
        let e = err(&format!("{BASE}{MOWER}position = \"flying\"\n"));
        assert!(
            e.contains("load[0].position") && e.contains("flying") && e.contains("transport, work"),
            "{e}"
        );
        let e = err(&format!("{BASE}{MOWER}{MOWER}"));
        assert!(e.contains("load[1].name") && e.contains("unique"), "{e}");
        let e = err(&format!(
            "{BASE}{}",
            MOWER.replace("cog_m = [-0.8, 0.0, 0.5]", "cog_m = [-0.8, 0.0]")
        ));
        assert!(
            e.contains("cog_m") && e.contains("invalid length 2") && e.contains("exactly 3 numbers"),
            "{e}"
        );
        let e = err(&format!("{BASE}{MOWER}colour = \"red\"\n"));
        assert!(e.contains("colour"), "{e}");
        let e = err(&format!(
            "{BASE}[[hitch_load]]\nname = \"trailer\"\npoint_m = [-0.6, 0.0, 0.5]\nforce_n = -100.0\n"
        ));
        assert!(e.contains("hitch_load[0].force_n") && e.contains("negative"), "{e}");
    }

    #[test]
    fn unknown_positions_are_named() {
        let c = conf(&format!("{BASE}{MOWER}")).unwrap();
        let e = c.choose(&["flying".into()]).unwrap_err().to_string();
        assert!(
            e.contains("`position`") && e.contains("flying") && e.contains("mower: transport, work"),
            "{e}"
        );
        let e = c.choose(&["mower=flying".into()]).unwrap_err().to_string();
        assert!(e.contains("mower=flying") && e.contains("transport, work"), "{e}");
        let e = c.choose(&["plough=work".into()]).unwrap_err().to_string();
        assert!(e.contains("names no load"), "{e}");
        let two = format!("{BASE}{MOWER}{}", MOWER.replace("\"mower\"", "\"rake\""));
        let e = conf(&two).unwrap().choose(&["work".into()]).unwrap_err().to_string();
        assert!(e.contains("ambiguous") && e.contains("LOAD=POSITION"), "{e}");
    }

    #[test]
    fn a_load_that_tips_the_tractor_is_named() {
        let heavy = MOWER.replace("mass_kg = 200.0", "mass_kg = 3000.0");
        let e = err(&format!("{BASE}{heavy}"));
        assert!(
            e.contains("`load`") && e.contains("mower") && e.contains("support polygon"),
            "{e}"
        );
        assert!(
            e.contains("m behind the support polygon") && e.contains("move a load forward"),
            "{e}"
        );
        // ... but its mass properties are there for the ballast arithmetic.
        let c = conf(&format!("{BASE}{heavy}")).unwrap();
        assert_eq!(c.loaded(&Positions::new()).unwrap().mass, 4000.0);
    }

    /// A load that puts the CoG beside the wheels says which way and what to
    /// change (the message named the CoG alone, and on a pivoting front axle
    /// the tractor file's `front_axle` keys).
    #[test]
    fn a_load_to_the_side_says_which_way_and_what_to_change() {
        let side = MOWER
            .replace("mass_kg = 200.0", "mass_kg = 10000.0")
            .replace("cog_m = [-0.8, 0.0, 0.5]", "cog_m = [0.8, -0.79, 0.5]");
        let e = err(&format!("{BASE}{side}"));
        assert!(
            e.contains("`load`")
                && e.contains("m to the right of the support polygon")
                && e.contains("nearer the centreline")
                && e.contains("mass_kg"),
            "{e}"
        );
    }

    #[test]
    fn configuration_files_are_checked() {
        let mut f = config_file(MOWER);
        f.schema = "overturn.configuration.v2".into();
        let e = conf(BASE).unwrap().with_file(&f).unwrap_err().to_string();
        assert!(e.contains("schema") && e.contains("overturn.configuration.v1"), "{e}");
        let c = conf(&format!("{BASE}{MOWER}")).unwrap();
        let e = c.with_file(&config_file(MOWER)).unwrap_err().to_string();
        assert!(e.contains("load[0].name") && e.contains("unique"), "{e}");
        assert!(is_configuration("schema = \"overturn.configuration.v1\"\n"));
        assert!(!is_configuration(BASE));
    }
}
