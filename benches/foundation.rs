//! The foundation's costs on the 13-DoF humanoid: one physics step, one controller
//! tick, forward kinematics, one control step (observe + FK + controller + two physics
//! steps + contact summary), and a whole reach episode with and without recording.
//!
//! `cargo bench --bench foundation`

use criterion::{Criterion, criterion_group, criterion_main};
use reachlab::RobotModel;
use reachlab::controllers::{ControlInput, make_controller};
use reachlab::engine::{Engine, run_episode};
use reachlab::sim::{Sim, SimConfig};
use reachlab::tasks::make_task;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = RobotModel::humanoid().unwrap();
    let one_substep = SimConfig { substeps: 1, ..SimConfig::default() };

    let mut sim = Sim::new(&model, one_substep).unwrap();
    sim.reset(&model.mid_configuration()).unwrap();
    let forward: Vec<f64> = model.limits().map(|l| 0.1 * l.velocity).collect();
    let back: Vec<f64> = forward.iter().map(|v| -v).collect();
    let mut k = 0usize;
    c.bench_function("physics_step", |b| {
        b.iter(|| {
            k += 1;
            sim.apply(if k % 100 < 50 { &forward } else { &back }).unwrap();
            sim.step().unwrap()
        })
    });

    let mut controller = make_controller("transpose", &model).unwrap();
    let mut task = make_task("reach", &model).unwrap();
    let mut sim = Sim::new(&model, SimConfig::default()).unwrap();
    let mut q = vec![0.0; model.dof()];
    let mut rng = <reachlab::tasks::TaskRng as rand::SeedableRng>::seed_from_u64(1);
    task.reset(&mut rng, &mut sim, &mut q).unwrap();
    sim.reset(&q).unwrap();
    let qd = vec![0.0; model.dof()];
    let mut poses = model.new_link_poses();
    model.forward_kinematics(&q, &mut poses).unwrap();
    let mut qdot = vec![0.0; model.dof()];
    c.bench_function("controller_tick_transpose", |b| {
        b.iter(|| {
            let input = ControlInput::kinematic(&model, &q, &qd, &poses, task.goal(), 0.02);
            black_box(controller.command(&input, &mut qdot))
        })
    });

    c.bench_function("forward_kinematics", |b| b.iter(|| model.forward_kinematics(black_box(&q), &mut poses).unwrap()));

    // One engine step: controller tick, physics, observation, task evaluation, metrics.
    let mut engine = Engine::new(&model, task, SimConfig::default()).unwrap();
    let mut rng = <reachlab::tasks::TaskRng as rand::SeedableRng>::seed_from_u64(1);
    c.bench_function("control_step", |b| {
        b.iter(|| {
            if !engine.is_running() {
                engine.reset(&mut rng, 1, 0, controller.as_mut(), &mut ()).unwrap();
            }
            black_box(engine.step(controller.as_mut(), &mut ()).unwrap())
        })
    });

    let dir = std::env::temp_dir().join("reachlab-bench");
    let mut group = c.benchmark_group("episode_reach_seed3");
    group.sample_size(20);
    group
        .bench_function("no_recording", |b| b.iter(|| run_episode(&mut engine, controller.as_mut(), 3, None).unwrap()));
    let file = dir.join("bench.mcap");
    group.bench_function("recording", |b| {
        b.iter(|| run_episode(&mut engine, controller.as_mut(), 3, Some(&file)).unwrap())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
