//! `_native.VectorEnv`: N environments stepped on Rust worker threads with the GIL released, with
//! Gymnasium 1.x's next-step autoreset.
use crate::core::{sim_error, EnvArgs, EnvCore, StepEnd, ACTION_DIM};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rayon::prelude::*;
use std::path::PathBuf;

/// N copies of one environment.
#[pyclass(module = "skillchain._native")]
pub struct VectorEnv {
    envs: Vec<EnvCore>,
    obs_dim: usize,
}

/// Arrays of one vector step: observations (N x obs_dim), rewards, terminated, truncated, success.
type VectorStep<'py> = (Bound<'py, PyArray2<f32>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<bool>>, Bound<'py, PyArray1<bool>>);

impl VectorEnv {
    fn observations<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let flat: Vec<f32> = self.envs.iter().flat_map(|e| e.obs.iter().copied()).collect();
        PyArray1::from_vec(py, flat).reshape([self.envs.len(), self.obs_dim])
    }
}

#[pymethods]
impl VectorEnv {
    #[new]
    #[pyo3(signature = (task, stage = None, num_envs = 2, recipe = "paper", policies = None, pool_size = None, pool_seed = 0, horizon = None, reward = "staged"))]
    #[allow(clippy::too_many_arguments)]
    fn new(py: Python<'_>, task: &str, stage: Option<&str>, num_envs: usize, recipe: &str, policies: Option<PathBuf>, pool_size: Option<usize>, pool_seed: u64, horizon: Option<usize>, reward: &str) -> PyResult<Self> {
        if num_envs == 0 {
            return Err(PyValueError::new_err("num_envs must be at least 1"));
        }
        let args = EnvArgs { task, stage, recipe, policies, pool_size, pool_seed, horizon, reward };
        // One build (its start states), then copies: every env resets from the same pool.
        let first = py.allow_threads(|| EnvCore::build(&args))?;
        let mut envs = Vec::with_capacity(num_envs);
        for _ in 1..num_envs {
            envs.push(py.allow_threads(|| EnvCore::build(&args))?);
        }
        envs.insert(0, first);
        let obs_dim = envs[0].obs.len();
        Ok(Self { envs, obs_dim })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    #[getter]
    fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Resets every env; `seeds[i]` (or None) seeds env i. Returns the observations (N x obs_dim).
    fn reset<'py>(&mut self, py: Python<'py>, seeds: Vec<Option<u64>>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        if seeds.len() != self.envs.len() {
            return Err(PyValueError::new_err(format!("{} seeds for {} envs", seeds.len(), self.envs.len())));
        }
        let envs = &mut self.envs;
        py.allow_threads(|| envs.par_iter_mut().zip(seeds).try_for_each(|(e, s)| e.reset(s))).map_err(sim_error)?;
        self.observations(py)
    }

    /// Steps every env with its row of `actions` (N x 8, float32), resetting the envs whose previous step
    /// ended their episode instead (Gymnasium's next-step autoreset).
    fn step<'py>(&mut self, py: Python<'py>, actions: PyReadonlyArray2<'py, f32>) -> PyResult<VectorStep<'py>> {
        let shape = actions.shape();
        if shape != [self.envs.len(), ACTION_DIM] {
            return Err(PyValueError::new_err(format!("actions must have shape ({}, {ACTION_DIM}), got {shape:?}", self.envs.len())));
        }
        let actions = actions.as_slice().map_err(|_| PyValueError::new_err("actions must be a C-contiguous float32 array"))?;
        let envs = &mut self.envs;
        let ends: Vec<StepEnd> = py
            .allow_threads(|| envs.par_iter_mut().zip(actions.par_chunks(ACTION_DIM)).enumerate().map(|(i, (e, a))| e.step_or_autoreset(a).map_err(|m| format!("env {i}: {m}"))).collect::<Result<_, _>>())
            .map_err(PyValueError::new_err)?;
        let rewards: Vec<f64> = ends.iter().map(|e| f64::from(e.reward)).collect();
        let column = |f: fn(&StepEnd) -> bool| PyArray1::from_vec(py, ends.iter().map(f).collect());
        Ok((self.observations(py)?, PyArray1::from_vec(py, rewards), column(|e| e.terminated), column(|e| e.truncated), column(|e| e.facts.success)))
    }
}
