//! Helpers shared by the subcommands: config resolution, default paths, progress bars.
use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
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
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).ancestors().nth(2).expect("crates/cli lies two levels down");
    repo.join(rel)
}

/// The policies shipped for a task's recipe: `policies/<task>/<recipe>`.
pub fn default_policies(task: TaskKind, recipe: &str) -> PathBuf {
    in_repo(&Path::new("policies").join(task.name()).join(recipe))
}

/// The recipe named by `--recipe`: a path to a TOML file (it contains a `/` or ends in `.toml`), else the
/// shipped `recipes/<task>/<name>.toml`; it must be a recipe for `task`.
pub fn load_recipe(task: TaskKind, arg: &str) -> anyhow::Result<Recipe> {
    let path = if arg.contains('/') || arg.ends_with(".toml") { PathBuf::from(arg) } else { in_repo(&Path::new("recipes").join(task.name()).join(format!("{arg}.toml"))) };
    if !path.exists() {
        let shipped = in_repo(&Path::new("recipes").join(task.name()));
        let names: Vec<String> = std::fs::read_dir(&shipped).into_iter().flatten().flatten().filter_map(|e| e.path().file_stem().map(|s| s.to_string_lossy().into_owned())).collect();
        anyhow::bail!("no recipe '{arg}' for {task} (looked for {}; shipped: {})", path.display(), if names.is_empty() { "none".into() } else { names.join(", ") });
    }
    let recipe = Recipe::load(&path)?;
    anyhow::ensure!(recipe.task == task, "recipe {} is for {}, not {task}", path.display(), recipe.task);
    Ok(recipe)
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

/// A count argument that must be at least 1 (clap refuses anything else with exit code 2).
pub fn at_least_one(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(0) => Err("must be at least 1".into()),
        Ok(n) => Ok(n),
        Err(e) => Err(e.to_string()),
    }
}
