//! Run directories and policy stores. A run directory holds `config.toml` (resolved), `run.json` (task,
//! seed, git commit, creation time) and one folder per stage with `policy.safetensors`, `train.csv`,
//! `reward.png`, `summary.json` and `checkpoint/`. Any such directory is a valid `--policies` argument;
//! the shipped `policies/<task>/` has the same layout.
use crate::config::{ConfigError, RunConfig};
use crate::rollout::ChainPolicies;
use serde::{Deserialize, Serialize};
use skillchain_rl::{CheckpointError, Policy};
use skillchain_tasks::chains::StageConfig;
use skillchain_tasks::TaskKind;
use std::path::{Path, PathBuf};

/// Written into a run directory whose training failed: `{"stage": …, "error": …}`; removed by the next
/// `train` into it.
pub const FAILED_FILE: &str = "failed.json";
/// File name of a stage's exported policy.
pub const POLICY_FILE: &str = "policy.safetensors";
/// File name of the resolved configuration.
pub const CONFIG_FILE: &str = "config.toml";
/// File name of the run metadata.
pub const RUN_FILE: &str = "run.json";

/// Errors of the run/policy store.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("no trained policy for stage '{stage}' at {path} (train it with `skillchain train {task} --recipe <recipe> --out DIR`, then pass `--policies DIR`)")]
    MissingPolicy { task: String, stage: String, path: PathBuf },
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error("i/o error at {path}: {source}")]
    Io { path: PathBuf, #[source] source: std::io::Error },
    #[error("policy for stage '{stage}' has input or output width {got}, the {task} task needs {expected}")]
    WrongShape { task: String, stage: String, expected: usize, got: usize },
}

/// Metadata recorded in `run.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunMeta {
    pub task: String,
    pub seed: u64,
    pub git_commit: String,
    pub created_unix_s: u64,
}

/// The directory of one stage inside a run directory.
pub fn stage_dir(run_dir: &Path, stage: &str) -> PathBuf {
    run_dir.join(stage)
}

/// Writes `bytes` to `path` atomically (temp file in the same directory, fsync, rename).
///
/// # Errors
/// [`StoreError::Io`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), StoreError> {
    use std::io::Write;
    let io = |source| StoreError::Io { path: path.to_path_buf(), source };
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).map_err(io)?;
    }
    let tmp = path.with_extension(format!("{}.tmp", path.extension().and_then(|e| e.to_str()).unwrap_or("")));
    let mut f = std::fs::File::create(&tmp).map_err(io)?;
    f.write_all(bytes).map_err(io)?;
    f.sync_all().map_err(io)?;
    std::fs::rename(&tmp, path).map_err(io)
}

/// The configuration stored in a run/policy directory, if it has one.
///
/// # Errors
/// An unreadable or invalid stored config.
pub fn stored_config(dir: &Path) -> Result<Option<RunConfig>, StoreError> {
    let path = dir.join(CONFIG_FILE);
    if !path.exists() {
        return Ok(None);
    }
    Ok(Some(RunConfig::load(&path)?))
}

/// The git commit of the working tree, or "unknown".
pub fn git_commit() -> String {
    std::process::Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_else(|| "unknown".into())
}

/// Creates (or reuses) a run directory with the resolved config and metadata.
///
/// # Errors
/// [`StoreError::Io`].
pub fn init_run_dir(dir: &Path, task: TaskKind, seed: u64, cfg: &RunConfig) -> Result<(), StoreError> {
    write_atomic(&dir.join(CONFIG_FILE), cfg.to_toml().as_bytes())?;
    let created_unix_s = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let meta = RunMeta { task: task.name().into(), seed, git_commit: git_commit(), created_unix_s };
    write_atomic(&dir.join(RUN_FILE), serde_json::to_string_pretty(&meta).expect("json").as_bytes())
}

/// Loads the policies of `stages[..end]` (learned stages only) from a run/policy directory.
///
/// # Errors
/// [`StoreError::MissingPolicy`] naming the stage and the command that trains it, corrupt files, or a
/// policy whose observation size does not fit the task.
pub fn load_policies(dir: &Path, task: TaskKind, stages: &[StageConfig], end: usize, seed: u64) -> Result<ChainPolicies, StoreError> {
    let mut out = Vec::with_capacity(end);
    for s in &stages[..end] {
        if !s.skill.is_learned() {
            out.push(None);
            continue;
        }
        let path = stage_dir(dir, &s.name).join(POLICY_FILE);
        if !path.exists() {
            return Err(StoreError::MissingPolicy { task: task.name().into(), stage: s.name.clone(), path });
        }
        let policy = Policy::load(&path, seed)?;
        let acts = [crate::rollout::policy_action_dim(s.gripper), crate::rollout::GRIPPER + 1];
        if !acts.contains(&policy.meta().act_dim) {
            return Err(StoreError::WrongShape { task: task.name().into(), stage: s.name.clone(), expected: acts[0], got: policy.meta().act_dim });
        }
        if policy.meta().obs_dim != task.obs_dim() {
            return Err(StoreError::WrongShape { task: task.name().into(), stage: s.name.clone(), expected: task.obs_dim(), got: policy.meta().obs_dim });
        }
        out.push(Some(policy));
    }
    Ok(out)
}

/// Number of leading stages that can run: scripted ones, and learned ones whose policy file exists in `dir`.
pub fn trained_prefix(dir: &Path, stages: &[StageConfig]) -> usize {
    stages
        .iter()
        .position(|s| s.skill.is_learned() && !stage_dir(dir, &s.name).join(POLICY_FILE).exists())
        .unwrap_or(stages.len())
}

/// Loads the policies of the longest runnable prefix of `stages` (see [`trained_prefix`]), warning about the
/// first untrained stage; returns the prefix length and its policies.
///
/// # Errors
/// As [`load_policies`]; when not even the first stage can run, the error names its missing policy.
pub fn load_trained_prefix(dir: &Path, task: TaskKind, stages: &[StageConfig], seed: u64) -> Result<(usize, ChainPolicies), StoreError> {
    let n = trained_prefix(dir, stages);
    if n == 0 {
        load_policies(dir, task, stages, stages.len(), seed)?;
    }
    if n < stages.len() {
        tracing::warn!(stage = %stages[n].name, dir = %dir.display(), "no policy for this stage: running only the stages before it; the full chain cannot succeed");
    }
    Ok((n, load_policies(dir, task, stages, n, seed)?))
}
