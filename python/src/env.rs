//! `NativeEnv`: one task env for `reachlab.ReachlabEnv`.

use crate::info;
use crate::{config, python_error};
use numpy::{PyArray1, PyArray3, PyArrayMethods, PyReadonlyArray1};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use reachlab::gym::{Env, EpisodeStream, Info, StepInfo, TaskEnv};
use reachlab::tasks::ResetOptions;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

/// One task env (see `reachlab.ReachlabEnv`, which wraps it). The lock makes it safe to
/// share between Python threads; the simulation runs with the GIL released.
#[pyclass(module = "reachlab._native")]
pub struct NativeEnv {
    env: Mutex<TaskEnv>,
}

impl NativeEnv {
    /// The env, locked.
    fn env(&self) -> PyResult<MutexGuard<'_, TaskEnv>> {
        self.env.lock().map_err(|_| PyRuntimeError::new_err("the env panicked in an earlier call; make a new one"))
    }
}

/// What a step returns: observation, reward, terminated, truncated and the `info` dict
/// (`info.rs`).
type StepTuple<'py> = (Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>);

#[pymethods]
impl NativeEnv {
    /// The env of task `task` on `robot` (as `--robot` takes it), with actions of mode
    /// `action` (its controller's `controller_params` by name, each value JSON text), a
    /// control period of `dt × substeps` (s), recording every episode to `record_dir` if
    /// given, in `record_format` (`foxglove` or `ros2`).
    #[new]
    #[pyo3(signature = (task, robot = "humanoid", action = "joint_velocity", controller_params = None, dt = 0.02, substeps = 1, record_dir = None, record_format = "foxglove", acceleration_limits = true, chatter_stop = false))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        task: &str,
        robot: &str,
        action: &str,
        controller_params: Option<BTreeMap<String, String>>,
        dt: f64,
        substeps: u32,
        record_dir: Option<PathBuf>,
        record_format: &str,
        acceleration_limits: bool,
        chatter_stop: bool,
    ) -> PyResult<Self> {
        let config = config(
            robot,
            action,
            controller_params,
            dt,
            substeps,
            record_dir,
            record_format,
            acceleration_limits,
            chatter_stop,
        )?;
        let env = reachlab::make(task, config).map_err(python_error)?;
        Ok(Self { env: Mutex::new(env) })
    }

    /// Starts an episode: the first observation (a new array) and the reset's `info` dict
    /// (with `seed`, the seed used, when it (re)seeded). `target` (m, world) and
    /// `start_posture` (model order) fix what they name instead of drawing it.
    #[pyo3(signature = (seed = None, target = None, start_posture = None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seed: Option<u64>,
        target: Option<[f64; 3]>,
        start_posture: Option<Vec<f64>>,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let options = ResetOptions { target, start_posture };
        let (obs, info) = py.detach(|| {
            let mut env = self.env()?;
            let mut obs = vec![0.0; env.observation_space().dim()];
            let used = env.reset_with_into(seed, &options, &mut obs).map_err(python_error)?;
            Ok::<_, PyErr>((obs, Info::new(&*env, used, StepInfo::RESET)))
        })?;
        Ok((PyArray1::from_vec(py, obs), info::dict(py, &info)?))
    }

    /// One control period with `action` (float32): the observation, reward, terminated,
    /// truncated and the `info` dict.
    fn step<'py>(&self, py: Python<'py>, action: PyReadonlyArray1<'py, f32>) -> PyResult<StepTuple<'py>> {
        let action = action.as_slice().map_err(|e| PyValueError::new_err(format!("action: {e}")))?.to_vec();
        let (obs, info) = py.detach(|| {
            let mut env = self.env()?;
            let mut obs = vec![0.0; env.observation_space().dim()];
            let s = env.step_into(&action, &mut obs).map_err(python_error)?;
            Ok::<_, PyErr>((obs, Info::new(&*env, None, s)))
        })?;
        let s = info.step;
        Ok((PyArray1::from_vec(py, obs), s.reward, s.terminated(), s.truncated(), info::dict(py, &info)?))
    }

    /// The observation space's bounds and the action space's (float32).
    fn spaces<'py>(&self, py: Python<'py>) -> PyResult<[Bound<'py, PyArray1<f32>>; 4]> {
        let env = self.env()?;
        let (o, a) = (env.observation_space(), env.action_space());
        Ok([&o.low, &o.high, &a.low, &a.high].map(|v| PyArray1::from_slice(py, v)))
    }

    /// What each observation entry is, with its unit.
    fn observation_names(&self) -> PyResult<Vec<String>> {
        Ok(self.env()?.observation_names().to_vec())
    }

    /// The reward terms' names, in the order `step` gives their values.
    fn reward_term_names(&self) -> PyResult<Vec<&'static str>> {
        Ok(self.env()?.reward_terms().0.to_vec())
    }

    /// Steps after which an episode is truncated.
    fn max_episode_steps(&self) -> PyResult<usize> {
        Ok(self.env()?.max_episode_steps())
    }

    /// The control period (s).
    fn control_dt(&self) -> PyResult<f64> {
        Ok(self.env()?.engine().sim().config().control_dt())
    }

    /// The state as an RGB picture, rows × columns × 3 (uint8).
    fn render<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let image = self.env()?.render().map_err(python_error)?;
        let (h, w) = (image.height as usize, image.width as usize);
        PyArray1::from_vec(py, image.data).reshape([h, w, 3])
    }

    /// Finishes any recording; later resets and steps fail.
    fn close(&self) -> PyResult<()> {
        self.env()?.close().map_err(python_error)
    }

    /// Where the env's stream of episodes stands: (seed, episode, position), what
    /// `set_stream` takes.
    fn stream(&self) -> PyResult<(Option<u64>, u64, u128)> {
        let s = self.env()?.stream();
        Ok((s.seed, s.episode, s.word_pos))
    }

    /// Continues another env's stream (see `stream`), so the next resets without a seed
    /// draw what that env's would.
    fn set_stream(&self, seed: Option<u64>, episode: u64, word_pos: u128) -> PyResult<()> {
        self.env()?.set_stream(EpisodeStream { seed, episode, word_pos }).map_err(python_error)
    }
}
