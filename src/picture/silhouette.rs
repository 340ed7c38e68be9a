//! The outline of a convex solid seen along a direction: the convex hull of its
//! projected surface points (exact for boxes, 32-gon accurate for round shapes).

use crate::model::Geometry;
use nalgebra::{Isometry3, Vector3};
use std::f64::consts::TAU;

/// Points on a ring of `radius` around z at height `z` (m).
fn ring(radius: f64, z: f64, out: &mut Vec<Vector3<f64>>) {
    out.extend((0..32).map(|k| {
        let a = TAU * k as f64 / 32.0;
        Vector3::new(radius * a.cos(), radius * a.sin(), z)
    }));
}

/// Points on a sphere of `radius` centred at height `z` (m): rings of latitude.
fn ball(radius: f64, z: f64, out: &mut Vec<Vector3<f64>>) {
    for k in 0..=8 {
        let lat = std::f64::consts::PI * (k as f64 / 8.0 - 0.5);
        let start = out.len();
        ring(radius * lat.cos(), z + radius * lat.sin(), out);
        out.truncate(if k == 0 || k == 8 { start + 1 } else { out.len() });
    }
}

/// Surface points of `geometry` placed at `pose`, in world coordinates (m), whose
/// convex hull is the solid. A mesh gives none.
pub(super) fn surface_points(geometry: &Geometry, pose: &Isometry3<f64>, out: &mut Vec<Vector3<f64>>) {
    let start = out.len();
    match geometry {
        Geometry::Box { half_extents: h } => {
            for k in 0..8 {
                let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                out.push(Vector3::new(s(1) * h.x, s(2) * h.y, s(4) * h.z));
            }
        }
        Geometry::Sphere { radius } => ball(*radius, 0.0, out),
        Geometry::Cylinder { radius, length } => {
            ring(*radius, -0.5 * length, out);
            ring(*radius, 0.5 * length, out);
        }
        Geometry::Capsule { radius, length } => {
            ball(*radius, -0.5 * length, out);
            ball(*radius, 0.5 * length, out);
        }
        Geometry::Mesh { .. } => {}
    }
    for p in &mut out[start..] {
        *p = pose.transform_point(&(*p).into()).coords;
    }
}

/// The convex hull of 2-D points, counter-clockwise (Andrew's monotone chain). Sorts
/// `points` in place.
pub(super) fn convex_hull(points: &mut [(f64, f64)]) -> Vec<(f64, f64)> {
    points.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    if points.len() < 3 {
        return points.to_vec();
    }
    let cross = |o: (f64, f64), a: (f64, f64), b: (f64, f64)| (a.0 - o.0) * (b.1 - o.1) - (a.1 - o.1) * (b.0 - o.0);
    let mut hull: Vec<(f64, f64)> = Vec::with_capacity(points.len() + 1);
    for pass in 0..2 {
        let floor = hull.len();
        let chain = |p: (f64, f64), hull: &mut Vec<(f64, f64)>| {
            while hull.len() >= floor + 2 && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(p);
        };
        if pass == 0 {
            points.iter().for_each(|&p| chain(p, &mut hull));
        } else {
            points.iter().rev().for_each(|&p| chain(p, &mut hull));
        }
        hull.pop(); // each chain's last point starts the other
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_box_seen_along_z_is_its_rectangle_and_a_sphere_a_circle() {
        let mut points = Vec::new();
        let pose = Isometry3::translation(1.0, 2.0, 3.0);
        surface_points(&Geometry::Box { half_extents: Vector3::new(0.1, 0.2, 0.3) }, &pose, &mut points);
        let mut flat: Vec<_> = points.iter().map(|p| (p.x, p.y)).collect();
        let hull = convex_hull(&mut flat);
        let expected = [(0.9, 1.8), (1.1, 1.8), (1.1, 2.2), (0.9, 2.2)];
        assert_eq!(hull.len(), 4, "{hull:?}");
        for (a, b) in hull.iter().zip(expected) {
            assert!((a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12, "{hull:?}");
        }
        points.clear();
        surface_points(&Geometry::Sphere { radius: 0.5 }, &Isometry3::identity(), &mut points);
        let mut flat: Vec<_> = points.iter().map(|p| (p.x, p.z)).collect();
        for (x, z) in convex_hull(&mut flat) {
            let r = (x * x + z * z).sqrt();
            assert!((0.49..=0.5 + 1e-12).contains(&r), "{r}");
        }
    }
}
