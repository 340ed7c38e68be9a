//! What a task asks of the controller, in world coordinates.

use nalgebra::Vector3;

/// The targets a task publishes each tick. Controllers build their objectives from
/// the fields they understand; a field left `None` means "no such target".
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Goal {
    /// Desired world position of the hand frame (m).
    pub hand_position: Option<Vector3<f64>>,
    /// Point the gaze frame's line of sight should pass through (m).
    pub gaze_point: Option<Vector3<f64>>,
}
