//! Things in the world besides the robot: ground, table, target marker, obstacles, objects
//! to push.

use crate::model::Geometry;
use nalgebra::Isometry3;

/// How the simulator treats a scene object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Body {
    /// Drawn by viewers only; nothing collides with it (a target marker).
    Marker,
    /// A static collider (ground, table, a fixed obstacle).
    Fixed,
    /// A collider moved by the task through [`Sim::set_object_pose`](crate::sim::Sim::set_object_pose)
    /// (kinematic, position-based: Rapier derives its velocity from the motion, so
    /// contacts see a moving surface). An obstacle crossing the workspace.
    Kinematic,
    /// A free rigid body of this mass (kg), uniform density, moved by contacts and
    /// gravity (a cube to push). Not actuated.
    Dynamic {
        /// Mass (kg, > 0).
        mass: f64,
    },
}

impl Body {
    /// Whether the robot can touch it.
    pub fn collides(self) -> bool {
        self != Body::Marker
    }

    /// Whether its pose can change during a step (kinematic or dynamic).
    pub fn moves(self) -> bool {
        matches!(self, Body::Kinematic | Body::Dynamic { .. })
    }
}

/// One scene object as the simulator builds it and a viewer draws it.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneObject {
    /// Stable id (viewer entity id), for example "table" or "target".
    pub id: String,
    /// Shape in the object's frame.
    pub geometry: Geometry,
    /// World pose (m, unit quaternion); kept current by the simulator for moving bodies.
    pub pose: Isometry3<f64>,
    /// Colour, RGBA 0–1.
    pub rgba: [f32; 4],
    /// How it is simulated.
    pub body: Body,
}
