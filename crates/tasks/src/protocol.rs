//! The paper's protocol as a check on a chain (Kwon, Kim & Kwon 2024, section 3): the paper's stages in the
//! paper's order, no retries and no going on past a failed stage, and scripted stages that do no more than
//! the paper's "single joint and gripper actions". A recipe that declares `protocol = "paper"` is checked
//! when it is loaded; `eval` labels any chain with the protocol it satisfies.
use crate::chains::{default_chain, StageConfig};
use crate::skills::{LearnedSkill, ScriptedSkill, Skill};
use crate::task::TaskKind;
use serde::{Deserialize, Serialize};

/// Which rules a chain follows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Protocol {
    /// The paper's: its stages only; grasp closes the gripper, put opens it and backs away on one joint.
    Paper,
    /// Our extension: scripted corrections that move the hand toward ground-truth poses, retries.
    Assisted,
    /// The baseline the paper argues against: one learned stage for the whole task (robosuite's staged
    /// reward), from fresh resets.
    EndToEnd,
}

impl Protocol {
    pub fn name(self) -> &'static str {
        match self {
            Protocol::Paper => "paper",
            Protocol::Assisted => "assisted",
            Protocol::EndToEnd => "end-to-end",
        }
    }
}

/// Why a chain breaks a protocol: the first offending stage and the rule it breaks.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("stage '{stage}' breaks it: {reason}")]
pub struct ProtocolViolation {
    pub stage: String,
    pub reason: String,
}

fn violation(stage: &str, reason: impl Into<String>) -> ProtocolViolation {
    ProtocolViolation { stage: stage.into(), reason: reason.into() }
}

/// Checks `stages` against the paper's protocol for `task`.
///
/// # Errors
/// The first stage that is outside the paper's chain (or missing from it), retries or goes on after a
/// failure, or is scripted to do more than gripper commands plus one joint's motion.
pub fn check_paper_protocol(task: TaskKind, stages: &[StageConfig]) -> Result<(), ProtocolViolation> {
    let paper = default_chain(task);
    for (i, s) in stages.iter().enumerate() {
        let Some(expected) = paper.get(i) else {
            return Err(violation(&s.name, format!("the paper's {task} chain has {} stages ({})", paper.len(), names(&paper))));
        };
        if s.name != expected.name || s.skill.kind() != expected.skill.kind() {
            return Err(violation(&s.name, format!("stage {} of the paper's {task} chain is '{}' ({})", i + 1, expected.name, names(&paper))));
        }
        if s.retry.is_some() {
            return Err(violation(&s.name, "retries a failed stage (`retry`)"));
        }
        if s.continue_on_failure {
            return Err(violation(&s.name, "lets the chain go on after a failure (`continue_on_failure`)"));
        }
        scripted_within_paper(&s.skill).map_err(|reason| violation(&s.name, reason))?;
    }
    if let Some(missing) = paper.get(stages.len()) {
        return Err(violation(&missing.name, format!("missing: the paper's {task} chain is {}", names(&paper))));
    }
    Ok(())
}

/// Checks that `stages` are the end-to-end baseline: one learned stage with the staged reward of `task`'s
/// kind, driving the gripper itself, with no retry.
///
/// # Errors
/// The offending stage and what it breaks.
pub fn check_end_to_end(task: TaskKind, stages: &[StageConfig]) -> Result<(), ProtocolViolation> {
    use crate::chains::GripperMode;
    use crate::end_to_end::StagedReward;
    let [s] = stages else {
        let name = stages.get(1).or(stages.first()).map_or("(none)", |s| s.name.as_str());
        return Err(violation(name, format!("the end-to-end baseline is one stage, this chain has {}", stages.len())));
    };
    let fits = match &s.skill {
        Skill::Learned(LearnedSkill::Staged(StagedReward::Door(_))) => task == TaskKind::Door,
        Skill::Learned(LearnedSkill::Staged(StagedReward::Stack(_))) => task == TaskKind::Stack,
        Skill::Learned(LearnedSkill::Staged(StagedReward::Nut(_))) => task.is_nut(),
        _ => return Err(violation(&s.name, "the end-to-end stage must have `kind = \"staged\"`")),
    };
    if !fits {
        return Err(violation(&s.name, format!("its staged reward is not {task}'s")));
    }
    if s.gripper != GripperMode::Policy {
        return Err(violation(&s.name, "the end-to-end policy drives the gripper itself (`gripper = \"policy\"`)"));
    }
    if s.retry.is_some() || s.continue_on_failure {
        return Err(violation(&s.name, "retries or goes on after a failure"));
    }
    Ok(())
}

/// The protocol `stages` satisfy.
pub fn protocol_of(task: TaskKind, stages: &[StageConfig]) -> Protocol {
    if check_paper_protocol(task, stages).is_ok() {
        Protocol::Paper
    } else if check_end_to_end(task, stages).is_ok() {
        Protocol::EndToEnd
    } else {
        Protocol::Assisted
    }
}

fn names(stages: &[StageConfig]) -> String {
    stages.iter().map(|s| s.name.as_str()).collect::<Vec<_>>().join(" -> ")
}

/// A scripted skill may command the gripper, hold the arm with zero torque and drive one joint; any
/// Cartesian or IK motion (toward an object pose or not) and any all-joint pose hold are beyond it. The
/// assembly's Eq. 20 box must be at the peg, so that the learned stage itself does the peg-in-hole.
fn scripted_within_paper(skill: &Skill) -> Result<(), String> {
    let none = |what: &str, active: bool| if active { Err(format!("{what}: IK/Cartesian motion beyond the paper's gripper and one-joint actions")) } else { Ok(()) };
    match skill {
        Skill::Scripted(ScriptedSkill::Grasp(g)) => {
            none("grasp centring (`centre_steps`)", g.centre_steps > 0)?;
            none("grasp lift (`lift_steps`)", g.lift_steps > 0)
        }
        Skill::Scripted(ScriptedSkill::Put(p)) => {
            none("put lowering (`lower_distance`)", p.lower_distance > 0.0)?;
            none("put levelling (`level_steps`)", p.level_steps > 0)?;
            none("put centring (`centre_steps`)", p.centre_steps > 0)?;
            if p.hold_kp > 0.0 || p.hold_kd > 0.0 {
                return Err("put pose hold (`hold_kp`/`hold_kd`): a PD hold of all seven joints, beyond the paper's one-joint retreat".into());
            }
            Ok(())
        }
        Skill::Learned(LearnedSkill::Assemble(a)) if a.offset != [0.0; 3] => Err("assembly target offset (`offset`): Eq. 20's box is at the peg, so that the learned assembly does the peg-in-hole".into()),
        Skill::Scripted(ScriptedSkill::Orient(_)) | Skill::Scripted(ScriptedSkill::Recentre(_)) | Skill::Scripted(ScriptedSkill::Realign(_)) => Err("a scripted hand motion toward object poses".into()),
        _ => Ok(()),
    }
}
