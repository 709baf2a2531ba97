//! A chain stage's skill: learned (trained with SAC under a task-specific reward, `learned`) or scripted
//! (run by script, `scripted`). The two are different types, so a new kind is classified where it is
//! declared. In a config a skill is one table whose `kind` names it (`reach`, `turn`, `align`, `assemble`,
//! `staged`; `grasp`, `orient`, `recentre`, `realign`, `put`).
use crate::quantities::Quantities;
use serde::{Deserialize, Serialize};

pub use crate::end_to_end::StagedReward;
pub use crate::learned::{
    align_errors_sq, energy_reward, reach_point, symmetric_angle, tool_down_cosine, up_axis_cosine, AlignHold, AlignSkill, AngleSkill,
    Approach, AssembleSkill, Clearance, DoorAngle, LearnedSkill, ReachSkill, ReachTarget,
};
pub use crate::scripted::{
    fingers_across_turn, pivot_in_grasp, put_success, GraspSkill, OrientSkill, PutCheck, PutSkill, RealignSkill, RecentreSkill,
    ScriptedSkill,
};

/// One skill of a chain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "SkillDef", into = "SkillDef")]
pub enum Skill {
    Learned(LearnedSkill),
    Scripted(ScriptedSkill),
}

/// A skill as a config file gives it: one table tagged by `kind`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
enum SkillDef {
    Reach(ReachSkill),
    Turn(AngleSkill),
    Align(AlignSkill),
    Assemble(AssembleSkill),
    Staged(StagedReward),
    Grasp(GraspSkill),
    Orient(OrientSkill),
    Recentre(RecentreSkill),
    Realign(RealignSkill),
    Put(PutSkill),
}

impl From<SkillDef> for Skill {
    fn from(d: SkillDef) -> Self {
        use {LearnedSkill as L, ScriptedSkill as S};
        match d {
            SkillDef::Reach(s) => Skill::Learned(L::Reach(s)),
            SkillDef::Turn(s) => Skill::Learned(L::Turn(s)),
            SkillDef::Align(s) => Skill::Learned(L::Align(s)),
            SkillDef::Assemble(s) => Skill::Learned(L::Assemble(s)),
            SkillDef::Staged(s) => Skill::Learned(L::Staged(s)),
            SkillDef::Grasp(s) => Skill::Scripted(S::Grasp(s)),
            SkillDef::Orient(s) => Skill::Scripted(S::Orient(s)),
            SkillDef::Recentre(s) => Skill::Scripted(S::Recentre(s)),
            SkillDef::Realign(s) => Skill::Scripted(S::Realign(s)),
            SkillDef::Put(s) => Skill::Scripted(S::Put(s)),
        }
    }
}

impl From<Skill> for SkillDef {
    fn from(s: Skill) -> Self {
        use {LearnedSkill as L, ScriptedSkill as S};
        match s {
            Skill::Learned(L::Reach(s)) => SkillDef::Reach(s),
            Skill::Learned(L::Turn(s)) => SkillDef::Turn(s),
            Skill::Learned(L::Align(s)) => SkillDef::Align(s),
            Skill::Learned(L::Assemble(s)) => SkillDef::Assemble(s),
            Skill::Learned(L::Staged(s)) => SkillDef::Staged(s),
            Skill::Scripted(S::Grasp(s)) => SkillDef::Grasp(s),
            Skill::Scripted(S::Orient(s)) => SkillDef::Orient(s),
            Skill::Scripted(S::Recentre(s)) => SkillDef::Recentre(s),
            Skill::Scripted(S::Realign(s)) => SkillDef::Realign(s),
            Skill::Scripted(S::Put(s)) => SkillDef::Put(s),
        }
    }
}

impl Skill {
    /// True for skills trained with SAC.
    pub fn is_learned(&self) -> bool {
        matches!(self, Skill::Learned(_))
    }

    /// The skill's `kind` as a config file names it.
    pub fn kind(&self) -> &'static str {
        use {LearnedSkill as L, ScriptedSkill as S};
        match self {
            Skill::Learned(L::Reach(_)) => "reach",
            Skill::Learned(L::Turn(_)) => "turn",
            Skill::Learned(L::Align(_)) => "align",
            Skill::Learned(L::Assemble(_)) => "assemble",
            Skill::Learned(L::Staged(_)) => "staged",
            Skill::Scripted(S::Grasp(_)) => "grasp",
            Skill::Scripted(S::Orient(_)) => "orient",
            Skill::Scripted(S::Recentre(_)) => "recentre",
            Skill::Scripted(S::Realign(_)) => "realign",
            Skill::Scripted(S::Put(_)) => "put",
        }
    }

    /// Whether the skill fits a scene, judged from one state of it: a learned skill needs the objects its
    /// reward reads; see [`ScriptedSkill::applies_to`] for the scripted ones.
    pub fn applies_to(&self, q: &Quantities) -> bool {
        match self {
            Skill::Learned(l) => l.evaluate(q).is_some(),
            Skill::Scripted(s) => s.applies_to(q),
        }
    }

    /// Checks the parameters: reward weights finite and <= 0 (costs), thresholds finite and > 0, step
    /// counts >= 1, joints in 1..=7.
    ///
    /// # Errors
    /// A message naming the offending field.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            Skill::Learned(l) => l.validate(),
            Skill::Scripted(s) => s.validate(),
        }
    }
}

pub(crate) fn ok(cond: bool, field: &str, reason: &str) -> Result<(), String> {
    if cond { Ok(()) } else { Err(format!("{field} {reason}")) }
}

/// Task-specific part of the reward (without r_e) and the success flag of a learned skill; `None` for a
/// scripted skill or a learned one that does not fit the task's objects (a config error caught at load).
pub fn evaluate(skill: &Skill, q: &Quantities) -> Option<(f64, bool)> {
    match skill {
        Skill::Learned(l) => l.evaluate(q),
        Skill::Scripted(_) => None,
    }
}
