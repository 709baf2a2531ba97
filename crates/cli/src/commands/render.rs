//! `skillchain render`: an animation of the chain with the trained policies (MuJoCo's renderer, offscreen).
use super::common::{at_least_one, policy_source, PolicySource};
use anyhow::Context;
use clap::Args;
use skillchain_pipeline::config_merge::with_overrides;
use skillchain_pipeline::animation::{render_chain, RenderRequest};
use skillchain_tasks::TaskKind;
use std::path::PathBuf;

/// Arguments of `render`.
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// Task: door, stack, nut-square or nut-round.
    pub task: TaskKind,
    /// Output file: .gif, or .mp4 (needs ffmpeg).
    #[arg(long)]
    pub out: PathBuf,
    /// Recipe whose shipped policies are rendered (default `paper` unless --policies is given).
    #[arg(long)]
    pub recipe: Option<String>,
    /// Policy or run directory (default: the recipe's shipped policies).
    #[arg(long)]
    pub policies: Option<PathBuf>,
    /// TOML config (default: the one stored with the policies).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Seed of the episodes' resets.
    #[arg(long, default_value_t = 7)]
    pub seed: u64,
    /// Episodes to render, one after the other.
    #[arg(long, default_value_t = 1, value_parser = at_least_one)]
    pub episodes: usize,
    /// Frame width in pixels (at most 640).
    #[arg(long, default_value_t = 320)]
    pub width: i32,
    /// Frame height in pixels (at most 480).
    #[arg(long, default_value_t = 240)]
    pub height: i32,
    /// Keep every n-th control step (20 Hz / n frames per second).
    #[arg(long, default_value_t = 2, value_parser = at_least_one)]
    pub frame_every: usize,
    /// Override one config key, e.g. `--set sac.gamma=0.98` or `--set chains.door.reach.episodes=500`
    /// (repeatable; applied after the config or recipe).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
}

/// Renders and prints a one-line summary.
pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    let PolicySource { dir, cfg: stored, .. } = policy_source(args.task, args.recipe.as_deref(), args.policies.as_deref(), args.config.as_deref())?;
    let cfg = with_overrides(&stored, &args.set)?;
    let req = RenderRequest {
        task: args.task, cfg: &cfg, policies_dir: &dir, seed: args.seed, episodes: args.episodes,
        width: args.width, height: args.height, frame_every: args.frame_every,
    };
    let summary = render_chain(&req, &args.out).with_context(|| format!("rendering {}", args.task))?;
    println!("{} frames -> {} (chain success per episode: {:?})", summary.frames, args.out.display(), summary.chain_success);
    Ok(())
}
