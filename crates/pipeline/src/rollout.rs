//! Running stages: a learned policy acting deterministically, or a scripted one (`skillchain_tasks::scripted`); and whole
//! chains stage after stage, each starting from the state the previous one ended in.
use skillchain_rl::Policy;
use skillchain_sim::SimError;
use skillchain_tasks::chains::{GripperMode, StageConfig};
use skillchain_tasks::skills::{evaluate, Skill};
use skillchain_tasks::TaskEnv;

use skillchain_tasks::scripted::motion::step_or_unstable;
pub use skillchain_tasks::scripted::{run_grasp, run_orient, run_put, run_realign, run_recentre, turn_hand, HandTurn, MotionGains, StageOutcome, GRIPPER};

/// How a learned stage runs when chained: its horizon, whether it hands over at success
/// (`training.horizon`, `training.terminate_on_success`), and whether it acts with the policy's mean
/// (deterministic, the default) or samples from it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StageLimits {
    pub horizon: usize,
    pub stop_on_success: bool,
    pub deterministic: bool,
}

impl StageLimits {
    /// The limits a run configuration sets, acting deterministically.
    pub fn of(training: &crate::config::TrainingConfig) -> Self {
        Self { horizon: training.horizon, stop_on_success: training.terminate_on_success, deterministic: true }
    }

    /// These limits as `stage` runs under them: its own `horizon` and `terminate_on_success`, where it
    /// sets them, replace the run's.
    pub fn for_stage(self, stage: &StageConfig) -> Self {
        Self { horizon: stage.horizon.unwrap_or(self.horizon), stop_on_success: stage.terminate_on_success.unwrap_or(self.stop_on_success), ..self }
    }
}

/// Called after every control step with the stage index and the step within the stage (for rendering).
pub type StepHook<'a> = &'a mut dyn FnMut(&mut TaskEnv, usize, usize);

/// Width of a learned stage's policy output: 8 when it drives the gripper, 7 when the stage holds it.
pub fn policy_action_dim(mode: GripperMode) -> usize {
    if mode == GripperMode::Policy { GRIPPER + 1 } else { GRIPPER }
}

/// Applies a learned stage's gripper mode to the policy's gripper output (ignored unless `Policy`).
pub fn gripper_channel(mode: GripperMode, policy_value: f64) -> f64 {
    match mode {
        GripperMode::Policy => policy_value,
        GripperMode::Open => -1.0,
        GripperMode::Closed => 1.0,
    }
}

/// Runs a learned stage for at most `limits.horizon` steps, stopping at success when
/// `limits.stop_on_success`.
///
/// # Errors
/// Simulation errors other than instability (which is reported in the outcome).
pub fn run_learned(
    env: &mut TaskEnv,
    stage: &StageConfig,
    policy: &mut Policy,
    limits: StageLimits,
    hook: &mut dyn FnMut(&mut TaskEnv, usize),
) -> Result<StageOutcome, SimError> {
    let StageLimits { horizon, stop_on_success, deterministic } = limits.for_stage(stage);
    let mut obs = Vec::with_capacity(env.task().obs_dim());
    let mut act = vec![0.0f32; policy.meta().act_dim];
    let mut a = [0.0f64; GRIPPER + 1];
    let mut success = false;
    let mut q = env.quantities();
    for t in 0..horizon {
        env.observe_into(&q, &mut obs);
        policy.act_into(&obs, deterministic, &mut act);
        for (dst, &v) in a.iter_mut().zip(&act) {
            *dst = v as f64;
        }
        let policy_gripper = act.get(GRIPPER).map_or(0.0, |&v| v as f64);
        a[GRIPPER] = gripper_channel(stage.gripper, policy_gripper);
        if !step_or_unstable(env, &a)? {
            return Ok(StageOutcome { success: false, steps: t + 1, unstable: true });
        }
        hook(env, t);
        // Read once per step: for the success check now and for the next observation.
        q = env.quantities();
        success = evaluate(&stage.skill, &q).is_some_and(|(_, s)| s);
        if success && stop_on_success {
            return Ok(StageOutcome { success, steps: t + 1, unstable: false });
        }
    }
    Ok(StageOutcome { success, steps: horizon, unstable: false })
}

/// The trained policies of a chain's learned stages, in chain order (`None` for scripted stages).
pub type ChainPolicies = Vec<Option<Policy>>;

/// Runs one stage of any kind.
///
/// # Errors
/// Simulation errors; a learned stage without a policy is a programming error reported as `MissingName`.
pub fn run_stage(
    env: &mut TaskEnv,
    stage: &StageConfig,
    policy: Option<&mut Policy>,
    limits: StageLimits,
    hook: &mut dyn FnMut(&mut TaskEnv, usize),
) -> Result<StageOutcome, SimError> {
    match (&stage.skill, policy) {
        (Skill::Scripted(scripted), _) => scripted.run(env, hook),
        (Skill::Learned(_), Some(policy)) => run_learned(env, stage, policy, limits, hook),
        (Skill::Learned(_), None) => Err(SimError::MissingName { kind: "policy for stage", name: stage.name.clone() }),
    }
}

/// Whether the chain goes on after `stage` ended with `outcome`: it succeeded, or it may fail
/// (`continue_on_failure`) without the physics having diverged.
pub fn passed(stage: &StageConfig, outcome: &StageOutcome) -> bool {
    outcome.success || (stage.continue_on_failure && !outcome.unstable)
}

/// Whether `outcomes` (from [`run_chain`] over `stages[..end]`) ran all `end` stages and every one passed.
pub fn chain_passed(stages: &[StageConfig], outcomes: &[StageOutcome], end: usize) -> bool {
    outcomes.len() == end && stages.iter().zip(outcomes).all(|(s, o)| passed(s, o))
}

/// One episode of a chain ([`run_chain`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ChainRun {
    /// Each stage's outcome the first time it ran, in chain order: what its own rate counts.
    pub first: Vec<StageOutcome>,
    /// Each stage's outcome the last time it ran (after any retry): whether the chain passed.
    pub last: Vec<StageOutcome>,
    /// The stages whose failure sent the chain back (`StageConfig::retry`), in the order it happened.
    pub retried: Vec<usize>,
    /// Each stage's hand-over facts (`skillchain_tasks::diagnose`) at the end of its first run, read once
    /// per stage.
    pub first_end: Vec<Vec<(&'static str, f64)>>,
}

impl ChainRun {
    /// Whether the run covered all `end` stages and every one passed the last time it ran.
    pub fn passed(&self, stages: &[StageConfig], end: usize) -> bool {
        chain_passed(stages, &self.last, end)
    }
}

/// Runs `stages[..end]` in order from the env's current state, stopping at the first stage that did not
/// pass ([`passed`]), unless it may send the chain back to an earlier stage (`retry`), which then runs on
/// from the state the failed stage left, leaving out the retry's `skip` stages.
///
/// # Errors
/// Simulation errors.
pub fn run_chain(
    env: &mut TaskEnv,
    stages: &[StageConfig],
    policies: &mut ChainPolicies,
    end: usize,
    limits: StageLimits,
    hook: StepHook<'_>,
) -> Result<ChainRun, SimError> {
    let mut run = ChainRun { first: Vec::with_capacity(end), last: Vec::with_capacity(end), retried: Vec::new(), first_end: Vec::with_capacity(end) };
    let mut retries_left: Vec<usize> = stages.iter().map(|s| s.retry.as_ref().map_or(0, |r| r.times)).collect();
    let (mut k, mut skip): (usize, &[String]) = (0, &[]);
    while k < end {
        let stage = &stages[k];
        // A skipped stage keeps its first outcome, which passed: the chain got past it to the retry.
        let out = if skip.contains(&stage.name) { run.first[k] } else { run_stage(env, stage, policies[k].as_mut(), limits, &mut |e: &mut TaskEnv, t| hook(e, k, t))? };
        if run.first.len() == k {
            run.first.push(out);
            run.first_end.push(skillchain_tasks::diagnose::facts(&stage.skill, &env.quantities()));
        }
        run.last.truncate(k);
        run.last.push(out);
        if passed(stage, &out) {
            k += 1;
            continue;
        }
        match retry_target(stages, k) {
            Some((back, skipped)) if !out.unstable && retries_left[k] > 0 => {
                retries_left[k] -= 1;
                run.retried.push(k);
                (k, skip) = (back, skipped);
            }
            _ => break,
        }
    }
    Ok(run)
}

/// Index of the earlier stage a failed `stages[k]` sends the chain back to, and the stages the passes after
/// that leave out, if it has a retry.
fn retry_target(stages: &[StageConfig], k: usize) -> Option<(usize, &[String])> {
    let retry = stages[k].retry.as_ref()?;
    Some((stages[..k].iter().position(|s| s.name == retry.from)?, &retry.skip))
}
