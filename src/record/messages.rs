//! reachlab's own message types (protobuf via `foxglove::Encode`). Field numbers follow
//! declaration order: append new fields at the end, never reorder.

use foxglove::Encode;
use foxglove::messages::Timestamp;

/// `/joint_states`: one complete joint state per control step.
#[derive(Debug, Clone, Default, Encode)]
pub struct JointStates {
    /// Simulated time.
    pub timestamp: Timestamp,
    /// Joint names, model order.
    pub name: Vec<String>,
    /// Joint positions read from the simulator (rad or m).
    pub position: Vec<f64>,
    /// Joint velocities read from the simulator (rad/s or m/s).
    pub velocity: Vec<f64>,
    /// The command applied during the step that led here (rad/s or m/s).
    pub command: Vec<f64>,
    /// Each position scaled to its joint's limits, (q − lower)/(upper − lower): 0 and 1
    /// are the limits, so one plot shows every joint against them (NaN for a joint
    /// without finite limits).
    pub limit_fraction: Vec<f64>,
}

/// `/controller`: what the controller reported at this control tick.
#[derive(Debug, Clone, Default, Encode)]
pub struct ControllerState {
    /// Simulated time.
    pub timestamp: Timestamp,
    /// Controller name.
    pub controller: String,
    /// "ok", "saturated", "singular" or "infeasible".
    pub status: String,
    /// ‖e‖ of the main objective (m for hand position).
    pub error_norm: f64,
    /// √det(J Jᵀ) of the main objective.
    pub manipulability: f64,
    /// The command q̇ (rad/s), model order.
    pub command: Vec<f64>,
}

/// One named reward term.
#[derive(Debug, Clone, Default, Encode)]
pub struct RewardTerm {
    /// Term name, for example "distance".
    pub name: String,
    /// Value of the term this step.
    pub value: f64,
}

/// `/reward`: the task's reward terms after the physics step.
#[derive(Debug, Clone, Default, Encode)]
pub struct RewardTerms {
    /// Simulated time.
    pub timestamp: Timestamp,
    /// Every term by name.
    pub terms: Vec<RewardTerm>,
    /// Sum of the terms.
    pub total: f64,
    /// The task's main error after the step, what its success is judged on (unit in the
    /// header as `task_error_unit`: m for the hand distance to its target, rad for gaze).
    pub error: f64,
}
