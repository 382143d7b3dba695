//! The ground: a fixed plane at any slope, and the tilt table (a plane that
//! turns about a hinge line).
//!
//! Contacts only ask the terrain for the local surface under a point (its
//! signed distance, normal and velocity), so a height field or obstacles can
//! implement [`Terrain`] later without any change to the contact code.

use nalgebra::{Unit, Vector3};

/// The ground surface near a point, in world axes (z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    /// Signed distance of the point above the surface along the normal, m
    /// (negative: the point penetrates).
    pub gap: f64,
    /// Outward unit normal of the surface.
    pub normal: Vector3<f64>,
    /// Velocity of the surface material at the point, m/s.
    pub velocity: Vector3<f64>,
}

/// A ground the contacts can touch.
pub trait Terrain {
    /// The surface under (nearest to) the world point `p`.
    fn surface(&self, p: &Vector3<f64>) -> SurfacePoint;

    /// The outward normal used to find the lowest point of a wheel whose
    /// centre is at `p` (the normal at the point below it).
    fn normal_near(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.surface(p).normal
    }
}

/// A fixed plane through `point` with unit normal `normal`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedPlane {
    /// A point of the plane, m.
    pub point: Vector3<f64>,
    /// Unit outward normal.
    pub normal: Unit<Vector3<f64>>,
}

impl FixedPlane {
    /// Level ground through the origin.
    pub fn level() -> Self {
        FixedPlane {
            point: Vector3::zeros(),
            normal: Vector3::z_axis(),
        }
    }

    /// A plane through the origin inclined by `slope` rad, falling toward the
    /// horizontal direction at angle `fall_direction` rad from the world x axis
    /// (counter-clockwise seen from above): with `fall_direction = −π/2` the
    /// ground falls toward −y, to the right of a tractor heading along +x.
    pub fn inclined(slope: f64, fall_direction: f64) -> Self {
        let (s, c) = slope.sin_cos();
        let (sf, cf) = fall_direction.sin_cos();
        FixedPlane {
            point: Vector3::zeros(),
            normal: Unit::new_normalize(Vector3::new(s * cf, s * sf, c)),
        }
    }
}

impl Terrain for FixedPlane {
    #[inline]
    fn surface(&self, p: &Vector3<f64>) -> SurfacePoint {
        SurfacePoint {
            gap: (p - self.point).dot(&self.normal),
            normal: self.normal.into_inner(),
            velocity: Vector3::zeros(),
        }
    }
}

/// A tilt table: a plane through a hinge line parallel to the world x axis,
/// turned about it by `angle` (rad) at `rate` (rad/s). A positive angle lifts
/// the +y side (the table falls toward −y); the table is level at angle 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TiltTable {
    /// y of the hinge line, m (the hinge lies in the level table surface z = 0).
    pub hinge_y: f64,
    /// +1: the +y side rises (slope falls to −y); −1: the −y side rises.
    pub sense: f64,
    /// Current table angle, rad (≥ 0).
    pub angle: f64,
    /// Current angular rate, rad/s.
    pub rate: f64,
    normal: Vector3<f64>,
    /// `angle.sin_cos()`, kept by [`TiltTable::set`].
    sin_cos: (f64, f64),
}

impl TiltTable {
    /// A level table hinged at `hinge_y`, rising on the +y side when `sense`
    /// is +1 and on the −y side when it is −1.
    pub fn new(hinge_y: f64, sense: f64) -> Self {
        let mut t = TiltTable {
            hinge_y,
            sense: sense.signum(),
            angle: 0.0,
            rate: 0.0,
            normal: Vector3::z(),
            sin_cos: (0.0, 1.0),
        };
        t.set(0.0, 0.0);
        t
    }

    /// Set the table angle (rad) and rate (rad/s).
    pub fn set(&mut self, angle: f64, rate: f64) {
        self.angle = angle;
        self.rate = rate;
        let (s, c) = angle.sin_cos();
        self.sin_cos = (s, c);
        self.normal = Vector3::new(0.0, -self.sense * s, c);
    }

    /// `(sin, cos)` of the table angle (computed once per [`TiltTable::set`]:
    /// the settling checks read them every step).
    pub fn sin_cos(&self) -> (f64, f64) {
        self.sin_cos
    }

    /// Unit normal of the table surface.
    pub fn normal(&self) -> Vector3<f64> {
        self.normal
    }

    /// Map table coordinates (along the hinge, up the table from the hinge,
    /// along the normal) to world coordinates.
    pub fn to_world(&self, along: f64, up_table: f64, above: f64) -> Vector3<f64> {
        let (s, c) = self.angle.sin_cos();
        let up_dir = Vector3::new(0.0, self.sense * c, s);
        Vector3::new(along, self.hinge_y, 0.0) + up_dir * up_table + self.normal * above
    }
}

impl Terrain for TiltTable {
    #[inline]
    fn surface(&self, p: &Vector3<f64>) -> SurfacePoint {
        let rel = Vector3::new(0.0, p.y - self.hinge_y, p.z);
        // Rotation about +x by sense·angle: ω = sense·rate·x̂.
        let w = Vector3::new(self.sense * self.rate, 0.0, 0.0);
        SurfacePoint {
            gap: rel.dot(&self.normal),
            normal: self.normal,
            velocity: w.cross(&rel),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_rises_on_the_chosen_side() {
        let mut t = TiltTable::new(-1.0, 1.0);
        t.set(0.3, 0.0);
        // A point on the surface at y = 0 is 1 m up from the hinge: height tan θ.
        let p = Vector3::new(0.0, 0.0, 0.3f64.tan());
        assert!(t.surface(&p).gap.abs() < 1e-12);
        let q = t.to_world(0.5, 2.0, 0.1);
        assert!((t.surface(&q).gap - 0.1).abs() < 1e-12);
        let mut l = TiltTable::new(1.0, -1.0);
        l.set(0.3, 0.0);
        assert!(l.surface(&Vector3::new(0.0, 0.0, 0.3f64.tan())).gap.abs() < 1e-12);
    }

    #[test]
    fn surface_velocity_is_rigid_rotation() {
        let mut t = TiltTable::new(0.0, 1.0);
        t.set(0.0, 0.5);
        let v = t.surface(&Vector3::new(0.0, 2.0, 0.0)).velocity;
        assert!((v - Vector3::new(0.0, 0.0, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn inclined_plane_falls_to_the_right() {
        let p = FixedPlane::inclined(0.2, -std::f64::consts::FRAC_PI_2);
        // Moving toward −y on the surface goes down.
        let n = p.normal.into_inner();
        assert!(n.y < 0.0 && n.x.abs() < 1e-15);
    }
}
