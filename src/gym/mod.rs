//! The gym interface: the task episodes behind the API learning code knows from
//! Gymnasium — `reset(seed)`, `step(action)`, `Box` spaces, vector envs, a checker.
//!
//! Buffers: [`Env::reset`] and [`Env::step`] return a fresh `Vec` every call, so no two
//! observations alias. [`Env::reset_into`] and [`Env::step_into`] write into a buffer the
//! caller owns (allocation-free; what [`VecEnv`] uses), so aliasing is impossible there by
//! construction as well.

mod action;
mod action_source;
mod check;
mod lockstep;
mod rollout;
mod space;
mod task_env;
mod vec_env;
mod vec_slot;

pub use action::ActionMode;
pub use check::check_env;
pub use rollout::{Rollout, RolloutPolicy};
pub use space::BoxSpace;
pub use task_env::{EnvConfig, EpisodeStream, TaskEnv, make};
pub use vec_env::{Autoreset, VecEnv, VecStep};

use crate::error::Result;
use crate::picture::RgbImage;
use crate::tasks::{ResetOptions, TaskRng};

/// Names accepted by [`make`]: one env per task.
pub const ENVS: &[&str] = crate::tasks::TASKS;

pub use crate::engine::StepInfo;

/// The information of a reset or a step (Gymnasium's `info` dict): the step's
/// [`StepInfo`] with what only the env knows. Built by [`Info::new`] alone.
#[derive(Debug, Clone, PartialEq)]
pub struct Info {
    /// The seed the env was (re)seeded with at this reset: the caller's, or one drawn
    /// from entropy (below 2⁶³) at the first reset without a seed. `None` when the random
    /// stream simply continued, and on steps.
    pub seed: Option<u64>,
    /// The reward terms by name (after the physics step; all zero at a reset).
    pub reward_terms: Vec<(&'static str, f64)>,
    /// Action entries clipped since the reset.
    pub clipped_total: usize,
    /// What the step did ([`StepInfo::RESET`] at a reset).
    pub step: StepInfo,
}

impl Info {
    /// The info of `env` after a reset that used `seed` (then `step` is
    /// [`StepInfo::RESET`], and the reward terms and `clipped_total` are zero) or after the
    /// step `step` (a step always advances time, so only a reset's record is `RESET`).
    pub fn new(env: &(impl Env + ?Sized), seed: Option<u64>, step: StepInfo) -> Self {
        let (names, values) = env.reward_terms();
        let reset = step == StepInfo::RESET;
        let value = |i: usize| if reset { 0.0 } else { values.get(i).copied().unwrap_or(0.0) };
        Self {
            seed,
            reward_terms: names.iter().enumerate().map(|(i, n)| (*n, value(i))).collect(),
            clipped_total: if reset { 0 } else { env.clipped_total() },
            step,
        }
    }
}

/// The result of [`Env::step`].
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// The observation after the step (a fresh buffer).
    pub obs: Vec<f32>,
    /// Sum of the reward terms.
    pub reward: f64,
    /// Terminal state reached (Gymnasium `terminated`).
    pub terminated: bool,
    /// Time limit (Gymnasium `truncated`).
    pub truncated: bool,
    /// The rest.
    pub info: Info,
}

/// A reinforcement-learning environment (Gymnasium 1.x semantics).
pub trait Env: Send {
    /// Starts an episode, writing the first observation into `obs`. Re-seeds the
    /// episode generator only when given a seed; the first reset without one seeds from
    /// entropy. `options` fix what they name instead of drawing it (a target, a start
    /// posture; Gymnasium's `reset(options=…)`). Returns the seed used when it (re)seeded.
    fn reset_with_into(&mut self, seed: Option<u64>, options: &ResetOptions, obs: &mut [f32]) -> Result<Option<u64>>;
    /// [`Env::reset_with_into`] without options.
    fn reset_into(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<Option<u64>> {
        self.reset_with_into(seed, &ResetOptions::default(), obs)
    }
    /// Applies `action` for one control period and writes the next observation into
    /// `obs`. Fails on a wrong length or a non-finite entry ([`Error::InvalidAction`]),
    /// a closed env ([`Error::Closed`]), or a step after the episode ended without a
    /// reset ([`Error::EpisodeOver`]).
    ///
    /// [`Error::InvalidAction`]: crate::Error::InvalidAction
    /// [`Error::Closed`]: crate::Error::Closed
    /// [`Error::EpisodeOver`]: crate::Error::EpisodeOver
    fn step_into(&mut self, action: &[f32], obs: &mut [f32]) -> Result<StepInfo>;
    /// The observation space.
    fn observation_space(&self) -> &BoxSpace;
    /// The action space.
    fn action_space(&self) -> &BoxSpace;
    /// What each observation entry is, with its unit (`q.r_elbow_rad`, `target_x_m`, …).
    fn observation_names(&self) -> &[String];
    /// Reward term names and their values at the last step.
    fn reward_terms(&self) -> (&[&'static str], &[f64]);
    /// Action entries clipped since the last reset.
    fn clipped_total(&self) -> usize;
    /// Steps after which an episode is truncated (Gymnasium's `max_episode_steps`):
    /// ⌈time limit / control period⌉.
    fn max_episode_steps(&self) -> usize;
    /// The episode generator's state (equal states draw equal episodes).
    fn rng(&self) -> &TaskRng;
    /// The current state as an RGB picture (Gymnasium's `render()` with
    /// `render_mode="rgb_array"`): the robot and the scene from the front, the right
    /// side and above, as `reachlab snapshot` draws them.
    fn render(&self) -> Result<RgbImage>;
    /// Finishes any recording and releases the env; later resets and steps fail. Safe to
    /// call twice.
    fn close(&mut self) -> Result<()>;

    /// [`Env::reset_into`] into a fresh buffer, with the info.
    fn reset(&mut self, seed: Option<u64>) -> Result<(Vec<f32>, Info)> {
        self.reset_with(seed, &ResetOptions::default())
    }

    /// [`Env::reset_with_into`] into a fresh buffer, with the info.
    fn reset_with(&mut self, seed: Option<u64>, options: &ResetOptions) -> Result<(Vec<f32>, Info)> {
        let mut obs = vec![0.0; self.observation_space().dim()];
        let used = self.reset_with_into(seed, options, &mut obs)?;
        Ok((obs, Info::new(self, used, StepInfo::RESET)))
    }

    /// [`Env::step_into`] into a fresh buffer, with the info.
    fn step(&mut self, action: &[f32]) -> Result<Step> {
        let mut obs = vec![0.0; self.observation_space().dim()];
        let out = self.step_into(action, &mut obs)?;
        let info = Info::new(self, None, out);
        Ok(Step { obs, reward: out.reward, terminated: out.terminated(), truncated: out.truncated(), info })
    }
}
