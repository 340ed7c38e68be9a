//! A random agent on any registered env: `cargo run --release --example random_agent --
//! [ENV] [EPISODES]` (default `reach`, 3). Prints each episode's return, length and
//! outcome, the Gymnasium way.

use rand::SeedableRng;
use reachlab::gym::{Env, EnvConfig};

fn main() -> reachlab::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("reach", String::as_str);
    let episodes: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(3);
    let mut env = reachlab::make(name, EnvConfig::default())?;
    println!(
        "{name}: observation {:?} ({} entries, first {:?}), action {:?} in [-1, 1]",
        env.observation_space().shape(),
        env.observation_names().len(),
        env.observation_names()[0],
        env.action_space().shape()
    );
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(0);
    for episode in 0..episodes {
        let (obs, info) = env.reset(Some(episode))?;
        assert!(env.observation_space().contains(&obs));
        let (mut total, mut steps) = (0.0, 0);
        loop {
            let action = env.action_space().sample(&mut rng);
            let step = env.step(&action)?;
            total += step.reward;
            steps += 1;
            assert!(env.observation_space().contains(&step.obs));
            if step.terminated || step.truncated {
                let how = if step.terminated { "terminated" } else { "truncated" };
                println!(
                    "episode {episode} (seed {:?}): return {total:.2} over {steps} steps, {how}, success {}",
                    info.seed, step.info.step.success
                );
                break;
            }
        }
    }
    env.close()
}
