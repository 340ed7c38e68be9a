//! What the robot touches.

/// Robot contacts at the last physics step (pairs the solver pushed apart, or overlapping).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactSummary {
    /// Robot-link / scene-object collider pairs in contact.
    pub robot_scene_pairs: usize,
    /// Robot-link / robot-link pairs in contact (self-contact).
    pub self_pairs: usize,
    /// Deepest penetration among those contacts (m, ≥ 0).
    pub max_penetration: f64,
    /// Magnitude of the total contact force on the robot from the scene (N).
    pub robot_scene_force: f64,
}
