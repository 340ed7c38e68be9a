//! One task as a gym environment: the engine driven by actions.

use super::action_source::ActionSource;
use super::{ActionMode, BoxSpace, Env, StepInfo};
use crate::controllers::make_controller;
use crate::engine::{Engine, Recorder};
use crate::error::{Error, Result};
use crate::model::{JointKind, RobotChoice, RobotModel};
use crate::picture::{self, RgbImage};
use crate::record::RecordingFormat;
use crate::sim::SimConfig;
use crate::tasks::{ResetOptions, Task, TaskRng, make_task};
use rand::{RngExt, SeedableRng};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// How far past a joint limit the observation space reaches (rad or m): the hard stops
/// keep joints on their limits (seen: 2.4e-8 past under random actions).
const POSITION_MARGIN: f64 = 1e-3;
/// The observation space's joint speeds, as a multiple of each joint's velocity limit:
/// commands stay within 1×, contacts kick joints faster (seen: 1.8× under random
/// actions in every task and action mode).
const VELOCITY_MARGIN: f64 = 3.0;

/// Size of [`Env::render`]'s picture (pixels): three 320 × 320 views side by side.
pub const RENDER_SIZE: (u32, u32) = (960, 320);

/// How a [`TaskEnv`] runs.
#[derive(Debug, Clone, PartialEq)]
pub struct EnvConfig {
    /// Physics settings (the control period is `dt × substeps`, 0.02 s by default):
    /// [`SimConfig::default`] but without the chatter stop
    /// ([`SimConfig::chatter_stop`]). A stop ends an episode early, and a policy whose
    /// rewards are negative (a distance) learns to seek it, so actions are executed
    /// however they chatter, and the chatter is measured as `run` measures it
    /// ([`EpisodeMetrics::chatter_per_s`](crate::engine::EpisodeMetrics::chatter_per_s)
    /// of [`TaskEnv::engine`]); set it to train against the stop.
    pub sim: SimConfig,
    /// What an action means.
    pub action: ActionMode,
    /// Record every episode to `DIR/TASK_MODE_epK.mcap` (the same recorder and channels
    /// as `run`; a [`VecEnv`](super::VecEnv) gives env i the folder `DIR/envI`).
    pub record: Option<PathBuf>,
    /// The recordings' format: Foxglove's MCAP (default) or a ROS 2 bag per episode
    /// (`DIR/TASK_MODE_epK/`).
    pub record_format: RecordingFormat,
    /// The robot [`make`] builds the env on (default the humanoid), as `--robot` takes
    /// it: `RobotChoice::named("panda")`, a URDF or a robot profile.
    pub robot: RobotChoice,
    /// Parameters of the controller the action mode runs (`hand_velocity`, `residual`),
    /// by name, each value JSON text as `--param` takes it (`"0.08"`, `"true"`),
    /// set through [`Controller::set_params`](crate::controllers::Controller::set_params)
    /// and kept in the recording's header. Given to a mode that runs no controller, an
    /// error.
    pub controller_params: BTreeMap<String, String>,
}

impl Default for EnvConfig {
    fn default() -> Self {
        Self {
            sim: SimConfig { chatter_stop: false, ..SimConfig::default() },
            action: ActionMode::default(),
            record: None,
            record_format: RecordingFormat::default(),
            robot: RobotChoice::default(),
            controller_params: BTreeMap::new(),
        }
    }
}

/// Where an env's stream of episodes stands ([`TaskEnv::stream`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct EpisodeStream {
    /// The seed of the last seeding reset (`None` before the first reset).
    pub seed: Option<u64>,
    /// Episodes drawn since that seed, minus one.
    pub episode: u64,
    /// The episode generator's position in its ChaCha8 stream (32-bit words).
    pub word_pos: u128,
}

/// A task as an environment.
///
/// Observation (float32, in this order; [`Env::observation_names`] names each entry):
/// q (n, rad or m for a prismatic joint), q̇ (n, rad/s or m/s), hand position (3, m, world), hand orientation (4, unit
/// quaternion x, y, z, w), then the task's own entries ([`Task::observation_names`]: target
/// offsets, gaze angle, obstacle distances, contact force, … as the task provides). Bounds:
/// q within each joint's limits (+1 mrad), q̇ within 3× its velocity limit (contacts
/// kick joints past the commanded speed), the quaternion in [−1, 1], the rest ±∞. Reward: the sum of the task's terms after the
/// physics step; `terminated` when the task ends (success or failure), `truncated` at
/// the task's time limit. Each step is one [`Engine::step`] with the action as its
/// command source, so an env's episodes are recorded, summarised and stopped exactly as
/// `run`'s.
pub struct TaskEnv {
    engine: Engine,
    source: ActionSource,
    recorder: Option<Recorder<'static>>,
    observation_space: BoxSpace,
    action_space: BoxSpace,
    observation_names: Vec<String>,
    rng: TaskRng,
    /// The seed given last (or drawn from entropy), and episodes drawn since.
    seed: Option<u64>,
    episode: u64,
    task_obs: Vec<f64>,
    closed: bool,
}

/// Builds the env for a registered task name ([`super::ENVS`]) on the robot of
/// [`EnvConfig::robot`] (the humanoid by default).
pub fn make(name: &str, config: EnvConfig) -> Result<TaskEnv> {
    let model = config.robot.load()?;
    let task = make_task(name, &model)?;
    TaskEnv::new(model, task, config)
}

impl TaskEnv {
    /// An env for any task on any model (typed constructor: pass a configured task, such
    /// as `Box::new(Reach::new(&model, ReachConfig::pose())?)`).
    pub fn new(model: RobotModel, task: Box<dyn Task>, config: EnvConfig) -> Result<Self> {
        let n = model.dof();
        let controller = match config.action.controller() {
            Some(name) => {
                let mut c = make_controller(name, &model)?;
                c.set_params(&config.controller_params)?;
                Some(c)
            }
            None if !config.controller_params.is_empty() => {
                return Err(Error::InvalidValue {
                    what: "controller parameters".into(),
                    why: format!(
                        "action mode {} runs no controller; give them with hand_velocity or residual",
                        config.action.name()
                    ),
                });
            }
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
        let mut names: Vec<String> = vec![];
        for prefix in ["q", "qd"] {
            names.extend((0..n).filter_map(|i| model.joint(crate::model::JointId(i))).map(|j| {
                let unit = match (prefix, j.kind) {
                    ("q", JointKind::Prismatic) => "m",
                    ("q", _) => "rad",
                    (_, JointKind::Prismatic) => "m_s",
                    _ => "rad_s",
                };
                format!("{prefix}.{}_{unit}", j.name)
            }));
        }
        names
            .extend(["hand_x_m", "hand_y_m", "hand_z_m", "hand_qx", "hand_qy", "hand_qz", "hand_qw"].map(String::from));
        names.extend(task.observation_names().iter().map(|s| s.to_string()));
        let dim = names.len();
        let (mut low, mut high) = (vec![f32::NEG_INFINITY; dim], vec![f32::INFINITY; dim]);
        for (i, lim) in model.limits().enumerate() {
            (low[i], high[i]) = ((lim.lower - POSITION_MARGIN) as f32, (lim.upper + POSITION_MARGIN) as f32);
            let fastest = (VELOCITY_MARGIN * lim.velocity) as f32;
            (low[n + i], high[n + i]) = (-fastest, fastest);
        }
        for i in 2 * n + 3..2 * n + 7 {
            (low[i], high[i]) = (-1.0, 1.0);
        }
        let recorder = config.record.as_ref().map(|dir| {
            Recorder::to_folder(dir, &format!("{}_{}", task.name(), config.action.name()))
                .with_format(config.record_format)
        });
        let act_dim = config.action.dim(n);
        Ok(Self {
            observation_space: BoxSpace::new(low, high)?,
            action_space: BoxSpace::unit(act_dim),
            observation_names: names,
            rng: TaskRng::seed_from_u64(0),
            seed: None,
            episode: 0,
            task_obs: vec![0.0; task.observation_names().len()],
            closed: false,
            source: ActionSource::new(config.action, controller, act_dim),
            recorder,
            engine: Engine::new(&model, task, config.sim)?,
        })
    }

    /// The task.
    pub fn task(&self) -> &dyn Task {
        self.engine.task()
    }

    /// The engine: the simulator (scene, contacts, time), the robot and the episode so far.
    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    /// The action mode.
    pub fn action_mode(&self) -> &ActionMode {
        &self.source.mode
    }

    /// Where the env's stream of episodes stands: an env of the same config given it with
    /// [`TaskEnv::set_stream`] draws the same episodes at its next resets without a seed
    /// (what a pickled Python env carries to its worker).
    pub fn stream(&self) -> EpisodeStream {
        EpisodeStream { seed: self.seed, episode: self.episode, word_pos: self.rng.get_word_pos() }
    }

    /// Continues the stream `stream` of another env of the same config (see
    /// [`TaskEnv::stream`]). Ends the episode running, if any.
    pub fn set_stream(&mut self, stream: EpisodeStream) -> Result<()> {
        self.engine.end(&mut self.source, &mut self.recorder)?;
        self.rng = TaskRng::seed_from_u64(stream.seed.unwrap_or(0));
        self.rng.set_word_pos(stream.word_pos);
        (self.seed, self.episode) = (stream.seed, stream.episode);
        Ok(())
    }

    fn check_open(&self, obs: &[f32]) -> Result<()> {
        if self.closed {
            return Err(Error::Closed);
        }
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
        let e = &self.engine;
        let hand = e.poses().get(e.model().roles().hand);
        let (t, r) = (hand.translation.vector, hand.rotation.coords);
        e.task().observe(&mut self.task_obs);
        let values = e.q().iter().chain(e.qd()).chain(t.as_slice()).chain(r.as_slice()).chain(&self.task_obs);
        for (o, v) in obs.iter_mut().zip(values) {
            *o = *v as f32;
        }
    }
}

/// Dropping an env mid-episode still finishes its recording (with the summary so far).
impl Drop for TaskEnv {
    fn drop(&mut self) {
        let _ = self.engine.end(&mut self.source, &mut self.recorder);
    }
}

impl Env for TaskEnv {
    fn reset_with_into(&mut self, seed: Option<u64>, options: &ResetOptions, obs: &mut [f32]) -> Result<Option<u64>> {
        self.check_open(obs)?;
        self.engine.end(&mut self.source, &mut self.recorder)?;
        let used = match (seed, self.seed) {
            (Some(s), _) => Some(s),
            // Below 2⁶³, so that it fits a signed 64-bit integer (NumPy's int64, which
            // Gymnasium's vector envs batch an int `info["seed"]` into).
            (None, None) => Some(rand::rng().random::<u64>() >> 1),
            (None, Some(_)) => None,
        };
        if let Some(s) = used {
            self.rng = TaskRng::seed_from_u64(s);
            self.seed = Some(s);
            self.episode = 0;
        } else {
            self.episode += 1;
        }
        let seed = self.seed.unwrap_or(0);
        self.engine.reset_with(&mut self.rng, seed, self.episode, options, &mut self.source, &mut self.recorder)?;
        self.write_obs(obs);
        Ok(used)
    }

    fn step_into(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepInfo> {
        self.check_open(obs)?;
        if !self.engine.is_running() {
            return Err(Error::EpisodeOver);
        }
        self.source.set(action)?;
        let step = self.engine.step(&mut self.source, &mut self.recorder)?;
        self.write_obs(obs);
        Ok(step)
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
        (self.engine.task().reward_terms(), self.engine.rewards())
    }

    fn clipped_total(&self) -> usize {
        self.source.clipped_total
    }

    fn max_episode_steps(&self) -> usize {
        self.engine.max_steps()
    }

    fn rng(&self) -> &TaskRng {
        &self.rng
    }

    fn render(&self) -> Result<RgbImage> {
        let e = &self.engine;
        picture::render(e.model(), e.q(), e.sim().objects(), RENDER_SIZE)
    }

    fn close(&mut self) -> Result<()> {
        if !self.closed {
            self.closed = true;
            self.engine.end(&mut self.source, &mut self.recorder)?;
            // The last episode's file is closing on its own thread: wait for it.
            Recorder::close_slot(&mut self.recorder)?;
        }
        Ok(())
    }
}
