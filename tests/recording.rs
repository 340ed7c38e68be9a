//! Recordings read back with the Rust `mcap` reader: every message on every channel
//! decodes, counts are as expected, the same seed gives byte-identical payloads, and
//! damaged files get clear errors instead of panics.

use foxglove::Decode;
use foxglove::messages::{FrameTransforms, Log, PoseInFrame, PosesInFrame, SceneUpdate};
use reachlab::RobotModel;
use reachlab::controllers::make_controller;
use reachlab::engine::{Engine, EpisodeMetrics, run_episode};
use reachlab::record::{TOPICS, inspect};
use reachlab::sim::{Sim, SimConfig};
use reachlab::tasks::make_task;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Mirrors of reachlab's own messages (field numbers = declaration order).
#[derive(Clone, PartialEq, prost::Message)]
struct JointStatesPb {
    #[prost(message, optional, tag = "1")]
    timestamp: Option<prost_types::Timestamp>,
    #[prost(string, repeated, tag = "2")]
    name: Vec<String>,
    #[prost(double, repeated, tag = "3")]
    position: Vec<f64>,
    #[prost(double, repeated, tag = "4")]
    velocity: Vec<f64>,
    #[prost(double, repeated, tag = "5")]
    command: Vec<f64>,
}

#[derive(Clone, PartialEq, prost::Message)]
struct ControllerStatePb {
    #[prost(message, optional, tag = "1")]
    timestamp: Option<prost_types::Timestamp>,
    #[prost(string, tag = "2")]
    controller: String,
    #[prost(string, tag = "3")]
    status: String,
    #[prost(double, tag = "4")]
    error_norm: f64,
    #[prost(double, tag = "5")]
    manipulability: f64,
    #[prost(double, repeated, tag = "6")]
    command: Vec<f64>,
}

#[derive(Clone, PartialEq, prost::Message)]
struct RewardTermPb {
    #[prost(string, tag = "1")]
    name: String,
    #[prost(double, tag = "2")]
    value: f64,
}

#[derive(Clone, PartialEq, prost::Message)]
struct RewardTermsPb {
    #[prost(message, optional, tag = "1")]
    timestamp: Option<prost_types::Timestamp>,
    #[prost(message, repeated, tag = "2")]
    terms: Vec<RewardTermPb>,
    #[prost(double, tag = "3")]
    total: f64,
}

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn record(seed: u64, path: &Path) -> EpisodeMetrics {
    let model = RobotModel::humanoid().unwrap();
    let mut engine = Engine::new(&model, make_task("reach", &model).unwrap(), SimConfig::default()).unwrap();
    let mut controller = make_controller("transpose", &model).unwrap();
    run_episode(&mut engine, controller.as_mut(), seed, Some(path)).unwrap()
}

/// Every message of a file: topic, log time, payload.
fn messages(path: &Path) -> Vec<(String, u64, Vec<u8>)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (m.channel.topic.clone(), m.log_time, m.data.to_vec())
        })
        .collect()
}

#[test]
fn every_message_on_every_channel_decodes_with_the_expected_counts() {
    let path = dir("roundtrip").join("episode.mcap");
    let metrics = record(3, &path);
    let model = RobotModel::humanoid().unwrap();
    let n = model.dof();
    // The reach target of seed 3, drawn again.
    let hand_target = {
        let mut sim = Sim::new(&model, SimConfig::default()).unwrap();
        let mut task = make_task("reach", &model).unwrap();
        let mut rng = <reachlab::tasks::TaskRng as rand::SeedableRng>::seed_from_u64(3);
        task.reset(&mut rng, &mut sim, &mut vec![0.0; n]).unwrap();
        task.goal().hand_position
    };
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    let mut last_time = 0;
    for (topic, time, data) in messages(&path) {
        *counts.entry(topic.clone()).or_default() += 1;
        match topic.as_str() {
            "/robot_description" => {
                assert_eq!(&data[..4], &[0, 1, 0, 0], "CDR little-endian header");
                let len = u32::from_le_bytes(data[4..8].try_into().unwrap()) as usize;
                assert_eq!(data.len(), 8 + len);
                assert_eq!(data[8 + len - 1], 0, "NUL terminator");
                assert_eq!(std::str::from_utf8(&data[8..8 + len - 1]).unwrap(), model.urdf());
            }
            "/tf" => {
                let tf = FrameTransforms::decode(&data[..]).unwrap();
                assert_eq!(tf.transforms.len(), model.joints().len() + 1);
                assert_eq!(tf.transforms[0].parent_frame_id, "world");
                assert!(tf.transforms.iter().all(|t| t.translation.is_some() && t.rotation.is_some()));
                last_time = last_time.max(time);
            }
            "/scene" => {
                let scene = SceneUpdate::decode(&data[..]).unwrap();
                let ids: Vec<&str> = scene.entities.iter().map(|e| e.id.as_str()).collect();
                assert_eq!(ids, ["ground", "table", "target"]);
            }
            "/joint_states" => {
                let js: JointStatesPb = prost::Message::decode(&data[..]).unwrap();
                assert_eq!((js.name.len(), js.position.len(), js.velocity.len(), js.command.len()), (n, n, n, n));
                assert_eq!(js.name[0], "torso_yaw");
            }
            "/controller" => {
                let c: ControllerStatePb = prost::Message::decode(&data[..]).unwrap();
                assert_eq!(c.controller, "transpose");
                assert!(["ok", "saturated"].contains(&c.status.as_str()), "{}", c.status);
                assert!(c.error_norm.is_finite() && c.manipulability > 0.0);
            }
            "/reward" => {
                let r: RewardTermsPb = prost::Message::decode(&data[..]).unwrap();
                let names: Vec<&str> = r.terms.iter().map(|t| t.name.as_str()).collect();
                assert_eq!(names, ["distance", "control_effort", "success"]);
                assert!((r.total - r.terms.iter().map(|t| t.value).sum::<f64>()).abs() < 1e-12);
            }
            "/log" => {
                let log = Log::decode(&data[..]).unwrap();
                assert!(log.message.starts_with("episode") || log.message.starts_with("limit hit"), "{}", log.message);
            }
            "/ee/path" => {
                let path = PosesInFrame::decode(&data[..]).unwrap();
                assert_eq!(path.frame_id, "world");
                // One pose every two steps so far: complete at every publication.
                assert_eq!(path.poses.len(), ((time as f64 * 1e-9 / 0.02).round() as usize).div_ceil(2));
            }
            "/ee/target" => {
                let target = PoseInFrame::decode(&data[..]).unwrap().pose.unwrap().position.unwrap();
                let want = hand_target.unwrap();
                assert!((target.x - want.x).abs() + (target.y - want.y).abs() + (target.z - want.z).abs() < 1e-12);
            }
            "/ee/manipulability" => {
                let update = SceneUpdate::decode(&data[..]).unwrap();
                let e = &update.entities[0];
                assert_eq!(e.id, "manipulability");
                let size = e.spheres[0].size.as_ref().unwrap();
                assert!(size.x > 0.0 && size.y > 0.0 && size.z > 0.0 && size.x.max(size.y).max(size.z) < 1.0);
            }
            "/gaze" => {
                let update = SceneUpdate::decode(&data[..]).unwrap();
                let e = &update.entities[0];
                assert_eq!((e.id.as_str(), e.lines.len(), e.lines[0].points.len()), ("gaze", 1, 2));
                let [a, b] = [&e.lines[0].points[0], &e.lines[0].points[1]];
                let length = ((b.x - a.x).powi(2) + (b.y - a.y).powi(2) + (b.z - a.z).powi(2)).sqrt();
                assert!((length - reachlab::record::GAZE_RAY_LENGTH).abs() < 1e-9);
            }
            "/contacts" => {
                let update = SceneUpdate::decode(&data[..]).unwrap();
                let e = &update.entities[0];
                assert_eq!((e.id.as_str(), e.spheres.len()), ("contacts", e.arrows.len()));
            }
            "/robot" => {
                // One entity per link with visuals, in and locked to the link's frame.
                let update = SceneUpdate::decode(&data[..]).unwrap();
                let drawn: Vec<&str> =
                    model.links().iter().filter(|l| !l.visuals.is_empty()).map(|l| l.name.as_str()).collect();
                let ids: Vec<&str> = update.entities.iter().map(|e| e.id.as_str()).collect();
                assert_eq!(ids, drawn);
                assert!(update.entities.iter().all(|e| e.frame_id == e.id && e.frame_locked));
                assert_eq!(time, 0);
            }
            other => panic!("unexpected topic {other}"),
        }
    }
    let steps = metrics.steps;
    let expected: BTreeMap<String, usize> = [
        ("/robot_description", 1),
        ("/scene", 1),
        ("/log", 2 + metrics.limit_hits),
        ("/tf", steps + 1), // the state at t = 0, then one per step
        ("/joint_states", steps + 1),
        ("/controller", steps),
        ("/reward", steps),
        ("/ee/path", steps / 5),
        ("/ee/target", steps),
        ("/ee/manipulability", steps),
        ("/gaze", steps),
        ("/robot", 1),
    ]
    .into_iter()
    .map(|(t, c)| (t.to_string(), c))
    .collect();
    // Contacts are published while there are any, and once when they end.
    let contacts = counts.remove("/contacts").unwrap_or(0);
    assert!(contacts <= steps);
    assert_eq!(counts, expected);
    assert_eq!(TOPICS.len(), expected.len() + 1);
    // Log time is simulated time from 0.
    assert_eq!(last_time, (metrics.sim_time_s * 1e9).round() as u64);

    let info = inspect(&path).unwrap();
    assert!(info.complete && info.damage.is_none());
    let header = info.header().unwrap();
    for key in ["reachlab_version", "task", "controller", "controller.gain", "seed", "sim.dt", "sim.substeps"] {
        assert!(header.contains_key(key), "header lacks {key}");
    }
    assert_eq!(header["seed"], "3");
    assert_eq!(info.summary().unwrap()["steps"], steps.to_string());
    assert_eq!(info.attachments, vec![("robot.urdf".to_string(), model.urdf().len() as u64)]);
}

#[test]
fn the_same_seed_gives_byte_identical_payloads_and_another_seed_differs() {
    let d = dir("determinism");
    record(5, &d.join("a.mcap"));
    record(5, &d.join("b.mcap"));
    record(6, &d.join("c.mcap"));
    let (a, b, c) = (messages(&d.join("a.mcap")), messages(&d.join("b.mcap")), messages(&d.join("c.mcap")));
    assert_eq!(a, b, "same seed, different messages");
    assert_ne!(a, c, "another seed gave the same messages");
}

#[test]
fn damaged_files_get_clear_errors_and_keep_what_is_readable() {
    let d = dir("damage");
    let missing = inspect(&d.join("nope.mcap")).unwrap_err().to_string();
    assert!(missing.contains("cannot read recording") && missing.contains("nope.mcap"), "{missing}");

    std::fs::write(d.join("text.mcap"), "hello").unwrap();
    let not_mcap = inspect(&d.join("text.mcap")).unwrap_err().to_string();
    assert!(not_mcap.contains("not an MCAP file"), "{not_mcap}");

    let full = d.join("full.mcap");
    record(1, &full);
    let bytes = std::fs::read(&full).unwrap();
    for cut in [20, 100, bytes.len() / 3, bytes.len() / 2, bytes.len() - 10] {
        let truncated = d.join(format!("cut{cut}.mcap"));
        std::fs::write(&truncated, &bytes[..cut]).unwrap();
        let info = inspect(&truncated).unwrap();
        assert!(!info.complete, "a truncated file reads as complete");
        assert!(info.damage.is_some());
        if cut >= bytes.len() / 2 {
            // The header chunk was flushed before the first step.
            assert_eq!(info.count("/robot_description"), 1, "the first chunk should survive a cut at {cut}");
            assert!(info.header().is_some());
        }
    }
    // Corrupt bytes in the middle of the data: still no panic.
    let mut corrupt = bytes.clone();
    for b in &mut corrupt[bytes.len() / 2..bytes.len() / 2 + 64] {
        *b ^= 0x5a;
    }
    std::fs::write(d.join("corrupt.mcap"), &corrupt).unwrap();
    let info = inspect(&d.join("corrupt.mcap")).unwrap();
    let intact = inspect(&full).unwrap();
    assert!(info.damage.is_some(), "64 corrupt bytes went unnoticed");
    assert!(info.count("/tf") < intact.count("/tf"));
    // Corrupt length fields must not make the reader allocate without bound (a corrupt
    // chunk once made mcap's stream reader abort on an 8 EB allocation): flip bytes at
    // many places, header and footer included.
    let mut state = 0x2545f4914f6cdd1du64;
    for k in 0..300 {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let at = if k < 40 { bytes.len() - 1 - k } else { (state % bytes.len() as u64) as usize };
        let mut damaged = bytes.clone();
        damaged[at] ^= 0xff;
        let path = d.join("flipped.mcap");
        std::fs::write(&path, &damaged).unwrap();
        let _ = inspect(&path);
    }
}

#[test]
fn the_manipulability_ellipsoid_has_the_singular_values_of_the_linear_jacobian_and_flattens_when_stretched() {
    use reachlab::record::ellipsoid;
    let mut j = nalgebra::DMatrix::<f64>::zeros(6, 4);
    // Linear rows with singular values 0.3, 0.2, 0.1 along rotated axes.
    let r = nalgebra::Rotation3::from_euler_angles(0.3, -0.5, 1.1);
    let s = r.matrix() * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(0.3, 0.2, 0.1));
    j.view_mut((0, 0), (3, 3)).copy_from(&s);
    let (axes, rotation) = ellipsoid(&j);
    let mut sorted: Vec<f64> = axes.iter().copied().collect();
    sorted.sort_by(f64::total_cmp);
    for (a, b) in sorted.iter().zip([0.1, 0.2, 0.3]) {
        assert!((a - b).abs() < 1e-12, "{axes:?}");
    }
    // Each axis direction is the matching left singular vector: R e_i ∥ U_i.
    for i in 0..3 {
        let u = rotation * nalgebra::Vector3::ith(i, 1.0);
        let expected =
            r * nalgebra::Vector3::ith([0.3, 0.2, 0.1].iter().position(|x| (x - axes[i]).abs() < 1e-12).unwrap(), 1.0);
        assert!(u.dot(&expected).abs() > 1.0 - 1e-9, "axis {i}");
    }
    let model = RobotModel::humanoid().unwrap();
    let hand = model.link_id("hand").unwrap();
    let ratio = |q: &[f64]| {
        let poses = model.link_poses(q).unwrap();
        let mut j = model.new_jacobian();
        model.jacobian_into(&poses, hand, &nalgebra::Vector3::zeros(), &mut j).unwrap();
        let (a, _) = ellipsoid(&j);
        a.min() / a.max()
    };
    let home = model.roles().rest.clone();
    let mut stretched = home.clone();
    stretched[model.joint_id("r_elbow").unwrap().0] = 0.0;
    stretched[model.joint_id("torso_pitch").unwrap().0] = 0.0;
    assert!(ratio(&stretched) < 0.5 * ratio(&home), "{} vs {}", ratio(&stretched), ratio(&home));
}

#[test]
fn a_long_episode_keeps_only_the_newest_500_hand_poses_on_the_path() {
    use reachlab::record::{McapWriter, StepFrame};
    let model = RobotModel::humanoid().unwrap();
    let path = dir("long_path").join("long.mcap");
    let mut recorder = McapWriter::create(&path, &model, "none", &std::collections::BTreeMap::new()).unwrap();
    let q = model.mid_configuration();
    let zeros = vec![0.0; model.dof()];
    for k in 1..=1500 {
        let frame = StepFrame { time: 0.02 * k as f64, q: &q, qd: &zeros, command: &zeros, ..StepFrame::default() };
        recorder.step(&frame).unwrap();
    }
    recorder.finish(&std::collections::BTreeMap::new()).unwrap();
    let last = messages(&path).into_iter().rfind(|(topic, _, _)| topic == "/ee/path").unwrap();
    let poses = PosesInFrame::decode(&last.2[..]).unwrap().poses.len();
    assert_eq!(poses, 500, "30 s of steps should keep the newest 500 poses");
}

#[test]
fn a_recording_path_that_cannot_be_written_fails_before_the_episode_runs() {
    let out = dir("unwritable");
    let blocker = out.join("not_a_folder");
    std::fs::write(&blocker, b"a file").unwrap();
    let model = RobotModel::humanoid().unwrap();
    let mut engine = Engine::new(&model, make_task("reach", &model).unwrap(), SimConfig::default()).unwrap();
    let mut controller = make_controller("transpose", &model).unwrap();
    let path = blocker.join("episode.mcap");
    let err = run_episode(&mut engine, controller.as_mut(), 0, Some(&path)).unwrap_err().to_string();
    assert!(err.contains("cannot create folder") && err.contains("not_a_folder"), "{err}");
    assert_eq!(engine.sim().time(), 0.0, "the episode ran although it could not be recorded");
}

/// A disk that fills up mid-run: the error says the disk is full and names the file;
/// every earlier recording is complete and the one being written is recoverable. (A
/// 200 kB tmpfs, so it needs root, as CI has; elsewhere the test says it is skipped.)
#[cfg(target_os = "linux")]
#[test]
fn a_full_disk_is_said_so_and_loses_no_finished_recording() {
    let disk = Path::new(env!("CARGO_TARGET_TMPDIR")).join("full_disk");
    std::fs::create_dir_all(&disk).unwrap();
    let mounted = std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=200k", "tmpfs"])
        .arg(&disk)
        .status()
        .is_ok_and(|s| s.success());
    // SAFETY: geteuid has no preconditions.
    if !mounted && unsafe { libc::geteuid() } != 0 {
        eprintln!("skipped: mounting a small tmpfs needs root");
        return;
    }
    assert!(mounted, "root could not mount a tmpfs at {}", disk.display());
    struct Unmount<'a>(&'a Path);
    impl Drop for Unmount<'_> {
        fn drop(&mut self) {
            let _ = std::process::Command::new("umount").arg(self.0).status();
        }
    }
    let _unmount = Unmount(&disk);
    let model = RobotModel::humanoid().unwrap();
    let mut engine = Engine::new(&model, make_task("reach", &model).unwrap(), SimConfig::default()).unwrap();
    let mut dls = make_controller("dls", &model).unwrap();
    let mut finished = vec![];
    let err = (0..10)
        .find_map(|seed| {
            let path = disk.join(format!("seed{seed}.mcap"));
            match run_episode(&mut engine, dls.as_mut(), seed, Some(&path)) {
                Ok(_) => {
                    finished.push(path);
                    None
                }
                Err(e) => Some((path, e.to_string())),
            }
        })
        .expect("200 kB held ten episodes");
    let (current, message) = err;
    assert!(message.contains("disk is full") && message.contains(current.to_str().unwrap()), "{message}");
    assert!(!finished.is_empty(), "not even one episode fitted");
    for f in &finished {
        let info = inspect(f).unwrap();
        assert!(info.complete && info.damage.is_none(), "{}: {:?}", f.display(), info.damage);
    }
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("full_disk_recovered.mcap");
    let recovered = reachlab::record::recover(&current, &out).unwrap();
    assert!(recovered.messages > 0, "nothing of the episode the disk filled in was kept");
}

/// The episode's peak commanded acceleration and chatter are what the recorded commands
/// show: computed here again from `/joint_states`, for a smooth controller and for the
/// QP among obstacles, whose dampers switch.
#[test]
fn command_acceleration_and_chatter_are_those_of_the_recorded_commands() {
    let model = RobotModel::humanoid().unwrap();
    for (task, controller) in [("reach", "dls"), ("obstacle_window", "qp")] {
        let mut engine = Engine::new(&model, make_task(task, &model).unwrap(), SimConfig::default()).unwrap();
        let path = dir("command_rates").join(format!("{task}_{controller}.mcap"));
        let mut c = make_controller(controller, &model).unwrap();
        let m = run_episode(&mut engine, c.as_mut(), 3, Some(&path)).unwrap();
        let samples = reachlab::record::joint_states(&path).unwrap();
        let dt = SimConfig::default().control_dt();
        let (mut peak, mut ratio) = (0.0f64, 0.0f64);
        // Per joint: the direction of its last change over CHATTER_STEP and the ticks
        // at which it reversed; chatter is the most reversals within one second.
        let mut last = vec![0i8; model.dof()];
        let mut reversed_at: Vec<Vec<usize>> = vec![vec![]; model.dof()];
        // The first sample is the state at t = 0, whose command is the 0 the robot starts with.
        for (tick, pair) in samples.windows(2).enumerate() {
            for j in 0..model.dof() {
                let change = pair[1].command[j] - pair[0].command[j];
                peak = peak.max(change.abs() / dt);
                ratio = ratio.max(change.abs() / dt / model.roles().acceleration[j]);
                if change.abs() > reachlab::engine::CHATTER_STEP {
                    let d = if change > 0.0 { 1 } else { -1 };
                    if last[j] == -d {
                        reversed_at[j].push(tick);
                    }
                    last[j] = d;
                }
            }
        }
        let window = (1.0 / dt).round() as usize;
        let chatter = reversed_at
            .iter()
            .flat_map(|ticks| ticks.iter().map(|&t| ticks.iter().filter(|&&u| u <= t && t - u < window).count()))
            .max()
            .unwrap_or(0) as f64;
        eprintln!("{task}/{controller}: peak {peak:.1} rad/s², chatter {chatter:.1} /s");
        assert!(
            (m.peak_command_acceleration - peak).abs() < 1e-9 * peak.max(1.0),
            "{task}: {} vs {peak}",
            m.peak_command_acceleration
        );
        assert!((m.chatter_per_s - chatter).abs() < 1e-9, "{task}: {} vs {chatter}", m.chatter_per_s);
        assert!((m.peak_command_acceleration_ratio - ratio).abs() < 1e-9, "{task}: ratio {ratio}");
        assert!(controller != "qp" || chatter > 0.0, "the QP's swerves count as reversals");
        assert!(peak > 0.0);
    }
}

/// Records each step's contact points as the simulator reports them.
struct ContactLog(Vec<(f64, Vec<reachlab::scene::ContactPoint>)>, Vec<reachlab::scene::ContactSummary>);

impl reachlab::engine::Observer for ContactLog {
    fn on_step(&mut self, e: &reachlab::engine::StepEvent) -> reachlab::Result<()> {
        let mut points = Vec::new();
        e.sim.contact_points(&mut points);
        self.0.push((e.frame.time, points));
        self.1.push(e.sim.contacts());
        Ok(())
    }
}

#[test]
fn contact_points_carry_the_force_the_robot_receives_and_read_back_from_the_recording() {
    let path = dir("contacts").join("press.mcap");
    let model = RobotModel::humanoid().unwrap();
    let mut engine = Engine::new(&model, make_task("press", &model).unwrap(), SimConfig::default()).unwrap();
    let mut controller = make_controller("dls", &model).unwrap();
    let mut observers = (reachlab::engine::Recorder::to_file(&path, None), ContactLog(Vec::new(), Vec::new()));
    engine.run_episode(controller.as_mut(), 0, &mut observers).unwrap();
    observers.0.close().unwrap();
    let ContactLog(steps, summaries) = observers.1;
    let mut pressing = 0;
    for ((_, points), summary) in steps.iter().zip(&summaries) {
        let scene: Vec<_> = points.iter().filter(|p| !p.self_contact).collect();
        assert_eq!(scene.is_empty(), summary.robot_scene_pairs == 0);
        assert_eq!(points.iter().any(|p| p.self_contact), summary.self_pairs > 0);
        // Each pair's force is the sum of its points' forces: the total is between the
        // norm of the sum and the sum of the norms.
        let sum: nalgebra::Vector3<f64> = scene.iter().map(|p| p.force).sum();
        let norms: f64 = scene.iter().map(|p| p.force.norm()).sum();
        // (Rapier's f32: to a relative 1e-6.)
        let slack = 1e-6 * (1.0 + summary.robot_scene_force);
        assert!(sum.norm() <= summary.robot_scene_force + slack, "{} > {}", sum.norm(), summary.robot_scene_force);
        assert!(summary.robot_scene_force <= norms + slack);
        if summary.robot_scene_force > 1.0 {
            pressing += 1;
            // The table pushes the hand up.
            assert!(sum.z > 0.9 * sum.norm(), "the table's force on the pressing hand is {sum:?}");
        }
    }
    assert!(pressing > 10, "the hand pressed for {pressing} steps");
    // The recording holds them: at every step with contacts, and once empty when they end.
    let recorded = reachlab::record::RecordedEpisode::load(&path).unwrap();
    let mut published = Vec::new();
    let mut was_touching = false;
    for (t, points) in &steps {
        if !points.is_empty() || was_touching {
            published.push((t, points));
        }
        was_touching = !points.is_empty();
    }
    assert_eq!(published.len(), recorded.contacts.len());
    for ((t, points), (rt, rpoints)) in published.iter().zip(&recorded.contacts) {
        assert!((rt - **t).abs() < 1e-9);
        assert_eq!(rpoints.len(), points.len());
        for (r, p) in rpoints.iter().zip(points.iter()) {
            assert_eq!(r.self_contact, p.self_contact);
            assert!((r.point - p.point).norm() < 1e-12);
            assert!((r.force - p.force).norm() < 1e-9 * (1.0 + p.force.norm()), "{:?} vs {:?}", r.force, p.force);
        }
    }
}

#[test]
fn a_robot_without_a_gaze_frame_has_no_gaze_channel() {
    let path = dir("no_gaze").join("panda.mcap");
    let model = reachlab::model::RobotChoice::named("panda").load().unwrap();
    let mut engine = Engine::new(&model, make_task("reach", &model).unwrap(), SimConfig::default()).unwrap();
    let mut controller = make_controller("dls", &model).unwrap();
    run_episode(&mut engine, controller.as_mut(), 1, Some(&path)).unwrap();
    assert_eq!(inspect(&path).unwrap().count("/gaze"), 0);
}

/// One recorder for a run of episodes, as `reachlab run` and a gym env use it: each
/// file closes on its recorder thread while the next episode runs, the end of that
/// next episode waits for it (so an episode's file is complete once the one after it
/// has ended), and `close` waits for the last; every file then replays bit for bit.
#[test]
fn a_run_closes_each_file_while_the_next_episode_runs_and_loses_none() {
    let out = dir("closing_while_running");
    let model = RobotModel::humanoid().unwrap();
    let mut engine = Engine::new(&model, make_task("reach", &model).unwrap(), SimConfig::default()).unwrap();
    let mut dls = make_controller("dls", &model).unwrap();
    let files: Vec<PathBuf> = (0..4).map(|seed| out.join(format!("seed{seed}.mcap"))).collect();
    let mut recorder = Some(reachlab::engine::Recorder::to_file(&files[0], None));
    for (seed, file) in files.iter().enumerate() {
        recorder.as_mut().unwrap().record_next_to(file);
        engine.run_episode(dls.as_mut(), seed as u64, &mut recorder).unwrap();
        if seed > 0 {
            let before = inspect(&files[seed - 1]).unwrap();
            assert!(before.complete && before.damage.is_none(), "{}: {:?}", files[seed - 1].display(), before.damage);
        }
    }
    recorder.as_mut().unwrap().close().unwrap();
    for file in &files {
        let verdict = reachlab::engine::replay::verify(file).unwrap();
        assert!(
            matches!(verdict, reachlab::engine::replay::Verdict::Identical { .. }),
            "{}: {verdict:?}",
            file.display()
        );
    }
}

/// A mesh robot's `/robot` entities carry each visual mesh inline as binary STL that
/// reads back to the mesh's own triangles: what Foxglove and Lichtblick draw without
/// resolving the URDF's mesh paths.
#[test]
fn a_mesh_robots_meshes_are_drawn_from_the_file_itself() {
    let mjcf = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/mjcf/features.xml");
    let model = RobotModel::load(mjcf, &reachlab::model::UrdfOptions::default()).unwrap();
    let path = dir("robot_meshes").join("meshes.mcap");
    let writer = reachlab::record::McapWriter::create(&path, &model, "dls", &BTreeMap::new()).unwrap();
    writer.finish(&BTreeMap::new()).unwrap();
    let (_, _, data) = messages(&path).into_iter().find(|(topic, _, _)| topic == "/robot").unwrap();
    let update = SceneUpdate::decode(&data[..]).unwrap();
    let base = update.entities.iter().find(|e| e.id == "base").unwrap();
    let [model_primitive] = &base.models[..] else { panic!("one mesh on the base: {:?}", base.models.len()) };
    assert_eq!(model_primitive.media_type, "model/stl");
    let stl = &model_primitive.data;
    let triangles = u32::from_le_bytes(stl[80..84].try_into().unwrap()) as usize;
    assert_eq!(stl.len(), 84 + 50 * triangles);
    let mesh = model.links().iter().flat_map(|l| &l.visuals).find_map(|v| match &v.geometry {
        reachlab::model::Geometry::Mesh { mesh: Some(m), .. } => Some(m.clone()),
        _ => None,
    });
    let mesh = mesh.unwrap();
    assert_eq!(triangles, mesh.triangles.len());
    // The first triangle's corners, as written.
    let corner = |k: usize| -> [f32; 3] {
        let at = 84 + 12 + 12 * k;
        std::array::from_fn(|i| f32::from_le_bytes(stl[at + 4 * i..at + 4 * i + 4].try_into().unwrap()))
    };
    assert_eq!(corner(0), mesh.vertices[mesh.triangles[0][0] as usize]);
    assert_eq!(corner(2), mesh.vertices[mesh.triangles[0][2] as usize]);
}
