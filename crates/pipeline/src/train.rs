//! Training one learned stage with SAC from its start-state pool: per-episode CSV, moving-average plot,
//! periodic atomic checkpoints (a kill loses at most one interval), resume, early stop at the success bar,
//! and the exported policy.
use crate::config::TrainingConfig;
use crate::curves::{write_csv, read_csv, EpisodeLog, MovingStats};
use crate::plot::plot_stage_curves;
use crate::stage_env::StageEnv;
use crate::selection::Selection;
use crate::start_balance::{balance_history, read_balance_history, BALANCE_FILE};
use crate::store::{stage_dir, write_atomic, StoreError, POLICY_FILE};
use serde::{Deserialize, Serialize};
use skillchain_rl::{Env, Policy, Trainer};
use std::path::Path;
use std::time::Instant;

pub use crate::stage_request::{stage_pool, TrainRequest, TrainStageError};

/// Where a warm-started stage's actor came from, also written as `warm_start.json` in the stage directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WarmStart {
    /// The policies directory given to `train --warm-start`.
    pub from: String,
    /// Environment steps the source stage was trained for (its `summary.json`, including its own warm
    /// start's), if recorded: the stage's total budget is this plus [`StageSummary::env_steps`].
    pub env_steps: Option<u64>,
}

/// File recording a stage's [`WarmStart`].
const WARM_START_FILE: &str = "warm_start.json";

/// Outcome of a stage's training, also written as `summary.json`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StageSummary {
    pub task: String,
    pub stage: String,
    /// The run's master seed (`train --seed`), so that a stage copied into another run keeps its provenance
    /// (absent in older summaries).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    pub episodes: u64,
    pub env_steps: u64,
    pub updates: u64,
    pub wall_s: f64,
    /// Env steps when the moving success rate first reached the early-stop bar.
    pub steps_to_success_bar: Option<u64>,
    /// Moving success rate at the end of training.
    pub final_success_rate: f64,
    pub start_pool_size: usize,
    pub start_pool_attempts: usize,
    pub unstable_episodes: u64,
    /// The actor shipped when `training.select_every_episodes` is on and a selection succeeded at least once
    /// (absent otherwise: the last actor ships).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selected: Option<crate::selection::SelectionRecord>,
    /// The trained actor this stage started from (`train --warm-start`; absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub warm_start: Option<WarmStart>,
    /// Seconds spent writing checkpoints (CSV, checkpoint with its replay segments, policy) since this
    /// process started or resumed the stage (absent in older summaries).
    #[serde(default)]
    pub checkpoint_s: f64,
}

/// Derives the stage's own seed from the master seed (distinct streams per stage).
pub fn stage_seed(master: u64, stage_index: usize) -> u64 {
    master.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(stage_index as u64 + 1)
}

/// Distinguishes the refreshed start pools' seed streams from the first pool's and the held-out states'.
const POOL_REFRESH_SEED: u64 = 0x005E_ED0F_F1E5_4000;

/// The reset stream of the start pool a stage trains from once `episodes` episodes are done: the stage's
/// seed until the first refresh, then one stream per refresh (`refresh_every` 0: never refreshed).
pub fn pool_seed(seed: u64, refresh_every: usize, episodes: usize) -> u64 {
    match episodes.checked_div(refresh_every) {
        None | Some(0) => seed,
        Some(k) => stage_seed(seed ^ POOL_REFRESH_SEED, k),
    }
}

/// Replaces the start pool when `episodes` is a refresh point (`training.start_pool_refresh_episodes`).
fn refresh_pool(req: &TrainRequest<'_>, senv: &mut StageEnv, seed: u64, episodes: usize) -> Result<(), TrainStageError> {
    let t = &req.cfg.training;
    if t.start_pool_refresh_episodes == 0 || episodes == 0 || !episodes.is_multiple_of(t.start_pool_refresh_episodes) {
        return Ok(());
    }
    let (_, pool) = stage_pool(req, t.start_pool_size, pool_seed(seed, t.start_pool_refresh_episodes, episodes))?;
    tracing::info!(episodes, pool = pool.states.len(), attempts = pool.attempts, "start-state pool refreshed");
    senv.set_pool(pool);
    Ok(())
}

fn build_stage_env(req: &TrainRequest<'_>, seed: u64) -> Result<(StageEnv, usize, usize), TrainStageError> {
    let stage = &req.cfg.chains.of(req.task)[req.stage_index];
    let t = &req.cfg.training;
    let (env, pool) = stage_pool(req, t.start_pool_size, seed)?;
    let (size, attempts) = (pool.states.len(), pool.attempts);
    tracing::info!(stage = %stage.name, pool = size, attempts, "start-state pool ready");
    let senv = StageEnv::new(env, stage.clone(), pool, t);
    Ok((senv, size, attempts))
}

/// Trains one learned stage. `progress` sees every finished episode with the moving averages.
///
/// # Errors
/// Missing earlier policies, an unfillable start pool, simulation/SAC/checkpoint failures.
pub fn train_stage(req: &TrainRequest<'_>, progress: &mut dyn FnMut(&EpisodeLog, &MovingStats)) -> Result<StageSummary, TrainStageError> {
    let stages = req.cfg.chains.of(req.task);
    let stage = stages.get(req.stage_index).ok_or_else(|| TrainStageError::NoSuchStage { task: req.task.name().into(), index: req.stage_index })?;
    if !stage.skill.is_learned() {
        return Err(TrainStageError::Scripted(stage.name.clone()));
    }
    let seed = stage_seed(req.seed, req.stage_index);
    let dir = stage_dir(req.run_dir, &stage.name);
    let ckpt = dir.join("checkpoint");
    let csv = dir.join("train.csv");
    if let Some(done) = completed_without_checkpoint(req.resume, &dir, &ckpt) {
        tracing::info!(stage = %stage.name, "finished stage without a checkpoint (e.g. shipped policies): kept as it is");
        return Ok(done);
    }
    let (mut senv, pool_size, pool_attempts) = build_stage_env(req, seed)?;
    // The configuration this stage was trained with (the run's config.toml holds the latest stage's).
    write_atomic(&dir.join(crate::store::CONFIG_FILE), req.cfg.to_toml().as_bytes())?;
    let t = &req.cfg.training;
    let (mut trainer, mut rows) = if req.resume && ckpt.join(skillchain_rl::CHECKPOINT_FILE).exists() {
        let trainer = Trainer::resume(&ckpt, &senv)?;
        let mut rows = read_csv(&csv).unwrap_or_default();
        rows.truncate(trainer.episodes() as usize);
        let refreshed = trainer.episodes() as usize / t.start_pool_refresh_episodes.max(1) * t.start_pool_refresh_episodes;
        refresh_pool(req, &mut senv, seed, refreshed)?;
        restore_balance(&mut senv, &ckpt, trainer.episodes());
        tracing::info!(stage = %stage.name, episodes = trainer.episodes(), "resumed from checkpoint");
        (trainer, rows)
    } else {
        let mut trainer = Trainer::new(req.task.obs_dim(), senv.action_dim(), &req.cfg.sac, seed)?;
        match req.warm_start {
            Some(from) => warm_start(&mut trainer, from, &dir, &stage.name)?,
            // A fresh stage: a record left by an earlier warm-started run in this directory no longer applies.
            None => remove_if_present(&dir.join(WARM_START_FILE))?,
        }
        (trainer, Vec::new())
    };
    let mut selection = Selection::build(req, &dir, seed)?;
    if let Some(sel) = selection.as_mut().filter(|s| s.best.is_none() && (trainer.episodes() > 0 || trainer.is_warm_started())) {
        // A run resumed or warm-started into selection: the actor it starts from is a candidate too.
        sel.consider(&trainer, &dir)?;
    }
    let mut stats = MovingStats::from_rows(&rows, t.early_stop_window);
    let wall_before = rows.last().map_or(0.0, |r| r.wall_s);
    let clock = Instant::now();
    let reached_bar = |rate: f64| t.early_stop_success.is_some_and(|bar| rate >= bar);
    let mut steps_to_bar = rows.iter().find(|r| reached_bar(r.success_rate)).map(|r| r.env_steps);
    let max_steps = req.max_env_steps.unwrap_or(u64::MAX);
    let over_step_budget = |t: &Trainer| t.env_steps() >= max_steps && t.at_episode_boundary();
    let mut saved_at_steps = trainer.env_steps();
    let mut checkpoint_s = 0.0;
    let selected_perfect = |sel: &Option<Selection>| t.select_stop_when_perfect && sel.as_ref().and_then(|s| s.best).is_some_and(|b| b.success_rate >= 1.0);
    while (trainer.episodes() as usize) < req.episodes && !over_step_budget(&trainer) && steps_to_bar.is_none() && !selected_perfect(&selection) {
        let Some(summary) = trainer.step(&mut senv)? else { continue };
        let facts = senv.last_episode;
        stats.push(summary.episode_return, facts.success);
        let log = EpisodeLog::new(&summary, facts, &stats, wall_before + clock.elapsed().as_secs_f64(), senv.last_episode_terms());
        progress(&log, &stats);
        rows.push(log);
        if steps_to_bar.is_none() && stats.full() && reached_bar(stats.success_rate()) {
            steps_to_bar = Some(summary.env_steps);
        }
        let episodes = trainer.episodes() as usize;
        refresh_pool(req, &mut senv, seed, episodes)?;
        if let Some(sel) = selection.as_mut().filter(|_| episodes.is_multiple_of(t.select_every_episodes)) {
            sel.consider(&trainer, &dir)?;
        }
        if checkpoint_due(t, episodes, trainer.env_steps() - saved_at_steps) {
            let clock = Instant::now();
            save_progress(&mut trainer, &senv, &ckpt, &csv, &rows, &dir, &stage.name)?;
            checkpoint_s += clock.elapsed().as_secs_f64();
            saved_at_steps = trainer.env_steps();
        }
    }
    let last_save = Instant::now();
    save_progress(&mut trainer, &senv, &ckpt, &csv, &rows, &dir, &stage.name)?;
    checkpoint_s += last_save.elapsed().as_secs_f64();
    if let Some(sel) = &mut selection {
        // The last actor, unless the loop has just evaluated it (a tie would not replace the best anyway).
        if !(trainer.episodes() as usize).is_multiple_of(t.select_every_episodes) {
            sel.consider(&trainer, &dir)?;
        }
        sel.finish(&dir)?;
    }
    let summary = StageSummary {
        task: req.task.name().into(),
        stage: stage.name.clone(),
        seed: Some(req.seed),
        episodes: trainer.episodes(),
        env_steps: trainer.env_steps(),
        updates: trainer.updates(),
        wall_s: wall_before + clock.elapsed().as_secs_f64(),
        steps_to_success_bar: steps_to_bar,
        final_success_rate: stats.success_rate(),
        start_pool_size: pool_size,
        start_pool_attempts: pool_attempts,
        unstable_episodes: senv.unstable_episodes,
        selected: selection.and_then(|s| s.shipped()),
        warm_start: std::fs::read(dir.join(WARM_START_FILE)).ok().and_then(|b| serde_json::from_slice(&b).ok()),
        checkpoint_s,
    };
    write_atomic(&dir.join("summary.json"), serde_json::to_string_pretty(&summary).expect("json").as_bytes())?;
    Ok(summary)
}

/// Restores the start balancer's failure rates from the checkpoint of `episodes` episodes; without them (a
/// checkpoint written before balancing was on) they restart, with a warning.
fn restore_balance(senv: &mut StageEnv, ckpt: &Path, episodes: u64) {
    if let Some(b) = senv.balancer_mut() {
        if !b.restore(ckpt, episodes) {
            tracing::warn!(episodes, "no start-balance rates saved with this checkpoint: they restart, so the run differs from an uninterrupted one");
        }
    }
}

/// Whether the loop writes a checkpoint after episode `episodes`, `steps_since_save` environment steps after
/// the last one: at every `checkpoint_every_episodes`, once `checkpoint_min_env_steps` have passed.
fn checkpoint_due(t: &TrainingConfig, episodes: usize, steps_since_save: u64) -> bool {
    episodes.is_multiple_of(t.checkpoint_every_episodes) && steps_since_save >= t.checkpoint_min_env_steps
}

/// Copies the actor of stage `stage` under the policies directory `from` into `trainer` and records where it
/// came from in `dir`.
fn warm_start(trainer: &mut Trainer, from: &Path, dir: &Path, stage: &str) -> Result<(), TrainStageError> {
    let source = stage_dir(from, stage);
    let policy = Policy::load(&source.join(POLICY_FILE), 0)?;
    trainer.warm_start(&policy)?;
    let source_summary = std::fs::read(source.join("summary.json")).ok().and_then(|b| serde_json::from_slice::<StageSummary>(&b).ok());
    // A source that was itself warm-started counts the steps of its own source too.
    let env_steps = source_summary.map(|s| s.env_steps + s.warm_start.and_then(|w| w.env_steps).unwrap_or(0));
    let record = WarmStart { from: from.display().to_string(), env_steps };
    tracing::info!(stage, from = %record.from, source_env_steps = ?env_steps, "actor warm-started from a trained policy");
    write_atomic(&dir.join(WARM_START_FILE), serde_json::to_string_pretty(&record).expect("json").as_bytes())?;
    Ok(())
}

fn remove_if_present(path: &Path) -> Result<(), TrainStageError> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(StoreError::Io { path: path.to_path_buf(), source: e }.into()),
        _ => Ok(()),
    }
}

/// When resuming, a stage with a readable `summary.json` and a policy but no checkpoint (a copied or shipped
/// stage) is finished: retraining it from scratch would overwrite its policy and CSV.
fn completed_without_checkpoint(resume: bool, dir: &Path, ckpt: &Path) -> Option<StageSummary> {
    if !resume || ckpt.join(skillchain_rl::CHECKPOINT_FILE).exists() || !dir.join(POLICY_FILE).exists() {
        return None;
    }
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).ok()?).ok()
}

/// Writes the CSV, then the checkpoint, then the policy, each atomically. A kill between any two leaves a CSV
/// with at least the checkpoint's episodes; resume truncates it to them, so the rows and the policy come out
/// as in an uninterrupted run.
fn save_progress(trainer: &mut Trainer, senv: &StageEnv, ckpt: &Path, csv: &Path, rows: &[EpisodeLog], dir: &Path, stage: &str) -> Result<(), TrainStageError> {
    write_csv(csv, rows)?;
    fault_point("csv");
    if let Some(b) = senv.balancer() {
        std::fs::create_dir_all(ckpt).map_err(|source| StoreError::Io { path: ckpt.to_path_buf(), source })?;
        let history = balance_history(read_balance_history(ckpt), b.state(trainer.episodes()));
        write_atomic(&ckpt.join(BALANCE_FILE), serde_json::to_string(&history).expect("json").as_bytes())?;
        fault_point("balance");
    }
    trainer.save_checkpoint(ckpt, true)?;
    fault_point("checkpoint");
    trainer.agent().export_policy(&dir.join(POLICY_FILE))?;
    fault_point("policy");
    if let Err(e) = plot_stage_curves(&dir.join("reward.png"), stage, rows) {
        tracing::warn!(%e, "could not draw the learning curve");
    }
    Ok(())
}

/// Test hook for the kill-point tests: with `SKILLCHAIN_TEST_KILL_AFTER=<point>:<n>` in the environment the
/// process aborts (as a kill -9 would end it) right after the `n`-th write of `point` ("csv", "balance",
/// "checkpoint", "policy"). Unset, this is one failed environment lookup per checkpoint.
fn fault_point(point: &str) {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static SEEN: AtomicUsize = AtomicUsize::new(0);
    let Ok(spec) = std::env::var("SKILLCHAIN_TEST_KILL_AFTER") else { return };
    let Some((at, n)) = spec.split_once(':') else { return };
    if at == point && SEEN.fetch_add(1, Ordering::SeqCst) + 1 == n.parse().unwrap_or(0) {
        std::process::abort();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_checkpoint_waits_for_its_interval_and_for_the_minimum_steps_since_the_last() {
        let every_20 = TrainingConfig { checkpoint_every_episodes: 20, ..TrainingConfig::default() };
        assert!(checkpoint_due(&every_20, 40, 0), "no step minimum: every interval");
        assert!(!checkpoint_due(&every_20, 41, 10_000), "between intervals");
        let at_least_5000 = TrainingConfig { checkpoint_min_env_steps: 5000, ..every_20 };
        assert!(!checkpoint_due(&at_least_5000, 40, 4999), "interval reached, too few steps since the last");
        assert!(checkpoint_due(&at_least_5000, 40, 5000));
        assert!(!checkpoint_due(&at_least_5000, 41, 9000), "enough steps, but between intervals");
    }
}
