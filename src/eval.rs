//! Every controller on every task over the same seeds, summarised cell by cell.

use crate::controllers::make_controller;
use crate::engine::{Engine, EpisodeMetrics, run_episode};
use crate::error::{Error, Result};
use crate::model::RobotModel;
use crate::sim::{Sim, SimConfig};
use crate::tasks::make_task;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The controller that solves `task` best in the eval grid (docs/eval.md): what the
/// conformance suite and the soak run each task under. `dls` for a name it does not know.
pub fn best_controller(task: &str) -> &'static str {
    match task {
        "reach_pose" => "dls_pose",
        "gaze" => "gaze",
        "reach_gaze" => "priority",
        "obstacle_wall" | "obstacle_window" | "obstacle_moving" => "detour",
        "obstacle_pole" | "slide" => "qp",
        "unreachable" => "transpose",
        "singular_start" => "nullspace",
        _ => "dls",
    }
}

/// What one controller did on one task over `episodes` seeded episodes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell {
    /// Task name.
    pub task: String,
    /// Controller name.
    pub controller: String,
    /// Episodes run (seeds S … S + episodes − 1).
    pub episodes: usize,
    /// Fraction of episodes that succeeded.
    pub success_rate: f64,
    /// Median simulated time to success over the successful episodes (s).
    pub median_time_to_success_s: Option<f64>,
    /// Median final task error, in `error_unit`.
    pub median_final_error: f64,
    /// Unit of the task error.
    pub error_unit: &'static str,
    /// Fraction of episodes with at least one step of a robot link touching the scene
    /// (expected in the contact tasks, a collision elsewhere).
    pub collision_rate: f64,
    /// Fraction of episodes with at least one step of two links touching.
    pub self_contact_rate: f64,
    /// Deepest penetration over all episodes (m).
    pub max_penetration_m: f64,
    /// Largest joint-limit violation over all episodes (rad).
    pub max_limit_violation_rad: f64,
    /// Largest distance the hard joint stops put a joint back over all episodes (rad).
    pub max_stop_correction_rad: f64,
    /// Mean hand path length (m).
    pub mean_path_length_m: f64,
    /// Mean fraction of control ticks whose command was saturated.
    pub mean_saturated_fraction: f64,
    /// Largest commanded joint acceleration over all episodes (rad/s² or m/s²; see
    /// [`EpisodeMetrics::peak_command_acceleration`]).
    pub max_command_acceleration: f64,
    /// Worst chatter over all episodes: command reversals per joint per second (see
    /// [`EpisodeMetrics::command_reversals_per_s`]).
    pub max_command_reversals_per_s: f64,
}

impl Cell {
    /// Summarises the episodes of one task × controller.
    pub fn from_episodes(task: &str, controller: &str, all: &[EpisodeMetrics]) -> Self {
        let n = all.len().max(1) as f64;
        let mean = |f: &dyn Fn(&EpisodeMetrics) -> f64| all.iter().map(f).sum::<f64>() / n;
        let max = |f: &dyn Fn(&EpisodeMetrics) -> f64| all.iter().map(f).fold(0.0, f64::max);
        let mut times: Vec<f64> = all.iter().filter_map(|m| m.time_to_success_s).collect();
        let mut errors: Vec<f64> = all.iter().map(|m| m.final_error).collect();
        Self {
            task: task.into(),
            controller: controller.into(),
            episodes: all.len(),
            success_rate: mean(&|m| f64::from(u8::from(m.success))),
            median_time_to_success_s: median(&mut times),
            median_final_error: median(&mut errors).unwrap_or(f64::NAN),
            error_unit: all.first().map_or("", |m| m.error_unit),
            collision_rate: mean(&|m| f64::from(u8::from(m.contact_steps > 0))),
            self_contact_rate: mean(&|m| f64::from(u8::from(m.self_contact_steps > 0))),
            max_penetration_m: max(&|m| m.max_penetration_m),
            max_limit_violation_rad: max(&|m| m.max_limit_violation_rad),
            max_stop_correction_rad: max(&|m| m.max_stop_correction_rad),
            mean_path_length_m: mean(&|m| m.path_length_m),
            mean_saturated_fraction: mean(&|m| m.saturated_fraction),
            max_command_acceleration: max(&|m| m.peak_command_acceleration),
            max_command_reversals_per_s: max(&|m| m.command_reversals_per_s),
        }
    }
}

/// The median of `v` (sorted in place): the middle value, or the mean of the middle two
/// for an even count; `None` when empty. The one median every reachlab figure uses.
pub fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let mid = v.len() / 2;
    Some(if v.len() % 2 == 1 { v[mid] } else { 0.5 * (v[mid - 1] + v[mid]) })
}

/// Runs one episode per seed of every task under every controller on
/// `model` with the physics settings `sim` (checked before any work starts), on
/// up to `threads` worker threads (each cell is independent and seeded, so the result
/// does not depend on the thread count). With `record`, episode files go to
/// `record/TASK/CONTROLLER_seedS.mcap`. Cells come back in task-major order.
pub fn evaluate(
    model: &RobotModel,
    tasks: &[String],
    controllers: &[String],
    sim: &SimConfig,
    seeds: &[u64],
    record: Option<&Path>,
    threads: usize,
) -> Result<Vec<Cell>> {
    Sim::new(model, *sim)?;
    // Fail on a bad name before any work starts.
    for t in tasks {
        make_task(t, model)?;
    }
    for c in controllers {
        make_controller(c, model)?;
    }
    let pairs: Vec<(&String, &String)> = tasks.iter().flat_map(|t| controllers.iter().map(move |c| (t, c))).collect();
    let next = AtomicUsize::new(0);
    // A stop request ends every worker's episode at its next step, and no new cell starts.
    let generation = crate::stop::stop_generation();
    let mut done: Vec<(usize, Result<Cell>)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..threads.clamp(1, pairs.len().max(1)))
            .map(|_| {
                scope.spawn(|| {
                    let mut cells = vec![];
                    loop {
                        let i = next.fetch_add(1, Ordering::Relaxed);
                        let Some((task, controller)) = pairs.get(i) else { break cells };
                        if crate::stop::stopped_since(generation) {
                            break cells;
                        }
                        cells.push((i, run_cell(model, task, controller, sim, seeds, record, generation)));
                    }
                })
            })
            .collect();
        workers.into_iter().flat_map(|w| w.join().unwrap_or_default()).collect()
    });
    if crate::stop::stopped_since(generation) {
        let finished = done.iter().filter(|(_, cell)| cell.is_ok()).count();
        return Err(Error::Stopped {
            done: format!("{finished} of {} task × controller cells; every recording written is complete", pairs.len()),
        });
    }
    if done.len() != pairs.len() {
        return Err(Error::Sim(format!("an evaluation worker panicked; {} of {} cells ran", done.len(), pairs.len())));
    }
    done.sort_by_key(|(i, _)| *i);
    done.into_iter().map(|(_, cell)| cell).collect()
}

/// One task × controller over `seeds`, stopped by a request after `generation`.
fn run_cell(
    model: &RobotModel,
    task: &str,
    controller: &str,
    sim: &SimConfig,
    seeds: &[u64],
    record: Option<&Path>,
    generation: u64,
) -> Result<Cell> {
    let mut engine = Engine::new(model, make_task(task, model)?, *sim)?;
    let mut c = make_controller(controller, model)?;
    let mut all = Vec::with_capacity(seeds.len());
    for &s in seeds {
        // A stop between two episodes ends the cell too.
        if crate::stop::stopped_since(generation) {
            return Err(Error::Interrupted { time_s: 0.0 });
        }
        let file: Option<PathBuf> = record.map(|dir| dir.join(task).join(format!("{controller}_seed{s}.mcap")));
        all.push(run_episode(&mut engine, c.as_mut(), s, file.as_deref())?);
    }
    Ok(Cell::from_episodes(task, controller, &all))
}

/// The cells as a Markdown table (one row per task × controller).
pub fn markdown(cells: &[Cell]) -> String {
    let mut out = String::from(
        "| task | controller | success | median t (s) | median final error | scene contact | self contact | max pen. (mm) | max limit viol. (mrad) | max stop corr. (mrad) | path (m) | saturated | peak cmd accel. (rad/s²) | reversals (/joint/s) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for c in cells {
        out.push_str(&format!(
            "| {} | {} | {:.0} % | {} | {} {} | {:.0} % | {:.0} % | {:.1} | {:.2} | {:.2} | {:.2} | {:.0} % | {:.0} | {:.1} |\n",
            c.task,
            c.controller,
            100.0 * c.success_rate,
            c.median_time_to_success_s.map_or("–".into(), |t| format!("{t:.2}")),
            significant(c.median_final_error),
            c.error_unit,
            100.0 * c.collision_rate,
            100.0 * c.self_contact_rate,
            1e3 * c.max_penetration_m,
            1e3 * c.max_limit_violation_rad,
            1e3 * c.max_stop_correction_rad,
            c.mean_path_length_m,
            100.0 * c.mean_saturated_fraction,
            c.max_command_acceleration,
            c.max_command_reversals_per_s,
        ));
    }
    out
}

/// Success rates as a Markdown grid: one row per task, one column per controller (in
/// the order they first appear).
pub fn success_grid(cells: &[Cell]) -> String {
    let mut tasks: Vec<&str> = vec![];
    let mut controllers: Vec<&str> = vec![];
    for c in cells {
        if !tasks.contains(&c.task.as_str()) {
            tasks.push(&c.task);
        }
        if !controllers.contains(&c.controller.as_str()) {
            controllers.push(&c.controller);
        }
    }
    let mut out = format!("| task | {} |\n|---|{}\n", controllers.join(" | "), "---|".repeat(controllers.len()));
    for t in tasks {
        out.push_str(&format!("| {t} |"));
        for c in &controllers {
            let rate = cells.iter().find(|x| x.task == t && x.controller == *c).map(|x| x.success_rate);
            out.push_str(&rate.map_or(" – |".into(), |r| format!(" {:.0} |", 100.0 * r)));
        }
        out.push('\n');
    }
    out
}

/// The cells as CSV with a header line.
pub fn csv(cells: &[Cell]) -> String {
    let mut out = String::from(
        "task,controller,episodes,success_rate,median_time_to_success_s,median_final_error,error_unit,collision_rate,self_contact_rate,max_penetration_m,max_limit_violation_rad,max_stop_correction_rad,mean_path_length_m,mean_saturated_fraction,max_command_acceleration,max_command_reversals_per_s\n",
    );
    for c in cells {
        out.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n",
            c.task,
            c.controller,
            c.episodes,
            c.success_rate,
            c.median_time_to_success_s.map_or(String::new(), |t| t.to_string()),
            c.median_final_error,
            c.error_unit,
            c.collision_rate,
            c.self_contact_rate,
            c.max_penetration_m,
            c.max_limit_violation_rad,
            c.max_stop_correction_rad,
            c.mean_path_length_m,
            c.mean_saturated_fraction,
            c.max_command_acceleration,
            c.max_command_reversals_per_s
        ));
    }
    out
}

/// Three significant digits.
fn significant(x: f64) -> String {
    if !x.is_finite() || x == 0.0 {
        return format!("{x}");
    }
    let digits = (2 - x.abs().log10().floor() as i32).max(0) as usize;
    format!("{x:.digits$}")
}
