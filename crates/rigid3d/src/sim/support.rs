//! The support margin: where the weight line meets the support of the
//! loaded contacts (the quasi-static tests' measure of how near an overturn is).

use nalgebra::{Vector2, Vector3};
use overturn_model::geometry::{convex_hull_in_place, convex_signed_distance, polygon_area};

use super::Simulation;
use crate::terrain::Terrain;

/// Loaded points the support margin handles without allocating.
const MARGIN_STACK_POINTS: usize = 64;
/// Loaded points of the small stack buffers (a wheeled tractor's four or
/// five contacts: zeroing the large buffers cost more than the hull).
const MARGIN_SMALL_POINTS: usize = 8;

/// Signed distance of `p` from the convex hull of `pts` (sorted in place),
/// as [`overturn_model::SupportPolygon::signed_distance`] of the hull, or `None` when the hull
/// has fewer than three vertices or an area below `min_area`. Allocates
/// only beyond [`MARGIN_STACK_POINTS`] points.
fn convex_margin(pts: &mut [Vector2<f64>], p: &Vector2<f64>, min_area: f64) -> Option<f64> {
    if pts.len() <= MARGIN_SMALL_POINTS {
        let mut stack = [Vector2::zeros(); 2 * MARGIN_SMALL_POINTS];
        return convex_margin_in(pts, &mut stack[..2 * pts.len()], p, min_area);
    }
    let mut stack = [Vector2::zeros(); 2 * MARGIN_STACK_POINTS];
    let mut heap = Vec::new();
    let buffer = if pts.len() <= MARGIN_STACK_POINTS {
        &mut stack[..2 * pts.len()]
    } else {
        heap.resize(2 * pts.len(), Vector2::zeros());
        &mut heap[..]
    };
    convex_margin_in(pts, buffer, p, min_area)
}

/// [`convex_margin`] with the hull written to `buffer` (twice the points).
fn convex_margin_in(
    pts: &mut [Vector2<f64>],
    buffer: &mut [Vector2<f64>],
    p: &Vector2<f64>,
    min_area: f64,
) -> Option<f64> {
    let h = convex_hull_in_place(pts, buffer);
    if h < 3 {
        return None;
    }
    let hull = &buffer[..h];
    let area = polygon_area(hull);
    if !(area.is_finite() && area > min_area) {
        return None;
    }
    Some(convex_signed_distance(hull, p))
}

impl<T: Terrain> Simulation<T> {
    /// Signed distance, m, of the weight line (through the system CoG along
    /// gravity) from the boundary of the support formed by the loaded
    /// contacts, measured in the surface plane under the CoG: positive when
    /// a static equilibrium on those contacts is possible. With fewer than
    /// three non-collinear loaded points the support is a line (or a point):
    /// the distance is positive on the side of the whole footprint's centre.
    pub fn support_margin(&self) -> f64 {
        let g = self.system_cog();
        let s = self.terrain.surface(&g);
        let n = s.normal;
        if n.z.abs() < 1e-9 {
            return f64::NEG_INFINITY;
        }
        // Weight line meets the surface plane.
        let w = g - Vector3::z() * (s.gap / n.z);
        let e1 = {
            let a = if n.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
            (a - n * a.dot(&n)).normalize()
        };
        let e2 = n.cross(&e1);
        let to2 = |p: &Vector3<f64>| Vector2::new((p - w).dot(&e1), (p - w).dot(&e2));
        let nl = self.contacts.iter().filter(|c| c.normal_force > 0.0).count();
        if nl == 0 {
            return f64::NEG_INFINITY;
        }
        // The loaded points in a stack buffer (no allocation per check) unless
        // there are many (long track rows).
        let mut small = [Vector2::zeros(); MARGIN_SMALL_POINTS];
        let mut large;
        let mut heap = Vec::new();
        let loaded: &mut [Vector2<f64>] = if nl <= MARGIN_SMALL_POINTS {
            &mut small[..nl]
        } else if nl <= MARGIN_STACK_POINTS {
            large = [Vector2::zeros(); MARGIN_STACK_POINTS];
            &mut large[..nl]
        } else {
            heap.resize(nl, Vector2::zeros());
            &mut heap[..]
        };
        for (slot, c) in loaded
            .iter_mut()
            .zip(self.contacts.iter().filter(|c| c.normal_force > 0.0))
        {
            *slot = to2(&c.patch);
        }
        let origin = Vector2::zeros();
        if let Some(d) = convex_margin(loaded, &origin, 1e-12 * self.model.width * self.model.length) {
            return d;
        }
        let centre = self
            .contacts
            .iter()
            .fold(Vector2::zeros(), |acc, c| acc + to2(&c.patch))
            / self.contacts.len() as f64;
        // The farthest pair of loaded points defines the line.
        let (mut a, mut b, mut best) = (loaded[0], loaded[0], -1.0);
        for i in 0..loaded.len() {
            for j in i + 1..loaded.len() {
                let d = (loaded[i] - loaded[j]).norm_squared();
                if d > best {
                    best = d;
                    a = loaded[i];
                    b = loaded[j];
                }
            }
        }
        if best <= 0.0 {
            return -(a - origin).norm();
        }
        let e = (b - a).normalize();
        let normal = Vector2::new(-e.y, e.x);
        let side_of = |p: &Vector2<f64>| (p - a).dot(&normal);
        let dist = side_of(&origin);
        let cs = side_of(&centre);
        if cs.abs() < 1e-15 {
            -dist.abs()
        } else {
            dist * cs.signum()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use overturn_model::geometry::convex_hull;
    use overturn_model::SupportPolygon;
    use proptest::prelude::*;

    proptest! {
        /// The in-place hull margin is the support polygon's signed distance.
        #[test]
        fn convex_margin_matches_the_support_polygon(
            pts in proptest::collection::vec((-2.0f64..2.0, -2.0f64..2.0), 1..40),
            px in -2.5f64..2.5,
            py in -2.5f64..2.5,
        ) {
            let mut v: Vec<Vector2<f64>> = pts.iter().map(|&(x, y)| Vector2::new(x, y)).collect();
            let p = Vector2::new(px, py);
            let hull = convex_hull(&v);
            let reference = (hull.len() >= 3)
                .then_some(SupportPolygon { vertices: hull })
                .filter(|poly| poly.area() > 1e-9)
                .map(|poly| poly.signed_distance(&p));
            let got = convex_margin(&mut v, &p, 1e-9);
            match (reference, got) {
                // 1e-12: the same arithmetic on the same hull.
                (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-12, "{a} vs {b}"),
                (None, None) => {}
                (a, b) => prop_assert!(false, "{a:?} vs {b:?}"),
            }
        }
    }
}
