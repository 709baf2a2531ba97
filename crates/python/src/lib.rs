//! `skillchain._native`: the Rust side of the Python package `skillchain` (crates/python/python). It holds
//! the environments ([`env::Env`], [`vector::VectorEnv`]), the shipped actors ([`policy::Policy`]) and the
//! offscreen renderer; the Gymnasium classes around them are plain Python.
use pyo3::prelude::*;

mod core;
mod env;
mod policy;
mod render;
mod vector;

/// The repository the module was built from: its `recipes/` and `policies/` are the defaults.
#[pyfunction]
fn repo_root() -> String {
    core::repo_root().display().to_string()
}

/// The tasks, in the paper's order.
#[pyfunction]
fn tasks() -> Vec<&'static str> {
    skillchain_tasks::TaskKind::ALL.iter().map(|t| t.name()).collect()
}

/// The learned stages of a task's recipe, in chain order.
#[pyfunction]
#[pyo3(signature = (task, recipe = "paper"))]
fn learned_stages(task: &str, recipe: &str) -> PyResult<Vec<String>> {
    let recipe = core::recipe(task, recipe)?;
    Ok(recipe.stages().iter().filter(|s| s.skill.is_learned()).map(|s| s.name.clone()).collect())
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<env::Env>()?;
    m.add_class::<vector::VectorEnv>()?;
    m.add_class::<policy::Policy>()?;
    m.add_class::<render::Renderer>()?;
    m.add_function(wrap_pyfunction!(repo_root, m)?)?;
    m.add_function(wrap_pyfunction!(tasks, m)?)?;
    m.add_function(wrap_pyfunction!(learned_stages, m)?)?;
    m.add("OBS_DTYPE", "float32")?;
    Ok(())
}
