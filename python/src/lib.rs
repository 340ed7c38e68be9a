//! `reachlab._native`: the Rust gym envs ([`TaskEnv`], [`VecEnv`]) and the evaluation
//! for Python. The Gymnasium classes around them are in `python/reachlab/`; this module
//! only moves numbers across, with the GIL released while the simulation runs.
//!
//! [`TaskEnv`]: reachlab::gym::TaskEnv
//! [`VecEnv`]: reachlab::gym::VecEnv

mod env;
mod eval;
mod info;
mod vec_env;

use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use reachlab::Error;
use reachlab::gym::{ActionMode, EnvConfig};
use reachlab::model::RobotChoice;
use reachlab::record::RecordingFormat;
use reachlab::sim::SimConfig;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// A reachlab error as the Python exception a caller expects: `ValueError` for a bad
/// argument (an action of the wrong shape or with a NaN, an unknown name, a bad
/// setting), `RuntimeError` for the rest, with reachlab's message.
fn python_error(e: Error) -> PyErr {
    match e {
        Error::InvalidAction { .. }
        | Error::Dimension { .. }
        | Error::InvalidValue { .. }
        | Error::UnknownName { .. }
        | Error::UnknownFrame { .. }
        | Error::UnknownJoint { .. }
        | Error::MissingRole { .. }
        | Error::Infeasible { .. } => PyValueError::new_err(e.to_string()),
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

/// The action mode named `joint_velocity`, `hand_velocity` or `residual`.
fn action_mode(name: &str) -> PyResult<ActionMode> {
    match name {
        "joint_velocity" => Ok(ActionMode::JointVelocity),
        "hand_velocity" => Ok(ActionMode::hand_velocity()),
        "residual" => Ok(ActionMode::residual()),
        other => Err(PyValueError::new_err(format!(
            "unknown action mode '{other}'; valid: [joint_velocity, hand_velocity, residual]"
        ))),
    }
}

/// The physics settings of the keyword arguments every env and the evaluation take: a
/// physics step of `dt` (s) run `substeps` times per control period, with or without the
/// acceleration limits and the chatter stop (off in the envs by default, as in
/// `EnvConfig`; on in the evaluation, as in `reachlab eval`).
fn sim(dt: f64, substeps: u32, acceleration_limits: bool, chatter_stop: bool) -> SimConfig {
    SimConfig { dt, substeps, acceleration_limits, chatter_stop, ..SimConfig::default() }
}

/// An env's settings from the keyword arguments every env class takes: `robot` as
/// `--robot` takes it, actions of mode `action` whose controller (if it runs one) gets
/// `controller_params` (name → JSON text, as `--param`), the physics settings of [`sim`],
/// every episode recorded to `record_dir` if given, in `record_format` (`foxglove` or
/// `ros2`).
#[allow(clippy::too_many_arguments)]
fn config(
    robot: &str,
    action: &str,
    controller_params: Option<BTreeMap<String, String>>,
    dt: f64,
    substeps: u32,
    record_dir: Option<PathBuf>,
    record_format: &str,
    acceleration_limits: bool,
    chatter_stop: bool,
) -> PyResult<EnvConfig> {
    Ok(EnvConfig {
        sim: sim(dt, substeps, acceleration_limits, chatter_stop),
        action: action_mode(action)?,
        record: record_dir,
        record_format: RecordingFormat::named(record_format).map_err(python_error)?,
        robot: RobotChoice::named(robot),
        controller_params: controller_params.unwrap_or_default(),
    })
}

/// The task names, one env each.
#[pyfunction]
fn tasks() -> Vec<&'static str> {
    reachlab::gym::ENVS.to_vec()
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<env::NativeEnv>()?;
    m.add_class::<vec_env::NativeVecEnv>()?;
    m.add_function(wrap_pyfunction!(tasks, m)?)?;
    m.add_function(wrap_pyfunction!(eval::eval_grid, m)?)?;
    m.add_function(wrap_pyfunction!(eval::eval_episode, m)?)?;
    m.add_function(wrap_pyfunction!(eval::eval_table, m)?)?;
    m.add_function(wrap_pyfunction!(eval::request_stop, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
