//! Helpers shared by the subcommands: config resolution, default paths, progress bars.
use anyhow::Context;
use anyhow::bail;
use indicatif::{ProgressBar, ProgressStyle};
use skillchain_rl::SacConfig;
use std::io::IsTerminal;
use std::time::{Duration, Instant};
use skillchain_pipeline::store::stored_config;
use skillchain_pipeline::recipe::{Recipe, RECIPE_FILE};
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

/// `rel` under the current directory if present, else under the repository this binary was built from.
fn in_repo(rel: &Path) -> PathBuf {
    if rel.exists() {
        return rel.to_path_buf();
    }
    repo_root().join(rel)
}

/// The repository this binary was built from.
fn repo_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).ancestors().nth(2).expect("crates/cli lies two levels down")
}

/// Refuses a `train --out` inside the repository's shipped `policies/` (or `./policies/`) unless `force`:
/// shipping is copying a finished run there, on purpose.
pub fn refuse_shipped_policies(out: &Path, force: bool) -> anyhow::Result<()> {
    if force {
        return Ok(());
    }
    let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    let out = absolute(out);
    for shipped in [repo_root().join("policies"), absolute(Path::new("policies"))] {
        if out.starts_with(&shipped) {
            bail!("{} is inside the shipped policies ({}): train into runs/ and copy the finished run there, or pass --force", out.display(), shipped.display());
        }
    }
    Ok(())
}

/// The policies shipped for a task's recipe: `policies/<task>/<recipe>`.
pub fn default_policies(task: TaskKind, recipe: &str) -> PathBuf {
    in_repo(&skillchain_pipeline::recipe::shipped_policies(Path::new(""), task, recipe))
}

/// The recipe named by `--recipe`: a path to a TOML file, else the shipped `recipes/<task>/<name>.toml`
/// (under the current directory, else the repository); it must be a recipe for `task`.
pub fn load_recipe(task: TaskKind, arg: &str) -> anyhow::Result<Recipe> {
    Ok(skillchain_pipeline::recipe::find(task, arg, &[Path::new("."), repo_root()])?)
}

/// What `eval` and `render` run: the policies directory, the configuration and the recipe's name.
pub struct PolicySource {
    pub dir: PathBuf,
    pub cfg: RunConfig,
    pub recipe: Option<String>,
}

/// Resolves `--recipe`, `--policies` and `--config`: with no `--policies`, the recipe's shipped policies
/// (recipe `paper` by default); the configuration is `--config`, else the recipe's, else the `recipe.toml`
/// or `config.toml` stored with the policies.
pub fn policy_source(task: TaskKind, recipe: Option<&str>, policies: Option<&Path>, config: Option<&Path>) -> anyhow::Result<PolicySource> {
    let recipe = recipe.or(policies.is_none().then_some("paper"));
    let dir = policies.map_or_else(|| default_policies(task, recipe.unwrap_or("paper")), Path::to_path_buf);
    let loaded = match recipe {
        Some(name) => Some(load_recipe(task, name)?),
        None if dir.join(RECIPE_FILE).exists() => Some(Recipe::load(&dir.join(RECIPE_FILE))?),
        None => None,
    };
    let cfg = match (config, &loaded) {
        (Some(_), _) | (None, None) => resolve_config(config, Some(&dir))?,
        (None, Some(r)) => r.base.clone(),
    };
    Ok(PolicySource { dir, cfg, recipe: loaded.map(|r| r.name) })
}

/// Training progress on stderr: a bar on a terminal; otherwise (CI, nohup, a pipe) one log line every
/// [`PROGRESS_EVERY`] with the stage, episode, env steps, moving success rate and an estimate of the time left.
pub struct StageProgress {
    bar: Option<ProgressBar>,
    stage: String,
    episodes: u64,
    max_env_steps: Option<u64>,
    started: Instant,
    last_line: Instant,
}

/// Interval of the progress lines when stderr is not a terminal.
pub const PROGRESS_EVERY: Duration = Duration::from_secs(10);

/// [`PROGRESS_EVERY`], or `SKILLCHAIN_TEST_PROGRESS_EVERY_MS` milliseconds (a test hook, so that a test sees
/// lines without training for 10 s).
fn progress_interval() -> Duration {
    std::env::var("SKILLCHAIN_TEST_PROGRESS_EVERY_MS").ok().and_then(|v| v.parse().ok()).map_or(PROGRESS_EVERY, Duration::from_millis)
}

impl StageProgress {
    pub fn new(stage: &str, episodes: u64, max_env_steps: Option<u64>) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(episodes);
            bar.set_style(
                ProgressStyle::with_template("{prefix:>12} [{bar:30}] {pos}/{len} ({elapsed}, eta {eta}) {msg}")
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            bar.set_prefix(stage.to_string());
            bar
        });
        let now = Instant::now();
        Self { bar, stage: stage.to_string(), episodes, max_env_steps, started: now, last_line: now }
    }

    /// Reports one finished episode (`episode` counted from 0, `env_steps` so far in this stage, and the
    /// moving return and success rate where there are any).
    pub fn episode(&mut self, episode: u64, env_steps: u64, moving: Option<(f64, f64)>) {
        if let Some(bar) = &self.bar {
            bar.set_position(episode + 1);
            if let Some((mean_return, success_rate)) = moving {
                bar.set_message(format!("reward {mean_return:.3}  success {:.0}%", 100.0 * success_rate));
            }
            return;
        }
        if self.last_line.elapsed() < progress_interval() {
            return;
        }
        self.last_line = Instant::now();
        let done = self.fraction_done(episode + 1, env_steps);
        let elapsed = self.started.elapsed().as_secs_f64();
        let eta_s = if done > 0.0 { (elapsed * (1.0 - done) / done).round() } else { f64::NAN };
        let success_rate = moving.map(|(_, rate)| format!("{rate:.3}"));
        let env_steps = (env_steps > 0).then_some(env_steps);
        tracing::info!(stage = %self.stage, episode = episode + 1, of = self.episodes, env_steps, success_rate, eta_s, "progress");
    }

    /// The larger of the episode and the step budget's fractions (training stops at whichever comes first).
    fn fraction_done(&self, episodes: u64, env_steps: u64) -> f64 {
        let by_episodes = episodes as f64 / self.episodes.max(1) as f64;
        let by_steps = self.max_env_steps.map_or(0.0, |m| env_steps as f64 / m.max(1) as f64);
        by_episodes.max(by_steps).min(1.0)
    }

    pub fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// Whether log output may carry ANSI colours: stderr is a terminal and `NO_COLOR` is unset or empty.
pub fn colour_allowed() -> bool {
    std::io::stderr().is_terminal() && std::env::var_os("NO_COLOR").is_none_or(|v| v.is_empty())
}

/// Refuses a learner that would not fit in the memory available now (`MemAvailable` of /proc/meminfo; no
/// check where that cannot be read), naming the key that makes it large. Observation and action sizes are
/// the task's (8-D actions, the policy's largest).
pub fn check_memory(sac: &SacConfig, obs_dim: usize) -> anyhow::Result<()> {
    let Some(available) = available_memory_bytes() else { return Ok(()) };
    let need = sac.memory_estimate(obs_dim, 8);
    if need.total() <= available {
        return Ok(());
    }
    let key = if need.replay_buffer >= need.networks { "sac.buffer_size" } else { "sac.hidden" };
    let gib = |b: u128| b as f64 / (1u128 << 30) as f64;
    bail!(
        "{key}: the learner needs about {:.1} GiB (replay buffer {:.1} GiB, networks {:.1} GiB) but the machine has {:.1} GiB available",
        gib(need.total()), gib(need.replay_buffer), gib(need.networks), gib(available)
    )
}

fn available_memory_bytes() -> Option<u128> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u128 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

/// A count argument that must be at least 1 (clap refuses anything else with exit code 2).
pub fn at_least_one(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(e.to_string()),
    }
}
