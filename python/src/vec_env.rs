//! `NativeVecEnv`: N task envs stepped together on the Rust [`VecEnv`]'s threads, for
//! `reachlab.ReachlabVectorEnv`.

use crate::info;
use crate::{config, python_error};
use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use reachlab::gym::{Autoreset, Env, StepInfo, TaskEnv, VecEnv};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, TryLockError};

/// The autoreset mode named as Gymnasium's `AutoresetMode` values are.
fn autoreset(name: &str) -> PyResult<Autoreset> {
    match name {
        "NextStep" => Ok(Autoreset::NextStep),
        "SameStep" => Ok(Autoreset::SameStep),
        "Disabled" => Ok(Autoreset::Disabled),
        other => Err(PyValueError::new_err(format!(
            "unknown autoreset mode '{other}'; valid: [NextStep, SameStep, Disabled]"
        ))),
    }
}

/// What a vector step returns, one row or entry per env: observations `[N × obs]`,
/// rewards, terminated, truncated, the info columns (`info.rs`) and whether each env
/// ended and reset at this step (`SameStep`) with the final observations (rows valid
/// where it did).
type VecStepTuple<'py> = (
    Bound<'py, PyArray2<f32>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyDict>,
    (Bound<'py, PyArray1<bool>>, Bound<'py, PyArray2<f32>>),
);

/// What a vector reset returns: the observations `[N × obs]`, the seed each env
/// reseeded with, and the info columns of a reset (nothing done at time 0).
type VecResetTuple<'py> = (Bound<'py, PyArray2<f32>>, Vec<Option<u64>>, Bound<'py, PyDict>);

/// N envs of one task stepped in parallel, with the GIL released. One Python thread at
/// a time: a call while another thread's call runs is an error, not a wait.
#[pyclass(module = "reachlab._native")]
pub struct NativeVecEnv {
    vec: Mutex<VecEnv<TaskEnv>>,
}

impl NativeVecEnv {
    fn vec(&self) -> PyResult<MutexGuard<'_, VecEnv<TaskEnv>>> {
        self.vec.try_lock().map_err(|e| match e {
            TryLockError::WouldBlock => PyRuntimeError::new_err("the vector env is in use by another thread"),
            TryLockError::Poisoned(_) => {
                PyRuntimeError::new_err("the vector env panicked in an earlier call; make a new one")
            }
        })
    }
}

/// `v` as a 2-D array of `cols` columns (one copy).
fn rows<'py, T: numpy::Element + Copy>(py: Python<'py>, v: &[T], cols: usize) -> PyResult<Bound<'py, PyArray2<T>>> {
    PyArray1::from_slice(py, v).reshape([v.len() / cols.max(1), cols])
}

#[pymethods]
impl NativeVecEnv {
    /// `num_envs` envs of task `task` (keyword arguments as for `NativeEnv`; env i
    /// records into `record_dir/envI`), finished envs resetting as `autoreset_mode` says,
    /// stepped on `threads` worker threads besides the caller's (default: cores − 1).
    #[new]
    #[pyo3(signature = (task, num_envs, robot = "humanoid", action = "joint_velocity", controller_params = None, dt = 0.02, substeps = 1, record_dir = None, record_format = "foxglove", acceleration_limits = true, chatter_stop = false, autoreset_mode = "NextStep", threads = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        task: &str,
        num_envs: usize,
        robot: &str,
        action: &str,
        controller_params: Option<BTreeMap<String, String>>,
        dt: f64,
        substeps: u32,
        record_dir: Option<PathBuf>,
        record_format: &str,
        acceleration_limits: bool,
        chatter_stop: bool,
        autoreset_mode: &str,
        threads: Option<usize>,
    ) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(PyValueError::new_err("num_envs is 0; a vector env needs at least one env"));
        }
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
        let mode = autoreset(autoreset_mode)?;
        let vec = py.detach(|| match threads {
            None => VecEnv::make(task, num_envs, config, mode),
            Some(t) => VecEnv::make_with_threads(task, num_envs, config, mode, t),
        });
        Ok(Self { vec: Mutex::new(vec.map_err(python_error)?) })
    }

    /// Resets the envs where `mask` is true (all without a mask), env i with `seeds[i]`
    /// (all `None` without seeds). Returns the observations `[N × obs]` and the seed each
    /// env reseeded with (`None` where its stream went on or it was not reset).
    #[pyo3(signature = (seeds = None, mask = None))]
    fn reset<'py>(
        &self,
        py: Python<'py>,
        seeds: Option<Vec<Option<u64>>>,
        mask: Option<Vec<bool>>,
    ) -> PyResult<VecResetTuple<'py>> {
        let mut guard = self.vec()?;
        let vec = &mut *guard;
        let n = vec.len();
        let seeds = seeds.unwrap_or_else(|| vec![None; n]);
        let mask = mask.unwrap_or_else(|| vec![true; n]);
        let d = vec.obs_dim();
        let obs = py.detach(|| vec.reset_seeded(&mask, &seeds)).map_err(python_error)?;
        let obs = rows(py, obs, d)?;
        let k = vec.reward_term_names().len();
        let blank = info::columns(py, &vec![StepInfo::RESET; n], &vec![0; n], &vec![0.0; n * k], k)?;
        Ok((obs, vec.reset_seeds().to_vec(), blank))
    }

    /// One control period of every env, env i with row i of `actions` (`[N × act]`,
    /// float32), resetting finished envs as the autoreset mode says.
    fn step<'py>(&self, py: Python<'py>, actions: PyReadonlyArray2<'py, f32>) -> PyResult<VecStepTuple<'py>> {
        // A copy: with the GIL released, another Python thread could write the array.
        let actions = actions.as_slice().map_err(|e| PyValueError::new_err(format!("actions: {e}")))?.to_vec();
        let mut guard = self.vec()?;
        let vec = &mut *guard;
        let (d, k) = (vec.obs_dim(), vec.reward_term_names().len());
        let s = py.detach(|| vec.step(&actions)).map_err(python_error)?;
        let o = s.outcomes;
        let flags = |f: fn(&StepInfo) -> bool| PyArray1::from_iter(py, o.iter().map(f));
        Ok((
            rows(py, s.obs, d)?,
            PyArray1::from_iter(py, o.iter().map(|x| x.reward)),
            flags(StepInfo::terminated),
            flags(StepInfo::truncated),
            info::columns(py, o, s.clipped_totals, s.reward_terms, k)?,
            (PyArray1::from_slice(py, s.has_final), rows(py, s.final_obs, d)?),
        ))
    }

    /// One env's observation space's bounds and action space's (float32).
    fn spaces<'py>(&self, py: Python<'py>) -> PyResult<[Bound<'py, PyArray1<f32>>; 4]> {
        let vec = self.vec()?;
        let (o, a) = (vec.single_observation_space(), vec.single_action_space());
        Ok([&o.low, &o.high, &a.low, &a.high].map(|v| PyArray1::from_slice(py, v)))
    }

    /// What each observation entry is, with its unit.
    fn observation_names(&self) -> PyResult<Vec<String>> {
        let vec = self.vec()?;
        Ok(vec.with_env(0, |e| e.observation_names().to_vec()).unwrap_or_default())
    }

    /// The reward terms' names: the columns of the step's reward terms.
    fn reward_term_names(&self) -> PyResult<Vec<&'static str>> {
        Ok(self.vec()?.reward_term_names().to_vec())
    }

    /// Steps after which an episode is truncated.
    fn max_episode_steps(&self) -> PyResult<usize> {
        Ok(self.vec()?.max_episode_steps())
    }

    /// The control period (s).
    fn control_dt(&self) -> PyResult<f64> {
        Ok(self.vec()?.with_env(0, |e| e.engine().sim().config().control_dt()).unwrap_or(0.0))
    }

    /// Env i's state as an RGB picture, rows × columns × 3 (uint8).
    fn render<'py>(&self, py: Python<'py>, i: usize) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let vec = self.vec()?;
        let image = vec
            .with_env(i, |e| e.render())
            .ok_or_else(|| PyValueError::new_err(format!("no env {i}; the vector env has {}", vec.len())))?
            .map_err(python_error)?;
        let (h, w) = (image.height as usize, image.width as usize);
        PyArray1::from_vec(py, image.data).reshape([h, w, 3])
    }

    /// Finishes every env's recording; later resets and steps fail.
    fn close(&self) -> PyResult<()> {
        self.vec()?.close().map_err(python_error)
    }
}
