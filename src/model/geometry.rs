//! Shapes and mass properties of links.

use nalgebra::{Isometry3, Matrix3, Vector3};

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
    /// A mesh file. Kept so kinematics work for any URDF; the simulator rejects it
    /// (use primitives or convex hulls for collision).
    Mesh {
        /// The URDF `filename` attribute.
        filename: String,
    },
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
