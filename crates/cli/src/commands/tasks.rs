//! `skillchain tasks`: the task registry.
use clap::Args;
use serde::Serialize;
use skillchain_sim::simulation::ACTION_DIM;
use skillchain_tasks::TaskKind;

/// Arguments of `tasks`.
#[derive(Debug, Args)]
pub struct TasksArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Serialize)]
struct TaskInfo {
    task: &'static str,
    obs_dim: usize,
    action_dim: usize,
}

/// Prints every task.
pub fn run(args: &TasksArgs) -> anyhow::Result<()> {
    let infos: Vec<TaskInfo> = TaskKind::ALL
        .into_iter()
        .map(|t| TaskInfo { task: t.name(), obs_dim: t.obs_dim(), action_dim: ACTION_DIM })
        .collect();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&infos)?);
    } else {
        println!("{:<12} {:>7} {:>10}", "task", "obs_dim", "action_dim");
        for i in &infos {
            println!("{:<12} {:>7} {:>10}", i.task, i.obs_dim, i.action_dim);
        }
    }
    Ok(())
}
