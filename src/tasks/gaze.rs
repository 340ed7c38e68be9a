//! `gaze`: keep looking at a target that moves on a seeded smooth path.

use super::common::{self, Start, TARGET_RGBA, marker, non_negative, positive, range};
use super::{Outcome, Task, TaskRng, TaskView, Workspace};
use crate::error::Result;
use crate::model::{LinkId, RobotModel};
use crate::scene::Goal;
use crate::sim::Sim;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Settings of the gaze task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GazeConfig {
    /// RMS gaze angle over the scored part of the episode for success (rad). Default 0.05.
    pub tolerance: f64,
    /// Time before scoring starts, for the first saccade (s). Default 1.
    pub settle_time: f64,
    /// Episode length (s). Default 4.
    pub time_limit: f64,
    /// Distance of the path's centre ahead of the eyes, [min, max] (m). Default [0.8, 1.2].
    pub distance: [f64; 2],
    /// Lateral (y) offset of the path's centre, [min, max] (m). Default [−0.3, 0.3].
    pub lateral: [f64; 2],
    /// Height of the path's centre, [min, max] (m). Default [0.9, 1.6].
    pub height: [f64; 2],
    /// Amplitude of the sinusoids along y and z, [min, max] (m). Default [0.1, 0.25].
    pub amplitude: [f64; 2],
    /// Frequency of the sinusoids, [min, max] (Hz). Default [0.1, 0.25].
    pub frequency: [f64; 2],
    /// Uniform noise on the start posture of torso and arm joints (rad). Default 0.1.
    pub start_noise: f64,
}

impl Default for GazeConfig {
    fn default() -> Self {
        Self {
            tolerance: 0.05,
            settle_time: 1.0,
            time_limit: 4.0,
            distance: [0.8, 1.2],
            lateral: [-0.3, 0.3],
            height: [0.9, 1.6],
            amplitude: [0.1, 0.25],
            frequency: [0.1, 0.25],
            start_noise: 0.1,
        }
    }
}

/// Gaze: the target moves on p(t) = c + (0, a_y sin(2π f_y t + φ_y), a_z sin(2π f_z t + φ_z))
/// with a seeded centre c ahead of the eyes, amplitudes, frequencies and phases. The
/// gaze frame's line of sight (+x) must follow it.
///
/// Rewards: `gaze` = −angle between the line of sight and the target (rad),
/// `control_effort` = −0.001 Σ q̇ᵢ². Success: the RMS of that angle from `settle_time` to
/// the end is at most `tolerance`; the episode always runs to its time limit
/// (`Truncated`). Error: the RMS angle since `settle_time` (rad). Goal: gaze point = p(t) (no hand target). Observation: target (m),
/// gaze angle (rad).
#[derive(Debug, Clone)]
pub struct GazeTask {
    config: GazeConfig,
    gaze: LinkId,
    start: Start,
    centre: Vector3<f64>,
    amplitude: [f64; 2],
    omega: [f64; 2],
    phase: [f64; 2],
    goal: Goal,
    angle: f64,
    rms: common::Rms,
    /// Where the table stands for this robot.
    workspace: Workspace,
}

impl GazeTask {
    /// A gaze task for a model with a `gaze` frame.
    pub fn new(model: &RobotModel, config: GazeConfig) -> Result<Self> {
        common::validate(
            "gaze",
            &[
                ("tolerance", positive(config.tolerance), "an angle > 0 rad"),
                ("settle_time", non_negative(config.settle_time), "a time ≥ 0 s"),
                ("time_limit", positive(config.time_limit) && config.time_limit > config.settle_time, "> settle_time"),
                ("distance", range(config.distance) && config.distance[0] > 0.0, "an ordered range > 0 m"),
                ("lateral", range(config.lateral), "an ordered range (m)"),
                ("height", range(config.height), "an ordered range (m)"),
                ("amplitude", range(config.amplitude), "an ordered range (m)"),
                ("frequency", range(config.frequency) && config.frequency[0] >= 0.0, "an ordered range ≥ 0 Hz"),
                ("start_noise", non_negative(config.start_noise), "an angle ≥ 0 rad"),
            ],
            &config,
        )?;
        Ok(Self {
            gaze: model.link_id(model.gaze_frame("task 'gaze'")?)?,
            start: Start::home(model),
            config,
            centre: Vector3::zeros(),
            amplitude: [0.0; 2],
            omega: [0.0; 2],
            phase: [0.0; 2],
            goal: Goal::default(),
            angle: f64::NAN,
            rms: common::Rms::default(),
            workspace: Workspace::of(model)?,
        })
    }

    /// The target at time t (m).
    pub fn target_at(&self, t: f64) -> Vector3<f64> {
        let s = |i: usize| self.amplitude[i] * (self.omega[i] * t + self.phase[i]).sin();
        self.centre + Vector3::new(0.0, s(0), s(1))
    }

    fn target(&self) -> Vector3<f64> {
        self.goal.gaze_point.unwrap_or(self.centre)
    }
}

impl Task for GazeTask {
    fn name(&self) -> &'static str {
        "gaze"
    }

    fn description(&self) -> &'static str {
        "follow a moving target with the eyes: RMS gaze angle ≤ 0.05 rad after 1 s"
    }

    fn params(&self) -> Vec<(String, String)> {
        common::params_of(&self.config)
    }

    fn time_limit(&self) -> f64 {
        self.config.time_limit
    }

    fn reward_terms(&self) -> &'static [&'static str] {
        &["gaze", "control_effort"]
    }

    fn observation_names(&self) -> &'static [&'static str] {
        &["target_x_m", "target_y_m", "target_z_m", "gaze_angle_rad"]
    }

    fn reset(&mut self, rng: &mut TaskRng, sim: &mut Sim, q0: &mut [f64]) -> Result<()> {
        let model = sim.model().clone();
        self.start.draw(rng, &model, self.config.start_noise, q0)?;
        let c = &self.config;
        let eye = model.frame_pose(q0, self.gaze)?.translation.vector;
        self.centre = Vector3::new(
            eye.x + common::uniform(rng, c.distance),
            common::uniform(rng, c.lateral),
            common::uniform(rng, c.height),
        );
        for i in 0..2 {
            self.amplitude[i] = common::uniform(rng, c.amplitude);
            self.omega[i] = std::f64::consts::TAU * common::uniform(rng, c.frequency);
            self.phase[i] = common::uniform(rng, [0.0, std::f64::consts::TAU]);
        }
        self.goal = Goal { gaze_point: Some(self.target_at(0.0)), ..Goal::default() };
        self.angle = common::gaze_angle(&model.link_poses(q0)?, self.gaze, &self.target());
        self.rms = common::Rms::default();
        common::standard_scene(sim, &self.workspace)?;
        sim.add_object(marker("target", self.target(), 0.03, TARGET_RGBA))
    }

    fn update(&mut self, time: f64, sim: &mut Sim) -> Result<()> {
        let p = self.target_at(time);
        self.goal.gaze_point = Some(p);
        sim.set_object_pose("target", nalgebra::Isometry3::translation(p.x, p.y, p.z))
    }

    fn goal(&self) -> &Goal {
        &self.goal
    }

    fn evaluate(&mut self, view: &TaskView, rewards: &mut [f64]) -> Outcome {
        // Scored against where the target is at the end of the step.
        let target = self.target_at(view.time);
        self.angle = common::gaze_angle(view.poses, self.gaze, &target);
        self.rms.add(view.time, self.config.settle_time, self.angle);
        common::write(rewards, &[-self.angle, common::effort(0.001, view.command)]);
        common::reach_outcome(false, view.time, self.config.time_limit)
    }

    /// The RMS gaze angle since `settle_time` (rad); before that, the current angle.
    fn error(&self) -> f64 {
        self.rms.value().unwrap_or(self.angle)
    }

    fn error_unit(&self) -> &'static str {
        "rad"
    }

    fn success(&self) -> bool {
        self.rms.value().is_some_and(|r| r <= self.config.tolerance)
    }

    fn observe(&self, out: &mut [f64]) {
        let t = self.target();
        common::write(out, &[t.x, t.y, t.z, self.angle]);
    }
}
