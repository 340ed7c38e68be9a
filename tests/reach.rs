//! The transpose push-to-goal controller on seeded reach episodes, and the parts of the
//! controller contract every controller must keep.

use reachlab::RobotModel;
use reachlab::controllers::{ControlInput, ControlStatus, make_controller};
use reachlab::engine::{Engine, run_episode};
use reachlab::scene::Goal;
use reachlab::sim::SimConfig;
use reachlab::tasks::{Outcome, make_task};

#[test]
fn transpose_succeeds_on_at_least_90_percent_of_20_seeded_reaches() {
    let model = RobotModel::humanoid().unwrap();
    let mut engine = Engine::new(&model, make_task("reach", &model).unwrap(), SimConfig::default()).unwrap();
    let mut controller = make_controller("transpose", &model).unwrap();
    let mut successes = 0;
    for seed in 0..20 {
        let m = run_episode(&mut engine, controller.as_mut(), seed, None).unwrap();
        assert!(m.max_limit_violation_rad <= 2e-3, "seed {seed}: limit violated by {}", m.max_limit_violation_rad);
        if m.success {
            successes += 1;
            assert!(m.final_error <= 0.02 && m.time_to_success_s.is_some());
            assert_eq!(m.outcome, Outcome::Terminated { success: true });
        } else {
            assert_eq!(m.outcome, Outcome::Truncated);
        }
    }
    assert!(successes >= 18, "only {successes}/20 reaches succeeded");
}

#[test]
fn different_seeds_draw_different_targets_and_the_same_seed_the_same() {
    let model = RobotModel::humanoid().unwrap();
    let mut engine = Engine::new(&model, make_task("reach", &model).unwrap(), SimConfig::default()).unwrap();
    let mut c = make_controller("transpose", &model).unwrap();
    let a = run_episode(&mut engine, c.as_mut(), 1, None).unwrap();
    let goal_a = engine.task().goal().clone();
    let b = run_episode(&mut engine, c.as_mut(), 1, None).unwrap();
    assert_eq!(engine.task().goal(), &goal_a);
    assert_eq!((a.steps, a.final_error.to_bits()), (b.steps, b.final_error.to_bits()));
    run_episode(&mut engine, c.as_mut(), 2, None).unwrap();
    assert_ne!(engine.task().goal(), &goal_a);
}

#[test]
fn commands_respect_velocity_limits_and_a_missing_target_is_infeasible() {
    let model = RobotModel::humanoid().unwrap();
    let mut c = make_controller("transpose", &model).unwrap();
    c.set_param("gain", 1e6).unwrap();
    let q = model.mid_configuration();
    let qd = vec![0.0; model.dof()];
    let mut poses = model.new_link_poses();
    model.forward_kinematics(&q, &mut poses).unwrap();
    let far = Goal { hand_position: Some(nalgebra::Vector3::new(2.0, -2.0, 3.0)), ..Goal::default() };
    let mut cmd = vec![0.0; model.dof()];
    let input = ControlInput::kinematic(&model, &q, &qd, &poses, &far, 0.02);
    let report = c.command(&input, &mut cmd);
    assert_eq!(report.status, ControlStatus::Saturated);
    for (v, lim) in cmd.iter().zip(model.limits()) {
        assert!(v.abs() <= lim.velocity + 1e-12, "{v} beyond {}", lim.velocity);
    }
    let none = Goal::default();
    let input = ControlInput { goal: &none, ..input };
    let report = c.command(&input, &mut cmd);
    assert_eq!(report.status, ControlStatus::Infeasible);
    assert!(cmd.iter().all(|&v| v == 0.0));
    assert!(c.set_param("gain", -1.0).is_err());
    let err = c.set_param("gian", 1.0).unwrap_err().to_string();
    assert!(err.contains("unknown parameter 'gian'") && err.contains("gain"), "{err}");
}

#[test]
fn invalid_reach_configs_are_rejected_by_field() {
    use reachlab::tasks::{Reach, ReachConfig};
    let model = RobotModel::humanoid().unwrap();
    let cases = [
        (ReachConfig { time_limit: f64::INFINITY, ..ReachConfig::default() }, "time_limit"),
        (ReachConfig { start_noise: f64::NAN, ..ReachConfig::default() }, "start_noise"),
        (ReachConfig { radius: [0.5, 0.3], ..ReachConfig::default() }, "radius"),
        (ReachConfig { tolerance: 0.0, ..ReachConfig::default() }, "tolerance"),
    ];
    for (config, field) in cases {
        let err = Reach::new(&model, config).unwrap_err().to_string();
        assert!(err.contains(&format!("reach task config {field}")), "{err}");
    }
    // A sector entirely below the minimum height can never produce a target.
    let impossible = ReachConfig { elevation: [-1.5, -1.4], min_height: 1.2, ..ReachConfig::default() };
    let mut engine =
        Engine::new(&model, Box::new(Reach::new(&model, impossible).unwrap()), SimConfig::default()).unwrap();
    let mut c = make_controller("transpose", &model).unwrap();
    let err = run_episode(&mut engine, c.as_mut(), 0, None).unwrap_err().to_string();
    assert!(
        err.contains(
            "no target the hand can reach (position IK within 5 mm from the start or the rest posture) in 1000 draws"
        ),
        "{err}"
    );
}

#[test]
fn the_hold_lasts_the_full_hold_time() {
    // With a 10 m radius the hand is inside from the first sample (t = 0.02 s). Success
    // needs hold_time = 0.25 s measured from there: at t = 0.28 s, step 14, not step 13.
    use reachlab::tasks::{Reach, ReachConfig};
    let model = RobotModel::humanoid().unwrap();
    let mut engine = Engine::new(
        &model,
        Box::new(Reach::new(&model, ReachConfig { tolerance: 10.0, ..ReachConfig::default() }).unwrap()),
        SimConfig::default(),
    )
    .unwrap();
    let mut c = make_controller("transpose", &model).unwrap();
    let m = run_episode(&mut engine, c.as_mut(), 0, None).unwrap();
    assert!(m.success);
    assert_eq!(m.steps, 14);
}

#[test]
fn episodes_report_how_far_the_hard_stops_put_joints_back() {
    // At dt 0.05 the unreachable task's arm, stretched against its stops, gets pushed past
    // them within a step; the hard stops put it back and the episode reports by how much.
    let model = RobotModel::humanoid().unwrap();
    let mut controller = make_controller("dls", &model).unwrap();
    let coarse = SimConfig { dt: 0.05, substeps: 1, ..SimConfig::default() };
    let mut episode = |hard_joint_stops| {
        let task = make_task("unreachable", &model).unwrap();
        let mut engine = Engine::new(&model, task, SimConfig { hard_joint_stops, ..coarse }).unwrap();
        run_episode(&mut engine, controller.as_mut(), 1, None).unwrap()
    };
    let stopped = episode(true);
    assert!(stopped.max_stop_correction_rad > 1e-5, "{}", stopped.max_stop_correction_rad);
    assert!(stopped.max_limit_violation_rad <= 2e-3, "{}", stopped.max_limit_violation_rad);
    let summary = stopped.to_map(); // what the recording's episode summary holds
    let recorded: f64 = summary.get("max_stop_correction_rad").and_then(|v| v.parse().ok()).unwrap();
    assert_eq!(recorded, stopped.max_stop_correction_rad);
    let free = episode(false);
    assert_eq!(free.max_stop_correction_rad, 0.0);
    assert!(free.max_limit_violation_rad > 0.0, "without the stops the step leaves the joint past its stop");
}

/// A robot standing elsewhere (its profile's base) reaches as well: targets are drawn
/// about its own shoulder, so they move with it, and its recording, which carries the
/// profile, replays bit for bit.
#[test]
fn a_moved_robot_reaches_targets_about_its_own_shoulder_and_replays() {
    let home = RobotModel::humanoid().unwrap();
    let base = reachlab::model::Base { xyz: [0.0, 0.3, 0.0], rpy: [0.0, 0.0, 0.0] };
    let moved = home.clone().with_profile(reachlab::RobotProfile { base, ..home.profile().clone() }).unwrap();
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("reach_moved");
    let mut dls = make_controller("dls", &moved).unwrap();
    let mut successes = 0;
    for seed in 0..5 {
        let mut at_home = Engine::new(&home, make_task("reach", &home).unwrap(), SimConfig::default()).unwrap();
        let mut there = Engine::new(&moved, make_task("reach", &moved).unwrap(), SimConfig::default()).unwrap();
        run_episode(&mut at_home, dls.as_mut(), seed, None).unwrap();
        let path = dir.join(format!("moved{seed}.mcap"));
        let m = run_episode(&mut there, dls.as_mut(), seed, Some(&path)).unwrap();
        successes += usize::from(m.success);
        let shift = there.task().goal().hand_position.unwrap() - at_home.task().goal().hand_position.unwrap();
        assert!(
            (shift - nalgebra::Vector3::new(0.0, 0.3, 0.0)).norm() < 1e-9,
            "seed {seed}: target moved by {shift:?}"
        );
        let verdict = reachlab::engine::replay::verify(&path).unwrap();
        assert_eq!(verdict, reachlab::engine::replay::Verdict::Identical { steps: m.steps }, "seed {seed}");
    }
    assert!(successes >= 4, "{successes}/5 reaches from the moved base");
}
