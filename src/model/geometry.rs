//! Shapes and mass properties of links.

use nalgebra::{Isometry3, Matrix3, Vector3};
use rapier3d::glamx::Quat;
use rapier3d::prelude::{Pose, SharedShape};

/// A primitive shape in its own frame (URDF conventions: cylinders and capsules lie
/// along the local z axis). Sizes in metres.
#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// A box with these half extents along x, y, z.
    Box {
        /// Half extents (m).
        half_extents: Vector3<f64>,
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Full length (m).
        length: f64,
    },
    /// A capsule along z: a cylinder of `length` with hemispherical caps.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length of the cylindrical part (m).
        length: f64,
    },
    /// A mesh file (STL, OBJ or DAE). The simulator collides with its convex hull.
    Mesh {
        /// The URDF `filename` attribute.
        filename: String,
        /// The URDF `scale` attribute, per axis (1 when not given).
        scale: [f64; 3],
        /// The triangles, scaled: `None` when the model was read without meshes
        /// ([`UrdfOptions::meshes`](super::UrdfOptions::meshes)), which kinematics do not need.
        mesh: Option<std::sync::Arc<super::TriangleMesh>>,
    },
}

impl Geometry {
    /// The geometry as a parry shape and the shape's pose in the geometry's frame (parry's
    /// cylinder lies along y, hence a quarter turn about x; the other shapes sit at
    /// identity). A mesh is its convex hull of at most `hull_vertices` vertices (0:
    /// exact; [`Hull`](super::Hull)); `None` for a mesh read without its points or whose
    /// points are flat.
    pub fn shape(&self, hull_vertices: usize) -> Option<(SharedShape, Pose)> {
        let along_z = Pose::from_rotation(Quat::from_rotation_x(std::f32::consts::FRAC_PI_2));
        Some(match *self {
            Geometry::Box { half_extents: h } => {
                (SharedShape::cuboid(h.x as f32, h.y as f32, h.z as f32), Pose::IDENTITY)
            }
            Geometry::Sphere { radius } => (SharedShape::ball(radius as f32), Pose::IDENTITY),
            Geometry::Cylinder { radius, length } => {
                (SharedShape::cylinder(0.5 * length as f32, radius as f32), along_z)
            }
            Geometry::Capsule { radius, length } => {
                (SharedShape::capsule_z(0.5 * length as f32, radius as f32), Pose::IDENTITY)
            }
            Geometry::Mesh { mesh: Some(ref mesh), .. } => (mesh.hull(hull_vertices)?.shape.clone(), Pose::IDENTITY),
            Geometry::Mesh { mesh: None, .. } => return None,
        })
    }

    /// Signed distance from a point given in the shape's frame to its surface (m;
    /// negative inside). `None` for a mesh (see [`Geometry::Mesh`]). Exact for spheres, capsules and cylinders;
    /// for boxes the exact Euclidean distance outside and −(depth to the nearest face) inside.
    pub fn signed_distance(&self, p: &Vector3<f64>) -> Option<f64> {
        // Distance to an axis-aligned box of half extents h centred at the origin (2-D or 3-D).
        fn boxed(d: &[f64]) -> f64 {
            let outside = d.iter().map(|x| x.max(0.0).powi(2)).sum::<f64>().sqrt();
            let inside = d.iter().copied().fold(f64::NEG_INFINITY, f64::max).min(0.0);
            outside + inside
        }
        Some(match self {
            Geometry::Box { half_extents: h } => boxed(&[p.x.abs() - h.x, p.y.abs() - h.y, p.z.abs() - h.z]),
            Geometry::Sphere { radius } => p.norm() - radius,
            Geometry::Cylinder { radius, length } => {
                boxed(&[(p.x * p.x + p.y * p.y).sqrt() - radius, p.z.abs() - 0.5 * length])
            }
            Geometry::Capsule { radius, length } => {
                let z = p.z.clamp(-0.5 * length, 0.5 * length);
                (p - Vector3::new(0.0, 0.0, z)).norm() - radius
            }
            Geometry::Mesh { .. } => return None,
        })
    }
}

/// A visual shape: pose in the link frame, geometry and RGBA colour (0–1).
#[derive(Debug, Clone, PartialEq)]
pub struct Visual {
    /// Pose of the shape in the link frame.
    pub origin: Isometry3<f64>,
    /// The shape.
    pub geometry: Geometry,
    /// Colour, red, green, blue, alpha in 0–1.
    pub rgba: [f32; 4],
}

/// Mass properties of a link, in the link frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertial {
    /// Mass (kg); 0 when the URDF gives none.
    pub mass: f64,
    /// Centre of mass in the link frame (m).
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, in link-frame axes (kg·m²).
    pub inertia: Matrix3<f64>,
}

impl Default for Inertial {
    fn default() -> Self {
        Self { mass: 0.0, com: Vector3::zeros(), inertia: Matrix3::zeros() }
    }
}

/// The f32 pose Rapier and parry take for an f64 isometry (m, unit quaternion).
pub fn pose32(iso: &Isometry3<f64>) -> rapier3d::math::Pose {
    use rapier3d::glamx::{Quat, Vec3};
    let t = iso.translation.vector.cast::<f32>();
    let q = iso.rotation.coords.cast::<f32>();
    rapier3d::math::Pose::from_parts(Vec3::new(t.x, t.y, t.z), Quat::from_xyzw(q.x, q.y, q.z, q.w).normalize())
}
