//! Crash safety: a recording process killed with SIGKILL loses at most a second of
//! simulated time, `reachlab recover` rewrites the rest as a valid file that still
//! replays, and every kind of damage gets its own clear error.

use reachlab::engine::Engine;
use reachlab::engine::replay::{Verdict, verify};
use reachlab::gym::Env;
use reachlab::gym::EnvConfig;
use reachlab::record::{FLUSH_PERIOD_S, RECOVERED_METADATA, inspect, recover};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// Set in the child process: the folder it records into.
const CHILD: &str = "REACHLAB_RECORDING_CHILD";
/// What the child prints before the simulated time of each step.
const TIME_MARK: &str = "child time_s=";
const KILL_TEST: &str = "a_recording_process_killed_mid_episode_loses_at_most_a_second_and_is_recovered";

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The child: a gym episode of `reach` recorded to `folder`, holding still (zero
/// actions) so it runs to its 5 s time limit. After each step it prints the simulated
/// time and waits for a line on stdin, so the parent knows exactly when it kills it.
fn child(folder: &Path) {
    let config = EnvConfig { record: Some(folder.to_path_buf()), ..Default::default() };
    let mut env = reachlab::make("reach", config).unwrap();
    env.reset(Some(4)).unwrap();
    let action = vec![0.0f32; env.action_space().dim()];
    let mut stdin = std::io::stdin().lock();
    loop {
        let step = env.step(&action).unwrap();
        println!("{TIME_MARK}{}", step.info.step.time_s);
        let mut line = String::new();
        if stdin.read_line(&mut line).unwrap() == 0 || step.terminated || step.truncated {
            return;
        }
    }
}

#[test]
fn a_recording_process_killed_mid_episode_loses_at_most_a_second_and_is_recovered() {
    if let Ok(folder) = std::env::var(CHILD) {
        return child(Path::new(&folder));
    }
    let d = dir("killed");
    let mut process = Command::new(std::env::current_exe().unwrap())
        .args(["--exact", KILL_TEST, "--nocapture", "--test-threads=1"])
        .env(CHILD, &d)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut to_child = process.stdin.take().unwrap();
    let from_child = BufReader::new(process.stdout.take().unwrap());
    let mut killed_at = None;
    for line in from_child.lines() {
        // libtest prints "test NAME ... " before the child's first line: look inside lines.
        let line = line.unwrap();
        let Some(t) = line.split(TIME_MARK).nth(1).map(|t| t.trim().parse::<f64>().unwrap()) else { continue };
        if t >= 2.7 {
            process.kill().unwrap(); // SIGKILL: no handler, no flush
            killed_at = Some(t);
            break;
        }
        writeln!(to_child, "go").unwrap();
    }
    process.wait().unwrap();
    let killed_at = killed_at.expect("the child ended before it was killed");

    let file = d.join("reach_joint_velocity_ep0.mcap");
    let info = inspect(&file).unwrap();
    assert!(!info.complete && info.damage.is_some(), "a killed file reads as complete");

    let out = Command::new(env!("CARGO_BIN_EXE_reachlab")).args(["recover", "--json"]).arg(&file).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let until = report["readable_until_s"].as_f64().unwrap();
    assert_eq!(report["lost_at_most_s"].as_f64().unwrap(), FLUSH_PERIOD_S);
    assert!(killed_at - until <= FLUSH_PERIOD_S + 1e-9, "killed at {killed_at} s, readable until {until} s");
    assert!(until > 1.0, "nothing after the first flush survived: {until} s");

    let fixed = PathBuf::from(report["out"].as_str().unwrap());
    assert_eq!(fixed, d.join("reach_joint_velocity_ep0.recovered.mcap"));
    let recovered = inspect(&fixed).unwrap();
    assert!(recovered.complete && recovered.damage.is_none(), "{:?}", recovered.damage);
    assert_eq!(recovered.header(), info.header());
    assert_eq!(recovered.attachments, info.attachments);
    for c in &info.channels {
        assert_eq!(recovered.count(&c.topic), c.messages, "{}", c.topic);
    }
    assert_eq!(recovered.metadata[RECOVERED_METADATA]["readable_until_s"], format!("{until}"));
    // The indexed file opens with a summary-based reader, and the steps it kept replay.
    let bytes = std::fs::read(&fixed).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("no summary");
    assert!(!summary.chunk_indexes.is_empty());
    let steps = (until / 0.02).round() as usize;
    assert_eq!(verify(&fixed).unwrap(), Verdict::Identical { steps });
}

/// One episode recorded by `run_episode`, as bytes.
fn recording(d: &Path) -> Vec<u8> {
    use reachlab::controllers::make_controller;
    use reachlab::model::RobotModel;
    use reachlab::sim::SimConfig;
    use reachlab::tasks::make_task;
    let model = RobotModel::humanoid().unwrap();
    let mut engine = Engine::new(&model, make_task("reach", &model).unwrap(), SimConfig::default()).unwrap();
    let mut controller = make_controller("dls", &model).unwrap();
    let path = d.join("full.mcap");
    reachlab::engine::run_episode(&mut engine, controller.as_mut(), 2, Some(&path)).unwrap();
    std::fs::read(path).unwrap()
}

#[test]
fn each_kind_of_damage_gets_its_own_error_and_recover_keeps_what_is_readable() {
    let d = dir("damage_table");
    let bytes = recording(&d);
    let len = bytes.len();
    let flipped = |at: usize| {
        let mut b = bytes.clone();
        b[at] ^= 0xff;
        b
    };
    // The writer flushes the header (metadata, attachment, /robot_description) before
    // the first step, so everything after that first chunk is episode data; the first
    // chunk of it has more after it.
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let data_chunks: Vec<_> = summary.chunk_indexes.iter().filter(|c| c.message_end_time > 0).collect();
    assert!(data_chunks.len() >= 2, "{} chunks with episode data", data_chunks.len());
    let middle_of_first_data_chunk = (data_chunks[0].chunk_start_offset + data_chunks[0].chunk_length / 2) as usize;
    // A chunk record is an opcode byte and a u64 length: byte 8 is the length's highest.
    let first_data_chunk_length = data_chunks[0].chunk_start_offset as usize + 8;
    // A chunk's compression name: after the opcode, length, start and end times,
    // uncompressed size and CRC, a u32 length and the name itself.
    let damaged_compression = {
        let mut b = bytes.clone();
        let at = data_chunks[0].chunk_start_offset as usize + 1 + 8 + 8 + 8 + 8 + 4 + 4;
        assert_eq!(&b[at..at + 4], b"zstd");
        b[at + 2] = b'x';
        b
    };
    // The summary section's first Schema record (opcode 3), found from the footer's
    // summary_start, with a byte of its data flipped: it still parses.
    let summary_schema = {
        let footer = len - 8 - 29;
        let start = u64::from_le_bytes(bytes[footer + 9..footer + 17].try_into().unwrap()) as usize;
        let schema = start + bytes[start..].iter().position(|&b| b == 3).unwrap();
        let length = u64::from_le_bytes(bytes[schema + 1..schema + 9].try_into().unwrap()) as usize;
        flipped(schema + 9 + length - 2) // inside its data, the last field
    };
    let cases: [(&str, Vec<u8>, &str); 8] = [
        ("wrong magic", [b"NOTMCAP!".as_slice(), &bytes[8..]].concat(), "not an MCAP file"),
        ("truncated header", bytes[..20].to_vec(), "truncated: the file (20 bytes) ends inside a record"),
        ("truncated chunk", bytes[..len * 2 / 3].to_vec(), "truncated"),
        ("flipped byte in a chunk", flipped(middle_of_first_data_chunk), "corrupt chunk"),
        ("flipped length field of a chunk", flipped(first_data_chunk_length), "corrupt record length"),
        ("damaged compression field of a chunk", damaged_compression, "corrupt chunk"),
        ("flipped byte in a summary schema", summary_schema, "corrupt summary section"),
        ("flipped length field in the summary", flipped(len - 30), "corrupt record"),
    ];
    let whole = {
        let path = d.join("whole.mcap");
        std::fs::write(&path, &bytes).unwrap();
        inspect(&path).unwrap()
    };
    for (name, data, expected) in cases {
        let path = d.join(format!("{}.mcap", name.replace(' ', "_")));
        std::fs::write(&path, &data).unwrap();
        let out = d.join(format!("{}.fixed.mcap", name.replace(' ', "_")));
        let message = match inspect(&path) {
            Err(e) => {
                assert!(recover(&path, &out).is_err(), "{name}: recovered a file that is not MCAP");
                e.to_string()
            }
            Ok(info) => {
                let fixed = recover(&path, &out).unwrap();
                let fixed_info = inspect(&out).unwrap();
                assert!(fixed_info.complete && fixed_info.damage.is_none(), "{name}: {:?}", fixed_info.damage);
                assert_eq!(fixed_info.count("/tf"), info.count("/tf"), "{name}");
                assert_eq!(fixed.messages, info.channels.iter().map(|c| c.messages).sum::<u64>(), "{name}");
                if matches!(
                    name,
                    "flipped byte in a chunk"
                        | "flipped length field of a chunk"
                        | "damaged compression field of a chunk"
                ) {
                    // Only that chunk is lost: the episode's last steps, after it, are kept.
                    assert!(fixed_info.count("/tf") < whole.count("/tf"), "{name}");
                    assert_eq!(fixed_info.time_range_s, whole.time_range_s, "{name}");
                    let damage = fixed.damage.clone().unwrap_or_default();
                    let span = match name {
                        "flipped byte in a chunk" | "damaged compression field of a chunk" => {
                            format!("from t = {:.3} to", data_chunks[0].message_start_time as f64 * 1e-9)
                        }
                        // Reading goes on exactly at the next chunk.
                        _ => format!(
                            "skipped bytes {}–{}",
                            data_chunks[0].chunk_start_offset, data_chunks[1].chunk_start_offset
                        ),
                    };
                    assert!(damage.contains("skipped") && damage.contains(&span), "{damage}");
                }
                info.damage.unwrap_or_default()
            }
        };
        assert!(message.contains(expected), "{name}: '{message}' does not say '{expected}'");
        // Replay says what is wrong instead of panicking.
        let _ = verify(&path);
    }
    // Recovering onto the damaged file itself is refused.
    let source = d.join("truncated_chunk.mcap");
    let e = recover(&source, &source).unwrap_err().to_string();
    assert!(e.contains("is the input") && e.contains("itself"), "{e}");
}
