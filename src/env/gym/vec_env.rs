//! N environments stepped together on the rayon thread pool.

use super::{Env, EnvConfig, StepOutcome, TaskEnv, make};
use crate::error::{Error, Result};
use rayon::prelude::*;

/// When a finished sub-env starts its next episode (Gymnasium's autoreset modes).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Autoreset {
    /// The step after the one that ended the episode resets the env instead of stepping
    /// it (its action is ignored; reward 0, both flags false). Gymnasium's default.
    #[default]
    NextStep,
    /// The step that ends the episode also resets the env: it returns the first
    /// observation of the next episode, with the final observation in
    /// [`VecStep::final_obs`] and the flags of the episode that ended.
    SameStep,
}

/// One vector step: views into the vector env's buffers, valid until its next call.
#[derive(Debug)]
pub struct VecStep<'a> {
    /// Observations, `[N × obs_dim]`, row i for env i.
    pub obs: &'a [f32],
    /// Per env: reward, flags, success, clipping, time, controller status.
    pub outcomes: &'a [StepOutcome],
    /// `SameStep` only: the final observation of env i in row i where
    /// `has_final[i]`; other rows are stale.
    pub final_obs: &'a [f32],
    /// Whether env i's episode ended at this step and it was reset (`SameStep`).
    pub has_final: &'a [bool],
}

/// N environments of the same spaces; observations live in one contiguous
/// `[N × obs_dim]` buffer. `reset(Some(s))` seeds env i with s + i. Steps run in parallel
/// on rayon's pool; each env is seeded and independent, so observations and outcomes
/// equal N envs stepped one by one. With `SameStep`, the per-term rewards of a final
/// step are gone once the env has reset (their sum is in the outcome). An error in one
/// env (a bad action row) leaves the others stepped; reset before going on.
pub struct VecEnv<E: Env> {
    envs: Vec<E>,
    mode: Autoreset,
    obs: Vec<f32>,
    final_obs: Vec<f32>,
    has_final: Vec<bool>,
    outcomes: Vec<StepOutcome>,
    /// Env i ended its episode at the last step and resets at the next (`NextStep`).
    pending: Vec<bool>,
    /// The seed each env was last (re)seeded with (drawn from entropy when none was given).
    seeds: Vec<Option<u64>>,
    obs_dim: usize,
    act_dim: usize,
}

const IDLE: StepOutcome = StepOutcome {
    reward: 0.0,
    terminated: false,
    truncated: false,
    success: false,
    clipped: 0,
    time_s: 0.0,
    status: None,
};

impl VecEnv<TaskEnv> {
    /// `n` copies of a registered env; with recording, env i records into `DIR/envI`.
    pub fn make(name: &str, n: usize, config: EnvConfig, mode: Autoreset) -> Result<Self> {
        let envs = (0..n)
            .map(|i| {
                let record = config.record.as_ref().map(|dir| dir.join(format!("env{i}")));
                make(name, EnvConfig { record, ..config.clone() })
            })
            .collect::<Result<Vec<_>>>()?;
        Self::new(envs, mode)
    }
}

impl<E: Env> VecEnv<E> {
    /// Wraps envs with identical observation and action spaces (at least one).
    pub fn new(envs: Vec<E>, mode: Autoreset) -> Result<Self> {
        let first = envs.first().ok_or_else(|| Error::InvalidValue {
            what: "vector env".into(),
            why: "it needs at least one env".into(),
        })?;
        let (obs_space, act_space) = (first.observation_space().clone(), first.action_space().clone());
        if envs.iter().any(|e| e.observation_space() != &obs_space || e.action_space() != &act_space) {
            return Err(Error::InvalidValue {
                what: "vector env".into(),
                why: "all envs must have the same observation and action spaces".into(),
            });
        }
        let (n, obs_dim, act_dim) = (envs.len(), obs_space.dim(), act_space.dim());
        Ok(Self {
            envs,
            mode,
            obs: vec![0.0; n * obs_dim],
            final_obs: vec![0.0; n * obs_dim],
            has_final: vec![false; n],
            outcomes: vec![IDLE; n],
            pending: vec![false; n],
            seeds: vec![None; n],
            obs_dim,
            act_dim,
        })
    }

    /// Number of envs N.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Always false (a vector env has at least one env).
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The sub-envs.
    pub fn envs(&self) -> &[E] {
        &self.envs
    }

    /// The seed env i was last seeded with: the caller's seed + i, or the one it drew
    /// from entropy at its first reset without a seed.
    pub fn seeds(&self) -> &[Option<u64>] {
        &self.seeds
    }

    /// Observation entries per env.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action entries per env.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Resets every env (env i with seed + i when given a seed); returns the `[N ×
    /// obs_dim]` observations.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<&[f32]> {
        let mask = vec![true; self.envs.len()];
        self.reset_mask(&mask, seed)
    }

    /// Resets the envs where `mask` is true (env i with seed + i when given a seed).
    pub fn reset_mask(&mut self, mask: &[bool], seed: Option<u64>) -> Result<&[f32]> {
        if mask.len() != self.envs.len() {
            return Err(Error::Dimension { what: "reset mask".into(), got: mask.len(), expected: self.envs.len() });
        }
        self.envs
            .par_iter_mut()
            .zip(self.obs.par_chunks_mut(self.obs_dim))
            .zip(self.pending.par_iter_mut().zip(self.seeds.par_iter_mut()))
            .enumerate()
            .filter(|(i, _)| mask[*i])
            .try_for_each(|(i, ((env, obs), (pending, used)))| {
                *pending = false;
                if let Some(s) = env.reset_into(seed.map(|s| s.wrapping_add(i as u64)), obs)? {
                    *used = Some(s);
                }
                Ok::<(), Error>(())
            })?;
        Ok(&self.obs)
    }

    /// Steps every env with its row of `actions` (`[N × act_dim]`), resetting finished
    /// ones as the autoreset mode says.
    pub fn step(&mut self, actions: &[f32]) -> Result<VecStep<'_>> {
        if actions.len() != self.envs.len() * self.act_dim {
            return Err(Error::Dimension {
                what: "vector env actions (N × act_dim)".into(),
                got: actions.len(),
                expected: self.envs.len() * self.act_dim,
            });
        }
        let mode = self.mode;
        self.envs
            .par_iter_mut()
            .zip(self.obs.par_chunks_mut(self.obs_dim))
            .zip(self.final_obs.par_chunks_mut(self.obs_dim))
            .zip(actions.par_chunks(self.act_dim))
            .zip(self.outcomes.par_iter_mut())
            .zip(self.pending.par_iter_mut().zip(self.has_final.par_iter_mut()))
            .try_for_each(|(((((env, obs), final_obs), action), outcome), (pending, has_final))| {
                *has_final = false;
                if *pending {
                    *pending = false;
                    *outcome = IDLE;
                    return env.reset_into(None, obs).map(|_| ());
                }
                *outcome = env.step_into(action, obs)?;
                if outcome.terminated || outcome.truncated {
                    match mode {
                        Autoreset::NextStep => *pending = true,
                        Autoreset::SameStep => {
                            final_obs.copy_from_slice(obs);
                            *has_final = true;
                            env.reset_into(None, obs)?;
                        }
                    }
                }
                Ok::<(), Error>(())
            })?;
        Ok(VecStep { obs: &self.obs, outcomes: &self.outcomes, final_obs: &self.final_obs, has_final: &self.has_final })
    }

    /// Closes every env (all of them, even if one fails; the first error is returned).
    pub fn close(&mut self) -> Result<()> {
        let results: Vec<Result<()>> = self.envs.iter_mut().map(|e| e.close()).collect();
        results.into_iter().collect()
    }
}
