//! One physics step (one substep of the default dt) of the 13-DoF humanoid: alone, with
//! the push task's table and free cube in contact with the hand, and with 5 and 50
//! fixed obstacle spheres around the arm. And the recording of a 5 s episode (MCAP write).
//!
//! `cargo bench --bench physics`

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Vector3;
use reachlab::RobotModel;
use reachlab::controllers::{ControlReport, ControlStatus};
use reachlab::record::{McapWriter, StepFrame};
use reachlab::sim::{Sim, SimConfig};
use reachlab::tasks::make_task;
use std::collections::BTreeMap;
use std::hint::black_box;

fn stepping(c: &mut Criterion, name: &str, sim: &mut Sim) {
    let model = sim.model().clone();
    let forward: Vec<f64> = model.limits().map(|l| 0.1 * l.velocity).collect();
    let back: Vec<f64> = forward.iter().map(|v| -v).collect();
    let mut k = 0usize;
    c.bench_function(name, |b| {
        b.iter(|| {
            k += 1;
            sim.apply(if k % 100 < 50 { &forward } else { &back }).unwrap();
            sim.step().unwrap()
        })
    });
}

fn bench(c: &mut Criterion) {
    let model = RobotModel::humanoid().unwrap();
    let one_substep = SimConfig { substeps: 1, ..SimConfig::default() };
    let mut alone = Sim::new(&model, one_substep).unwrap();
    alone.reset(&model.mid_configuration()).unwrap();
    stepping(c, "physics_step_alone", &mut alone);

    let mut push = Sim::new(&model, one_substep).unwrap();
    let mut task = make_task("push", &model).unwrap();
    let mut q = vec![0.0; model.dof()];
    let mut rng = <reachlab::tasks::TaskRng as rand::SeedableRng>::seed_from_u64(0);
    task.reset(&mut rng, &mut push, &mut q).unwrap();
    push.reset(&q).unwrap();
    stepping(c, "physics_step_table_and_cube", &mut push);

    for n in [5usize, 50] {
        let mut sim = Sim::new(&model, one_substep).unwrap();
        for i in 0..n {
            sim.add_object(reachlab::bench::obstacle_sphere(i)).unwrap();
        }
        sim.reset(&model.mid_configuration()).unwrap();
        stepping(c, &format!("physics_step_{n}_obstacles"), &mut sim);
    }

    // A 5 s episode's recording (250 control steps: tf, joint states, controller, reward,
    // hand channels, a flush per simulated second); the file's creation and closing are
    // outside the timing. Throughput is per step.
    let path = std::env::temp_dir().join("reachlab-bench-write.mcap");
    let q = model.mid_configuration();
    let zeros = vec![0.0; model.dof()];
    let report =
        ControlReport { status: ControlStatus::Ok, error_norm: 0.1, manipulability: 0.05, unclamped_norm: 1.0 };
    let names = ["distance", "effort"];
    let rewards = [0.1, 0.2];
    let mut group = c.benchmark_group("mcap_write");
    group.throughput(criterion::Throughput::Elements(250));
    group.bench_function("episode_of_250_steps", |b| {
        b.iter_batched(
            || McapWriter::create(&path, &model, "bench", &BTreeMap::new()).unwrap(),
            |mut recorder| {
                for k in 1..=250 {
                    let frame = StepFrame {
                        time: 0.02 * k as f64,
                        q: &q,
                        qd: &zeros,
                        command: &zeros,
                        report,
                        reward_names: &names,
                        rewards: &rewards,
                        hand_target: Some(Vector3::new(0.4, -0.2, 1.0)),
                        task_error: 0.1,
                        ..StepFrame::default()
                    };
                    recorder.step(black_box(&frame)).unwrap();
                }
                recorder
            },
            criterion::BatchSize::PerIteration,
        )
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
