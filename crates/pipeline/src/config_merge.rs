//! How a config file is laid over the defaults: every table key by key (so a partial `[sac.entropy.auto]` or
//! stage `skill` table keeps the defaults it does not mention), each `[[chains.<task>]]` entry over the
//! default stage of the same name, and a whole chain replaced only under `[chains] replace = true`.
use crate::config::{ConfigError, RunConfig};
use skillchain_tasks::TaskKind;
use toml::{Table, Value};

/// The key under `[chains]` that makes the listed chains replace the defaults instead of overriding their
/// stages by name. Resolved configs (`config.toml` in run directories) always carry it: they list every stage.
pub const REPLACE_KEY: &str = "replace";

/// `user` laid over the default configuration's table.
///
/// # Errors
/// [`ConfigError::Invalid`] for a chain entry without a name or naming a stage the default chain lacks, or a
/// `replace` that is not a boolean.
pub fn over_defaults(user: Table) -> Result<Table, ConfigError> {
    over(&RunConfig::default(), user)
}

/// `user` laid over `base` as over the defaults ([`over_defaults`]): a chain entry overrides the stage of
/// that name in `base`'s chain.
pub fn over(base: &RunConfig, mut user: Table) -> Result<Table, ConfigError> {
    let Value::Table(mut merged) = Value::try_from(base).expect("the config serialises") else {
        unreachable!("a struct serialises to a table")
    };
    let user_chains = user.remove("chains");
    merge_tables(&mut merged, &user);
    if let Some(chains) = user_chains {
        let Value::Table(chains) = chains else { return Err(invalid("chains", "must be a table of stage lists")) };
        let Some(Value::Table(defaults)) = merged.get_mut("chains") else { unreachable!("the default config has chains") };
        merge_chains(defaults, chains)?;
    }
    Ok(merged)
}

fn merge_chains(defaults: &mut Table, mut chains: Table) -> Result<(), ConfigError> {
    let replace = match chains.remove(REPLACE_KEY) {
        None => false,
        Some(Value::Boolean(b)) => b,
        Some(_) => return Err(invalid("chains.replace", "must be true or false")),
    };
    for (task_key, entries) in chains {
        let key = format!("chains.{task_key}");
        let Value::Array(entries) = entries else { return Err(invalid(key, "must be a list of stages ([[...]])")) };
        let Some(Value::Array(stages)) = defaults.get_mut(&task_key) else {
            // An unknown task key: left to the typed parse, which names it.
            defaults.insert(task_key, Value::Array(entries));
            continue;
        };
        if replace {
            *stages = entries;
            continue;
        }
        for entry in entries {
            override_stage(stages, entry, &key)?;
        }
    }
    Ok(())
}

fn override_stage(stages: &mut [Value], entry: Value, key: &str) -> Result<(), ConfigError> {
    let Value::Table(entry) = entry else { return Err(invalid(key, "every stage must be a table")) };
    let Some(Value::String(name)) = entry.get("name") else { return Err(invalid(key, "every stage needs a `name`")) };
    let names: Vec<&str> = stages.iter().filter_map(|s| s.get("name").and_then(Value::as_str)).collect();
    let Some(i) = names.iter().position(|n| n == name) else {
        return Err(invalid(
            key,
            format!("no stage '{name}' in the default chain ({}); to give the whole chain, set `replace = true` under [chains]", names.join(", ")),
        ));
    };
    let Value::Table(stage) = &mut stages[i] else { unreachable!("default stages are tables") };
    merge_tables(stage, &entry);
    Ok(())
}

/// Merges `patch` into `dst` key by key, tables recursively. A table that selects another variant of an enum
/// (another `kind`, or another single key such as `entropy = { fixed = … }` over `auto`) replaces the
/// default instead, so that the default variant's keys do not leak into it.
pub fn merge_tables(dst: &mut Table, patch: &Table) {
    for (k, v) in patch {
        match (dst.get_mut(k), v) {
            (Some(Value::Table(d)), Value::Table(p)) if !other_variant(d, p) => merge_tables(d, p),
            _ => {
                dst.insert(k.clone(), v.clone());
            }
        }
    }
}

fn other_variant(d: &Table, p: &Table) -> bool {
    let kind = |t: &Table| t.get("kind").and_then(Value::as_str).map(str::to_string);
    if let (Some(a), Some(b)) = (kind(d), kind(p)) {
        return a != b;
    }
    let single = |t: &Table| match t.iter().next() {
        Some((key, Value::Table(_))) if t.len() == 1 => Some(key.clone()),
        _ => None,
    };
    matches!((single(d), single(p)), (Some(a), Some(b)) if a != b)
}

/// Where each stage of a resolved chain comes from, against the default chain of `task`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum StageOrigin {
    /// Equal to the default stage of that name.
    Default,
    /// The default stage of that name, with some keys changed.
    Changed,
    /// Not in the default chain (the chain was replaced).
    Added,
}

/// Each stage of `cfg`'s chain for `task` with its origin; `None` when the chain equals the default.
pub fn chain_origins(cfg: &RunConfig, task: TaskKind) -> Option<Vec<(String, StageOrigin)>> {
    let defaults = RunConfig::default();
    let (chain, default) = (cfg.chains.of(task), defaults.chains.of(task));
    if chain == default {
        return None;
    }
    Some(
        chain
            .iter()
            .map(|s| {
                let origin = match default.iter().find(|d| d.name == s.name) {
                    Some(d) if d == s => StageOrigin::Default,
                    Some(_) => StageOrigin::Changed,
                    None => StageOrigin::Added,
                };
                (s.name.clone(), origin)
            })
            .collect(),
    )
}

fn invalid(key: impl Into<String>, reason: impl Into<String>) -> ConfigError {
    ConfigError::Invalid { key: key.into(), reason: reason.into() }
}

/// `cfg` as a table that loads back to itself: every chain in full, under `[chains] replace = true`.
pub fn resolved_table(cfg: &RunConfig) -> Table {
    let Value::Table(mut table) = Value::try_from(cfg).expect("config serialises") else { unreachable!("a struct serialises to a table") };
    if let Some(Value::Table(chains)) = table.get_mut("chains") {
        chains.insert(REPLACE_KEY.into(), Value::Boolean(true));
    }
    table
}

/// `cfg` with `key=value` overrides (`train|eval|render --set`). The key is a dotted path into the config
/// (`sac.gamma`, `training.horizon`); a chain stage is addressed by its name, `chains.<task>.<stage>.<key>`
/// (`chains.door.reach.skill.k_distance`). The value is TOML (`0.98`, `[128, 128]`, `"open"`); anything that
/// does not parse as TOML is taken as a string.
///
/// # Errors
/// [`ConfigError::Invalid`] naming the override that has no `=`, addresses no stage, or gives a value the
/// config refuses.
pub fn with_overrides(cfg: &RunConfig, sets: &[String]) -> Result<RunConfig, ConfigError> {
    if sets.is_empty() {
        return Ok(cfg.clone());
    }
    let mut table = resolved_table(cfg);
    for set in sets {
        let (key, raw) = set.split_once('=').ok_or_else(|| invalid(set.as_str(), "--set takes key=value"))?;
        let value = format!("v = {raw}").parse::<Table>().ok().and_then(|mut t| t.remove("v")).unwrap_or_else(|| Value::String(raw.to_string()));
        let mut path: Vec<String> = key.trim().split('.').map(str::to_string).collect();
        if path.len() > 1 && path[0] == "chains" {
            path[1] = path[1].replace('-', "_");
        }
        let path: Vec<&str> = path.iter().map(String::as_str).collect();
        set_path(&mut table, &path, value).map_err(|reason| invalid(format!("--set {key}"), reason))?;
    }
    RunConfig::from_table(table)
}

fn set_path(table: &mut Table, path: &[&str], value: Value) -> Result<(), String> {
    let [first, rest @ ..] = path else { return Err("empty key".into()) };
    if rest.is_empty() {
        table.insert((*first).to_string(), value);
        return Ok(());
    }
    match table.entry((*first).to_string()).or_insert_with(|| Value::Table(Table::new())) {
        Value::Table(t) => set_path(t, rest, value),
        Value::Array(stages) => {
            let [stage, rest @ ..] = rest else { unreachable!("rest is not empty") };
            let found = stages.iter_mut().find(|s| s.get("name").and_then(Value::as_str) == Some(stage));
            match (found, rest.is_empty()) {
                (Some(Value::Table(t)), false) => set_path(t, rest, value),
                (Some(_), true) => Err(format!("give a key of stage '{stage}', e.g. chains.<task>.{stage}.episodes")),
                _ => Err(format!("no stage '{stage}' in `{first}`")),
            }
        }
        _ => Err(format!("`{first}` is not a table")),
    }
}
