//! Mass properties: rigid parts (box, cylinder, sphere, point mass), their sum,
//! the parallel-axis theorem, the envelope-box inertia estimate and the solved
//! ballast part.

use nalgebra::{Matrix3, Vector3};

/// Named materials and their densities, kg/m³.
pub const MATERIALS: &[(&str, f64)] = &[
    ("steel", 7850.0),
    ("alloy_steel", 7850.0),
    ("stainless_steel", 8000.0),
    ("cast_iron", 7200.0),
    ("aluminium", 2700.0),
    ("aluminum", 2700.0),
    ("aluminium_alloy", 2700.0),
    ("rubber", 1150.0),
    ("pla", 1240.0),
    ("abs", 1050.0),
    ("petg", 1270.0),
    ("wood", 600.0),
    ("water", 1000.0),
    ("lead", 11340.0),
];

/// Density of a named material (case-insensitive, spaces and hyphens as `_`).
pub fn material_density(name: &str) -> Option<f64> {
    let key = name.trim().to_ascii_lowercase().replace([' ', '-'], "_");
    MATERIALS.iter().find(|(n, _)| *n == key).map(|(_, d)| *d)
}

/// Geometry of a solid part, about its own centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solid {
    /// Box with edge lengths along x, y, z, m.
    Box(Vector3<f64>),
    /// Cylinder: radius, length and axis index (0 = x, 1 = y, 2 = z), m.
    Cylinder {
        /// Radius, m.
        radius: f64,
        /// Length, m.
        length: f64,
        /// Axis index: 0 = x, 1 = y, 2 = z.
        axis: usize,
    },
    /// Sphere of the given radius, m.
    Sphere(f64),
    /// Point mass.
    Point,
}

impl Solid {
    /// Volume, m³ (0 for a point).
    pub fn volume(&self) -> f64 {
        match *self {
            Solid::Box(s) => s.x * s.y * s.z,
            Solid::Cylinder { radius, length, .. } => std::f64::consts::PI * radius * radius * length,
            Solid::Sphere(r) => 4.0 / 3.0 * std::f64::consts::PI * r.powi(3),
            Solid::Point => 0.0,
        }
    }

    /// Inertia tensor of a uniform solid of mass `m` about its own centre, kg·m².
    pub fn inertia(&self, m: f64) -> Matrix3<f64> {
        match *self {
            Solid::Box(s) => Matrix3::from_diagonal(&Vector3::new(
                m * (s.y * s.y + s.z * s.z) / 12.0,
                m * (s.x * s.x + s.z * s.z) / 12.0,
                m * (s.x * s.x + s.y * s.y) / 12.0,
            )),
            Solid::Cylinder { radius, length, axis } => {
                let along = 0.5 * m * radius * radius;
                let across = m * (3.0 * radius * radius + length * length) / 12.0;
                let mut d = Vector3::repeat(across);
                d[axis] = along;
                Matrix3::from_diagonal(&d)
            }
            Solid::Sphere(r) => Matrix3::from_diagonal_element(0.4 * m * r * r),
            Solid::Point => Matrix3::zeros(),
        }
    }

    /// Scale every length by `f`.
    pub fn scaled(&self, f: f64) -> Solid {
        match *self {
            Solid::Box(s) => Solid::Box(s * f),
            Solid::Cylinder { radius, length, axis } => Solid::Cylinder {
                radius: radius * f,
                length: length * f,
                axis,
            },
            Solid::Sphere(r) => Solid::Sphere(r * f),
            Solid::Point => Solid::Point,
        }
    }
}

/// Mass, centre of gravity and inertia tensor about the CoG.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of gravity in vehicle axes, m.
    pub cog: Vector3<f64>,
    /// Inertia tensor about the CoG, kg·m².
    pub inertia: Matrix3<f64>,
}

impl MassProperties {
    /// A body with no mass.
    pub fn zero() -> Self {
        MassProperties {
            mass: 0.0,
            cog: Vector3::zeros(),
            inertia: Matrix3::zeros(),
        }
    }

    /// Sum of several bodies (parallel-axis theorem).
    pub fn sum<'a>(parts: impl IntoIterator<Item = &'a MassProperties>) -> MassProperties {
        let parts: Vec<&MassProperties> = parts.into_iter().collect();
        let mass: f64 = parts.iter().map(|p| p.mass).sum();
        if mass <= 0.0 {
            return MassProperties::zero();
        }
        let cog = parts.iter().fold(Vector3::zeros(), |acc, p| acc + p.cog * p.mass) / mass;
        let inertia = parts.iter().fold(Matrix3::zeros(), |acc, p| {
            acc + p.inertia + parallel_axis(p.mass, p.cog - cog)
        });
        MassProperties { mass, cog, inertia }
    }

    /// Inertia about a parallel set of axes through `point`.
    pub fn inertia_about(&self, point: &Vector3<f64>) -> Matrix3<f64> {
        self.inertia + parallel_axis(self.mass, self.cog - point)
    }
}

/// Parallel-axis term `m (|d|² I − d dᵀ)`.
pub fn parallel_axis(m: f64, d: Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * m
}

/// Inertia estimate of a uniform box of the envelope's size, about its own
/// centre: the default when a tractor file gives neither inertia nor parts.
/// Real tractors concentrate mass low and centrally, so this overestimates
/// the moments by roughly 10–40 %; every output that uses it says so.
pub fn envelope_box_inertia(mass: f64, length: f64, width: f64, height: f64) -> Matrix3<f64> {
    Solid::Box(Vector3::new(length, width, height)).inertia(mass)
}

/// Estimated inertia of a pivoting front axle assembly about its own CoG:
/// two wheels (30 % of the mass each, as discs of the tyre radius at half the
/// track) and an axle beam (40 %, a slender bar of the track's length).
pub fn front_axle_inertia_estimate(mass: f64, track: f64, radius: f64) -> Matrix3<f64> {
    let mw = 0.3 * mass;
    let mb = 0.4 * mass;
    let half = 0.5 * track;
    let ixx = 2.0 * (0.25 * mw * radius * radius + mw * half * half) + mb * track * track / 12.0;
    let iyy = 2.0 * 0.5 * mw * radius * radius + 1e-3 * mass * track * track;
    Matrix3::from_diagonal(&Vector3::new(ixx, iyy, ixx))
}

/// `true` for a symmetric positive-definite matrix (eigenvalues above 1e-9 of the largest).
pub fn is_positive_definite(m: &Matrix3<f64>) -> bool {
    let sym = 0.5 * (m + m.transpose());
    if sym.cholesky().is_none() {
        return false;
    }
    // Gershgorin's discs bound the eigenvalues: λ_min ≥ min(aᵢᵢ − Σⱼ|aᵢⱼ|) and
    // λ_max ≤ max(aᵢᵢ + Σⱼ|aᵢⱼ|). An inertia tensor with small products passes
    // on the bounds alone; only the others need the eigenvalues (the same answer).
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for i in 0..3 {
        let off: f64 = (0..3).filter(|&j| j != i).map(|j| sym[(i, j)].abs()).sum();
        lo = lo.min(sym[(i, i)] - off);
        hi = hi.max(sym[(i, i)] + off);
    }
    if lo > 1e-9 * hi {
        return true;
    }
    let e = sym.symmetric_eigen().eigenvalues;
    e.min() > 1e-9 * e.max()
}

/// A part after validation: a solid, a centre and a mass.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    /// Name from the file.
    pub name: String,
    /// Geometry.
    pub solid: Solid,
    /// Centre in vehicle axes, m.
    pub centre: Vector3<f64>,
    /// Mass, kg.
    pub mass: f64,
    /// Density that gave the mass, kg/m³ (`None` when the mass was given).
    pub density: Option<f64>,
    /// Solid fraction (3D-printing infill), 0–1.
    pub infill: f64,
    /// `true` for the solved ballast part.
    pub ballast: bool,
}

impl Part {
    /// Mass properties of this part.
    pub fn mass_properties(&self) -> MassProperties {
        MassProperties {
            mass: self.mass,
            cog: self.centre,
            inertia: self.solid.inertia(self.mass),
        }
    }
}

/// Result of solving for the ballast part.
#[derive(Debug, Clone, PartialEq)]
pub struct BallastSolution {
    /// Mass of the ballast, kg.
    pub mass: f64,
    /// Centre of the ballast, m.
    pub centre: Vector3<f64>,
}

/// Solve the ballast mass and centre so that `fixed` parts plus the ballast have
/// the target total mass and CoG. Returns `None` if the fixed parts are already
/// at least as heavy as the target.
pub fn solve_ballast(fixed: &MassProperties, target_mass: f64, target_cog: &Vector3<f64>) -> Option<BallastSolution> {
    let mass = target_mass - fixed.mass;
    if mass <= 0.0 || !mass.is_finite() {
        return None;
    }
    let centre = (target_cog * target_mass - fixed.cog * fixed.mass) / mass;
    Some(BallastSolution { mass, centre })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positive_definite_on_the_bounds_and_by_the_eigenvalues() {
        // Passes on Gershgorin's bounds alone.
        assert!(is_positive_definite(&Matrix3::from_diagonal(&Vector3::new(
            1.0, 2.0, 1e-8
        ))));
        // Eigenvalues 0.5, 0.5, 5: the discs reach below zero, the eigenvalues decide.
        let m = Matrix3::new(2.0, 1.5, 1.5, 1.5, 2.0, 1.5, 1.5, 1.5, 2.0);
        assert!(is_positive_definite(&m));
        // Eigenvalues 0, 0, 4.5 (singular), and a ratio of 1e-10 below the 1e-9 floor.
        let m = Matrix3::new(2.0, 1.5, 1.5, 1.5, 2.0, 1.5, 1.5, 1.5, 2.0) - Matrix3::identity() * 0.5;
        assert!(!is_positive_definite(&m));
        assert!(!is_positive_definite(&Matrix3::from_diagonal(&Vector3::new(
            1.0, 1.0, 1e-10
        ))));
    }

    #[test]
    fn two_points_give_dumbbell_inertia() {
        // Two 1 kg points 2 m apart along x: Iyy = Izz = 2 kg·m² about the centre.
        let a = MassProperties {
            mass: 1.0,
            cog: Vector3::new(-1.0, 0.0, 0.0),
            inertia: Matrix3::zeros(),
        };
        let b = MassProperties {
            cog: Vector3::new(1.0, 0.0, 0.0),
            ..a
        };
        let s = MassProperties::sum([&a, &b]);
        assert!((s.inertia[(1, 1)] - 2.0).abs() < 1e-12);
        assert!((s.inertia[(2, 2)] - 2.0).abs() < 1e-12);
        assert!(s.inertia[(0, 0)].abs() < 1e-12);
    }

    #[test]
    fn ballast_restores_target() {
        let fixed = MassProperties {
            mass: 3.0,
            cog: Vector3::new(1.0, 0.2, 0.5),
            inertia: Matrix3::zeros(),
        };
        let target = Vector3::new(1.2, 0.0, 0.4);
        let b = solve_ballast(&fixed, 5.0, &target).unwrap();
        let total = (fixed.cog * fixed.mass + b.centre * b.mass) / (fixed.mass + b.mass);
        assert!((total - target).norm() < 1e-12);
        assert!(solve_ballast(&fixed, 2.0, &target).is_none());
    }

    #[test]
    fn cylinder_inertia_about_axis() {
        let c = Solid::Cylinder {
            radius: 0.5,
            length: 2.0,
            axis: 1,
        };
        let i = c.inertia(4.0);
        assert!((i[(1, 1)] - 0.5).abs() < 1e-12);
        assert!((i[(0, 0)] - 4.0 * (3.0 * 0.25 + 4.0) / 12.0).abs() < 1e-12);
    }
}
