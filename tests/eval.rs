//! An evaluation's episodes run one by one elsewhere (what a Ray worker runs) give the
//! local run's cells and table, bit for bit, and their metrics survive JSON.

use reachlab::engine::EpisodeMetrics;
use reachlab::eval::{Cell, Format, evaluate, grid, render, run_one};
use reachlab::model::RobotChoice;
use reachlab::sim::SimConfig;

#[test]
fn episodes_run_one_by_one_and_sent_as_json_give_the_local_table() {
    let model = RobotChoice::named("humanoid").load().unwrap();
    let sim = SimConfig::default();
    let (tasks, controllers) = (["reach".to_string(), "obstacle_wall".into()], ["dls".to_string(), "detour".into()]);
    let seeds = [3, 4, 5];
    let local = evaluate(&model, &tasks, &controllers, &sim, &seeds, None, 2).unwrap();
    let mut remote = vec![];
    for t in &tasks {
        for c in &controllers {
            let episodes: Vec<EpisodeMetrics> = seeds
                .iter()
                .map(|&s| {
                    let json = serde_json::to_string(&run_one(&model, t, c, &sim, s, None).unwrap()).unwrap();
                    serde_json::from_str(&json).unwrap()
                })
                .collect();
            remote.push(Cell::from_episodes(t, c, &episodes));
        }
    }
    assert_eq!(local, remote);
    for format in [Format::Markdown, Format::Grid, Format::Csv, Format::Json] {
        assert_eq!(render(&local, format, 3, 3), render(&remote, format, 3, 3));
    }
}

#[test]
fn metrics_read_back_equal_and_a_bad_unit_is_refused() {
    let model = RobotChoice::named("humanoid").load().unwrap();
    let m = run_one(&model, "gaze", "gaze", &SimConfig::default(), 9, None).unwrap();
    let json = serde_json::to_string(&m).unwrap();
    assert_eq!(serde_json::from_str::<EpisodeMetrics>(&json).unwrap(), m);
    let bad = json.replace("\"error_unit\":\"rad\"", "\"error_unit\":\"furlong\"");
    let e = serde_json::from_str::<EpisodeMetrics>(&bad).unwrap_err().to_string();
    assert!(e.contains("furlong") && e.contains("valid: m, rad, N"), "{e}");
}

#[test]
fn the_grid_of_all_leaves_out_what_the_robot_cannot_run_and_says_why() {
    let panda = RobotChoice::named("panda").load().unwrap();
    let g = grid(&panda, "all", "all").unwrap();
    assert!(g.tasks.contains(&"reach".to_string()) && !g.tasks.contains(&"gaze".to_string()));
    assert!(g.skipped.iter().any(|s| s.starts_with("task gaze: ")), "{:?}", g.skipped);
    let e = grid(&panda, "reach,,gaze", "all").unwrap_err().to_string();
    assert!(e.contains("empty name") && e.contains("from: reach"), "{e}");
    assert!(grid(&panda, "reach,reach", "dls").unwrap_err().to_string().contains("given twice"));
}

#[test]
fn a_named_task_the_robot_cannot_run_is_refused_before_any_work() {
    let panda = RobotChoice::named("panda").load().unwrap();
    let e = grid(&panda, "reach,gaze", "dls").unwrap_err().to_string();
    assert!(e.contains("gaze"), "{e}");
    assert!(grid(&panda, "reach", "no_such").unwrap_err().to_string().contains("no_such"));
}
