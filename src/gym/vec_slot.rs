//! One env of a [`VecEnv`](super::VecEnv) and its own buffers, owned by the thread that
//! steps it in a round.

use super::rollout::{RolloutPolicy, Trace};
use super::{Autoreset, Env, StepInfo};
use crate::error::Result;
use std::sync::Arc;

/// A policy shared by every slot of a rollout.
pub(super) type Policy = Arc<dyn RolloutPolicy>;

/// What a slot does in the next round.
#[derive(Default)]
pub(super) enum Job {
    #[default]
    Idle,
    Step,
    /// Reset with this seed (`None`: the stream goes on).
    Reset(Option<u64>),
    /// This many steps, each with the policy's action; with `true`, fewer where the
    /// episode ends first.
    Rollout(usize, Policy, bool),
}

pub(super) struct Slot<E> {
    /// The env's place in the vector env.
    pub index: usize,
    pub env: E,
    mode: Autoreset,
    pub job: Job,
    pub action: Vec<f32>,
    pub obs: Vec<f32>,
    pub final_obs: Vec<f32>,
    pub outcome: StepInfo,
    pub has_final: bool,
    /// Only reset at the last step (`NextStep`).
    pub reset_only: bool,
    /// Ended its episode at the last step and resets at the next (`NextStep`).
    pending: bool,
    /// The seed of the last reset if it (re)seeded, else `None`.
    pub seed: Option<u64>,
    /// The reward terms of the last step, taken before a `SameStep` reset (zero after a
    /// reset-only step).
    pub terms: Vec<f64>,
    /// Action entries clipped in the episode the last step belongs to.
    pub clipped_total: usize,
    /// The round's result; `None` while the job runs (still `None` after a panic).
    pub result: Option<Result<()>>,
    /// The steps of the last rollout.
    pub trace: Trace,
}

impl<E: Env> Slot<E> {
    /// Env `index` with buffers for its spaces, not yet reset.
    pub fn new(index: usize, env: E, mode: Autoreset) -> Self {
        let (obs_dim, act_dim) = (env.observation_space().dim(), env.action_space().dim());
        let terms = vec![0.0; env.reward_terms().0.len()];
        Self {
            index,
            env,
            mode,
            job: Job::Idle,
            action: vec![0.0; act_dim],
            obs: vec![0.0; obs_dim],
            final_obs: vec![0.0; obs_dim],
            outcome: StepInfo::RESET,
            has_final: false,
            reset_only: false,
            pending: false,
            seed: None,
            terms,
            clipped_total: 0,
            result: None,
            trace: Trace::default(),
        }
    }

    /// Runs the job the caller set, leaving the slot idle.
    pub fn run(&mut self) {
        let job = std::mem::take(&mut self.job);
        self.result = None;
        let result = match job {
            Job::Idle => Ok(()),
            Job::Step => self.step(),
            Job::Reset(seed) => {
                self.pending = false;
                self.env.reset_into(seed, &mut self.obs).map(|used| self.seed = used)
            }
            Job::Rollout(steps, policy, to_episode_end) => self.rollout(steps, &*policy, to_episode_end),
        };
        self.result = Some(result);
    }

    /// Steps the env, or resets it if its episode ended at the last step (`NextStep`).
    fn step(&mut self) -> Result<()> {
        self.has_final = false;
        self.reset_only = self.pending;
        if self.pending {
            self.pending = false;
            self.outcome = StepInfo::RESET;
            self.terms.fill(0.0);
            self.clipped_total = 0;
            return self.env.reset_into(None, &mut self.obs).map(|_| ());
        }
        self.outcome = self.env.step_into(&self.action, &mut self.obs)?;
        self.terms.copy_from_slice(self.env.reward_terms().1);
        self.clipped_total = self.env.clipped_total();
        if self.outcome.terminated() || self.outcome.truncated() {
            match self.mode {
                Autoreset::NextStep => self.pending = true,
                Autoreset::Disabled => {}
                Autoreset::SameStep => {
                    self.final_obs.copy_from_slice(&self.obs);
                    self.has_final = true;
                    self.env.reset_into(None, &mut self.obs)?;
                }
            }
        }
        Ok(())
    }

    /// `steps` steps, each with the action `policy` writes from the observation before
    /// it, recorded in the trace; with `to_episode_end`, it stops after the step that
    /// ends the episode.
    fn rollout(&mut self, steps: usize, policy: &dyn RolloutPolicy, to_episode_end: bool) -> Result<()> {
        self.trace.resize(1, steps, self.obs.len(), self.action.len());
        for t in 0..steps {
            policy(self.index, t, &self.obs, &mut self.action);
            self.step()?;
            let final_obs = self.has_final.then_some(&self.final_obs[..]);
            self.trace.set(t, &self.action, &self.obs, self.outcome, final_obs);
            self.trace.set_length(0, t + 1);
            if to_episode_end && (self.outcome.terminated() || self.outcome.truncated()) {
                break;
            }
        }
        Ok(())
    }
}
