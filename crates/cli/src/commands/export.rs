//! `skillchain export-xml`: a flattened scene for MuJoCo's own compiler and viewer.
use anyhow::Context;
use clap::Args;
use skillchain_sim::assets::export_scene;
use skillchain_tasks::task::TASK_FILES;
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
}

/// Writes the scene.
pub fn run(args: &ExportArgs) -> anyhow::Result<()> {
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from(format!("{}.xml", args.task.name())));
    export_scene(args.task.scene_file(), TASK_FILES, &out).with_context(|| format!("exporting {}", args.task))?;
    println!("{}", out.display());
    Ok(())
}
