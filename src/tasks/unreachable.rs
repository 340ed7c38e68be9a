//! `unreachable`: a target outside the workspace. The right answer is the closest
//! reachable point, approached without fighting the joint limits or chattering at the
//! singular stretched posture.

use super::common::{self, Hold, Start, TARGET_RGBA, marker, non_negative, positive, range};
use super::{Outcome, Task, TaskRng, TaskView, Workspace};
use crate::error::Result;
use crate::model::{LinkId, RobotModel};
use crate::scene::Goal;
use crate::sim::Sim;
use nalgebra::Vector3;
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// Settings of the unreachable task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UnreachableConfig {
    /// How far beyond the true closest approach the hand may stay (m). Default 0.02.
    pub tolerance: f64,
    /// How long the hand must stay that close, moving slowly (s). Default 0.5.
    pub hold_time: f64,
    /// RMS joint speed allowed during the hold (rad/s): the arm must settle, not
    /// chatter. Default 0.05.
    pub settle_speed: f64,
    /// Largest joint-limit violation allowed at any step (rad). Default 2e-3.
    pub max_limit_violation: f64,
    /// Episode time limit (s). Default 5.
    pub time_limit: f64,
    /// Whether `time_limit` is in the humanoid's seconds, stretched on a slower robot by
    /// its pace ([`Workspace::pace`](crate::model::Workspace::pace)). Default true.
    pub paced: bool,
    /// Target distance from the shoulder, [min, max] (m). Default [1.0, 1.2].
    pub radius: [f64; 2],
    /// Target azimuth, [min, max] (rad). Default [−1.0, 0.2].
    pub azimuth: [f64; 2],
    /// Target elevation, [min, max] (rad). Default [−0.2, 0.4].
    pub elevation: [f64; 2],
    /// Targets whose closest approach is nearer than this are redrawn (m). Default 0.1.
    pub min_gap: f64,
    /// Uniform noise on the start posture of torso and arm joints (rad). Default 0.1.
    pub start_noise: f64,
}

impl Default for UnreachableConfig {
    fn default() -> Self {
        Self {
            tolerance: 0.02,
            hold_time: 0.5,
            settle_speed: 0.05,
            max_limit_violation: 2e-3,
            time_limit: 5.0,
            paced: true,
            radius: [1.0, 1.2],
            azimuth: [-1.0, 0.2],
            elevation: [-0.2, 0.4],
            min_gap: 0.1,
            start_noise: 0.1,
        }
    }
}

/// Unreachable: the target lies 1.0–1.2 m from the shoulder, beyond the arm and torso.
/// At reset the task computes the true closest approach d_min = min_q ‖p(q) − p*‖ within
/// the joint limits (projected damped Gauss–Newton from the home posture and 8 seeded
/// random postures, 300 iterations each). Success: ‖p_hand − p*‖ ≤ d_min + `tolerance`
/// held for `hold_time` with RMS joint speed ≤ `settle_speed`, and no joint ever more
/// than `max_limit_violation` past a limit.
///
/// Rewards: `distance` = −‖p_hand − p*‖ (m), `control_effort` = −0.001 Σ q̇ᵢ², `success`.
/// Error: ‖p_hand − p*‖ − d_min (m). Goal: hand position and gaze point = target.
/// Observation: target − hand (m), d_min (m).
#[derive(Debug, Clone)]
pub struct Unreachable {
    config: UnreachableConfig,
    hand: LinkId,
    shoulder: Vector3<f64>,
    start: Start,
    goal: Goal,
    target: Vector3<f64>,
    closest: f64,
    offset: Vector3<f64>,
    hold: Hold,
    violation: f64,
    /// The humanoid's lengths on this robot.
    workspace: Workspace,
}

impl Unreachable {
    /// An unreachable task for a model with `hand` and `r_upper_arm` frames.
    pub fn new(model: &RobotModel, config: UnreachableConfig) -> Result<Self> {
        common::validate(
            "unreachable",
            &[
                ("tolerance", positive(config.tolerance), "a distance > 0 m"),
                ("hold_time", non_negative(config.hold_time), "a time ≥ 0 s"),
                ("settle_speed", positive(config.settle_speed), "a speed > 0 rad/s"),
                ("max_limit_violation", non_negative(config.max_limit_violation), "an angle ≥ 0 rad"),
                ("time_limit", positive(config.time_limit), "a time > 0 s"),
                ("radius", range(config.radius) && config.radius[0] > 0.0, "an ordered range > 0 m"),
                ("azimuth", range(config.azimuth), "an ordered range (rad)"),
                ("elevation", range(config.elevation), "an ordered range (rad)"),
                ("min_gap", non_negative(config.min_gap), "a distance ≥ 0 m"),
                ("start_noise", non_negative(config.start_noise), "an angle ≥ 0 rad"),
            ],
            &config,
        )?;
        let start = Start::home(model);
        let shoulder = model.frame_pose(&start.home, model.roles().shoulder)?.translation.vector;
        Ok(Self {
            hand: model.roles().hand,
            shoulder,
            start,
            config,
            goal: Goal::default(),
            target: Vector3::zeros(),
            closest: 0.0,
            offset: Vector3::zeros(),
            hold: Hold::default(),
            violation: 0.0,
            workspace: Workspace::of(model)?,
        })
    }

    /// The true closest approach of the hand to the target (m), as computed at reset.
    pub fn closest_approach(&self) -> f64 {
        self.closest
    }
}

impl Task for Unreachable {
    fn name(&self) -> &'static str {
        "unreachable"
    }

    fn description(&self) -> &'static str {
        "target out of reach: settle within 2 cm of the true closest approach, no limit violation"
    }

    fn params(&self) -> Vec<(String, String)> {
        common::params_of(&self.config)
    }

    fn time_limit(&self) -> f64 {
        common::deadline(&self.workspace, self.config.paced, self.config.time_limit)
    }

    fn reward_terms(&self) -> &'static [&'static str] {
        &["distance", "control_effort", "success"]
    }

    fn observation_names(&self) -> &'static [&'static str] {
        &["target_minus_hand_x_m", "target_minus_hand_y_m", "target_minus_hand_z_m", "closest_approach_m"]
    }

    fn reset(&mut self, rng: &mut TaskRng, sim: &mut Sim, q0: &mut [f64]) -> Result<()> {
        let model = sim.model().clone();
        self.start.draw(rng, &model, self.config.start_noise, q0)?;
        let c = &self.config;
        let mut starts = vec![self.start.home.clone()];
        for _ in 0..8 {
            // Continuous joints (infinite limits) draw from one turn.
            let q: Vec<f64> = model.limits().map(|l| rng.random_range(l.one_turn())).collect();
            starts.push(q);
        }
        let mut found = None;
        for _ in 0..common::MAX_DRAWS {
            let target = common::spherical(
                self.shoulder,
                self.workspace.length(common::uniform(rng, c.radius)),
                common::uniform(rng, c.azimuth),
                common::uniform(rng, c.elevation),
            );
            let (closest, _) = crate::ik::hand_position_ik(&model, self.hand, &target, &starts, 300)?;
            if closest >= self.workspace.length(c.min_gap) {
                found = Some((target, closest));
                break;
            }
        }
        let (target, closest) = found.ok_or_else(|| common::unsatisfiable("unreachable", "target", c))?;
        self.target = target;
        self.closest = closest;
        self.offset = target - model.frame_pose(q0, self.hand)?.translation.vector;
        self.goal = Goal { hand_position: Some(target), gaze_point: Some(target), ..Goal::default() };
        self.hold = Hold::default();
        self.violation = 0.0;
        common::standard_scene(sim, &self.workspace)?;
        sim.add_object(marker("target", target, self.workspace.length(0.03), TARGET_RGBA))
    }

    fn goal(&self) -> &Goal {
        &self.goal
    }

    fn evaluate(&mut self, view: &TaskView, rewards: &mut [f64]) -> Outcome {
        self.offset = self.target - common::position(view.poses, self.hand);
        self.violation = view.max_limit_violation;
        let speed = (view.qd.iter().map(|v| v * v).sum::<f64>() / view.qd.len().max(1) as f64).sqrt();
        let c = &self.config;
        let inside = self.error() <= c.tolerance && speed <= c.settle_speed && self.violation <= c.max_limit_violation;
        let success = self.hold.update(view.time, inside, c.hold_time);
        common::write(
            rewards,
            &[-self.offset.norm(), common::effort(0.001, view.command), f64::from(u8::from(success))],
        );
        common::reach_outcome(success, view.time, self.time_limit())
    }

    fn error(&self) -> f64 {
        self.offset.norm() - self.closest
    }

    fn success(&self) -> bool {
        self.hold.done()
    }

    fn observe(&self, out: &mut [f64]) {
        let o = self.offset;
        common::write(out, &[o.x, o.y, o.z, self.closest]);
    }
}
