//! `bench train`: training throughput of one real stage (its env, its start states, SAC at 256 x 256,
//! batch 256, one update per env step), after the warm-up, with the share of the time the env and the
//! updates take.
use crate::config::RunConfig;
use crate::stage_env::StageEnv;
use crate::stage_request::{stage_pool, TrainRequest, TrainStageError};
use serde::Serialize;
use skillchain_rl::rng::{stream, Stream};
use skillchain_rl::{Batch, Env, SacConfig, Trainer};
use skillchain_tasks::TaskKind;
use std::path::Path;
use std::time::Instant;

/// Transitions collected with random actions before the timed part, so that updates run from the start.
pub const BENCH_WARMUP_STEPS: usize = 1000;

/// What [`bench_train`] measures.
#[derive(Debug, Clone, Serialize)]
pub struct TrainBench {
    pub task: String,
    pub stage: String,
    pub threads: usize,
    /// Env steps per second of training (act, step, store, one update) over the timed steps.
    pub train_env_steps_per_s: f64,
    /// Gradient updates per second over the timed steps (one per env step).
    pub updates_per_s: f64,
    /// Share of the training time outside the updates (acting, stepping the env, storing), `1 - update_share`.
    pub env_share: f64,
    /// Time of as many updates alone, on the same buffer, over the training time.
    pub update_share: f64,
}

/// Times `steps` training steps of stage `stage` of `task`, whose start states the earlier stages' policies
/// under `policies_dir` hand over.
///
/// # Errors
/// An unknown or scripted stage, missing earlier policies, an unfillable start pool, simulation failures.
pub fn bench_train(task: TaskKind, stage: &str, steps: usize, threads: usize, cfg: &RunConfig, policies_dir: &Path) -> Result<TrainBench, TrainStageError> {
    let stages = cfg.chains.of(task);
    let index = stages.iter().position(|s| s.name == stage && s.skill.is_learned()).ok_or_else(|| TrainStageError::Scripted(format!("{stage} (no learned stage of that name)")))?;
    let req = TrainRequest { task, stage_index: index, cfg, run_dir: policies_dir, episodes: usize::MAX, max_env_steps: None, seed: 0, resume: false, warm_start: None };
    let (env, pool) = stage_pool(&req, cfg.training.start_pool_size.min(20), 0)?;
    let mut senv = StageEnv::new(env, stages[index].clone(), pool, &cfg.training);
    let sac = SacConfig { hidden: vec![256, 256], batch: 256, updates_per_step: 1, learning_starts: BENCH_WARMUP_STEPS, threads, ..cfg.sac.clone() };
    let mut trainer = Trainer::new(task.obs_dim(), senv.action_dim(), &sac, 0)?;
    while trainer.env_steps() < BENCH_WARMUP_STEPS as u64 + 50 {
        trainer.step(&mut senv)?;
    }
    let clock = Instant::now();
    for _ in 0..steps {
        trainer.step(&mut senv)?;
    }
    let train_s = clock.elapsed().as_secs_f64();
    let mut batch = Batch::new(sac.batch, task.obs_dim(), senv.action_dim());
    let mut rng = stream(1, Stream::Sample);
    let mut agent = trainer.agent().clone();
    let clock = Instant::now();
    for _ in 0..steps {
        trainer.buffer().sample_into(&mut rng, &mut batch);
        agent.update(&batch)?;
    }
    let update_s = clock.elapsed().as_secs_f64();
    let update_share = (update_s / train_s).min(1.0);
    Ok(TrainBench {
        task: task.name().into(),
        stage: stage.into(),
        threads,
        train_env_steps_per_s: steps as f64 / train_s,
        updates_per_s: steps as f64 / train_s,
        env_share: 1.0 - update_share,
        update_share,
    })
}
