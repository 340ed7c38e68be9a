//! Every controller on every task over the same seeds, summarised cell by cell.

mod cell;
mod grid;
mod robots;
mod table;

pub use cell::{Cell, median};
pub use grid::{Grid, grid, grid_for_comparison};
pub use robots::{RobotEval, best_cell, render_robots, robot_label};
pub use table::{Format, csv, markdown, render, success_grid};

use crate::controllers::make_controller;
use crate::engine::{Engine, EpisodeMetrics, Recorder, run_episode};
use crate::error::{Error, Result};
use crate::model::RobotModel;
use crate::sim::{Sim, SimConfig};
use crate::tasks::make_task;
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
    // One recorder for the cell: each file closes while the next episode runs.
    let mut recorder: Option<Recorder> = None;
    for &s in seeds {
        // A stop between two episodes ends the cell too.
        if crate::stop::stopped_since(generation) {
            return Err(Error::Interrupted { time_s: 0.0 });
        }
        let file = episode_file(record, task, controller, s);
        if let Some(f) = file.as_deref() {
            Recorder::next_file(&mut recorder, f, None, Default::default());
        }
        match engine.run_episode(c.as_mut(), s, &mut recorder) {
            Ok(metrics) => all.push(EpisodeMetrics { file, ..metrics }),
            // The task cannot be set up on this robot: the cell says why, the grid goes on.
            Err(Error::Infeasible { why, .. }) => {
                return Ok(Cell::infeasible(task, controller, format!("seed {s}: {why}")));
            }
            Err(e) => return Err(e),
        }
    }
    Recorder::close_slot(&mut recorder)?;
    Ok(Cell::from_episodes(task, controller, &all))
}

/// Where [`evaluate`] records the episode of `seed`: `record/TASK/CONTROLLER_seedS.mcap`.
fn episode_file(record: Option<&Path>, task: &str, controller: &str, seed: u64) -> Option<PathBuf> {
    record.map(|dir| dir.join(task).join(format!("{controller}_seed{seed}.mcap")))
}

/// One episode of an evaluation on its own: `task` under `controller` from `seed`, on a
/// new engine, recorded where [`evaluate`] would record it. Its metrics are those of the
/// same episode inside [`evaluate`], so cells summarised from episodes run anywhere (on
/// other threads, processes or machines) equal the local run's, bit for bit; what a
/// distributed evaluation runs for each episode. Stopped by a stop request
/// ([`request_stop`](crate::engine::request_stop)) at its next step.
pub fn run_one(
    model: &RobotModel,
    task: &str,
    controller: &str,
    sim: &SimConfig,
    seed: u64,
    record: Option<&Path>,
) -> Result<EpisodeMetrics> {
    let mut engine = Engine::new(model, make_task(task, model)?, *sim)?;
    let mut c = make_controller(controller, model)?;
    run_episode(&mut engine, c.as_mut(), seed, episode_file(record, task, controller, seed).as_deref())
}
