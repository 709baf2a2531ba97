//! `skillchain`: train, evaluate and inspect Panda manipulation skills (Kwon, Kim & Kwon 2024).
mod commands;

use clap::{Parser, Subcommand};
use tracing_subscriber::EnvFilter;

/// Task decomposition + Soft Actor-Critic for a simulated Franka Panda (door, stack, nut assembly).
#[derive(Debug, Parser)]
#[command(name = "skillchain", version)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Train one stage (--stage) or every learned stage of a task, each from the previous ones' states.
    Train(commands::train::TrainArgs),
    /// Evaluate trained policies: each stage's success rate per trial (paper Tables 4-12) and the full chain.
    Eval(commands::eval::EvalArgs),
    /// Render the chain with the trained policies to a GIF or MP4 (headless, MuJoCo's renderer + OSMesa).
    Render(commands::render::RenderArgs),
    /// Redraw learning curves (PNG) from run directories, several runs overlaid.
    Plot(commands::plot::PlotArgs),
    /// Print the default configuration (or validate a file) as TOML.
    Config(commands::config::ConfigArgs),
    /// List the tasks with their observation and action sizes.
    Tasks(commands::tasks::TasksArgs),
    /// Write a task's scene as one self-contained MJCF file (loadable by MuJoCo's own tools).
    ExportXml(commands::export::ExportArgs),
    /// Throughput benchmarks.
    #[command(subcommand)]
    Bench(commands::bench::BenchCommand),
}

/// Restores the default action of SIGPIPE, which Rust's runtime ignores: output piped into a reader that
/// stops early (`skillchain config | head`) then ends the process quietly, as for other Unix tools,
/// instead of a panic on the failed write.
fn quiet_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: called first in `main`, before any thread exists; SIG_DFL is a valid disposition.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> anyhow::Result<()> {
    quiet_on_closed_pipe();
    tracing_subscriber::fmt()
        .with_env_filter(EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new("info")))
        .with_writer(std::io::stderr)
        .with_ansi(commands::common::colour_allowed())
        .init();
    match Cli::parse().command {
        Command::Train(args) => commands::train::run(&args),
        Command::Eval(args) => commands::eval::run(&args),
        Command::Plot(args) => commands::plot::run(&args),
        Command::Render(args) => commands::render::run(&args),
        Command::Config(args) => commands::config::run(&args),
        Command::Tasks(args) => commands::tasks::run(&args),
        Command::ExportXml(args) => commands::export::run(&args),
        Command::Bench(cmd) => commands::bench::run(&cmd),
    }
}
