//! The roll-plane block of a tractor file (`[rollplane]`, docs/methods.md §10): the
//! contact points around the periphery of the tractor's cross-section with
//! their force–deflection characteristics, for the roll-plane overturn and
//! impact model (Chisholm 1979).
//!
//! Everything is optional. With no block at all, [`RollPlaneData::resolve`]
//! derives twelve points from the main dimensions (ROPS height and width from
//! the envelope and the rear track, tyre and rim sizes from the rear tyre) and
//! gives each a generic characteristic scaled with the tractor's mass; every
//! value so derived is listed in [`RollPlaneData::defaults`] so that outputs
//! can say which numbers are defaults.
//!
//! ```toml
//! [rollplane]
//! rops_height_m = 2.81            # default: envelope.height_m
//! rops_width_m = 1.30             # default: rear track − rear tyre width, at most the envelope width
//! rops_lateral = { deflection_m_force_n = [[0.04, 42000.0], [0.30, 52000.0]], plastic = [false, true] }
//!
//! [[rollplane.points]]            # optional: replaces the twelve default points
//! name = "rops-top-right"
//! kind = "rops"                   # rops | tyre | tyre_side | rim | structure
//! position_m = [-0.65, 2.81]      # [y, z] in vehicle axes
//! lateral = { deflection_m_force_n = [[0.04, 42000.0]], damping_n_s_per_m = 4700.0 }
//! vertical = { rigid = true }
//! ```
//!
//! A characteristic is a piecewise-linear loading curve through the origin
//! and the given `[deflection_m, force_n]` breakpoints (compression positive),
//! each segment elastic or plastic; the last segment's slope continues beyond
//! the last breakpoint. After plastic loading the point unloads along a
//! recovery line of `recovery_stiffness_n_per_m`, reloads along it to the
//! previous maximum and then resumes the loading curve. Deflection in the
//! opposite direction (tension) is linear elastic with the first stiffness.
//! `damping_n_s_per_m` adds a force proportional to the deflection rate.

use nalgebra::Vector2;
use serde::Deserialize;

use crate::error::Checker;
use crate::geometry::STANDARD_GRAVITY;
use crate::tractor::{RunningGear, Tractor};

/// What a contact point is; selects its default characteristics and its friction law.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PointKind {
    /// A top corner of the roll-over protective structure (cab or frame).
    Rops,
    /// The bottom of a tyre (its tread): side force from slip angle. A tyre
    /// point with a tread width becomes two points, one at each tread edge,
    /// each carrying half the tyre (see [`RollPlaneData::resolve`]).
    Tyre,
    /// The outer shoulder of a tyre (sidewall, tread edge): sliding friction.
    TyreSide,
    /// The outer flange of a wheel rim, where the rim and wheel disc deform.
    Rim,
    /// Any other structure (bonnet, axle end, mudguard, track frame).
    Structure,
}

impl PointKind {
    /// Name as written in files and outputs.
    pub fn name(self) -> &'static str {
        match self {
            PointKind::Rops => "rops",
            PointKind::Tyre => "tyre",
            PointKind::TyreSide => "tyre_side",
            PointKind::Rim => "rim",
            PointKind::Structure => "structure",
        }
    }
}

/// Which way a characteristic's non-linear (compression) direction points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Compression {
    /// Towards the centre of gravity along that body direction (the default):
    /// the ground pushing a ROPS corner down or a side point inwards.
    Inward,
    /// Away from the centre of gravity.
    Outward,
}

/// A characteristic as written in the file (one body direction of one point).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CharacteristicBlock {
    /// `true`: this direction does not deflect (flexibility 0). Excludes the curve.
    #[serde(default)]
    pub rigid: Option<bool>,
    /// Breakpoints of the loading curve after the origin, `[deflection_m, force_n]`,
    /// compression positive, deflection strictly increasing, force increasing.
    #[serde(default, deserialize_with = "crate::exact::option_rows")]
    pub deflection_m_force_n: Option<Vec<[f64; 2]>>,
    /// Per segment (origin to the first breakpoint, then between breakpoints):
    /// `true` for a plastic line. Default: the first elastic, the others plastic.
    #[serde(default)]
    pub plastic: Option<Vec<bool>>,
    /// Stiffness of the recovery (unloading) line after plastic deformation, N/m.
    /// Default: the first segment's stiffness.
    #[serde(default)]
    pub recovery_stiffness_n_per_m: Option<f64>,
    /// Damping, N·s/m. Default 0.
    #[serde(default)]
    pub damping_n_s_per_m: Option<f64>,
    /// Non-linear direction. Default `inward`.
    #[serde(default)]
    pub compression: Option<Compression>,
}

/// One `[[rollplane.points]]` entry.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointBlock {
    /// Name shown in every output, e.g. `rops-top-right`.
    pub name: String,
    /// `rops`, `tyre`, `tyre_side`, `rim` or `structure`.
    pub kind: PointKind,
    /// Position `[y, z]` in vehicle axes (y left, z up from the ground), m.
    #[serde(deserialize_with = "crate::exact::array")]
    pub position_m: [f64; 2],
    /// Tyre points only: the tread edges are at `y ± tyre_half_width_m`, m;
    /// each edge becomes a point carrying half the characteristics (0: a
    /// single point). Default: half the rear tyre width.
    #[serde(default)]
    pub tyre_half_width_m: Option<f64>,
    /// Characteristic along the body's lateral axis. Default: by kind.
    #[serde(default)]
    pub lateral: Option<CharacteristicBlock>,
    /// Characteristic along the body's vertical axis. Default: by kind.
    #[serde(default)]
    pub vertical: Option<CharacteristicBlock>,
}

/// `[rollplane]` as written in the file.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RollPlaneBlock {
    /// Height of the ROPS top corners above the ground, m. Default: `envelope.height_m`.
    #[serde(default)]
    pub rops_height_m: Option<f64>,
    /// Lateral distance between the two ROPS top corners, m. Default: the rear
    /// track less the rear tyre width (the space between the rear tyres), at
    /// most the envelope width.
    #[serde(default)]
    pub rops_width_m: Option<f64>,
    /// Rim radius (flange), m. Default: rear tyre radius less the tyre section
    /// height (0.85 × tyre width, at most half the radius).
    #[serde(default)]
    pub rim_radius_m: Option<f64>,
    /// Rim width between the flanges, m. Default: 0.8 × the rear tyre width.
    #[serde(default)]
    pub rim_width_m: Option<f64>,
    /// Characteristic of the ROPS corners across the tractor. Default, M the
    /// mass in kg: elastic to 9·M N at 0.04 m, then plastic to 11·M N at 0.30 m,
    /// damping 1.0·M N·s/m (a ROPS that just absorbs the OECD Code 4 side-load
    /// energy 1.75·M J).
    #[serde(default)]
    pub rops_lateral: Option<CharacteristicBlock>,
    /// Characteristic of the ROPS corners along the tractor's vertical axis.
    /// Default: elastic to the OECD crushing force 20·M N at 0.02 m, then
    /// plastic to 40·M N at 0.20 m, damping 1.0·M N·s/m.
    #[serde(default)]
    pub rops_vertical: Option<CharacteristicBlock>,
    /// Characteristic of the rim/wheel-disc points across the tractor.
    /// Default, W the weight in N: elastic (40·W per m) to 1.2·W, then plastic
    /// (2·W per m), damping 0.05·W N·s/m.
    #[serde(default)]
    pub rim_lateral: Option<CharacteristicBlock>,
    /// Characteristic of the rim points along the tractor's vertical axis.
    /// Default: as `rim_lateral`'s.
    #[serde(default)]
    pub rim_vertical: Option<CharacteristicBlock>,
    /// Explicit contact points; when given they replace the default set.
    #[serde(default)]
    pub points: Option<Vec<PointBlock>>,
}

/// A piecewise-linear force–deflection characteristic in SI units
/// (compression positive). An empty curve is rigid (flexibility 0).
#[derive(Debug, Clone, PartialEq)]
pub struct ForceDeflectionSpec {
    /// Breakpoints `[deflection m, force N]` after the origin; empty = rigid.
    pub breakpoints: Vec<[f64; 2]>,
    /// Per segment: `true` for plastic (one entry per breakpoint).
    pub plastic: Vec<bool>,
    /// Recovery (unloading) stiffness after plastic deformation, N/m.
    pub recovery_stiffness: f64,
    /// Damping, N·s/m.
    pub damping: f64,
    /// Non-linear direction.
    pub compression: Compression,
}

impl ForceDeflectionSpec {
    /// A rigid direction (flexibility 0, no damping).
    pub fn rigid() -> Self {
        ForceDeflectionSpec {
            breakpoints: Vec::new(),
            plastic: Vec::new(),
            recovery_stiffness: 0.0,
            damping: 0.0,
            compression: Compression::Inward,
        }
    }

    /// `true` when this direction does not deflect.
    pub fn is_rigid(&self) -> bool {
        self.breakpoints.is_empty()
    }

    /// A linear elastic spring of `stiffness` N/m with `damping` N·s/m.
    /// Its single breakpoint at 1 m only fixes the slope (the line continues).
    pub fn elastic(stiffness: f64, damping: f64) -> Self {
        ForceDeflectionSpec {
            breakpoints: vec![[1.0, stiffness]],
            plastic: vec![false],
            recovery_stiffness: stiffness,
            damping,
            compression: Compression::Inward,
        }
    }

    /// Elastic up to `(yield_deflection, yield_force)`, then plastic to
    /// `(deflection2, force2)` and beyond with the same slope; recovery with
    /// the elastic stiffness.
    pub fn elastic_plastic(
        yield_deflection: f64,
        yield_force: f64,
        deflection2: f64,
        force2: f64,
        damping: f64,
    ) -> Self {
        ForceDeflectionSpec {
            breakpoints: vec![[yield_deflection, yield_force], [deflection2, force2]],
            plastic: vec![false, true],
            recovery_stiffness: yield_force / yield_deflection,
            damping,
            compression: Compression::Inward,
        }
    }

    /// Stiffness of the first segment, N/m (∞ when rigid).
    pub fn initial_stiffness(&self) -> f64 {
        match self.breakpoints.first() {
            Some(p) => p[1] / p[0],
            None => f64::INFINITY,
        }
    }

    /// Force on the virgin loading curve at compression `d` ≥ 0, N (rigid: 0).
    pub fn loading_force(&self, d: f64) -> f64 {
        let mut prev = [0.0, 0.0];
        for (i, p) in self.breakpoints.iter().enumerate() {
            let k = (p[1] - prev[1]) / (p[0] - prev[0]);
            if d <= p[0] || i + 1 == self.breakpoints.len() {
                return prev[1] + k * (d - prev[0]);
            }
            prev = *p;
        }
        0.0
    }

    /// Strain energy on the virgin loading curve from 0 to compression `d`, J.
    pub fn loading_energy(&self, d: f64) -> f64 {
        let mut e = 0.0;
        let mut prev = [0.0, 0.0];
        for (i, p) in self.breakpoints.iter().enumerate() {
            let last = i + 1 == self.breakpoints.len();
            let end = if last { d } else { d.min(p[0]) };
            if end > prev[0] {
                let k = (p[1] - prev[1]) / (p[0] - prev[0]);
                let f_end = prev[1] + k * (end - prev[0]);
                e += 0.5 * (prev[1] + f_end) * (end - prev[0]);
            }
            if d <= p[0] {
                break;
            }
            prev = *p;
        }
        e
    }

    /// The default lateral characteristic of a ROPS top corner for a tractor of
    /// mass `m` kg: elastic to 9·m N at 0.04 m, then plastic with slight
    /// hardening to 11·m N at 0.30 m; damping 1.0·m N·s/m (about 5 % of
    /// critical). A structure with this curve absorbs the OECD Code 4 side-load
    /// energy 1.75·m J at about 0.2 m deflection, i.e. it is a structure that
    /// just passes the static test.
    pub fn rops_lateral_default(m: f64) -> Self {
        Self::elastic_plastic(0.04, 9.0 * m, 0.30, 11.0 * m, 1.0 * m)
    }

    /// The default vertical characteristic of a ROPS top corner: elastic to
    /// the OECD Code 4 crushing force 20·m N at 0.02 m, then plastic,
    /// hardening to twice that at 0.20 m as the posts crush; damping
    /// 1.0·m N·s/m.
    pub fn rops_vertical_default(m: f64) -> Self {
        Self::elastic_plastic(0.02, 20.0 * m, 0.20, 40.0 * m, 1.0 * m)
    }

    /// The default characteristic of a rim flange / wheel disc (either
    /// direction) for a tractor of weight `w` N: elastic (stiffness
    /// 40·w per metre) to 1.2·w, then plastic with stiffness 2·w per metre;
    /// damping 0.05·w·s/m.
    pub fn rim_default(w: f64) -> Self {
        let d_y = 1.2 / 40.0;
        Self::elastic_plastic(d_y, 1.2 * w, d_y + 0.2, 1.2 * w + 2.0 * w * 0.2, 0.05 * w)
    }

    /// A tyre radial characteristic: elastic with `stiffness` to
    /// `bottoming_deflection`, then ten times stiffer (the carcass pinched on
    /// the rim), still elastic.
    pub fn tyre_radial(stiffness: f64, bottoming_deflection: f64, damping: f64) -> Self {
        let f1 = stiffness * bottoming_deflection;
        ForceDeflectionSpec {
            breakpoints: vec![[bottoming_deflection, f1], [2.0 * bottoming_deflection, f1 + 10.0 * f1]],
            plastic: vec![false, false],
            recovery_stiffness: stiffness,
            damping,
            compression: Compression::Inward,
        }
    }

    /// The same characteristic carrying `f` times the force at every
    /// deflection (a share of a part: forces, stiffnesses and damping × f).
    pub fn share(&self, f: f64) -> Self {
        ForceDeflectionSpec {
            breakpoints: self.breakpoints.iter().map(|p| [p[0], p[1] * f]).collect(),
            plastic: self.plastic.clone(),
            recovery_stiffness: self.recovery_stiffness * f,
            damping: self.damping * f,
            compression: self.compression,
        }
    }

    /// The same characteristic with every length multiplied by `l` and every
    /// force by `l³` (geometric similarity at equal material, Froude scaling).
    pub fn scaled(&self, l: f64) -> Self {
        let f = l.powi(3);
        ForceDeflectionSpec {
            breakpoints: self.breakpoints.iter().map(|p| [p[0] * l, p[1] * f]).collect(),
            plastic: self.plastic.clone(),
            recovery_stiffness: self.recovery_stiffness * l * l,
            damping: self.damping * l.powf(2.5),
            compression: self.compression,
        }
    }
}

/// A validated contact point (SI units, vehicle axes).
#[derive(Debug, Clone, PartialEq)]
pub struct RollPlanePoint {
    /// Name.
    pub name: String,
    /// Kind.
    pub kind: PointKind,
    /// Position `(y, z)` in vehicle axes, m.
    pub position: Vector2<f64>,
    /// Characteristic along the body's lateral axis.
    pub lateral: ForceDeflectionSpec,
    /// Characteristic along the body's vertical axis.
    pub vertical: ForceDeflectionSpec,
}

fn swap_side_name(n: &str) -> String {
    if n.contains("right") {
        n.replace("right", "left")
    } else {
        n.replace("left", "right")
    }
}

/// The validated `[rollplane]` block: what the file gave, in SI units.
/// Defaults are resolved later by [`RollPlaneData::resolve`], which needs the
/// whole tractor.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RollPlaneSpec {
    /// ROPS top-corner height, m.
    pub rops_height: Option<f64>,
    /// ROPS top-corner spacing, m.
    pub rops_width: Option<f64>,
    /// Rim flange radius, m.
    pub rim_radius: Option<f64>,
    /// Rim width, m.
    pub rim_width: Option<f64>,
    /// ROPS lateral characteristic.
    pub rops_lateral: Option<ForceDeflectionSpec>,
    /// ROPS vertical characteristic.
    pub rops_vertical: Option<ForceDeflectionSpec>,
    /// Rim lateral characteristic.
    pub rim_lateral: Option<ForceDeflectionSpec>,
    /// Rim vertical characteristic.
    pub rim_vertical: Option<ForceDeflectionSpec>,
    /// Explicit points as given (characteristics left `None` take the kind's default).
    pub points: Option<Vec<GivenPoint>>,
}

/// An explicit point from the file, before kind defaults are applied.
#[derive(Debug, Clone, PartialEq)]
pub struct GivenPoint {
    /// Name.
    pub name: String,
    /// Kind.
    pub kind: PointKind,
    /// `(y, z)`, m.
    pub position: Vector2<f64>,
    /// Tread half width, m (tyres).
    pub tyre_half_width: Option<f64>,
    /// Lateral characteristic, if given.
    pub lateral: Option<ForceDeflectionSpec>,
    /// Vertical characteristic, if given.
    pub vertical: Option<ForceDeflectionSpec>,
}

impl RollPlaneSpec {
    /// The mirror image (left and right swapped).
    pub fn mirrored(&self) -> Self {
        let mut s = self.clone();
        if let Some(points) = &mut s.points {
            for p in points {
                p.position.x = -p.position.x;
                p.name = swap_side_name(&p.name);
            }
        }
        s
    }

    /// Every length multiplied by `l`, forces by `l³` (see [`ForceDeflectionSpec::scaled`]).
    pub fn scaled(&self, l: f64) -> Self {
        let c = |o: &Option<ForceDeflectionSpec>| o.as_ref().map(|s| s.scaled(l));
        RollPlaneSpec {
            rops_height: self.rops_height.map(|v| v * l),
            rops_width: self.rops_width.map(|v| v * l),
            rim_radius: self.rim_radius.map(|v| v * l),
            rim_width: self.rim_width.map(|v| v * l),
            rops_lateral: c(&self.rops_lateral),
            rops_vertical: c(&self.rops_vertical),
            rim_lateral: c(&self.rim_lateral),
            rim_vertical: c(&self.rim_vertical),
            points: self.points.as_ref().map(|ps| {
                ps.iter()
                    .map(|p| GivenPoint {
                        name: p.name.clone(),
                        kind: p.kind,
                        position: p.position * l,
                        tyre_half_width: p.tyre_half_width.map(|v| v * l),
                        lateral: c(&p.lateral),
                        vertical: c(&p.vertical),
                    })
                    .collect()
            }),
        }
    }
}

/// Validate a characteristic block, recording problems under the dotted
/// path `key` (also used for soil characteristics of roll-plane scenarios).
pub fn check_characteristic(c: &mut Checker, key: &str, b: &CharacteristicBlock) -> ForceDeflectionSpec {
    let compression = b.compression.unwrap_or(Compression::Inward);
    if b.rigid == Some(true) {
        if b.deflection_m_force_n.is_some() || b.plastic.is_some() || b.recovery_stiffness_n_per_m.is_some() {
            c.push(
                format!("{key}.rigid"),
                "true",
                "a rigid direction takes no deflection_m_force_n, plastic or recovery_stiffness_n_per_m",
            );
        }
        if let Some(d) = b.damping_n_s_per_m {
            c.non_negative(format_args!("{key}.damping_n_s_per_m"), d);
        }
        return ForceDeflectionSpec {
            compression,
            ..ForceDeflectionSpec::rigid()
        };
    }
    let Some(curve) = &b.deflection_m_force_n else {
        c.push(
            format!("{key}.deflection_m_force_n"),
            "(missing)",
            "give the loading curve as [[deflection_m, force_n], ...], or rigid = true",
        );
        return ForceDeflectionSpec::rigid();
    };
    if curve.is_empty() {
        c.push(
            format!("{key}.deflection_m_force_n"),
            "[]",
            "needs at least one [deflection_m, force_n] breakpoint",
        );
        return ForceDeflectionSpec::rigid();
    }
    let mut prev = [0.0, 0.0];
    let mut ok = true;
    for (i, p) in curve.iter().enumerate() {
        let k = format!("{key}.deflection_m_force_n[{i}]");
        if !(c.finite(&k, p[0]) & c.finite(&k, p[1])) {
            ok = false;
            continue;
        }
        if p[0] <= prev[0] {
            c.push(
                &k,
                format!("{:?}", p),
                format!(
                    "deflection must increase from one breakpoint to the next (previous {} m)",
                    prev[0]
                ),
            );
            ok = false;
        } else if p[1] <= prev[1] {
            c.push(
                &k,
                format!("{:?}", p),
                format!(
                    "force must increase from one breakpoint to the next (previous {} N): every line needs a positive stiffness",
                    prev[1]
                ),
            );
            ok = false;
        }
        prev = *p;
    }
    let plastic = match &b.plastic {
        Some(v) => {
            if v.len() != curve.len() {
                c.push(
                    format!("{key}.plastic"),
                    format!("{v:?}"),
                    format!("needs one entry per breakpoint ({})", curve.len()),
                );
                ok = false;
            } else if v.first() == Some(&true) {
                c.push(
                    format!("{key}.plastic[0]"),
                    "true",
                    "the first line of a characteristic is always elastic",
                );
                ok = false;
            }
            v.clone()
        }
        None => (0..curve.len()).map(|i| i > 0).collect(),
    };
    let k0 = if ok { curve[0][1] / curve[0][0] } else { 1.0 };
    let recovery = match b.recovery_stiffness_n_per_m {
        Some(r) => {
            if c.positive(format_args!("{key}.recovery_stiffness_n_per_m"), r) && ok {
                // The recovery line must be at least as stiff as any plastic line, or
                // unloading would cross below the loading curve.
                let mut prev = [0.0, 0.0];
                for (p, &pl) in curve.iter().zip(&plastic) {
                    let k = (p[1] - prev[1]) / (p[0] - prev[0]);
                    if pl && k > r {
                        c.push(
                            format!("{key}.recovery_stiffness_n_per_m"),
                            r,
                            format!("must be at least the stiffness of every plastic line ({k:.6} N/m)"),
                        );
                        break;
                    }
                    prev = *p;
                }
            }
            r
        }
        None => k0,
    };
    let damping = match b.damping_n_s_per_m {
        Some(d) => {
            c.non_negative(format_args!("{key}.damping_n_s_per_m"), d);
            d
        }
        None => 0.0,
    };
    if !ok {
        return ForceDeflectionSpec::rigid();
    }
    ForceDeflectionSpec {
        breakpoints: curve.clone(),
        plastic,
        recovery_stiffness: recovery,
        damping,
        compression,
    }
}

/// Validate the `[rollplane]` block against the envelope. Called by
/// [`Tractor::from_file`](crate::Tractor::from_file).
pub fn check_block(
    c: &mut Checker,
    b: Option<&RollPlaneBlock>,
    envelope: &crate::tractor::Envelope,
) -> Option<RollPlaneSpec> {
    let b = b?;
    let opt_pos = |c: &mut Checker, key: &str, v: Option<f64>| -> Option<f64> {
        v.inspect(|&v| {
            c.positive(format_args!("rollplane.{key}"), v);
        })
    };
    let rops_height = opt_pos(c, "rops_height_m", b.rops_height_m);
    if let Some(h) = rops_height {
        if h > envelope.height * (1.0 + 1e-9) {
            c.push(
                "rollplane.rops_height_m",
                h,
                format!("must not exceed envelope.height_m = {}", envelope.height),
            );
        }
    }
    let rops_width = opt_pos(c, "rops_width_m", b.rops_width_m);
    if let Some(w) = rops_width {
        if w > envelope.width * (1.0 + 1e-9) {
            c.push(
                "rollplane.rops_width_m",
                w,
                format!("must not exceed envelope.width_m = {}", envelope.width),
            );
        }
    }
    let rim_radius = opt_pos(c, "rim_radius_m", b.rim_radius_m);
    let rim_width = opt_pos(c, "rim_width_m", b.rim_width_m);
    let ch = |c: &mut Checker, key: &str, v: &Option<CharacteristicBlock>| {
        v.as_ref()
            .map(|v| check_characteristic(c, &format!("rollplane.{key}"), v))
    };
    let rops_lateral = ch(c, "rops_lateral", &b.rops_lateral);
    let rops_vertical = ch(c, "rops_vertical", &b.rops_vertical);
    let rim_lateral = ch(c, "rim_lateral", &b.rim_lateral);
    let rim_vertical = ch(c, "rim_vertical", &b.rim_vertical);
    let points = b.points.as_ref().map(|ps| {
        if ps.is_empty() {
            c.push(
                "rollplane.points",
                "[]",
                "give at least two points, or leave points out for the defaults",
            );
        }
        let mut names = std::collections::HashSet::new();
        ps.iter()
            .enumerate()
            .map(|(i, p)| {
                let key = format!("rollplane.points[{i}]");
                if p.name.trim().is_empty() {
                    c.push(format!("{key}.name"), "\"\"", "must not be empty");
                } else if !names.insert(p.name.clone()) {
                    c.push(
                        format!("{key}.name"),
                        format!("{:?}", p.name),
                        "must be unique among the points",
                    );
                }
                c.finite_vec(&format!("{key}.position_m"), &p.position_m);
                let tol = 0.05 * envelope.width.max(envelope.height);
                let (y, z) = (p.position_m[0], p.position_m[1]);
                if y.abs() > 0.5 * envelope.width + tol || z < -tol || z > envelope.height + tol {
                    c.push(
                        format!("{key}.position_m"),
                        format!("{:?}", p.position_m),
                        format!(
                            "must lie within the envelope: |y| <= {:.4} m, 0 <= z <= {:.4} m",
                            0.5 * envelope.width,
                            envelope.height
                        ),
                    );
                }
                match (p.kind, p.tyre_half_width_m) {
                    (PointKind::Tyre, Some(h)) => {
                        c.non_negative(format_args!("{key}.tyre_half_width_m"), h);
                    }
                    (k, Some(_)) => c.push(
                        format!("{key}.tyre_half_width_m"),
                        "(given)",
                        format!(
                            "only a point of kind = \"tyre\" has tread edges (this is {:?})",
                            k.name()
                        ),
                    ),
                    _ => {}
                }
                GivenPoint {
                    name: p.name.clone(),
                    kind: p.kind,
                    position: Vector2::new(y, z),
                    tyre_half_width: p.tyre_half_width_m,
                    lateral: ch(c, &format!("points[{i}].lateral"), &p.lateral),
                    vertical: ch(c, &format!("points[{i}].vertical"), &p.vertical),
                }
            })
            .collect()
    });
    Some(RollPlaneSpec {
        rops_height,
        rops_width,
        rim_radius,
        rim_width,
        rops_lateral,
        rops_vertical,
        rim_lateral,
        rim_vertical,
        points,
    })
}

/// The roll-plane data of a tractor with every default resolved.
#[derive(Debug, Clone, PartialEq)]
pub struct RollPlaneData {
    /// The contact points.
    pub points: Vec<RollPlanePoint>,
    /// ROPS top-corner height, m.
    pub rops_height: f64,
    /// ROPS top-corner spacing, m.
    pub rops_width: f64,
    /// Every value that was not in the tractor file, in words.
    pub defaults: Vec<String>,
}

/// The main dimensions the default points are built from.
struct Section {
    /// Lateral distance of the tyre (or track) centre plane from y = 0, m.
    half_track: f64,
    /// Tyre (shoe) width, m.
    width: f64,
    /// Tyre radius (track height / 2), m.
    radius: f64,
    /// Tyre section height, m.
    section_height: f64,
    /// Radial stiffness of the tyres of one side together, N/m.
    radial_stiffness: f64,
    /// Lateral stiffness of the tyres of one side together, N/m.
    lateral_stiffness: f64,
    /// Radial damping of one side, N·s/m.
    radial_damping: f64,
    /// Lateral damping of one side, N·s/m.
    lateral_damping: f64,
    /// Tracks instead of wheels.
    tracked: bool,
}

impl RollPlaneData {
    /// The roll-plane data of `t`: the points of its `[rollplane]` block, or
    /// the twelve default points (ten for a tracked tractor: track edges, the
    /// upper run's outer edge and the track frame instead of tyres and rims),
    /// with every missing characteristic from the defaults of its kind.
    ///
    /// Default points (rolling either way; y of the right side negative):
    /// ROPS top corners at `(±rops_width/2, rops_height)`; tyre tread edges at
    /// `(±(rear_track/2 ± w/2), 0)`, each half a tyre; tyre top shoulders at
    /// `(±(rear_track/2 + w/2), 2R)`; rim flanges at
    /// `(±(rear_track/2 + rim_width/2), R ± rim_radius)`.
    ///
    /// The roll plane lumps the tractor into the cross-section through the
    /// rear axle: each tyre point carries the front and rear tyres of its side
    /// together (their given radial and lateral stiffnesses added; when a tyre
    /// stiffness is absent it is estimated so that the static load deflects the
    /// tyre by 10 % of its section height, and lateral stiffness as half the
    /// radial). Tyre damping defaults to 10 % of critical for the tractor's
    /// mass on that stiffness.
    pub fn resolve(t: &Tractor) -> RollPlaneData {
        let mut defaults = Vec::new();
        let spec = t.rollplane.clone().unwrap_or_default();
        let sec = section(t, &mut defaults);
        let rops_height = spec.rops_height.unwrap_or_else(|| {
            defaults.push(format!(
                "rollplane.rops_height_m not given: {:.3} m (envelope.height_m)",
                t.envelope.height
            ));
            t.envelope.height
        });
        let rops_width = spec.rops_width.unwrap_or_else(|| {
            let v = (2.0 * sec.half_track - sec.width)
                .min(t.envelope.width)
                .max(0.2 * t.envelope.width);
            defaults.push(format!(
                "rollplane.rops_width_m not given: {v:.3} m (the space between the rear tyres)"
            ));
            v
        });
        let rim_radius = spec.rim_radius.unwrap_or_else(|| {
            let v = (sec.radius - sec.section_height).max(0.1 * sec.radius);
            defaults.push(format!(
                "rollplane.rim_radius_m not given: {v:.3} m (tyre radius less a section height of 0.85 x width)"
            ));
            v
        });
        let rim_width = spec.rim_width.unwrap_or_else(|| {
            let v = 0.8 * sec.width;
            defaults.push(format!("rollplane.rim_width_m not given: {v:.3} m (0.8 x tyre width)"));
            v
        });
        let Structures {
            rops_lateral,
            rops_vertical,
            rim_lateral,
            rim_vertical,
            structure,
        } = structures(t, &spec, &mut defaults);
        let bottoming = 0.6 * sec.section_height;
        let tyre_radial = ForceDeflectionSpec::tyre_radial(sec.radial_stiffness, bottoming, sec.radial_damping);
        let tyre_lateral = ForceDeflectionSpec::elastic(sec.lateral_stiffness, sec.lateral_damping);
        let by_kind = |k: PointKind, lateral: bool| -> ForceDeflectionSpec {
            match (k, lateral) {
                (PointKind::Rops, true) => rops_lateral.clone(),
                (PointKind::Rops, false) => rops_vertical.clone(),
                (PointKind::Rim, true) => rim_lateral.clone(),
                (PointKind::Rim, false) => rim_vertical.clone(),
                (PointKind::Tyre, true) => tyre_lateral.clone(),
                (PointKind::Tyre, false) => tyre_radial.clone(),
                // The shoulder deflects radially (vertical) and by sidewall compression (lateral).
                (PointKind::TyreSide, true) => tyre_radial.clone(),
                (PointKind::TyreSide, false) => tyre_radial.clone(),
                (PointKind::Structure, _) => structure.clone(),
            }
        };
        let points = match &spec.points {
            Some(given) => given
                .iter()
                .flat_map(|g| {
                    let lateral = g.lateral.clone().unwrap_or_else(|| {
                        defaults.push(format!(
                            "point {}: lateral characteristic of kind {}",
                            g.name,
                            g.kind.name()
                        ));
                        by_kind(g.kind, true)
                    });
                    let vertical = g.vertical.clone().unwrap_or_else(|| {
                        defaults.push(format!(
                            "point {}: vertical characteristic of kind {}",
                            g.name,
                            g.kind.name()
                        ));
                        by_kind(g.kind, false)
                    });
                    let tyre_half_width = match g.kind {
                        PointKind::Tyre => g.tyre_half_width.unwrap_or_else(|| {
                            defaults.push(format!(
                                "point {}: tyre_half_width_m = {:.3} m (half the rear tyre width)",
                                g.name,
                                0.5 * sec.width
                            ));
                            0.5 * sec.width
                        }),
                        _ => 0.0,
                    };
                    tread_edges(&g.name, g.kind, g.position, tyre_half_width, lateral, vertical)
                })
                .collect(),
            None => {
                defaults.push(
                    "rollplane.points not given: twelve points from the main dimensions (ROPS top corners, inner and outer tread edges, tyre top shoulders, rim flanges at top and bottom)".into(),
                );
                let mut pts = Vec::new();
                for (side, s) in [("right", -1.0), ("left", 1.0)] {
                    let p = |name: &str, kind, y: f64, z: f64, half: f64| {
                        tread_edges(
                            &format!("{name}-{side}"),
                            kind,
                            Vector2::new(s * y, z),
                            half,
                            by_kind(kind, true),
                            by_kind(kind, false),
                        )
                    };
                    let ht = sec.half_track;
                    pts.extend(p("rops-top", PointKind::Rops, 0.5 * rops_width, rops_height, 0.0));
                    if sec.tracked {
                        // A track: its shoe edges on the ground, its upper run's outer
                        // edge, and the track frame between (steel structure).
                        pts.extend(p("track", PointKind::Tyre, ht, 0.0, 0.5 * sec.width));
                        pts.extend(p(
                            "track-top",
                            PointKind::TyreSide,
                            ht + 0.5 * sec.width,
                            2.0 * sec.radius,
                            0.0,
                        ));
                        pts.extend(p(
                            "track-frame",
                            PointKind::Structure,
                            ht + 0.5 * sec.width,
                            sec.radius,
                            0.0,
                        ));
                        continue;
                    }
                    pts.extend(p("tyre-tread", PointKind::Tyre, ht, 0.0, 0.5 * sec.width));
                    pts.extend(p(
                        "tyre-top-shoulder",
                        PointKind::TyreSide,
                        ht + 0.5 * sec.width,
                        2.0 * sec.radius,
                        0.0,
                    ));
                    pts.extend(p(
                        "rim-top",
                        PointKind::Rim,
                        ht + 0.5 * rim_width,
                        sec.radius + rim_radius,
                        0.0,
                    ));
                    pts.extend(p(
                        "rim-bottom",
                        PointKind::Rim,
                        ht + 0.5 * rim_width,
                        sec.radius - rim_radius,
                        0.0,
                    ));
                }
                pts
            }
        };
        RollPlaneData {
            points,
            rops_height,
            rops_width,
            defaults,
        }
    }
}

/// The ROPS, rim and structure characteristics of a roll-plane section.
struct Structures {
    rops_lateral: ForceDeflectionSpec,
    rops_vertical: ForceDeflectionSpec,
    rim_lateral: ForceDeflectionSpec,
    rim_vertical: ForceDeflectionSpec,
    structure: ForceDeflectionSpec,
}

/// The `[rollplane]` block's ROPS and rim characteristics, else the
/// defaults (each default used said in `defaults`); the structure points'.
fn structures(t: &Tractor, spec: &RollPlaneSpec, defaults: &mut Vec<String>) -> Structures {
    let m = t.mass;
    let w = m * STANDARD_GRAVITY;
    let mut take = |o: &Option<ForceDeflectionSpec>, name: &str, d: ForceDeflectionSpec, why: &str| match o {
        Some(s) => s.clone(),
        None => {
            defaults.push(format!("rollplane.{name} not given: {why}"));
            d
        }
    };
    // A 1:n scale model's default structures are the full-size defaults
    // Froude-scaled (docs/methods.md §7): the same forces per unit of the
    // model's weight at deflections ÷ n. At full size, n = 1.
    let n = t.model_scale.unwrap_or(1.0);
    let mf = m * n.powi(3);
    let full = |s: ForceDeflectionSpec| if n == 1.0 { s } else { s.scaled(1.0 / n) };
    let at = |x: f64| crate::tractor::fmt_num(x / n);
    let rops_lateral = take(
        &spec.rops_lateral,
        "rops_lateral",
        full(ForceDeflectionSpec::rops_lateral_default(mf)),
        &format!(
            "elastic to {:.0} N at {} m, plastic to {:.0} N at {} m (a ROPS that just meets the OECD Code 4 side-load energy 1.75 M J{})",
            9.0 * m,
            at(0.04),
            11.0 * m,
            at(0.30),
            if n == 1.0 { String::new() } else { format!(" at full size, scaled to 1:{}", crate::tractor::fmt_num(n)) }
        ),
    );
    let rops_vertical = take(
        &spec.rops_vertical,
        "rops_vertical",
        full(ForceDeflectionSpec::rops_vertical_default(mf)),
        &format!(
            "elastic to the OECD crushing force 20 M = {:.0} N at {} m, then plastic",
            20.0 * m,
            at(0.02)
        ),
    );
    let rim_default = full(ForceDeflectionSpec::rim_default(mf * STANDARD_GRAVITY));
    let rim_lateral = take(
        &spec.rim_lateral,
        "rim_lateral",
        rim_default.clone(),
        &format!(
            "elastic to 1.2 x weight = {:.0} N, then plastic (generic steel rim and disc)",
            1.2 * w
        ),
    );
    let rim_vertical = take(
        &spec.rim_vertical,
        "rim_vertical",
        rim_default,
        "as rim_lateral (generic steel rim and disc)",
    );
    // A structure point: stiff steel, elastic to 2 x weight then plastic.
    let wf = mf * STANDARD_GRAVITY;
    let structure = full(ForceDeflectionSpec::elastic_plastic(
        0.02,
        2.0 * wf,
        0.22,
        2.4 * wf,
        0.05 * wf,
    ));
    Structures {
        rops_lateral,
        rops_vertical,
        rim_lateral,
        rim_vertical,
        structure,
    }
}

/// A tyre tread of half width `half` > 0 becomes two points, at its outer
/// and inner edge, each with half the characteristics.
///
/// Chisholm 1979 (§4.2) used one point per tread and moved it to whichever edge
/// was lower. A loaded tyre standing flat then rests on a point that jumps
/// across the tread as the tractor rocks, which pumps energy into the roll;
/// two independent half-tyre points carry a flat tyre on its whole width and
/// a tilted one on its lower edge, with no switching.
fn tread_edges(
    name: &str,
    kind: PointKind,
    position: Vector2<f64>,
    half: f64,
    lateral: ForceDeflectionSpec,
    vertical: ForceDeflectionSpec,
) -> Vec<RollPlanePoint> {
    if kind != PointKind::Tyre || half <= 0.0 {
        return vec![RollPlanePoint {
            name: name.to_string(),
            kind,
            position,
            lateral,
            vertical,
        }];
    }
    let out = if position.x < 0.0 { -1.0 } else { 1.0 };
    [("outer", out), ("inner", -out)]
        .into_iter()
        .map(|(edge, s)| RollPlanePoint {
            name: format!("{name}-{edge}"),
            kind,
            position: Vector2::new(position.x + s * half, position.y),
            lateral: lateral.share(0.5),
            vertical: vertical.share(0.5),
        })
        .collect()
}

fn section(t: &Tractor, defaults: &mut Vec<String>) -> Section {
    let w = t.mass * STANDARD_GRAVITY;
    match t.gear {
        RunningGear::Wheeled(wh) => {
            let rear_share = 1.0 - t.front_axle_load_fraction().clamp(0.0, 1.0);
            let h_r = (0.85 * wh.rear_tyre.width).min(0.5 * wh.rear_tyre.radius);
            let h_f = (0.85 * wh.front_tyre.width).min(0.5 * wh.front_tyre.radius);
            // Per tyre: the static load deflects it by 10 % of its section height.
            let est = |load: f64, h: f64| 10.0 * load / h;
            let mut radial = 0.0;
            let mut lateral = 0.0;
            let mut damping_given = 0.0;
            let mut damping_all_given = true;
            for (name, tyre, load, h) in [
                ("rear", wh.rear_tyre, 0.5 * rear_share * w, h_r),
                ("front", wh.front_tyre, 0.5 * (1.0 - rear_share) * w, h_f),
            ] {
                let kz = tyre.vertical_stiffness.unwrap_or_else(|| {
                    let k = est(load.max(0.05 * w), h);
                    defaults.push(format!(
                        "wheels.{name}_tyre.vertical_stiffness_n_per_m not given: {k:.0} N/m for the roll plane (static deflection 10 % of the section height)"
                    ));
                    k
                });
                let ky = tyre.lateral_stiffness.unwrap_or_else(|| {
                    let k = 0.5 * kz;
                    defaults.push(format!(
                        "wheels.{name}_tyre.lateral_stiffness_n_per_m not given: {k:.0} N/m for the roll plane (half the radial)"
                    ));
                    k
                });
                radial += kz;
                lateral += ky;
                match tyre.vertical_damping {
                    Some(c) => damping_given += c,
                    None => damping_all_given = false,
                }
            }
            let crit = |k: f64| 2.0 * (k * 0.5 * t.mass).sqrt();
            let radial_damping = if damping_all_given {
                damping_given
            } else {
                let c = 0.1 * crit(radial);
                defaults.push(format!(
                    "tyre damping for the roll plane not given for every tyre: {c:.0} N s/m per side (10 % of critical)"
                ));
                c
            };
            let lateral_damping = radial_damping * (lateral / radial).sqrt();
            Section {
                half_track: 0.5 * wh.rear_track,
                width: wh.rear_tyre.width,
                radius: wh.rear_tyre.radius,
                section_height: h_r,
                radial_stiffness: radial,
                lateral_stiffness: lateral,
                radial_damping,
                lateral_damping,
                tracked: false,
            }
        }
        RunningGear::Tracked(tr) => {
            // A track is steel on rollers: stiff, its height the larger axle height doubled.
            let height = 2.0 * tr.sprocket_height.max(tr.idler_height);
            let k = tr.stiffness_per_length.map(|k| k * tr.contact_length).unwrap_or_else(|| {
                let k = w / (0.02 * height);
                defaults.push(format!(
                    "tracks.stiffness_n_per_m2 not given: {k:.0} N/m per track for the roll plane (the weight sinks it by 2 % of the track height)"
                ));
                k
            });
            let c = 0.1 * 2.0 * (k * 0.5 * t.mass).sqrt();
            Section {
                half_track: 0.5 * tr.gauge,
                width: tr.shoe_width,
                radius: 0.5 * height,
                section_height: 0.25 * height,
                radial_stiffness: k,
                lateral_stiffness: 0.5 * k,
                radial_damping: c,
                lateral_damping: c * 0.5f64.sqrt(),
                tracked: true,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::tractor::tests::BASE;

    fn tractor(extra: &str) -> Result<Tractor, String> {
        Tractor::from_toml_str(&format!("{BASE}{extra}"), "t.toml").map_err(|e| e.to_string())
    }

    #[test]
    fn defaults_without_block() {
        let t = tractor("").unwrap();
        let d = RollPlaneData::resolve(&t);
        assert_eq!(d.points.len(), 12);
        let outer = d.points.iter().find(|p| p.name == "tyre-tread-right-outer").unwrap();
        // Rear track 1.4 m, tyre width 0.3 m: the outer edge at y = −0.85.
        assert!((outer.position.x + 0.85).abs() < 1e-12);
        assert!((d.rops_height - 2.0).abs() < 1e-12);
        // Space between the rear tyres: 1.4 − 0.3.
        assert!((d.rops_width - 1.1).abs() < 1e-12);
        assert!(d.defaults.iter().any(|s| s.contains("rops_height_m")));
        let rops = d.points.iter().find(|p| p.name == "rops-top-right").unwrap();
        assert!((rops.position.x + 0.55).abs() < 1e-12);
        // The default ROPS curve absorbs 1.75 M J between 0.1 and 0.3 m.
        let e = |x: f64| rops.lateral.loading_energy(x);
        assert!(e(0.1) < 1.75 * 1000.0 && e(0.3) > 1.75 * 1000.0);
    }

    #[test]
    fn loading_energy_is_area() {
        let s = ForceDeflectionSpec::elastic_plastic(0.1, 100.0, 0.3, 200.0, 0.0);
        // 0.5·0.1·100 + 0.2·150 = 35; beyond 0.3 the slope 500 N/m continues.
        assert!((s.loading_energy(0.3) - 35.0).abs() < 1e-12);
        assert!((s.loading_force(0.4) - 250.0).abs() < 1e-12);
        assert!((s.loading_energy(0.4) - (35.0 + 0.1 * 225.0)).abs() < 1e-12);
    }

    #[test]
    fn explicit_points_and_errors() {
        let ok = tractor(
            "[rollplane]\nrops_height_m = 1.9\n[[rollplane.points]]\nname = \"a\"\nkind = \"rops\"\nposition_m = [-0.5, 1.9]\nlateral = { deflection_m_force_n = [[0.05, 1000.0], [0.2, 1500.0]] }\nvertical = { rigid = true }\n[[rollplane.points]]\nname = \"b\"\nkind = \"tyre\"\nposition_m = [-0.7, 0.0]\n",
        )
        .unwrap();
        let d = RollPlaneData::resolve(&ok);
        assert_eq!(d.points.len(), 3);
        assert!(d.points[0].vertical.is_rigid());
        assert_eq!(d.points[0].lateral.plastic, vec![false, true]);
        assert!((d.points[1].position.x + 0.85).abs() < 1e-12 && d.points[1].name == "b-outer");
        assert!(d.defaults.iter().any(|s| s.contains("point b")));

        let e = tractor("[rollplane]\nrops_height_m = 2.5\n").unwrap_err();
        assert!(e.contains("rollplane.rops_height_m") && e.contains("2.5"), "{e}");
        let e = tractor("[rollplane]\nrops_lateral = { deflection_m_force_n = [[0.05, 1000.0], [0.04, 1500.0]] }\n")
            .unwrap_err();
        assert!(
            e.contains("rollplane.rops_lateral.deflection_m_force_n[1]") && e.contains("increase"),
            "{e}"
        );
        let e = tractor("[rollplane]\nrops_lateral = { deflection_m_force_n = [[0.05, 1000.0]], plastic = [true] }\n")
            .unwrap_err();
        assert!(e.contains("plastic[0]") && e.contains("elastic"), "{e}");
        let e = tractor("[rollplane]\nrops_width = 1.0\n").unwrap_err();
        assert!(e.contains("unknown key"), "{e}");
    }

    #[test]
    fn mirror_swaps_explicit_points() {
        let t = tractor("[[rollplane.points]]\nname = \"rops-right\"\nkind = \"rops\"\nposition_m = [-0.5, 1.9]\n[[rollplane.points]]\nname = \"tyre-right\"\nkind = \"tyre\"\nposition_m = [-0.7, 0.0]\n")
            .unwrap();
        let d = RollPlaneData::resolve(&t.mirrored());
        let l = d.points.iter().find(|p| p.name == "rops-left").unwrap();
        assert!((l.position.x - 0.5).abs() < 1e-12);
        let s = RollPlaneData::resolve(&t.scaled(2.0));
        assert!((s.points[0].position.y - 0.95).abs() < 1e-12);
    }
}
