//! `skillchain config`: print the resolved default configuration (every reward weight, threshold and
//! hyperparameter, with the paper's values) as a starting point for a config file; `--check` validates a
//! config file or a recipe.
use super::common::{check_memory, resolve_config};
use anyhow::Context;
use clap::Args;
use skillchain_pipeline::recipe::Recipe;
use skillchain_tasks::TaskKind;
use std::path::{Path, PathBuf};

/// Arguments of `config`.
#[derive(Debug, Args)]
pub struct ConfigArgs {
    /// Validate this config file and print it resolved (defaults filled in) instead of the defaults; a
    /// recipe (a file with `[[stages]]`) is validated as `train --recipe` loads it (protocol included), and
    /// its run-wide configuration printed after a summary of its stages.
    #[arg(long)]
    pub check: Option<PathBuf>,
}

/// Prints the configuration as TOML.
pub fn run(args: &ConfigArgs) -> anyhow::Result<()> {
    if let Some(path) = args.check.as_deref().filter(|p| is_recipe(p)) {
        return check_recipe(path);
    }
    let cfg = resolve_config(args.check.as_deref(), None)?;
    let largest_obs = TaskKind::ALL.iter().map(|t| t.obs_dim()).max().unwrap_or(0);
    check_memory(&cfg.sac, largest_obs)?;
    print!("{}", cfg.to_toml());
    Ok(())
}

/// Whether the file parses as TOML with a top-level `stages` array (what only recipes have).
fn is_recipe(path: &Path) -> bool {
    let Ok(text) = std::fs::read_to_string(path) else { return false };
    text.parse::<toml::Table>().is_ok_and(|t| t.get("stages").is_some_and(toml::Value::is_array))
}

/// Loads the recipe as `train --recipe` does, checks each learned stage's memory, and prints its stages
/// (as TOML comments) and its run-wide configuration.
fn check_recipe(path: &Path) -> anyhow::Result<()> {
    let recipe = Recipe::load(path)?;
    let mut out = format!("# recipe '{}' for {} (protocol {}): valid\n", recipe.name, recipe.task, recipe.protocol.name());
    for (stage, plan) in recipe.stages().iter().zip(&recipe.plans) {
        let kind = if stage.skill.is_learned() { "learned" } else { "scripted" };
        if stage.skill.is_learned() {
            check_memory(&plan.cfg.sac, recipe.task.obs_dim()).with_context(|| format!("recipe stage '{}'", stage.name))?;
        }
        let budget = plan.max_env_steps.map_or_else(|| "no step budget".to_string(), |n| format!("at most {n} env steps"));
        let budget = if stage.skill.is_learned() { budget } else { "not trained".to_string() };
        out.push_str(&format!("#   {}: {kind}, {budget}\n", stage.name));
    }
    print!("{out}{}", recipe.base.to_toml());
    Ok(())
}
