//! The one episode loop. Every front end — `run`, `eval`, the gym's [`TaskEnv`] and
//! [`VecEnv`], `replay` — drives an [`Engine`], so Ctrl-C, limit logging, the episode
//! summary and the recording header behave the same from each of them.
//!
//! One control step, in this order (as dm_control's `Environment`):
//! 1. a requested stop ([`request_stop`]) ends the episode with [`Error::Interrupted`];
//! 2. the task moves its goal and scene ([`Task::update`]);
//! 3. the [`CommandSource`] writes the joint-velocity command (a controller, a gym
//!    action, a recording's commands);
//! 4. the simulator applies it for one control period (`substeps` physics steps) —
//!    unless it would make a joint's command chatter beyond [`MAX_CHATTER_PER_S`]
//!    ([`SimConfig::chatter_stop`]): then it is taken back and the episode ends in a
//!    protective stop, a failure, where it stands;
//! 5. the robot state is read back and forward kinematics run;
//! 6. the task evaluates once: reward terms and whether it ended (terminated before
//!    truncated, so a failure on the last step is not read as a time-out);
//! 7. the metrics are tallied and the [`Observer`] sees the step (the MCAP recorder,
//!    the live view, a replay's comparison).
//!
//! [`TaskEnv`]: crate::gym::TaskEnv
//! [`VecEnv`]: crate::gym::VecEnv

pub mod compat;
mod header;
mod metrics;
mod observer;
mod recorder;
pub mod replay;
mod source;

pub use crate::stop::{request_stop, stop_generation, stopped_since};
pub use header::episode_header;
pub use metrics::{CHATTER_STEP, EpisodeMetrics, MAX_CHATTER_PER_S};
pub use observer::{LimitHit, Observer, ResetEvent, StepEvent};
pub use recorder::Recorder;
pub use source::{CommandSource, describe_controller};

use crate::controllers::{ControlInput, ControlReport, ControlStatus};
use crate::error::{Error, Result};
use crate::model::{LinkPoses, RobotModel};
use crate::record::StepFrame;
use crate::sim::{Sim, SimConfig};
use crate::tasks::{Outcome, ResetOptions, Task, TaskRng, TaskView};
use metrics::Tally;
use rand::SeedableRng;
use std::path::Path;

/// The header key of an episode's reset options ([`ResetOptions`] as JSON), present
/// only when some were given.
pub const RESET_OPTIONS_KEY: &str = "reset_options";

/// What one control step did: the one record of a step that every front end passes on
/// (`Copy`, allocation-free). The gym's [`Env::step_into`](crate::gym::Env::step_into)
/// returns it, its [`Info`](crate::gym::Info) wraps it, and Python's `info` dict and the
/// vector env's arrays are built from its serialised fields, so a field added here
/// reaches Python with no other edit. `outcome` and `reward` are not serialised: they are
/// the step's `terminated`, `truncated` and `reward`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct StepInfo {
    /// How the episode stands after the step.
    #[serde(skip)]
    pub outcome: Outcome,
    /// Sum of the task's reward terms for the step.
    #[serde(skip)]
    pub reward: f64,
    /// Whether the episode so far counts as a success ([`Task::success`]).
    pub success: bool,
    /// Command entries the source clipped into its range at this step (a gym action's
    /// entries clipped into [−1, 1]; 0 for a controller or a recording).
    pub clipped: usize,
    /// Whether the acceleration limits changed this step's command
    /// ([`SimConfig::acceleration_limits`]).
    pub acceleration_limited: bool,
    /// Whether the step was the chatter stop ([`SimConfig::chatter_stop`]): its command
    /// was refused and the episode ended a failure with reward 0.
    pub chatter_stop: bool,
    /// Simulated time after the step (s).
    pub time_s: f64,
    /// The executing controller's status (`None` when the command came straight from
    /// an action or a recording).
    pub status: Option<ControlStatus>,
}

impl StepInfo {
    /// The record of a reset, and of an env not stepped yet: nothing happened at time 0.
    pub const RESET: Self = Self {
        outcome: Outcome::Running,
        reward: 0.0,
        success: false,
        clipped: 0,
        acceleration_limited: false,
        chatter_stop: false,
        time_s: 0.0,
        status: None,
    };

    /// Whether the task reached a terminal state (Gymnasium's `terminated`).
    pub fn terminated(&self) -> bool {
        matches!(self.outcome, Outcome::Terminated { .. })
    }

    /// Whether the time limit ran out (Gymnasium's `truncated`).
    pub fn truncated(&self) -> bool {
        self.outcome == Outcome::Truncated
    }
}

/// A robot, a task and the simulator, with the buffers of one episode: the loop every
/// front end drives (see the [module docs](self) for the order of a step).
pub struct Engine {
    model: RobotModel,
    sim: Sim,
    task: Box<dyn Task>,
    q: Vec<f64>,
    qd: Vec<f64>,
    command: Vec<f64>,
    poses: LinkPoses,
    rewards: Vec<f64>,
    max_steps: usize,
    tally: Tally,
    outcome: Outcome,
    running: bool,
    seed: u64,
    /// The stop generation when the episode started ([`stop_generation`]).
    stop_generation: u64,
}

impl Engine {
    /// An engine for `task` on `model`, simulated with `config` (checked here, and the
    /// robot profile's own controller parameters with it).
    pub fn new(model: &RobotModel, task: Box<dyn Task>, config: SimConfig) -> Result<Self> {
        crate::controllers::check_robot_params(model)?;
        let sim = Sim::new(model, config)?;
        let n = model.dof();
        let dt = sim.config().control_dt();
        Ok(Self {
            // The time limit is the engine's too, so no task can run forever.
            max_steps: (task.time_limit() / dt - 1e-9).ceil().max(1.0) as usize,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            command: vec![0.0; n],
            poses: model.new_link_poses(),
            rewards: vec![0.0; task.reward_terms().len()],
            tally: Tally::new(model, dt),
            outcome: Outcome::Running,
            running: false,
            seed: 0,
            stop_generation: stop_generation(),
            model: model.clone(),
            sim,
            task,
        })
    }

    /// Starts an episode: the task draws its scene, goal and start posture from `rng`,
    /// the simulator is reset there, the source forgets its state and the observer sees
    /// the start. `seed` is what `rng` was seeded with and `episode_since_seed` how many
    /// episodes were drawn from it before (both recorded, so replay finds the episode).
    /// An episode still running is ended first ([`Engine::end`]).
    pub fn reset(
        &mut self,
        rng: &mut TaskRng,
        seed: u64,
        episode_since_seed: u64,
        source: &mut (impl CommandSource + ?Sized),
        observer: &mut (impl Observer + ?Sized),
    ) -> Result<()> {
        self.reset_with(rng, seed, episode_since_seed, &ResetOptions::default(), source, observer)
    }

    /// [`Engine::reset`], then `options` replace what they fix of the drawn episode
    /// ([`Task::apply_options`]); the header records them, so replay does the same.
    pub fn reset_with(
        &mut self,
        rng: &mut TaskRng,
        seed: u64,
        episode_since_seed: u64,
        options: &ResetOptions,
        source: &mut (impl CommandSource + ?Sized),
        observer: &mut (impl Observer + ?Sized),
    ) -> Result<()> {
        self.end(source, observer)?;
        source.check()?;
        self.seed = seed;
        self.stop_generation = stop_generation();
        self.task.reset(rng, &mut self.sim, &mut self.q)?;
        self.task.apply_options(options, &mut self.sim, &mut self.q)?;
        self.sim.reset(&self.q)?;
        self.command.fill(0.0);
        source.restart();
        self.sim.observe(&mut self.q, &mut self.qd)?;
        self.model.forward_kinematics(&self.q, &mut self.poses)?;
        self.rewards.fill(0.0);
        self.outcome = Outcome::Running;
        self.tally.reset(&self.poses, self.task.error());
        let mut header = episode_header(&self.sim, self.task.as_ref(), source, seed, episode_since_seed);
        if !options.is_empty()
            && let Ok(json) = serde_json::to_string(options)
        {
            header.insert(RESET_OPTIONS_KEY.into(), json);
        }
        observer.on_reset(&ResetEvent {
            model: &self.model,
            header: &header,
            source: source.source_name(),
            seed,
            task: self.task.name(),
            objects: self.sim.objects(),
            scene_revision: self.sim.scene_revision(),
            q: &self.q,
            qd: &self.qd,
            command: self.sim.command(),
        })?;
        self.running = true;
        Ok(())
    }

    /// One control step (see the [module docs](self)). Fails, ending the episode and
    /// telling the observer why, on a stop request, a simulator or recording error,
    /// or when no episode is running ([`Error::EpisodeOver`]).
    pub fn step(
        &mut self,
        source: &mut (impl CommandSource + ?Sized),
        observer: &mut (impl Observer + ?Sized),
    ) -> Result<StepInfo> {
        if !self.running {
            return Err(Error::EpisodeOver);
        }
        match self.step_running(source, observer) {
            Ok(result) => Ok(result),
            Err(e) => {
                self.running = false;
                // The step's own error is the one to report.
                let _ = observer.on_abort(self.sim.time(), &e);
                Err(e)
            }
        }
    }

    fn step_running(
        &mut self,
        source: &mut (impl CommandSource + ?Sized),
        observer: &mut (impl Observer + ?Sized),
    ) -> Result<StepInfo> {
        if stopped_since(self.stop_generation) {
            return Err(Error::Interrupted { time_s: self.sim.time() });
        }
        self.task.update(self.sim.time(), &mut self.sim)?;
        let input = ControlInput {
            model: &self.model,
            q: &self.q,
            qd: &self.qd,
            command: self.sim.command(),
            acceleration: self.sim.acceleration_limits(),
            poses: &self.poses,
            goal: self.task.goal(),
            dt: self.sim.config().control_dt(),
        };
        let report = source.write_command(&input, &mut self.command);
        self.sim.apply(&self.command)?;
        if self.sim.config().chatter_stop
            && let Some(joint) = self.tally.chatter_beyond_bound(self.sim.command())
        {
            let status = report.map(|r| r.status);
            return self.protective_stop(joint, status, source, observer);
        }
        self.sim.step()?;
        self.sim.observe(&mut self.q, &mut self.qd)?;
        self.model.forward_kinematics(&self.q, &mut self.poses)?;
        let view = TaskView::after_step(&self.model, &self.sim, &self.q, &self.qd, &self.poses);
        let mut outcome = self.task.evaluate(&view, &mut self.rewards);
        let steps = self.tally.steps() + 1;
        if steps >= self.max_steps && !outcome.is_done() {
            outcome = Outcome::Truncated;
        }
        self.outcome = outcome;
        let reward = self.rewards.iter().sum::<f64>();
        self.tally.step(&view, report.as_ref(), reward, self.task.error());
        // A command straight from an action or a recording: the task's error, the
        // command as sent.
        let shown = report.unwrap_or(ControlReport {
            status: ControlStatus::Ok,
            error_norm: self.task.error(),
            manipulability: f64::NAN,
            unclamped_norm: self.command.iter().map(|v| v * v).sum::<f64>().sqrt(),
        });
        let success = self.task.success();
        observer.on_step(&StepEvent {
            model: &self.model,
            step: steps,
            frame: StepFrame {
                time: self.sim.time(),
                q: &self.q,
                qd: &self.qd,
                command: self.sim.command(),
                report: shown,
                reward_names: self.task.reward_terms(),
                rewards: &self.rewards,
                hand_target: self.task.goal().hand_position,
                task_error: self.task.error(),
                contacts: &[],
            },
            sim: &self.sim,
            objects: self.sim.objects(),
            scene_revision: self.sim.scene_revision(),
            limit_hits: self.tally.new_hits(),
            outcome,
        })?;
        if outcome.is_done() {
            self.end(source, observer)?;
        }
        Ok(StepInfo {
            outcome,
            reward,
            success,
            clipped: source.clipped_now(),
            acceleration_limited: self.sim.last_command_limited(),
            chatter_stop: false,
            time_s: self.sim.time(),
            status: report.map(|r| r.status),
        })
    }

    /// The chatter stop ([`SimConfig::chatter_stop`]): the command just applied would
    /// make `joint` chatter, so it is taken back and the episode ends where it stands, a
    /// failure with no reward (every reward term 0) and nothing stepped.
    fn protective_stop(
        &mut self,
        joint: usize,
        status: Option<ControlStatus>,
        source: &mut (impl CommandSource + ?Sized),
        observer: &mut (impl Observer + ?Sized),
    ) -> Result<StepInfo> {
        self.sim.withdraw();
        self.tally.chatter_stop(self.sim.time(), joint);
        self.rewards.fill(0.0);
        let outcome = Outcome::Terminated { success: false };
        self.outcome = outcome;
        self.end(source, observer)?;
        Ok(StepInfo {
            outcome,
            reward: 0.0,
            success: false,
            clipped: source.clipped_now(),
            acceleration_limited: self.sim.last_command_limited(),
            chatter_stop: true,
            time_s: self.sim.time(),
            status,
        })
    }

    /// Ends a running episode where it stands (a caller's reset, close or drop before
    /// the task ended it): the observer gets the summary so far. Does nothing when no
    /// episode runs.
    pub fn end(
        &mut self,
        source: &mut (impl CommandSource + ?Sized),
        observer: &mut (impl Observer + ?Sized),
    ) -> Result<()> {
        if !std::mem::take(&mut self.running) {
            return Ok(());
        }
        let metrics = self.metrics();
        let mut summary = metrics.to_map();
        source.summarise(&mut summary);
        observer.on_end(self.sim.time(), &metrics, &summary)
    }

    /// Runs a whole episode from `seed` (a fresh generator, as `run` and `eval` do)
    /// under `source`, and returns its metrics.
    pub fn run_episode(
        &mut self,
        source: &mut (impl CommandSource + ?Sized),
        seed: u64,
        observer: &mut (impl Observer + ?Sized),
    ) -> Result<EpisodeMetrics> {
        let mut rng = TaskRng::seed_from_u64(seed);
        self.reset(&mut rng, seed, 0, source, observer)?;
        self.run_to_end(source, observer)
    }

    /// Steps until the episode ends (nothing when none runs); its metrics.
    pub fn run_to_end(
        &mut self,
        source: &mut (impl CommandSource + ?Sized),
        observer: &mut (impl Observer + ?Sized),
    ) -> Result<EpisodeMetrics> {
        while self.running {
            self.step(source, observer)?;
        }
        Ok(self.metrics())
    }

    /// The metrics of the episode so far (or of the last one, once it ended).
    pub fn metrics(&self) -> EpisodeMetrics {
        self.tally.metrics(self.seed, self.outcome, self.task.as_ref(), &self.sim)
    }

    /// The robot.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The simulator (read-only: scene, contacts, time).
    pub fn sim(&self) -> &Sim {
        &self.sim
    }

    /// The task.
    pub fn task(&self) -> &dyn Task {
        self.task.as_ref()
    }

    /// Joint positions after the last reset or step (rad or m).
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Joint velocities after the last reset or step (rad/s or m/s).
    pub fn qd(&self) -> &[f64] {
        &self.qd
    }

    /// World poses of every link at [`Engine::q`].
    pub fn poses(&self) -> &LinkPoses {
        &self.poses
    }

    /// Reward terms of the last step, in [`Task::reward_terms`] order (zero after a reset).
    pub fn rewards(&self) -> &[f64] {
        &self.rewards
    }

    /// Control steps taken since the reset.
    pub fn steps(&self) -> usize {
        self.tally.steps()
    }

    /// Control steps after which an episode is truncated: ⌈time limit / control period⌉.
    pub fn max_steps(&self) -> usize {
        self.max_steps
    }

    /// How the episode stands.
    pub fn outcome(&self) -> Outcome {
        self.outcome
    }

    /// Whether an episode is running (false before the first reset and after its end).
    pub fn is_running(&self) -> bool {
        self.running
    }
}

/// Runs one episode of `engine`'s task under `source` from `seed`, recorded to `record`
/// if given, and returns once its file is closed (an error closing it is this call's).
/// The metrics name the file.
pub fn run_episode(
    engine: &mut Engine,
    source: &mut (impl CommandSource + ?Sized),
    seed: u64,
    record: Option<&Path>,
) -> Result<EpisodeMetrics> {
    let mut recorder = record.map(|path| Recorder::to_file(path, None));
    let mut metrics = engine.run_episode(source, seed, &mut recorder)?;
    Recorder::close_slot(&mut recorder)?;
    metrics.file = record.map(Path::to_path_buf);
    Ok(metrics)
}
