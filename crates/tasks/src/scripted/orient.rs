//! The scripted finger orientation (our extension): turn the hand about the vertical so that the fingers
//! close square to the line from cube A to cube B.
use super::motion::{joint_margin_ok, motion_ok, motion_outcome, turn_hand, wrist_safe_turn, HandTurn, MotionGains};
use super::StageOutcome;
use crate::env::TaskEnv;
use crate::quantities::{Objects, Quantities};
use serde::{Deserialize, Serialize};
use skillchain_sim::SimError;
use std::f64::consts::PI;

/// Scripted finger orientation (our extension; no stage of the paper's chains): over `steps` control steps
/// the hand turns about the vertical through the grip site, gripper open, until the fingers' closing axis
/// is square to the horizontal line from cube A to cube B (`fingers_across_turn`). With the cubes as close
/// as the placement allows (6.4 cm) a reach that descends with the fingers pointing at B lands a finger on
/// B: with the cubes under 8 cm apart, 9 of 21 shipped reaches failed that started with the fingers within
/// 30 deg of the line, none of 23 that started more than 60 deg from it (`examples/probe_reach`). Tracked
/// by damped least-squares IK under the joint impedance `kp`/`kd`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OrientSkill {
    /// Control steps the turn takes (at a constant rate).
    pub steps: usize,
    /// Joint stiffness (N m/rad) and damping (N m s/rad) of the tracking impedance.
    pub kp: f64,
    pub kd: f64,
    /// Of the two turns (half a turn apart) that square the fingers, the shorter is taken unless it would
    /// bring the wrist (joint 7) within this margin of its limit, rad.
    pub joint_margin: f64,
}

impl OrientSkill {
    /// # Errors
    /// A message naming the offending field.
    pub fn validate(&self) -> Result<(), String> {
        motion_ok(self.steps, self.kp, self.kd)?;
        joint_margin_ok(self.joint_margin)
    }
}

/// Scripted finger orientation: the hand turns about the vertical through the grip site, gripper open, by
/// the turn that squares the fingers to the line from cube A to cube B; of the two such turns the shorter,
/// unless it would bring the wrist within `joint_margin` of its limit. Fails only if the physics diverged.
///
/// # Errors
/// Simulation errors other than instability.
pub fn run_orient(env: &mut TaskEnv, s: &OrientSkill, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<StageOutcome, SimError> {
    let r = env.sim().grip_mat();
    // The fingers close along the grip site's y axis.
    let Some(angle) = fingers_across_turn(&env.quantities(), [r[1], r[4]]) else {
        return Ok(StageOutcome { success: true, steps: 0, unstable: false });
    };
    let angle = wrist_safe_turn(env, angle, s.joint_margin);
    let turn = HandTurn { axis: [0.0, 0.0, 1.0], angle, pivot: env.sim().grip_pos() };
    let unstable = turn_hand(env, &turn, s.steps, MotionGains { kp: s.kp, kd: s.kd, gripper: -1.0 }, 0, hook)?;
    Ok(motion_outcome(unstable, s.steps))
}

/// The turn about the vertical (rad, in (-pi/2, pi/2], positive counter-clockwise seen from above) that
/// brings the fingers' horizontal closing axis `finger_axis` (x, y; any length) square to the line from cube
/// A to cube B; `None` outside the stack. The turn half a turn further squares them too.
pub fn fingers_across_turn(q: &Quantities, finger_axis: [f64; 2]) -> Option<f64> {
    let Objects::Stack { block, base } = &q.objects else { return None };
    let line = (base.pos[1] - block.pos[1]).atan2(base.pos[0] - block.pos[0]);
    let turn = (line + PI / 2.0 - finger_axis[1].atan2(finger_axis[0])).rem_euclid(PI);
    Some(if turn > PI / 2.0 { turn - PI } else { turn })
}
