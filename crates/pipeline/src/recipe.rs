//! Recipes: one TOML file per task and way of training it, holding the chain and every learned stage's
//! training settings (per-stage overrides of `[sac]` and `[training]`, and an environment-step budget).
//! `train --recipe` trains every learned stage of it from scratch in chain order; `eval --recipe` evaluates
//! the policies shipped for it. A recipe that declares `protocol = "paper"` is checked against the paper's
//! protocol when it is loaded (`skillchain_tasks::protocol`).
//!
//! ```toml
//! name = "paper"
//! task = "door"
//! protocol = "paper"
//! description = "..."
//! [sac]            # optional, as in a config file; missing keys take the defaults
//! [training]
//! [[stages]]       # the chain, in order, as `[[chains.<task>]]` entries
//! name = "reach"
//! skill = { kind = "reach", ... }
//! max_env_steps = 60000            # this stage's budget (learned stages only)
//! sac = { hidden = [128, 128] }    # this stage's overrides (learned stages only)
//! training = { terminate_on_success = false }
//! ```
use crate::config::{ConfigError, RunConfig};
use skillchain_tasks::chains::StageConfig;
use skillchain_tasks::protocol::{check_end_to_end, check_paper_protocol, Protocol, ProtocolViolation};
use skillchain_tasks::TaskKind;
use std::path::Path;
use toml::{Table, Value};

/// File name of the recipe copied into every run directory trained from one.
pub const RECIPE_FILE: &str = "recipe.toml";

/// A loaded, validated recipe.
#[derive(Debug, Clone)]
pub struct Recipe {
    pub name: String,
    pub task: TaskKind,
    pub protocol: Protocol,
    pub description: String,
    /// The run-wide configuration, with the recipe's chain as the task's chain (and each learned stage's
    /// hand-over settings, `horizon` and `terminate_on_success`, written into its stage).
    pub base: RunConfig,
    /// Per stage of the chain: the configuration it trains under and its step budget.
    pub plans: Vec<StagePlan>,
    /// The recipe's text, copied into run directories.
    pub text: String,
}

/// How one stage of a recipe trains.
#[derive(Debug, Clone)]
pub struct StagePlan {
    /// `base` with the stage's `[sac]` and `[training]` overrides.
    pub cfg: RunConfig,
    /// Environment-step budget (training stops at the first episode end past it).
    pub max_env_steps: Option<u64>,
}

/// A recipe that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum RecipeError {
    #[error("cannot read recipe '{path}': {source}")]
    Read { path: String, #[source] source: std::io::Error },
    #[error("recipe '{origin}': {message}")]
    Invalid { origin: String, message: String },
    #[error("recipe '{origin}': {source}")]
    Config { origin: String, #[source] source: ConfigError },
    #[error("recipe '{origin}' declares protocol = \"{protocol}\", but {source}")]
    Protocol { origin: String, #[source] source: ProtocolViolation, protocol: &'static str },
    #[error("no recipe '{name}' for {task} (looked for {looked}; shipped: {shipped})")]
    NotFound { name: String, task: TaskKind, looked: String, shipped: String },
    #[error("recipe {path} is for {found}, not {task}")]
    WrongTask { path: String, found: TaskKind, task: TaskKind },
}

/// The recipe a user names: a path to a TOML file (it contains a `/` or ends in `.toml`), else the shipped
/// `recipes/<task>/<name>.toml` under the first of `roots` that has it; it must be a recipe for `task`.
///
/// # Errors
/// [`RecipeError::NotFound`] listing the shipped recipes, [`RecipeError::WrongTask`], or the file's own.
pub fn find(task: TaskKind, name: &str, roots: &[&Path]) -> Result<Recipe, RecipeError> {
    let shipped_dir = |root: &Path| root.join("recipes").join(task.name());
    let path = if name.contains('/') || name.ends_with(".toml") {
        std::path::PathBuf::from(name)
    } else {
        let file = format!("{name}.toml");
        roots.iter().map(|r| shipped_dir(r).join(&file)).find(|p| p.exists()).unwrap_or_else(|| shipped_dir(roots.last().copied().unwrap_or(Path::new("."))).join(&file))
    };
    if !path.exists() {
        let mut names: Vec<String> = roots.iter().flat_map(|r| std::fs::read_dir(shipped_dir(r)).into_iter().flatten().flatten()).filter_map(|e| e.path().file_stem().map(|s| s.to_string_lossy().into_owned())).collect();
        names.sort();
        names.dedup();
        let shipped = if names.is_empty() { "none".into() } else { names.join(", ") };
        return Err(RecipeError::NotFound { name: name.into(), task, looked: path.display().to_string(), shipped });
    }
    let recipe = Recipe::load(&path)?;
    if recipe.task != task {
        return Err(RecipeError::WrongTask { path: path.display().to_string(), found: recipe.task, task });
    }
    Ok(recipe)
}

/// The policies shipped for a task's recipe under `root`: `policies/<task>/<recipe>`.
pub fn shipped_policies(root: &Path, task: TaskKind, recipe: &str) -> std::path::PathBuf {
    root.join("policies").join(task.name()).join(recipe)
}

const TOP_KEYS: [&str; 8] = ["name", "task", "protocol", "description", "stages", "env", "sac", "training"];
const STAGE_OVERRIDES: [&str; 3] = ["sac", "training", "max_env_steps"];

impl Recipe {
    /// Reads and validates a recipe file.
    ///
    /// # Errors
    /// [`RecipeError`] naming the file and the offending key or stage.
    pub fn load(path: &Path) -> Result<Self, RecipeError> {
        let text = std::fs::read_to_string(path).map_err(|source| RecipeError::Read { path: path.display().to_string(), source })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Parses and validates recipe text; `origin` names it in errors.
    ///
    /// # Errors
    /// [`RecipeError`] naming the offending key or stage.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, RecipeError> {
        let bad = |message: String| RecipeError::Invalid { origin: origin.into(), message };
        let mut top: Table = text.parse().map_err(|e: toml::de::Error| bad(e.to_string()))?;
        if let Some(key) = top.keys().find(|k| !TOP_KEYS.contains(&k.as_str())) {
            return Err(bad(format!("unknown key '{key}' (expected one of {})", TOP_KEYS.join(", "))));
        }
        let name = take_string(&mut top, "name").map_err(bad)?;
        let task: TaskKind = take_string(&mut top, "task").map_err(bad)?.parse().map_err(|e: skillchain_tasks::task::UnknownTask| bad(format!("task: {e}")))?;
        let protocol = match take_string(&mut top, "protocol").map_err(bad)?.as_str() {
            "paper" => Protocol::Paper,
            "assisted" => Protocol::Assisted,
            "end-to-end" => Protocol::EndToEnd,
            other => return Err(bad(format!("protocol: '{other}' is none of \"paper\", \"assisted\", \"end-to-end\""))),
        };
        let description = match top.remove("description") {
            None => String::new(),
            Some(Value::String(s)) => s,
            Some(_) => return Err(bad("description must be a string".into())),
        };
        let Some(Value::Array(raw_stages)) = top.remove("stages") else { return Err(bad("needs a `[[stages]]` list: the chain".into())) };
        let (chain, overrides) = split_stages(raw_stages).map_err(bad)?;
        let config = |source| RecipeError::Config { origin: origin.into(), source };
        let mut base_table = top;
        let mut chains = Table::new();
        chains.insert(crate::config_merge::REPLACE_KEY.into(), Value::Boolean(true));
        chains.insert(task.name().replace('-', "_"), Value::Array(chain.into_iter().map(Value::Table).collect()));
        base_table.insert("chains".into(), Value::Table(chains));
        let mut base = run_config(base_table.clone()).map_err(config)?;
        let mut plans = Vec::with_capacity(overrides.len());
        for (i, ov) in overrides.into_iter().enumerate() {
            let stage = &base.chains.of(task)[i];
            if !stage.skill.is_learned() && !ov.is_empty() {
                return Err(bad(format!("stage '{}' is scripted: it takes no `sac`, `training` or `max_env_steps`", stage.name)));
            }
            let max_env_steps = stage_budget(&ov).map_err(|m| bad(format!("stage '{}': {m}", stage.name)))?;
            let mut table = base_table.clone();
            for key in ["sac", "training"] {
                if let Some(Value::Table(t)) = ov.get(key) {
                    merge_into(table.entry(key).or_insert_with(|| Value::Table(Table::new())), t);
                }
            }
            // Validated once below, after the hand-over settings are written into its chain.
            plans.push(StagePlan { cfg: parse_config(table).map_err(config)?, max_env_steps });
        }
        hand_over_settings_into_chain(&mut base, &mut plans, task);
        for plan in &plans {
            plan.cfg.validate().map_err(config)?;
        }
        match protocol {
            Protocol::Paper => check_paper_protocol(task, base.chains.of(task)).map_err(|source| RecipeError::Protocol { origin: origin.into(), source, protocol: "paper" })?,
            Protocol::EndToEnd => check_end_to_end(task, base.chains.of(task)).map_err(|source| RecipeError::Protocol { origin: origin.into(), source, protocol: "end-to-end" })?,
            Protocol::Assisted => {}
        }
        Ok(Self { name, task, protocol, description, base, plans, text: text.to_string() })
    }

    /// The recipe's chain.
    pub fn stages(&self) -> &[StageConfig] {
        self.base.chains.of(self.task)
    }
}

fn take_string(t: &mut Table, key: &str) -> Result<String, String> {
    match t.remove(key) {
        Some(Value::String(s)) => Ok(s),
        Some(_) => Err(format!("{key} must be a string")),
        None => Err(format!("missing key '{key}'")),
    }
}

/// Each stage table split into its chain entry and its training overrides.
fn split_stages(raw: Vec<Value>) -> Result<(Vec<Table>, Vec<Table>), String> {
    let mut chain = Vec::with_capacity(raw.len());
    let mut overrides = Vec::with_capacity(raw.len());
    for (i, v) in raw.into_iter().enumerate() {
        let Value::Table(mut t) = v else { return Err(format!("stages[{i}] must be a table")) };
        let mut ov = Table::new();
        for key in STAGE_OVERRIDES {
            if let Some(v) = t.remove(key) {
                ov.insert(key.into(), v);
            }
        }
        chain.push(t);
        overrides.push(ov);
    }
    Ok((chain, overrides))
}

fn stage_budget(ov: &Table) -> Result<Option<u64>, String> {
    match ov.get("max_env_steps") {
        None => Ok(None),
        Some(Value::Integer(n)) if *n > 0 => Ok(Some(*n as u64)),
        Some(_) => Err("max_env_steps must be a positive integer".into()),
    }
}

fn run_config(table: Table) -> Result<RunConfig, ConfigError> {
    let cfg = parse_config(table)?;
    cfg.validate()?;
    Ok(cfg)
}

fn parse_config(table: Table) -> Result<RunConfig, ConfigError> {
    let merged = crate::config_merge::over_defaults(table)?;
    Value::Table(merged).try_into().map_err(|e: toml::de::Error| ConfigError::Parse { path: "<recipe>".into(), message: e.to_string() })
}

/// Merges `patch` into `dst` key by key: tables recursively, any other value replaced.
pub fn merge_into(dst: &mut Value, patch: &Table) {
    let Value::Table(d) = dst else {
        *dst = Value::Table(patch.clone());
        return;
    };
    for (k, v) in patch {
        match (d.get_mut(k), v) {
            (Some(existing @ Value::Table(_)), Value::Table(p)) => merge_into(existing, p),
            _ => {
                d.insert(k.clone(), v.clone());
            }
        }
    }
}

/// Every learned stage carries its own `training.horizon` and `training.terminate_on_success` in its stage
/// config, so that it runs the same wherever it is chained (the start pools of later stages, whose own
/// `[training]` may differ, selection, eval, render); every plan then shares that chain.
fn hand_over_settings_into_chain(base: &mut RunConfig, plans: &mut [StagePlan], task: TaskKind) {
    let chain = base.chains.of_mut(task);
    for (stage, plan) in chain.iter_mut().zip(plans.iter()) {
        let t = &plan.cfg.training;
        if stage.skill.is_learned() {
            stage.horizon = Some(stage.horizon.unwrap_or(t.horizon));
            stage.terminate_on_success = Some(stage.terminate_on_success.unwrap_or(t.terminate_on_success));
        }
    }
    let chain = chain.clone();
    for plan in plans {
        *plan.cfg.chains.of_mut(task) = chain.clone();
    }
}
