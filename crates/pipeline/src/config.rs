//! The run configuration: one TOML file with the environment, SAC, training and the chains of every task.
//! Unknown keys and invalid values are rejected at load with a message naming the key; the defaults are the
//! paper's values (see each field's doc and `skillchain config --task T` for the resolved file).
use serde::{Deserialize, Serialize};
use skillchain_rl::SacConfig;
use skillchain_tasks::chains::{default_chain, StageConfig};
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};
use std::collections::BTreeMap;
use std::path::Path;

/// Training-loop parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainingConfig {
    /// Steps per stage episode (paper: 300).
    pub horizon: usize,
    /// End a stage episode as soon as its success criterion holds, as a true termination, and, when
    /// chaining (start pools, eval, render), hand over to the next stage at that moment (default true).
    pub terminate_on_success: bool,
    /// Energy weight of r_e = w * sum |F_i| (Eq. 9: -0.00003).
    pub energy_weight: f64,
    /// Reward added on the step a stage's success criterion first holds (default 0 = the paper's rewards).
    /// The paper's quadratic rewards are nearly flat within a few cm of the target (a 1 cm error costs
    /// ~1e-4 per step), so precision inside the success box earns SAC almost nothing; a bonus at the
    /// (terminating) success step makes the box itself the goal.
    pub success_bonus: f64,
    /// End an episode as soon as a loose object (cube, nut) leaves the table: it can no longer succeed, and
    /// its quadratic distance cost would grow without bound (a launched cube once cost -15 000 in one
    /// episode). The end is a true termination carrying `object_lost_penalty` (default true).
    pub end_when_object_off_table: bool,
    /// Reward of the step that loses the object (default -10, about 100 steps of a typical approach cost):
    /// a termination without it would be a reward for knocking the object away, since every other step
    /// costs; a truncation would bootstrap from states the critic never sees continued.
    pub object_lost_penalty: f64,
    /// Also charge the losing step, on top of `object_lost_penalty`, its own task and energy reward once for
    /// every step left to the horizon, as if the episode ran on in the state it was lost in (the paper's
    /// episodes do run on). Without it a stage whose steps cost more than the fixed penalty over a few
    /// dozen steps can learn to end its episodes by throwing the object off the table (our extension;
    /// default false).
    pub object_lost_costs_to_horizon: bool,
    /// How far below the table top an object may be and still count as on it, m (default 0.05: more than
    /// any contact penetration, less than any fall).
    pub off_table_slack: f64,
    /// End an episode of a closed-gripper stage that started holding its object once the object has not
    /// been grasped (both pads touching it) for this many consecutive steps: a true termination carrying
    /// `object_lost_penalty`, so that dropping the nut costs the assembly at once instead of only through
    /// the distance cost that follows (our extension; default 0 = off, the paper's episodes).
    pub end_after_grasp_lost_steps: usize,
    /// Start states kept per stage (default 200).
    pub start_pool_size: usize,
    /// Fresh attempts allowed per requested start state before giving up (default 20).
    pub start_pool_max_attempts_per_state: usize,
    /// Rebuild the start-state pool every this many episodes from a fresh reset stream (`train::pool_seed`);
    /// 0 keeps it for the whole run (default 0). A stage trained on 200 fixed states can reach 98 % on them
    /// and far less on new ones (round-nut assembly: 98 % training, 82 % in the 4 x 500 evaluation).
    pub start_pool_refresh_episodes: usize,
    /// Draw a share of the episodes' start states toward the headings of the carried object the stage still
    /// fails (`start_balance::StartBalance`: `{ bins, share, rate, weight }`; our extension; default absent =
    /// uniform over the pool, as in the paper). A first stage, which starts from fresh resets, ignores it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start_balance: Option<crate::start_balance::StartBalance>,
    /// Write a checkpoint (and the CSV and plot) every this many episodes (default 20).
    pub checkpoint_every_episodes: usize,
    /// ... but only once at least this many environment steps have passed since the last one (default 0 =
    /// at every interval). A checkpoint holds the replay buffer (about 0.5 GB at 1M transitions, about 1 s
    /// per 200 MB to write), so a stage whose episodes end early on success would otherwise spend much of
    /// its wall-clock saving; where checkpoints fall does not change what is learned.
    pub checkpoint_min_env_steps: u64,
    /// Stop a stage early once the moving success rate over `early_stop_window` episodes reaches this rate,
    /// in (0, 1] (our extension; default absent = no early stop: the stage trains to its budget, as in the
    /// paper).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub early_stop_success: Option<f64>,
    /// Window of the moving success rate and of the plotted moving-average reward (default 50).
    pub early_stop_window: usize,
    /// Every this many episodes (at a checkpoint), evaluate the actor with its mean action from
    /// `select_episodes` held-out start states and ship the best-scoring one instead of the last (our
    /// extension, like Stable-Baselines3's EvalCallback; default 0 = off, the last actor is shipped).
    /// Must be a multiple of `checkpoint_every_episodes`.
    pub select_every_episodes: usize,
    /// Held-out start states of that evaluation (default 50).
    pub select_episodes: usize,
    /// What a held-out episode must get through to count as a success (default `stage`).
    pub select_scope: SelectScope,
    /// End the stage as soon as a selection evaluation scores every held-out episode (default false): no
    /// later actor can replace it (a tie keeps the earlier one), so the shipped policy is the same as when
    /// training on to the budget, at a fraction of the time.
    pub select_stop_when_perfect: bool,
    /// Threads that share the held-out episodes of a selection evaluation, each with its own scene
    /// (default 0 = one per core). The trainer waits while they run; the score does not depend on the
    /// count, since every held-out episode starts from its own restored state.
    pub select_threads: usize,
}

/// How far past a stage its selection evaluation runs the chain (`training.select_scope`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SelectScope {
    /// The stage's own success criterion.
    #[default]
    Stage,
    /// The stage and the scripted stages right after it (a grasp, a put). A door reach that scores 100 %
    /// alone handed over where the grasp closed on nothing 43 % of the time.
    Scripted,
    /// The rest of the chain, the later learned stages acting with the policies already in the run
    /// directory (copied in when an earlier stage is retrained under shipped later ones).
    Chain,
}

impl Default for TrainingConfig {
    fn default() -> Self {
        Self {
            horizon: 300,
            terminate_on_success: true,
            energy_weight: -0.00003,
            success_bonus: 0.0,
            end_when_object_off_table: true,
            object_lost_penalty: -10.0,
            object_lost_costs_to_horizon: false,
            off_table_slack: 0.05,
            end_after_grasp_lost_steps: 0,
            start_pool_size: 200,
            start_pool_max_attempts_per_state: 20,
            start_pool_refresh_episodes: 0,
            start_balance: None,
            checkpoint_every_episodes: 20,
            checkpoint_min_env_steps: 0,
            early_stop_success: None,
            early_stop_window: 50,
            select_every_episodes: 0,
            select_episodes: 50,
            select_scope: SelectScope::Stage,
            select_stop_when_perfect: false,
            select_threads: 0,
        }
    }
}

/// The chain of every task (paper section 3), keyed by task; each is an ordered list of stages. In a file
/// each is `[[chains.<key>]]` with the task's config key (`door`, `stack`, `nut_square`, `nut_round`); a
/// task the file does not list keeps its default chain.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainsConfig(BTreeMap<TaskKind, Vec<StageConfig>>);

impl Default for ChainsConfig {
    fn default() -> Self {
        Self(TaskKind::ALL.into_iter().map(|t| (t, default_chain(t))).collect())
    }
}

impl ChainsConfig {
    /// The stages of `task`.
    pub fn of(&self, task: TaskKind) -> &[StageConfig] {
        &self.0[&task]
    }

    /// The stages of `task`, to change.
    pub fn of_mut(&mut self, task: TaskKind) -> &mut Vec<StageConfig> {
        self.0.get_mut(&task).expect("every task has a chain")
    }
}

/// The config keys of the tasks' chains, in the paper's order.
const CHAIN_KEYS: [&str; 4] = {
    let t = TaskKind::ALL;
    [t[0].spec().config_key, t[1].spec().config_key, t[2].spec().config_key, t[3].spec().config_key]
};

impl Serialize for ChainsConfig {
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (task, stages) in &self.0 {
            map.serialize_entry(task.spec().config_key, stages)?;
        }
        map.end()
    }
}

impl<'de> Deserialize<'de> for ChainsConfig {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Chains;
        impl<'de> serde::de::Visitor<'de> for Chains {
            type Value = ChainsConfig;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a table of stage lists keyed by task")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(self, mut map: A) -> Result<ChainsConfig, A::Error> {
                let mut chains = ChainsConfig::default();
                while let Some(key) = map.next_key::<String>()? {
                    let Some(task) = TaskKind::ALL.into_iter().find(|t| t.spec().config_key == key) else {
                        return Err(serde::de::Error::unknown_field(&key, &CHAIN_KEYS));
                    };
                    chains.0.insert(task, map.next_value()?);
                }
                Ok(chains)
            }
        }
        deserializer.deserialize_map(Chains)
    }
}

/// Everything a run needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct RunConfig {
    pub env: EnvConfig,
    pub sac: SacConfig,
    pub training: TrainingConfig,
    pub chains: ChainsConfig,
}

/// The key of a config file naming the file it extends.
pub const EXTENDS_KEY: &str = "extends";
/// How many `extends` a chain of config files may hold.
pub const MAX_EXTENDS_DEPTH: usize = 8;

/// A configuration that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    #[error("cannot read config '{path}': {source}")]
    Read { path: String, #[source] source: std::io::Error },
    #[error("config '{path}': {message}")]
    Parse { path: String, message: String },
    #[error("invalid config value '{key}': {reason}")]
    Invalid { key: String, reason: String },
}

fn invalid(key: impl Into<String>, reason: impl Into<String>) -> ConfigError {
    ConfigError::Invalid { key: key.into(), reason: reason.into() }
}

impl RunConfig {
    /// Reads and validates a TOML file; missing keys take their defaults.
    ///
    /// # Errors
    /// [`ConfigError`] naming the file and the offending key.
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        Self::load_extending(path, 0)
    }

    /// [`RunConfig::load`] of a file that may say `extends = "<file>"` (relative to itself): that file's
    /// resolved config is the base the rest of this one is laid over.
    fn load_extending(path: &Path, depth: usize) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read { path: path.display().to_string(), source })?;
        let parse = |message: String| ConfigError::Parse { path: path.display().to_string(), message };
        let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| parse(e.to_string()))?;
        let base = match table.remove(EXTENDS_KEY) {
            None => RunConfig::default(),
            Some(toml::Value::String(file)) if depth < MAX_EXTENDS_DEPTH => {
                Self::load_extending(&path.parent().unwrap_or(Path::new(".")).join(file), depth + 1)?
            }
            Some(toml::Value::String(_)) => return Err(parse(format!("`extends` nests deeper than {MAX_EXTENDS_DEPTH} files (a cycle?)"))),
            Some(_) => return Err(parse("`extends` must be a file name".into())),
        };
        let merged = crate::config_merge::over(&base, table).map_err(|e| match e {
            ConfigError::Invalid { key, reason } => ConfigError::Invalid { key, reason: format!("{reason} (in {})", path.display()) },
            other => other,
        })?;
        let cfg: RunConfig = toml::Value::Table(merged).try_into().map_err(|e: toml::de::Error| parse(e.to_string()))?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Parses and validates TOML text.
    ///
    /// # Errors
    /// [`ConfigError::Parse`] (unknown key, wrong type) or [`ConfigError::Invalid`].
    pub fn from_toml(text: &str) -> Result<Self, ConfigError> {
        let table: toml::Table = text.parse().map_err(|e: toml::de::Error| ConfigError::Parse { path: "<text>".into(), message: e.to_string() })?;
        Self::from_table(table)
    }

    /// Lays a parsed file over the defaults ([`crate::config_merge`]), then parses and validates it.
    ///
    /// # Errors
    /// [`ConfigError::Parse`] (unknown key, wrong type) or [`ConfigError::Invalid`].
    pub fn from_table(table: toml::Table) -> Result<Self, ConfigError> {
        let merged = crate::config_merge::over_defaults(table)?;
        let cfg: RunConfig = toml::Value::Table(merged).try_into().map_err(|e: toml::de::Error| ConfigError::Parse { path: "<text>".into(), message: e.to_string() })?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// The resolved configuration as TOML (written into every run directory): every chain in full, under
    /// `[chains] replace = true`.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(&crate::config_merge::resolved_table(self)).expect("config serialises")
    }

    /// Checks every value.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.env.validate().map_err(|e| invalid(e.key, e.reason))?;
        self.sac.validate().map_err(|e| invalid("sac", e.to_string()))?;
        let t = &self.training;
        if t.horizon == 0 {
            return Err(invalid("training.horizon", "must be at least 1"));
        }
        if t.start_pool_size == 0 || t.start_pool_max_attempts_per_state == 0 {
            return Err(invalid("training.start_pool_size", "pool size and attempts must be at least 1"));
        }
        if let Some(reason) = t.start_balance.as_ref().and_then(|b| b.validate().err()) {
            return Err(invalid("training.start_balance", reason));
        }
        if t.checkpoint_every_episodes == 0 {
            return Err(invalid("training.checkpoint_every_episodes", "must be at least 1"));
        }
        if t.early_stop_window == 0 {
            return Err(invalid("training.early_stop_window", "must be at least 1"));
        }
        if t.early_stop_success.is_some_and(|r| !(r > 0.0 && r <= 1.0)) {
            return Err(invalid("training.early_stop_success", "must be a rate in (0, 1]; leave it out to train to the budget"));
        }
        if !t.select_every_episodes.is_multiple_of(t.checkpoint_every_episodes) || (t.select_every_episodes > 0 && t.select_episodes == 0) {
            return Err(invalid("training.select_every_episodes", "must be a multiple of checkpoint_every_episodes, with select_episodes >= 1"));
        }
        if !(t.off_table_slack.is_finite() && t.off_table_slack >= 0.0) {
            return Err(invalid("training.off_table_slack", "must be finite and >= 0"));
        }
        if !t.object_lost_penalty.is_finite() || t.object_lost_penalty > 0.0 {
            return Err(invalid("training.object_lost_penalty", "must be finite and <= 0"));
        }
        if !t.success_bonus.is_finite() || t.success_bonus < 0.0 {
            return Err(invalid("training.success_bonus", "must be finite and >= 0"));
        }
        if !t.energy_weight.is_finite() || t.energy_weight > 0.0 {
            return Err(invalid("training.energy_weight", "must be finite and <= 0 (a cost)"));
        }
        for task in TaskKind::ALL {
            validate_chain(task, self.chains.of(task), &self.env)?;
        }
        Ok(())
    }
}

fn validate_chain(task: TaskKind, stages: &[StageConfig], env_cfg: &EnvConfig) -> Result<(), ConfigError> {
    let key = format!("chains.{}", task.name().replace('-', "_"));
    if stages.is_empty() {
        return Err(invalid(key, "a chain needs at least one stage"));
    }
    let probe = TaskEnv::new(task, env_cfg.clone()).map_err(|e| invalid(&key, e.to_string()))?;
    let q = probe.quantities();
    for (i, s) in stages.iter().enumerate() {
        let stage_key = format!("{key}[{i}] ({})", s.name);
        if s.name.is_empty() || !s.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-') {
            return Err(invalid(stage_key, "stage names are non-empty [a-z0-9-]"));
        }
        if stages[..i].iter().any(|o| o.name == s.name) {
            return Err(invalid(stage_key, "duplicate stage name"));
        }
        if !s.skill.applies_to(&q) {
            return Err(invalid(stage_key, format!("skill does not apply to the {task} scene")));
        }
        s.skill.validate().map_err(|reason| invalid(&stage_key, reason))?;
        if s.horizon == Some(0) {
            return Err(invalid(stage_key, "horizon must be at least 1"));
        }
        if let Some(r) = &s.retry {
            let from = stages[..i].iter().position(|o| o.name == r.from);
            let between = |name: &String| from.is_some_and(|f| stages[f + 1..i].iter().any(|o| &o.name == name));
            if from.is_none() || r.times == 0 || !r.skip.iter().all(between) {
                return Err(invalid(stage_key, "retry: `from` must name an earlier stage, `times` be >= 1 and `skip` name stages between the two"));
            }
        }
    }
    Ok(())
}
