//! ROS 2 bags: every task's recording exported as a rosbag2 directory, its file read
//! back by reachlab's own reader, counts and metadata checked, the input untouched and
//! nothing written over. `.ci/run` checks the same bags with rosbags, mcap-ros2-support
//! and forward kinematics (`tests/python/check_ros2.py`).

use reachlab::engine::replay::Verdict;
use reachlab::record::ros2::{ROS2_TOPICS, definition, type_hash};
use reachlab::record::{export_ros2, inspect};
use std::path::{Path, PathBuf};

fn fixtures() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/recordings/default");
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir).unwrap().flatten().map(|e| e.path()).collect();
    files.retain(|p| p.extension().is_some_and(|e| e == "mcap"));
    files.sort();
    files
}

fn out(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Each topic's message count in a bag's `metadata.yaml`.
fn yaml_counts(dir: &Path) -> Vec<(String, u64)> {
    let text = std::fs::read_to_string(dir.join("metadata.yaml")).unwrap();
    let mut counts = Vec::new();
    let mut topic = None;
    for line in text.lines() {
        let line = line.trim();
        if let Some(name) = line.strip_prefix("name: ") {
            topic = Some(name.to_string());
        } else if let (Some(n), Some(t)) = (line.strip_prefix("message_count: "), topic.as_ref())
            && !line.starts_with("- ")
        {
            counts.push((t.clone(), n.parse().unwrap()));
            topic = None;
        }
    }
    counts
}

#[test]
fn every_tasks_recording_exports_as_a_ros2_bag_with_its_states_header_and_counts() {
    let root = out("ros2_bags");
    let files = fixtures();
    assert!(files.len() >= 14, "{files:?}");
    for file in &files {
        let before = std::fs::read(file).unwrap();
        let dir = root.join(file.file_stem().unwrap());
        let bag = export_ros2(file, &dir).unwrap();
        assert_eq!(std::fs::read(file).unwrap(), before, "{}: the input changed", file.display());
        let partial = dir.with_file_name(format!("{}.partial", dir.file_name().unwrap().to_string_lossy()));
        assert!(!partial.exists(), "the bag was written as {} and not renamed", partial.display());
        let source = inspect(file).unwrap();
        let written = inspect(&bag.file).unwrap();
        assert!(written.complete && written.damage.is_none(), "{}", bag.file.display());
        // The recording's header and summary travel in the bag's file.
        assert_eq!(written.header(), source.header());
        assert_eq!(written.summary(), source.summary());
        for topic in ["/joint_states", "/joint_commands", "/tf", "/clock"] {
            assert_eq!(written.count(topic), source.count("/joint_states"), "{}: {topic}", file.display());
        }
        assert_eq!((written.count("/tf_static"), written.count("/robot_description")), (1, 1));
        assert_eq!(written.count("/scene"), source.count("/scene"));
        for c in &written.channels {
            assert_eq!(c.encoding, "cdr", "{}", c.topic);
        }
        let counts = yaml_counts(&dir);
        assert_eq!(counts.len(), ROS2_TOPICS.len());
        for (topic, n) in &counts {
            assert_eq!(*n, written.count(topic), "{}: metadata.yaml's count of {topic}", file.display());
        }
        assert_eq!(counts.iter().map(|c| c.1).sum::<u64>(), bag.messages);
        // A second export into the same directory is refused and changes nothing.
        let kept = std::fs::read(&bag.file).unwrap();
        let e = export_ros2(file, &dir).unwrap_err().to_string();
        assert!(e.contains("exists already"), "{e}");
        assert_eq!(std::fs::read(&bag.file).unwrap(), kept);
    }
}

#[test]
fn every_topic_has_a_jazzy_definition_and_type_hash() {
    for topic in ROS2_TOPICS {
        let text = definition(topic.ty).unwrap_or_else(|| panic!("{}: no definition", topic.name));
        assert!(text.ends_with('\n') && !text.contains("\n\n"), "{}", topic.ty);
        // Every type the definition uses is defined in it.
        for used in text.lines().filter_map(|l| l.split_whitespace().next()).filter(|t| t.contains('/')) {
            let used = used.trim_end_matches("[]");
            assert!(text.contains(&format!("MSG: {used}\n")), "{}: {used} used but not defined", topic.ty);
        }
        assert!(type_hash(topic.ty).is_some_and(|h| h.starts_with("RIHS01_") && h.len() == 71), "{}", topic.ty);
    }
    assert!(definition("std_msgs/Empty").is_none());
}

#[test]
fn a_damaged_or_missing_recording_is_a_clear_error_and_writes_no_bag() {
    let dir = out("ros2_missing");
    let e = export_ros2(Path::new("/nonexistent/run.mcap"), &dir).unwrap_err().to_string();
    assert!(e.contains("/nonexistent/run.mcap"), "{e}");
    assert!(!dir.exists(), "a bag directory was left for a recording that does not exist");
}

/// `run --format ros2` (and `format = "ros2"` in a run file) leaves one bag directory
/// per episode and no MCAP beside it; each replays bit for bit from the bag alone, and a
/// second run into the same folder replaces its bags.
#[test]
fn a_run_in_the_ros2_format_writes_bags_that_replay_bit_for_bit() {
    let root = out("ros2_run");
    let config = root.join("run.toml");
    std::fs::create_dir_all(&root).unwrap();
    std::fs::write(&config, "task = \"push\"\ncontroller = \"dls\"\nepisodes = 2\nformat = \"ros2\"\n").unwrap();
    let logs = root.join("logs");
    for _ in 0..2 {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_reachlab"))
            .args(["run", "--config", config.to_str().unwrap(), "--out", logs.to_str().unwrap(), "--json"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        for episode in v["episodes"].as_array().unwrap() {
            let dir = PathBuf::from(episode["file"].as_str().unwrap());
            assert!(dir.join("metadata.yaml").is_file(), "{}", dir.display());
            let verdict = reachlab::engine::replay::verify(&dir).unwrap();
            assert!(matches!(verdict, Verdict::Identical { .. }), "{}: {verdict:?}", dir.display());
        }
    }
    let mut left: Vec<_> = std::fs::read_dir(&logs).unwrap().flatten().map(|e| e.file_name()).collect();
    left.sort();
    assert_eq!(left, ["push_dls_seed0", "push_dls_seed1"], "only the bags are left");
}

/// A gym env in the ROS 2 format records each episode as a bag that replays.
#[test]
fn a_gym_env_records_ros2_bags() {
    use reachlab::gym::{ActionMode, Env, EnvConfig};
    let dir = out("ros2_gym");
    let config = EnvConfig {
        action: ActionMode::residual(),
        record: Some(dir.clone()),
        record_format: reachlab::record::RecordingFormat::Ros2,
        ..EnvConfig::default()
    };
    let mut env = reachlab::make("reach", config).unwrap();
    let mut obs = vec![0.0; env.observation_space().dim()];
    for seed in [3, 4] {
        env.reset_into(Some(seed), &mut obs).unwrap();
        // To the episode's end: only an ended episode becomes a bag (one cut short by a
        // reset keeps its MCAP, which replays as far as it goes).
        let action = vec![0.1; env.action_space().dim()];
        loop {
            let s = env.step_into(&action, &mut obs).unwrap();
            if s.terminated() || s.truncated() {
                break;
            }
        }
    }
    env.close().unwrap();
    for k in 0..2 {
        let bag = dir.join(format!("reach_residual_ep{k}"));
        assert!(!bag.with_extension("mcap").exists(), "the intermediate MCAP of episode {k} is left");
        let verdict = reachlab::engine::replay::verify(&bag).unwrap();
        assert!(matches!(verdict, Verdict::Identical { .. }), "{}: {verdict:?}", bag.display());
    }
}

/// Readers of the Foxglove profile's topics (plot, snapshot, export) say that a bag is
/// a bag rather than failing on its messages.
#[test]
fn a_bag_given_to_a_foxglove_reader_is_named_as_one() {
    let file = &fixtures()[0];
    let dir = out("ros2_as_input");
    export_ros2(file, &dir).unwrap();
    let e = export_ros2(&dir, &out("ros2_from_bag")).unwrap_err().to_string();
    assert!(e.contains("it is a ROS 2 bag"), "{e}");
    let Err(e) = reachlab::record::RecordedEpisode::load(&dir) else { panic!("a bag loaded as a recording") };
    let e = e.to_string();
    assert!(e.contains("ROS 2 bag") && e.contains("replay --verify"), "{e}");
}
