//! Several robots' evaluations side by side (`reachlab eval --robots`): for every task,
//! each robot's best controller and its success rate.

use super::Cell;
use super::table::{Format, first_seen, quoted};

/// One robot's evaluation: its label (`ur5` for `assets/robots/ur5.toml`), its cells,
/// and why each task or controller it cannot run was left out.
#[derive(Debug, Clone)]
pub struct RobotEval {
    /// The column's name.
    pub robot: String,
    /// Its cells, task-major.
    pub cells: Vec<Cell>,
    /// Tasks and controllers it cannot run, and why (`task gaze: …`).
    pub skipped: Vec<String>,
}

/// The label of a robot as `--robot` takes it: a name as given, a file by its stem.
pub fn robot_label(robot: &str) -> String {
    let path = std::path::Path::new(robot);
    match path.extension() {
        Some(_) => path.file_stem().map_or(robot.to_string(), |s| s.to_string_lossy().into_owned()),
        None => robot.to_string(),
    }
}

/// The cell of `task` with the highest success rate among the cells that ran (the first
/// in controller order on a tie); `None` when the robot has no such cell.
pub fn best_cell<'a>(cells: &'a [Cell], task: &str) -> Option<&'a Cell> {
    let ran = cells.iter().filter(|c| c.task == task && c.infeasible.is_none());
    ran.fold(None, |best: Option<&Cell>, c| match best {
        Some(b) if b.success_rate >= c.success_rate => Some(b),
        _ => Some(c),
    })
}

/// What one robot shows for one task: `100 % (dls)` (no controller named at 0 %),
/// `infeasible` (no controller's cell could be set up), or `–` (the robot cannot
/// attempt the task).
fn summary(eval: &RobotEval, task: &str) -> String {
    match best_cell(&eval.cells, task) {
        Some(c) if c.success_rate == 0.0 => "0 %".into(),
        Some(c) => format!("{:.0} % ({})", 100.0 * c.success_rate, c.controller),
        None if eval.cells.iter().any(|c| c.task == task) => "infeasible".into(),
        None => "–".into(),
    }
}

/// The robot × task table in `format`, without a trailing newline: `grid`, the best
/// controller per cell; `md`, that and then each robot's full table; `csv`, one line per
/// robot × task; `json`, every robot's cells.
pub fn render_robots(evals: &[RobotEval], format: Format, episodes: u64, seed: u64) -> String {
    let tasks = first_seen(evals.iter().flat_map(|e| &e.cells).map(|c| c.task.as_str()));
    let table = || {
        let names: Vec<&str> = evals.iter().map(|e| e.robot.as_str()).collect();
        let mut out = format!("| task | {} |\n|---|{}\n", names.join(" | "), "---|".repeat(names.len()));
        for t in &tasks {
            let row: Vec<String> = evals.iter().map(|e| summary(e, t)).collect();
            out.push_str(&format!("| {t} | {} |\n", row.join(" | ")));
        }
        out
    };
    let text = match format {
        Format::Grid => table(),
        Format::Markdown => {
            let mut out = table();
            for e in evals {
                out.push_str(&format!("\n### {}\n\n{}\n", e.robot, super::markdown(&e.cells).trim_end()));
                for why in &e.skipped {
                    out.push_str(&format!("\nskipped {why}"));
                }
                out.push('\n');
            }
            out
        }
        Format::Csv => {
            let mut out = String::from("robot,task,best_controller,success_rate,infeasible\n");
            for e in evals {
                for t in &tasks {
                    if let Some(c) = best_cell(&e.cells, t) {
                        out.push_str(&format!("{},{t},{},{},\n", e.robot, c.controller, c.success_rate));
                    } else if let Some(why) =
                        e.cells.iter().find(|c| c.task == *t).and_then(|c| c.infeasible.as_deref())
                    {
                        out.push_str(&format!("{},{t},,,{}\n", e.robot, quoted(why)));
                    }
                }
            }
            out
        }
        Format::Json => {
            let robots: Vec<serde_json::Value> = evals
                .iter()
                .map(|e| serde_json::json!({ "robot": e.robot, "cells": e.cells, "skipped": e.skipped }))
                .collect();
            serde_json::json!({ "robots": robots, "episodes": episodes, "seed": seed }).to_string()
        }
    };
    text.trim_end().to_string()
}
