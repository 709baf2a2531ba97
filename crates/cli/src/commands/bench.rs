//! `skillchain bench env|sac`: throughput figures as ratios measured in one process.
use clap::{Args, Subcommand};
use skillchain_tasks::bench::bench_env;
use skillchain_tasks::TaskKind;

use super::common::at_least_one;

/// Benchmarks.
#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Env steps/s against raw mj_step on the same model and start state.
    Env(EnvArgs),
    /// SAC gradient updates/s and the fraction of the GEMM roofline they reach.
    Sac(SacArgs),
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
        BenchCommand::Sac(a) => {
            let r = skillchain_rl::bench_sac(a.hidden, a.batch, a.obs, a.act, a.updates, 0)?;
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
