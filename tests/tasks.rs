//! The task conformance suite (dm_control style), run over every registered task: the
//! outputs match the declared spec, a seed fixes the rollout bit for bit, seeds differ,
//! rewards are finite, no observation entry is constant,
//! and each task has a controller that solves it.

use rand::SeedableRng;
use reachlab::RobotModel;
use reachlab::controllers::{Controller, make_controller};
use reachlab::engine::{Engine, Observer, StepEvent, run_episode};
use reachlab::sim::SimConfig;
use reachlab::tasks::{ERROR_UNITS, Outcome, TASKS, Task, TaskRng, make_task, make_task_with};

/// One rollout of up to `max_steps` control steps: its outcome, per-step rewards, the
/// observations (reset first), a hash of every state, and the initial configuration.
struct Rollout {
    outcome: Outcome,
    rewards: Vec<Vec<f64>>,
    observations: Vec<Vec<f64>>,
    hash: u64,
    q0: Vec<f64>,
    success: bool,
    /// Per step: whether the simulator reported a robot–scene contact, and the
    /// robot's clearance from the scene after the step (m, from parry).
    scene_contacts: Vec<(bool, f64)>,
}

/// FNV-1a over the bits of a stream of numbers.
fn fnv(hash: &mut u64, values: &[f64]) {
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            *hash ^= u64::from(b);
            *hash = hash.wrapping_mul(0x100_0000_01b3);
        }
    }
}

/// Collects what the engine's steps show: rewards, the task's observations, the state
/// hash and the contacts against parry's clearance.
struct Collect<'a> {
    out: &'a mut Rollout,
}

impl Observer for Collect<'_> {
    fn on_step(&mut self, e: &StepEvent) -> reachlab::Result<()> {
        let f = &e.frame;
        assert!(f.rewards.iter().all(|r| r.is_finite()), "rewards not all finite: {:?}", f.rewards);
        fnv(&mut self.out.hash, f.q);
        fnv(&mut self.out.hash, f.qd);
        fnv(&mut self.out.hash, f.rewards);
        self.out.rewards.push(f.rewards.to_vec());
        self.out.outcome = e.outcome;
        Ok(())
    }
}

/// Up to `max_steps` control steps of the engine from `seed`.
fn rollout(engine: &mut Engine, controller: &mut dyn Controller, seed: u64, max_steps: usize) -> Rollout {
    let observe = |task: &dyn Task| {
        let mut o = vec![f64::NAN; task.observation_names().len()];
        task.observe(&mut o);
        assert!(o.iter().all(|v| v.is_finite()), "{}: observation not all written or not finite: {o:?}", task.name());
        o
    };
    let mut out = Rollout {
        outcome: Outcome::Running,
        rewards: vec![],
        observations: vec![],
        hash: 0xcbf2_9ce4_8422_2325,
        q0: vec![],
        success: false,
        scene_contacts: vec![],
    };
    let mut rng = TaskRng::seed_from_u64(seed);
    engine.reset(&mut rng, seed, 0, controller, &mut Collect { out: &mut out }).unwrap();
    out.q0 = engine.q().to_vec();
    out.observations.push(observe(engine.task()));
    while engine.is_running() && engine.steps() < max_steps {
        engine.step(controller, &mut Collect { out: &mut out }).unwrap();
        out.observations.push(observe(engine.task()));
        let sim = engine.sim();
        out.scene_contacts.push((sim.contacts().robot_scene_pairs > 0, sim.scene_clearance()));
    }
    out.success = engine.task().success();
    out
}

fn setup(name: &str) -> (RobotModel, Engine, Box<dyn Controller>) {
    let model = RobotModel::humanoid().unwrap();
    let engine = Engine::new(&model, make_task(name, &model).unwrap(), SimConfig::default()).unwrap();
    let controller = make_controller(reachlab::eval::best_controller(name), &model).unwrap();
    (model, engine, controller)
}

#[test]
fn every_task_declares_a_consistent_spec() {
    let model = RobotModel::humanoid().unwrap();
    for &name in TASKS {
        let task = make_task(name, &model).unwrap();
        assert_eq!(task.name(), name);
        assert!(!task.description().is_empty() && task.time_limit() > 0.0, "{name}");
        assert!(!task.params().is_empty(), "{name}: no parameters listed");
        for (what, names) in [("reward terms", task.reward_terms()), ("observation names", task.observation_names())] {
            assert!(!names.is_empty(), "{name}: no {what}");
            let mut sorted = names.to_vec();
            sorted.sort_unstable();
            sorted.dedup();
            assert_eq!(sorted.len(), names.len(), "{name}: duplicate {what}: {names:?}");
        }
        assert!(ERROR_UNITS.contains(&task.error_unit()), "{name}: unit {}", task.error_unit());
    }
}

#[test]
fn the_same_seed_gives_a_bit_identical_rollout_and_other_seeds_differ() {
    for &name in TASKS {
        let (_, mut engine, mut c) = setup(name);
        let a = rollout(&mut engine, c.as_mut(), 7, 40);
        let b = rollout(&mut engine, c.as_mut(), 7, 40);
        assert_eq!(a.hash, b.hash, "{name}: seed 7 twice gave different rollouts");
        assert_eq!(a.observations, b.observations, "{name}");
        let other = rollout(&mut engine, c.as_mut(), 8, 40);
        assert!(
            other.q0 != a.q0 || other.observations[0] != a.observations[0],
            "{name}: seeds 7 and 8 start from the same state"
        );
    }
}

/// A golden hash of one rollout: physics, controller and task together. Re-mint it only
/// on purpose (a deliberate change of the dynamics, a controller or a task), by running
/// this test and copying the hash it prints.
#[test]
fn one_rollout_matches_its_golden_hash() {
    const GOLDEN: u64 = 0xef304e998ee50aa3;
    let (_, mut engine, mut c) = setup("obstacle_pole");
    let r = rollout(&mut engine, c.as_mut(), 3, 100);
    assert_eq!(r.hash, GOLDEN, "the obstacle_pole/qp seed-3 rollout changed: hash {:#018x}", r.hash);
}

#[test]
fn no_observation_entry_is_constant_across_seeds() {
    for &name in TASKS {
        let (_, mut engine, mut c) = setup(name);
        let mut samples: Vec<Vec<f64>> = vec![];
        for seed in 0..3 {
            let r = rollout(&mut engine, c.as_mut(), seed, 1000);
            samples.extend(r.observations.iter().take(80).cloned());
        }
        for (i, entry) in engine.task().observation_names().iter().enumerate() {
            let first = samples[0][i];
            assert!(samples.iter().any(|o| o[i] != first), "{name}: observation {entry} is always {first}");
        }
    }
}

#[test]
fn every_task_has_a_controller_that_succeeds_on_at_least_80_percent() {
    for &name in TASKS {
        let (_, mut engine, mut c) = setup(name);
        let successes = (0..5).filter(|&s| run_episode(&mut engine, c.as_mut(), s, None).unwrap().success);
        let successes = successes.count();
        assert!(successes >= 4, "{name}: {} succeeded on only {successes}/5", reachlab::eval::best_controller(name));
    }
}

#[test]
fn pushing_toward_the_goal_fails_behind_a_wall_where_planning_succeeds() {
    let model = RobotModel::humanoid().unwrap();
    let mut engine = Engine::new(&model, make_task("obstacle_wall", &model).unwrap(), SimConfig::default()).unwrap();
    let mut push = make_controller("transpose", &model).unwrap();
    let runs: Vec<_> = (0..5).map(|s| run_episode(&mut engine, push.as_mut(), s, None).unwrap()).collect();
    assert!(runs.iter().filter(|m| m.success).count() <= 1, "transpose got around the wall");
    assert!(runs.iter().all(|m| m.contact_steps > 0), "transpose should end up against the wall");
}

#[test]
fn tracking_tasks_run_to_their_time_limit() {
    for name in ["gaze", "track"] {
        let (_, mut engine, mut c) = setup(name);
        let m = run_episode(&mut engine, c.as_mut(), 0, None).unwrap();
        assert_eq!(m.outcome, Outcome::Truncated, "{name}");
        assert!(m.success && (m.sim_time_s - engine.task().time_limit()).abs() < 1e-9, "{name}: {m:?}");
        assert_eq!(m.time_to_success_s, None, "{name}: scored at the limit, no time to success");
    }
}

#[test]
fn the_ball_falls_and_the_cube_moves_in_the_simulation() {
    let (_, mut engine, mut c) = setup("obstacle_moving");
    rollout(&mut engine, c.as_mut(), 0, 1);
    let start = engine.sim().objects().iter().find(|o| o.id == "ball").unwrap().pose.translation.z;
    rollout(&mut engine, c.as_mut(), 0, 25);
    let later = engine.sim().objects().iter().find(|o| o.id == "ball").unwrap().pose.translation.z;
    assert!((start - later - 0.5 * 0.48).abs() < 0.02, "the ball fell {} m in 0.48 s", start - later);
    let (_, mut engine, mut c) = setup("push");
    let r = rollout(&mut engine, c.as_mut(), 1, 1000);
    let (first, last) = (&r.observations[0], r.observations.last().unwrap());
    assert!(r.success && ((first[0] - last[0]).powi(2) + (first[1] - last[1]).powi(2)).sqrt() > 0.05);
}

/// The farthest a link was from the scene (m, from parry) after a step that reported a
/// robot–scene contact, over seeds 0–9 of `task` under `dls` (without its reference
/// limit, and `push` with its reference jumping from point to point at the hand frame's
/// fixed height: the drivers the figures below were measured with; this checks the
/// contacts, not the law or the task).
fn farthest_reported_touch(task: &str, config: SimConfig) -> f64 {
    let model = RobotModel::humanoid().unwrap();
    let unsmoothed = std::collections::BTreeMap::from([
        ("aim_frequency".to_string(), "0".to_string()),
        ("hand_clearance".to_string(), "null".to_string()),
    ]);
    let params = if task == "push" { unsmoothed } else { Default::default() };
    let mut engine = Engine::new(&model, make_task_with(task, &model, &params).unwrap(), config).unwrap();
    let mut c = make_controller("dls", &model).unwrap();
    c.set_param("task_acceleration", 0.0).unwrap();
    let rollouts = (0..10).map(|seed| rollout(&mut engine, c.as_mut(), seed, 1000));
    rollouts.flat_map(|r| r.scene_contacts).filter(|c| c.0).map(|c| c.1).fold(f64::NEG_INFINITY, f64::max)
}

/// A robot–scene contact the simulator reports is a touch: after every step that reports
/// one, a link is near the scene. At dt 0.01 (the solver stops a link about 1 mm short
/// of a surface) within 2 mm; at the default one physics step of 0.02 s within 5 mm
/// (measured 3.8 mm in `push`, 4.3 mm in `obstacle_pole`: a speculative contact pushes
/// over a longer step before the shapes meet). With Rapier's contact recycling
/// (`SimConfig::contact_recycling`) stale contact points push on links farther away
/// (7–29 mm), and the obstacle tasks count that as a collision.
#[test]
fn a_reported_scene_contact_is_a_touch() {
    let fine = SimConfig { dt: 0.01, substeps: 2, split_branches: false, ..SimConfig::default() };
    let recycling = SimConfig { contact_recycling: true, ..SimConfig::default() };
    for task in ["obstacle_moving", "obstacle_pole", "push"] {
        let far = farthest_reported_touch(task, SimConfig::default());
        assert!(far < 5e-3, "{task}: a contact was reported with every link {:.1} mm from the scene", 1e3 * far);
        let near = farthest_reported_touch(task, fine);
        assert!(near < 2e-3, "{task} at dt 0.01: a contact {:.1} mm from the scene", 1e3 * near);
        let stale = farthest_reported_touch(task, recycling);
        assert!(stale > 6e-3, "{task}: with recycling, the farthest reported touch was {:.1} mm", 1e3 * stale);
    }
}

#[test]
fn invalid_task_names_and_configs_are_clear_errors() {
    let model = RobotModel::humanoid().unwrap();
    let e = make_task("reech", &model).err().unwrap().to_string();
    assert!(e.contains("reech") && e.contains("obstacle_wall") && e.contains("push"), "{e}");
    let bad = reachlab::tasks::ReachConfig { tolerance: -1.0, ..reachlab::tasks::ReachConfig::pose() };
    let e = reachlab::tasks::Reach::new(&model, bad).err().unwrap().to_string();
    assert!(e.contains("reach_pose") && e.contains("tolerance") && e.contains("> 0"), "{e}");
    let bad = reachlab::tasks::PushConfig { mass: f64::NAN, ..Default::default() };
    let e = reachlab::tasks::Push::new(&model, bad).err().unwrap().to_string();
    assert!(e.contains("mass"), "{e}");
}

#[test]
fn a_moving_scene_is_republished_in_the_recording() {
    let (_, mut engine, mut c) = setup("obstacle_moving");
    let dir = std::env::temp_dir().join(format!("reachlab-tasks-{}", std::process::id()));
    let path = dir.join("moving.mcap");
    let m = run_episode(&mut engine, c.as_mut(), 0, Some(&path)).unwrap();
    let info = reachlab::record::inspect(&path).unwrap();
    assert_eq!(info.count("/scene") as usize, m.steps + 1, "one scene per step plus the initial one");
    let header = info.header().unwrap();
    assert_eq!(header.get("task").map(String::as_str), Some("obstacle_moving"));
    assert_eq!(header.get("task.layout").map(String::as_str), Some("Moving"));
    std::fs::remove_dir_all(dir).ok();
}

/// The window's hole fits the robot's wrist: on the humanoid it is the 0.2 m hole it
/// always was (the same scene, object for object, with `fit_window` off), on the Panda
/// it is wider; a recording made before `fit_window` rebuilds its task without it.
#[test]
fn the_window_hole_fits_the_wrist_and_stays_the_humanoids_on_the_humanoid() {
    let scene = |model: &RobotModel, fit: bool| {
        let params = std::collections::BTreeMap::from([("fit_window".to_string(), fit.to_string())]);
        let mut task = make_task_with("obstacle_window", model, &params).unwrap();
        let mut sim = reachlab::sim::Sim::new(model, SimConfig::default()).unwrap();
        let mut q = vec![0.0; model.dof()];
        task.reset(&mut TaskRng::seed_from_u64(3), &mut sim, &mut q).unwrap();
        let window: Vec<String> =
            sim.objects().iter().filter(|o| o.id.starts_with("window")).map(|o| format!("{o:?}")).collect();
        assert_eq!(window.len(), 4);
        window
    };
    let humanoid = RobotModel::humanoid().unwrap();
    assert_eq!(scene(&humanoid, true), scene(&humanoid, false));
    let panda = reachlab::model::RobotChoice::named("panda").load().unwrap();
    assert_ne!(scene(&panda, true), scene(&panda, false));
    let mut recorded = std::collections::BTreeMap::new();
    reachlab::engine::compat::fill_task_settings("obstacle_window", &mut recorded);
    assert_eq!(recorded.get("fit_window").map(String::as_str), Some("false"));
}

/// Press and slide hold the tool pointing into the table: the goal turns the Panda's
/// approach axis (its hand's +z) straight down. With `hold_orientation` off, as in a
/// recording made before it, the goal asks for no orientation, and such a recording
/// rebuilds the contact law it ran: the hand aimed at the point itself, the law reading
/// the force filtered at 0.1 s.
#[test]
fn press_and_slide_hold_the_tool_pointing_into_the_table() {
    let panda = reachlab::model::RobotChoice::named("panda").load().unwrap();
    let axis = panda.approach_axis(panda.roles().hand).unwrap().expect("the Panda's hand has an approach axis");
    assert!((axis - nalgebra::Vector3::z()).norm() < 1e-12, "{axis}");
    for name in ["press", "slide"] {
        for hold in [true, false] {
            let params = std::collections::BTreeMap::from([("hold_orientation".to_string(), hold.to_string())]);
            let mut task = make_task_with(name, &panda, &params).unwrap();
            let mut sim = reachlab::sim::Sim::new(&panda, SimConfig::default()).unwrap();
            let mut q = vec![0.0; panda.dof()];
            task.reset(&mut TaskRng::seed_from_u64(5), &mut sim, &mut q).unwrap();
            match task.goal().hand_orientation {
                Some(r) if hold => assert!((r * axis + nalgebra::Vector3::z()).norm() < 1e-9, "{name}: {r}"),
                None if !hold => {}
                other => panic!("{name}, hold_orientation {hold}: {other:?}"),
            }
        }
        let mut recorded = std::collections::BTreeMap::new();
        reachlab::engine::compat::fill_task_settings(name, &mut recorded);
        for (field, value) in [("standoff", "0.0"), ("control_filter", "0.1"), ("hold_orientation", "false")] {
            assert_eq!(recorded.get(field).map(String::as_str), Some(value), "{name}.{field}");
        }
    }
}
