//! `_native.Policy`: a shipped actor (safetensors) acting on observations, as the Rust eval does.
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;

/// A trained actor (see `skillchain.load_policy`).
#[pyclass(module = "skillchain._native")]
pub struct Policy {
    inner: skillchain_rl::Policy,
    path: PathBuf,
}

#[pymethods]
impl Policy {
    /// Loads `path`: a `policy.safetensors` file or a stage directory holding one. `seed` drives the
    /// noise of stochastic actions.
    #[new]
    #[pyo3(signature = (path, seed = 0))]
    fn new(path: PathBuf, seed: u64) -> PyResult<Self> {
        let file = if path.is_dir() { path.join(skillchain_pipeline::store::POLICY_FILE) } else { path };
        if !file.exists() {
            return Err(PyFileNotFoundError::new_err(format!("no policy at {}", file.display())));
        }
        let inner = skillchain_rl::Policy::load(&file, seed).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Self { inner, path: file })
    }

    #[getter]
    fn obs_dim(&self) -> usize {
        self.inner.meta().obs_dim
    }

    /// Width of the actor's output: 8, or 7 for a stage that holds the gripper (the env then overrides the
    /// gripper channel).
    #[getter]
    fn act_dim(&self) -> usize {
        self.inner.meta().act_dim
    }

    #[getter]
    fn hidden(&self) -> Vec<usize> {
        self.inner.meta().hidden.clone()
    }

    #[getter]
    fn log_std_bounds(&self) -> (f32, f32) {
        (self.inner.meta().log_std_min, self.inner.meta().log_std_max)
    }

    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    /// Actions for a batch of observations (B x obs_dim, float32): tanh of the mean if `deterministic`
    /// (the eval's protocol), else squashed-Gaussian samples. Returns B x act_dim.
    #[pyo3(signature = (obs, deterministic = true))]
    fn act<'py>(&mut self, py: Python<'py>, obs: PyReadonlyArray2<'py, f32>, deterministic: bool) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let (rows, width) = (obs.shape()[0], obs.shape()[1]);
        let meta = self.inner.meta().clone();
        if width != meta.obs_dim {
            return Err(PyValueError::new_err(format!("observations must have {} entries, got {width}", meta.obs_dim)));
        }
        let obs = obs.as_slice().map_err(|_| PyValueError::new_err("observations must be a C-contiguous float32 array"))?;
        if let Some(i) = obs.iter().position(|v| !v.is_finite()) {
            return Err(PyValueError::new_err(format!("observation entry {} of row {} is {} (observations must be finite)", i % width, i / width, obs[i])));
        }
        let mut out = vec![0.0f32; rows * meta.act_dim];
        for (o, a) in obs.chunks(width).zip(out.chunks_mut(meta.act_dim)) {
            self.inner.act_into(o, deterministic, a);
        }
        PyArray1::from_vec(py, out).reshape([rows, meta.act_dim])
    }
}
