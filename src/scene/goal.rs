//! What a task asks of the controller, in world coordinates.

use crate::model::Geometry;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use std::sync::Arc;

/// An obstacle a controller should keep away from: a primitive shape at a world pose.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Shape (box, sphere, cylinder or capsule; meshes are ignored).
    pub geometry: Geometry,
    /// World pose of the shape's frame (m).
    pub pose: Isometry3<f64>,
    /// Linear velocity of the shape (m/s, world; zero for a fixed obstacle).
    pub velocity: Vector3<f64>,
}

impl Obstacle {
    /// A fixed obstacle.
    pub fn fixed(geometry: Geometry, pose: Isometry3<f64>) -> Self {
        Self { geometry, pose, velocity: Vector3::zeros() }
    }

    /// Signed distance from a world point to the surface (m; negative inside; +∞ for a mesh).
    pub fn distance(&self, point: &Vector3<f64>) -> f64 {
        let local = self.pose.inverse_transform_point(&(*point).into()).coords;
        self.geometry.signed_distance(&local).unwrap_or(f64::INFINITY)
    }
}

/// The targets a task publishes each tick. Controllers build their objectives from
/// the fields they understand; a field left `None` means "no such target".
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Goal {
    /// Desired world position of the hand frame (m).
    pub hand_position: Option<Vector3<f64>>,
    /// Desired hand velocity, a feedforward term for the position target (m/s); `None`
    /// means a fixed target.
    pub hand_velocity: Option<Vector3<f64>>,
    /// Desired world orientation of the hand frame.
    pub hand_orientation: Option<UnitQuaternion<f64>>,
    /// Point the gaze frame's line of sight should pass through (m).
    pub gaze_point: Option<Vector3<f64>>,
    /// Obstacles to keep clear of (shared: cloning a goal does not copy them).
    pub obstacles: Arc<[Obstacle]>,
}
