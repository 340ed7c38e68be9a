//! Things in the world besides the robot: ground, table, target marker, obstacles.

use crate::model::Geometry;
use nalgebra::Isometry3;

/// One scene object as the simulator builds it and a viewer draws it.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneObject {
    /// Stable id (viewer entity id), for example "table" or "target".
    pub id: String,
    /// Shape in the object's frame.
    pub geometry: Geometry,
    /// World pose (m, unit quaternion).
    pub pose: Isometry3<f64>,
    /// Colour, RGBA 0–1.
    pub rgba: [f32; 4],
    /// Whether the robot can touch it (false: a marker only).
    pub collides: bool,
}
