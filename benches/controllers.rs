//! One control tick of every controller on the 13-DoF humanoid, at a reach start.
//!
//! `cargo bench --bench controllers`

use criterion::{Criterion, criterion_group, criterion_main};
use reachlab::RobotModel;
use reachlab::controllers::{
    CONTROLLERS, ControlInput, ControlStatus, Controller, ObstacleDistance, Qp, make_controller,
};
use reachlab::scene::Goal;
use reachlab::sim::{Sim, SimConfig};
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
    // dls_pose needs a hand orientation, which `reach` does not set: it gets
    // `reach_pose`'s goal, timed at the same configuration.
    let mut pose_task = make_task("reach_pose", &model).unwrap();
    pose_task.reset(&mut rng, &mut sim, &mut vec![0.0; model.dof()]).unwrap();
    // As the engine runs them: with the acceleration limits the simulator enforces.
    let limits = sim.acceleration_limits();
    for name in CONTROLLERS {
        let mut controller = make_controller(name, &model).unwrap();
        let goal = if *name == "dls_pose" { pose_task.goal() } else { task.goal() };
        let input = ControlInput::kinematic(&model, &q, &qd, &poses, goal, 0.02).with_acceleration(limits);
        assert_ne!(controller.command(&input, &mut qdot).status, ControlStatus::Infeasible, "{name}");
        group.bench_function(*name, |b| b.iter(|| black_box(controller.command(&input, &mut qdot))));
    }
    let mut interior = Qp::new(&model).unwrap();
    interior.params.active_set = false;
    group.bench_function("qp_clarabel", |b| {
        b.iter(|| {
            let input = ControlInput::kinematic(&model, &q, &qd, &poses, task.goal(), 0.02).with_acceleration(limits);
            black_box(interior.command(&input, &mut qdot))
        })
    });
    // The QP with obstacle dampers: the same 10 spheres 4–12 cm from the arm as
    // `reachlab bench`'s `qp_10_obstacles`.
    let obstacles = reachlab::bench::clear_obstacles(&model, &q, &poses, task.goal(), 10).unwrap();
    let goal = Goal { obstacles: obstacles.into(), ..task.goal().clone() };
    let input = ControlInput::kinematic(&model, &q, &qd, &poses, &goal, 0.02).with_acceleration(limits);
    let mut gauge = ObstacleDistance::new(&model, 0.15, 16);
    eprintln!("damper rows in the QP bench: {}", gauge.rows(&input).len());
    group.bench_function("obstacle_distances_10_spheres", |b| b.iter(|| black_box(gauge.rows(&input).len())));
    for (label, active_set) in [("qp_active_set_dampers", true), ("qp_clarabel_dampers", false)] {
        let mut qp = Qp::new(&model).unwrap();
        qp.params.active_set = active_set;
        group.bench_function(label, |b| b.iter(|| black_box(qp.command(&input, &mut qdot))));
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
