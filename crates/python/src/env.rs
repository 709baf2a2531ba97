//! `_native.Env`: one stage env or the whole task, stepped with the GIL released.
use crate::core::{sim_error, EnvArgs, EnvCore, StepEnd, ACTION_DIM};
use numpy::{PyArray1, PyReadonlyArray1, ToPyArray};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// One environment (see `skillchain.make`).
#[pyclass(module = "skillchain._native")]
pub struct Env {
    pub core: EnvCore,
}

/// `info` of a step or reset: the episode's facts so far.
pub fn info<'py>(py: Python<'py>, end: &StepEnd) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("success", end.facts.success)?;
    d.set_item("object_lost", end.facts.object_lost)?;
    d.set_item("unstable", end.facts.unstable)?;
    Ok(d)
}

/// What one step returns to Python: `(obs, reward, terminated, truncated, info)`.
type SingleStep<'py> = (Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>);

#[pymethods]
impl Env {
    #[new]
    #[pyo3(signature = (task, stage = None, recipe = "paper", policies = None, pool_size = None, pool_seed = 0, horizon = None, reward = "staged"))]
    #[allow(clippy::too_many_arguments)]
    fn new(py: Python<'_>, task: &str, stage: Option<&str>, recipe: &str, policies: Option<PathBuf>, pool_size: Option<usize>, pool_seed: u64, horizon: Option<usize>, reward: &str) -> PyResult<Self> {
        let args = EnvArgs { task, stage, recipe, policies, pool_size, pool_seed, horizon, reward };
        // Building a later stage's start states runs the earlier stages' policies: seconds to minutes.
        Ok(Self { core: py.allow_threads(|| EnvCore::build(&args))? })
    }

    /// Observation width (Table 1: 46 door, 51 stack, 57 nuts).
    #[getter]
    fn obs_dim(&self) -> usize {
        self.core.obs.len()
    }

    /// Action width: always 8.
    #[getter]
    fn action_dim(&self) -> usize {
        ACTION_DIM
    }

    /// Seconds of simulated time per step.
    #[getter]
    fn control_dt(&self) -> f64 {
        self.core.control_dt()
    }

    /// Start states the stage resets from (0: fresh resets).
    #[getter]
    fn pool_len(&self) -> usize {
        self.core.env().pool_len()
    }

    #[getter]
    fn task(&self) -> &'static str {
        self.core.task.name()
    }

    #[getter]
    fn stage(&self) -> Option<String> {
        self.core.stage.clone()
    }

    /// Starts an episode; returns `(obs, info)`.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyDict>)> {
        let core = &mut self.core;
        py.allow_threads(|| core.reset(seed)).map_err(sim_error)?;
        Ok((self.core.obs.to_pyarray(py), info(py, &StepEnd::default())?))
    }

    /// Applies an action (float32, 8 entries); returns `(obs, reward, terminated, truncated, info)`.
    fn step<'py>(&mut self, py: Python<'py>, action: PyReadonlyArray1<'py, f32>) -> PyResult<SingleStep<'py>> {
        let action = action.as_slice().map_err(|_| PyValueError::new_err("action must be a contiguous 1-D float32 array"))?;
        let core = &mut self.core;
        let end = py.allow_threads(|| core.step(action)).map_err(PyValueError::new_err)?;
        Ok((self.core.obs.to_pyarray(py), f64::from(end.reward), end.terminated, end.truncated, info(py, &end)?))
    }

    /// Steps `n` times in Rust with a fixed action, resetting at episode ends (the Rust rate the Python
    /// overhead is measured against); returns the seconds taken.
    fn bench_steps(&mut self, py: Python<'_>, n: usize, action: Vec<f32>) -> PyResult<f64> {
        let core = &mut self.core;
        py.allow_threads(|| {
            let clock = std::time::Instant::now();
            for _ in 0..n {
                let end = core.step(&action)?;
                if end.terminated || end.truncated {
                    core.reset(None).map_err(|e| e.to_string())?;
                }
            }
            Ok::<f64, String>(clock.elapsed().as_secs_f64())
        })
        .map_err(PyValueError::new_err)
    }
}
