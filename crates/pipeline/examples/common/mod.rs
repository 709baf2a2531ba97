//! Shared set-up of the diagnostic examples: a run's stored configuration, stage lookup, contact names.
#![allow(dead_code)]
use mujoco_rs::prelude::MjtObjBase;
use skillchain_pipeline::rollout::{run_chain, ChainPolicies, StageLimits};
use skillchain_pipeline::store::stored_config;
use skillchain_pipeline::RunConfig;
use skillchain_tasks::chains::StageConfig;
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::Path;

/// The run's stored configuration (defaults if it has none) and the index of `stage` in `task`'s chain.
pub fn load_run(dir: &Path, task: TaskKind, stage: &str) -> (RunConfig, usize) {
    let cfg = stored_config(dir).expect("readable run config").unwrap_or_default();
    let k = cfg.chains.of(task).iter().position(|s| s.name == stage).unwrap_or_else(|| panic!("no stage '{stage}' in {task}"));
    (cfg, k)
}

/// "geom1-geom2" for every active contact whose pair name contains `filter` ("" for all).
pub fn contact_names(env: &TaskEnv, filter: &str) -> Vec<String> {
    let (m, d) = (env.sim().model(), env.sim().data());
    let name = |g: i32| m.id_to_name(MjtObjBase::mjOBJ_GEOM, g as usize).unwrap_or("?").to_string();
    let n = d.ffi().ncon as usize;
    d.contact()[..n].iter().map(|c| format!("{}-{}", name(c.geom1), name(c.geom2))).filter(|s| s.contains(filter)).collect()
}

/// Runs `stages[..k]` from the env's current state; true if every one of them passed (the state then
/// hands over to stage `k`).
pub fn reaches_stage(env: &mut TaskEnv, stages: &[StageConfig], policies: &mut ChainPolicies, k: usize, limits: StageLimits) -> bool {
    run_chain(env, stages, policies, k, limits, &mut |_, _, _| {}).expect("chain runs").passed(stages, k)
}

/// Metres to whole millimetres, for printing.
pub fn mm(v: [f64; 3]) -> [f64; 3] {
    v.map(|x| (x * 1000.0).round())
}
