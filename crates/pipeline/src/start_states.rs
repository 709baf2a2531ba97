//! Start states of a stage (paper Remark 1): states produced by running the previous stages — trained
//! policies acting deterministically and the scripted actions — from fresh randomised resets, kept where
//! every previous stage met its success criterion (or may fail, `continue_on_failure`).
use crate::rollout::{run_chain, ChainPolicies, StageLimits};
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillchain_sim::{SimError, SimState};
use skillchain_tasks::chains::StageConfig;
use skillchain_tasks::TaskEnv;

/// A pool of snapshots to start a stage from.
#[derive(Debug, Clone, Default)]
pub struct StartPool {
    pub states: Vec<SimState>,
    /// Fresh resets tried to fill the pool.
    pub attempts: usize,
}

/// Why a pool could not be built.
#[derive(Debug, thiserror::Error)]
pub enum PoolError {
    #[error("previous stages succeeded only {got} times in {attempts} attempts (wanted {wanted}); train them further")]
    TooFewSuccesses { got: usize, wanted: usize, attempts: usize },
    #[error(transparent)]
    Sim(#[from] SimError),
}

/// What pool to build.
#[derive(Debug, Clone, Copy)]
pub struct PoolSpec {
    /// The stage the pool is for.
    pub stage_index: usize,
    /// States to keep.
    pub size: usize,
    /// Fresh resets allowed per kept state.
    pub max_attempts_per_state: usize,
    /// How the earlier stages run.
    pub limits: StageLimits,
    /// Seed of the reset stream.
    pub seed: u64,
}

/// Interval of the progress lines while a pool is built.
const POOL_PROGRESS_EVERY: std::time::Duration = std::time::Duration::from_secs(10);

/// Builds a pool of `spec.size` start states for stage `spec.stage_index` by running the stages before it.
/// Stage 0 needs no pool (it starts from fresh resets); this returns an empty pool for it.
///
/// # Errors
/// [`PoolError::TooFewSuccesses`] when fewer than `size` successes arrive within `size * max_attempts`.
pub fn build_pool(env: &mut TaskEnv, stages: &[StageConfig], policies: &mut ChainPolicies, spec: PoolSpec) -> Result<StartPool, PoolError> {
    let PoolSpec { stage_index, size, max_attempts_per_state, limits, seed } = spec;
    let mut pool = StartPool::default();
    if stage_index == 0 {
        return Ok(pool);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let limit = size * max_attempts_per_state;
    let mut last_line = std::time::Instant::now();
    while pool.states.len() < size {
        if last_line.elapsed() >= POOL_PROGRESS_EVERY {
            last_line = std::time::Instant::now();
            tracing::info!(stage_index, states = pool.states.len(), of = size, attempts = pool.attempts, "building the start-state pool");
        }
        if pool.attempts >= limit {
            return Err(PoolError::TooFewSuccesses { got: pool.states.len(), wanted: size, attempts: pool.attempts });
        }
        pool.attempts += 1;
        env.reset(rng.next_u64());
        if run_chain(env, stages, policies, stage_index, limits, &mut |_, _, _| {})?.passed(stages, stage_index) {
            pool.states.push(env.snapshot());
        }
    }
    Ok(pool)
}
