//! Env steps per second: one `reach` env with `joint_velocity` actions on one thread,
//! and a `VecEnv` of 2 and 8 envs on the rayon pool (all cores). Actions are
//! pre-generated uniform samples, as in the MuJoCo anchor; finished episodes reset.
//!
//! `cargo bench --bench gym`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::SeedableRng;
use reachlab::env::gym::{Autoreset, Env, EnvConfig, VecEnv};

fn bench(c: &mut Criterion) {
    let mut env = reachlab::make("reach", EnvConfig::default()).unwrap();
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(0);
    let actions: Vec<Vec<f32>> = (0..1000).map(|_| env.action_space().sample(&mut rng)).collect();
    let mut obs = vec![0.0; env.observation_space().dim()];
    env.reset_into(Some(0), &mut obs).unwrap();
    let mut k = 0usize;
    let mut group = c.benchmark_group("env_step");
    group.throughput(Throughput::Elements(1));
    group.bench_function("reach_joint_velocity_1_thread", |b| {
        b.iter(|| {
            k += 1;
            let s = env.step_into(&actions[k % actions.len()], &mut obs).unwrap();
            if s.terminated || s.truncated {
                env.reset_into(None, &mut obs).unwrap();
            }
        })
    });
    for n in [2usize, 8] {
        let mut vec = VecEnv::make("reach", n, EnvConfig::default(), Autoreset::NextStep).unwrap();
        vec.reset(Some(0)).unwrap();
        let flat: Vec<Vec<f32>> =
            (0..100).map(|i| (0..n).flat_map(|j| actions[(i * n + j) % 1000].clone()).collect()).collect();
        group.throughput(Throughput::Elements(n as u64));
        group.bench_function(format!("reach_vec_env_{n}"), |b| {
            b.iter(|| {
                k += 1;
                vec.step(&flat[k % flat.len()]).unwrap();
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
