//! Subtask chains as data: the ordered stages of each task (paper section 3) with the paper's parameters.
use crate::skills::{LearnedSkill, ScriptedSkill};
use crate::skills::*;
use crate::task::TaskKind;
use serde::{Deserialize, Serialize};

/// How a learned stage's gripper channel (action 8) is driven.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GripperMode {
    /// The policy's own output.
    Policy,
    /// Held open (action -1) whatever the policy outputs: approach stages.
    Open,
    /// Held closed (action +1): stages that carry or turn a grasped object.
    Closed,
}

/// One stage of a chain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageConfig {
    /// Stage name used on the CLI, in files and logs (e.g. "reach", "turn").
    pub name: String,
    /// The skill and its reward/success parameters.
    pub skill: Skill,
    /// Gripper channel handling for learned stages (ignored by scripted ones).
    #[serde(default = "default_gripper")]
    pub gripper: GripperMode,
    /// Training budget in episodes for a learned stage; the default is the paper's (section 5: door reach
    /// 3000, turn 2000, pull 2000; stack reaches 5000 each; nut reach-above 2000, align 2000, reach-handle
    /// 6000, assemble 10000). Training stops earlier at the success bar. `None` for scripted stages.
    #[serde(default)]
    pub episodes: Option<usize>,
    /// The chain goes on to the next stage even when this one misses its success criterion (our
    /// extension; default false = the paper's chains, which stop at a failed stage). The stage's own rate is
    /// still reported against the paper's; meant for a learned stage followed by a scripted correction (a
    /// `recentre` to the same point). A physics blow-up still ends the chain.
    #[serde(default, skip_serializing_if = "is_false")]
    pub continue_on_failure: bool,
    /// When this stage fails without a physics blow-up, the chain goes back to an earlier stage and runs on
    /// from there in the state it is in (our extension; default none = the paper's chains). Meant for a
    /// failed grasp or put: the arm returns over the (dropped) object and grasps it again.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub retry: Option<Retry>,
    /// Steps per episode of this learned stage, in training and whenever it runs in a chain (default:
    /// `training.horizon`, the paper's 300). A recipe's per-stage `training.horizon` sets it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub horizon: Option<usize>,
    /// Whether this learned stage ends, and hands over to the next, at the first step its success
    /// criterion holds (default: `training.terminate_on_success`). With `false` it runs its whole horizon
    /// and succeeds if the criterion holds at the end ("get there and stay"). A recipe's per-stage
    /// `training.terminate_on_success` sets it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terminate_on_success: Option<bool>,
}

/// Where a failed stage's chain goes back to, and how often per episode (`StageConfig::retry`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Retry {
    /// The earlier stage the chain goes back to.
    pub from: String,
    /// At most this many returns per episode (>= 1).
    pub times: usize,
    /// Stages between `from` and this one that the passes after a return leave out (they keep the outcome
    /// of their first run, which let the chain on): e.g. a learned reach trained only on the reset's
    /// objects, where a scripted descent that follows it serves a dropped nut better.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub skip: Vec<String>,
}

fn is_false(b: &bool) -> bool {
    !*b
}

fn default_gripper() -> GripperMode {
    GripperMode::Policy
}

/// Table 2, other reaches, and Eq. 11 (assembly): K = diag(-2, -2, -1).
pub(crate) const REACH_K: [f64; 3] = [-2.0, -2.0, -1.0];
/// Eq. 15-17, 19, 20: (1.25e-4, 1.25e-4, 1.75e-4).
pub(crate) const REACH_SUCCESS: [f64; 3] = [1.25e-4, 1.25e-4, 1.75e-4];

/// A learned stage with its episode budget (the paper's, section 5).
pub(crate) fn learned(name: &str, skill: Skill, gripper: GripperMode, episodes: usize) -> StageConfig {
    debug_assert!(skill.is_learned(), "{name} is scripted");
    StageConfig { name: name.into(), skill, gripper, episodes: Some(episodes), continue_on_failure: false, retry: None, horizon: None, terminate_on_success: None }
}

/// A scripted stage (no training budget).
pub(crate) fn scripted(name: &str, skill: Skill, gripper: GripperMode) -> StageConfig {
    debug_assert!(!skill.is_learned(), "{name} is learned");
    StageConfig { name: name.into(), skill, gripper, episodes: None, continue_on_failure: false, retry: None, horizon: None, terminate_on_success: None }
}

pub(crate) fn reach(target: ReachTarget, offset: [f64; 3], k: [f64; 3], success_sq: [f64; 3], require_grasp: bool) -> Skill {
    Skill::Learned(LearnedSkill::Reach(ReachSkill { target, offset, along_handle: 0.0, k, success_sq, require_grasp, k_distance: 0.0, k_tilt: 0.0, success_speed: None, k_held_xy: 0.0, success_held_xy: None, success_base_tilt: None }))
}

pub(crate) fn grasp() -> Skill {
    Skill::Scripted(ScriptedSkill::Grasp(GraspSkill { close_steps: 10, settle_steps: 0, centre_steps: 0, centre_kp: 0.0, centre_kd: 0.0, lift_steps: 0, lift_distance: 0.0 }))
}

pub(crate) fn put(check: PutCheck, xy_tolerance: f64, z_tolerance: f64) -> Skill {
    Skill::Scripted(ScriptedSkill::Put(PutSkill { check, settle_steps: 0, hold_kp: 0.0, hold_kd: 0.0, lower_distance: 0.0, level_steps: 0, level_min_pivot: None, centre_steps: 0, lower_steps: 0, lower_kp: 0.0, lower_kd: 0.0, open_steps: 10, retreat_joint: 4, retreat_action: -0.5, retreat_steps: 10, xy_tolerance, z_tolerance }))
}

/// The default chain of `task`, with the paper's weights, targets and thresholds (each task's module
/// states its own).
pub fn default_chain(task: TaskKind) -> Vec<StageConfig> {
    task.default_chain()
}
