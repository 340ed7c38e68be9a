//! Batch IK per problem: LM (Chan λ = 0.1) and LM-restart, 100 searches × 30 iterations,
//! on 200 seeded UR5 problems (FK of random q, random starts), and the S-R-S closed form.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use rand::{RngExt, SeedableRng};
use reachlab::RobotModel;
use reachlab::ik::{Chain, IkOptions, IkResult, IkSolver, Method, SrsArm};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let model = RobotModel::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/ur5.urdf")).unwrap();
    let chain = Chain::new(&model, "base_link", "ee_link").unwrap();
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(0);
    let mut draw =
        || -> Vec<f64> { (0..6).map(|_| rng.random_range(-std::f64::consts::PI..=std::f64::consts::PI)).collect() };
    let targets: Vec<_> = (0..200).map(|_| chain.pose(&draw())).collect();
    let starts: Vec<Vec<f64>> = (0..100).map(|_| draw()).collect();
    let mut group = c.benchmark_group("ik_ur5_per_problem");
    group.throughput(Throughput::Elements(targets.len() as u64));
    for name in ["lm-chan", "lm-restart"] {
        let options = IkOptions { method: Method::parse(name, None).unwrap(), ..Default::default() };
        let mut solver = IkSolver::new(chain.clone(), options).unwrap();
        let mut result = IkResult::new(6);
        group.bench_function(name, |b| {
            b.iter(|| {
                for t in &targets {
                    solver.solve_into(black_box(t), &starts, &mut result).unwrap();
                }
            })
        });
    }
    group.finish();
    let humanoid = RobotModel::humanoid().unwrap();
    let arm = SrsArm::right_arm(&humanoid).unwrap();
    let q = [0.3, 0.2, 0.1, 1.2, 0.2, 0.1, 0.05];
    let target = arm.chain().pose(&q);
    c.bench_function("ik_srs_closed_form", |b| b.iter(|| black_box(arm.solve(black_box(&target), 0.4))));
}

criterion_group!(benches, bench);
criterion_main!(benches);
