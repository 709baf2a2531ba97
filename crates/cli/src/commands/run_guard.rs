//! What `train` checks before it writes anything into a run directory: it never overwrites a trained
//! stage unless told to (`--force`), and a resume continues the same run (task, seed and every
//! training-relevant configuration key; episode budgets may grow).
use anyhow::bail;
use skillchain_pipeline::store::{stage_dir, RunMeta, CONFIG_FILE, RUN_FILE};
use skillchain_pipeline::RunConfig;
use skillchain_tasks::TaskKind;
use std::collections::BTreeMap;
use std::path::Path;

/// Files whose presence in a stage directory means the stage has been trained (or is being trained).
const STAGE_OUTPUTS: [&str; 3] = ["policy.safetensors", "train.csv", "checkpoint"];

/// Refuses to train `stages` into `out` when that would overwrite a trained stage (without `--resume` or
/// `--force`), or when a resume's task, seed or configuration differs from the stored run's.
///
/// # Errors
/// A message naming the directory or the differing keys, with both values.
pub fn check_run_dir(out: &Path, task: TaskKind, seed: u64, cfg: &RunConfig, stages: &[&str], resume: bool, force: bool) -> anyhow::Result<()> {
    let Ok(bytes) = std::fs::read(out.join(RUN_FILE)) else { return Ok(()) };
    if force {
        return Ok(());
    }
    let meta: RunMeta = serde_json::from_slice(&bytes).map_err(|e| anyhow::anyhow!("{} is not a run's metadata ({e}); pass --force to overwrite the run", out.join(RUN_FILE).display()))?;
    if meta.task != task.name() {
        bail!("{} holds a {} run, not {task}: choose a new --out (or --force to overwrite it)", out.display(), meta.task);
    }
    if !resume {
        if let Some(stage) = stages.iter().find(|s| STAGE_OUTPUTS.iter().any(|f| stage_dir(out, s).join(f).exists())) {
            bail!("{} already holds a trained stage '{stage}': pass --resume to continue the run, a new --out, or --force to overwrite it", out.display());
        }
        return Ok(());
    }
    let mut diffs = Vec::new();
    if meta.seed != seed {
        diffs.push(format!("seed: run {} vs now {seed}", meta.seed));
    }
    if let Ok(stored) = RunConfig::load(&out.join(CONFIG_FILE)) {
        diffs.extend(config_differences(&stored, cfg));
    }
    if !diffs.is_empty() {
        bail!("--resume of {} with different settings than the run was started with (the episode budget may grow, nothing else):\n  {}", out.display(), diffs.join("\n  "));
    }
    Ok(())
}

/// Keys a resume may change: the stages' episode budgets and when training stops early, and what does not
/// touch the training streams (when checkpoints fall, the held-out selection).
fn may_change(key: &str) -> bool {
    key.ends_with(".episodes") || ["training.early_stop_", "training.checkpoint_", "training.select_"].iter().any(|p| key.starts_with(p))
}

/// Every leaf key whose value differs between the two configurations, except those a resume may change.
fn config_differences(stored: &RunConfig, now: &RunConfig) -> Vec<String> {
    let (a, b) = (leaves(stored), leaves(now));
    let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    keys.into_iter()
        .filter(|k| !may_change(k))
        .filter_map(|k| {
            let (x, y) = (a.get(k), b.get(k));
            (x != y).then(|| format!("{k}: run {} vs now {}", show(x), show(y)))
        })
        .collect()
}

fn show(v: Option<&String>) -> &str {
    v.map_or("(absent)", String::as_str)
}

fn leaves(cfg: &RunConfig) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    let value = toml::Value::try_from(cfg).expect("config serialises");
    flatten("", &value, &mut out);
    out
}

fn flatten(prefix: &str, v: &toml::Value, out: &mut BTreeMap<String, String>) {
    match v {
        toml::Value::Table(t) => t.iter().for_each(|(k, v)| flatten(&join(prefix, k), v, out)),
        toml::Value::Array(items) if items.iter().all(toml::Value::is_table) => items.iter().enumerate().for_each(|(i, v)| flatten(&format!("{prefix}[{i}]"), v, out)),
        other => {
            out.insert(prefix.to_string(), other.to_string());
        }
    }
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() { key.to_string() } else { format!("{prefix}.{key}") }
}
