//! A collision mesh's convex hull, simplified to at most a given number of vertices.
//!
//! Rapier's cost per collider grows with its hull's vertices: every AABB is a pass over
//! them, every support point a linear scan, every continuous-collision sweep the hull's
//! mass properties from its triangles. Real robot meshes give hulls of hundreds to
//! thousands of vertices (the SO-101's up to 4,841); a few dozen hold the shape to a
//! millimetre. The simplification is greedy farthest-point insertion, qhull's rule when
//! MuJoCo caps a hull (`maxhullvert`): start from the exact hull's extreme tetrahedron and
//! add, one at a time, the exact-hull vertex farthest outside the hull so far, until the
//! cap or until no vertex lies more than [`HULL_TOLERANCE`] outside. The result is the
//! hull of a subset of the exact hull's vertices, so it lies inside the exact hull, and
//! [`Hull::error`] is its Hausdorff distance to it: the farthest any exact-hull vertex is
//! from it (the exact hull's farthest point from a convex subset is one of its vertices).

use crate::cache::Fnv;
use rapier3d::glamx::Vec3;
use rapier3d::parry::query::PointQuery;
use rapier3d::parry::shape::{ConvexPolyhedron, Triangle};
use rapier3d::prelude::SharedShape;
use std::collections::BinaryHeap;

/// A simplified hull stops growing once no exact-hull vertex lies farther than this
/// outside it (m): 0.1 mm, below any robot mesh's modelling error.
pub const HULL_TOLERANCE: f32 = 1e-4;

/// Most vertices of a simplified hull by default ([`SimConfig::hull_vertices`](crate::sim::SimConfig::hull_vertices)).
pub const DEFAULT_HULL_VERTICES: usize = 64;

/// A collision mesh's convex hull as the simulator collides with it.
#[derive(Clone)]
pub struct Hull {
    /// The collision shape (a `ConvexPolyhedron`).
    pub shape: SharedShape,
    /// Its vertices, in the order they were chosen (what the disk cache keeps).
    pub vertices: Vec<Vec3>,
    /// Vertices of the mesh's exact convex hull.
    pub exact_vertices: usize,
    /// Farthest distance of the exact hull from this one (m); 0 when it is the exact hull.
    pub error: f32,
}

impl std::fmt::Debug for Hull {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Hull({} of {} vertices, error {:.2e} m)", self.vertices.len(), self.exact_vertices, self.error)
    }
}

impl Hull {
    /// The convex hull of `points` with at most `max_vertices` vertices (0: the exact
    /// hull, however many it has); `None` when parry finds no hull or, simplifying, when
    /// the points span no volume (a flat mesh under the cap keeps parry's flat hull, as
    /// exact hulls always did).
    pub fn of(points: &[Vec3], max_vertices: usize) -> Option<Self> {
        let (exact, triangles) = rapier3d::parry::transformation::try_convex_hull(points).ok()?;
        let exact_vertices = exact.len();
        if max_vertices == 0 || exact_vertices <= max_vertices.max(4) {
            let shape = SharedShape::new(ConvexPolyhedron::from_convex_mesh(exact.clone(), &triangles)?);
            return Some(Self { shape, vertices: exact, exact_vertices, error: 0.0 });
        }
        let chosen = farthest_point_insertion(&exact, max_vertices.max(4))?;
        let vertices: Vec<Vec3> = chosen.iter().map(|&i| exact[i]).collect();
        Self::from_vertices(vertices, &exact)
    }

    /// The hull of `vertices` (a subset of the exact hull `exact`'s vertices), with its
    /// error measured against `exact`.
    fn from_vertices(vertices: Vec<Vec3>, exact: &[Vec3]) -> Option<Self> {
        // One hull computation for both (what `ConvexPolyhedron::from_convex_hull` does).
        let (hull, indices) = rapier3d::parry::transformation::try_convex_hull(&vertices).ok()?;
        let faces = Faces::on(&hull, &indices);
        let polyhedron = ConvexPolyhedron::from_convex_mesh(hull, &indices)?;
        let error = exact.iter().map(|&p| faces.distance(p)).fold(0.0, f32::max);
        Some(Self { shape: SharedShape::new(polyhedron), vertices, exact_vertices: exact.len(), error })
    }

    /// What the disk cache keeps: the vertex count, the exact hull's vertex count, the
    /// error, then the vertices (3 × f32), all little-endian.
    fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(12 + 12 * self.vertices.len());
        out.extend((self.vertices.len() as u32).to_le_bytes());
        out.extend((self.exact_vertices as u32).to_le_bytes());
        out.extend(self.error.to_le_bytes());
        self.vertices.iter().flat_map(|v| v.to_array()).for_each(|x| out.extend(x.to_le_bytes()));
        out
    }

    /// A cached hull, accepted only if every vertex is, bit for bit, one of `points`
    /// and there are at most `max_vertices` of them.
    fn from_bytes(bytes: &[u8], points: &[Vec3], max_vertices: usize) -> Option<Self> {
        let word = |i: usize| bytes.get(4 * i..4 * i + 4).and_then(|b| <[u8; 4]>::try_from(b).ok());
        let n = u32::from_le_bytes(word(0)?) as usize;
        let exact_vertices = u32::from_le_bytes(word(1)?) as usize;
        let error = f32::from_le_bytes(word(2)?);
        if n > max_vertices || bytes.len() != 12 + 12 * n || !error.is_finite() {
            return None;
        }
        let known: std::collections::HashSet<[u32; 3]> =
            points.iter().map(|p| p.to_array().map(f32::to_bits)).collect();
        let vertices = (0..n)
            .map(|v| {
                let bits = [word(3 + 3 * v)?, word(4 + 3 * v)?, word(5 + 3 * v)?].map(u32::from_le_bytes);
                known.contains(&bits).then(|| Vec3::from_array(bits.map(f32::from_bits)))
            })
            .collect::<Option<Vec<_>>>()?;
        let shape = SharedShape::new(ConvexPolyhedron::from_convex_hull(&vertices)?);
        Some(Self { shape, vertices, exact_vertices, error })
    }

    /// [`Hull::of`], read from the disk cache ([`crate::cache`]) when an earlier process
    /// computed it, and written there when computed here.
    pub(crate) fn cached(points: &[Vec3], triangles: &[[u32; 3]], max_vertices: usize) -> Option<Self> {
        if max_vertices == 0 {
            return Self::of(points, 0);
        }
        let key = Fnv::default().str("hull v1").u64(max_vertices as u64).u64(points.len() as u64);
        let key = points.iter().fold(key, |k, p| k.f32s(&p.to_array()));
        let key = triangles.iter().flatten().fold(key, |k, &i| k.u64(u64::from(i))).finish();
        if let Some(hull) = crate::cache::read("hulls", key).and_then(|b| Self::from_bytes(&b, points, max_vertices)) {
            return Some(hull);
        }
        let hull = Self::of(points, max_vertices)?;
        crate::cache::write("hulls", key, &hull.to_bytes());
        Some(hull)
    }
}

/// A convex hull's triangles and their outward planes, for measuring how far points lie
/// outside it exactly (parry's GJK point query on a hull of thousands of nearly
/// coplanar vertices was seen to report 2 cm for points inside it).
struct Faces {
    triangles: Vec<[Vec3; 3]>,
    /// Per triangle: unit outward normal n and offset n · p of its plane.
    planes: Vec<(Vec3, f32)>,
}

impl Faces {
    /// The faces of the convex hull of `points`.
    fn of(points: &[Vec3]) -> Option<Self> {
        let (hull, indices) = rapier3d::parry::transformation::try_convex_hull(points).ok()?;
        Some(Self::on(&hull, &indices))
    }

    /// The faces of a convex hull given as vertices and outward-wound triangles.
    fn on(hull: &[Vec3], indices: &[[u32; 3]]) -> Self {
        let triangles: Vec<[Vec3; 3]> = indices.iter().map(|t| t.map(|i| hull[i as usize])).collect();
        let planes = triangles
            .iter()
            .map(|&[p, q, r]| {
                let n = (q - p).cross(r - p).normalize_or_zero();
                (n, n.dot(p))
            })
            .collect();
        Self { triangles, planes }
    }

    /// The largest distance of `p` in front of a face's plane (0 inside; m): a lower
    /// bound of its distance from the hull, and 0 exactly when it is inside.
    fn outside(&self, p: Vec3) -> f32 {
        self.planes.iter().map(|&(n, d)| n.dot(p) - d).fold(0.0f32, f32::max)
    }

    /// The distance of `p` from the hull (0 inside; m): the nearest triangle's.
    fn distance(&self, p: Vec3) -> f32 {
        if self.outside(p) == 0.0 {
            return 0.0;
        }
        self.triangles
            .iter()
            .map(|&[a, b, c]| Triangle::new(a, b, c).distance_to_local_point(p, false))
            .fold(f32::INFINITY, f32::min)
    }
}

/// Indices into `exact` (a convex hull's vertices, more than `max`) of at most `max`
/// vertices chosen by farthest-point insertion; `None` when they span no volume.
fn farthest_point_insertion(exact: &[Vec3], max: usize) -> Option<Vec<usize>> {
    let argmax = |f: &dyn Fn(Vec3) -> f32| {
        (0..exact.len()).fold(0, |best, i| if f(exact[i]) > f(exact[best]) { i } else { best })
    };
    // The extreme tetrahedron: the lowest point in x, the point farthest from it, the
    // point farthest from their line, the point farthest from their plane.
    let a = argmax(&|p| -p.x);
    let b = argmax(&|p| (p - exact[a]).length());
    let line = (exact[b] - exact[a]).normalize_or_zero();
    let c = argmax(&|p| (p - exact[a]).cross(line).length());
    let normal = (exact[b] - exact[a]).cross(exact[c] - exact[a]).normalize_or_zero();
    let d = argmax(&|p| (p - exact[a]).dot(normal).abs());
    if (exact[d] - exact[a]).dot(normal).abs() <= HULL_TOLERANCE {
        return None;
    }
    let mut chosen = vec![a, b, c, d];
    // Lazy greedy: a vertex's distance outside the hull only shrinks as the hull grows,
    // so a stale distance is an upper bound; the top of the heap is re-measured and
    // taken once it is still the farthest. Ties go to the lower index (determinism).
    let mut heap: BinaryHeap<(u32, std::cmp::Reverse<usize>)> = (0..exact.len())
        .filter(|i| !chosen.contains(i))
        .map(|i| (f32::INFINITY.to_bits(), std::cmp::Reverse(i)))
        .collect();
    while chosen.len() < max {
        let points: Vec<Vec3> = chosen.iter().map(|&i| exact[i]).collect();
        let faces = Faces::of(&points)?;
        let next = loop {
            let Some((_, std::cmp::Reverse(i))) = heap.pop() else { break None };
            let distance = faces.outside(exact[i]);
            match heap.peek() {
                Some(&(bound, _)) if distance.to_bits() < bound => {
                    heap.push((distance.to_bits(), std::cmp::Reverse(i)))
                }
                _ => break Some((i, distance)),
            }
        };
        match next {
            Some((i, distance)) if distance > HULL_TOLERANCE => chosen.push(i),
            _ => break,
        }
    }
    Some(chosen)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a sphere of radius 0.05 m: a hull of `n` vertices.
    fn sphere(n: usize) -> Vec<Vec3> {
        let golden = std::f32::consts::PI * (3.0 - 5f32.sqrt());
        (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
                let r = (1.0 - z * z).sqrt();
                let t = golden * i as f32;
                0.05 * Vec3::new(r * t.cos(), r * t.sin(), z)
            })
            .collect()
    }

    #[test]
    fn a_capped_hull_keeps_at_most_the_cap_lies_inside_and_reports_its_distance() {
        let points = sphere(2000);
        let exact = Hull::of(&points, 0).unwrap();
        assert_eq!((exact.vertices.len(), exact.error), (2000, 0.0));
        for cap in [8, 32, 64] {
            let hull = Hull::of(&points, cap).unwrap();
            assert_eq!(hull.vertices.len(), cap);
            assert_eq!(hull.exact_vertices, 2000);
            // Every vertex is an exact-hull vertex, so the hull lies inside the exact one.
            assert!(hull.vertices.iter().all(|v| points.contains(v)));
            // The reported error is the farthest point's distance, measured independently:
            // from the surface of the hull as a triangle mesh (every sphere point lies on
            // or outside the hull of some of them). Not with parry's GJK point query on
            // the polyhedron, which overstates it (1.05 cm for 0.64 at 8 vertices).
            let polyhedron = hull.shape.as_convex_polyhedron().unwrap();
            let (vertices, indices) = polyhedron.to_trimesh();
            let surface = rapier3d::parry::shape::TriMesh::new(vertices, indices).unwrap();
            let farthest = points.iter().map(|&p| surface.distance_to_local_point(p, false)).fold(0.0, f32::max);
            assert!((hull.error - farthest).abs() < 1e-5, "{} vs {farthest}", hull.error);
            assert!(hull.error > 0.0 && hull.error < 0.05);
        }
        // More vertices, closer: a sphere's cap error falls roughly as 1/n.
        let e = |cap| Hull::of(&points, cap).unwrap().error;
        assert!(e(64) < 0.5 * e(16), "{} vs {}", e(64), e(16));
    }

    #[test]
    fn a_hull_under_the_cap_is_the_exact_hull_and_a_box_needs_its_eight_corners() {
        let cube: Vec<Vec3> =
            (0..8).map(|i| Vec3::new((i & 1) as f32, ((i >> 1) & 1) as f32, ((i >> 2) & 1) as f32)).collect();
        let mut points = cube.clone();
        points.extend((0..50).map(|i| Vec3::splat(0.01 * i as f32 % 1.0))); // inside
        let hull = Hull::of(&points, 32).unwrap();
        assert_eq!((hull.vertices.len(), hull.error), (8, 0.0));
        // Capped at 8 from many surface points, it still finds the corners exactly.
        let mut surface = cube.clone();
        surface.extend((0..40).map(|i| Vec3::new(i as f32 / 40.0, 0.0, 0.0)));
        surface.extend((0..40).map(|i| Vec3::new(1.0, i as f32 / 40.0, 1.0)));
        let capped = Hull::of(&surface, 8).unwrap();
        assert!(capped.error <= HULL_TOLERANCE, "{capped:?}");
        let flat: Vec<Vec3> =
            (0..40).map(|i| Vec3::new((i as f32 * 0.157).cos(), (i as f32 * 0.157).sin(), 0.0)).collect();
        assert!(Hull::of(&flat, 8).is_none(), "flat");
    }

    #[test]
    fn a_cached_hull_is_the_computed_one_and_a_foreign_cache_entry_is_refused() {
        let points = sphere(500);
        let hull = Hull::of(&points, 24).unwrap();
        let back = Hull::from_bytes(&hull.to_bytes(), &points, 24).unwrap();
        assert_eq!(back.vertices, hull.vertices);
        assert_eq!(back.error, hull.error);
        assert_eq!(
            format!("{:?}", back.shape.as_convex_polyhedron().unwrap().points()),
            format!("{:?}", hull.shape.as_convex_polyhedron().unwrap().points())
        );
        assert!(Hull::from_bytes(&hull.to_bytes(), &sphere(400), 24).is_none(), "vertices of another mesh");
        assert!(Hull::from_bytes(&hull.to_bytes(), &points, 16).is_none(), "more than the cap");
        assert!(Hull::from_bytes(&hull.to_bytes()[..20], &points, 24).is_none(), "truncated");
    }
}
