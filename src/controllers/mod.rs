//! Kinematic controllers: they turn task errors into joint-velocity commands.
//!
//! An [`Objective`] is a kinematic task: an error e(q) (k values) and its Jacobian
//! J(q) (k×n) with ė = −J q̇ for a fixed target, so a step along q̇ = Jᵀe shrinks e.
//! A [`Controller`] combines objectives into one command q̇ (rad/s, n values) and says
//! how that went ([`ControlStatus`]). Controllers never read the simulator: they see a
//! [`ControlInput`] (model, q, q̇, link poses, [`Goal`]).

pub mod active_set;
mod clamp;
mod clik;
mod detour;
mod dls;
mod extended;
mod gaze;
mod minjerk;
mod nullspace;
pub mod objectives;
pub mod params;
mod pinv;
mod priority;
mod qp;
mod transpose;

pub use crate::scene::DistanceRow;
pub use clamp::clamp_to_limits;
pub use clik::arm_size;
pub use detour::Detour;
pub use dls::Dls;
pub use extended::{Extended, widest_partition};
pub use gaze::GazeController;
pub use minjerk::{MinJerk, min_jerk};
pub use nullspace::{NullSpace, NullSpaceForm};
pub use objectives::{Gaze, HandPose, HandPosition, JointLimits, ObstacleDistance, Posture};
pub use params::{Param, ParamSet, ParamValue};
pub use pinv::Pinv;
pub use priority::Priority;
pub use qp::Qp;
pub use transpose::Transpose;

use crate::error::{Error, Result, join_names};
use crate::model::{LinkPoses, RobotModel};
use crate::scene::Goal;
use nalgebra::DMatrix;
use std::collections::BTreeMap;

/// What a controller sees at one control tick.
#[derive(Debug, Clone, Copy)]
pub struct ControlInput<'a> {
    /// The robot.
    pub model: &'a RobotModel,
    /// Joint positions (rad or m), model order.
    pub q: &'a [f64],
    /// Joint velocities (rad/s or m/s), model order.
    pub qd: &'a [f64],
    /// The command in force, the last tick's (rad/s or m/s, model order; zero after a
    /// reset).
    pub command: &'a [f64],
    /// Each joint's acceleration limit (rad/s² or m/s², model order) when the simulator
    /// enforces them ([`SimConfig::acceleration_limits`](crate::sim::SimConfig::acceleration_limits)):
    /// a command that changes faster than `acceleration × dt` from `command` is cut
    /// down, so a controller that plans with them commands what the arm will run.
    /// `None` when the simulator does not limit acceleration.
    pub acceleration: Option<&'a [f64]>,
    /// World poses of every link at `q`.
    pub poses: &'a LinkPoses,
    /// What the task wants (targets in world coordinates).
    pub goal: &'a Goal,
    /// Control period (s): how long the command will be applied.
    pub dt: f64,
}

impl<'a> ControlInput<'a> {
    /// The input of a tick outside the engine: the robot at `q` moving at `qd` as
    /// commanded (the command in force is `qd`, as with motors that track it exactly),
    /// with no acceleration limits in force.
    pub fn kinematic(
        model: &'a RobotModel,
        q: &'a [f64],
        qd: &'a [f64],
        poses: &'a LinkPoses,
        goal: &'a Goal,
        dt: f64,
    ) -> Self {
        Self { model, q, qd, command: qd, acceleration: None, poses, goal, dt }
    }

    /// This input with the acceleration limits `acceleration` in force (or none).
    pub fn with_acceleration(self, acceleration: Option<&'a [f64]>) -> Self {
        Self { acceleration, ..self }
    }
}

/// A kinematic objective: error e(q) ∈ ℝᵏ and Jacobian J(q) ∈ ℝᵏˣⁿ, with the sign chosen
/// so that q̇ = Jᵀe (or J⁺e) drives e toward zero for a fixed target.
pub trait Objective: Send {
    /// Short name, for logs.
    fn name(&self) -> &'static str;
    /// Number of rows k.
    fn dim(&self) -> usize;
    /// Writes e (k values) and J (k×n) at the input's configuration. Must not allocate.
    /// Returns false if the goal this objective needs is absent (no target set) or the
    /// buffers have the wrong size.
    fn evaluate(&mut self, input: &ControlInput, error: &mut [f64], jacobian: &mut DMatrix<f64>) -> bool;
    /// The desired task velocity ẋ_d (k values, feedforward of a moving target); zero by
    /// default.
    fn velocity(&self, _input: &ControlInput, out: &mut [f64]) {
        out.fill(0.0);
    }
}

/// How a control tick went. Every controller returns one; none falls back silently.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ControlStatus {
    /// The command is the controller's law, within all limits.
    #[default]
    Ok,
    /// The law asked for more than the limits allow: joints that would pass a position
    /// limit within the control period were clipped one by one, then the whole command
    /// was scaled down uniformly to the velocity limits.
    Saturated,
    /// The task Jacobian is (near) singular: manipulability below the controller's threshold.
    Singular,
    /// The objective cannot be evaluated (for example, the task set no target); the
    /// command is zero.
    Infeasible,
}

impl ControlStatus {
    /// The status of a tick that solved its law: `singular` wins over `saturated`,
    /// which wins over `ok`.
    pub fn of(singular: bool, saturated: bool) -> Self {
        if singular {
            ControlStatus::Singular
        } else if saturated {
            ControlStatus::Saturated
        } else {
            ControlStatus::Ok
        }
    }

    /// Stable lower-case name ("ok", "saturated", "singular", "infeasible").
    pub fn as_str(self) -> &'static str {
        match self {
            ControlStatus::Ok => "ok",
            ControlStatus::Saturated => "saturated",
            ControlStatus::Singular => "singular",
            ControlStatus::Infeasible => "infeasible",
        }
    }
}

/// What a controller reports besides the command (by default: `ok`, every number 0).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ControlReport {
    /// Outcome of the tick.
    pub status: ControlStatus,
    /// ‖e‖ of the main objective (its units, m for hand position).
    pub error_norm: f64,
    /// √det(J Jᵀ) of the main objective's Jacobian.
    pub manipulability: f64,
    /// ‖q̇‖ of the law before clamping to the limits (rad/s): shows a command blowing up
    /// near a singularity even when the clamp hides it.
    pub unclamped_norm: f64,
}

impl ControlReport {
    /// The report of a tick whose objective could not be evaluated (zero command).
    pub fn infeasible() -> Self {
        Self { status: ControlStatus::Infeasible, error_norm: f64::NAN, manipulability: 0.0, unclamped_norm: 0.0 }
    }
}

/// A joint-velocity controller.
pub trait Controller: Send {
    /// Registry name (as in `--controller NAME`).
    fn name(&self) -> &'static str;
    /// Parameters with their current values, units and docs (the controller's
    /// [`ParamSet`], and a wrapper's inner controller's after its own).
    fn params(&self) -> Vec<Param>;
    /// Sets parameters by name, each value JSON text (`5`, `0.05`, `true`): the one path
    /// of `--param`, a run file's `[params]` and a recording's `controller.*` keys. An
    /// unknown name, a value of the wrong type or out of range is an error that names it
    /// and lists the valid names.
    fn set_params(&mut self, fields: &BTreeMap<String, String>) -> Result<()>;
    /// Sets one numeric parameter: [`set_params`](Self::set_params) with one field.
    fn set_param(&mut self, name: &str, value: f64) -> Result<()> {
        self.set_params(&BTreeMap::from([(name.to_string(), value.to_string())]))
    }
    /// Clears internal state at the start of an episode.
    fn reset(&mut self) {}
    /// Checks that the parameters, taken together, make a law that can command (each is
    /// checked alone when set; a pair such as the QP's safety and influence distances
    /// only once all are set). The engine calls it at every reset.
    fn validate(&self) -> Result<()> {
        Ok(())
    }
    /// The controller a wrapper such as [`MinJerk`] wraps (`None` for the others).
    fn wrapped(&self) -> Option<&dyn Controller> {
        None
    }
    /// The registry name of the wrapped controller, if any.
    fn inner(&self) -> Option<&'static str> {
        self.wrapped().map(|c| c.name())
    }
    /// Writes the joint-velocity command q̇ (rad/s, n values, within the robot's
    /// velocity limits and the position limits over the next `dt`) into `qdot`.
    /// Must not allocate.
    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport;
}

/// A boxed controller is a controller (so wrappers such as [`MinJerk`] take any of them).
impl Controller for Box<dyn Controller> {
    fn name(&self) -> &'static str {
        (**self).name()
    }
    fn params(&self) -> Vec<Param> {
        (**self).params()
    }
    fn set_params(&mut self, fields: &BTreeMap<String, String>) -> Result<()> {
        (**self).set_params(fields)
    }
    fn reset(&mut self) {
        (**self).reset()
    }
    fn validate(&self) -> Result<()> {
        (**self).validate()
    }
    fn wrapped(&self) -> Option<&dyn Controller> {
        (**self).wrapped()
    }
    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        (**self).command(input, qdot)
    }
}

/// Names accepted by [`make_controller`].
pub const CONTROLLERS: &[&str] = &[
    "transpose",
    "pinv",
    "dls",
    "dls_pose",
    "nullspace",
    "todorov",
    "priority",
    "gaze",
    "minjerk",
    "qp",
    "detour",
    "extended",
];

/// Builds a controller by registry name for `model`, with default parameters and over
/// them the robot's own ([`RobotProfile::controllers`](crate::model::RobotProfile::controllers)).
pub fn make_controller(name: &str, model: &RobotModel) -> Result<Box<dyn Controller>> {
    let mut controller = make_default_controller(name, model)?;
    let own = model.profile().controller_params(name);
    if !own.is_empty() {
        controller.set_params(&own).map_err(|e| in_profile(name, e))?;
    }
    Ok(controller)
}

/// Checks every `[controllers.NAME]` table of `model`'s profile by building that
/// controller: an unknown controller, parameter or value is an error naming the table.
pub fn check_robot_params(model: &RobotModel) -> Result<()> {
    for (name, _) in &model.profile().controllers {
        make_controller(name, model)
            .map_err(|e| if let Error::InvalidValue { .. } = e { e } else { in_profile(name, e) })?;
    }
    Ok(())
}

/// `e`, said of the robot profile's `[controllers.NAME]` table.
fn in_profile(name: &str, e: Error) -> Error {
    Error::InvalidValue { what: format!("the robot profile's [controllers.{name}]"), why: e.to_string() }
}

/// [`make_controller`] without the robot's own parameters.
fn make_default_controller(name: &str, model: &RobotModel) -> Result<Box<dyn Controller>> {
    match name {
        "transpose" => Ok(Box::new(Transpose::new(model)?)),
        "pinv" => Ok(Box::new(Pinv::new(model)?)),
        "dls" => Ok(Box::new(Dls::new(model)?)),
        "dls_pose" => Ok(Box::new(Dls::pose(model)?)),
        "nullspace" => Ok(Box::new(NullSpace::new(model, NullSpaceForm::Projected)?)),
        "todorov" => Ok(Box::new(NullSpace::new(model, NullSpaceForm::Todorov)?)),
        "priority" => Ok(Box::new(Priority::default_stack(model)?)),
        "gaze" => Ok(Box::new(GazeController::new(model)?)),
        "minjerk" => Ok(Box::new(MinJerk::new(Dls::new(model)?, model)?)),
        "qp" => Ok(Box::new(Qp::new(model)?)),
        "detour" => Ok(Box::new(Detour::new(Qp::new(model)?, model)?)),
        "extended" => Ok(Box::new(Extended::new(model)?)),
        _ => Err(Error::UnknownName {
            kind: "controller",
            name: name.to_string(),
            valid: join_names(CONTROLLERS.iter().copied()),
        }),
    }
}
