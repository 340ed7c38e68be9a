//! One task as a gym environment.

use super::{ActionMode, BoxSpace, Env, StepOutcome};
use crate::controllers::{ControlInput, ControlReport, ControlStatus, Controller, clamp_to_limits, make_controller};
use crate::env::{Sim, SimConfig};
use crate::episode::episode_header;
use crate::error::{Error, Result};
use crate::model::{LinkId, LinkPoses, RobotModel};
use crate::record::{BackgroundRecorder, StepFrame};
use crate::tasks::{Outcome, Task, TaskRng, TaskView, make_task};
use rand::{RngExt, SeedableRng};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// How a [`TaskEnv`] runs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EnvConfig {
    /// Physics settings (the control period is `dt × substeps`, 0.02 s by default).
    pub sim: SimConfig,
    /// What an action means.
    pub action: ActionMode,
    /// Record every episode to `DIR/TASK_MODE_epK.mcap` (the same recorder and channels
    /// as `run`; a [`VecEnv`](super::VecEnv) gives env i the folder `DIR/envI`).
    pub record: Option<PathBuf>,
}

/// A task as an environment for the humanoid.
///
/// Observation (float32, in this order; [`Env::observation_names`] names each entry):
/// q (n, rad), q̇ (n, rad/s), hand position (3, m, world), hand orientation (4, unit
/// quaternion x, y, z, w), then the task's own entries ([`Task::observation_names`]: target
/// offsets, gaze angle, obstacle distances, contact force, … as the task provides). Bounds
/// are ±∞ except the quaternion's [−1, 1]. Reward: the sum of the task's terms after the
/// physics step; `terminated` when the task ends (success or failure), `truncated` at
/// the task's time limit.
pub struct TaskEnv {
    model: RobotModel,
    sim: Sim,
    task: Box<dyn Task>,
    mode: ActionMode,
    controller: Option<Box<dyn Controller>>,
    hand: LinkId,
    observation_space: BoxSpace,
    action_space: BoxSpace,
    observation_names: Vec<String>,
    rng: TaskRng,
    /// The seed given last (or drawn from entropy), and episodes drawn since.
    seed: Option<u64>,
    episode: u64,
    q: Vec<f64>,
    qd: Vec<f64>,
    command: Vec<f64>,
    clipped_action: Vec<f64>,
    poses: LinkPoses,
    rewards: Vec<f64>,
    task_obs: Vec<f64>,
    steps: usize,
    max_steps: usize,
    clipped_total: usize,
    /// Whether the episode is running (false before the first reset and after the end).
    running: bool,
    closed: bool,
    record: Option<PathBuf>,
    recorder: Option<BackgroundRecorder>,
    episodes_recorded: u64,
    scene_recorded: u64,
}

/// Builds the env for a registered task name ([`super::ENVS`]) on the humanoid.
pub fn make(name: &str, config: EnvConfig) -> Result<TaskEnv> {
    let model = RobotModel::humanoid()?;
    let task = make_task(name, &model)?;
    TaskEnv::new(model, task, config)
}

impl TaskEnv {
    /// An env for any task on any model with a `hand` frame (typed constructor: pass a
    /// configured task, such as `Box::new(Reach::new(&model, ReachConfig::pose())?)`).
    pub fn new(model: RobotModel, task: Box<dyn Task>, config: EnvConfig) -> Result<Self> {
        let n = model.dof();
        let controller = match config.action.controller() {
            Some(name) => Some(make_controller(name, &model)?),
            None => None,
        };
        match &config.action {
            ActionMode::HandVelocity { max_speed: x, .. } | ActionMode::Residual { scale: x, .. }
                if !(x.is_finite() && *x > 0.0) =>
            {
                return Err(Error::InvalidValue {
                    what: format!("{} action scale", config.action.name()),
                    why: format!("{x} is not a finite value > 0"),
                });
            }
            _ => {}
        }
        let sim = Sim::new(&model, config.sim)?;
        let mut names: Vec<String> = vec![];
        for prefix in ["q", "qd"] {
            let unit = if prefix == "q" { "rad" } else { "rad_s" };
            names.extend(model.joint_names().map(|j| format!("{prefix}.{j}_{unit}")));
        }
        names
            .extend(["hand_x_m", "hand_y_m", "hand_z_m", "hand_qx", "hand_qy", "hand_qz", "hand_qw"].map(String::from));
        names.extend(task.observation_names().iter().map(|s| s.to_string()));
        let dim = names.len();
        let (mut low, mut high) = (vec![f32::NEG_INFINITY; dim], vec![f32::INFINITY; dim]);
        for i in 2 * n + 3..2 * n + 7 {
            (low[i], high[i]) = (-1.0, 1.0);
        }
        let dt = sim.config().control_dt();
        Ok(Self {
            hand: model.link_id("hand")?,
            observation_space: BoxSpace::new(low, high)?,
            action_space: BoxSpace::unit(config.action.dim(n)),
            observation_names: names,
            rng: TaskRng::seed_from_u64(0),
            seed: None,
            episode: 0,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            command: vec![0.0; n],
            clipped_action: vec![0.0; config.action.dim(n)],
            poses: model.new_link_poses(),
            rewards: vec![0.0; task.reward_terms().len()],
            task_obs: vec![0.0; task.observation_names().len()],
            steps: 0,
            max_steps: (task.time_limit() / dt - 1e-9).ceil().max(1.0) as usize,
            clipped_total: 0,
            running: false,
            closed: false,
            record: config.record,
            recorder: None,
            episodes_recorded: 0,
            scene_recorded: 0,
            mode: config.action,
            controller,
            task,
            sim,
            model,
        })
    }

    /// The task.
    pub fn task(&self) -> &dyn Task {
        self.task.as_ref()
    }

    /// The simulator (read-only: scene, contacts, time).
    pub fn sim(&self) -> &Sim {
        &self.sim
    }

    /// The action mode.
    pub fn action_mode(&self) -> &ActionMode {
        &self.mode
    }

    fn check_open(&self) -> Result<()> {
        if self.closed {
            return Err(Error::InvalidValue { what: "env".into(), why: "it is closed".into() });
        }
        Ok(())
    }

    fn check_obs(&self, obs: &[f32]) -> Result<()> {
        if obs.len() != self.observation_space.dim() {
            return Err(Error::Dimension {
                what: "observation buffer".into(),
                got: obs.len(),
                expected: self.observation_space.dim(),
            });
        }
        Ok(())
    }

    /// Writes the observation at the current state.
    fn write_obs(&mut self, obs: &mut [f32]) {
        let n = self.model.dof();
        let hand = self.poses.get(self.hand);
        let (t, r) = (hand.translation.vector, hand.rotation.coords);
        self.task.observe(&mut self.task_obs);
        let values = self.q.iter().chain(&self.qd).chain(t.as_slice()).chain(r.as_slice()).chain(&self.task_obs);
        for (o, v) in obs.iter_mut().zip(values) {
            *o = *v as f32;
        }
        debug_assert_eq!(obs.len(), 2 * n + 7 + self.task_obs.len());
    }

    /// Turns the clipped action into the joint command; returns the executing
    /// controller's report (`None` for `joint_velocity`).
    fn command_from_action(&mut self) -> Option<ControlReport> {
        let dt = self.sim.config().control_dt();
        let input = ControlInput {
            model: &self.model,
            q: &self.q,
            qd: &self.qd,
            poses: &self.poses,
            goal: self.task.goal(),
            dt,
        };
        match (&self.mode, self.controller.as_mut()) {
            (ActionMode::HandVelocity { max_speed, .. }, Some(c)) => {
                // The target is the hand itself (no position error), so the command is the
                // feed-forward alone: q̇ = J* v.
                let v = nalgebra::Vector3::from_fn(|i, _| self.clipped_action[i] * max_speed);
                let hand = self.poses.get(self.hand).translation.vector;
                let goal = crate::controllers::Goal {
                    hand_position: Some(hand),
                    hand_velocity: Some(v),
                    ..self.task.goal().clone()
                };
                Some(c.command(&ControlInput { goal: &goal, ..input }, &mut self.command))
            }
            (ActionMode::Residual { scale, .. }, Some(c)) => {
                let report = c.command(&input, &mut self.command);
                for ((cmd, a), lim) in self.command.iter_mut().zip(&self.clipped_action).zip(self.model.limits()) {
                    *cmd += a * scale * lim.velocity;
                }
                clamp_to_limits(&self.model, &self.q, dt, &mut self.command);
                Some(report)
            }
            _ => {
                for ((cmd, a), lim) in self.command.iter_mut().zip(&self.clipped_action).zip(self.model.limits()) {
                    *cmd = a * lim.velocity;
                }
                None
            }
        }
    }

    fn finish_recording(&mut self, success: bool) -> Result<()> {
        if let Some(mut r) = self.recorder.take() {
            let line = if success { "success" } else { "no success" };
            r.log(self.sim.time(), !success, &format!("episode end: {line} after {} steps", self.steps))?;
            let mut summary = BTreeMap::new();
            summary.insert("steps".to_string(), self.steps.to_string());
            summary.insert("success".to_string(), success.to_string());
            summary.insert("final_error".to_string(), self.task.error().to_string());
            summary.insert("clipped_actions".to_string(), self.clipped_total.to_string());
            r.finish(&summary)?;
        }
        Ok(())
    }

    fn start_recording(&mut self) -> Result<()> {
        let Some(dir) = &self.record else { return Ok(()) };
        let path = dir.join(format!("{}_{}_ep{}.mcap", self.task.name(), self.mode.name(), self.episodes_recorded));
        self.episodes_recorded += 1;
        let controller = self.controller.as_deref();
        let mut header = episode_header(&self.sim, self.task.as_ref(), controller, self.seed.unwrap_or(0));
        header.insert("gym.action_mode".into(), self.mode.name().into());
        header.insert("gym.episode_since_seed".into(), self.episode.to_string());
        let name = controller.map_or(self.mode.name(), |c| c.name());
        let mut r = BackgroundRecorder::create(&path, &self.model, name, &header, None)?;
        r.scene(0.0, self.sim.objects())?;
        self.scene_recorded = self.sim.scene_revision();
        r.log(
            0.0,
            false,
            &format!("episode start: task {} actions {} seed {:?}", self.task.name(), self.mode.name(), self.seed),
        )?;
        r.state(0.0, &self.q, &self.qd, self.sim.command())?;
        r.flush()?;
        self.recorder = Some(r);
        Ok(())
    }
}

/// Dropping an env mid-episode still finishes its recording (with the summary so far).
impl Drop for TaskEnv {
    fn drop(&mut self) {
        let success = self.task.success();
        let _ = self.finish_recording(success);
    }
}

impl Env for TaskEnv {
    fn reset_into(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<Option<u64>> {
        self.check_open()?;
        self.check_obs(obs)?;
        // Not steppable until the reset has fully succeeded.
        let was_running = std::mem::replace(&mut self.running, false);
        let success = self.task.success();
        if was_running || self.recorder.is_some() {
            self.finish_recording(success)?;
        }
        let used = match (seed, self.seed) {
            (Some(s), _) => Some(s),
            (None, None) => Some(rand::rng().random::<u64>()),
            (None, Some(_)) => None,
        };
        if let Some(s) = used {
            self.rng = TaskRng::seed_from_u64(s);
            self.seed = Some(s);
            self.episode = 0;
        } else {
            self.episode += 1;
        }
        self.task.reset(&mut self.rng, &mut self.sim, &mut self.q)?;
        self.sim.reset(&self.q)?;
        if let Some(c) = self.controller.as_mut() {
            c.reset();
        }
        self.sim.observe(&mut self.q, &mut self.qd)?;
        self.model.forward_kinematics(&self.q, &mut self.poses)?;
        self.rewards.fill(0.0);
        self.steps = 0;
        self.clipped_total = 0;
        self.running = true;
        self.start_recording()?;
        self.write_obs(obs);
        Ok(used)
    }

    fn step_into(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepOutcome> {
        self.check_open()?;
        self.check_obs(obs)?;
        if !self.running {
            return Err(Error::InvalidValue {
                what: "step".into(),
                why: "the episode has ended (or never started): call reset first".into(),
            });
        }
        let d = self.action_space.dim();
        if action.len() != d {
            return Err(Error::Dimension {
                what: format!("{} action", self.mode.name()),
                got: action.len(),
                expected: d,
            });
        }
        if let Some((i, a)) = action.iter().enumerate().find(|(_, a)| !a.is_finite()) {
            return Err(Error::InvalidValue {
                what: format!("{} action[{i}]", self.mode.name()),
                why: format!("{a} is not finite; actions are in [-1, 1] (larger values are clipped)"),
            });
        }
        let mut clipped = 0;
        for (c, &a) in self.clipped_action.iter_mut().zip(action) {
            clipped += usize::from(a.abs() > 1.0);
            *c = f64::from(a.clamp(-1.0, 1.0));
        }
        self.clipped_total += clipped;
        self.task.update(self.sim.time(), &mut self.sim)?;
        let report = self.command_from_action();
        self.sim.apply(&self.command)?;
        self.sim.step()?;
        self.sim.observe(&mut self.q, &mut self.qd)?;
        self.model.forward_kinematics(&self.q, &mut self.poses)?;
        let view = TaskView::after_step(&self.model, &self.sim, &self.q, &self.qd, &self.poses);
        let mut outcome = self.task.evaluate(&view, &mut self.rewards);
        self.steps += 1;
        if self.steps >= self.max_steps && outcome == Outcome::Running {
            outcome = Outcome::Truncated;
        }
        let success = self.task.success();
        if let Some(r) = self.recorder.as_mut() {
            if self.sim.scene_revision() != self.scene_recorded {
                r.scene(self.sim.time(), self.sim.objects())?;
                self.scene_recorded = self.sim.scene_revision();
            }
            // Actions straight to the joints: the task's error, the command as sent.
            let report = report.unwrap_or(ControlReport {
                status: ControlStatus::Ok,
                error_norm: self.task.error(),
                manipulability: f64::NAN,
                unclamped_norm: self.command.iter().map(|v| v * v).sum::<f64>().sqrt(),
            });
            r.step(&StepFrame {
                time: self.sim.time(),
                q: &self.q,
                qd: &self.qd,
                command: self.sim.command(),
                report: &report,
                reward_names: self.task.reward_terms(),
                rewards: &self.rewards,
                hand_target: self.task.goal().hand_position,
                task_error: self.task.error(),
            })?;
        }
        if outcome.is_done() {
            self.running = false;
            self.finish_recording(success)?;
        }
        self.write_obs(obs);
        Ok(StepOutcome {
            reward: self.rewards.iter().sum(),
            terminated: matches!(outcome, Outcome::Terminated { .. }),
            truncated: outcome == Outcome::Truncated,
            success,
            clipped,
            time_s: self.sim.time(),
            status: report.map(|r| r.status),
        })
    }

    fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }

    fn action_space(&self) -> &BoxSpace {
        &self.action_space
    }

    fn observation_names(&self) -> &[String] {
        &self.observation_names
    }

    fn reward_terms(&self) -> (&[&'static str], &[f64]) {
        (self.task.reward_terms(), &self.rewards)
    }

    fn clipped_total(&self) -> usize {
        self.clipped_total
    }

    fn rng(&self) -> &TaskRng {
        &self.rng
    }

    fn close(&mut self) -> Result<()> {
        if !self.closed {
            self.closed = true;
            self.running = false;
            let success = self.task.success();
            self.finish_recording(success)?;
        }
        Ok(())
    }
}
