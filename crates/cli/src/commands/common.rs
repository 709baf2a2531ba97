//! Helpers shared by the subcommands: config resolution, default paths, progress bars.
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use skillchain_pipeline::store::stored_config;
use skillchain_pipeline::RunConfig;
use skillchain_tasks::TaskKind;
use std::path::{Path, PathBuf};

/// The config to use: `--config` if given, else the one stored in `dir` (a run/policy directory), else the
/// defaults (the paper's values).
pub fn resolve_config(explicit: Option<&Path>, dir: Option<&Path>) -> anyhow::Result<RunConfig> {
    if let Some(path) = explicit {
        return RunConfig::load(path).with_context(|| format!("loading {}", path.display()));
    }
    if let Some(dir) = dir {
        if let Some(cfg) = stored_config(dir)? {
            return Ok(cfg);
        }
    }
    Ok(RunConfig::default())
}

/// The shipped policies of a task: `policies/<task>` under the current directory if present, else under
/// the repository this binary was built from.
pub fn default_policies(task: TaskKind) -> PathBuf {
    let local = PathBuf::from("policies").join(task.name());
    if local.exists() {
        return local;
    }
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../policies").join(task.name())
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub fn progress_bar(len: u64, prefix: &str) -> ProgressBar {
    let bar = ProgressBar::new(len);
    bar.set_style(
        ProgressStyle::with_template("{prefix:>12} [{bar:30}] {pos}/{len} ({elapsed}, eta {eta}) {msg}")
            .expect("valid template")
            .progress_chars("=> "),
    );
    bar.set_prefix(prefix.to_string());
    bar
}
