//! What a gym action means.

/// How an action a ∈ [−1, 1]ᵈ becomes the joint-velocity command. Entries outside
/// [−1, 1] are clipped (and counted in the step's info); NaN or ±∞ is an error.
#[derive(Debug, Clone, Default, PartialEq)]
pub enum ActionMode {
    /// d = n: q̇ᵢ = aᵢ · v̄ᵢ, v̄ᵢ the joint's velocity limit (rad/s). The default.
    #[default]
    JointVelocity,
    /// d = 3: a Cartesian hand velocity v = a · `max_speed` (m/s, world), executed by the
    /// named controller (as robosuite's OSC): its goal is the task's, with the hand target
    /// at the hand itself (no position error) and the hand velocity v, so the command is
    /// the feed-forward q̇ = J* v.
    HandVelocity {
        /// Registry name of the controller that executes the hand velocity.
        controller: String,
        /// Hand speed at |aᵢ| = 1 (m/s).
        max_speed: f64,
    },
    /// d = n: the named controller's command for the task's goal plus aᵢ · `scale` · v̄ᵢ,
    /// clamped to the limits again (residual RL).
    Residual {
        /// Registry name of the base controller.
        controller: String,
        /// Residual authority as a fraction of each joint's velocity limit.
        scale: f64,
    },
}

impl ActionMode {
    /// `hand_velocity` through `dls` at up to 0.5 m/s per axis.
    pub fn hand_velocity() -> Self {
        ActionMode::HandVelocity { controller: "dls".into(), max_speed: 0.5 }
    }

    /// `residual` on `dls` with 30 % authority.
    pub fn residual() -> Self {
        ActionMode::Residual { controller: "dls".into(), scale: 0.3 }
    }

    /// Stable name: `joint_velocity`, `hand_velocity` or `residual`.
    pub fn name(&self) -> &'static str {
        match self {
            ActionMode::JointVelocity => "joint_velocity",
            ActionMode::HandVelocity { .. } => "hand_velocity",
            ActionMode::Residual { .. } => "residual",
        }
    }

    /// The action dimension for a robot with n joints.
    pub fn dim(&self, n: usize) -> usize {
        match self {
            ActionMode::HandVelocity { .. } => 3,
            _ => n,
        }
    }

    /// The controller the mode runs, if any.
    pub fn controller(&self) -> Option<&str> {
        match self {
            ActionMode::JointVelocity => None,
            ActionMode::HandVelocity { controller, .. } | ActionMode::Residual { controller, .. } => Some(controller),
        }
    }
}
