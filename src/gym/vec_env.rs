//! N environments stepped together: env 0 on the caller's thread, the others on
//! persistent worker threads that run in lockstep with it.

use super::lockstep::Lockstep;
use super::rollout::{Rollout, RolloutPolicy, Trace};
use super::vec_slot::{Job, Policy, Slot};
use super::{BoxSpace, Env, EnvConfig, StepInfo, TaskEnv, make};
use crate::error::{Error, Result};
use std::sync::Arc;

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
    /// A finished env stays finished: stepping it is an error
    /// ([`Error::EpisodeOver`]) until the caller resets it with [`VecEnv::reset_mask`].
    Disabled,
}

/// One vector step: views into the vector env's buffers, valid until its next call.
#[derive(Debug)]
pub struct VecStep<'a> {
    /// Observations, `[N × obs_dim]`, row i for env i.
    pub obs: &'a [f32],
    /// Per env: reward, flags, success, clipping, time, controller status.
    pub outcomes: &'a [StepInfo],
    /// `SameStep` only: the final observation of env i in row i where
    /// `has_final[i]`; other rows are stale.
    pub final_obs: &'a [f32],
    /// Whether env i's episode ended at this step and it was reset (`SameStep`).
    pub has_final: &'a [bool],
    /// Whether env i only reset at this step, its action ignored (`NextStep`, the step
    /// after its episode ended): its outcome is all zero and false, its observation the
    /// first of the next episode.
    pub reset_only: &'a [bool],
    /// The reward terms of env i's step in row i (`[N × terms]`, in the order of
    /// [`VecEnv::reward_term_names`]), those of the final step where `has_final`; zero
    /// where `reset_only`.
    pub reward_terms: &'a [f64],
    /// Action entries clipped in the episode of env i's step, the one that ended where
    /// `has_final` (0 where `reset_only`).
    pub clipped_totals: &'a [usize],
}

/// N environments of the same spaces; observations live in one contiguous
/// `[N × obs_dim]` buffer. `reset(Some(s))` seeds env i with s + i. Steps and resets run
/// in parallel: env i on thread i mod (workers + 1), thread 0 being the caller's, the
/// workers (up to cores − 1) the vector env's own. Between steps a worker spins for twice
/// its last wait (0.2–2 ms) before it sleeps, so a loop whose learner takes up to 1 ms a
/// step never waits for a thread to wake. Each env is seeded and independent, so observations
/// and outcomes equal N envs stepped one by one. With `SameStep`, the per-term rewards
/// of a final step are gone once the env has reset (their sum is in the outcome). An
/// error in one env (a bad action row) leaves the others stepped; reset before going on.
/// [`VecEnv::rollout`] runs many steps of every env with a per-env policy, the envs
/// meeting once per rollout instead of at every step.
pub struct VecEnv<E: Env + 'static> {
    pool: Lockstep<Slot<E>>,
    obs: Vec<f32>,
    final_obs: Vec<f32>,
    has_final: Vec<bool>,
    reset_only: Vec<bool>,
    outcomes: Vec<StepInfo>,
    reward_terms: Vec<f64>,
    reward_term_names: Vec<&'static str>,
    clipped_totals: Vec<usize>,
    /// The steps of the last [`VecEnv::rollout`], `[N × T]` rows.
    rollout: Trace,
    /// The seed each env was last (re)seeded with (drawn from entropy when none was given).
    seeds: Vec<Option<u64>>,
    /// The seed each env reseeded with at the last reset, `None` where it went on with
    /// its stream or was not reset.
    reset_seeds: Vec<Option<u64>>,
    obs_dim: usize,
    act_dim: usize,
    single_observation_space: BoxSpace,
    single_action_space: BoxSpace,
}

impl VecEnv<TaskEnv> {
    /// `n` copies of a registered env; with recording, env i records into `DIR/envI`.
    pub fn make(name: &str, n: usize, config: EnvConfig, mode: Autoreset) -> Result<Self> {
        Self::make_with_threads(name, n, config, mode, default_threads())
    }

    /// [`VecEnv::make`] on `threads` worker threads besides the caller's (as for
    /// [`VecEnv::with_threads`]).
    pub fn make_with_threads(name: &str, n: usize, config: EnvConfig, mode: Autoreset, threads: usize) -> Result<Self> {
        let envs = (0..n)
            .map(|i| {
                let record = config.record.as_ref().map(|dir| dir.join(format!("env{i}")));
                make(name, EnvConfig { record, ..config.clone() })
            })
            .collect::<Result<Vec<_>>>()?;
        Self::with_threads(envs, mode, threads)
    }
}

/// One worker thread per core besides the caller's.
fn default_threads() -> usize {
    std::thread::available_parallelism().map_or(1, |c| c.get()).saturating_sub(1)
}

impl<E: Env + 'static> VecEnv<E> {
    /// Wraps envs with identical observation and action spaces (at least one), stepping
    /// them on the caller's thread and (cores − 1) worker threads.
    pub fn new(envs: Vec<E>, mode: Autoreset) -> Result<Self> {
        Self::with_threads(envs, mode, default_threads())
    }

    /// [`VecEnv::new`] with `threads` worker threads besides the caller's (at most N − 1
    /// are used): 0 steps every env on the caller's thread, as Gymnasium's
    /// `SyncVectorEnv` does; fewer than (cores − 1) leaves cores to a learner or to
    /// another vector env.
    pub fn with_threads(envs: Vec<E>, mode: Autoreset, threads: usize) -> Result<Self> {
        let first = envs.first().ok_or_else(|| Error::InvalidValue {
            what: "vector env".into(),
            why: "it needs at least one env".into(),
        })?;
        let (obs_space, act_space) = (first.observation_space().clone(), first.action_space().clone());
        let reward_term_names = first.reward_terms().0.to_vec();
        if envs.iter().any(|e| e.observation_space() != &obs_space || e.action_space() != &act_space) {
            return Err(Error::InvalidValue {
                what: "vector env".into(),
                why: "all envs must have the same observation and action spaces".into(),
            });
        }
        let (n, obs_dim, act_dim) = (envs.len(), obs_space.dim(), act_space.dim());
        let slots = envs.into_iter().enumerate().map(|(i, env)| Slot::new(i, env, mode)).collect();
        let pool = Lockstep::new(slots, Slot::run, threads)
            .map_err(|e| Error::InvalidValue { what: "vector env worker threads".into(), why: e.to_string() })?;
        Ok(Self {
            pool,
            obs: vec![0.0; n * obs_dim],
            final_obs: vec![0.0; n * obs_dim],
            has_final: vec![false; n],
            reset_only: vec![false; n],
            outcomes: vec![StepInfo::RESET; n],
            reward_terms: vec![0.0; n * reward_term_names.len()],
            reward_term_names,
            clipped_totals: vec![0; n],
            rollout: Trace::default(),
            seeds: vec![None; n],
            reset_seeds: vec![None; n],
            obs_dim,
            act_dim,
            single_observation_space: obs_space,
            single_action_space: act_space,
        })
    }

    /// Number of envs N.
    pub fn len(&self) -> usize {
        self.pool.len()
    }

    /// Worker threads stepping envs besides the caller's.
    pub fn threads(&self) -> usize {
        self.pool.threads()
    }

    /// Always false (a vector env has at least one env).
    pub fn is_empty(&self) -> bool {
        self.pool.len() == 0
    }

    /// Runs `f` on env i (`None` if there is no env i).
    pub fn with_env<R>(&self, i: usize, f: impl FnOnce(&E) -> R) -> Option<R> {
        self.pool.slot(i).map(|slot| f(&slot.env))
    }

    /// The seed env i was last seeded with: the caller's seed + i, or the one it drew
    /// from entropy at its first reset without a seed.
    pub fn seeds(&self) -> &[Option<u64>] {
        &self.seeds
    }

    /// The seed each env reseeded with at the last reset: the caller's (seed + i) or
    /// one drawn from entropy; `None` where the env went on with its stream or was not
    /// reset (Gymnasium's `info["seed"]`).
    pub fn reset_seeds(&self) -> &[Option<u64>] {
        &self.reset_seeds
    }

    /// The names of the reward terms, the columns of [`VecStep::reward_terms`].
    pub fn reward_term_names(&self) -> &[&'static str] {
        &self.reward_term_names
    }

    /// One env's observation space (Gymnasium's `single_observation_space`; the batch
    /// is N rows of it).
    pub fn single_observation_space(&self) -> &BoxSpace {
        &self.single_observation_space
    }

    /// One env's action space (Gymnasium's `single_action_space`).
    pub fn single_action_space(&self) -> &BoxSpace {
        &self.single_action_space
    }

    /// Steps after which each env's episode is truncated.
    pub fn max_episode_steps(&self) -> usize {
        self.with_env(0, |e| e.max_episode_steps()).unwrap_or(0)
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
        let mask = vec![true; self.len()];
        self.reset_mask(&mask, seed)
    }

    /// Resets the envs where `mask` is true (env i with seed + i when given a seed).
    pub fn reset_mask(&mut self, mask: &[bool], seed: Option<u64>) -> Result<&[f32]> {
        let seeds: Vec<Option<u64>> = (0..self.len()).map(|i| seed.map(|s| s.wrapping_add(i as u64))).collect();
        self.reset_seeded(mask, &seeds)
    }

    /// Resets the envs where `mask` is true, env i with `seeds[i]` (`None`: its stream
    /// goes on, or starts from entropy at its first reset).
    pub fn reset_seeded(&mut self, mask: &[bool], seeds: &[Option<u64>]) -> Result<&[f32]> {
        for (what, len) in [("reset mask", mask.len()), ("reset seeds", seeds.len())] {
            if len != self.len() {
                return Err(Error::Dimension { what: what.into(), got: len, expected: self.len() });
            }
        }
        for (i, (&m, &seed)) in mask.iter().zip(seeds).enumerate() {
            if let Some(mut slot) = self.pool.slot(i) {
                slot.seed = None;
                slot.job = if m { Job::Reset(seed) } else { Job::Idle };
            }
        }
        self.pool.run();
        self.collect(false)?;
        Ok(&self.obs)
    }

    /// Steps every env with its row of `actions` (`[N × act_dim]`), resetting finished
    /// ones as the autoreset mode says.
    pub fn step(&mut self, actions: &[f32]) -> Result<VecStep<'_>> {
        if actions.len() != self.len() * self.act_dim {
            return Err(Error::Dimension {
                what: "vector env actions (N × act_dim)".into(),
                got: actions.len(),
                expected: self.len() * self.act_dim,
            });
        }
        for (i, row) in actions.chunks(self.act_dim).enumerate() {
            if let Some(mut slot) = self.pool.slot(i) {
                slot.action.copy_from_slice(row);
                slot.job = Job::Step;
            }
        }
        self.pool.run();
        self.collect(true)?;
        Ok(VecStep {
            obs: &self.obs,
            outcomes: &self.outcomes,
            final_obs: &self.final_obs,
            has_final: &self.has_final,
            reset_only: &self.reset_only,
            reward_terms: &self.reward_terms,
            clipped_totals: &self.clipped_totals,
        })
    }

    /// Steps every env `steps` times, its steps back to back on one thread (env i on
    /// thread i mod (workers + 1), as for [`VecEnv::step`]) without waiting for the other
    /// envs between steps, with the action `policy(env, t, obs, action)` writes into
    /// `action` from env `env`'s observation `obs` before its step `t` (autoreset as for
    /// [`VecEnv::step`]). Each env goes through exactly the steps [`VecEnv::step`] would
    /// give it with the same actions, so a seeded rollout is reproducible; it is the way
    /// to use every core when each env's action depends on that env alone (a scripted or
    /// per-env policy, the candidates of an evolution strategy, an evaluation), since no
    /// env waits for the slowest at every step. Afterwards the vector env goes on from the
    /// last step. The policy must not panic (that env's rollout ends there, reported as
    /// an error).
    pub fn rollout(&mut self, steps: usize, policy: impl RolloutPolicy) -> Result<Rollout<'_>> {
        self.run_rollout(steps, Arc::new(policy), false)
    }

    /// [`VecEnv::rollout`], but each env stops after the step that ends its current
    /// episode (or after `max_steps`): one episode of every env in parallel, for an
    /// evaluation or the candidates of an evolution strategy. [`Rollout::lengths`] says
    /// how many steps each env took; a finished env resets at its next step
    /// (`NextStep`) or has already reset (`SameStep`), as after [`VecEnv::step`]. Call it
    /// after a reset: an env whose episode ended at the last step (`NextStep`) spends its
    /// first step resetting and then runs its next episode.
    pub fn finish_episodes(&mut self, max_steps: usize, policy: impl RolloutPolicy) -> Result<Rollout<'_>> {
        self.run_rollout(max_steps, Arc::new(policy), true)
    }

    fn run_rollout(&mut self, steps: usize, policy: Policy, to_episode_end: bool) -> Result<Rollout<'_>> {
        for i in 0..self.len() {
            if let Some(mut slot) = self.pool.slot(i) {
                slot.job = Job::Rollout(steps, policy.clone(), to_episode_end);
            }
        }
        drop(policy);
        self.pool.run();
        self.rollout.resize(self.len(), steps, self.obs_dim, self.act_dim);
        for i in 0..self.len() {
            if let Some(slot) = self.pool.slot(i)
                && matches!(slot.result, Some(Ok(())))
            {
                self.rollout.copy_in(i, &slot.trace);
            }
        }
        self.collect(true)?;
        Ok(self.rollout.view(steps))
    }

    /// Copies every slot's results into the shared buffers (outcomes too after a step);
    /// returns the first env's error.
    fn collect(&mut self, stepped: bool) -> Result<()> {
        let mut first_error = None;
        for i in 0..self.len() {
            let Some(mut slot) = self.pool.slot(i) else { continue };
            let rows = i * self.obs_dim..(i + 1) * self.obs_dim;
            self.obs[rows.clone()].copy_from_slice(&slot.obs);
            if slot.seed.is_some() {
                self.seeds[i] = slot.seed;
            }
            if stepped {
                let k = self.reward_term_names.len();
                self.reward_terms[i * k..(i + 1) * k].copy_from_slice(&slot.terms);
                self.clipped_totals[i] = slot.clipped_total;
                self.outcomes[i] = slot.outcome;
                self.has_final[i] = slot.has_final;
                self.reset_only[i] = slot.reset_only;
                if slot.has_final {
                    self.final_obs[rows].copy_from_slice(&slot.final_obs);
                }
            } else {
                self.reset_seeds[i] = slot.seed;
            }
            let result = slot.result.take().unwrap_or_else(|| Err(Error::Sim(format!("env {i} panicked"))));
            if let (Err(e), None) = (result, &first_error) {
                first_error = Some(e);
            }
        }
        first_error.map_or(Ok(()), Err)
    }

    /// Closes every env (all of them, even if one fails; the first error is returned).
    pub fn close(&mut self) -> Result<()> {
        let results: Vec<Result<()>> =
            (0..self.len()).filter_map(|i| self.pool.slot(i).map(|mut slot| slot.env.close())).collect();
        results.into_iter().collect()
    }
}
