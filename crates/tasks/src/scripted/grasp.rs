//! The scripted grasp: close the gripper where the previous stage handed over (the paper's), optionally
//! settling, centring on the grasp point and lifting (our extension).
use super::motion::{follow_line, hold, ArmHold, MotionGains};
use super::StageOutcome;
use crate::env::TaskEnv;
use crate::skills::ok;
use serde::{Deserialize, Serialize};
use skillchain_sim::SimError;

/// Scripted grasp: hold the arm (zero torque on top of gravity compensation, so the joint damping brakes
/// it) with the gripper still open for `settle_steps`, then close it for `close_steps`; success when both
/// pads touch the object.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GraspSkill {
    /// Control steps with gripper action +1 (default 10 = 0.5 s).
    pub close_steps: usize,
    /// Control steps to hold the arm with the gripper still open before closing (default 0: close at once).
    /// Measured on the door chain: 0 steps 99.09 % grasp success (4 x 500 episodes), 4 steps 97.2 % (400
    /// episodes) — the reach ends while the hand still moves toward the door, and waiting lets the lever
    /// slide past the pads.
    #[serde(default)]
    pub settle_steps: usize,
    /// Before closing, move the grip site straight onto the grasp point (the door handle, cube A's centre,
    /// the nut handle) over this many control steps, gripper open, orientation kept (our extension; default
    /// 0 = close where the reach handed over). A reach succeeds anywhere in its box (Eq. 12: 8.7 mm per axis
    /// for the door), and a door reach that hands over above the lever rather than below it failed 81 of 200
    /// grasps. Tracked by damped least-squares IK under the joint impedance `centre_kp`/`centre_kd`.
    #[serde(default)]
    pub centre_steps: usize,
    /// Joint stiffness (N m/rad) and damping (N m s/rad) of that impedance, which the lift uses too
    /// (required > 0 when centring or lifting).
    #[serde(default)]
    pub centre_kp: f64,
    #[serde(default)]
    pub centre_kd: f64,
    /// After closing, lift the grip site straight up by `lift_distance` (m) over `lift_steps` control steps,
    /// gripper closed, orientation kept; the grasp then succeeds if the pads still touch the object (our
    /// extension; default 0 = no lift, the paper's grasp).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub lift_steps: usize,
    #[serde(default, skip_serializing_if = "is_zero_f64")]
    pub lift_distance: f64,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

fn is_zero_f64(x: &f64) -> bool {
    *x == 0.0
}

impl GraspSkill {
    /// # Errors
    /// A message naming the offending field.
    pub fn validate(&self) -> Result<(), String> {
        let s = self;
        ok(s.close_steps >= 1, "close_steps", "must be >= 1")?;
        ok([s.centre_kp, s.centre_kd].iter().all(|g| g.is_finite() && *g >= 0.0), "centre_kp/centre_kd", "must be finite and >= 0")?;
        ok(s.centre_steps + s.lift_steps == 0 || s.centre_kp > 0.0, "centre_steps/lift_steps/centre_kp", "centre_kp must be > 0 when centring or lifting")?;
        ok(s.lift_distance.is_finite() && s.lift_distance >= 0.0, "lift_distance", "must be finite and >= 0")
    }
}

/// Scripted grasp: close the gripper while holding the arm (optionally centring first and lifting after);
/// success when both pads touch the object.
///
/// # Errors
/// Simulation errors other than instability.
pub fn run_grasp(env: &mut TaskEnv, s: &GraspSkill, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<StageOutcome, SimError> {
    let unstable = |steps| Ok(StageOutcome { success: false, steps, unstable: true });
    if let Some(steps) = hold(env, -1.0, ArmHold::Free, s.settle_steps, 0, hook)? {
        return unstable(steps);
    }
    if s.centre_steps > 0 {
        let (point, p) = (env.quantities().objects.grasp_point(), env.sim().grip_pos());
        let delta = [point[0] - p[0], point[1] - p[1], point[2] - p[2]];
        if let Some(steps) = follow_line(env, delta, s.centre_steps, MotionGains { kp: s.centre_kp, kd: s.centre_kd, gripper: -1.0 }, s.settle_steps, hook)? {
            return unstable(steps);
        }
    }
    let closing = s.settle_steps + s.centre_steps;
    if let Some(steps) = hold(env, 1.0, ArmHold::Free, s.close_steps, closing, hook)? {
        return unstable(steps);
    }
    let lifting = closing + s.close_steps;
    if s.lift_steps > 0 {
        if let Some(steps) = follow_line(env, [0.0, 0.0, s.lift_distance], s.lift_steps, MotionGains { kp: s.centre_kp, kd: s.centre_kd, gripper: 1.0 }, lifting, hook)? {
            return unstable(steps);
        }
    }
    Ok(StageOutcome { success: env.quantities().grasping, steps: lifting + s.lift_steps, unstable: false })
}
