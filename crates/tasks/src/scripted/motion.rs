//! The motions scripted skills are made of: holding the arm (free, one joint, a joint pose), straight
//! lines and rigid turns of the hand tracked by damped least-squares IK under a joint impedance, and
//! joint-space moves; and the checks their parameters share.
use super::StageOutcome;
use crate::env::TaskEnv;
use crate::skills::ok;
use skillchain_sim::{ik, math, JointImpedance, SimError};
use std::f64::consts::PI;

/// Index of the gripper channel in the 8-D action.
pub const GRIPPER: usize = 7;

/// The wrist, joint 7 (0-based index).
pub(crate) const WRIST: usize = 6;

/// What the arm does during a scripted phase (on top of bias compensation).
#[derive(Debug, Clone, Copy)]
pub(crate) enum ArmHold {
    /// Zero torque: the joint damping brakes the arm.
    Free,
    /// One joint (0-based) at a fixed action.
    Joint(usize, f64),
    /// Joint-space PD to a pose: (pose, kp N m/rad, kd N m s/rad), computed once per control step as an
    /// action (what the put's `hold_kp`/`hold_kd` were tuned with); the lowering instead uses the
    /// simulation's per-substep [`JointImpedance`].
    Pose([f64; GRIPPER], f64, f64),
}

/// The 8-D action of one scripted step.
pub(crate) fn hold_action(env: &TaskEnv, arm: ArmHold, gripper: f64) -> [f64; GRIPPER + 1] {
    let mut a = [0.0; GRIPPER + 1];
    a[GRIPPER] = gripper;
    match arm {
        ArmHold::Free => {}
        ArmHold::Joint(j, v) => a[j] = v,
        ArmHold::Pose(q0, kp, kd) => {
            let (q, qd, scale) = (env.sim().arm_q(), env.sim().arm_qd(), &env.config().controller.torque_scale);
            for i in 0..GRIPPER {
                a[i] = ((kp * (q0[i] - q[i]) - kd * qd[i]) / scale[i]).clamp(-1.0, 1.0);
            }
        }
    }
    a
}

/// Runs `arm` with a fixed gripper command for `steps`; `Some(steps run)` if the physics diverged.
pub(crate) fn hold(env: &mut TaskEnv, gripper: f64, arm: ArmHold, steps: usize, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    for t in 0..steps {
        let a = hold_action(env, arm, gripper);
        if !step_or_unstable(env, &a)? {
            return Ok(Some(t0 + t + 1));
        }
        hook(env, t0 + t);
    }
    Ok(None)
}

/// One control step with `action`; false if the physics diverged.
pub fn step_or_unstable(env: &mut TaskEnv, action: &[f64]) -> Result<bool, SimError> {
    match env.step(action) {
        Ok(()) => Ok(true),
        Err(SimError::Unstable { .. }) => Ok(false),
        Err(e) => Err(e),
    }
}

/// Gains of the joint impedance a scripted motion is tracked with, and the gripper command held meanwhile.
#[derive(Debug, Clone, Copy)]
pub struct MotionGains {
    /// Stiffness, N·m/rad.
    pub kp: f64,
    /// Damping, N·m·s/rad.
    pub kd: f64,
    /// Gripper command in [-1, 1] (-1 open, 1 closed).
    pub gripper: f64,
}

/// The grip site follows the straight line from where it is to `delta` away at a constant rate over
/// `steps`, orientation kept (`follow_path`); `Some(steps run)` if the physics diverged.
pub(crate) fn follow_line(env: &mut TaskEnv, delta: [f64; 3], steps: usize, gains: MotionGains, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    let (start, orientation) = (env.sim().grip_pos(), env.sim().grip_mat());
    follow_path(env, steps, gains, t0, hook, &|k| {
        let f = k as f64 / steps as f64;
        (std::array::from_fn(|i| start[i] + f * delta[i]), orientation)
    })
}

/// The grip site follows the pose path `goal(k)` (position, orientation) for k = 1..=steps, one control
/// step each; each step's joint target is one damped least-squares IK step from the current pose to the
/// path's, tracked by the joint impedance of `gains` evaluated every substep with its gripper
/// command; `Some(steps run)` if the physics diverged.
pub(crate) fn follow_path(env: &mut TaskEnv, steps: usize, gains: MotionGains, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize), goal: &dyn Fn(usize) -> ([f64; 3], [f64; 9])) -> Result<Option<usize>, SimError> {
    for t in 0..steps {
        let (goal_pos, goal_mat) = goal(t + 1);
        let (p, rot) = (env.sim().grip_pos(), ik::rotation_error(&goal_mat, &env.sim().grip_mat()));
        let twist = [goal_pos[0] - p[0], goal_pos[1] - p[1], goal_pos[2] - p[2], rot[0], rot[1], rot[2]];
        if !track_twist(env, &twist, gains)? {
            return Ok(Some(t0 + t + 1));
        }
        hook(env, t0 + t);
    }
    Ok(None)
}

/// One control step towards the grip-site `twist` (linear m, rotation vector rad): a damped least-squares
/// IK step gives the joint target, which the joint impedance (`MotionGains`) tracks every substep with the
/// given gripper command; false if the physics diverged.
pub(crate) fn track_twist(env: &mut TaskEnv, twist: &[f64; 6], MotionGains { kp, kd, gripper }: MotionGains) -> Result<bool, SimError> {
    let (q, dq) = (env.sim().arm_q(), ik::dls_step(&env.sim().grip_jacobian(), twist, ik::DAMPING));
    match env.step_impedance(JointImpedance { target: std::array::from_fn(|i| q[i] + dq[i]), kp, kd }, gripper) {
        Ok(()) => Ok(true),
        Err(SimError::Unstable { .. }) => Ok(false),
        Err(e) => Err(e),
    }
}

/// A rigid turn of the hand: by `angle` (rad) about the unit `axis` through `pivot` (world frame).
#[derive(Debug, Clone, Copy)]
pub struct HandTurn {
    pub axis: [f64; 3],
    pub angle: f64,
    pub pivot: [f64; 3],
}

/// The hand turns at a constant rate over `steps` by `turn` (`follow_path`); `Some(steps run)` if the
/// physics diverged.
pub fn turn_hand(env: &mut TaskEnv, turn: &HandTurn, steps: usize, gains: MotionGains, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    let (hand_pos, hand_mat, centre) = (env.sim().grip_pos(), env.sim().grip_mat(), turn.pivot);
    let arm: [f64; 3] = std::array::from_fn(|i| hand_pos[i] - centre[i]);
    follow_path(env, steps, gains, t0, hook, &|k| {
        let rotation = math::axis_angle_mat(&turn.axis, turn.angle * k as f64 / steps as f64);
        let lever = math::mat_vec(&rotation, &arm);
        (std::array::from_fn(|i| centre[i] + lever[i]), math::mat_mul(&rotation, &hand_mat))
    })
}

/// Of a turn of the hand about the vertical by `angle` and the one half a turn the other way (a two-finger
/// gripper is symmetric), `angle` unless it would bring the wrist within `margin` of its limit.
pub(crate) fn wrist_safe_turn(env: &TaskEnv, angle: f64, margin: f64) -> f64 {
    // The wrist's share of a turn about the vertical: its axis's z component (about -1 pointing down).
    let wrist_z = env.sim().grip_jacobian()[5][WRIST];
    let (q7, range) = (env.sim().arm_q()[WRIST], env.sim().handles().arm_range[WRIST]);
    let after = q7 + angle / wrist_z;
    let inside = after > range[0] + margin && after < range[1] - margin;
    if inside || wrist_z.abs() <= f64::EPSILON { angle } else { angle - PI.copysign(angle) }
}

/// The arm moves in joint space from where it is to `target` at a constant rate over `steps`, tracked by
/// the joint impedance (`MotionGains`) with its gripper command; `Some(steps run)` if the physics diverged.
pub(crate) fn move_joints(env: &mut TaskEnv, target: [f64; GRIPPER], steps: usize, MotionGains { kp, kd, gripper }: MotionGains, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    let start = env.sim().arm_q();
    for t in 0..steps {
        let f = (t + 1) as f64 / steps as f64;
        let goal = std::array::from_fn(|i| start[i] + f * (target[i] - start[i]));
        match env.step_impedance(JointImpedance { target: goal, kp, kd }, gripper) {
            Ok(()) => hook(env, t),
            Err(SimError::Unstable { .. }) => return Ok(Some(t + 1)),
            Err(e) => return Err(e),
        }
    }
    Ok(None)
}

/// How a scripted motion of `steps` control steps ended: successful unless the physics diverged after
/// `unstable` steps.
pub(crate) fn motion_outcome(unstable: Option<usize>, steps: usize) -> StageOutcome {
    StageOutcome { success: unstable.is_none(), steps: unstable.unwrap_or(steps), unstable: unstable.is_some() }
}

/// A scripted motion's step count (>= 1) and tracking gains (finite, > 0).
pub(crate) fn motion_ok(steps: usize, kp: f64, kd: f64) -> Result<(), String> {
    ok(steps >= 1, "steps", "must be >= 1")?;
    ok([kp, kd].iter().all(|g| g.is_finite() && *g > 0.0), "kp/kd", "must be finite and > 0")
}

/// The wrist margin of orient and realign, rad, in [0, pi/2).
pub(crate) fn joint_margin_ok(margin: f64) -> Result<(), String> {
    ok(margin.is_finite() && (0.0..PI / 2.0).contains(&margin), "joint_margin", "must be in [0, pi/2)")
}
