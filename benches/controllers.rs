//! One control tick of every controller on the 13-DoF humanoid, at a reach start.
//!
//! `cargo bench --bench controllers`

use criterion::{Criterion, criterion_group, criterion_main};
use reachlab::RobotModel;
use reachlab::controllers::{CONTROLLERS, ControlInput, make_controller};
use reachlab::env::{Sim, SimConfig};
use reachlab::tasks::make_task;
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = RobotModel::humanoid().unwrap();
    let mut sim = Sim::new(&model, SimConfig::default()).unwrap();
    let mut task = make_task("reach", &model).unwrap();
    let mut rng = <reachlab::tasks::TaskRng as rand::SeedableRng>::seed_from_u64(1);
    let mut q = vec![0.0; model.dof()];
    task.reset(&mut rng, &mut sim, &mut q).unwrap();
    let qd = vec![0.0; model.dof()];
    let mut poses = model.new_link_poses();
    model.forward_kinematics(&q, &mut poses).unwrap();
    let mut qdot = vec![0.0; model.dof()];
    let mut group = c.benchmark_group("controller_tick");
    for name in CONTROLLERS {
        let mut controller = make_controller(name, &model).unwrap();
        group.bench_function(*name, |b| {
            b.iter(|| {
                let input = ControlInput { model: &model, q: &q, qd: &qd, poses: &poses, goal: task.goal(), dt: 0.02 };
                black_box(controller.command(&input, &mut qdot))
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
