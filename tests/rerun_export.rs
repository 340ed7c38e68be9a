//! `reachlab export --rrd` (cargo feature `rerun`): what an exported file holds, what
//! `--until` keeps, and that the input is never written over. `.ci/run` runs it with
//! `--features rerun`, then opens the files in a real Rerun viewer
//! (`tests/python/check_viewer.py`).
#![cfg(feature = "rerun")]

mod common;

use reachlab::RobotModel;
use reachlab::controllers::make_controller;
use reachlab::engine::{Engine, run_episode};
use reachlab::record::{RecordedEpisode, RrdOptions, export_rrd};
use reachlab::sim::SimConfig;
use reachlab::tasks::make_task;
use std::path::{Path, PathBuf};

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn record(model: &RobotModel, task: &str, controller: &str, path: &Path) {
    let mut engine = Engine::new(model, make_task(task, model).unwrap(), SimConfig::default()).unwrap();
    let mut controller = make_controller(controller, model).unwrap();
    run_episode(&mut engine, controller.as_mut(), 1, Some(path)).unwrap();
}

fn visuals(model: &RobotModel) -> usize {
    model.links().iter().map(|l| l.visuals.len()).sum()
}

#[test]
fn an_export_holds_every_state_visual_and_scene_solid_and_appears_only_when_complete() {
    let d = dir("rrd_whole");
    let mcap = d.join("window.mcap");
    let model = RobotModel::humanoid().unwrap();
    record(&model, "obstacle_window", "qp", &mcap);
    let episode = RecordedEpisode::load(&mcap).unwrap();
    let out = d.join("window.rrd");
    let s = export_rrd(&mcap, &out, &RrdOptions::default()).unwrap();
    assert_eq!(s.steps, episode.joints.len());
    assert!((s.duration_s - episode.duration_s()).abs() < 1e-9);
    let solids = episode.scene.last().unwrap().1.len();
    assert_eq!(s.geometry_entities, visuals(&model) + solids);
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[..4], b"RRF2", "a Rerun file");
    assert_eq!(s.bytes, bytes.len() as u64);
    let names: Vec<_> = std::fs::read_dir(&d).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert_eq!(names.len(), 2, "no partial file left: {names:?}");
}

#[test]
fn until_keeps_the_episode_up_to_that_time() {
    let d = dir("rrd_until");
    let mcap = d.join("push.mcap");
    record(&RobotModel::humanoid().unwrap(), "push", "dls", &mcap);
    let whole = export_rrd(&mcap, &d.join("whole.rrd"), &RrdOptions::default()).unwrap();
    let part =
        export_rrd(&mcap, &d.join("part.rrd"), &RrdOptions { until_s: Some(0.3), ..Default::default() }).unwrap();
    assert_eq!(part.steps, 16, "t = 0, 0.02, …, 0.30");
    assert!((part.duration_s - 0.3).abs() < 1e-9);
    assert!(whole.steps > part.steps && part.bytes < whole.bytes);
    for (options, said) in [
        (RrdOptions { until_s: Some(-1.0), ..Default::default() }, "give a time ≥ 0"),
        (RrdOptions { playback_speed: 0.0, ..Default::default() }, "give a positive factor"),
    ] {
        let e = export_rrd(&mcap, &d.join("bad.rrd"), &options).unwrap_err().to_string();
        assert!(e.contains(said), "{e}");
    }
    assert!(!d.join("bad.rrd").exists());
}

#[test]
fn the_input_is_never_written_over_and_a_bad_input_writes_nothing() {
    let d = dir("rrd_refusals");
    let mcap = d.join("reach.mcap");
    record(&RobotModel::humanoid().unwrap(), "reach", "dls", &mcap);
    let before = std::fs::read(&mcap).unwrap();
    let e = export_rrd(&mcap, &mcap, &RrdOptions::default()).unwrap_err().to_string();
    assert!(e.contains("is the input") && e.contains("reach.mcap"), "{e}");
    assert_eq!(std::fs::read(&mcap).unwrap(), before);

    let not_mcap = d.join("notes.mcap");
    std::fs::write(&not_mcap, "not a recording").unwrap();
    let out = d.join("notes.rrd");
    let e = export_rrd(&not_mcap, &out, &RrdOptions::default()).unwrap_err().to_string();
    assert!(e.contains("notes.mcap"), "{e}");
    assert!(!out.exists() && !d.join("notes.rrd.partial").exists());
}

#[test]
fn a_mesh_robot_exports_its_meshes_from_the_recording_alone() {
    let Some(robots) = common::robot_data() else { return };
    let share = robots.parent().and_then(|p| p.parent()).unwrap().to_path_buf();
    let profile = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/robots/so101.toml");
    let choice =
        reachlab::model::RobotChoice { package_path: vec![share], ..reachlab::model::RobotChoice::named(profile) };
    let model = choice.load().unwrap();
    let meshes = model.meshes().len();
    assert!(meshes > 0);
    let d = dir("rrd_mesh");
    let mcap = d.join("so101.mcap");
    record(&model, "reach", "dls", &mcap);
    let s = export_rrd(&mcap, &d.join("so101.rrd"), &RrdOptions::default()).unwrap();
    let solids = RecordedEpisode::load(&mcap).unwrap().scene.last().unwrap().1.len();
    assert_eq!(s.geometry_entities, visuals(&model) + solids, "every visual, meshes included");
}

#[test]
fn recordings_made_before_contacts_and_gaze_were_recorded_still_export() {
    let fixtures = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/recordings");
    let d = dir("rrd_old");
    for name in ["dt0.01x5/reach_gaze_priority_seed3.mcap", "gym/push_hand_velocity_ep0.mcap"] {
        let mcap = Path::new(fixtures).join(name);
        let episode = RecordedEpisode::load(&mcap).unwrap();
        assert!(episode.contacts.is_empty(), "{name} predates /contacts");
        let out = d.join(mcap.file_name().unwrap()).with_extension("rrd");
        let s = export_rrd(&mcap, &out, &RrdOptions::default()).unwrap();
        assert_eq!(s.steps, episode.joints.len(), "{name}");
        assert_eq!(s.geometry_entities, visuals(&episode.model) + episode.scene.last().unwrap().1.len(), "{name}");
    }
}
