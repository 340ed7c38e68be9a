//! Re-simulation from the file alone: every controller's recording replays bit for bit,
//! as do gym episodes; a changed header is found at the step it changes; a file from
//! another version or a damaged one says so.

use reachlab::RobotModel;
use reachlab::controllers::{CONTROLLERS, Controller, MinJerk, ParamValue, Qp, make_controller};
use reachlab::engine::replay::{Verdict, recorded_sim_config, verify};
use reachlab::engine::{Engine, run_episode};
use reachlab::gym::{ActionMode, Env, EnvConfig};
use reachlab::record::inspect;
use reachlab::sim::SimConfig;
use reachlab::tasks::{TASKS, make_task, make_task_with};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Records one episode of `task` with `config`; returns its steps.
fn record(config: SimConfig, task: &str, mut controller: Box<dyn Controller>, seed: u64, path: &Path) -> usize {
    let model = RobotModel::humanoid().unwrap();
    let mut engine = Engine::new(&model, make_task(task, &model).unwrap(), config).unwrap();
    run_episode(&mut engine, controller.as_mut(), seed, Some(path)).unwrap().steps
}

/// The setting `reachlab bench` compares with Pusher-v5 (the head a multibody of its own).
fn pusher_setting() -> SimConfig {
    SimConfig { dt: 0.05, substeps: 1, split_branches: true, ..SimConfig::default() }
}

fn identical(path: &Path, steps: usize) {
    assert_eq!(verify(path).unwrap(), Verdict::Identical { steps }, "{}", path.display());
}

#[test]
fn every_task_replays_bit_for_bit_with_its_recorded_parameters() {
    let out = dir("replay_tasks");
    let model = RobotModel::humanoid().unwrap();
    for (i, &task) in TASKS.iter().enumerate() {
        // A non-default time limit, so a task parameter the header forgets shows as a
        // different episode length; controllers taken in turn.
        let mut params: BTreeMap<String, String> = make_task(task, &model).unwrap().params().into_iter().collect();
        let limit: f64 = params["time_limit"].parse().unwrap();
        params.insert("time_limit".into(), format!("{}", (0.4 * limit).min(1.5)));
        let t = make_task_with(task, &model, &params).unwrap();
        let mut c = make_controller(CONTROLLERS[i % CONTROLLERS.len()], &model).unwrap();
        let mut engine = Engine::new(&model, t, SimConfig::default()).unwrap();
        let path = out.join(format!("{task}.mcap"));
        let steps = run_episode(&mut engine, c.as_mut(), i as u64, Some(&path)).unwrap().steps;
        identical(&path, steps);
    }
}

#[test]
fn episodes_with_split_branches_replay_bit_for_bit() {
    // The setting `reachlab bench` compares with Pusher-v5: the head is a multibody of
    // its own, which the recorded settings must bring back.
    let out = dir("replay_split");
    let model = RobotModel::humanoid().unwrap();
    for (task, controller) in [("gaze", "gaze"), ("push", "qp")] {
        let path = out.join(format!("{task}.mcap"));
        let steps = record(pusher_setting(), task, make_controller(controller, &model).unwrap(), 3, &path);
        identical(&path, steps);
    }
}

#[test]
fn a_header_gives_back_its_settings_and_switches_it_lacks_are_off() {
    // A non-default contact prediction and recycling too: replay must bring them back.
    let config = SimConfig { contact_prediction: 0.01, contact_recycling: true, ..pusher_setting() };
    let out = dir("replay_settings");
    let path = out.join("reach.mcap");
    let steps = record(config, "reach", make_controller("dls", &RobotModel::humanoid().unwrap()).unwrap(), 0, &path);
    identical(&path, steps);
    let mut header = inspect(&path).unwrap().header().unwrap().clone();
    assert_eq!(recorded_sim_config(&header).unwrap(), config);
    // A recording made before the hard stops, the split and the whole hand existed ran
    // without them, and with Rapier's own prediction distance and contact recycling.
    header.remove("sim.hard_joint_stops");
    header.remove("sim.split_branches");
    header.remove("sim.whole_hand");
    header.remove("sim.contact_prediction");
    header.insert("sim.contact_recycling".into(), "false".into());
    let fresh = recorded_sim_config(&header).unwrap();
    assert_eq!(
        fresh,
        SimConfig {
            hard_joint_stops: false,
            split_branches: false,
            whole_hand: false,
            contact_prediction: 0.02,
            contact_recycling: false,
            ..config
        }
    );
    header.remove("sim.contact_recycling");
    assert!(recorded_sim_config(&header).unwrap().contact_recycling, "an old recording ran with Rapier's recycling");
    header.insert("sim.warp_drive".into(), "1".into());
    let err = recorded_sim_config(&header).unwrap_err().to_string();
    assert!(err.contains("warp_drive") && err.contains("dt"), "{err}");
}

#[test]
fn every_controller_replays_bit_for_bit() {
    let out = dir("replay_controllers");
    let model = RobotModel::humanoid().unwrap();
    for &name in CONTROLLERS {
        let mut c = make_controller(name, &model).unwrap();
        // A non-default value of every parameter, so a parameter the header forgets shows.
        for p in c.params() {
            let value = match p.value {
                ParamValue::Switch(on) => (!on).to_string(),
                ParamValue::Number(x) => (x * 1.1 + 1e-3).to_string(),
            };
            c.set_params(&BTreeMap::from([(p.name.to_string(), value)])).unwrap();
        }
        let path = out.join(format!("{name}.mcap"));
        let steps = record(SimConfig::default(), "obstacle_pole", c, 2, &path);
        identical(&path, steps);
    }
    // A minimum-jerk wrapper around another controller, and a moving, contact-rich scene.
    let path = out.join("minjerk_qp.mcap");
    let minjerk_qp = Box::new(MinJerk::new(Qp::new(&model).unwrap(), &model).unwrap());
    let steps = record(SimConfig::default(), "push", minjerk_qp, 1, &path);
    identical(&path, steps);
    let path = out.join("moving.mcap");
    let steps = record(SimConfig::default(), "obstacle_moving", make_controller("detour", &model).unwrap(), 0, &path);
    identical(&path, steps);
}

#[test]
fn gym_episodes_replay_from_their_recorded_commands_including_later_ones_of_a_stream() {
    let out = dir("replay_gym");
    for mode in [ActionMode::JointVelocity, ActionMode::residual()] {
        let config = EnvConfig { record: Some(out.clone()), action: mode.clone(), ..EnvConfig::default() };
        let mut env = reachlab::make("gaze", config).unwrap();
        let mut steps = vec![];
        for episode in 0..2 {
            env.reset(if episode == 0 { Some(5) } else { None }).unwrap();
            let mut k = 0;
            for i in 0..30 {
                let a: Vec<f32> = (0..13).map(|j| ((i * 13 + j) % 7) as f32 / 3.0 - 1.0).collect();
                k += 1;
                let s = env.step(&a).unwrap();
                if s.terminated || s.truncated {
                    break;
                }
            }
            steps.push(k);
        }
        env.close().unwrap();
        for (episode, k) in steps.into_iter().enumerate() {
            identical(&out.join(format!("gaze_{}_ep{episode}.mcap", mode.name())), k);
        }
    }
    // The recorded commands are the input here, so what is compared is the motion they
    // caused: another episode of the stream under the same commands diverges.
    let moved = out.join("moved.mcap");
    std::fs::copy(out.join("gaze_joint_velocity_ep1.mcap"), &moved).unwrap();
    patch(&moved, b"episode_since_seed\x01\x00\x00\x001", b"episode_since_seed\x01\x00\x00\x000");
    match verify(&moved).unwrap() {
        Verdict::Diverged(d) => assert!(d.field.starts_with("position") || d.field.starts_with("velocity"), "{d:?}"),
        other => panic!("the first episode's start replayed as the second's: {other:?}"),
    }
    // A malformed count is an error that names it (it used to become 0).
    let bad = out.join("bad_count.mcap");
    std::fs::copy(out.join("gaze_joint_velocity_ep1.mcap"), &bad).unwrap();
    patch(&bad, b"episode_since_seed\x01\x00\x00\x001", b"episode_since_seed\x01\x00\x00\x00x");
    let err = verify(&bad).unwrap_err().to_string();
    assert!(err.contains("episode_since_seed") && err.contains("'x'"), "{err}");
}

/// Replaces `from` by `to` (same length) once in a file.
fn patch(path: &Path, from: &[u8], to: &[u8]) {
    let mut bytes = std::fs::read(path).unwrap();
    let at = bytes.windows(from.len()).position(|w| w == from).expect("pattern in the file");
    bytes[at..at + to.len()].copy_from_slice(to);
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn a_changed_header_another_version_and_damage_are_reported() {
    let out = dir("replay_bad");
    let model = RobotModel::humanoid().unwrap();
    let path = out.join("reach.mcap");
    record(SimConfig::default(), "reach", make_controller("dls", &model).unwrap(), 1, &path);
    // Another seed in the header: the start already differs.
    let seeded = out.join("seed.mcap");
    std::fs::copy(&path, &seeded).unwrap();
    patch(&seeded, b"seed\x01\x00\x00\x001", b"seed\x01\x00\x00\x002");
    match verify(&seeded).unwrap() {
        Verdict::Diverged(d) => assert_eq!((d.step, d.channel), (0, "/joint_states"), "{d:?}"),
        v => panic!("a changed seed replayed as {v:?}"),
    }
    // A changed controller gain: the first step differs (in its command, which the
    // acceleration limits cut to nearly the same first change, if not yet in position).
    let gain = out.join("gain.mcap");
    std::fs::copy(&path, &gain).unwrap();
    patch(&gain, b"controller.gain\x01\x00\x00\x005", b"controller.gain\x01\x00\x00\x006");
    match verify(&gain).unwrap() {
        Verdict::Diverged(d) => {
            assert!(d.step == 1 && (d.field.starts_with("position") || d.field.starts_with("command")), "{d:?}")
        }
        v => panic!("a changed gain replayed as {v:?}"),
    }
    // Another version.
    let old = out.join("old.mcap");
    std::fs::copy(&path, &old).unwrap();
    let version = env!("CARGO_PKG_VERSION").as_bytes();
    let mut other = version.to_vec();
    *other.last_mut().unwrap() = if *other.last().unwrap() == b'9' { b'8' } else { b'9' };
    patch(&old, version, &other);
    let e = verify(&old).unwrap_err().to_string();
    assert!(e.contains("recorded by reachlab") && e.contains("same version"), "{e}");
    // A truncated file: an error, not a panic.
    let cut = out.join("cut.mcap");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&cut, &bytes[..bytes.len() / 3]).unwrap();
    assert!(verify(&cut).is_err());
}

#[test]
fn the_replay_command_says_identical_or_where_it_diverges() {
    let out = dir("replay_cli");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_reachlab"))
        .args(["run", "--task", "press", "--episodes", "1", "--controller", "pinv", "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success());
    let file = out.join("press_pinv_seed0.mcap");
    let run = |args: &[&str]| std::process::Command::new(env!("CARGO_BIN_EXE_reachlab")).args(args).output().unwrap();
    let o = run(&["replay", file.to_str().unwrap(), "--verify"]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success() && text.starts_with("identical: ") && text.contains("steps"), "{text}");
    let again = out.join("again.mcap");
    let o = run(&["replay", file.to_str().unwrap(), "--out", again.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(run(&["replay", again.to_str().unwrap(), "--verify"]).status.success());
    patch(&file, b"controller.gain\x01\x00\x00\x005", b"controller.gain\x01\x00\x00\x004");
    let o = run(&["replay", file.to_str().unwrap()]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("diverges at step 1") && e.contains("/joint_states"), "{e}");
}

/// Every recording in `tests/fixtures/recordings` (made by main before the one-engine
/// redesign: every task, the three physics settings of docs/bench.md, the gym's three
/// action modes) re-simulates bit for bit: recordings stay replayable across changes of
/// the code that made them.
#[test]
fn recordings_made_before_the_engine_replay_bit_for_bit() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/recordings");
    let mut checked = 0;
    for folder in std::fs::read_dir(&root).unwrap() {
        let folder = folder.unwrap().path();
        if !folder.is_dir() {
            continue;
        }
        for file in std::fs::read_dir(&folder).unwrap() {
            let path = file.unwrap().path();
            if path.extension().is_some_and(|e| e == "mcap") {
                let verdict = verify(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                assert!(
                    matches!(verdict, Verdict::Identical { steps } if steps > 0),
                    "{}: {verdict:?}",
                    path.display()
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 33, "fixtures found under {}", root.display());
}

/// An edited episode summary is found: replay checks it against the re-simulated
/// episode's metrics (it used to go unnoticed).
#[test]
fn an_edited_episode_summary_is_a_divergence() {
    let out = dir("replay_summary");
    let model = RobotModel::humanoid().unwrap();
    let path = out.join("reach.mcap");
    let steps = record(SimConfig::default(), "reach", make_controller("dls", &model).unwrap(), 1, &path);
    identical(&path, steps);
    let mut bytes = std::fs::read(&path).unwrap();
    let key = b"min_error";
    let at = bytes.windows(key.len()).rposition(|w| w == key).expect("min_error in the summary") + key.len();
    let len = u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
    let last = at + 4 + len - 1;
    bytes[last] = if bytes[last] == b'1' { b'2' } else { b'1' };
    std::fs::write(&path, bytes).unwrap();
    match verify(&path).unwrap() {
        Verdict::Diverged(d) => assert!(d.channel == "episode_summary" && d.field.starts_with("min_error"), "{d:?}"),
        other => panic!("an edited summary replayed as {other:?}"),
    }
}

/// Every row of the old-recording tables names a parameter or setting that exists, and
/// a wrapper's recording takes the rows of what it wraps, two levels down.
#[test]
fn the_compat_tables_name_real_settings_and_reach_through_wrappers() {
    use reachlab::engine::compat::{CONTROLLER_PARAMETERS, TASK_SETTINGS, controller_parameter};
    let model = RobotModel::humanoid().unwrap();
    for &(name, param, _) in CONTROLLER_PARAMETERS {
        let c = make_controller(name, &model).unwrap();
        assert!(c.params().iter().any(|p| p.name == param), "{name} has no parameter {param}");
    }
    for &(task, field, value) in TASK_SETTINGS {
        let params = BTreeMap::from([(field.to_string(), value.to_string())]);
        reachlab::tasks::make_task_with(task, &model, &params).unwrap_or_else(|e| panic!("{task}.{field}: {e}"));
    }
    let around_detour = MinJerk::new(make_controller("detour", &model).unwrap(), &model).unwrap();
    assert_eq!(controller_parameter(&around_detour, "max_speed"), Some("0"));
    assert_eq!(controller_parameter(&around_detour, "aim_frequency"), Some("0"));
    assert_eq!(controller_parameter(&around_detour, "smoothing"), Some("0"));
    assert_eq!(controller_parameter(&around_detour, "gain"), None);
}
