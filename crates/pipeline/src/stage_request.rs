//! A request to train one stage, what can make it fail, and the start states it trains from (Remark 1:
//! the states the run's earlier stages hand over). Training (`train`) and its held-out selection
//! (`selection`) both build on it.
use crate::config::RunConfig;
use crate::rollout::StageLimits;
use crate::start_states::{build_pool, PoolError, PoolSpec, StartPool};
use crate::store::{load_policies, StoreError};
use skillchain_rl::{CheckpointError, SacError, TrainError};
use skillchain_sim::SimError;
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::Path;

/// What to train.
#[derive(Debug, Clone)]
pub struct TrainRequest<'a> {
    pub task: TaskKind,
    pub stage_index: usize,
    pub cfg: &'a RunConfig,
    /// Run directory: earlier stages' policies are read from it, this stage's outputs go into it.
    pub run_dir: &'a Path,
    /// Episode budget of this stage.
    pub episodes: usize,
    /// Environment-step budget of this stage (training stops at the first episode end past it), if any.
    pub max_env_steps: Option<u64>,
    /// Master seed of the run.
    pub seed: u64,
    /// Continue from the stage's checkpoint if there is one.
    pub resume: bool,
    /// A policies directory whose actor for this stage (`<dir>/<stage>/policy.safetensors`) starts the
    /// training, with fresh critics (see `sac.actor_warmup_updates`). Ignored when resuming from a checkpoint.
    pub warm_start: Option<&'a Path>,
}

/// Training failures.
#[derive(Debug, thiserror::Error)]
pub enum TrainStageError {
    #[error("stage {0} of this chain is scripted (grasp/put); there is nothing to train")]
    Scripted(String),
    #[error("no stage {index} in the {task} chain")]
    NoSuchStage { task: String, index: usize },
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error(transparent)]
    Pool(#[from] PoolError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    Sac(#[from] SacError),
    #[error(transparent)]
    Train(#[from] TrainError<SimError>),
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
}

/// A fresh env and `size` start states of the requested stage, handed over by the run's earlier stages
/// from the reset stream `seed` (an empty pool for the first stage).
pub fn stage_pool(req: &TrainRequest<'_>, size: usize, seed: u64) -> Result<(TaskEnv, StartPool), TrainStageError> {
    let stages = req.cfg.chains.of(req.task);
    let t = &req.cfg.training;
    let mut env = TaskEnv::new(req.task, req.cfg.env.clone())?;
    let mut policies = load_policies(req.run_dir, req.task, stages, req.stage_index, seed)?;
    let spec = PoolSpec { stage_index: req.stage_index, size, max_attempts_per_state: t.start_pool_max_attempts_per_state, limits: StageLimits::of(t), seed };
    let pool = build_pool(&mut env, stages, &mut policies, spec)?;
    Ok((env, pool))
}
