//! The evaluation for `reachlab.eval`: the grid, one episode (what each local thread or
//! Ray task runs) and the table of their metrics, each the Rust `reachlab eval`'s own.

use crate::{python_error, sim};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use reachlab::Error;
use reachlab::engine::EpisodeMetrics;
use reachlab::eval::{Cell, Format, grid, render, run_one};
use reachlab::model::{RobotChoice, RobotModel};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, OnceLock};

/// The robot named `robot` (as `--robot` takes it), loaded once per process: a short
/// episode costs about three times a load, and a Ray worker runs many. A file changed
/// after its first load is not read again in this process.
fn robot_model(robot: &str) -> reachlab::Result<Arc<RobotModel>> {
    static MODELS: OnceLock<Mutex<HashMap<String, Arc<RobotModel>>>> = OnceLock::new();
    let models = MODELS.get_or_init(Default::default);
    if let Some(m) = models.lock().ok().and_then(|m| m.get(robot).cloned()) {
        return Ok(m);
    }
    let model = Arc::new(RobotChoice::named(robot).load()?);
    if let Ok(mut m) = models.lock() {
        m.insert(robot.to_string(), model.clone());
    }
    Ok(model)
}

/// The tasks and controllers of an evaluation on `robot` from comma-separated lists (or
/// `all`: every one the robot can run), and why each one of `all` left out was.
#[pyfunction]
pub fn eval_grid(
    py: Python<'_>,
    robot: &str,
    tasks: &str,
    controllers: &str,
) -> PyResult<(Vec<String>, Vec<String>, Vec<String>)> {
    py.detach(|| {
        let g = grid(&*robot_model(robot)?, tasks, controllers)?;
        Ok::<_, Error>((g.tasks, g.controllers, g.skipped))
    })
    .map_err(python_error)
}

/// One episode of an evaluation (`task` under `controller` from `seed`, settings as the
/// envs take them, recorded under `record_dir/TASK/CONTROLLER_seedS.mcap` if given): its
/// metrics as JSON, which `eval_table` reads back bit for bit. The GIL is released; a
/// stop request (`request_stop`) ends it at its next step.
#[pyfunction]
#[pyo3(signature = (task, controller, seed, robot = "humanoid", dt = 0.02, substeps = 1, acceleration_limits = true, record_dir = None, chatter_stop = true))]
#[allow(clippy::too_many_arguments)]
pub fn eval_episode(
    py: Python<'_>,
    task: &str,
    controller: &str,
    seed: u64,
    robot: &str,
    dt: f64,
    substeps: u32,
    acceleration_limits: bool,
    record_dir: Option<PathBuf>,
    chatter_stop: bool,
) -> PyResult<String> {
    let sim = sim(dt, substeps, acceleration_limits, chatter_stop);
    py.detach(|| match run_one(&*robot_model(robot)?, task, controller, &sim, seed, record_dir.as_deref()) {
        Ok(m) => serde_json::to_string(&m).map_err(|e| Error::Sim(format!("episode metrics to JSON: {e}"))),
        // The task cannot be set up on this robot: `eval_table` makes the cell infeasible.
        Err(Error::Infeasible { why, .. }) => {
            Ok(serde_json::json!({ "infeasible": format!("seed {seed}: {why}") }).to_string())
        }
        Err(e) => Err(e),
    })
    .map_err(python_error)
}

/// The table of an evaluation of `episodes` episodes per cell from `seed`: `cells` as
/// (task, controller, the JSON of each episode's metrics), in `format` (`md`, `grid`,
/// `csv`, `json`), what `reachlab eval --format` prints for the same seeds.
#[pyfunction]
pub fn eval_table(
    cells: Vec<(String, String, Vec<String>)>,
    format: &str,
    episodes: u64,
    seed: u64,
) -> PyResult<String> {
    let format = Format::named(format).map_err(python_error)?;
    let cells = cells
        .iter()
        .map(|(task, controller, episodes)| {
            // An episode whose task could not be set up (the first, in seed order) makes
            // the cell infeasible, as in `reachlab eval`.
            let infeasible = episodes.iter().find_map(|json| {
                let v: serde_json::Value = serde_json::from_str(json).ok()?;
                v.get("infeasible")?.as_str().map(str::to_string)
            });
            if let Some(why) = infeasible {
                return Ok(Cell::infeasible(task, controller, why));
            }
            let all = episodes
                .iter()
                .map(|json| serde_json::from_str::<EpisodeMetrics>(json))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| PyValueError::new_err(format!("episode metrics of {task} × {controller}: {e}")))?;
            Ok(Cell::from_episodes(task, controller, &all))
        })
        .collect::<PyResult<Vec<_>>>()?;
    Ok(render(&cells, format, episodes, seed))
}

/// Asks every episode under way in this process to stop at its next step (what Ctrl-C
/// does to a local evaluation).
#[pyfunction]
pub fn request_stop() {
    reachlab::engine::request_stop();
}
