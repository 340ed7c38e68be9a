//! Env steps per second: one `reach` env with `joint_velocity` actions on one thread,
//! a `VecEnv` of 2 and 8 envs on its lockstep pool (all cores), and two envs on two plain
//! threads for 100 steps at a time. Actions are
//! pre-generated uniform samples, as in the MuJoCo anchor; finished episodes reset.
//!
//! `cargo bench --bench gym`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::SeedableRng;
use reachlab::gym::{Autoreset, Env, EnvConfig, VecEnv};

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
            if s.terminated() || s.truncated() {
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
    // The same two envs on two plain threads, 100 steps each per iteration: what the
    // cores give when nothing has to wake a sleeping thread every step.
    let mut pair: Vec<_> = (0..2).map(|_| reachlab::make("reach", EnvConfig::default()).unwrap()).collect();
    for e in &mut pair {
        e.reset_into(Some(0), &mut obs).unwrap();
    }
    group.throughput(Throughput::Elements(200));
    group.bench_function("reach_2_plain_threads_x100", |b| {
        b.iter(|| {
            std::thread::scope(|scope| {
                for e in pair.iter_mut() {
                    let actions = &actions;
                    scope.spawn(move || {
                        let mut obs = vec![0.0; e.observation_space().dim()];
                        for a in actions.iter().take(100) {
                            let s = e.step_into(a, &mut obs).unwrap();
                            if s.terminated() || s.truncated() {
                                e.reset_into(None, &mut obs).unwrap();
                            }
                        }
                    });
                }
            })
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
