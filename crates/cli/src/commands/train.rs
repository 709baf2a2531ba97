//! `skillchain train`: train one stage or every learned stage of a task, in chain order.
use super::common::{at_least_one, check_memory, load_recipe, refuse_shipped_policies, resolve_config, StageProgress};
use super::run_guard::check_run_dir;
use anyhow::{bail, Context};
use clap::Args;
use skillchain_pipeline::config_merge::with_overrides;
use skillchain_pipeline::recipe::RECIPE_FILE;
use skillchain_pipeline::store::{init_run_dir, write_atomic, FAILED_FILE};
use skillchain_pipeline::train::{train_stage, TrainRequest};
use skillchain_tasks::TaskKind;
use std::path::PathBuf;

/// Arguments of `train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Task: door, stack, nut-square or nut-round.
    pub task: TaskKind,
    /// Train only this stage (its earlier stages' policies must be in the run directory).
    #[arg(long)]
    pub stage: Option<String>,
    /// Recipe to train: a name under recipes/<task>/ (paper, assisted) or a path. Every learned stage
    /// trains from scratch in chain order under the recipe's per-stage settings and step budgets; a
    /// resumed run that was started from a recipe uses the copy in its directory.
    #[arg(long, conflicts_with = "config")]
    pub recipe: Option<String>,
    /// TOML config (default: the run directory's stored config when resuming, else the paper's values).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Run directory (default runs/<task>__sac__<seed>__<unix time>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Master seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Episode budget per stage (default: each stage's configured budget, the paper's).
    #[arg(long, value_parser = at_least_one)]
    pub episodes: Option<usize>,
    /// Environment-step budget per stage: training stops at the first episode end past it (replaces a
    /// recipe's `max_env_steps`).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    pub max_steps: Option<u64>,
    /// Continue each stage from its checkpoint in the run directory (the task, seed and configuration
    /// must be the run's; episode budgets may grow).
    #[arg(long)]
    pub resume: bool,
    /// Train into a run directory even where that overwrites trained stages or another run.
    #[arg(long, conflicts_with = "resume")]
    pub force: bool,
    /// Start the stage from the actor of a trained one: a policies directory such as policies/<task>
    /// (critics fresh; keep the actor fixed for the first `sac.actor_warmup_updates` updates).
    #[arg(long, requires = "stage", value_name = "POLICIES_DIR")]
    pub warm_start: Option<PathBuf>,
    /// Override one config key, e.g. `--set sac.gamma=0.98` or `--set chains.door.reach.episodes=500`
    /// (repeatable; applied after the config or recipe).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Trains the requested stages.
pub fn run(args: &TrainArgs) -> anyhow::Result<()> {
    let out = args.out.clone().unwrap_or_else(|| {
        let ts = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
        PathBuf::from("runs").join(format!("{}__sac__{}__{}", args.task, args.seed, ts))
    });
    let mut recipe = match (&args.recipe, args.resume && out.join(RECIPE_FILE).exists()) {
        (Some(name), _) => Some(load_recipe(args.task, name)?),
        (None, true) => Some(load_recipe(args.task, &out.join(RECIPE_FILE).display().to_string())?),
        (None, false) => None,
    };
    let cfg = match &recipe {
        Some(r) => r.base.clone(),
        None => resolve_config(args.config.as_deref(), args.resume.then_some(out.as_path()))?,
    };
    let cfg = with_overrides(&cfg, &args.set)?;
    if let Some(r) = recipe.as_mut() {
        for plan in &mut r.plans {
            plan.cfg = with_overrides(&plan.cfg, &args.set)?;
        }
    }
    let stages = cfg.chains.of(args.task);
    let selected: Vec<usize> = match &args.stage {
        Some(name) => match stages.iter().position(|s| &s.name == name) {
            Some(i) if stages[i].skill.is_learned() => vec![i],
            Some(_) => bail!("stage '{name}' of {} is scripted; only learned stages are trained", args.task),
            None => bail!("no stage '{name}' in {} (stages: {})", args.task, stages.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ")),
        },
        None => (0..stages.len()).filter(|&i| stages[i].skill.is_learned()).collect(),
    };
    let names: Vec<&str> = selected.iter().map(|&i| stages[i].name.as_str()).collect();
    for &i in &selected {
        let sac = recipe.as_ref().map_or(&cfg.sac, |r| &r.plans[i].cfg.sac);
        check_memory(sac, args.task.obs_dim()).with_context(|| format!("stage '{}'", stages[i].name))?;
    }
    refuse_shipped_policies(&out, args.force)?;
    check_run_dir(&out, args.task, args.seed, &cfg, &names, args.resume, args.force)?;
    init_run_dir(&out, args.task, args.seed, &cfg).with_context(|| format!("preparing {}", out.display()))?;
    match std::fs::remove_file(out.join(FAILED_FILE)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(e).with_context(|| format!("clearing {}", out.join(FAILED_FILE).display())),
        _ => {}
    }
    if let Some(r) = &recipe {
        write_atomic(&out.join(RECIPE_FILE), r.text.as_bytes()).with_context(|| format!("preparing {}", out.display()))?;
    }
    tracing::info!(run_dir = %out.display(), recipe = recipe.as_ref().map(|r| r.name.as_str()), "training {}", args.task);
    let mut summaries = Vec::with_capacity(selected.len());
    for i in selected {
        let stage = &stages[i];
        let (stage_cfg, recipe_budget) = recipe.as_ref().map_or((&cfg, None), |r| (&r.plans[i].cfg, r.plans[i].max_env_steps));
        let Some(episodes) = args.episodes.or(stage.episodes) else {
            bail!("stage '{}' has no episode budget: set `episodes` for it in the config or pass --episodes", stage.name);
        };
        let max_env_steps = args.max_steps.or(recipe_budget);
        let req = TrainRequest { task: args.task, stage_index: i, cfg: stage_cfg, run_dir: &out, episodes, max_env_steps, seed: args.seed, resume: args.resume, warm_start: args.warm_start.as_deref() };
        let mut progress = StageProgress::new(&stage.name, episodes as u64, max_env_steps);
        let summary = match train_stage(&req, &mut |log, stats| progress.episode(log.episode, log.env_steps, Some((stats.mean_return(), stats.success_rate())))) {
            Ok(summary) => summary,
            Err(e) => {
                let e = anyhow::Error::new(e).context(format!("training stage '{}'", stage.name));
                mark_failed(&out, &stage.name, &e);
                return Err(e);
            }
        };
        progress.finish();
        summaries.push(summary);
    }
    println!("{}", serde_json::json!({ "run_dir": out.display().to_string(), "recipe": recipe.as_ref().map(|r| r.name.as_str()), "stages": summaries }));
    Ok(())
}

/// Marks a run whose training failed (`failed.json`: the stage and the error), so that `eval` of it warns
/// and a later `train --resume` (which removes the mark) knows where it stopped.
fn mark_failed(out: &std::path::Path, stage: &str, e: &anyhow::Error) {
    let record = serde_json::json!({ "stage": stage, "error": format!("{e:#}") });
    if let Err(w) = write_atomic(&out.join(FAILED_FILE), record.to_string().as_bytes()) {
        tracing::warn!(%w, "could not mark the run as failed");
    }
}
