//! Commands a real arm can execute: acceleration limits on every command
//! (`SimConfig::acceleration_limits`), with braking room before each stop.

use reachlab::controllers::make_controller;
use reachlab::engine::{Engine, run_episode};
use reachlab::model::{JointLimits, RobotChoice, acceleration};
use reachlab::sim::SimConfig;
use reachlab::tasks::make_task;

/// The default settings but executing every command however it chatters: these tests
/// measure a controller's own chatter, which the chatter stop would end the episode on.
fn every_command_executed() -> SimConfig {
    SimConfig { chatter_stop: false, ..SimConfig::default() }
}

const LIMITS: JointLimits = JointLimits { lower: -1.0, upper: 1.0, velocity: 2.0, effort: 10.0 };

#[test]
fn a_change_is_scaled_as_a_whole_so_the_step_keeps_its_direction() {
    let (previous, q, dt) = ([0.0, 0.0], [0.0, 0.0], 0.02);
    let mut command = [1.0, 0.5];
    // a = 10 rad/s² allows 0.2 rad/s a tick: the first joint's change limits both.
    assert!(acceleration::limit(&mut command, &previous, &q, &[LIMITS; 2], &[10.0, 10.0], dt));
    assert!((command[0] - 0.2).abs() < 1e-12 && (command[1] - 0.1).abs() < 1e-12, "{command:?}");
    // Within the limits nothing changes.
    let mut small = [0.1, -0.1];
    assert!(!acceleration::limit(&mut small, &previous, &q, &[LIMITS; 2], &[10.0, 10.0], dt));
    assert_eq!(small, [0.1, -0.1]);
}

#[test]
fn a_command_on_a_bound_within_rounding_does_not_freeze_the_others() {
    // The first joint was already commanded at its braking bound (the QP plans on it),
    // and lands on it again 1e-12 over: that is rounding, not a change to scale, so the
    // second joint still gets its whole change. Before, the factor was (hi − p)/change
    // ≈ 0 and every joint's command froze for the tick.
    let (q, dt, a) = ([0.9, 0.0], 0.02, 10.0);
    let hi = acceleration::braking_speed(LIMITS.upper - q[0], a, dt);
    let previous = [hi - 1e-15, 0.0];
    let mut command = [hi + 1e-12, 0.15];
    acceleration::limit(&mut command, &previous, &q, &[LIMITS; 2], &[a, a], dt);
    assert!(command[0] <= hi, "{command:?}");
    assert_eq!(command[1], 0.15, "the free joint's change was scaled: {command:?}");
}

#[test]
fn a_joint_driven_at_its_stop_brakes_in_time_and_never_passes_it() {
    // Full speed toward the upper stop every tick, integrated: the joint slows down and
    // stops at the stop, whatever the acceleration limit and period.
    for (a, dt) in [(5.0, 0.02), (20.0, 0.05), (50.0, 0.01), (2.0, 0.1)] {
        let (mut q, mut v) = (0.0f64, 0.0f64);
        let mut peak = 0.0f64;
        for _ in 0..2000 {
            let mut command = [LIMITS.velocity];
            acceleration::limit(&mut command, &[v], &[q], &[LIMITS], &[a], dt);
            peak = peak.max((command[0] - v).abs() / dt);
            v = command[0];
            q += v * dt;
            assert!(q <= LIMITS.upper + 1e-12, "a {a}, dt {dt}: q = {q} past the stop");
        }
        assert!(peak <= a * (1.0 + 1e-9), "a {a}: accelerated at {peak}");
        assert!(q > LIMITS.upper - 0.02, "a {a}, dt {dt}: stopped at {q}, short of the stop");
    }
}

#[test]
fn every_command_respects_the_robots_acceleration_limits_and_replays() {
    let model = RobotChoice::named("humanoid").load().unwrap();
    let limits = &model.roles().acceleration;
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("acceleration");
    for on in [false, true] {
        let sim = SimConfig { acceleration_limits: on, ..SimConfig::default() };
        let mut engine = Engine::new(&model, make_task("obstacle_window", &model).unwrap(), sim).unwrap();
        assert_eq!(engine.sim().acceleration_limits(), on.then_some(limits.as_slice()));
        let mut qp = make_controller("qp", &model).unwrap();
        let path = dir.join(format!("on_{on}.mcap"));
        let m = run_episode(&mut engine, qp.as_mut(), 3, Some(&path)).unwrap();
        let samples = reachlab::record::joint_states(&path).unwrap();
        let worst = samples
            .windows(2)
            .flat_map(|w| {
                (0..limits.len()).map(move |j| (w[1].command[j] - w[0].command[j]).abs() / sim.control_dt() / limits[j])
            })
            .fold(0.0f64, f64::max);
        eprintln!(
            "limits {on}: worst acceleration {worst:.2} × its limit, peak {:.0} rad/s², limited on {:.0} % of ticks",
            m.peak_command_acceleration,
            100.0 * m.acceleration_limited_fraction
        );
        if on {
            assert!(worst <= 1.0 + 1e-9, "a joint accelerated at {worst} × its limit");
            let verdict = reachlab::engine::replay::verify(&path).unwrap();
            assert!(matches!(verdict, reachlab::engine::replay::Verdict::Identical { .. }), "{verdict:?}");
        } else {
            assert!(worst > 2.0, "without the limits the QP swerves far faster ({worst} × a limit)");
            assert_eq!(m.acceleration_limited_fraction, 0.0);
        }
    }
}

#[test]
fn acceleration_limits_are_robot_data_and_bad_ones_are_named() {
    let panda = RobotChoice::named("panda").load().unwrap();
    assert_eq!(panda.roles().acceleration, reachlab::model::PANDA_ACCELERATION.to_vec());
    let ur5 = RobotChoice::named("ur5").load().unwrap();
    assert!(ur5.roles().acceleration.iter().all(|&a| a == reachlab::model::UR_ACCELERATION));
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/ur5.urdf");
    let bare = RobotChoice::named(urdf).load().unwrap();
    assert!(bare.roles().acceleration.iter().all(|&a| a == reachlab::model::DEFAULT_ACCELERATION));
    for (joint, a, says) in [("elbow_joint", -1.0, "not a positive finite"), ("elbow", 5.0, "joint 'elbow' not found")]
    {
        let profile = reachlab::RobotProfile { acceleration_limits: vec![(joint.into(), a)], ..bare.profile().clone() };
        let e = bare.clone().with_profile(profile).unwrap_err().to_string();
        assert!(e.contains(says), "{e}");
    }
}

#[test]
fn gym_actions_go_through_the_same_limits_and_say_so() {
    use reachlab::gym::{Env, EnvConfig};
    let config =
        EnvConfig { sim: SimConfig { acceleration_limits: true, ..SimConfig::default() }, ..EnvConfig::default() };
    let mut env = reachlab::make("reach", config).unwrap();
    env.reset(Some(0)).unwrap();
    let step = env.step(&[1.0; 13]).unwrap(); // full speed from rest: far over a·dt
    assert!(step.info.step.acceleration_limited);
    let step = env.step(&[-1.0; 13]).unwrap();
    assert!(step.info.step.acceleration_limited, "reversing at once is limited too");
    assert!(EnvConfig::default().sim.acceleration_limits, "on by default");
    let config =
        EnvConfig { sim: SimConfig { acceleration_limits: false, ..SimConfig::default() }, ..EnvConfig::default() };
    let mut free = reachlab::make("reach", config).unwrap();
    free.reset(Some(0)).unwrap();
    assert!(!free.step(&[1.0; 13]).unwrap().info.step.acceleration_limited, "unless turned off");
}

/// The QP plans with the limits the simulator enforces: under them its commands are
/// ones the limiter leaves alone (bar rounding), and it swerves through the window
/// without chatter (the must-hold: at most 3 reversals of a joint in any second),
/// unlike the QP as it was (no smoothing, no limits). Its `smoothing` and
/// `task_acceleration` cannot be negative.
#[test]
fn the_qp_plans_with_the_acceleration_limits_and_does_not_chatter() {
    let model = RobotChoice::named("humanoid").load().unwrap();
    let mut chatter = vec![];
    for now in [false, true] {
        let sim = SimConfig { acceleration_limits: now, ..every_command_executed() };
        let mut engine = Engine::new(&model, make_task("obstacle_window", &model).unwrap(), sim).unwrap();
        let mut qp = make_controller("qp", &model).unwrap();
        if !now {
            for (name, value) in [("smoothing", 0.0), ("damping", 1e-3)] {
                qp.set_param(name, value).unwrap();
            }
        }
        let (mut worst, mut limited) = (0.0f64, 0.0f64);
        for seed in 0..4 {
            let m = run_episode(&mut engine, qp.as_mut(), seed, None).unwrap();
            worst = worst.max(m.chatter_per_s);
            limited = limited.max(m.acceleration_limited_fraction);
            assert!(!now || m.peak_command_acceleration_ratio <= 1.0 + 1e-9, "{}", m.peak_command_acceleration_ratio);
        }
        if now {
            assert!(limited < 0.2, "the limiter changed {:.0} % of the QP's ticks", 100.0 * limited);
        }
        chatter.push(worst);
    }
    eprintln!("worst reversals of a joint in one second, the QP as it was / now: {chatter:?}");
    assert!(chatter[1] <= 3.0 && chatter[0] > 3.0, "{chatter:?}");
    for name in ["smoothing", "task_acceleration"] {
        let e = make_controller("qp", &model).unwrap().set_param(name, -1.0).unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
    }
}

/// The must-hold on the obstacle tasks, where the QP used to chatter (its dampers
/// switching, its optimum jumping between the corners of the acceleration bounds): at
/// most 3 reversals of a joint in any second, for the QP and the planner that drives it,
/// and at the unreachable target. Each part is needed: without the reference limit
/// (`task_acceleration = 0`) the QP chatters again on the wall, without its limit away
/// from dampers (`clear_task_acceleration = 0`) at the unreachable target, and the planner
/// whose point jumps from waypoint to waypoint (`aim_frequency = 0`) in the window.
#[test]
fn the_qp_and_the_planner_do_not_chatter_among_obstacles() {
    let model = RobotChoice::named("humanoid").load().unwrap();
    let worst = |task: &str, controller: &str, params: &[(&str, f64)], seeds: &[u64]| {
        let mut engine = Engine::new(&model, make_task(task, &model).unwrap(), every_command_executed()).unwrap();
        let mut c = make_controller(controller, &model).unwrap();
        for &(name, value) in params {
            c.set_param(name, value).unwrap();
        }
        seeds.iter().map(|&s| run_episode(&mut engine, c.as_mut(), s, None).unwrap().chatter_per_s).fold(0.0, f64::max)
    };
    for task in ["obstacle_wall", "obstacle_pole", "obstacle_window", "obstacle_moving"] {
        for controller in ["qp", "detour"] {
            let reversals = worst(task, controller, &[], &[0, 1, 2]);
            assert!(reversals <= 3.0, "{controller} on {task}: {reversals} reversals of a joint in one second");
        }
    }
    for (task, controller, param, seed) in [
        ("obstacle_wall", "qp", "task_acceleration", 0),
        ("unreachable", "qp", "clear_task_acceleration", 19),
        ("obstacle_window", "detour", "aim_frequency", 0),
    ] {
        let with = worst(task, controller, &[], &[seed]);
        let without = worst(task, controller, &[(param, 0.0)], &[seed]);
        assert!(
            with <= 3.0 && without > 3.0,
            "{controller} on {task} seed {seed}: {with} reversals, {without} without {param}"
        );
    }
    let e = make_controller("detour", &model).unwrap().set_param("aim_frequency", -1.0).unwrap_err().to_string();
    assert!(e.contains("aim_frequency"), "{e}");
}

/// Must hold on every eval episode: no joint is commanded faster than its acceleration
/// limit, whatever the controller and task (two seeds of every cell here; `reachlab
/// eval` shows the ratio for all 20 in its `of limit` column).
#[test]
fn every_controller_on_every_task_stays_within_the_acceleration_limits() {
    let model = RobotChoice::named("humanoid").load().unwrap();
    for task in reachlab::tasks::TASKS {
        let mut engine = Engine::new(&model, make_task(task, &model).unwrap(), every_command_executed()).unwrap();
        for controller in reachlab::controllers::CONTROLLERS {
            let mut c = make_controller(controller, &model).unwrap();
            for seed in 0..2 {
                let m = run_episode(&mut engine, c.as_mut(), seed, None).unwrap();
                assert!(
                    m.peak_command_acceleration_ratio <= 1.0 + 1e-9,
                    "{task}/{controller} seed {seed}: {} × a limit",
                    m.peak_command_acceleration_ratio
                );
            }
        }
    }
}

/// The QP's weights are tuned on the humanoid and scale with the arm: μ and λ with its
/// size s (the mean squared singular value of the hand Jacobian at rest, over the
/// humanoid's), A with √s (dls's A too), so a small arm is not damped into a crawl.
#[test]
fn the_qps_defaults_scale_with_the_size_of_the_arm() {
    use reachlab::controllers::{Qp, arm_size};
    let param = |c: &dyn reachlab::controllers::Controller, name: &str| {
        c.params().into_iter().find(|p| p.name == name).and_then(|p| p.value.as_f64()).unwrap()
    };
    let humanoid = RobotChoice::named("humanoid").load().unwrap();
    assert_eq!(arm_size(&humanoid).unwrap(), 1.0);
    let qp = make_controller("qp", &humanoid).unwrap();
    assert_eq!(param(qp.as_ref(), "damping"), Qp::DEFAULT_DAMPING);
    assert_eq!(param(qp.as_ref(), "smoothing"), Qp::DEFAULT_SMOOTHING);
    let panda = RobotChoice::named("panda").load().unwrap();
    let s = arm_size(&panda).unwrap();
    assert!(s > 0.2 && s < 1.0, "the Panda's hand Jacobian is smaller than the humanoid's: {s}");
    let qp = make_controller("qp", &panda).unwrap();
    assert!((param(qp.as_ref(), "damping") - Qp::DEFAULT_DAMPING * s).abs() < 1e-12);
    assert!((param(qp.as_ref(), "smoothing") - Qp::DEFAULT_SMOOTHING * s).abs() < 1e-12);
    assert!((param(qp.as_ref(), "task_acceleration") - Qp::DEFAULT_TASK_ACCELERATION * s.sqrt()).abs() < 1e-12);
    let clear = Qp::DEFAULT_CLEAR_TASK_ACCELERATION * s.sqrt();
    assert!((param(qp.as_ref(), "clear_task_acceleration") - clear).abs() < 1e-12);
    let dls = make_controller("dls", &panda).unwrap();
    let limit = reachlab::controllers::Dls::DEFAULT_TASK_ACCELERATION * s.sqrt();
    assert!((param(dls.as_ref(), "task_acceleration") - limit).abs() < 1e-12);
    let nullspace = make_controller("nullspace", &panda).unwrap();
    assert!((param(nullspace.as_ref(), "task_acceleration") - limit).abs() < 1e-12);
}

/// dls and nullspace limit their hand reference the same way, and damp it enough: at an
/// unreachable target the stretched arm no longer swings a joint every tick (seed 18
/// swung 50 times a second under both before).
#[test]
fn dls_and_nullspace_hold_the_stretched_arm_still_at_an_unreachable_target() {
    let model = RobotChoice::named("humanoid").load().unwrap();
    let mut engine = Engine::new(&model, make_task("unreachable", &model).unwrap(), every_command_executed()).unwrap();
    let limit = reachlab::controllers::Dls::DEFAULT_TASK_ACCELERATION;
    // nullspace needs its damping too: at the old λ = 0.02 the arm still swings.
    for (law, param, value, still) in [
        ("dls", "task_acceleration", limit, true),
        ("dls", "task_acceleration", 0.0, false),
        ("nullspace", "task_acceleration", limit, true),
        ("nullspace", "task_acceleration", 0.0, false),
        ("nullspace", "lambda", 0.02, false),
    ] {
        let mut c = make_controller(law, &model).unwrap();
        c.set_param(param, value).unwrap();
        let chatter = run_episode(&mut engine, c.as_mut(), 18, None).unwrap().chatter_per_s;
        assert_eq!(chatter <= 3.0, still, "{law} {param} = {value}: {chatter} reversals of a joint in a second");
    }
    for law in ["dls", "nullspace"] {
        let e = make_controller(law, &model).unwrap().set_param("task_acceleration", -1.0).unwrap_err().to_string();
        assert!(e.contains("task_acceleration"), "{e}");
    }
    let e = make_controller("todorov", &model).unwrap().set_param("task_acceleration", 1.0).unwrap_err().to_string();
    assert!(e.contains("task_acceleration") && e.contains("gain"), "todorov has no reference to limit: {e}");
}

/// minjerk bounds its reference's peak hand speed (`max_speed`, 1.2 m/s on the humanoid):
/// the 1-s movement to a target 0.9 m away asked 1.875 D/T ≈ 1.7 m/s, and the stretched
/// arm swung between its velocity limits (`unreachable` seed 6: 5 reversals of a joint in
/// a second). A long movement now takes longer; a short one keeps its second.
#[test]
fn minjerk_lengthens_a_long_movement_so_the_stretched_arm_does_not_swing() {
    use reachlab::controllers::{Dls, MinJerk};
    let model = RobotChoice::named("humanoid").load().unwrap();
    let minjerk = MinJerk::new(Dls::new(&model).unwrap(), &model).unwrap();
    assert_eq!(minjerk.movement_time(0.3), 1.0);
    assert!((minjerk.movement_time(0.9) - 1.875 * 0.9 / 1.2).abs() < 1e-12);
    let mut engine = Engine::new(&model, make_task("unreachable", &model).unwrap(), every_command_executed()).unwrap();
    for (max_speed, still) in [(MinJerk::<Dls>::DEFAULT_MAX_SPEED, true), (0.0, false)] {
        let mut c = make_controller("minjerk", &model).unwrap();
        c.set_param("max_speed", max_speed).unwrap();
        let chatter = run_episode(&mut engine, c.as_mut(), 6, None).unwrap().chatter_per_s;
        assert_eq!(chatter <= 3.0, still, "max_speed {max_speed}: {chatter} reversals of a joint in a second");
    }
    let e = make_controller("minjerk", &model).unwrap().set_param("max_speed", -1.0).unwrap_err().to_string();
    assert!(e.contains("max_speed"), "{e}");
}

/// `push` moves its hand reference smoothly (`aim_frequency`): a phase change or a re-aim
/// at the moving cube used to be a step that every law turned into a jump of its command
/// (transpose reversed a joint 7 times in a second on seed 11); now the reference moves
/// less than a centimetre a tick and the command no longer chatters.
#[test]
fn push_moves_its_hand_reference_smoothly_and_its_laws_do_not_chatter() {
    let model = RobotChoice::named("humanoid").load().unwrap();
    for (frequency, smooth) in [("8", true), ("0", false)] {
        let params = std::collections::BTreeMap::from([("aim_frequency".to_string(), frequency.to_string())]);
        let task = reachlab::tasks::make_task_with("push", &model, &params).unwrap();
        let mut engine = Engine::new(&model, task, every_command_executed()).unwrap();
        let mut transpose = make_controller("transpose", &model).unwrap();
        let mut rng = <reachlab::tasks::TaskRng as rand::SeedableRng>::seed_from_u64(11);
        engine.reset(&mut rng, 11, 0, transpose.as_mut(), &mut ()).unwrap();
        let mut before = engine.task().goal().hand_position.unwrap();
        let mut largest_step = 0.0f64;
        while engine.is_running() {
            engine.step(transpose.as_mut(), &mut ()).unwrap();
            let now = engine.task().goal().hand_position.unwrap();
            largest_step = largest_step.max((now - before).norm());
            before = now;
        }
        let chatter = engine.metrics().chatter_per_s;
        assert_eq!(
            largest_step < 0.01,
            smooth,
            "aim_frequency {frequency}: the reference moved {largest_step} m in a tick"
        );
        assert_eq!(chatter <= 3.0, smooth, "aim_frequency {frequency}: {chatter} reversals of a joint in a second");
    }
    let bad = std::collections::BTreeMap::from([("aim_frequency".to_string(), "-1".to_string())]);
    let e = reachlab::tasks::make_task_with("push", &model, &bad).err().unwrap().to_string();
    assert!(e.contains("aim_frequency") && e.contains("≥ 0"), "{e}");
}

/// The smoothed point is the exact critically damped response: two half steps are one
/// whole step, a step of the target is 95 % covered in 4.74/ω s and never overshot, and
/// ω = 0 jumps.
#[test]
fn a_smooth_point_is_the_exact_critically_damped_response() {
    use nalgebra::Vector3;
    use reachlab::scene::SmoothPoint;
    let target = Vector3::new(0.1, 0.0, 0.0);
    let (mut halves, mut whole) = (SmoothPoint::at_rest(Vector3::zeros()), SmoothPoint::at_rest(Vector3::zeros()));
    let omega = 8.0;
    let mut peak = 0.0f64;
    for _ in 0..30 {
        halves.follow(target, omega, 0.01);
        halves.follow(target, omega, 0.01);
        whole.follow(target, omega, 0.02);
        assert!((halves.position - whole.position).norm() < 1e-12 && (halves.velocity - whole.velocity).norm() < 1e-12);
        peak = peak.max(whole.position.x);
    }
    assert!(peak <= target.x, "overshot: {peak}");
    let mut step = SmoothPoint::at_rest(Vector3::zeros());
    step.follow(target, omega, 4.74 / omega);
    assert!((step.position.x / target.x - 0.95).abs() < 0.01, "{}", step.position.x / target.x);
    let mut jump = SmoothPoint::at_rest(Vector3::zeros());
    assert_eq!(jump.follow(target, 0.0, 0.02), target);
    assert_eq!(jump.velocity, Vector3::zeros());
}
