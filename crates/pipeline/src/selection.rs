//! Choosing the policy a stage ships by deterministic evaluation (our extension; off by default). Every
//! `training.select_every_episodes` episodes the actor acts with its mean from a held-out set of start
//! states and the best-scoring actor is kept, as Stable-Baselines3's `EvalCallback` keeps `best_model`:
//! SAC's deterministic success drifts far from its training (sampled) success between checkpoints.
use crate::config::SelectScope;
use crate::rollout::{passed, run_learned, run_stage, ChainPolicies, StageLimits, StageOutcome};
use crate::shared_work::{lanes_for, map_in_order, worker_count};
use crate::store::{load_policies, write_atomic, POLICY_FILE};
use crate::stage_request::{stage_pool, TrainRequest, TrainStageError};
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use skillchain_rl::lanes::Lanes;
use skillchain_rl::{Policy, Trainer};
use skillchain_sim::{SimError, SimState};
use skillchain_tasks::chains::StageConfig;
use skillchain_tasks::TaskEnv;
use std::path::Path;

/// The selected actor, next to the stage's policy while training; it becomes `policy.safetensors` at the end.
pub const BEST_POLICY_FILE: &str = "best_policy.safetensors";
/// The last actor of a selecting run, kept when the best one replaces it as `policy.safetensors`.
pub const FINAL_POLICY_FILE: &str = "final_policy.safetensors";
/// When and how well the selected actor scored.
pub const SELECTION_FILE: &str = "selection.json";
const CANDIDATE_FILE: &str = "candidate_policy.safetensors";
/// Distinguishes the held-out states' seed stream from the training pool's.
const HELD_OUT_SEED: u64 = 0x5E1E_C7ED_0000_0001;

/// The best deterministic evaluation so far.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SelectionRecord {
    pub episode: u64,
    pub env_steps: u64,
    /// Success rate over the held-out start states, acting with the mean.
    pub success_rate: f64,
}

/// One evaluating thread's scene and its copies of the later stages' policies.
pub struct Evaluator {
    pub env: TaskEnv,
    pub follower_policies: ChainPolicies,
}

/// How one held-out episode ended: the stage's own outcome, and whether the stages after it
/// (`training.select_scope`) passed too.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HeldOutEpisode {
    pub stage: StageOutcome,
    pub success: bool,
}

/// Runs `policy` (acting with its mean, `limits`) from every held-out state and then `followers`, the
/// states shared out to the evaluators on `lanes` (`shared_work`). Every episode starts by restoring its
/// state, so the outcomes do not depend on how many evaluators share them.
///
/// # Errors
/// Simulation failures other than instability (an unstable episode counts as a failure).
pub fn held_out_episodes(
    lanes: &Lanes,
    evaluators: &mut [Evaluator],
    states: &[SimState],
    stage: &StageConfig,
    followers: &[StageConfig],
    policy: &Policy,
    limits: StageLimits,
) -> Result<Vec<HeldOutEpisode>, SimError> {
    let mut workers: Vec<(&mut Evaluator, Policy)> = evaluators.iter_mut().map(|e| (e, policy.clone())).collect();
    map_in_order(lanes, &mut workers, states, &|(evaluator, policy), state| evaluator.episode(state, stage, followers, policy, limits))
}

impl Evaluator {
    fn episode(&mut self, state: &SimState, stage: &StageConfig, followers: &[StageConfig], policy: &mut Policy, limits: StageLimits) -> Result<HeldOutEpisode, SimError> {
        self.env.restore(state)?;
        let outcome = run_learned(&mut self.env, stage, policy, limits, &mut |_, _| {})?;
        let mut success = outcome.success;
        for (follower, policy) in followers.iter().zip(&mut self.follower_policies) {
            if !success {
                break;
            }
            let after = run_stage(&mut self.env, follower, policy.as_mut(), limits, &mut |_, _| {})?;
            success = passed(follower, &after);
        }
        Ok(HeldOutEpisode { stage: outcome, success })
    }
}

/// Held-out start states and the running best of one stage's training.
pub struct Selection {
    lanes: Lanes,
    evaluators: Vec<Evaluator>,
    stage: StageConfig,
    /// The stages run after the stage's own success (`training.select_scope`).
    followers: Vec<StageConfig>,
    states: Vec<SimState>,
    limits: StageLimits,
    pub best: Option<SelectionRecord>,
}

impl Selection {
    /// The held-out states of stage `stage_index` (fresh resets for the first stage, else states the earlier
    /// stages hand over), from a seed stream disjoint from the training pool's; `None` when selection is off.
    /// A resumed run continues from the stage's `selection.json`. The later stages' policies (scope
    /// `chain`) come from the run directory.
    ///
    /// # Errors
    /// Missing earlier policies, an unfillable held-out pool, simulation failures.
    pub fn build(req: &TrainRequest<'_>, dir: &Path, seed: u64) -> Result<Option<Self>, TrainStageError> {
        let t = &req.cfg.training;
        if t.select_every_episodes == 0 {
            return Ok(None);
        }
        let seed = seed ^ HELD_OUT_SEED;
        let (mut env, pool) = stage_pool(req, t.select_episodes, seed)?;
        let states = if req.stage_index == 0 {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..t.select_episodes).map(|_| { env.reset(rng.next_u64()); env.snapshot() }).collect()
        } else {
            pool.states
        };
        let best = std::fs::read(dir.join(SELECTION_FILE)).ok().and_then(|b| serde_json::from_slice(&b).ok());
        let (chain, k) = (req.cfg.chains.of(req.task), req.stage_index);
        let followers: Vec<StageConfig> = match t.select_scope {
            SelectScope::Stage => Vec::new(),
            SelectScope::Scripted => chain[k + 1..].iter().take_while(|s| !s.skill.is_learned()).cloned().collect(),
            SelectScope::Chain => chain[k + 1..].to_vec(),
        };
        let follower_policies = load_policies(req.run_dir, req.task, &followers, followers.len(), seed)?;
        let mut evaluators = vec![Evaluator { env, follower_policies }];
        for _ in 1..worker_count(t.select_threads, states.len()) {
            let env = TaskEnv::new(req.task, req.cfg.env.clone())?;
            evaluators.push(Evaluator { env, follower_policies: evaluators[0].follower_policies.clone() });
        }
        Ok(Some(Self { lanes: lanes_for(evaluators.len()), evaluators, stage: chain[k].clone(), followers, states, limits: StageLimits::of(t), best }))
    }

    /// Success rate of `policy` from every held-out state, acting with its mean (and, when configured, with
    /// the stages after it passing too, `rollout::passed`), on `training.select_threads` threads.
    ///
    /// # Errors
    /// Simulation failures other than instability (an unstable episode counts as a failure).
    pub fn success_rate(&mut self, policy: &Policy) -> Result<f64, TrainStageError> {
        let episodes = held_out_episodes(&self.lanes, &mut self.evaluators, &self.states, &self.stage, &self.followers, policy, self.limits)?;
        Ok(episodes.iter().filter(|e| e.success).count() as f64 / self.states.len() as f64)
    }

    /// Evaluates the trainer's current actor and keeps it as `best_policy.safetensors` (with
    /// `selection.json`) when it beats the best so far; returns its success rate.
    ///
    /// # Errors
    /// Export, load or simulation failures.
    pub fn consider(&mut self, trainer: &Trainer, dir: &Path) -> Result<f64, TrainStageError> {
        let candidate = dir.join(CANDIDATE_FILE);
        trainer.agent().export_policy(&candidate)?;
        let rate = self.success_rate(&Policy::load(&candidate, 0)?)?;
        tracing::info!(stage = %self.stage.name, episode = trainer.episodes(), env_steps = trainer.env_steps(), rate, "deterministic evaluation");
        if self.best.is_none_or(|b| rate > b.success_rate) {
            let record = SelectionRecord { episode: trainer.episodes(), env_steps: trainer.env_steps(), success_rate: rate };
            std::fs::rename(&candidate, dir.join(BEST_POLICY_FILE)).map_err(|e| crate::store::StoreError::Io { path: dir.to_path_buf(), source: e })?;
            write_atomic(&dir.join(SELECTION_FILE), serde_json::to_string_pretty(&record).expect("json").as_bytes())?;
            tracing::info!(stage = %self.stage.name, episode = record.episode, rate, "new best deterministic policy");
            self.best = Some(record);
        } else {
            let _ = std::fs::remove_file(&candidate);
        }
        Ok(rate)
    }

    /// The selection that ships: the best one, if any held-out episode ever succeeded. A selection that
    /// scored 0 every time says nothing about which actor is better (its tie would keep the first, barely
    /// trained one), so then the last actor ships.
    pub fn shipped(&self) -> Option<SelectionRecord> {
        self.best.filter(|b| b.success_rate > 0.0)
    }

    /// Makes the selected actor the stage's policy (see [`Selection::shipped`]), keeping the last one as
    /// `final_policy.safetensors`.
    ///
    /// # Errors
    /// File-system failures.
    pub fn finish(&self, dir: &Path) -> Result<(), TrainStageError> {
        let (best, policy) = (dir.join(BEST_POLICY_FILE), dir.join(POLICY_FILE));
        if !best.exists() || self.shipped().is_none() {
            return Ok(());
        }
        let io = |e| crate::store::StoreError::Io { path: dir.to_path_buf(), source: e };
        std::fs::copy(&policy, dir.join(FINAL_POLICY_FILE)).map_err(io)?;
        let bytes = std::fs::read(&best).map_err(io)?;
        write_atomic(&policy, &bytes)?;
        Ok(())
    }
}
