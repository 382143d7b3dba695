//! Terrain profiles in the roll plane: polylines with a soil on each segment,
//! and the two presets of Chisholm's accident survey — a bank 2–4 m high with
//! a face 0–40° from the vertical, and a long uniform slope.
//!
//! Ground axes: X horizontal, positive in the direction the tractor rolls;
//! Z up. A segment's outward normal points out of the ground.

use nalgebra::Vector2;
use overturn_model::rollplane::ForceDeflectionSpec;

use super::RollPlaneError;

/// Default sliding velocity at which friction of a structure on soil reaches
/// μ_max, m/s.
///
/// Chisholm 1979 (Appendix A(c)) gives friction a "very large" initial slope
/// only to avoid a jump at zero sliding. Friction acts on the body like a
/// damper of `F_n · dμ/dv`; under a 200 kN roof load a full friction at
/// 0.2 m/s is a 900 kN·s/m damper that the explicit 0.5 ms step cannot
/// follow (μ then chatters between ±μ_max step by step). From 0.5 m/s it
/// stays within the step for the loads of tractors up to about 10 t, and
/// the ROPS energy converges as the step is halved.
pub const DEFAULT_FULL_SLIP_VELOCITY: f64 = 0.5;

/// A soil: its normal force–penetration characteristic and its friction.
#[derive(Debug, Clone, PartialEq)]
pub struct DeformableSoil {
    /// Name shown in outputs.
    pub name: String,
    /// Normal force against penetration of a contact point (compression into
    /// the ground positive); plastic lines leave a crater.
    pub normal: ForceDeflectionSpec,
    /// Limiting friction coefficient μ_max of steel structure (ROPS, rims) on this soil.
    pub friction: f64,
    /// Limiting friction coefficient μ_max of a tyre on this soil.
    pub tyre_friction: f64,
    /// Sliding velocity at which sliding friction reaches μ_max, m/s (the
    /// "very large initial slope" of Chisholm 1979, Appendix A(c)).
    pub full_slip_velocity: f64,
}

impl DeformableSoil {
    /// Firm field soil or turf: elastic to 15 kN at 10 mm, then plastic with
    /// 1 MN/m (the contact area grows as the point sinks); recovery 15 MN/m,
    /// damping 5 kN·s/m; μ_max 0.6 for steel and 0.7 for tyres; full sliding
    /// friction from 0.5 m/s ([`DEFAULT_FULL_SLIP_VELOCITY`]).
    pub fn firm() -> DeformableSoil {
        DeformableSoil::preset("firm", [0.01, 15_000.0], [0.11, 115_000.0], 15.0e6, 5_000.0, 0.6, 0.7)
    }

    /// Soft (ploughed or wet) soil: elastic to 8 kN at 20 mm, plastic 0.4 MN/m;
    /// recovery 8 MN/m, damping 3 kN·s/m; μ_max 0.5 steel, 0.6 tyres.
    pub fn soft() -> DeformableSoil {
        DeformableSoil::preset("soft", [0.02, 8_000.0], [0.22, 88_000.0], 8.0e6, 3_000.0, 0.5, 0.6)
    }

    /// Hard, compacted ground (farm track): elastic to 50 kN at 5 mm, plastic
    /// 5 MN/m; recovery 50 MN/m, damping 10 kN·s/m; μ_max 0.6 steel, 0.8 tyres.
    pub fn hard() -> DeformableSoil {
        DeformableSoil::preset(
            "hard",
            [0.005, 50_000.0],
            [0.055, 300_000.0],
            50.0e6,
            10_000.0,
            0.6,
            0.8,
        )
    }

    /// The named presets: `firm`, `soft`, `hard`.
    pub fn named(name: &str) -> Option<DeformableSoil> {
        match name {
            "firm" => Some(DeformableSoil::firm()),
            "soft" => Some(DeformableSoil::soft()),
            "hard" => Some(DeformableSoil::hard()),
            _ => None,
        }
    }

    /// Names of the presets.
    pub const PRESETS: [&'static str; 3] = ["firm", "soft", "hard"];

    /// The same soil under a 1:n scale model (Froude similarity,
    /// docs/methods.md §7): deflections × `l` = 1/n, forces × l³, the
    /// full-slip velocity × √l; friction unchanged.
    pub fn froude_scaled(&self, l: f64) -> DeformableSoil {
        DeformableSoil {
            name: self.name.clone(),
            normal: self.normal.scaled(l),
            friction: self.friction,
            tyre_friction: self.tyre_friction,
            full_slip_velocity: self.full_slip_velocity * l.sqrt(),
        }
    }

    fn preset(
        name: &str,
        y: [f64; 2],
        p: [f64; 2],
        recovery: f64,
        damping: f64,
        mu: f64,
        mu_tyre: f64,
    ) -> DeformableSoil {
        let mut normal = ForceDeflectionSpec::elastic_plastic(y[0], y[1], p[0], p[1], damping);
        normal.recovery_stiffness = recovery;
        DeformableSoil {
            name: name.into(),
            normal,
            friction: mu,
            tyre_friction: mu_tyre,
            full_slip_velocity: DEFAULT_FULL_SLIP_VELOCITY,
        }
    }
}

/// A straight piece of the profile as given (before its corners are rounded).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Start vertex, m.
    pub a: Vector2<f64>,
    /// End vertex, m.
    pub b: Vector2<f64>,
    /// Unit tangent from `a` to `b`.
    pub t: Vector2<f64>,
    /// Unit outward normal (out of the ground).
    pub n: Vector2<f64>,
    /// Length, m.
    pub length: f64,
    /// Index into [`TerrainProfile::soils`].
    pub soil: usize,
    /// Surface angle, rad: the ground falls in +X at this angle (a vertical face is π/2).
    pub angle: f64,
}

/// A piece of the rounded surface the contacts see.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Primitive {
    /// A straight piece from `a` to `a + t·length`; the first and last extend without end.
    Line {
        a: Vector2<f64>,
        t: Vector2<f64>,
        n: Vector2<f64>,
        length: f64,
        lo: f64,
        hi: f64,
        soil: usize,
    },
    /// A circular fillet at a corner: centre, radius, the unit directions from
    /// the centre to its two ends, and whether the corner is a ridge (convex).
    Arc {
        c: Vector2<f64>,
        r: f64,
        d1: Vector2<f64>,
        d2: Vector2<f64>,
        convex: bool,
        soil: usize,
    },
}

/// Where a point is relative to the terrain surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Location {
    /// Index of the surface piece (a straight piece or a corner fillet).
    pub piece: usize,
    /// Signed distance from the surface, m (negative: in the ground).
    pub distance: f64,
    /// Nearest point of the surface, m.
    pub surface: Vector2<f64>,
    /// Outward normal of the surface there.
    pub n: Vector2<f64>,
    /// Tangent of the surface there (`n` turned clockwise: +X on level ground).
    pub t: Vector2<f64>,
    /// Index into [`TerrainProfile::soils`].
    pub soil: usize,
}

/// Default radius with which the corners of a profile are rounded, m.
///
/// A sharp corner would make the contact normal of a point pressed into it
/// jump from one face to the other, and with it the point's force and
/// deflections — energy the model would invent. Rounded, the normal is
/// continuous; real bank edges and feet are rounded too.
pub const DEFAULT_FILLET_RADIUS: f64 = 0.25;

/// A ground profile: a polyline in the roll plane with a soil per segment,
/// its interior corners rounded (see [`DEFAULT_FILLET_RADIUS`]). X must not
/// decrease along the profile (vertical faces are allowed, overhangs are
/// not). The first and last segments extend without end.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainProfile {
    /// Name shown in outputs.
    pub name: String,
    /// Vertices, m.
    pub vertices: Vec<Vector2<f64>>,
    /// Segments (one fewer than vertices).
    pub segments: Vec<Segment>,
    /// Soils referred to by the segments.
    pub soils: Vec<DeformableSoil>,
    /// Position of the bank edge (top of the face), m: the bank preset's, or
    /// in a profile the first ridge beyond which the ground falls steeper than 45°.
    pub edge: Option<Vector2<f64>>,
    /// Where the rounding of the bank edge begins on the top surface, m.
    pub edge_start: Option<Vector2<f64>>,
    /// Corner rounding radius, m.
    pub fillet_radius: f64,
    primitives: Vec<Primitive>,
    index: PieceIndex,
}

/// Pieces per block of the index (a block far from a point is passed over whole).
const BLOCK: usize = 16;

/// Reach of [`TerrainProfile::locate`], m: a piece farther from a point than
/// this does not decide where the point is while a nearer one covers it.
pub const LOCATE_REACH: f64 = 1.0;

/// Bounding boxes of the surface pieces for [`TerrainProfile::locate`]: `xlo`
/// and `xhi` made non-decreasing (each `xlo` the least of its own and the
/// later ones', each `xhi` the greatest of its own and the earlier ones'),
/// so that the pieces near an x are a contiguous range found by binary
/// search; the largest horizontal component of each piece's normals and the
/// y-ranges of blocks of [`BLOCK`] pieces; and the vertices' x and y ranges.
#[derive(Debug, Clone, Default, PartialEq)]
struct PieceIndex {
    xlo: Vec<f64>,
    xhi: Vec<f64>,
    ylo: Vec<f64>,
    yhi: Vec<f64>,
    /// The largest |n_x| of each piece's outward normals (plus 1e-6).
    nx: Vec<f64>,
    /// Of each block of [`BLOCK`] pieces: the y-range and the largest `nx`.
    blocks: Vec<[f64; 3]>,
    /// The largest `nx`.
    nx_max: f64,
    x: [f64; 2],
    y: [f64; 2],
}

impl PieceIndex {
    fn new(primitives: &[Primitive], vertices: &[Vector2<f64>]) -> PieceIndex {
        // A coordinate of `a + t·u`, `u` possibly infinite (the end pieces).
        let along = |a: f64, t: f64, u: f64| {
            if u.is_infinite() {
                if t == 0.0 {
                    a
                } else {
                    t.signum() * u.signum() * f64::INFINITY
                }
            } else {
                a + t * u
            }
        };
        // Rounding of the foot points: the boxes are grown by a nanometre.
        let pad = |v: f64| 1e-9 * (1.0 + v.abs());
        let n = primitives.len();
        let mut idx = PieceIndex {
            xlo: Vec::with_capacity(n),
            xhi: Vec::with_capacity(n),
            ylo: Vec::with_capacity(n),
            yhi: Vec::with_capacity(n),
            ..PieceIndex::default()
        };
        for p in primitives {
            let (x, y) = match *p {
                Primitive::Line { a, t, lo, hi, .. } => {
                    let (x0, x1) = (along(a.x, t.x, lo), along(a.x, t.x, hi));
                    let (y0, y1) = (along(a.y, t.y, lo), along(a.y, t.y, hi));
                    ([x0.min(x1), x0.max(x1)], [y0.min(y1), y0.max(y1)])
                }
                Primitive::Arc { c, r, .. } => ([c.x - r, c.x + r], [c.y - r, c.y + r]),
            };
            idx.xlo.push(x[0] - pad(x[0]));
            idx.xhi.push(x[1] + pad(x[1]));
            idx.ylo.push(y[0] - pad(y[0]));
            idx.yhi.push(y[1] + pad(y[1]));
        }
        for i in 1..n {
            idx.xhi[i] = idx.xhi[i].max(idx.xhi[i - 1]);
        }
        for i in (0..n.saturating_sub(1)).rev() {
            idx.xlo[i] = idx.xlo[i].min(idx.xlo[i + 1]);
        }
        let range = |f: fn(&Vector2<f64>) -> f64| {
            vertices
                .iter()
                .map(f)
                .fold([f64::INFINITY, f64::NEG_INFINITY], |r, v| [r[0].min(v), r[1].max(v)])
        };
        idx.nx = primitives
            .iter()
            .map(|p| match *p {
                Primitive::Line { n, .. } => n.x.abs(),
                // The normal turns from one end's to the other's, in the upper half-plane.
                Primitive::Arc { d1, d2, .. } => d1.x.abs().max(d2.x.abs()),
            } + 1e-6)
            .collect();
        idx.blocks = (0..n.div_ceil(BLOCK))
            .map(|b| {
                let r = b * BLOCK..((b + 1) * BLOCK).min(n);
                let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let lo = idx.ylo[r.clone()].iter().copied().fold(f64::INFINITY, f64::min);
                [lo, max(&idx.yhi[r.clone()]), max(&idx.nx[r])]
            })
            .collect();
        idx.nx_max = idx.nx.iter().copied().fold(0.0, f64::max);
        idx.x = range(|v| v.x);
        idx.y = range(|v| v.y);
        idx
    }
}

/// A bank of Chisholm's accident survey (Fig. 1(d)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BankProfile {
    /// Height of the bank face, m (Chisholm 1979: 2–4 m are the severe cases).
    pub height: f64,
    /// Angle of the face from the vertical, rad (Chisholm 1979: 0–40°).
    pub face_from_vertical: f64,
    /// Slope of the top surface, falling towards the edge, rad.
    pub top_slope: f64,
    /// Slope of the lower ground, falling away from the bank, rad.
    pub lower_slope: f64,
    /// Length of the top surface, m (default 15).
    pub top_length: f64,
    /// Length of the lower ground, m (default 40).
    pub lower_length: f64,
}

impl BankProfile {
    /// A bank of `height` m with a face `face_deg` from the vertical, level
    /// top and lower ground.
    pub fn new(height: f64, face_from_vertical: f64) -> Self {
        BankProfile {
            height,
            face_from_vertical,
            top_slope: 0.0,
            lower_slope: 0.0,
            top_length: 15.0,
            lower_length: 40.0,
        }
    }
}

impl TerrainProfile {
    /// A profile through `vertices` with `soils[segment_soil[i]]` on segment i.
    pub fn profile(
        name: impl Into<String>,
        vertices: Vec<Vector2<f64>>,
        soils: Vec<DeformableSoil>,
        segment_soil: &[usize],
    ) -> Result<TerrainProfile, RollPlaneError> {
        let bad = |key: &str, value: String, c: &str| RollPlaneError::Invalid {
            key: key.into(),
            value,
            constraint: c.into(),
        };
        if vertices.len() < 2 {
            return Err(bad(
                "terrain.points_m",
                format!("{} point(s)", vertices.len()),
                "a profile needs at least two points",
            ));
        }
        if segment_soil.len() != vertices.len() - 1 {
            return Err(bad(
                "terrain.segment_soils",
                format!("{} entries", segment_soil.len()),
                &format!("needs one soil per segment ({})", vertices.len() - 1),
            ));
        }
        let mut segments = Vec::new();
        for (i, w) in vertices.windows(2).enumerate() {
            let (a, b) = (w[0], w[1]);
            if !(a.x.is_finite() && a.y.is_finite() && b.x.is_finite() && b.y.is_finite()) {
                return Err(bad(
                    &format!("terrain.points_m[{}]", i + 1),
                    format!("[{}, {}]", b.x, b.y),
                    "must be finite",
                ));
            }
            let d = b - a;
            let length = d.norm();
            if length < 1e-6 {
                return Err(bad(
                    &format!("terrain.points_m[{}]", i + 1),
                    format!("[{}, {}]", b.x, b.y),
                    "consecutive points must differ (by at least 1 µm)",
                ));
            }
            if d.x < -1e-12 {
                return Err(bad(
                    &format!("terrain.points_m[{}]", i + 1),
                    format!("[{}, {}]", b.x, b.y),
                    "x must not decrease along the profile (an overhang cannot be represented)",
                ));
            }
            let s = segment_soil[i];
            if s >= soils.len() {
                return Err(bad(
                    &format!("terrain.segment_soils[{i}]"),
                    s.to_string(),
                    "refers to no soil",
                ));
            }
            let t = d / length;
            segments.push(Segment {
                a,
                b,
                t,
                n: Vector2::new(-t.y, t.x),
                length,
                soil: s,
                angle: (-t.y).atan2(t.x),
            });
        }
        let edge = (1..segments.len())
            .find(|&i| {
                let (s1, s2) = (segments[i - 1], segments[i]);
                s1.t.x * s2.t.y - s1.t.y * s2.t.x < 0.0 && s2.angle > std::f64::consts::FRAC_PI_4
            })
            .map(|i| vertices[i]);
        let mut t = TerrainProfile {
            name: name.into(),
            vertices,
            segments,
            soils,
            edge,
            edge_start: None,
            fillet_radius: DEFAULT_FILLET_RADIUS,
            primitives: Vec::new(),
            index: PieceIndex::default(),
        };
        t.round_corners(DEFAULT_FILLET_RADIUS);
        Ok(t)
    }

    /// The same profile under a 1:n scale model: every length and the corner
    /// rounding × `l` = 1/n, its soils [`DeformableSoil::froude_scaled`].
    pub fn froude_scaled(&self, l: f64, name: impl Into<String>) -> Result<TerrainProfile, RollPlaneError> {
        let segment_soil: Vec<usize> = self.segments.iter().map(|s| s.soil).collect();
        let mut t = TerrainProfile::profile(
            name,
            self.vertices.iter().map(|v| v * l).collect(),
            self.soils.iter().map(|s| s.froude_scaled(l)).collect(),
            &segment_soil,
        )?;
        // The bank preset names its edge where the face is less steep than
        // the profile's own rule finds; the scaled edge is the same corner.
        t.edge = self.edge.map(|e| e * l);
        t.round_corners(self.fillet_radius * l);
        Ok(t)
    }

    /// The same profile with its corners rounded to `radius` m (0: sharp).
    pub fn with_fillet_radius(mut self, radius: f64) -> TerrainProfile {
        self.round_corners(radius.max(0.0));
        self
    }

    fn round_corners(&mut self, radius: f64) {
        self.fillet_radius = radius;
        let n = self.segments.len();
        self.edge_start = self.edge;
        // Trim of each segment at its start and end, and the arcs between.
        let mut trim = vec![[0.0f64; 2]; n];
        let mut arcs = Vec::new();
        for i in 1..n {
            let (s1, s2) = (self.segments[i - 1], self.segments[i]);
            let cross = s1.t.x * s2.t.y - s1.t.y * s2.t.x;
            let phi = cross.atan2(s1.t.dot(&s2.t));
            if radius <= 0.0 || phi.abs() < 1e-9 {
                arcs.push(None);
                continue;
            }
            let half = 0.5 * phi.abs();
            let max_len = 0.45 * s1.length.min(s2.length);
            let r = radius.min(max_len / half.tan());
            let lt = r * half.tan();
            trim[i - 1][1] = lt;
            trim[i][0] = lt;
            let v = s1.b;
            let t1 = v - s1.t * lt;
            if self.edge == Some(v) {
                self.edge_start = Some(t1);
            }
            let t2 = v + s2.t * lt;
            // Turning left (towards the outward normal) is a valley: the centre is in the air.
            let convex = phi < 0.0;
            let c = if convex { t1 - s1.n * r } else { t1 + s1.n * r };
            let soil = if s1.soil == s2.soil { s1.soil } else { s2.soil };
            arcs.push(Some(Primitive::Arc {
                c,
                r,
                d1: (t1 - c) / r,
                d2: (t2 - c) / r,
                convex,
                soil,
            }));
        }
        let mut prims = Vec::new();
        for (i, s) in self.segments.iter().enumerate() {
            let length = s.length - trim[i][0] - trim[i][1];
            prims.push(Primitive::Line {
                a: s.a + s.t * trim[i][0],
                t: s.t,
                n: s.n,
                length,
                lo: if i == 0 { f64::NEG_INFINITY } else { 0.0 },
                hi: if i + 1 == n { f64::INFINITY } else { length },
                soil: s.soil,
            });
            if let Some(Some(a)) = arcs.get(i) {
                prims.push(*a);
            }
        }
        self.index = PieceIndex::new(&prims, &self.vertices);
        self.primitives = prims;
    }

    /// The rounded surface as a polyline (for drawings), m.
    pub fn outline(&self) -> Vec<Vector2<f64>> {
        let mut pts = vec![self.vertices[0]];
        for p in &self.primitives {
            match *p {
                Primitive::Line { a, t, length, .. } => {
                    pts.push(a);
                    pts.push(a + t * length);
                }
                Primitive::Arc { c, r, d1, d2, .. } => {
                    let a1 = d1.y.atan2(d1.x);
                    let mut da = d2.y.atan2(d2.x) - a1;
                    while da > std::f64::consts::PI {
                        da -= 2.0 * std::f64::consts::PI;
                    }
                    while da < -std::f64::consts::PI {
                        da += 2.0 * std::f64::consts::PI;
                    }
                    for k in 1..8 {
                        let a = a1 + da * f64::from(k) / 8.0;
                        pts.push(c + Vector2::new(a.cos(), a.sin()) * r);
                    }
                }
            }
        }
        pts.push(self.vertices[self.vertices.len() - 1]);
        pts.dedup_by(|a, b| (*a - *b).norm() < 1e-9);
        pts
    }

    /// The point of the (rounded) surface at horizontal position `x`, with
    /// its location: bisection along the vertical, which crosses a profile
    /// without overhangs once.
    pub fn surface_point(&self, x: f64) -> (Vector2<f64>, Location) {
        let top = self.vertices.iter().map(|v| v.y).fold(f64::NEG_INFINITY, f64::max) + 10.0;
        let (mut lo, mut hi) = (self.lowest() - 10.0, top);
        for _ in 0..80 {
            let mid = 0.5 * (lo + hi);
            if self.distance(&Vector2::new(x, mid)) > 0.0 {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        let p = Vector2::new(x, 0.5 * (lo + hi));
        (p, self.locate(&p))
    }

    /// The bank preset: top surface (falling towards the edge), the face,
    /// the lower ground; the edge at X = 0, Z = height; one soil throughout.
    pub fn bank(p: &BankProfile, soil: DeformableSoil) -> Result<TerrainProfile, RollPlaneError> {
        let bad = |key: &str, v: f64, c: &str| RollPlaneError::Invalid {
            key: key.into(),
            value: v.to_string(),
            constraint: c.into(),
        };
        if !(p.height > 0.0 && p.height.is_finite()) {
            return Err(bad("terrain.bank_height_m", p.height, "must be greater than zero"));
        }
        let deg = p.face_from_vertical.to_degrees();
        if !(0.0..=80.0).contains(&deg) {
            return Err(bad(
                "terrain.face_from_vertical_deg",
                deg,
                "must lie between 0 and 80 (Chisholm 1979 surveyed 0–40)",
            ));
        }
        for (k, v) in [
            ("terrain.top_slope_deg", p.top_slope),
            ("terrain.lower_slope_deg", p.lower_slope),
        ] {
            if v.is_nan() || v.to_degrees().abs() > 60.0 {
                return Err(bad(k, v.to_degrees(), "must lie between -60 and 60"));
            }
        }
        let edge = Vector2::new(0.0, p.height);
        let top = edge + Vector2::new(-p.top_slope.cos(), p.top_slope.sin()) * p.top_length;
        let foot = Vector2::new(p.height * p.face_from_vertical.tan(), 0.0);
        let far = foot + Vector2::new(p.lower_slope.cos(), -p.lower_slope.sin()) * p.lower_length;
        let name = format!(
            "bank {:.2} m, face {:.1}° from vertical, top slope {:.1}°, lower slope {:.1}°, {} soil",
            p.height,
            deg,
            p.top_slope.to_degrees(),
            p.lower_slope.to_degrees(),
            soil.name
        );
        let mut t = TerrainProfile::profile(name, vec![top, edge, foot, far], vec![soil], &[0, 0, 0])?;
        if t.edge != Some(edge) {
            // A face less steep than 45° is still this preset's bank edge.
            t.edge = Some(edge);
            t.round_corners(t.fillet_radius);
        }
        Ok(t)
    }

    /// A long uniform slope falling at `slope` rad in +X through the origin,
    /// `uphill` m of it behind the origin and `downhill` m ahead.
    pub fn uniform_slope(
        slope: f64,
        uphill: f64,
        downhill: f64,
        soil: DeformableSoil,
    ) -> Result<TerrainProfile, RollPlaneError> {
        let deg = slope.to_degrees();
        if !(0.0..=60.0).contains(&deg) {
            return Err(RollPlaneError::Invalid {
                key: "terrain.slope_deg".into(),
                value: deg.to_string(),
                constraint: "must lie between 0 and 60".into(),
            });
        }
        let d = Vector2::new(slope.cos(), -slope.sin());
        let name = format!("uniform slope {deg:.1}°, {} soil", soil.name);
        TerrainProfile::profile(
            name,
            vec![-d * uphill, Vector2::zeros(), d * downhill],
            vec![soil],
            &[0, 0],
        )
    }

    /// Surface height and segment at horizontal position `x` (the upper end
    /// of a vertical face at its x), for placing a tractor on the ground.
    pub fn surface_at(&self, x: f64) -> (f64, usize) {
        for (i, s) in self.segments.iter().enumerate() {
            let last = i + 1 == self.segments.len();
            if s.b.x - s.a.x > 1e-12 && (x <= s.b.x || last) && (x >= s.a.x || i == 0) {
                let f = (x - s.a.x) / (s.b.x - s.a.x);
                return (s.a.y + f * (s.b.y - s.a.y), i);
            }
        }
        (self.vertices[0].y, 0)
    }

    /// Where a point is: among the surface pieces that cover the point (its
    /// perpendicular foot lies on them) within [`LOCATE_REACH`] of it, the
    /// nearest (on a tie the one in whose ground it lies, then the lower
    /// index: `nearer`). Where no
    /// piece covers the point within the reach, the reach is widened
    /// (×4 at a time) until one does or every piece is included; if it is
    /// in no piece's extent at all (beside a sharp ridge), the nearest vertex.
    ///
    /// The reach is what keeps a far piece out: a piece's strip of
    /// perpendiculars has no end, so without it a piece 30 m away could
    /// declare a point in the air 30 m deep in its ground. It cannot change a
    /// realistic contact: a contact point is in the ground by its soil
    /// penetration alone, 0.38 m at most in every example scenario with every
    /// example tractor (a ROPS corner digging into firm soil on the 25° slope),
    /// less than half the reach; the ground it presses into is then within
    /// the reach and wins as it did when every piece was scanned. The pieces
    /// are found through an index built with the profile (their x-extents,
    /// which do not decrease along a profile without overhangs): a binary
    /// search and the pieces within the reach, O(log n) per point instead of
    /// a scan of every piece.
    pub fn locate(&self, p: &Vector2<f64>) -> Location {
        self.locate_with(p, self.primitives.len() <= BLOCK)
    }

    /// [`TerrainProfile::locate`], the pieces near the point found by a scan
    /// of all (`scan`) or through the index.
    fn locate_with(&self, p: &Vector2<f64>, scan: bool) -> Location {
        if !(p.x.is_finite() && p.y.is_finite()) {
            return self.choose(0..self.primitives.len(), p, f64::INFINITY);
        }
        // No piece is farther from the point than the farthest corner of the
        // vertices' bounding box (every piece's foot for this point lies in
        // it or on an end line through a vertex): beyond that, all pieces count.
        let far = (p.x - self.index.x[0]).abs().max((p.x - self.index.x[1]).abs())
            + (p.y - self.index.y[0]).abs().max((p.y - self.index.y[1]).abs());
        let mut reach = LOCATE_REACH;
        loop {
            if reach >= far {
                return self.choose(0..self.primitives.len(), p, f64::INFINITY);
            }
            // A profile of one index block (the presets: five pieces) is
            // scanned: the index passes over only pieces that cannot change
            // the choice, so the scan within the reach chooses the same piece,
            // and without the index's bookkeeping it costs a third.
            let near = if scan {
                self.choose_within(0..self.primitives.len(), p, reach)
            } else {
                self.choose_near(p, reach)
            };
            if let Some(loc) = near {
                return loc;
            }
            reach *= 4.0;
        }
    }

    /// The choice of [`TerrainProfile::locate`] among the pieces that cover
    /// `p` within `reach`, found through the index: two runs of blocks of
    /// pieces from the block of the first piece that reaches `p.x`, to the
    /// right and to the left, each in order of the horizontal gap between
    /// `p` and the blocks' boxes. A piece that covers `p` at a distance `d`
    /// has its foot `d·|n_x|` beside `p` (`n` the normal there) and within its
    /// box, so a box at a gap `g` and a distance `e` from `p` holds no piece
    /// nearer than `max(e, g / max|n_x|)`. A piece (or a block) is passed
    /// over when that exceeds what could still change the choice: the reach,
    /// or the distance of the best piece so far. A run ends where no later
    /// block can change the choice. Ties are broken as in the scan (`nearer`).
    fn choose_near(&self, p: &Vector2<f64>, reach: f64) -> Option<Location> {
        let idx = &self.index;
        let n = self.primitives.len();
        let mut best: Option<Location> = None;
        let slack = 1e-9 * (1.0 + p.x.abs());
        // Whether a box can hold a piece within `bound` of `p`.
        let near =
            |gx: f64, gy: f64, nx: f64, bound: f64| gx * gx + gy * gy <= bound * bound && gx <= bound * nx + slack;
        // Whether a box (gaps `gx`, `gy`, normals up to `nx`) can change the
        // choice: hold a piece nearer than the best so far, within the reach.
        let relevant = |gx: f64, gy: f64, nx: f64, best: &Option<Location>| {
            near(gx, gy, nx, best.map_or(reach, |b| b.distance.abs().min(reach)))
        };
        let gap_y = |y0: f64, y1: f64| (y0 - p.y).max(p.y - y1).max(0.0);
        let blocks = n.div_ceil(BLOCK);
        let start = idx.xhi.partition_point(|&x| x < p.x).min(n - 1) / BLOCK;
        for rightwards in [true, false] {
            let mut b = if rightwards { start } else { start.wrapping_sub(1) };
            while b < blocks {
                let (first, last) = (b * BLOCK, ((b + 1) * BLOCK).min(n) - 1);
                let (x0, x1) = (idx.xlo[first], idx.xhi[last]);
                let gx = if rightwards { x0 - p.x } else { p.x - x1 }.max(0.0);
                // Later blocks of the run are farther still.
                let bound = best.map_or(reach, |b| reach.min(b.distance.abs()));
                if gx > bound * idx.nx_max + slack {
                    break;
                }
                let [y0, y1, nx] = idx.blocks[b];
                if relevant(gx, gap_y(y0, y1), nx, &best) {
                    for k in 0..=last - first {
                        let i = if rightwards { first + k } else { last - k };
                        let gx = (idx.xlo[i] - p.x).max(p.x - idx.xhi[i]).max(0.0);
                        if !relevant(gx, gap_y(idx.ylo[i], idx.yhi[i]), idx.nx[i], &best) {
                            continue;
                        }
                        let Some(loc) = self.piece_location(i, p) else {
                            continue;
                        };
                        if loc.distance.abs() > reach {
                            continue;
                        }
                        if best.is_none_or(|b| nearer(loc.distance, loc.piece, b.distance, b.piece)) {
                            best = Some(loc);
                        }
                    }
                }
                b = if rightwards { b + 1 } else { b.wrapping_sub(1) };
            }
        }
        best
    }

    /// [`TerrainProfile::locate`] as a scan of every piece without a reach
    /// (as it was before the index): what the index reproduces for points
    /// near the surface.
    #[cfg(test)]
    fn locate_by_scan(&self, p: &Vector2<f64>) -> Location {
        self.choose(0..self.primitives.len(), p, f64::INFINITY)
    }

    /// The choice of [`TerrainProfile::locate`] among `pieces` (in
    /// increasing order) that cover `p` within `reach`; the nearest vertex
    /// when none does.
    fn choose(&self, pieces: impl Iterator<Item = usize>, p: &Vector2<f64>, reach: f64) -> Location {
        self.choose_within(pieces, p, reach).unwrap_or_else(|| {
            // Outside every piece's extent (beside a sharp ridge): in the air,
            // measured from the nearest vertex.
            let v = self
                .vertices
                .iter()
                .copied()
                .min_by(|a, b| (p - a).norm().total_cmp(&(p - b).norm()))
                .unwrap_or_else(Vector2::zeros);
            let d = (p - v).norm();
            let n = if d > 0.0 { (p - v) / d } else { Vector2::new(0.0, 1.0) };
            Location {
                piece: 0,
                distance: d,
                surface: v,
                n,
                t: Vector2::new(n.y, -n.x),
                soil: self.segments[0].soil,
            }
        })
    }

    fn choose_within(&self, pieces: impl Iterator<Item = usize>, p: &Vector2<f64>, reach: f64) -> Option<Location> {
        // The choice is made on the distances; only the chosen piece's
        // location is built (`piece_distance` is its arithmetic).
        let mut best: Option<(f64, usize)> = None;
        for i in pieces {
            let Some(d) = self.piece_distance(i, p, reach) else {
                continue;
            };
            if d.abs() > reach {
                continue;
            }
            if best.is_none_or(|b| nearer(d, i, b.0, b.1)) {
                best = Some((d, i));
            }
        }
        best.and_then(|(_, i)| self.piece_location(i, p))
    }

    /// The point's location relative to piece `i`, if the piece covers it.
    fn piece_location(&self, i: usize, p: &Vector2<f64>) -> Option<Location> {
        match self.primitives[i] {
            Primitive::Line {
                a, t, n, lo, hi, soil, ..
            } => {
                let r = p - a;
                let u = r.dot(&t);
                if u < lo || u > hi {
                    return None;
                }
                let d = r.dot(&n);
                Some(Location {
                    piece: i,
                    distance: d,
                    surface: p - n * d,
                    n,
                    t,
                    soil,
                })
            }
            Primitive::Arc {
                c,
                r,
                d1,
                d2,
                convex,
                soil,
            } => {
                let (dq, len) = arc_direction(p - c, &d1, &d2)?;
                let (d, n) = if convex { (len - r, dq) } else { (r - len, -dq) };
                Some(Location {
                    piece: i,
                    distance: d,
                    surface: c + dq * r,
                    n,
                    t: Vector2::new(n.y, -n.x),
                    soil,
                })
            }
        }
    }

    /// The signed distance of `piece_location(i, p)`, by the same
    /// operations (so the same value), without the rest of the location;
    /// `None` too for an arc whose circle is certainly farther than `reach`
    /// from `p` (its distance would exceed the reach: the margin of 1e-9
    /// covers the rounding of the square root), before its square root.
    #[inline]
    fn piece_distance(&self, i: usize, p: &Vector2<f64>, reach: f64) -> Option<f64> {
        match self.primitives[i] {
            Primitive::Line { a, t, n, lo, hi, .. } => {
                let r = p - a;
                let u = r.dot(&t);
                if u < lo || u > hi {
                    return None;
                }
                Some(r.dot(&n))
            }
            Primitive::Arc {
                c, r, d1, d2, convex, ..
            } => {
                let q = p - c;
                let out = (r + reach) * (1.0 + 1e-9);
                if q.norm_squared() > out * out {
                    return None;
                }
                let (_, len) = arc_direction(q, &d1, &d2)?;
                Some(if convex { len - r } else { r - len })
            }
        }
    }

    /// Signed distance of a point from the ground surface, m (negative: in the ground).
    pub fn distance(&self, p: &Vector2<f64>) -> f64 {
        self.locate(p).distance
    }

    /// Height of the lowest vertex, m (for the potential-energy datum).
    pub fn lowest(&self) -> f64 {
        self.vertices.iter().map(|v| v.y).fold(f64::INFINITY, f64::min)
    }
}

/// Whether a piece at signed distance `d` (index `i`) locates a point before
/// the best so far (`db`, `ib`): the nearer surface, on a tie the ground over
/// the air, then the lower index. With the corners rounded the surface is
/// smooth, so its nearest point is the foot on some piece and the side of
/// that piece is the side of the surface: the signed distance. (Preferring
/// any piece in whose ground the point lies, as before, let the face of a
/// ridge sharper than 90° — a bank top falling 45° away from the edge —
/// claim a point just above the top as 0.8 m deep in its ground.)
#[inline]
fn nearer(d: f64, i: usize, db: f64, ib: usize) -> bool {
    let (a, b) = (d.abs(), db.abs());
    a < b || (a == b && ((d <= 0.0 && db > 0.0) || ((d <= 0.0) == (db <= 0.0) && i < ib)))
}

/// The unit direction of `q` (a point less an arc's centre) and its length,
/// where the point lies in the arc's wedge between the end directions `d1`
/// and `d2`; `None` at the centre or outside the wedge.
#[inline]
fn arc_direction(q: Vector2<f64>, d1: &Vector2<f64>, d2: &Vector2<f64>) -> Option<(Vector2<f64>, f64)> {
    let len = q.norm();
    if len < 1e-12 {
        return None;
    }
    let dq = q / len;
    let cr = |a: &Vector2<f64>, b: &Vector2<f64>| a.x * b.y - a.y * b.x;
    let s12 = cr(d1, d2);
    if cr(d1, &dq) * s12 < 0.0 || cr(&dq, d2) * s12 < 0.0 || dq.dot(&(d1 + d2)) <= 0.0 {
        return None;
    }
    Some((dq, len))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bank_geometry() {
        let b = BankProfile::new(3.0, 20f64.to_radians());
        let t = TerrainProfile::bank(&b, DeformableSoil::firm()).unwrap();
        assert_eq!(t.segments.len(), 3);
        let face = t.segments[1];
        // Outward normal of the face points away from the bank and upwards.
        assert!(face.n.x > 0.0 && face.n.y > 0.0);
        assert!((face.angle.to_degrees() - 70.0).abs() < 1e-9);
        // A point just under the top surface well before the edge lies in the top.
        let l = t.locate(&Vector2::new(-0.5, 2.99));
        assert_eq!(l.piece, 0);
        assert!((l.distance + 0.01).abs() < 1e-12);
        // Below the middle of the face, the face's normal.
        let l = t.locate(&Vector2::new(0.3, 1.5));
        assert!((l.n - face.n).norm() < 1e-12 && l.distance < 0.0);
        // Round the edge the normal turns continuously from the top's to the face's.
        let mut prev = t.locate(&Vector2::new(-0.5, 2.95)).n;
        for k in 0..=100 {
            let a = f64::from(k) / 100.0 * 70f64.to_radians();
            let p = t.edge_start.unwrap() + Vector2::new(a.sin(), a.cos() - 1.0) * 0.25
                - Vector2::new(a.sin(), a.cos()) * 0.02;
            let n = t.locate(&p).n;
            assert!((n - prev).norm() < 0.05, "normal jumps at {k}: {n:?} after {prev:?}");
            prev = n;
        }
        // In the air beside the face.
        assert!(t.distance(&Vector2::new(1.5, 1.0)) > 0.0);
        assert!((t.surface_at(-2.0).0 - 3.0).abs() < 1e-12);
        assert!((t.surface_at(5.0).0).abs() < 1e-12);
    }

    #[test]
    fn slope_and_overhang() {
        let t = TerrainProfile::uniform_slope(30f64.to_radians(), 10.0, 50.0, DeformableSoil::soft()).unwrap();
        let p = Vector2::new(2.0, -2.0 * 30f64.to_radians().tan() + 0.5);
        // 0.5 m above the surface vertically is 0.5·cos 30° along the normal.
        assert!((t.distance(&p) - 0.5 * 30f64.to_radians().cos()).abs() < 1e-12);
        let e = TerrainProfile::profile(
            "x",
            vec![Vector2::new(0.0, 0.0), Vector2::new(-1.0, -1.0)],
            vec![DeformableSoil::firm()],
            &[0],
        )
        .unwrap_err();
        let _ = Vector2::new(0.0, 0.0);
        assert!(e.to_string().contains("overhang"), "{e}");
    }

    /// The 16,000-point hillside of the test kit.
    fn long_profile() -> TerrainProfile {
        let points: Vec<Vector2<f64>> = overturn_testkit::long_hillside_points()
            .into_iter()
            .map(|[x, z]| Vector2::new(x, z))
            .collect();
        let n = points.len() - 1;
        TerrainProfile::profile("long hillside", points, vec![DeformableSoil::firm()], &vec![0; n]).unwrap()
    }

    #[test]
    fn locate_through_the_index_agrees_with_the_scan_near_the_surface() {
        let t = long_profile();
        let (x0, x1) = (t.vertices[0].x, t.vertices[t.vertices.len() - 1].x);
        let mut seed: u64 = 7;
        let mut next = || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        // Within 0.5 m of the surface, and a few far above and below it
        // (where the reach is widened), and beyond both ends.
        for k in 0..3000 {
            let x = x0 - 5.0 + (x1 - x0 + 10.0) * next();
            let offset = if k % 10 == 0 {
                40.0 * (next() - 0.5)
            } else {
                next() - 0.5
            };
            let p = Vector2::new(x, t.surface_at(x).0 + offset);
            assert_eq!(t.locate(&p), t.locate_by_scan(&p), "at {p:?}");
        }
        // On the bank example's sharp-cornered face too (no pieces beyond the reach).
        let bank = TerrainProfile::bank(&BankProfile::new(3.0, 20f64.to_radians()), DeformableSoil::firm())
            .unwrap()
            .with_fillet_radius(0.0);
        for k in 0..400 {
            let p = Vector2::new(-4.0 + 0.02 * f64::from(k), 3.5 - 0.01 * f64::from(k));
            assert_eq!(bank.locate(&p), bank.locate_by_scan(&p), "at {p:?}");
        }
    }

    /// The preset profiles and a valley-and-ridge profile, each of one
    /// index block (the scan's case).
    fn small_profiles() -> Vec<TerrainProfile> {
        let mut v = Vec::new();
        for (h, face, top, lower) in [
            (3.0, 20.0, 0.0, 0.0),
            (2.0, 0.0, 5.0, 0.0),
            (4.0, 40.0, -10.0, 8.0),
            (1.5, 80.0, 20.0, -15.0),
        ] {
            let mut b = BankProfile::new(h, f64::to_radians(face));
            b.top_slope = f64::to_radians(top);
            b.lower_slope = f64::to_radians(lower);
            v.push(TerrainProfile::bank(&b, DeformableSoil::firm()).unwrap());
        }
        v.push(TerrainProfile::uniform_slope(25f64.to_radians(), 10.0, 25.0, DeformableSoil::soft()).unwrap());
        let pts = [
            [-10.0, 8.0],
            [0.0, 0.0],
            [0.3, -0.4],
            [0.6, 0.0],
            [8.0, 0.5],
            [9.0, -3.0],
            [30.0, -3.0],
        ];
        let pts: Vec<Vector2<f64>> = pts.iter().map(|p| Vector2::new(p[0], p[1])).collect();
        v.push(TerrainProfile::profile("ditch and ridge", pts, vec![DeformableSoil::firm()], &[0; 6]).unwrap());
        for t in &v {
            assert!(t.primitives.len() <= BLOCK);
        }
        v
    }

    /// Points near, above and below the surface of `t`, and far from it.
    fn probe_points(t: &TerrainProfile, count: usize) -> Vec<Vector2<f64>> {
        let (x0, x1) = (t.vertices[0].x, t.vertices[t.vertices.len() - 1].x);
        let mut seed: u64 = 11;
        let mut next = move || {
            seed = seed
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        (0..count)
            .map(|k| {
                let x = x0 - 3.0 + (x1 - x0 + 6.0) * next();
                let offset = match k % 4 {
                    0 => 20.0 * (next() - 0.5),
                    1 => 3.0 * (next() - 0.5),
                    _ => 0.6 * (next() - 0.5),
                };
                Vector2::new(x, t.surface_point(x).0.y + offset)
            })
            .collect()
    }

    #[test]
    fn the_scan_of_a_small_profile_chooses_as_the_index() {
        for t in small_profiles() {
            for p in probe_points(&t, 4000) {
                assert_eq!(t.locate_with(&p, true), t.locate_with(&p, false), "{} at {p:?}", t.name);
            }
        }
    }

    /// The clearance bounds of the idle contact points and of the impulse
    /// model's vertices rest on this: for a point in the air the located
    /// distance is its distance to the (rounded) surface, which changes no
    /// faster than the point moves. The surface distance here is the least
    /// over the pieces of the distance to the nearest point of each (a
    /// straight piece clamped to its ends, an arc to its end points outside
    /// its sector).
    #[test]
    fn in_the_air_the_located_distance_is_the_distance_to_the_surface() {
        for t in small_profiles() {
            let exact = |p: &Vector2<f64>| {
                t.primitives
                    .iter()
                    .map(|q| match *q {
                        Primitive::Line { a, t, lo, hi, .. } => (p - (a + t * (p - a).dot(&t).clamp(lo, hi))).norm(),
                        Primitive::Arc { c, r, d1, d2, .. } => {
                            let e = (p - (c + d1 * r)).norm().min((p - (c + d2 * r)).norm());
                            let dq = (p - c).normalize();
                            let cr = |a: &Vector2<f64>, b: &Vector2<f64>| a.x * b.y - a.y * b.x;
                            let s12 = cr(&d1, &d2);
                            let within =
                                cr(&d1, &dq) * s12 >= 0.0 && cr(&dq, &d2) * s12 >= 0.0 && dq.dot(&(d1 + d2)) > 0.0;
                            if within {
                                e.min(((p - c).norm() - r).abs())
                            } else {
                                e
                            }
                        }
                    })
                    .fold(f64::INFINITY, f64::min)
            };
            let mut checked = 0;
            for p in probe_points(&t, 4000) {
                let l = t.locate(&p);
                if l.distance > 0.0 {
                    // 1e-9 m: round-off of the two computations.
                    let e = exact(&p);
                    assert!(
                        (l.distance - e).abs() < 1e-9,
                        "{} at {p:?}: {} against {e}",
                        t.name,
                        l.distance
                    );
                    checked += 1;
                }
            }
            assert!(checked > 1000, "{}: {checked} points in the air", t.name);
        }
    }

    /// The reach keeps a far piece out: on a 30 m bank with a 45° bump on
    /// its top 12 m before the edge, the bump's strip of perpendiculars
    /// reaches down to the lower ground 18 m beyond the face, where a point
    /// 0.5 m in the air lies 42 m deep in the bump's ground.
    #[test]
    fn a_far_piece_does_not_decide_a_point_near_the_surface() {
        let t = TerrainProfile::profile(
            "bump on a bank",
            vec![
                Vector2::new(-50.0, 30.0),
                Vector2::new(-12.0, 30.0),
                Vector2::new(-11.0, 31.0),
                Vector2::new(-10.0, 30.0),
                Vector2::new(0.0, 30.0),
                Vector2::new(1.0, 0.0),
                Vector2::new(60.0, 0.0),
            ],
            vec![DeformableSoil::firm()],
            &[0; 6],
        )
        .unwrap();
        let p = Vector2::new(18.0, 0.5);
        // Without the reach the nearest surface decides as well (it once
        // preferred any piece with the point in its ground).
        let scan = t.locate_by_scan(&p);
        assert!((scan.distance - 0.5).abs() < 1e-12, "{scan:?}");
        let l = t.locate(&p);
        assert!(
            (l.distance - 0.5).abs() < 1e-12 && l.n == Vector2::new(0.0, 1.0),
            "{l:?}"
        );
    }
}
