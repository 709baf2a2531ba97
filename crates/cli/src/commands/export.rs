//! `skillchain export-xml`: a flattened scene for MuJoCo's own compiler and viewer.
use crate::commands::common::{load_recipe, resolve_config};
use anyhow::Context;
use clap::Args;
use skillchain_sim::assets::export_scene;
use skillchain_tasks::task::with_scene_files;
use skillchain_tasks::TaskKind;
use std::path::PathBuf;

/// Arguments of `export-xml`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Task: door, stack, nut-square or nut-round.
    task: TaskKind,
    /// Output file (default: <task>.xml in the current directory).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Recipe (name or path) whose env settings (the nut's material) the scene takes (default: the defaults).
    #[arg(long, conflicts_with = "config")]
    recipe: Option<String>,
    /// TOML config whose env settings the scene takes.
    #[arg(long)]
    config: Option<PathBuf>,
}

/// Writes the scene.
pub fn run(args: &ExportArgs) -> anyhow::Result<()> {
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from(format!("{}.xml", args.task.name())));
    let cfg = match &args.recipe {
        Some(name) => load_recipe(args.task, name)?.base,
        None => resolve_config(args.config.as_deref(), None)?,
    };
    with_scene_files(&cfg.env.nut, |files| export_scene(args.task.scene_file(), files, &out)).with_context(|| format!("exporting {}", args.task))?;
    println!("{}", out.display());
    Ok(())
}
