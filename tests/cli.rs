//! The `reachlab` binary as a user runs it.

use std::path::Path;
use std::process::Command;

fn reachlab(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_reachlab")).args(args).output().unwrap()
}

fn tmp(name: &str) -> std::path::PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn run_json_reports_each_episode_and_writes_one_file_each() {
    let out = tmp("cli_run");
    let o = reachlab(&["run", "--episodes", "3", "--seed", "10", "--json", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let episodes = v["episodes"].as_array().unwrap();
    assert_eq!(episodes.len(), 3);
    for (i, e) in episodes.iter().enumerate() {
        assert_eq!(e["seed"], 10 + i as u64);
        for key in ["success", "final_error", "error_unit", "steps", "file"] {
            assert!(!e[key].is_null(), "missing {key}");
        }
        assert!(Path::new(e["file"].as_str().unwrap()).exists());
    }
    let successes = episodes.iter().filter(|e| e["success"] == true).count();
    assert_eq!(v["success_rate"].as_f64().unwrap(), successes as f64 / 3.0);
    let inspect = reachlab(&["inspect", episodes[0]["file"].as_str().unwrap()]);
    let text = String::from_utf8_lossy(&inspect.stdout);
    assert!(inspect.status.success() && text.contains("/tf") && text.contains("episode_summary"), "{text}");
}

#[test]
fn run_without_recording_writes_nothing_and_prints_a_table() {
    let out = tmp("cli_norecord");
    let o = reachlab(&["run", "--episodes", "2", "--no-record", "--out", out.to_str().unwrap()]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("success") && text.contains("final_err"), "{text}");
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), 0);
}

#[test]
fn bad_arguments_fail_with_the_valid_choices() {
    let o = reachlab(&["run", "--controller", "magic", "--no-record"]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("unknown controller 'magic'") && err.contains("transpose"), "{err}");
    let o = reachlab(&["run", "--param", "gain", "--no-record"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("expected NAME=VALUE"));
    let o = reachlab(&["inspect", "/nonexistent.mcap"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("cannot read recording"));
}

#[test]
fn kin_prints_pose_and_jacobian_and_names_frames_on_error() {
    let d = tmp("cli_kin");
    let qs = d.join("qs.json");
    std::fs::write(&qs, r#"[[0,0,0,0,0,0], {"shoulder_lift_joint": 0.5}]"#).unwrap();
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/ur5.urdf");
    let o = reachlab(&["kin", "--urdf", urdf, "--frame", "ee_link", "--q-file", qs.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["joints"].as_array().unwrap().len(), 6);
    let r = &v["results"][0];
    assert_eq!(r["position"].as_array().unwrap().len(), 3);
    assert_eq!(r["quat_xyzw"].as_array().unwrap().len(), 4);
    let jac = r["jacobian"].as_array().unwrap();
    assert_eq!((jac.len(), jac[0].as_array().unwrap().len()), (6, 6));
    // UR5 at zero: the end effector sits at x = 0.81725 m (0.425 + 0.39225), y = 0.19145 m.
    let p: Vec<f64> = r["position"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert!((p[0] - 0.81725).abs() < 1e-9 && (p[1] - 0.19145).abs() < 1e-9, "{p:?}");

    let o = reachlab(&["kin", "--urdf", urdf, "--frame", "tool", "--q-file", qs.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("frame 'tool' not found") && err.contains("ee_link"), "{err}");
    std::fs::write(&qs, r#"[[0,0,0]]"#).unwrap();
    let o = reachlab(&["kin", "--urdf", urdf, "--frame", "ee_link", "--q-file", qs.to_str().unwrap()]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("has 3 values; expected 6"));
}

#[test]
fn a_toml_config_sets_the_run_and_flags_override_it() {
    let d = tmp("cli_config");
    let config = d.join("run.toml");
    std::fs::write(&config, "controller = \"dls\"\nepisodes = 2\nseed = 40\nrecord = false\n[params]\nlambda = 0.08\n")
        .unwrap();
    let o = reachlab(&["run", "--config", config.to_str().unwrap(), "--seed", "50", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let episodes = v["episodes"].as_array().unwrap();
    assert_eq!(episodes.len(), 2);
    assert_eq!(episodes[0]["seed"], 50);
    assert!(episodes[0]["file"].is_null(), "record = false still wrote a file");

    std::fs::write(&config, "controler = \"dls\"\n").unwrap();
    let o = reachlab(&["run", "--config", config.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("controler") && err.contains("valid keys"), "{err}");
    assert!(err.contains("episodes") && err.contains("pgs_iterations"), "run and simulator keys both listed: {err}");
    // Any simulator setting by name, through the parser a recording's header goes
    // through; a flag given on the command line wins over the file.
    std::fs::write(&config, "episodes = 1\npgs_iterations = 8\nsplit_branches = false\ndt = 0.05\n").unwrap();
    let out = d.join("logs");
    let o = reachlab(&["run", "--config", config.to_str().unwrap(), "--dt", "0.01", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let file = out.join("reach_transpose_seed0.mcap");
    let header = reachlab::record::inspect(&file).unwrap().header().cloned().unwrap();
    let get = |k: &str| header.get(k).cloned().unwrap_or_default();
    assert_eq!(
        (get("sim.pgs_iterations"), get("sim.split_branches"), get("sim.dt")),
        ("8".into(), "false".into(), "0.01".into())
    );
    std::fs::write(&config, "pgs_iterations = \"many\"\n").unwrap();
    let o = reachlab(&["run", "--config", config.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("simulator settings") && err.contains("many"), "{err}");
    std::fs::write(&config, "[params]\nlamda = 0.1\ncontroller = 1\n").unwrap();
    let o = reachlab(&["run", "--config", config.to_str().unwrap(), "--controller", "dls"]);
    assert!(!o.status.success());
}

/// A controller's parameters are typed: a switch is set as `true` / `false` by `--param`
/// and by a run file's `[params]`, recorded so, and the recording replays with it; a
/// wrong type or range is an error naming the parameter.
#[test]
fn controller_parameters_are_typed_through_flag_run_file_and_header() {
    let d = tmp("cli_typed_params");
    let config = d.join("run.toml");
    std::fs::write(
        &config,
        "task = \"obstacle_pole\"\ncontroller = \"qp\"\nepisodes = 1\n[params]\nactive_set = false\nsafety = 0.02\n",
    )
    .unwrap();
    let out = d.join("logs");
    let o = reachlab(&["run", "--config", config.to_str().unwrap(), "--out", out.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let file = v["episodes"][0]["file"].as_str().unwrap().to_string();
    let header = reachlab::record::inspect(Path::new(&file)).unwrap().header().cloned().unwrap();
    assert_eq!((header["controller.active_set"].as_str(), header["controller.safety"].as_str()), ("false", "0.02"));
    let o = reachlab(&["replay", &file, "--verify"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (param, says) in [
        ("active_set=maybe", "parameter 'active_set' = maybe"),
        ("gain=true", "parameter 'gain' = true"),
        ("gain=-1", "parameter gain: -1 is not > 0"),
        ("gain=nan", "not a finite number"),
    ] {
        let o = reachlab(&["run", "--controller", "qp", "--param", param, "--no-record"]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains(says), "{param}: {err}");
    }
}

/// The `sim.*` header of the one recording `reachlab ARGS --episodes 1 --json` writes.
fn recorded_sim(args: &[&str]) -> std::collections::BTreeMap<String, String> {
    let o = reachlab(&[args, &["--episodes", "1", "--json"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let file = v["episodes"][0]["file"].as_str().unwrap();
    let info = reachlab::record::inspect(std::path::Path::new(file)).unwrap();
    info.header().unwrap().clone().into_iter().filter(|(k, _)| k.starts_with("sim.")).collect()
}

#[test]
fn run_takes_the_physics_settings_and_records_them() {
    let d = tmp("cli_sim");
    let out = d.to_str().unwrap();
    let flags = [
        "--dt",
        "0.05",
        "--substeps",
        "1",
        "--solver-iterations",
        "2",
        "--split-branches",
        "--contact-prediction",
        "0.01",
    ];
    let header = recorded_sim(&[&["run", "--contact-recycling", "--out", out][..], &flags].concat());
    let recorded = [
        ("sim.dt", "0.05"),
        ("sim.substeps", "1"),
        ("sim.solver_iterations", "2"),
        ("sim.split_branches", "true"),
        ("sim.contact_prediction", "0.01"),
        ("sim.contact_recycling", "true"),
    ];
    for (key, value) in recorded {
        assert_eq!(header.get(key).map(String::as_str), Some(value), "{key}");
    }
    let defaults = recorded_sim(&["run", "--out", out]);
    assert_eq!(defaults.get("sim.contact_recycling").map(String::as_str), Some("false"));
    // The same from a config file, and a bad value names the setting.
    let config = d.join("run.toml");
    std::fs::write(
        &config,
        "dt = 0.0
record = false
",
    )
    .unwrap();
    let o = reachlab(&["run", "--config", config.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("dt") && err.contains("[0.0001, 0.1]"), "{err}");
    std::fs::write(&config, "contact_recycling = true\nsolver_iterations = 3\n").unwrap();
    let header = recorded_sim(&["run", "--config", config.to_str().unwrap(), "--out", out]);
    assert_eq!(header.get("sim.contact_recycling").map(String::as_str), Some("true"));
    assert_eq!(header.get("sim.solver_iterations").map(String::as_str), Some("3"));
    std::fs::write(&config, "contact_prediction = -0.01\nrecord = false\n").unwrap();
    let o = reachlab(&["run", "--config", config.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("contact_prediction") && err.contains("[0, 0.1] m"), "{err}");
}

#[test]
fn list_shows_every_controller_and_task_with_parameters() {
    let o = reachlab(&["list"]);
    let text = String::from_utf8_lossy(&o.stdout);
    for name in reachlab::controllers::CONTROLLERS.iter().chain(reachlab::tasks::TASKS) {
        assert!(text.contains(&format!("  {name}")), "{name} missing from:\n{text}");
    }
    assert!(text.contains("--param lambda=0.05") && text.contains("[m]"), "{text}");
}

#[test]
fn min_jerk_wraps_any_controller_and_the_recording_names_both() {
    let out = tmp("cli_minjerk");
    let o = reachlab(&[
        "run",
        "--controller",
        "priority",
        "--min-jerk",
        "0.8",
        "--param",
        "max_speed=1.5",
        "--param",
        "hand_gain=4",
        "--episodes",
        "1",
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["episodes"][0]["success"], true);
    let info = reachlab::record::inspect(Path::new(v["episodes"][0]["file"].as_str().unwrap())).unwrap();
    let header = info.header().unwrap();
    assert_eq!((header["controller"].as_str(), header["controller.inner"].as_str()), ("minjerk", "priority"));
    assert_eq!(header["controller.duration"], "0.8");
    // --param reaches the reference's own parameters and the wrapped controller's.
    assert_eq!((header["controller.max_speed"].as_str(), header["controller.hand_gain"].as_str()), ("1.5", "4"));
    let o = reachlab(&["run", "--min-jerk", "0", "--no-record"]);
    assert!(String::from_utf8_lossy(&o.stderr).contains("duration"));
}

#[test]
fn task_params_set_the_task_and_the_recording_replays_them() {
    let out = tmp("cli_task_param");
    let config = out.join("run.toml");
    std::fs::write(&config, "task = \"reach\"\n[task_params]\ntolerance = 0.0001\n").unwrap();
    let dir = out.to_str().unwrap();
    let args = ["run", "--config", config.to_str().unwrap(), "--controller", "dls", "--episodes", "1", "--out", dir];
    let o = reachlab(&[&args[..], &["--task-param", "time_limit=0.5", "--json"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // 0.5 s of 0.02-s ticks, and a tolerance no episode meets in that time.
    assert_eq!((v["episodes"][0]["steps"].as_u64(), v["episodes"][0]["success"].as_bool()), (Some(25), Some(false)));
    let file = v["episodes"][0]["file"].as_str().unwrap();
    let info = reachlab::record::inspect(Path::new(file)).unwrap();
    let header = info.header().unwrap();
    assert_eq!((header["task.time_limit"].as_str(), header["task.tolerance"].as_str()), ("0.5", "0.0001"));
    let o = reachlab(&["replay", file, "--verify"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stdout));

    let o = reachlab(&[&args[..], &["--task-param", "time_limt=0.5"]].concat());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("time_limt") && err.contains("time_limit"), "{err}");
    let o = reachlab(&[&args[..], &["--task-param", "time_limit"]].concat());
    assert!(String::from_utf8_lossy(&o.stderr).contains("NAME=VALUE"));
}

#[test]
fn the_run_file_in_the_manual_runs() {
    let manual = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/cli.md")).unwrap();
    let (_, after) = manual.split_once("A run file for `--config`:\n\n```toml\n").expect("the run file example");
    let (toml, _) = after.split_once("```").unwrap();
    let config = tmp("cli_manual_run_file").join("run.toml");
    std::fs::write(&config, toml).unwrap();
    let o = reachlab(&["run", "--config", config.to_str().unwrap(), "--episodes", "1", "--no-record", "--json"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["episodes"].as_array().map(Vec::len), Some(1), "{v}");
}

/// `reachlab eval` output for a small fixed run. Re-mint on purpose with
/// `REACHLAB_BLESS=1 cargo test --test cli eval_`.
#[test]
fn eval_output_is_stable_for_a_fixed_seed() {
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/eval_small.md");
    let args = [
        "eval",
        "--tasks",
        "reach,obstacle_wall,press",
        "--controllers",
        "transpose,dls,detour",
        "--episodes",
        "2",
        "--seed",
        "4",
    ];
    let o = reachlab(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let table = String::from_utf8(o.stdout).unwrap();
    assert_eq!(table.lines().count(), 2 + 9, "{table}");
    if std::env::var_os("REACHLAB_BLESS").is_some() {
        std::fs::write(&golden, &table).unwrap();
    }
    assert_eq!(table, std::fs::read_to_string(&golden).unwrap(), "eval output changed (REACHLAB_BLESS=1 to re-mint)");
    // One thread or two: the same table.
    let mut one = args.to_vec();
    one.extend(["--threads", "1"]);
    assert_eq!(String::from_utf8(reachlab(&one).stdout).unwrap(), table);
}

#[test]
fn eval_formats_and_records_and_rejects_unknown_names() {
    let out = tmp("cli_eval");
    let o = reachlab(&[
        "eval",
        "--tasks",
        "gaze",
        "--controllers",
        "gaze",
        "--episodes",
        "1",
        "--format",
        "json",
        "--record",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["cells"][0]["task"], "gaze");
    assert_eq!(v["cells"][0]["error_unit"], "rad");
    assert!(out.join("gaze/gaze_seed0.mcap").exists());
    let o = reachlab(&["eval", "--tasks", "reach", "--controllers", "dls", "--episodes", "1", "--format", "csv"]);
    let text = String::from_utf8(o.stdout).unwrap();
    assert!(text.starts_with("task,controller,episodes,success_rate") && text.lines().count() == 2, "{text}");
    let o = reachlab(&["eval", "--tasks", "reach,nope", "--episodes", "1"]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("nope") && e.contains("obstacle_pole"), "{e}");
}

/// SIGINT and SIGTERM stop a run at the next control step and leave every recording,
/// the interrupted one included, a complete MCAP file.
#[cfg(unix)]
#[test]
fn a_signal_stops_the_run_and_closes_the_recording_properly() {
    for signal in ["-INT", "-TERM"] {
        let out = tmp(&format!("cli_signal{signal}"));
        let child = Command::new(env!("CARGO_BIN_EXE_reachlab"))
            .args([
                "run",
                "--task",
                "track",
                "--controller",
                "dls",
                "--episodes",
                "500",
                "--out",
                out.to_str().unwrap(),
            ])
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        // Wait until the first file exists, then a little into the episode after it.
        let started = std::time::Instant::now();
        while std::fs::read_dir(&out).unwrap().count() < 2 && started.elapsed().as_secs() < 60 {
            std::thread::sleep(std::time::Duration::from_millis(20));
        }
        std::thread::sleep(std::time::Duration::from_millis(100));
        let killed = Command::new("kill").args([signal, &child.id().to_string()]).status().unwrap();
        assert!(killed.success());
        let output = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert_eq!(output.status.code(), Some(130), "{signal}: {stderr}");
        assert!(stderr.contains("stopped: interrupted"), "{stderr}");
        // The table of the episodes finished before the signal.
        let table = String::from_utf8_lossy(&output.stdout);
        assert!(table.contains("task track · controller dls") && table.contains("success "), "{signal}: {table}");
        let files: Vec<_> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().path()).collect();
        assert!(files.len() >= 2 && files.len() < 500, "{} files", files.len());
        for f in &files {
            let info = reachlab::record::inspect(f).unwrap();
            assert!(info.complete && info.damage.is_none(), "{signal}: {} is not a complete file", f.display());
        }
    }
}

#[test]
fn bench_prints_the_documented_json_keys() {
    let out = reachlab(&["bench", "--json", "--steps", "100", "--repeats", "1"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "env_steps_per_s",
        "physics_step_us",
        "sim_ms_per_sim_s",
        "vec_env_steps_per_s",
        "env_steps_per_s_at_0_05_s",
        "env_steps_per_s_at_0_05_s_one_step",
        "env_steps_per_s_at_0_05_s_split",
        "vec_env_speedup",
        "vec_env_rollout_speedup",
        "vec_env_free_threads_speedup",
        "vec_env_efficiency",
    ] {
        let x = v[key].as_f64().unwrap_or_else(|| panic!("{key} missing: {v}"));
        assert!(x.is_finite() && x > 0.0, "{key} = {x}");
    }
    // ms per simulated second is the inverse of the step rate at the control period.
    let eps = v["env_steps_per_s"].as_f64().unwrap();
    assert!((v["sim_ms_per_sim_s"].as_f64().unwrap() - 1e3 / (eps * 0.02)).abs() < 1e-6);
    let ticks = v["control_tick_us"].as_object().unwrap();
    for name in reachlab::controllers::CONTROLLERS.iter().chain(&["qp_10_obstacles"]) {
        assert!(ticks[*name].as_f64().unwrap() > 0.0, "{name}");
    }
    for key in ["recording_overhead", "recording_overhead_wall"] {
        assert!(v[key].as_f64().is_some_and(f64::is_finite), "{key}: {v}");
    }
    // --env-only: the same rates, nothing else.
    let out = reachlab(&["bench", "--env-only", "--json", "--steps", "100", "--repeats", "1"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["env_steps_per_s_at_0_05_s_split"].as_f64().is_some_and(|x| x > 0.0), "{v}");
    assert!(v.get("control_tick_us").is_none(), "{v}");
}

#[test]
fn bench_scaling_covers_every_size() {
    let out = reachlab(&["bench", "--scaling", "--json", "--steps", "100", "--repeats", "1"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let column = |table: &str, key: &str| -> Vec<u64> {
        v[table].as_array().unwrap().iter().map(|r| r[key].as_u64().unwrap()).collect()
    };
    assert_eq!(column("dof", "dof"), [7, 13, 20, 32]);
    assert_eq!(column("obstacles", "obstacles"), [0, 5, 10, 20, 50]);
    assert_eq!(column("envs", "envs"), [2, 4, 8]);
    for (table, keys) in [
        ("dof", &["physics_step_us"][..]),
        ("obstacles", &["physics_step_us"]),
        ("envs", &["env_steps_per_s", "speedup", "free_threads_speedup", "efficiency"]),
    ] {
        for r in v[table].as_array().unwrap() {
            for key in keys {
                assert!(r[*key].as_f64().is_some_and(|x| x.is_finite() && x > 0.0), "{key}: {r}");
            }
        }
    }
}

/// A reader that goes away ends the command quietly with the status of SIGPIPE, as
/// `cat` does (`reachlab list | head -1`); a device that takes no output is an error
/// that says so (`> /dev/full`). Both used to panic with exit 101.
#[test]
fn output_that_cannot_be_written_is_no_panic() {
    use std::process::Stdio;
    let recording =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/recordings/default/reach_dls_seed7.mcap");
    for args in [vec!["list"], vec!["inspect", recording.to_str().unwrap()]] {
        // A pipe whose reader is gone before the command writes its first line.
        let mut fds = [0; 2];
        // SAFETY: pipe writes two new descriptors into `fds`; the read end is closed at
        // once and the write end is owned by the File from then on.
        let writer = unsafe {
            assert_eq!(libc::pipe(fds.as_mut_ptr()), 0);
            libc::close(fds[0]);
            <std::fs::File as std::os::fd::FromRawFd>::from_raw_fd(fds[1])
        };
        let o = Command::new(env!("CARGO_BIN_EXE_reachlab"))
            .args(&args)
            .stdout(writer)
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(141), "{args:?}: {}", String::from_utf8_lossy(&o.stderr));
        assert!(o.stderr.is_empty(), "{args:?} said: {}", String::from_utf8_lossy(&o.stderr));
    }
    if Path::new("/dev/full").exists() {
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_reachlab")).arg("list").stdout(full).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{err}");
        assert!(err.contains("standard output") && err.contains("No space left"), "{err}");
    }
}

/// A recording every test may read (never written to).
const FIXTURE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/recordings/default/reach_dls_seed7.mcap");

/// Lists and sizes that mean nothing are refused with what is valid, instead of being
/// quietly reinterpreted (`--tasks ''` ran no task, `reach,,reach` ran reach twice,
/// `bench --steps 0` became 100).
#[test]
fn nonsense_lists_and_sizes_are_refused() {
    for (args, says) in [
        (vec!["eval", "--tasks", ""], "empty name"),
        (vec!["eval", "--tasks", "reach,,push"], "empty name"),
        (vec!["eval", "--tasks", "reach,reach"], "given twice"),
        (vec!["eval", "--controllers", "dls,", "--tasks", "reach"], "empty name"),
        (vec!["bench", "--steps", "0"], "at least 100 steps"),
        (vec!["bench", "--repeats", "0"], "1 repeat"),
        (
            vec!["run", "--controller", "qp", "--param", "active_set=2", "--no-record"],
            "neither true (or 1) nor false (or 0)",
        ),
        (vec!["run", "--dt", "1e-9", "--no-record"], "[0.0001, 0.1]"),
        (vec!["run", "--controller", "qp", "--param", "safety=0.3", "--no-record"], "not below influence"),
        (vec!["run", "--controller", "detour", "--param", "safety=0.3", "--no-record"], "not below influence"),
        (vec!["plot", FIXTURE, "--out", "/tmp"], "is a folder"),
        (vec!["snapshot", FIXTURE, "--out", "arm.jpg"], "does not end in .png"),
    ] {
        let o = reachlab(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
}

/// No command writes over its own input, however the output is named (`./X.mcap`, an
/// absolute path, a hard link): `recover X.mcap --out ./X.mcap` used to overwrite the
/// damaged file it was recovering.
#[test]
fn no_command_writes_over_its_input() {
    let d = tmp("cli_own_input");
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/recordings/default/reach_dls_seed7.mcap");
    let input = d.join("X.mcap");
    std::fs::copy(&fixture, &input).unwrap();
    let linked = d.join("link.mcap");
    std::fs::hard_link(&input, &linked).unwrap();
    let before = std::fs::read(&input).unwrap();
    let absolute = input.to_str().unwrap().to_string();
    let cases: Vec<Vec<&str>> = vec![
        vec!["recover", "X.mcap", "--out", "./X.mcap"],
        vec!["recover", "X.mcap", "--out", &absolute],
        vec!["recover", "X.mcap", "--out", "link.mcap"],
        vec!["replay", "X.mcap", "--out", "./X.mcap"],
        vec!["plot", "X.mcap", "--out", "./X.mcap"],
        vec!["snapshot", "X.mcap", "--out", "X.mcap"],
    ];
    for args in cases {
        let o = Command::new(env!("CARGO_BIN_EXE_reachlab")).args(&args).current_dir(&d).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && err.contains("is the input"), "{args:?}: {err}");
        assert_eq!(std::fs::read(&input).unwrap(), before, "{args:?} changed its input");
    }
}

/// A signal stops a batch of IK problems within a moment, even in the middle of a search
/// that would run for hours, and the problems finished are written, marked as stopped
/// (the first signal used to be ignored and the second wrote nothing).
#[cfg(unix)]
#[test]
fn a_signal_stops_ik_and_keeps_the_problems_done() {
    let d = tmp("cli_ik_signal");
    let problems = d.join("problems.json");
    // A reachable pose first (q = 0), then poses 10 m away that no search reaches.
    let reachable = "[0,1,0,0.81725, 1,0,0,0.19145, 0,0,-1,-0.005491, 0,0,0,1]";
    let far = "[1,0,0,10, 0,1,0,10, 0,0,1,10, 0,0,0,1]";
    std::fs::write(&problems, format!(r#"{{"targets": [{reachable}, {far}, {far}], "q0": [[0,0,0,0,0,0]]}}"#)).unwrap();
    let out = d.join("results.json");
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/ur5.urdf");
    let child = Command::new(env!("CARGO_BIN_EXE_reachlab"))
        .args(["ik", "--urdf", urdf, "--base", "base_link", "--tip", "ee_link", "--problems"])
        .arg(&problems)
        .args(["--out", out.to_str().unwrap(), "--searches", "1", "--iters", "2000000000"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Long enough to start and solve the first problem (from q0 it is solved at once).
    std::thread::sleep(std::time::Duration::from_millis(1000));
    assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
    let output = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("stopped by a signal after 1 of 3 problems"), "{stderr}");
    let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(v["results"].as_array().unwrap().len(), 1, "{v}");
    assert!(v["stopped"].as_str().unwrap().contains("1 of 3"), "{v}");
}

#[test]
fn robot_flags_pick_the_robot_of_run_eval_and_bench() {
    let out = tmp("cli_robot");
    let o = reachlab(&[
        "run",
        "--robot",
        "ur5",
        "--task",
        "obstacle_pole",
        "--controller",
        "qp",
        "--episodes",
        "2",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let file = v["episodes"][0]["file"].as_str().unwrap().to_string();
    let inspect = String::from_utf8_lossy(&reachlab(&["inspect", &file]).stdout).to_string();
    assert!(inspect.contains("ee_link"), "the recording's header has the UR5's profile: {inspect}");
    let replay = reachlab(&["replay", &file, "--verify"]);
    assert!(
        String::from_utf8_lossy(&replay.stdout).contains("identical"),
        "{}",
        String::from_utf8_lossy(&replay.stderr)
    );
    // A bare URDF: the hand is chosen and said; a run file names the robot too.
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/panda.urdf");
    let o = reachlab(&["run", "--robot", urdf, "--episodes", "1", "--no-record"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && err.contains("hand frame 'panda_hand'") && err.contains("--hand"), "{err}");
    let config = out.join("run.toml");
    std::fs::write(&config, "robot = \"ur5\"\nepisodes = 1\nrecord = false\n").unwrap();
    let o = reachlab(&["run", "--config", config.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["episodes"].as_array().unwrap().len(), 1, "{}", String::from_utf8_lossy(&o.stderr));
    // Wrong names list the valid ones.
    let o = reachlab(&["run", "--robot", "pandaa", "--no-record"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("unknown robot 'pandaa'") && err.contains("ur5"), "{err}");
    let o = reachlab(&["run", "--robot", urdf, "--hand", "palm", "--no-record"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("frame 'palm' not found"), "{err}");
    // eval leaves out the tasks the robot cannot do, and says so.
    let o = reachlab(&["eval", "--robot", "panda", "--controllers", "dls", "--episodes", "1", "--format", "json"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && err.contains("skipped task gaze"), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["cells"].as_array().unwrap().iter().any(|c| c["task"] == "obstacle_pole"), "{v}");
    // Kinematics need no meshes: kin reads a URDF whose mesh files are elsewhere.
    let urdf = out.join("meshless.urdf");
    std::fs::write(&urdf, r#"<robot name="r"><link name="a"><visual><geometry><mesh filename="package://gone/a.stl"/></geometry></visual></link></robot>"#).unwrap();
    let qs = out.join("q.json");
    std::fs::write(&qs, "[[]]").unwrap();
    let o = reachlab(&["kin", "--urdf", urdf.to_str().unwrap(), "--frame", "a", "--q-file", qs.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // bench measures the robot it is given.
    let o = reachlab(&["bench", "--env-only", "--json", "--steps", "100", "--repeats", "1", "--robot", "ur5"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["robot"], "ur5", "{v}");
    assert_eq!(v["dof"], 6, "{v}");
}

/// `export` and `view`: an export where the build has it, a clear way out where not,
/// and a missing viewer said with how to get one.
#[test]
fn export_and_view_write_rerun_files_or_say_how_to() {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("cli_view");
    let _ = std::fs::remove_dir_all(&dir);
    let out = reachlab(&["run", "--task", "reach", "--episodes", "1", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success());
    let mcap = dir.join("reach_transpose_seed0.mcap");
    let mcap = mcap.to_str().unwrap();
    let rrd = dir.join("reach_transpose_seed0.rrd");

    let export = reachlab(&["export", mcap]);
    let stderr = String::from_utf8_lossy(&export.stderr);
    if cfg!(feature = "rerun") {
        assert!(export.status.success(), "{stderr}");
        assert!(String::from_utf8_lossy(&export.stdout).contains("reach_transpose_seed0.rrd"));
        assert!(rrd.is_file());
    } else {
        assert!(!export.status.success() && stderr.contains("--features rerun"), "{stderr}");
        assert!(!rrd.exists());
    }

    let view = reachlab(&["view", mcap, "--viewer", "/nonexistent/rerun"]);
    let stderr = String::from_utf8_lossy(&view.stderr);
    assert!(!view.status.success());
    assert!(stderr.contains("cannot run /nonexistent/rerun") && stderr.contains("pip install rerun-sdk"), "{stderr}");
    assert!(stderr.contains("Foxglove"), "it names the other way to look: {stderr}");

    let bad = reachlab(&["view", mcap, "--window-size", "12"]);
    let stderr = String::from_utf8_lossy(&bad.stderr);
    assert!(!bad.status.success() && stderr.contains("WIDTHxHEIGHT"), "{stderr}");
}

/// A cell whose task cannot be set up on the robot is `infeasible`, with the seed and
/// why, in every format, and the other cells run: a planar arm has no start posture for
/// the wall (its hand cannot rise over the table) and no reach target it can reach (its
/// hand never leaves its plane), yet it runs `unreachable`.
#[test]
fn an_infeasible_cell_says_why_in_every_format_and_the_grid_goes_on() {
    // A planar two-link arm: its hand never leaves the plane z = 0.
    let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/planar_arm.urdf");
    let eval = |format: &str| {
        let args = [
            "eval",
            "--robot",
            urdf.to_str().unwrap(),
            "--tasks",
            "obstacle_wall,unreachable,reach",
            "--controllers",
            "dls",
        ];
        let o = reachlab(&[&args[..], &["--episodes", "2", "--format", format]].concat());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(
            String::from_utf8_lossy(&o.stderr)
                .contains("infeasible obstacle_wall × dls: seed 0: no collision-free start")
        );
        String::from_utf8(o.stdout).unwrap()
    };
    let md = eval("md");
    assert!(md.contains("| obstacle_wall | dls | infeasible |") && md.contains("| unreachable | dls | "), "{md}");
    assert!(md.contains("reach × dls: infeasible: seed 0: no target the hand can reach"), "{md}");
    assert!(md.contains("obstacle_wall × dls: infeasible: seed 0: no collision-free start in 1000 draws"), "{md}");
    let grid = eval("grid");
    assert!(
        grid.contains("| obstacle_wall | infeasible |") && grid.lines().any(|l| l.starts_with("| unreachable | ")),
        "{grid}"
    );
    let csv = eval("csv");
    assert!(csv.lines().next().unwrap().ends_with(",infeasible"), "{csv}");
    assert!(csv.lines().nth(1).unwrap().contains(",\"seed 0: no collision-free start"), "{csv}");
    assert!(csv.lines().nth(2).unwrap().ends_with(','), "the unreachable cell ran: {csv}");
    let json: serde_json::Value = serde_json::from_str(&eval("json")).unwrap();
    let cells = json["cells"].as_array().unwrap();
    assert!(cells[0]["infeasible"].as_str().unwrap().starts_with("seed 0: no collision-free start"), "{json}");
    assert_eq!(cells[0]["episodes"], 0);
    assert!(cells[1].get("infeasible").is_none() && cells[1]["episodes"] == 2, "{json}");
}

/// `eval --robots` prints one robot × task table of each task's best controller; a task
/// a robot cannot attempt is `–` there (the Panda has no gaze frame), and `--format md`
/// adds each robot's cells.
#[test]
fn eval_robots_prints_each_tasks_best_controller_per_robot() {
    let args = ["eval", "--robots", "humanoid,panda", "--tasks", "reach,gaze", "--controllers", "pinv,dls,gaze"];
    let o = reachlab(&[&args[..], &["--episodes", "2", "--format", "grid"]].concat());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let grid = String::from_utf8(o.stdout).unwrap();
    let lines: Vec<&str> = grid.lines().collect();
    assert_eq!(lines[0], "| task | humanoid | panda |", "{grid}");
    // Both hand controllers reach every time: the first in controller order is named.
    assert_eq!(lines[2], "| reach | 100 % (pinv) | 100 % (pinv) |", "{grid}");
    assert_eq!(lines[3], "| gaze | 100 % (gaze) | – |", "{grid}");
    let o = reachlab(&[&args[..], &["--episodes", "2", "--format", "md"]].concat());
    let md = String::from_utf8(o.stdout).unwrap();
    assert!(md.contains("### humanoid") && md.contains("### panda") && md.contains("skipped task gaze"), "{md}");
    let o = reachlab(&["eval", "--robots", "humanoid,,panda", "--episodes", "1"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("empty name"));
    let o = reachlab(&["eval", "--robots", "humanoid", "--tasks", "reech", "--episodes", "1"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("reech"));
    let o = reachlab(&["eval", "--robots", "humanoid", "--robot", "panda", "--episodes", "1"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("cannot be used with"));
}
