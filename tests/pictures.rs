//! `reachlab plot` and `reachlab snapshot`: PNGs of the stated size with something
//! drawn in them, and clear errors for bad times, sizes and files.

use reachlab::controllers::make_controller;
use reachlab::engine::Engine;
use reachlab::model::RobotModel;
use reachlab::picture::{plot, snapshot};
use reachlab::record::RecordedEpisode;
use reachlab::sim::SimConfig;
use reachlab::tasks::make_task;
use std::path::{Path, PathBuf};
use std::process::Command;

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn record(task: &str, path: &Path) {
    let model = RobotModel::humanoid().unwrap();
    let mut engine = Engine::new(&model, make_task(task, &model).unwrap(), SimConfig::default()).unwrap();
    let mut controller = make_controller("qp", &model).unwrap();
    reachlab::engine::run_episode(&mut engine, controller.as_mut(), 3, Some(path)).unwrap();
}

/// Width, height and RGB(A) pixels of a PNG.
fn decode(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let pixels = buf[..info.buffer_size()].chunks(channels).map(|p| [p[0], p[1], p[2]]).collect();
    (info.width, info.height, pixels)
}

/// Fraction of pixels that are not white, and how many distinct colours there are.
fn ink(pixels: &[[u8; 3]]) -> (f64, usize) {
    let drawn = pixels.iter().filter(|p| **p != [255, 255, 255]).count();
    let mut colours: Vec<[u8; 3]> = pixels.to_vec();
    colours.sort_unstable();
    colours.dedup();
    (drawn as f64 / pixels.len() as f64, colours.len())
}

#[test]
fn plot_and_snapshot_write_pngs_of_the_stated_size_with_the_scene_in_them() {
    let d = dir("pictures");
    let file = d.join("pole.mcap");
    record("obstacle_pole", &file);
    let episode = RecordedEpisode::load(&file).unwrap();
    assert_eq!(episode.rewards.len() + 1, episode.joints.len(), "one /reward per step after reset");
    assert_eq!(episode.reward_names, ["distance", "collision", "control_effort", "success"]);
    assert_eq!(episode.header()["task_error_unit"], "m");
    // The recorded error is the task's: it ends below the tolerance on a success.
    let tolerance: f64 = episode.header()["task.tolerance"].parse().unwrap();
    assert!(episode.rewards.last().unwrap().error < tolerance);
    assert!(episode.rewards[0].error > tolerance);

    let png = d.join("plot.png");
    plot(&episode, &png, (900, 700)).unwrap();
    let (w, h, pixels) = decode(&png);
    assert_eq!((w, h), (900, 700));
    let (drawn, colours) = ink(&pixels);
    assert!(drawn > 0.05 && colours > 20, "plot nearly empty: {drawn} drawn, {colours} colours");

    let arm = d.join("arm.png");
    snapshot(&episode, 0.5, &arm, (1200, 500)).unwrap();
    let (w, h, pixels) = decode(&arm);
    assert_eq!((w, h), (1200, 500));
    let (drawn, colours) = ink(&pixels);
    assert!(drawn > 0.1 && colours > 20, "snapshot nearly empty: {drawn} drawn, {colours} colours");
    // The table (its recorded colour) and the pole obstacle are drawn.
    let table = episode.scene_at(0.5).iter().find(|s| s.id == "table").unwrap().rgba;
    let rgb = |c: [f32; 4]| [0, 1, 2].map(|i| (c[i] * 255.0) as u8);
    assert!(pixels.contains(&rgb(table)), "no table-coloured pixel");
    let pole = episode.scene_at(0.5).iter().find(|s| s.id == "pole").expect("no pole in the scene");
    // The pole is translucent: its colour blends with what is behind it.
    let near = |c: [u8; 3]| pixels.iter().any(|p| (0..3).all(|i| p[i].abs_diff(c[i]) < 40));
    assert!(near(rgb(pole.rgba)), "no pole-coloured pixel");
}

#[test]
fn bad_times_sizes_and_files_get_clear_errors() {
    let d = dir("pictures_bad");
    let file = d.join("reach.mcap");
    record("reach", &file);
    let episode = RecordedEpisode::load(&file).unwrap();
    let e = snapshot(&episode, 99.0, &d.join("a.png"), (800, 400)).unwrap_err().to_string();
    assert!(e.contains("outside the recording") && e.contains("0–"), "{e}");
    let e = plot(&episode, &d.join("b.png"), (10, 400)).unwrap_err().to_string();
    assert!(e.contains("200–8000"), "{e}");
    assert!(!d.join("a.png").exists() && !d.join("b.png").exists());
    let bytes = std::fs::read(&file).unwrap();
    std::fs::write(d.join("cut.mcap"), &bytes[..bytes.len() / 2]).unwrap();
    let e = RecordedEpisode::load(&d.join("cut.mcap")).err().unwrap().to_string();
    assert!(e.contains("truncated") && e.contains("reachlab recover"), "{e}");

    // The commands, end to end.
    let bin = env!("CARGO_BIN_EXE_reachlab");
    let out = Command::new(bin).arg("plot").arg(&file).arg("--out").arg(d.join("p.png")).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(decode(&d.join("p.png")).0, 1600);
    let out = Command::new(bin).arg("snapshot").arg(&file).args(["--t=-1", "--out"]).arg(d.join("s.png")).output();
    let out = out.unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("outside the recording"));
}
