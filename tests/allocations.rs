//! Every controller's tick (the QP and the detour around it on their active-set path;
//! only the QP's Clarabel fallback allocates), forward kinematics and batch IK
//! iterations allocate nothing (counted by a global allocator in this test binary).

use reachlab::RobotModel;
use reachlab::controllers::{CONTROLLERS, ControlInput, make_controller};
use reachlab::tasks::make_task;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn controller_ticks_and_kinematics_do_not_allocate() {
    let model = RobotModel::humanoid().unwrap();
    let mut sim = reachlab::sim::Sim::new(&model, reachlab::sim::SimConfig::default()).unwrap();
    let mut task = make_task("reach", &model).unwrap();
    let mut rng = <reachlab::tasks::TaskRng as rand::SeedableRng>::seed_from_u64(2);
    let mut q = vec![0.0; model.dof()];
    task.reset(&mut rng, &mut sim, &mut q).unwrap();
    let qd = vec![0.0; model.dof()];
    let mut poses = model.new_link_poses();
    let mut jacobian = model.new_jacobian();
    let mut qdot = vec![0.0; model.dof()];
    let hand = model.roles().hand;
    // The QP and detour (which wraps it) are checked below, on their active-set path.
    // With and without the acceleration limits (dls limits its reference under them).
    let limits = [None, Some(model.roles().acceleration.as_slice())];
    let others = CONTROLLERS.iter().filter(|n| !["qp", "detour"].contains(*n));
    for (name, acceleration) in others.flat_map(|n| limits.map(|a| (*n, a))) {
        let mut controller = make_controller(name, &model).unwrap();
        model.forward_kinematics(&q, &mut poses).unwrap();
        let input = ControlInput::kinematic(&model, &q, &qd, &poses, task.goal(), 0.02).with_acceleration(acceleration);
        controller.command(&input, &mut qdot); // warm-up
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        for _ in 0..10 {
            controller.command(&input, &mut qdot);
        }
        let count = ALLOCATIONS.load(Ordering::Relaxed) - before;
        assert_eq!(count, 0, "{name} (limits {}): {count} allocations in 10 ticks", acceleration.is_some());
    }
    // The QP's active-set path (q̇ = 0 feasible) allocates nothing either, obstacles
    // and dampers included; only its Clarabel fallback does. So does the detour around
    // it once its plan is made (the first tick, the warm-up).
    // With and without the acceleration limits it plans with.
    for (controller, name, acceleration) in ["qp", "detour"]
        .iter()
        .flat_map(|c| ["reach", "obstacle_pole", "obstacle_window"].map(|t| (*c, t)))
        .flat_map(|(c, t)| limits.map(|a| (c, t, a)))
    {
        let mut task = make_task(name, &model).unwrap();
        task.reset(&mut rng, &mut sim, &mut q).unwrap();
        model.forward_kinematics(&q, &mut poses).unwrap();
        let mut c = make_controller(controller, &model).unwrap();
        let input = ControlInput::kinematic(&model, &q, &qd, &poses, task.goal(), 0.02).with_acceleration(acceleration);
        c.command(&input, &mut qdot);
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        for _ in 0..10 {
            c.command(&input, &mut qdot);
        }
        let count = ALLOCATIONS.load(Ordering::Relaxed) - before;
        assert_eq!(
            count,
            0,
            "{controller} on {name} (limits {}): {count} allocations in 10 ticks",
            acceleration.is_some()
        );
    }
    let before = ALLOCATIONS.load(Ordering::Relaxed);
    model.forward_kinematics(&q, &mut poses).unwrap();
    model.jacobian_into(&poses, hand, &nalgebra::Vector3::zeros(), &mut jacobian).unwrap();
    assert_eq!(ALLOCATIONS.load(Ordering::Relaxed) - before, 0, "FK or Jacobian allocated");

    // Batch IK: every method, problems with and without given starts, random restarts.
    use reachlab::ik::{Chain, IkOptions, IkResult, IkSolver, METHODS, Method};
    let ur5 = RobotModel::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/ur5.urdf")).unwrap();
    let chain = Chain::new(&ur5, "base_link", "ee_link").unwrap();
    let targets: Vec<_> =
        (0..20).map(|k| chain.pose(&[0.1 * k as f64, -1.0, 1.0, 0.3, -0.2 * k as f64, 0.5])).collect();
    let starts = vec![vec![0.0; 6]; 3];
    for name in METHODS {
        let options = IkOptions { method: Method::parse(name, None).unwrap(), searches: 10, ..Default::default() };
        let mut solver = IkSolver::new(chain.clone(), options).unwrap();
        let mut result = IkResult::new(6);
        let before = ALLOCATIONS.load(Ordering::Relaxed);
        let mut iterations = 0;
        for t in &targets {
            solver.solve_into(t, &starts, &mut result).unwrap();
            iterations += result.iterations;
        }
        let count = ALLOCATIONS.load(Ordering::Relaxed) - before;
        assert_eq!(count, 0, "{name}: {count} allocations in {iterations} IK iterations");
    }
}
