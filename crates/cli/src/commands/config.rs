//! `skillchain config`: print the resolved default configuration (every reward weight, threshold and
//! hyperparameter, with the paper's values) as a starting point for a config file.
use super::common::{check_memory, resolve_config};
use skillchain_tasks::TaskKind;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `config`.
#[derive(Debug, Args)]
pub struct ConfigArgs {
    /// Validate this file and print it resolved (defaults filled in) instead of the defaults.
    #[arg(long)]
    pub check: Option<PathBuf>,
}

/// Prints the configuration as TOML.
pub fn run(args: &ConfigArgs) -> anyhow::Result<()> {
    let cfg = resolve_config(args.check.as_deref(), None)?;
    let largest_obs = TaskKind::ALL.iter().map(|t| t.obs_dim()).max().unwrap_or(0);
    check_memory(&cfg.sac, largest_obs)?;
    print!("{}", cfg.to_toml());
    Ok(())
}
