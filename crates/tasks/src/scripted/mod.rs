//! The scripted skills, one file each with its parameters, validation and execution: `grasp` and `put`
//! (the paper's "single joint and gripper actions", with our optional extensions), and our `orient`,
//! `recentre` and `realign`; `motion` holds the motions they are made of.
//!
//! Adding a scripted skill: write its file (parameters, `validate`, `run_*`), add its variant to
//! [`ScriptedSkill`] and to the config's `kind` list (`skills::SkillDef`), and say in `protocol` whether the
//! paper's protocol allows it.
pub mod grasp;
pub mod motion;
pub mod orient;
pub mod put;
pub mod realign;
pub mod recentre;

pub use grasp::{run_grasp, GraspSkill};
pub use motion::{turn_hand, HandTurn, MotionGains, GRIPPER};
pub use orient::{fingers_across_turn, run_orient, OrientSkill};
pub use put::{object_placed, pivot_in_grasp, placed_within, put_success, run_put, PutCheck, PutSkill};
pub use realign::{run_realign, RealignSkill};
pub use recentre::{run_recentre, RecentreSkill};

use crate::env::TaskEnv;
use crate::quantities::{Objects, Quantities};
use crate::skills::reach_point;
use skillchain_sim::SimError;

/// How one stage ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StageOutcome {
    pub success: bool,
    /// Control steps used.
    pub steps: usize,
    /// The physics diverged (counted; the stage failed).
    pub unstable: bool,
}

/// A stage the robot runs by script rather than by a learned policy.
#[derive(Debug, Clone, PartialEq)]
pub enum ScriptedSkill {
    Grasp(GraspSkill),
    Orient(OrientSkill),
    Recentre(RecentreSkill),
    Realign(RealignSkill),
    Put(PutSkill),
}

impl ScriptedSkill {
    /// Checks the parameters.
    ///
    /// # Errors
    /// A message naming the offending field.
    pub fn validate(&self) -> Result<(), String> {
        match self {
            ScriptedSkill::Grasp(s) => s.validate(),
            ScriptedSkill::Orient(s) => s.validate(),
            ScriptedSkill::Recentre(s) => s.validate(),
            ScriptedSkill::Realign(s) => s.validate(),
            ScriptedSkill::Put(s) => s.validate(),
        }
    }

    /// Whether the skill fits a scene, judged from one state of it: grasp and put fit every scene, the
    /// orientation needs the stack's two cubes, the recentring its target, the realign the nut.
    pub fn applies_to(&self, q: &Quantities) -> bool {
        match self {
            ScriptedSkill::Grasp(_) | ScriptedSkill::Put(_) => true,
            ScriptedSkill::Orient(_) => matches!(q.objects, Objects::Stack { .. }),
            ScriptedSkill::Recentre(r) => reach_point(r.target, &r.offset, q).is_some(),
            ScriptedSkill::Realign(_) => matches!(q.objects, Objects::Nut { .. }),
        }
    }

    /// Runs the skill from the env's current state; `hook` is called after every control step with the
    /// step's index.
    ///
    /// # Errors
    /// Simulation errors other than instability (which is reported in the outcome).
    pub fn run(&self, env: &mut TaskEnv, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<StageOutcome, SimError> {
        match self {
            ScriptedSkill::Grasp(s) => run_grasp(env, s, hook),
            ScriptedSkill::Orient(s) => run_orient(env, s, hook),
            ScriptedSkill::Recentre(s) => run_recentre(env, s, hook),
            ScriptedSkill::Realign(s) => run_realign(env, s, hook),
            ScriptedSkill::Put(s) => run_put(env, s, hook),
        }
    }
}
