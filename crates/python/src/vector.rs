//! `_native.VectorEnv`: N environments stepped on Rust threads (the caller's and persistent helpers, see
//! `skillchain_rl::lanes`) with the GIL released, with Gymnasium 1.x's next-step autoreset.
use crate::core::{sim_error, EnvArgs, EnvCore, StepEnd, ACTION_DIM};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use skillchain_rl::lanes::Lanes;
use skillchain_sim::SimError;
use std::path::PathBuf;

/// N copies of one environment.
#[pyclass(module = "skillchain._native")]
pub struct VectorEnv {
    envs: Vec<EnvCore>,
    obs_dim: usize,
    lanes: Lanes,
}

/// One env's slot in a parallel step: the env, its action row, its result.
type Slot<'a> = (&'a mut EnvCore, &'a [f32], Option<Result<StepEnd, String>>);
/// One env's slot in a parallel reset: the env, its seed, its result.
type ResetSlot<'a> = (&'a mut EnvCore, Option<u64>, Option<Result<(), SimError>>);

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
        Ok(Self { lanes: Lanes::new(envs.len()), envs, obs_dim })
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
        let (envs, lanes) = (&mut self.envs, &self.lanes);
        let mut slots: Vec<ResetSlot<'_>> = envs.iter_mut().zip(seeds).map(|(e, s)| (e, s, None)).collect();
        py.allow_threads(|| lanes.run(&mut slots, &|_, (e, s, out)| *out = Some(e.reset(*s))));
        slots.into_iter().try_for_each(|(_, _, out)| out.expect("every env was reset")).map_err(sim_error)?;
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
        let (envs, lanes) = (&mut self.envs, &self.lanes);
        let mut slots: Vec<Slot<'_>> = envs.iter_mut().zip(actions.chunks(ACTION_DIM)).map(|(e, a)| (e, a, None)).collect();
        py.allow_threads(|| lanes.run(&mut slots, &|i, (e, a, out)| *out = Some(e.step_or_autoreset(a).map_err(|m| format!("env {i}: {m}")))));
        let ends: Vec<StepEnd> = slots.into_iter().map(|(_, _, out)| out.expect("every env was stepped")).collect::<Result<_, _>>().map_err(PyValueError::new_err)?;
        let rewards: Vec<f64> = ends.iter().map(|e| f64::from(e.reward)).collect();
        let column = |f: fn(&StepEnd) -> bool| PyArray1::from_vec(py, ends.iter().map(f).collect());
        Ok((self.observations(py)?, PyArray1::from_vec(py, rewards), column(|e| e.terminated), column(|e| e.truncated), column(|e| e.facts.success)))
    }
}
