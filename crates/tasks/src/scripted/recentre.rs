//! The scripted return over a target (our extension): the grip site moves straight back to an object
//! point plus an offset.
use super::motion::{follow_line, motion_ok, motion_outcome, MotionGains};
use super::StageOutcome;
use crate::env::TaskEnv;
use crate::skills::{ok, reach_point, ReachTarget};
use serde::{Deserialize, Serialize};
use skillchain_sim::SimError;

/// Scripted return over the target (our extension; no stage of the paper's chains): over `steps` control
/// steps the grip site moves along the straight line to `target + offset`, gripper open, orientation kept.
/// The learned nut align turns the hand with no term holding its position (Eq. 10), and handed the
/// reach-handle a grip site more than 15 cm from the point 10 cm over the handle in 201 of 287 episodes
/// (`examples/probe_reach`); this stage puts it back where reach-above left it. Tracked by damped
/// least-squares IK under the joint impedance `kp`/`kd`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecentreSkill {
    /// The point the grip site returns to: this object point plus `offset` (m, world frame).
    pub target: ReachTarget,
    pub offset: [f64; 3],
    /// Control steps the move takes (at a constant rate).
    pub steps: usize,
    /// Joint stiffness (N m/rad) and damping (N m s/rad) of the tracking impedance.
    pub kp: f64,
    pub kd: f64,
}

impl RecentreSkill {
    /// # Errors
    /// A message naming the offending field.
    pub fn validate(&self) -> Result<(), String> {
        motion_ok(self.steps, self.kp, self.kd)?;
        ok(self.offset.iter().all(|x| x.is_finite()), "offset", "must be finite")
    }
}

/// Scripted return over the target: the grip site follows the straight line to `target + offset`, gripper
/// open, orientation kept (`follow_line`). Fails only if the physics diverged.
///
/// # Errors
/// Simulation errors other than instability; a scene without the target is `MissingName`.
pub fn run_recentre(env: &mut TaskEnv, s: &RecentreSkill, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<StageOutcome, SimError> {
    let goal = reach_point(s.target, &s.offset, &env.quantities()).ok_or_else(|| SimError::MissingName { kind: "recentre target", name: format!("{:?}", s.target) })?;
    let p = env.sim().grip_pos();
    let delta = [goal[0] - p[0], goal[1] - p[1], goal[2] - p[2]];
    let unstable = follow_line(env, delta, s.steps, MotionGains { kp: s.kp, kd: s.kd, gripper: -1.0 }, 0, hook)?;
    Ok(motion_outcome(unstable, s.steps))
}
