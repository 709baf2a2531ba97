//! Subtask chains as data: the ordered stages of each task (paper section 3) with the paper's parameters.
use crate::skills::*;
use crate::task::TaskKind;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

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

/// Table 2, door: K = diag(-0.5, -2, -4); Eq. 12: 7.5e-5 per axis.
const DOOR_REACH_K: [f64; 3] = [-0.5, -2.0, -4.0];
const DOOR_REACH_SUCCESS: [f64; 3] = [7.5e-5, 7.5e-5, 7.5e-5];
/// Table 2, other reaches, and Eq. 11 (assembly): K = diag(-2, -2, -1).
const REACH_K: [f64; 3] = [-2.0, -2.0, -1.0];
/// Eq. 15-17, 19, 20: (1.25e-4, 1.25e-4, 1.75e-4).
const REACH_SUCCESS: [f64; 3] = [1.25e-4, 1.25e-4, 1.75e-4];

/// A learned stage with its episode budget (the paper's, section 5).
fn learned(name: &str, skill: Skill, gripper: GripperMode, episodes: usize) -> StageConfig {
    debug_assert!(skill.is_learned(), "{name} is scripted");
    StageConfig { name: name.into(), skill, gripper, episodes: Some(episodes), continue_on_failure: false, retry: None, horizon: None, terminate_on_success: None }
}

/// A scripted stage (no training budget).
fn scripted(name: &str, skill: Skill, gripper: GripperMode) -> StageConfig {
    debug_assert!(!skill.is_learned(), "{name} is learned");
    StageConfig { name: name.into(), skill, gripper, episodes: None, continue_on_failure: false, retry: None, horizon: None, terminate_on_success: None }
}

fn reach(target: ReachTarget, offset: [f64; 3], k: [f64; 3], success_sq: [f64; 3], require_grasp: bool) -> Skill {
    Skill::Reach(ReachSkill { target, offset, k, success_sq, require_grasp, k_distance: 0.0, k_tilt: 0.0, success_speed: None })
}

fn grasp() -> Skill {
    Skill::Grasp(GraspSkill { close_steps: 10, settle_steps: 0, centre_steps: 0, centre_kp: 0.0, centre_kd: 0.0, lift_steps: 0, lift_distance: 0.0 })
}

fn put(check: PutCheck, xy_tolerance: f64, z_tolerance: f64) -> Skill {
    Skill::Put(PutSkill { check, settle_steps: 0, hold_kp: 0.0, hold_kd: 0.0, lower_distance: 0.0, level_steps: 0, level_min_pivot: None, centre_steps: 0, lower_steps: 0, lower_kp: 0.0, lower_kd: 0.0, open_steps: 10, retreat_joint: 4, retreat_action: -0.5, retreat_steps: 10, xy_tolerance, z_tolerance })
}

/// The default chain of `task`, with the paper's weights, targets and thresholds.
pub fn default_chain(task: TaskKind) -> Vec<StageConfig> {
    use GripperMode::{Closed, Open};
    match task {
        TaskKind::Door => vec![
            // Section 5: door reach 3000 episodes, turn and pull 2000 each.
            learned("reach", reach(ReachTarget::DoorHandle, [0.0; 3], DOOR_REACH_K, DOOR_REACH_SUCCESS, false), Open, 3000),
            scripted("grasp", grasp(), Closed),
            // Table 3 / Eq. 13: handle to 5 pi/12, K_o = -10, (err)^2 < 0.0025.
            learned("turn", Skill::Turn(AngleSkill { angle: DoorAngle::Handle, target: 5.0 * PI / 12.0, k: -10.0, success_sq: 0.0025 }), Closed, 2000),
            // Table 3 / Eq. 14: hinge to pi/6, K_o = -10, (err)^2 < 0.02.
            learned("pull", Skill::Turn(AngleSkill { angle: DoorAngle::Hinge, target: PI / 6.0, k: -10.0, success_sq: 0.02 }), Closed, 2000),
        ],
        TaskKind::Stack => vec![
            // Section 5: both stack reaches 5000 episodes.
            learned("reach", reach(ReachTarget::Block, [0.0; 3], REACH_K, REACH_SUCCESS, false), Open, 5000),
            scripted("grasp", grasp(), Closed),
            // "Over the base block": the held 4 cm cube's centre 5 cm above the 5 cm cube's centre.
            learned("reach-over", reach(ReachTarget::BaseBlock, [0.0, 0.0, 0.05], REACH_K, REACH_SUCCESS, true), Closed, 5000),
            scripted("put", put(PutCheck::Stacked, 0.02, 0.005), Open),
        ],
        TaskKind::NutSquare | TaskKind::NutRound => {
            let symmetry = if task == TaskKind::NutSquare { PI / 2.0 } else { 2.0 * PI };
            vec![
                // "Above the nut handle": 10 cm over it.
                // Section 5: reach-above and align 2000 episodes, reach-handle 6000, assemble 10 000.
                learned("reach-above", reach(ReachTarget::NutHandle, [0.0, 0.0, 0.1], REACH_K, REACH_SUCCESS, false), Open, 2000),
                // Eq. 10 / 18.
                learned("align", Skill::Align(AlignSkill { k_pitch: -1.0, k_yaw: -1.0, success_pitch_sq: 0.01, success_yaw_sq: 0.001 }), Open, 2000),
                learned("reach-handle", reach(ReachTarget::NutHandle, [0.0; 3], REACH_K, REACH_SUCCESS, false), Open, 6000),
                scripted("grasp", grasp(), Closed),
                // Eq. 11 / 20.
                learned("assemble", Skill::Assemble(AssembleSkill { k: REACH_K, success_sq: REACH_SUCCESS, offset: [0.0; 3], k_orientation: 0.0, symmetry, k_distance: 0.0, success_yaw: None, k_tilt: 0.0, success_tilt: None, success_speed: None, clearance: None }), Closed, 10000),
                scripted("put", put(PutCheck::Seated, 0.03, 0.05), Open),
            ]
        }
    }
}
