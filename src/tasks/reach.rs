//! Reaching a fixed target and holding it, in four presets: `reach` (position),
//! `reach_pose` (position and orientation), `reach_gaze` (position while the eyes keep
//! the target in view) and `singular_start` (position, from a stretched arm).

use super::common::{self, Hold, Start, TARGET_RGBA, marker, non_negative, positive, range};
use super::{Outcome, ResetOptions, Task, TaskRng, TaskView, Workspace};
use crate::error::{Error, Result};
use crate::model::{LinkId, RobotModel};
use crate::scene::Goal;
use crate::sim::Sim;
use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Settings of a reach task (the presets: [`ReachConfig::reach`], [`ReachConfig::pose`],
/// [`ReachConfig::gaze`], [`ReachConfig::singular_start`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReachConfig {
    /// Registry name of the preset (not read back from a recording: the preset gives it).
    #[serde(skip_deserializing)]
    pub name: &'static str,
    /// Success radius around the target (m). Default 0.02.
    pub tolerance: f64,
    /// How long the hand must stay inside the tolerances (s). Default 0.25.
    pub hold_time: f64,
    /// Episode time limit (s). Default 5.
    pub time_limit: f64,
    /// Whether `time_limit` is in the humanoid's seconds, stretched on a slower robot by
    /// its pace ([`Workspace::pace`](crate::model::Workspace::pace)). Default true.
    pub paced: bool,
    /// Target distance from the shoulder, [min, max] (m). Default [0.30, 0.58]
    /// (the arm reaches 0.65 m from shoulder to palm centre).
    pub radius: [f64; 2],
    /// Target azimuth about world z from straight ahead, [min, max] (rad; negative =
    /// to the robot's right, the arm's side). Default [−1.2, 0.35].
    pub azimuth: [f64; 2],
    /// Target elevation from the shoulder's horizontal plane, [min, max] (rad).
    /// Default [−0.7, 0.35].
    pub elevation: [f64; 2],
    /// Lowest target height (m): keeps targets above the table top (0.75 m). Default 0.85.
    pub min_height: f64,
    /// Targets closer than this to the starting hand position are redrawn (m). Default 0.15.
    pub min_travel: f64,
    /// Uniform noise added to the start posture of every arm and torso joint (rad). Default 0.1.
    pub start_noise: f64,
    /// A posture of the robot's profile to start from instead of its rest posture (the
    /// joints it sets get no start noise). Default none.
    #[serde(skip_deserializing)]
    pub start_posture: Option<&'static str>,
    /// If set, the hand's orientation must also come within this angle of the target's
    /// (rad), and targets are hand poses of random postures (home + U(±`posture_noise`) on
    /// the torso and right-arm joints) instead of points of the sector. Default none.
    pub orientation_tolerance: Option<f64>,
    /// Posture noise for pose targets (rad). Default 0.6.
    pub posture_noise: f64,
    /// If set, the gaze frame's line of sight must pass within this angle of the target
    /// during the hold (rad). Default none.
    pub gaze_tolerance: Option<f64>,
    /// Weight of the control-effort term −w Σ q̇ᵢ² (s²/rad²). Default 0.001.
    pub effort_weight: f64,
    /// Whether position targets the hand cannot reach within the joint limits are
    /// redrawn: a target stays only if position IK from the start or the rest posture
    /// ([`hand_position_ik`](crate::ik::hand_position_ik), 200 steps each) comes within
    /// 5 mm (`REACHABLE_MISS`) of it, so a sector drawn for the humanoid's right arm fits a
    /// left arm or a shorter one. Default true (recordings made before it: false).
    pub reachable_targets: bool,
}

/// How near position IK must bring the hand to a target for it to count as reachable
/// ([`ReachConfig::reachable_targets`], m).
pub const REACHABLE_MISS: f64 = 0.005;

impl Default for ReachConfig {
    fn default() -> Self {
        Self::reach()
    }
}

impl ReachConfig {
    /// `reach`: hand position within 2 cm of a point in front of the shoulder for 0.25 s.
    pub fn reach() -> Self {
        Self {
            name: "reach",
            tolerance: 0.02,
            hold_time: 0.25,
            time_limit: 5.0,
            paced: true,
            radius: [0.30, 0.58],
            azimuth: [-1.2, 0.35],
            elevation: [-0.7, 0.35],
            min_height: 0.85,
            min_travel: 0.15,
            start_noise: 0.1,
            start_posture: None,
            orientation_tolerance: None,
            posture_noise: 0.6,
            gaze_tolerance: None,
            effort_weight: 0.001,
            reachable_targets: true,
        }
    }

    /// `reach_pose`: also the hand orientation within 0.1 rad of a reachable target pose.
    pub fn pose() -> Self {
        Self { name: "reach_pose", orientation_tolerance: Some(0.1), ..Self::reach() }
    }

    /// `reach_gaze`: reach while the line of sight stays within 0.05 rad of the target
    /// for the whole hold.
    pub fn gaze() -> Self {
        Self { name: "reach_gaze", gaze_tolerance: Some(0.05), ..Self::reach() }
    }

    /// `singular_start`: start with the arm stretched forward and down, elbow straight at its
    /// limit (the hand-position Jacobian of the arm alone loses rank), to targets that need
    /// the elbow bent (0.30–0.50 m from the shoulder).
    pub fn singular_start() -> Self {
        Self { name: "singular_start", radius: [0.30, 0.50], start_posture: Some("stretched"), ..Self::reach() }
    }

    fn check(&self) -> Result<()> {
        let optional = |t: Option<f64>| t.is_none_or(positive);
        common::validate(
            self.name,
            &[
                ("tolerance", positive(self.tolerance), "a finite distance > 0 m"),
                ("hold_time", non_negative(self.hold_time), "a finite time ≥ 0 s"),
                ("time_limit", positive(self.time_limit), "a finite time > 0 s"),
                ("radius", range(self.radius) && self.radius[0] > 0.0, "an ordered range of distances > 0 m"),
                ("azimuth", range(self.azimuth), "an ordered range [min, max] of angles (rad)"),
                ("elevation", range(self.elevation), "an ordered range [min, max] of angles (rad)"),
                ("min_height", self.min_height.is_finite(), "a finite height (m)"),
                ("min_travel", non_negative(self.min_travel), "a finite distance ≥ 0 m"),
                ("start_noise", non_negative(self.start_noise), "a finite angle ≥ 0 rad"),
                ("orientation_tolerance", optional(self.orientation_tolerance), "none or an angle > 0 rad"),
                ("posture_noise", non_negative(self.posture_noise), "a finite angle ≥ 0 rad"),
                ("gaze_tolerance", optional(self.gaze_tolerance), "none or an angle > 0 rad"),
                ("effort_weight", non_negative(self.effort_weight), "a finite weight ≥ 0"),
            ],
            self,
        )
    }
}

/// Observation entries; tasks without an orientation target stop after the gaze angle.
const POSE_OBSERVATION: [&str; 10] = [
    "target_x_m",
    "target_y_m",
    "target_z_m",
    "target_minus_hand_x_m",
    "target_minus_hand_y_m",
    "target_minus_hand_z_m",
    "gaze_angle_rad",
    "orientation_error_x_rad",
    "orientation_error_y_rad",
    "orientation_error_z_rad",
];

/// Reach: the hand frame's origin must come within `tolerance` of a target and stay
/// there for `hold_time` (with the orientation and gaze conditions of the preset).
/// Position targets are drawn uniformly in a spherical sector about the right shoulder
/// (radius, azimuth, elevation; above `min_height`; lengths and heights are the
/// humanoid's, carried onto other robots by their [`Workspace`]); pose targets are the hand poses of
/// random postures, so every target is kinematically reachable (collisions with the body
/// or the table are not checked).
///
/// Rewards (after each physics step): `distance` = −‖p_hand − p*‖ (m), `orientation`
/// = −angle(R* R(q)ᵀ) (rad; `reach_pose` only), `gaze` = −angle between the line of
/// sight and the target (rad; `reach_gaze` only), `control_effort`
/// = −w Σ q̇ᵢ² of the command, `success` = 1 from the step the hold completes.
/// Outcome: `Terminated { success: true }` when the hold completes, `Truncated` at the
/// time limit. Goal: hand position = target, gaze point = target, and the hand
/// orientation for `reach_pose`. Observation: target (m), target − hand (m), gaze
/// angle (rad), and for `reach_pose` the orientation error R* R(q)ᵀ as a rotation
/// vector (rad).
#[derive(Debug, Clone)]
pub struct Reach {
    config: ReachConfig,
    hand: LinkId,
    /// The gaze frame, if the robot has one (its angle observed as 0 without).
    gaze: Option<LinkId>,
    shoulder: Vector3<f64>,
    /// The humanoid's lengths and heights on this robot.
    workspace: Workspace,
    start: Start,
    goal: Goal,
    target: Vector3<f64>,
    hold: Hold,
    error: f64,
    observation: [f64; 10],
}

impl Reach {
    /// A reach task for `model`'s hand, targets about its shoulder (both from its
    /// profile); with a gaze tolerance the profile needs a gaze frame, with an
    /// orientation tolerance an arm of at least 6 joints.
    pub fn new(model: &RobotModel, config: ReachConfig) -> Result<Self> {
        config.check()?;
        let arm = model.roles().arm.iter().filter(|&&a| a).count();
        if config.orientation_tolerance.is_some() && arm < 6 {
            return Err(Error::InvalidValue {
                what: format!("task '{}' on robot '{}'", config.name, model.name()),
                why: format!(
                    "a hand pose has 6 degrees of freedom and the arm has {arm} joints ({}); use `reach`",
                    model.profile().arm_joints.join(", ")
                ),
            });
        }
        let start = match config.start_posture {
            Some(name) => Start::posture(model, name)?,
            None => Start::home(model),
        };
        let roles = model.roles();
        let shoulder = model.frame_pose(&roles.rest, roles.shoulder)?.translation.vector;
        let gaze = match config.gaze_tolerance {
            Some(_) => Some(model.link_id(model.gaze_frame(&format!("task '{}'", config.name))?)?),
            None => roles.gaze,
        };
        Ok(Self {
            hand: roles.hand,
            gaze,
            shoulder,
            workspace: Workspace::of(model)?,
            start,
            config,
            goal: Goal::default(),
            target: Vector3::zeros(),
            hold: Hold::default(),
            error: f64::INFINITY,
            observation: [0.0; 10],
        })
    }

    /// The current target (m, world).
    pub fn target(&self) -> Vector3<f64> {
        self.target
    }

    /// Draws the target position (and orientation for pose targets) for a hand that
    /// starts at `start`, at the posture `start_q`.
    fn draw_target(
        &self,
        rng: &mut TaskRng,
        model: &RobotModel,
        start: &Vector3<f64>,
        start_q: &[f64],
    ) -> Result<(Vector3<f64>, Option<UnitQuaternion<f64>>)> {
        let c = &self.config;
        let mut q = vec![0.0; model.dof()];
        // Position targets only: a pose target is a reachable posture's hand pose already.
        let check_reach = c.reachable_targets && c.orientation_tolerance.is_none();
        let ik_starts = [start_q.to_vec(), model.roles().rest.clone()];
        for _ in 0..common::MAX_DRAWS {
            let (p, r) = if c.orientation_tolerance.is_some() {
                Start::home(model).draw(rng, model, c.posture_noise, &mut q)?;
                let pose = model.frame_pose(&q, self.hand)?;
                (pose.translation.vector, Some(pose.rotation))
            } else {
                let radius = self.workspace.length(common::uniform(rng, c.radius));
                let az = common::uniform(rng, c.azimuth);
                let el = common::uniform(rng, c.elevation);
                (common::spherical(self.shoulder, radius, az, el), None)
            };
            let ws = &self.workspace;
            if p.z < ws.height(c.min_height) || (p - start).norm() < ws.length(c.min_travel) {
                continue;
            }
            if check_reach {
                let (miss, _) = crate::ik::hand_position_ik(model, self.hand, &p, &ik_starts, 200)?;
                if miss > REACHABLE_MISS {
                    continue;
                }
            }
            return Ok((p, r));
        }
        let what = if check_reach {
            format!(
                "target the hand can reach (position IK within {} mm from the start or the rest posture)",
                1e3 * REACHABLE_MISS
            )
        } else {
            "target".into()
        };
        Err(common::unsatisfiable(c.name, &what, c))
    }
}

impl Task for Reach {
    fn name(&self) -> &'static str {
        self.config.name
    }

    fn description(&self) -> &'static str {
        match self.config.name {
            "reach_pose" => "hand within 2 cm and 0.1 rad of a target pose for 0.25 s",
            "reach_gaze" => "hand within 2 cm of a target for 0.25 s while the gaze stays within 0.05 rad of it",
            "singular_start" => "from a stretched arm (elbow straight), hand within 2 cm of a target for 0.25 s",
            _ => "hand within 2 cm of a target for 0.25 s",
        }
    }

    fn params(&self) -> Vec<(String, String)> {
        common::params_of(&self.config)
    }

    fn time_limit(&self) -> f64 {
        common::deadline(&self.workspace, self.config.paced, self.config.time_limit)
    }

    fn reward_terms(&self) -> &'static [&'static str] {
        let c = &self.config;
        match (c.orientation_tolerance.is_some(), c.gaze_tolerance.is_some()) {
            (false, false) => &["distance", "control_effort", "success"],
            (true, false) => &["distance", "orientation", "control_effort", "success"],
            (false, true) => &["distance", "gaze", "control_effort", "success"],
            (true, true) => &["distance", "orientation", "gaze", "control_effort", "success"],
        }
    }

    fn observation_names(&self) -> &'static [&'static str] {
        if self.config.orientation_tolerance.is_some() { &POSE_OBSERVATION } else { &POSE_OBSERVATION[..7] }
    }

    fn reset(&mut self, rng: &mut TaskRng, sim: &mut Sim, q0: &mut [f64]) -> Result<()> {
        let model = sim.model().clone();
        self.start.draw(rng, &model, self.config.start_noise, q0)?;
        let start = model.frame_pose(q0, self.hand)?.translation.vector;
        let (target, orientation) = self.draw_target(rng, &model, &start, q0)?;
        self.target = target;
        self.goal = Goal {
            hand_position: Some(target),
            hand_orientation: orientation,
            gaze_point: Some(target),
            ..Goal::default()
        };
        self.hold = Hold::default();
        self.measure(&model.link_poses(q0)?);
        common::standard_scene(sim, &self.workspace)?;
        sim.add_object(marker("target", target, self.config.tolerance, TARGET_RGBA))
    }

    /// Takes `target` (the hand's; the gaze's too; a pose target keeps its drawn
    /// orientation) and `start_posture`.
    fn apply_options(&mut self, options: &ResetOptions, sim: &mut Sim, q0: &mut [f64]) -> Result<()> {
        let model = sim.model().clone();
        if let Some(posture) = &options.start_posture {
            common::set_start_posture(&model, posture, q0)?;
        }
        if let Some(target) = options.target {
            let target = Vector3::from(target);
            if !target.iter().all(|v| v.is_finite()) {
                return Err(Error::InvalidValue {
                    what: format!("reset target of task {}", self.config.name),
                    why: format!("{target:?} is not finite"),
                });
            }
            self.target = target;
            self.goal.hand_position = Some(target);
            self.goal.gaze_point = Some(target);
            sim.place(marker("target", target, self.config.tolerance, TARGET_RGBA))?;
        }
        self.measure(&model.link_poses(q0)?);
        Ok(())
    }

    fn goal(&self) -> &Goal {
        &self.goal
    }

    fn evaluate(&mut self, view: &TaskView, rewards: &mut [f64]) -> Outcome {
        let (orientation, gaze) = self.measure(view.poses);
        let c = &self.config;
        let inside = self.error <= c.tolerance
            && c.orientation_tolerance.is_none_or(|t| orientation <= t)
            && c.gaze_tolerance.is_none_or(|t| gaze <= t);
        let success = self.hold.update(view.time, inside, c.hold_time);
        let terms = [
            Some(-self.error),
            c.orientation_tolerance.map(|_| -orientation),
            c.gaze_tolerance.map(|_| -gaze),
            Some(common::effort(c.effort_weight, view.command)),
            Some(f64::from(u8::from(success))),
        ];
        for (r, t) in rewards.iter_mut().zip(terms.into_iter().flatten()) {
            *r = t;
        }
        common::reach_outcome(success, view.time, self.time_limit())
    }

    fn error(&self) -> f64 {
        self.error
    }

    fn success(&self) -> bool {
        self.hold.done()
    }

    fn observe(&self, out: &mut [f64]) {
        common::write(out, &self.observation[..self.observation_names().len()]);
    }
}

impl Reach {
    /// Updates the error and observation at `poses`; returns the orientation and gaze
    /// angles (rad).
    fn measure(&mut self, poses: &crate::model::LinkPoses) -> (f64, f64) {
        let hand = poses.get(self.hand);
        let to_target = self.target - hand.translation.vector;
        self.error = to_target.norm();
        let rotation =
            self.goal.hand_orientation.map_or(Vector3::zeros(), |r| (r * hand.rotation.inverse()).scaled_axis());
        let gaze = self.gaze.map_or(0.0, |g| common::gaze_angle(poses, g, &self.target));
        let o = &mut self.observation;
        o[..3].copy_from_slice(self.target.as_slice());
        o[3..6].copy_from_slice(to_target.as_slice());
        o[6] = gaze;
        o[7..10].copy_from_slice(rotation.as_slice());
        (rotation.norm(), gaze)
    }
}
