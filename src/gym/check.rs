//! A Rust counterpart of Gymnasium's `check_env`.

use super::Env;
use crate::error::{Error, Result};
use rand::SeedableRng;

fn fail(why: String) -> Error {
    Error::InvalidValue { what: "check_env".into(), why }
}

/// Checks an env against the gym contract, as Gymnasium's `check_env` does, and
/// leaves it closed:
/// - the spaces are valid (finite action bounds, one name per observation entry);
/// - `reset(seed)` twice gives identical observations and generator states; `reset()`
///   after it continues the stream (no reseed); another seed gives a different
///   observation and generator state;
/// - the same seed and actions give identical observations, rewards, flags and infos;
/// - every observation lies in the observation space (whose bounds are the env's claims:
///   joint limits and speeds for a `TaskEnv`); rewards and their terms are finite;
/// - the env does not read back the observation buffer it wrote into (changing it
///   changes nothing that follows);
/// - wrong-length and non-finite actions are errors, out-of-range ones are clipped and
///   counted; `close` twice is safe and a closed env refuses to step.
///
/// Returns the first violation as an error naming it.
pub fn check_env(env: &mut dyn Env, seed: u64, steps: usize) -> Result<()> {
    let (obs_space, act_space) = (env.observation_space().clone(), env.action_space().clone());
    if obs_space.dim() == 0 || act_space.dim() == 0 {
        return Err(fail("empty observation or action space".into()));
    }
    if env.observation_names().len() != obs_space.dim() {
        return Err(fail(format!(
            "{} observation names for {} entries",
            env.observation_names().len(),
            obs_space.dim()
        )));
    }
    if act_space.low.iter().chain(&act_space.high).any(|b| !b.is_finite()) {
        return Err(fail("the action space must be bounded".into()));
    }
    let (a, info_a) = env.reset(Some(seed))?;
    let state = |r: &crate::tasks::TaskRng| (r.get_seed(), r.get_stream(), r.get_word_pos());
    let rng_a = state(env.rng());
    let (b, _) = env.reset(Some(seed))?;
    if a != b || state(env.rng()) != rng_a {
        return Err(fail(format!("reset({seed}) twice gave different observations or generator states")));
    }
    if info_a.seed != Some(seed) {
        return Err(fail(format!("reset({seed}) reported seed {:?}", info_a.seed)));
    }
    // Without a seed the stream continues: the same two episodes after the same seed.
    let next = env.reset(None)?;
    env.reset(Some(seed))?;
    if next.1.seed.is_some() || env.reset(None)?.0 != next.0 {
        return Err(fail(format!("reset() after reset({seed}) did not continue the seeded stream")));
    }
    let other = env.reset(Some(seed.wrapping_add(1)))?.0;
    if other == a || state(env.rng()) == rng_a {
        return Err(fail(format!("seeds {seed} and {} gave the same first observation", seed.wrapping_add(1))));
    }
    let first = rollout(env, seed, steps, &obs_space)?;
    let second = rollout(env, seed, steps, &obs_space)?;
    if first != second {
        return Err(fail(format!("two rollouts from seed {seed} with the same actions differ")));
    }
    // The env keeps its own state: scribbling on the buffer it wrote an observation into
    // changes nothing that follows (`reset`/`step` return owned `Vec`s, so the `_into`
    // calls are where an env could get this wrong).
    let action = vec![0.0; act_space.dim()];
    let mut obs = vec![0.0; obs_space.dim()];
    env.reset_into(Some(seed), &mut obs)?;
    let clean = env.step(&action)?.obs;
    env.reset_into(Some(seed), &mut obs)?;
    obs.fill(f32::NAN);
    let mut next = vec![0.0; obs_space.dim()];
    env.step_into(&action, &mut next)?;
    if next != clean {
        return Err(fail("the env reads back the observation buffer it wrote".into()));
    }
    // Invalid actions.
    if env.step(&vec![0.0; act_space.dim() + 1]).is_ok() {
        return Err(fail("an action of the wrong length was accepted".into()));
    }
    let mut bad = action.clone();
    bad[0] = f32::NAN;
    if env.step(&bad).is_ok() {
        return Err(fail("a NaN action was accepted".into()));
    }
    bad[0] = f32::INFINITY;
    if env.step(&bad).is_ok() {
        return Err(fail("an infinite action was accepted".into()));
    }
    bad[0] = 3.0;
    let clipped = env.step(&bad)?;
    if clipped.info.step.clipped != 1 {
        return Err(fail(format!("an action of 3.0 reported {} clipped entries, not 1", clipped.info.step.clipped)));
    }
    env.close()?;
    env.close()?;
    if env.step(&action).is_ok() || env.reset(Some(seed)).is_ok() {
        return Err(fail("a closed env still steps or resets".into()));
    }
    Ok(())
}

/// One rollout of up to `steps` seeded random actions: every observation, reward, flag pair
/// and info, checking the space and the reward sum on the way.
type Trace = Vec<(Vec<f32>, f64, bool, bool, super::Info)>;

fn rollout(env: &mut dyn Env, seed: u64, steps: usize, space: &super::BoxSpace) -> Result<Trace> {
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let (obs, _) = env.reset(Some(seed))?;
    if obs.len() != space.dim() {
        return Err(fail(format!("reset returned {} entries for a space of {}", obs.len(), space.dim())));
    }
    if !space.contains(&obs) {
        return Err(fail("the first observation is outside the observation space".into()));
    }
    let mut trace = Trace::new();
    for k in 0..steps {
        let action = env.action_space().sample(&mut rng);
        let s = env.step(&action)?;
        if s.obs.len() != space.dim() {
            return Err(fail(format!("step {k} returned {} entries for a space of {}", s.obs.len(), space.dim())));
        }
        if !space.contains(&s.obs) {
            let names = env.observation_names();
            let (i, v) = s.obs.iter().enumerate().find(|(i, v)| !(space.low[*i]..=space.high[*i]).contains(*v)).unzip();
            let name = i.and_then(|i| names.get(i)).map_or("?", String::as_str);
            return Err(fail(format!("step {k}: observation {name} = {v:?} is outside the space")));
        }
        if let Some((name, r)) = s.info.reward_terms.iter().find(|(_, r)| !r.is_finite()) {
            return Err(fail(format!("step {k}: reward term {name} is {r}")));
        }
        if !s.reward.is_finite() {
            return Err(fail(format!("step {k}: reward {} is not finite", s.reward)));
        }
        let done = s.terminated || s.truncated;
        trace.push((s.obs, s.reward, s.terminated, s.truncated, s.info));
        if done {
            break;
        }
    }
    Ok(trace)
}
