//! The vocabulary tasks, controllers, the simulator and the recorder share: the objects
//! of a scene, what a task asks of a controller (its [`Goal`]), a reference point that moves
//! smoothly ([`SmoothPoint`]), and the robot's contacts.

mod contacts;
mod goal;
mod object;
mod smooth_point;

pub use contacts::{ContactPoint, ContactSummary};
pub use goal::{Goal, Obstacle};
pub use object::{Body, SceneObject};
pub use smooth_point::SmoothPoint;
