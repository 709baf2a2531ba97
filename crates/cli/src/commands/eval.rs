//! `skillchain eval`: the paper's evaluation protocol plus the full chain.
use super::common::{at_least_one, policy_source, PolicySource, StageProgress};
use super::tasks::origin_name;
use skillchain_pipeline::config_merge::chain_origins;
use anyhow::Context;
use clap::Args;
use skillchain_pipeline::config_merge::with_overrides;
use skillchain_pipeline::eval::{evaluate, EvalRequest};
use skillchain_tasks::TaskKind;
use std::path::PathBuf;

/// Arguments of `eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Task: door, stack, nut-square or nut-round.
    pub task: TaskKind,
    /// Recipe whose shipped policies (policies/<task>/<recipe>) are evaluated: a name under
    /// recipes/<task>/ (paper, assisted) or a path; the default is `paper` unless --policies is given.
    #[arg(long)]
    pub recipe: Option<String>,
    /// Policy or run directory (default: the recipe's shipped policies).
    #[arg(long)]
    pub policies: Option<PathBuf>,
    /// TOML config (default: the one stored with the policies).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Trials (the paper: 4).
    #[arg(long, default_value_t = 4, value_parser = at_least_one)]
    pub trials: usize,
    /// Episodes per trial (the paper: 500).
    #[arg(long, default_value_t = 500, value_parser = at_least_one)]
    pub episodes: usize,
    /// Evaluation seed (disjoint from training seeds).
    #[arg(long, default_value_t = 2024)]
    pub seed: u64,
    /// Sample the learned stages' actions from the policy instead of acting with its mean.
    #[arg(long)]
    pub stochastic: bool,
    /// Print the JSON report instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Threads sharing the episodes (default 0 = one per core; the report is the same for any count).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Override one config key, e.g. `--set sac.gamma=0.98` or `--set chains.door.reach.episodes=500`
    /// (repeatable; applied after the config or recipe).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Evaluates and prints the report.
pub fn run(args: &EvalArgs) -> anyhow::Result<()> {
    let PolicySource { dir, cfg: stored, recipe } = policy_source(args.task, args.recipe.as_deref(), args.policies.as_deref(), args.config.as_deref())?;
    let cfg = with_overrides(&stored, &args.set)?;
    if let Ok(failed) = std::fs::read_to_string(dir.join(skillchain_pipeline::store::FAILED_FILE)) {
        tracing::warn!(run = %dir.display(), %failed, "this run's training failed; its later stages are untrained (`train --resume` continues it)");
    }
    let req = EvalRequest { task: args.task, cfg: &cfg, policies_dir: &dir, trials: args.trials, episodes: args.episodes, seed: args.seed, stochastic: args.stochastic, recipe: recipe.as_deref(), threads: args.threads };
    if let Some(origins) = chain_origins(&cfg, args.task) {
        let stages: Vec<String> = origins.iter().map(|(name, o)| format!("{name} ({})", origin_name(o))).collect();
        tracing::info!("the {} chain differs from the default: {}", args.task, stages.join(", "));
    }
    let mut progress = StageProgress::new("eval", (args.trials * args.episodes) as u64, None);
    let report = evaluate(&req, &mut |done| progress.episode(done.saturating_sub(1) as u64, 0, None))
        .with_context(|| format!("evaluating {} from {}", args.task, dir.display()))?;
    progress.finish();
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        print!("{}", report.to_table());
    }
    Ok(())
}
