//! What [`VecEnv::rollout`](super::VecEnv::rollout) and
//! [`VecEnv::finish_episodes`](super::VecEnv::finish_episodes) collect: many steps of
//! every env, each env's steps back to back on one thread with the actions of a per-env
//! policy, so no env waits for another between steps.

use super::StepInfo;

/// A per-env policy for [`VecEnv::rollout`](super::VecEnv::rollout) and
/// [`VecEnv::finish_episodes`](super::VecEnv::finish_episodes): `policy(env, t, obs,
/// action)` writes env `env`'s action for its step `t` into `action` from `obs`, the
/// env's observation before that step. Any closure of that shape that owns what it uses
/// (`'static`: move clones or `Arc`s in) and can be shared between threads is one.
pub trait RolloutPolicy: Fn(usize, usize, &[f32], &mut [f32]) + Send + Sync + 'static {}

impl<F: Fn(usize, usize, &[f32], &mut [f32]) + Send + Sync + 'static> RolloutPolicy for F {}

/// The steps of one or more envs: observations, actions and outcomes, env-major (entry
/// `i × T + t` is env i's step t, T being the steps per env).
#[derive(Debug, Default)]
pub(super) struct Trace {
    obs: Vec<f32>,
    actions: Vec<f32>,
    outcomes: Vec<StepInfo>,
    final_obs: Vec<f32>,
    has_final: Vec<bool>,
    /// Per env, the steps it took (T, or fewer where its episode ended first).
    lengths: Vec<usize>,
    obs_dim: usize,
    act_dim: usize,
}

impl Trace {
    /// Room for `envs` × `steps` steps, keeping the buffers when they are large enough.
    pub fn resize(&mut self, envs: usize, steps: usize, obs_dim: usize, act_dim: usize) {
        let rows = envs * steps;
        (self.obs_dim, self.act_dim) = (obs_dim, act_dim);
        self.lengths.clear();
        self.lengths.resize(envs, 0);
        self.obs.resize(rows * obs_dim, 0.0);
        self.actions.resize(rows * act_dim, 0.0);
        self.outcomes.resize(rows, StepInfo::RESET);
        self.final_obs.resize(rows * obs_dim, 0.0);
        self.has_final.resize(rows, false);
    }

    /// Writes step `row`: the action taken, then the observation, outcome and (where
    /// `final_obs` is given) the final observation of the episode that ended at it.
    pub fn set(&mut self, row: usize, action: &[f32], obs: &[f32], outcome: StepInfo, final_obs: Option<&[f32]>) {
        let (o, a) = (row * self.obs_dim, row * self.act_dim);
        self.actions[a..a + self.act_dim].copy_from_slice(action);
        self.obs[o..o + self.obs_dim].copy_from_slice(obs);
        self.outcomes[row] = outcome;
        self.has_final[row] = final_obs.is_some();
        if let Some(f) = final_obs {
            self.final_obs[o..o + self.obs_dim].copy_from_slice(f);
        }
    }

    /// Sets how many steps env `env` took.
    pub fn set_length(&mut self, env: usize, steps: usize) {
        self.lengths[env] = steps;
    }

    /// Copies a one-env trace of T steps in as env `env` (rows env × T on); does nothing
    /// if that does not fit.
    pub fn copy_in(&mut self, env: usize, other: &Trace) {
        let rows = other.outcomes.len();
        let row = env * rows;
        if env >= self.lengths.len() || row + rows > self.outcomes.len() || other.obs_dim != self.obs_dim {
            return;
        }
        self.lengths[env] = other.lengths.first().copied().unwrap_or(0);
        let (o, a) = (row * self.obs_dim, row * self.act_dim);
        self.obs[o..o + other.obs.len()].copy_from_slice(&other.obs);
        self.actions[a..a + other.actions.len()].copy_from_slice(&other.actions);
        self.outcomes[row..row + rows].copy_from_slice(&other.outcomes);
        self.final_obs[o..o + other.final_obs.len()].copy_from_slice(&other.final_obs);
        self.has_final[row..row + rows].copy_from_slice(&other.has_final);
    }

    /// Views of the buffers, `steps` per env.
    pub fn view(&self, steps: usize) -> Rollout<'_> {
        Rollout {
            steps,
            lengths: &self.lengths,
            obs: &self.obs,
            actions: &self.actions,
            outcomes: &self.outcomes,
            final_obs: &self.final_obs,
            has_final: &self.has_final,
        }
    }
}

/// T steps of each of N envs, env-major: row `i × T + t` is env i's step t. Views into
/// the vector env's buffers, valid until its next call.
#[derive(Debug)]
pub struct Rollout<'a> {
    /// Steps per env (T): the rows each env has.
    pub steps: usize,
    /// Per env, the steps it took: T, or fewer where
    /// [`VecEnv::finish_episodes`](super::VecEnv::finish_episodes) stopped it at the end
    /// of its episode (its later rows are stale).
    pub lengths: &'a [usize],
    /// The observation after each step, `[N × T × obs_dim]`.
    pub obs: &'a [f32],
    /// The action the policy wrote for each step, `[N × T × act_dim]` (before the env
    /// clipped it into [−1, 1]).
    pub actions: &'a [f32],
    /// Reward, flags, success, clipping, time and controller status of each step,
    /// `[N × T]`.
    pub outcomes: &'a [StepInfo],
    /// `SameStep` only: where `has_final` is set, the last observation of the episode
    /// that ended at that step (`obs` holds the next episode's first); other rows are
    /// stale.
    pub final_obs: &'a [f32],
    /// Whether env i's episode ended at step t and it was reset in the same step
    /// (`SameStep`), `[N × T]`.
    pub has_final: &'a [bool],
}
