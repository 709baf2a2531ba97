//! Evaluation the paper's way (Tables 4-12): trials x episodes, each stage starting from the state the
//! previous stages produced (deterministic policies + scripted actions), plus the full chain from fresh
//! randomised resets, which the paper does not report.
//!
//! One chain run per episode yields both: stage k's rate in a trial is its successes over the episodes that
//! reached it (so its start states are exactly those produced by successful earlier stages, as in the
//! paper's Remark 1), and the chain's rate is the fraction of episodes in which every stage succeeded (or,
//! for a stage with `continue_on_failure`, failed and handed over: `rollout::passed`; the report counts
//! those per stage). With a stage's `retry`, stage rates count each stage's first run and the chain its
//! last pass; the report counts the returns per stage and the chains they saved per trial.
use crate::config::RunConfig;
use crate::rollout::{passed, run_chain, ChainPolicies, ChainRun, StageLimits};
use crate::store::{load_trained_prefix, StoreError};
use serde::Serialize;
use skillchain_sim::SimError;
use skillchain_tasks::chains::StageConfig;
use skillchain_tasks::protocol::protocol_of;
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::Path;

/// What to evaluate.
#[derive(Debug, Clone)]
pub struct EvalRequest<'a> {
    pub task: TaskKind,
    pub cfg: &'a RunConfig,
    pub policies_dir: &'a Path,
    pub trials: usize,
    pub episodes: usize,
    pub seed: u64,
    /// Learned stages sample their actions instead of acting with the policy's mean (the paper's protocol
    /// and our default is deterministic).
    pub stochastic: bool,
    /// The recipe the policies were trained with, if known (reported as is).
    pub recipe: Option<&'a str>,
    /// Threads sharing the episodes, each with its own scene (0 = one per core). The report does not
    /// depend on it: every episode starts from its own seeded reset. A stochastic evaluation runs on one
    /// thread (its policies' noise streams run on from episode to episode).
    pub threads: usize,
}

/// Success rates of one stage (or the chain) per trial, in [0, 1].
#[derive(Debug, Clone, Serialize)]
pub struct Rates {
    pub trials: Vec<f64>,
    pub mean: f64,
}

/// One stage's evaluation.
#[derive(Debug, Clone, Serialize)]
pub struct StageRates {
    pub name: String,
    pub kind: &'static str,
    /// Trained with SAC (true) or scripted (false).
    pub learned: bool,
    /// False when the directory has no policy for this stage (or an earlier one): it was not run, and the
    /// full chain cannot succeed.
    pub trained: bool,
    pub trials: Vec<f64>,
    pub mean: f64,
    /// Episodes per trial that reached this stage (its sample size).
    pub attempts: Vec<u64>,
    /// Episodes per trial in which this stage failed and the chain went on (`continue_on_failure`).
    pub continued: Vec<u64>,
    /// Times per trial this stage failed and sent the chain back to an earlier stage (`retry`).
    pub retried: Vec<u64>,
    /// The stage's rate over the episodes in which every earlier stage succeeded: the paper's protocol
    /// (Remark 1). The same as `trials`/`mean` unless an earlier stage may fail.
    pub after_successes: Rates,
    /// Where the stage's failed episodes ended (all trials): the median of each hand-over fact
    /// (`skillchain_tasks::diagnose`); absent when it never failed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failures: Option<FailureFacts>,
}

/// The end states of a stage's failed episodes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FailureFacts {
    pub episodes: usize,
    /// Fact name → median over the failed episodes.
    pub median: std::collections::BTreeMap<&'static str, f64>,
}

/// The stage-end facts of every failed first attempt, per stage.
#[derive(Debug, Default)]
struct FailureLog {
    ends: Vec<Vec<Vec<(&'static str, f64)>>>,
}

impl FailureLog {
    fn record(&mut self, stages: &[StageConfig], run: &ChainRun) {
        self.ends.resize(stages.len(), Vec::new());
        for ((k, o), end) in run.first.iter().enumerate().zip(&run.first_end) {
            if !o.success {
                self.ends[k].push(end.clone());
            }
        }
    }

    fn summary(&self, k: usize) -> Option<FailureFacts> {
        let ends = self.ends.get(k).filter(|e| !e.is_empty())?;
        let mut median = std::collections::BTreeMap::new();
        for (i, (name, _)) in ends[0].iter().enumerate() {
            let mut v: Vec<f64> = ends.iter().filter_map(|e| e.get(i).map(|f| f.1)).collect();
            v.sort_by(f64::total_cmp);
            median.insert(*name, v[v.len() / 2]);
        }
        Some(FailureFacts { episodes: ends.len(), median })
    }
}

/// Per-stage, per-trial counts of one evaluation.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Tally {
    /// Episodes that reached the stage, and those in which it succeeded.
    pub attempts: Vec<Vec<u64>>,
    pub successes: Vec<Vec<u64>>,
    /// Failures the chain went on past (`continue_on_failure`).
    pub continued: Vec<Vec<u64>>,
    /// Failures that sent the chain back (`retry`), on every pass.
    pub retried: Vec<Vec<u64>>,
    /// As `attempts`/`successes`, over the episodes in which every earlier stage succeeded.
    pub clean_attempts: Vec<Vec<u64>>,
    pub clean_successes: Vec<Vec<u64>>,
}

impl Tally {
    pub fn new(stages: usize, trials: usize) -> Self {
        let zeros = vec![vec![0u64; trials]; stages];
        Self { attempts: zeros.clone(), successes: zeros.clone(), continued: zeros.clone(), retried: zeros.clone(), clean_attempts: zeros.clone(), clean_successes: zeros }
    }

    /// Counts one episode (from `run_chain` over `stages`) in `trial`: each stage's first outcome, and
    /// the retries a failed stage sent the chain back for.
    pub fn record(&mut self, trial: usize, stages: &[StageConfig], run: &ChainRun) {
        for &k in &run.retried {
            self.retried[k][trial] += 1;
        }
        let mut clean = true;
        for (k, o) in run.first.iter().enumerate() {
            self.attempts[k][trial] += 1;
            self.successes[k][trial] += u64::from(o.success);
            self.continued[k][trial] += u64::from(!o.success && passed(&stages[k], o));
            if clean {
                self.clean_attempts[k][trial] += 1;
                self.clean_successes[k][trial] += u64::from(o.success);
            }
            clean &= o.success;
        }
    }
}

/// The full report (`eval --json` prints it).
#[derive(Debug, Clone, Serialize)]
pub struct EvalReport {
    pub task: String,
    /// The recipe evaluated (`eval --recipe`, or the `recipe.toml` of the policies directory); `None` for a
    /// bare config.
    pub recipe: Option<String>,
    /// "paper" when the chain satisfies the paper's protocol (`skillchain_tasks::protocol`), else "assisted".
    pub protocol: &'static str,
    pub episodes_per_trial: usize,
    pub seed: u64,
    /// Whether the learned stages sampled their actions.
    pub stochastic: bool,
    pub stages: Vec<StageRates>,
    pub chain: Rates,
    /// Episodes per trial whose chain passed only after a failed stage sent it back (`retry`).
    pub saved_by_retry: Vec<u64>,
    /// Episodes cut short by a physics blow-up (counted as failures).
    pub unstable_episodes: u64,
}

/// Evaluation failures.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error(transparent)]
    Sim(#[from] SimError),
}

/// Seed of episode `episode` of trial `trial`: a SplitMix64 hash, disjoint from the training streams.
pub fn eval_seed(master: u64, trial: usize, episode: usize) -> u64 {
    let mut z = master ^ 0xE7A1_5EED_0000_0000 ^ ((trial as u64) << 32) ^ episode as u64;
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Episodes each thread runs between two progress reports.
const EPISODES_PER_THREAD_BATCH: usize = 16;

/// One evaluating thread's scene and its copies of the policies.
struct EvalWorker {
    env: TaskEnv,
    policies: ChainPolicies,
}

fn mean(v: &[f64]) -> f64 {
    if v.is_empty() { 0.0 } else { v.iter().sum::<f64>() / v.len() as f64 }
}

/// Runs the evaluation; `progress` is called after every episode with the number done so far.
///
/// # Errors
/// Missing or corrupt policies, simulation failures.
pub fn evaluate(req: &EvalRequest<'_>, progress: &mut dyn FnMut(usize)) -> Result<EvalReport, EvalError> {
    let stages = req.cfg.chains.of(req.task);
    let (n, policies) = load_trained_prefix(req.policies_dir, req.task, stages, req.seed)?;
    let threads = if req.stochastic { 1 } else { crate::shared_work::worker_count(req.threads, req.trials * req.episodes) };
    let mut workers = Vec::with_capacity(threads);
    for _ in 0..threads {
        workers.push(EvalWorker { env: TaskEnv::new(req.task, req.cfg.env.clone())?, policies: policies.clone() });
    }
    let limits = StageLimits { deterministic: !req.stochastic, ..StageLimits::of(&req.cfg.training) };
    let lanes = crate::shared_work::lanes_for(threads);
    let run = |w: &mut EvalWorker, &(trial, e): &(usize, usize)| {
        w.env.reset(eval_seed(req.seed, trial, e));
        run_chain(&mut w.env, stages, &mut w.policies, n, limits, &mut |_, _, _| {})
    };
    let mut tally = Tally::new(stages.len(), req.trials);
    let mut failures = FailureLog::default();
    let (mut chain, mut saved) = (vec![0u64; req.trials], vec![0u64; req.trials]);
    let mut unstable = 0;
    let episodes: Vec<(usize, usize)> = (0..req.trials).flat_map(|t| (0..req.episodes).map(move |e| (t, e))).collect();
    for batch in episodes.chunks(threads * EPISODES_PER_THREAD_BATCH) {
        for (&(trial, _), run) in batch.iter().zip(crate::shared_work::map_in_order(&lanes, &mut workers, batch, &run)?) {
            tally.record(trial, stages, &run);
            failures.record(stages, &run);
            unstable += u64::from(run.last.last().is_some_and(|o| o.unstable));
            let chain_ok = n == stages.len() && run.passed(stages, n);
            chain[trial] += u64::from(chain_ok);
            saved[trial] += u64::from(chain_ok && !run.retried.is_empty());
        }
        progress(batch.last().map_or(0, |&(t, e)| t * req.episodes + e + 1));
    }
    let rate = |s: u64, a: u64| if a == 0 { 0.0 } else { s as f64 / a as f64 };
    let stage_rates = stages
        .iter()
        .enumerate()
        .map(|(k, s)| {
            let trials: Vec<f64> = (0..req.trials).map(|t| rate(tally.successes[k][t], tally.attempts[k][t])).collect();
            let clean: Vec<f64> = (0..req.trials).map(|t| rate(tally.clean_successes[k][t], tally.clean_attempts[k][t])).collect();
            let after_successes = Rates { mean: mean(&clean), trials: clean };
            let (attempts, continued, retried) = (tally.attempts[k].clone(), tally.continued[k].clone(), tally.retried[k].clone());
            StageRates { name: s.name.clone(), kind: kind_name(s.skill.is_learned()), learned: s.skill.is_learned(), trained: k < n, mean: mean(&trials), trials, attempts, continued, retried, after_successes, failures: failures.summary(k) }
        })
        .collect();
    let chain_trials: Vec<f64> = chain.iter().map(|&c| rate(c, req.episodes as u64)).collect();
    Ok(EvalReport {
        task: req.task.name().into(),
        recipe: req.recipe.map(str::to_string),
        protocol: protocol_of(req.task, stages).name(),
        episodes_per_trial: req.episodes,
        seed: req.seed,
        stochastic: req.stochastic,
        stages: stage_rates,
        chain: Rates { mean: mean(&chain_trials), trials: chain_trials },
        saved_by_retry: saved,
        unstable_episodes: unstable,
    })
}

/// Per-trial counts as "a / b / c".
fn per_trial(counts: &[u64]) -> String {
    counts.iter().map(u64::to_string).collect::<Vec<_>>().join(" / ")
}

/// "learned" or "scripted".
pub fn kind_name(learned: bool) -> &'static str {
    if learned { "learned" } else { "scripted" }
}

impl EvalReport {
    /// A table like the paper's: one row per stage and one for the chain; columns per trial and average.
    pub fn to_table(&self) -> String {
        let trials = self.chain.trials.len();
        let mode = if self.stochastic { ", sampled actions" } else { "" };
        let recipe = self.recipe.as_deref().map_or(String::new(), |r| format!(", recipe {r}"));
        let mut out = format!("{} — {} protocol{recipe} — {} trials x {} episodes (seed {}{mode})\n", self.task, self.protocol, trials, self.episodes_per_trial, self.seed);
        out.push_str(&format!("{:<14}{:<10}", "stage", "kind"));
        for t in 0..trials {
            out.push_str(&format!("{:>10}", format!("Trial {}", t + 1)));
        }
        out.push_str(&format!("{:>10}\n", "Average"));
        let row = |name: &str, kind: &str, trials: &[f64], mean: f64| {
            let mut line = format!("{name:<14}{kind:<10}");
            for v in trials {
                line.push_str(&format!("{:>9.2}%", 100.0 * v));
            }
            line.push_str(&format!("{:>9.2}%\n", 100.0 * mean));
            line
        };
        for s in &self.stages {
            if s.trained && s.attempts.iter().all(|&a| a == 0) {
                out.push_str(&format!("{:<14}{:<10}never reached (every earlier stage failed)\n", s.name, s.kind));
            } else if s.trained {
                out.push_str(&row(&s.name, s.kind, &s.trials, s.mean));
            } else {
                out.push_str(&format!("{:<14}{:<10}not trained (no policy in the directory)\n", s.name, s.kind));
            }
        }
        out.push_str(&row("full chain", "", &self.chain.trials, self.chain.mean));
        for s in self.stages.iter().filter(|s| s.continued.iter().any(|&c| c > 0)) {
            out.push_str(&format!("{}: failures the chain went on past (continue_on_failure), per trial: {}\n", s.name, per_trial(&s.continued)));
        }
        for s in self.stages.iter().filter(|s| s.retried.iter().any(|&c| c > 0)) {
            out.push_str(&format!("{}: failures that sent the chain back (retry), per trial: {}; chains passed after a retry: {}\n", s.name, per_trial(&s.retried), per_trial(&self.saved_by_retry)));
        }
        for s in self.stages.iter().filter(|s| s.trained && s.after_successes.trials != s.trials) {
            let mean = 100.0 * s.after_successes.mean;
            out.push_str(&format!("{}: {mean:.2}% over the episodes in which every earlier stage succeeded (the paper's protocol)\n", s.name));
        }
        out
    }
}
