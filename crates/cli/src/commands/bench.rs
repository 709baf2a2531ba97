//! `skillchain bench env|sac|train`: throughput figures as ratios measured in one process.
use clap::{Args, Subcommand};
use skillchain_tasks::bench::bench_env;
use skillchain_tasks::TaskKind;

use super::common::{at_least_one, policy_source, PolicySource};
use anyhow::Context;
use skillchain_pipeline::bench_train::bench_train;

/// Benchmarks.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Env steps/s against raw mj_step on the same model and start state.
    Env(EnvArgs),
    /// SAC gradient updates/s and the fraction of the GEMM roofline they reach.
    Sac(SacArgs),
    /// Training env steps/s of one real stage (256 x 256, batch 256, one update per step) after the warm-up.
    Train(TrainArgs),
    /// Seconds of a checkpoint with a full replay buffer: written whole, and incrementally (segments).
    Checkpoint(CheckpointArgs),
}

/// Arguments of `bench checkpoint`.
#[derive(Debug, Args)]
pub struct CheckpointArgs {
    /// Observation size (57: the nuts).
    #[arg(long, default_value_t = 57, value_parser = at_least_one)]
    obs: usize,
    /// Action size (7: a stage that holds the gripper, as the nuts' assembly).
    #[arg(long, default_value_t = 7, value_parser = at_least_one)]
    act: usize,
    /// Hidden width of both hidden layers.
    #[arg(long, default_value_t = 128, value_parser = at_least_one)]
    hidden: usize,
    /// Transitions in the buffer (the round nut's assembly budget: 300 000).
    #[arg(long, default_value_t = 300_000, value_parser = at_least_one)]
    transitions: usize,
    /// Transitions between two checkpoints (`training.checkpoint_min_env_steps` of the nut recipes).
    #[arg(long, default_value_t = 20_000, value_parser = at_least_one)]
    interval: usize,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Arguments of `bench train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Task of the stage.
    #[arg(long)]
    task: TaskKind,
    /// Learned stage to train.
    #[arg(long)]
    stage: String,
    /// Timed training steps.
    #[arg(long, default_value_t = 1000, value_parser = at_least_one)]
    steps: usize,
    /// Threads of each update: the batch split into that many shards (`sac.threads`).
    #[arg(long, default_value_t = 1, value_parser = at_least_one)]
    threads: usize,
    /// Recipe whose shipped policies hand over the stage's start states (policies/<task>/<recipe>).
    #[arg(long, default_value = "paper")]
    recipe: String,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Arguments of `bench sac`.
#[derive(Debug, Args)]
pub struct SacArgs {
    /// Hidden width of both hidden layers.
    #[arg(long, default_value_t = 256, value_parser = at_least_one)]
    hidden: usize,
    /// Minibatch size.
    #[arg(long, default_value_t = 256, value_parser = at_least_one)]
    batch: usize,
    /// Observation size.
    #[arg(long, default_value_t = 57, value_parser = at_least_one)]
    obs: usize,
    /// Action size.
    #[arg(long, default_value_t = 8, value_parser = at_least_one)]
    act: usize,
    /// Timed updates.
    #[arg(long, default_value_t = 300, value_parser = at_least_one)]
    updates: usize,
    /// Threads of each GEMM.
    #[arg(long, default_value_t = 1, value_parser = at_least_one)]
    gemm_threads: usize,
    /// Shards of the batch computed on that many threads (`sac.threads`).
    #[arg(long, default_value_t = 1, value_parser = at_least_one)]
    threads: usize,
    /// Run the twin critics on two threads.
    #[arg(long)]
    parallel_critics: bool,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Arguments of `bench env`.
#[derive(Debug, Args)]
pub struct EnvArgs {
    /// Task to benchmark.
    #[arg(long)]
    task: TaskKind,
    /// Control steps to run.
    #[arg(long, default_value_t = 2000, value_parser = at_least_one)]
    steps: usize,
    /// Seed of the reset and the random actions.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Runs a benchmark.
pub fn run(cmd: &BenchCommand) -> anyhow::Result<()> {
    match cmd {
        BenchCommand::Env(a) => {
            let r = bench_env(a.task, a.steps, a.seed)?;
            if a.json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!(
                    "{}: {:.0} env steps/s, {:.0} physics steps/s ({} substeps), overhead ratio {:.3}",
                    r.task, r.env_steps_per_s, r.physics_steps_per_s, r.substeps, r.overhead_ratio
                );
            }
            Ok(())
        }
        BenchCommand::Train(a) => {
            let PolicySource { dir, cfg, .. } = policy_source(a.task, Some(&a.recipe), None, None)?;
            let r = bench_train(a.task, &a.stage, a.steps, a.threads, &cfg, &dir).with_context(|| format!("benchmarking {} {} with the policies in {}", a.task, a.stage, dir.display()))?;
            if a.json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!(
                    "{} {} threads {}: {:.1} training env steps/s ({:.0} % in updates, {:.0} % acting and stepping)",
                    r.task, r.stage, r.threads, r.train_env_steps_per_s, 100.0 * r.update_share, 100.0 * r.env_share
                );
            }
            Ok(())
        }
        BenchCommand::Checkpoint(a) => {
            let cfg = skillchain_rl::SacConfig { hidden: vec![a.hidden, a.hidden], ..Default::default() };
            let scratch = std::env::temp_dir().join(format!("skillchain-bench-checkpoint-{}", std::process::id()));
            let r = skillchain_rl::bench_checkpoint(&cfg, a.obs, a.act, a.transitions, a.interval, &scratch).map_err(|e| anyhow::anyhow!(e))?;
            let _ = std::fs::remove_dir_all(&scratch);
            if a.json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!(
                    "{} transitions: full checkpoint {:.3} s ({:.0} MB), incremental after {} more {:.3} s ({:.1} MB)",
                    r.transitions, r.full_s, r.full_bytes as f64 / 1e6, r.interval, r.incremental_s, r.incremental_bytes as f64 / 1e6
                );
            }
            Ok(())
        }
        BenchCommand::Sac(a) => {
            skillchain_rl::linalg::set_gemm_threads(a.gemm_threads);
            let cfg = skillchain_rl::SacConfig { hidden: vec![a.hidden, a.hidden], batch: a.batch, buffer_size: skillchain_rl::bench::BENCH_BUFFER.max(a.batch), parallel_critics: a.parallel_critics, threads: a.threads, ..Default::default() };
            let r = skillchain_rl::bench_sac_config(&cfg, a.obs, a.act, a.updates, 0)?;
            if a.json {
                println!("{}", serde_json::to_string(&r)?);
            } else {
                println!(
                    "hidden {} batch {}: {:.1} updates/s, {:.1} GFLOP/s of {:.1} GEMM GFLOP/s (roofline fraction {:.2})",
                    a.hidden, a.batch, r.updates_per_s, r.update_gflops, r.gemm_gflops, r.roofline_fraction
                );
            }
            Ok(())
        }
    }
}
