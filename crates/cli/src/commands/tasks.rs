//! `skillchain tasks`: the task registry.
use clap::Args;
use serde::Serialize;
use skillchain_sim::simulation::ACTION_DIM;
use super::common::resolve_config;
use skillchain_pipeline::config_merge::{chain_origins, StageOrigin};
use skillchain_pipeline::eval::kind_name;
use skillchain_tasks::TaskKind;

/// Arguments of `tasks`.
#[derive(Debug, Args)]
pub struct TasksArgs {
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
    /// Read the chains from this config file.
    #[arg(long)]
    config: Option<std::path::PathBuf>,
}

#[derive(Debug, Serialize)]
struct TaskInfo {
    task: &'static str,
    obs_dim: usize,
    action_dim: usize,
    stages: Vec<StageInfo>,
}

#[derive(Debug, Serialize)]
struct StageInfo {
    name: String,
    kind: &'static str,
    /// "default", "changed" or "added" against the default chain; absent when the chain is the default.
    #[serde(skip_serializing_if = "Option::is_none")]
    origin: Option<&'static str>,
}

/// How a stage of a changed chain relates to the default chain.
pub fn origin_name(o: &StageOrigin) -> &'static str {
    match o {
        StageOrigin::Default => "default",
        StageOrigin::Changed => "changed",
        StageOrigin::Added => "added",
    }
}

/// Prints every task.
pub fn run(args: &TasksArgs) -> anyhow::Result<()> {
    let cfg = resolve_config(args.config.as_deref(), None)?;
    let infos: Vec<TaskInfo> = TaskKind::ALL
        .into_iter()
        .map(|t| TaskInfo {
            task: t.name(),
            obs_dim: t.obs_dim(),
            action_dim: ACTION_DIM,
            stages: {
                let origins = chain_origins(&cfg, t);
                cfg.chains
                    .of(t)
                    .iter()
                    .enumerate()
                    .map(|(i, s)| StageInfo { name: s.name.clone(), kind: kind_name(s.skill.is_learned()), origin: origins.as_ref().map(|o| origin_name(&o[i].1)) })
                    .collect()
            },
        })
        .collect();
    if args.json {
        println!("{}", serde_json::to_string_pretty(&infos)?);
    } else {
        println!("{:<12} {:>7} {:>10}  stages", "task", "obs_dim", "action_dim");
        for i in &infos {
            let stages: Vec<String> = i.stages.iter().map(|s| match s.origin {
                Some(o) => format!("{} ({}, {o})", s.name, s.kind),
                None => format!("{} ({})", s.name, s.kind),
            }).collect();
            println!("{:<12} {:>7} {:>10}  {}", i.task, i.obs_dim, i.action_dim, stages.join(" -> "));
        }
    }
    Ok(())
}
