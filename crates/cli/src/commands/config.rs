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
    if let Some((path, text)) = args.check.as_deref().and_then(|p| recipe_text(p).map(|t| (p, t))) {
        return check_recipe(&Recipe::from_toml(&text, &path.display().to_string())?);
    }
    let cfg = resolve_config(args.check.as_deref(), None)?;
    let largest_obs = TaskKind::ALL.iter().map(|t| t.obs_dim()).max().unwrap_or(0);
    check_memory(&cfg.sac, largest_obs)?;
    print!("{}", cfg.to_toml());
    Ok(())
}

/// The file's text when it parses as TOML with a top-level `stages` array (what only recipes have).
fn recipe_text(path: &Path) -> Option<String> {
    let text = std::fs::read_to_string(path).ok()?;
    let is_recipe = text.parse::<toml::Table>().is_ok_and(|t| t.get("stages").is_some_and(toml::Value::is_array));
    is_recipe.then_some(text)
}

/// Checks each learned stage's memory of a loaded (so validated) recipe, and prints its stages (as TOML
/// comments) and its run-wide configuration.
fn check_recipe(recipe: &Recipe) -> anyhow::Result<()> {
    let mut out = format!("# recipe '{}' for {} (protocol {}): valid\n", recipe.name, recipe.task, recipe.protocol.name());
    for (stage, plan) in recipe.stages().iter().zip(&recipe.plans) {
        let what = if stage.skill.is_learned() {
            check_memory(&plan.cfg.sac, recipe.task.obs_dim()).with_context(|| format!("recipe stage '{}'", stage.name))?;
            plan.max_env_steps.map_or_else(|| "learned, no step budget".to_string(), |n| format!("learned, at most {n} env steps"))
        } else {
            "scripted, not trained".to_string()
        };
        out.push_str(&format!("#   {}: {what}\n", stage.name));
    }
    print!("{out}{}", recipe.base.to_toml());
    Ok(())
}
