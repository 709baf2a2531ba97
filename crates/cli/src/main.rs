//! `skillchain`: train, evaluate and inspect Panda manipulation skills (Kwon, Kim & Kwon 2024).
mod commands;

use clap::{Parser, Subcommand};
use tracing_subscriber::EnvFilter;

/// Task decomposition + Soft Actor-Critic for a simulated Franka Panda (door, stack, nut assembly).
#[derive(Debug, Parser)]
#[command(name = "skillchain", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// List the tasks with their observation and action sizes.
    Tasks(commands::tasks::TasksArgs),
    /// Write a task's scene as one self-contained MJCF file (loadable by MuJoCo's own tools).
    ExportXml(commands::export::ExportArgs),
    /// Throughput benchmarks.
    #[command(subcommand)]
    Bench(commands::bench::BenchCommand),
}

fn main() -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info")))
        .with_writer(std::io::stderr)
        .init();
    match Cli::parse().command {
        Command::Tasks(args) => commands::tasks::run(&args),
        Command::ExportXml(args) => commands::export::run(&args),
        Command::Bench(cmd) => commands::bench::run(&cmd),
    }
}
