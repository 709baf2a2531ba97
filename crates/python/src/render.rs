//! `_native.Renderer`: MuJoCo's offscreen renderer (OSMesa, no display needed) on an env's current state,
//! the one `skillchain render` uses.
use crate::env::Env;
use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use skillchain_sim::render::OffscreenRenderer;

/// A renderer bound to the thread that made it (its OpenGL context).
#[pyclass(module = "skillchain._native", unsendable)]
pub struct Renderer {
    inner: OffscreenRenderer,
}

#[pymethods]
impl Renderer {
    /// A `width` x `height` renderer of `env`'s scene through its camera `camera`.
    #[new]
    #[pyo3(signature = (env, width = 480, height = 360, camera = "front"))]
    fn new(env: PyRef<'_, Env>, width: i32, height: i32, camera: &str) -> PyResult<Self> {
        let model = env.core.env().task_env().sim().model();
        let inner = OffscreenRenderer::new(model, width, height, camera).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(Self { inner })
    }

    /// The env's current state as an RGB image (height x width x 3, uint8, top row first).
    fn render<'py>(&mut self, py: Python<'py>, mut env: PyRefMut<'_, Env>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let (w, h) = self.inner.size();
        let data = env.core.env_mut().task_env_mut().sim_mut().data_mut();
        let rgb = self.inner.render(data, "").to_vec();
        PyArray1::from_vec(py, rgb).reshape([h as usize, w as usize, 3])
    }
}
