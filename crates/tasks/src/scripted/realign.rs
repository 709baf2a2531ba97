//! The scripted realign (our extension): when the hand misses the align criterion, turn it to point down
//! with its pitch and yaw on the nut's.
use super::motion::{joint_margin_ok, move_joints, motion_ok, turn_hand, wrist_safe_turn, HandTurn, MotionGains};
use super::StageOutcome;
use crate::env::TaskEnv;
use crate::quantities::Objects;
use crate::skills::{align_errors_sq, ok};
use serde::{Deserialize, Serialize};
use skillchain_sim::{math, SimError};

/// Scripted realign (our extension; no stage of the paper's chains): when the hand misses the align
/// criterion (Eq. 18: dtheta^2 < `success_pitch_sq`, dphi^2 < `success_yaw_sq`), it turns rigidly about
/// the grip site over `steps` control steps, gripper open, to point straight down with its pitch on the
/// nut's and its yaw on the nut's modulo a half turn (of the two, the one orient would pick for the wrist,
/// `joint_margin`); an aligned hand is left alone. With `home_steps`, the arm first moves in joint space
/// to the reset's nominal pose (`env.init_qpos`, hand pointing down), away from the joint limits a failed
/// align tends to end at. Meant after a learned align that may fail
/// (`continue_on_failure`): the shipped round-nut align ended 12 of 391 episodes with the hand rolled up to
/// 1.5 rad or joints at their limits (`examples/probe_realign`). Succeeds when the align criterion holds at
/// the end. Tracked by damped least-squares IK under the joint impedance `kp`/`kd`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RealignSkill {
    /// Control steps the turn takes (at a constant rate).
    pub steps: usize,
    /// Joint stiffness (N m/rad) and damping (N m s/rad) of the tracking impedance.
    pub kp: f64,
    pub kd: f64,
    /// As orient's: the shorter yaw turn is taken unless it brings the wrist within this margin of its
    /// limit, rad.
    pub joint_margin: f64,
    /// Control steps of the joint-space move to the nominal pose before the turn (default 0: none).
    #[serde(default)]
    pub home_steps: usize,
    /// The align criterion checked before and after (Eq. 18: 0.01 and 0.001 rad^2).
    pub success_pitch_sq: f64,
    pub success_yaw_sq: f64,
}

impl RealignSkill {
    /// # Errors
    /// A message naming the offending field.
    pub fn validate(&self) -> Result<(), String> {
        motion_ok(self.steps, self.kp, self.kd)?;
        joint_margin_ok(self.joint_margin)?;
        ok([self.success_pitch_sq, self.success_yaw_sq].iter().all(|x| x.is_finite() && *x > 0.0), "success_pitch_sq/success_yaw_sq", "must be finite and > 0")
    }
}

/// Scripted realign: unless the align criterion already holds, the hand turns rigidly about the grip site
/// to point straight down with its pitch on the nut's and its yaw on the nut's modulo a half turn
/// (`wrist_safe_turn`). Succeeds when the criterion holds at the end.
///
/// # Errors
/// Simulation errors other than instability; a scene without the nut is `MissingName`.
pub fn run_realign(env: &mut TaskEnv, s: &RealignSkill, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<StageOutcome, SimError> {
    let missing = || SimError::MissingName { kind: "realign target", name: "nut".into() };
    let aligned = |env: &TaskEnv| align_errors_sq(&env.quantities()).map(|[p, y]| p < s.success_pitch_sq && y < s.success_yaw_sq).ok_or_else(missing);
    if aligned(env)? {
        return Ok(StageOutcome { success: true, steps: 0, unstable: false });
    }
    if let Some(steps) = move_joints(env, env.home_qpos(), s.home_steps, MotionGains { kp: s.kp, kd: s.kd, gripper: -1.0 }, hook)? {
        return Ok(StageOutcome { success: false, steps, unstable: true });
    }
    let q = env.quantities();
    let Objects::Nut { nut_rpy, .. } = &q.objects else { return Err(missing()) };
    let yaw = q.ee.rpy[2] + wrist_safe_turn(env, math::wrap_half_turn(nut_rpy[2] - q.ee.rpy[2]), s.joint_margin);
    // The tool frame (the grip site's with y and z flipped, `quantities::end_effector`) at roll 0.
    let tool = math::mat_mul(&math::axis_angle_mat(&[0.0, 0.0, 1.0], yaw), &math::axis_angle_mat(&[0.0, 1.0, 0.0], nut_rpy[1]));
    let goal: [f64; 9] = std::array::from_fn(|k| if k % 3 == 0 { tool[k] } else { -tool[k] });
    let (axis, angle) = math::mat_to_axis_angle(&math::mat_mul(&goal, &math::transpose(&env.sim().grip_mat())));
    let turn = HandTurn { axis, angle, pivot: env.sim().grip_pos() };
    if let Some(steps) = turn_hand(env, &turn, s.steps, MotionGains { kp: s.kp, kd: s.kd, gripper: -1.0 }, s.home_steps, hook)? {
        return Ok(StageOutcome { success: false, steps, unstable: true });
    }
    Ok(StageOutcome { success: aligned(env)?, steps: s.home_steps + s.steps, unstable: false })
}
