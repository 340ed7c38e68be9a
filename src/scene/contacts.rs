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

/// One point where the robot touches something, after a physics step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// Where (m, world): the point on the first collider of the pair.
    pub point: nalgebra::Vector3<f64>,
    /// The force the robot receives there from the scene (N, world): the solver's
    /// normal impulse over dt along the contact normal. Zero for self-contact.
    pub force: nalgebra::Vector3<f64>,
    /// Whether the robot touches itself here (two of its links) rather than the scene.
    pub self_contact: bool,
}
