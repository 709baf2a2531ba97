//! The scripted stages run on the simulation: grasp, finger orientation, recentring, realign and put, and
//! the IK + joint impedance motions they are made of (straight lines, rigid turns of the hand, joint-space
//! moves).
use crate::rollout::{step_or_unstable, StageOutcome, GRIPPER};
use skillchain_sim::{ik, math, JointImpedance, SimError};
use skillchain_tasks::objects::ObjectHandles;
use skillchain_tasks::quantities::{Objects, Pose, Quantities};
use skillchain_tasks::skills::{align_errors_sq, fingers_across_turn, put_success, pivot_in_grasp, reach_point, GraspSkill, OrientSkill, PutSkill, RealignSkill, RecentreSkill};
use skillchain_tasks::TaskEnv;
use std::f64::consts::PI;

/// The wrist, joint 7 (0-based index).
const WRIST: usize = 6;

/// What the arm does during a scripted phase (on top of bias compensation).
#[derive(Debug, Clone, Copy)]
enum ArmHold {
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
fn hold_action(env: &TaskEnv, arm: ArmHold, gripper: f64) -> [f64; GRIPPER + 1] {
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
fn hold(env: &mut TaskEnv, gripper: f64, arm: ArmHold, steps: usize, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    for t in 0..steps {
        let a = hold_action(env, arm, gripper);
        if !step_or_unstable(env, &a)? {
            return Ok(Some(t0 + t + 1));
        }
        hook(env, t0 + t);
    }
    Ok(None)
}

/// The put's lowering: the grip site goes `lower_distance` straight down over `lower_steps`
/// (`follow_line`); `Some(steps run)` if the physics diverged.
fn lower(env: &mut TaskEnv, s: &PutSkill, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    follow_line(env, [0.0, 0.0, -s.lower_distance], s.lower_steps, MotionGains { kp: s.lower_kp, kd: s.lower_kd, gripper: 1.0 }, t0, hook)
}

/// The put's centring: over `centre_steps` the hand moves horizontally by the held object's offset from
/// where it is placed (cube B's axis, the peg's), so that the object rather than the grip site is over
/// it; `Some(steps run)` if the physics diverged.
fn centre(env: &mut TaskEnv, s: &PutSkill, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    let Some((object, target)) = placed_object(&env.quantities()) else { return Ok(None) };
    follow_line(env, [target[0] - object.pos[0], target[1] - object.pos[1], 0.0], s.centre_steps, MotionGains { kp: s.lower_kp, kd: s.lower_kd, gripper: 1.0 }, t0, hook)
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
fn follow_line(env: &mut TaskEnv, delta: [f64; 3], steps: usize, gains: MotionGains, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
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
fn follow_path(env: &mut TaskEnv, steps: usize, gains: MotionGains, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize), goal: &dyn Fn(usize) -> ([f64; 3], [f64; 9])) -> Result<Option<usize>, SimError> {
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
fn track_twist(env: &mut TaskEnv, twist: &[f64; 6], MotionGains { kp, kd, gripper }: MotionGains) -> Result<bool, SimError> {
    let (q, dq) = (env.sim().arm_q(), ik::dls_step(&env.sim().grip_jacobian(), twist, ik::DAMPING));
    match env.step_impedance(JointImpedance { target: std::array::from_fn(|i| q[i] + dq[i]), kp, kd }, gripper) {
        Ok(()) => Ok(true),
        Err(SimError::Unstable { .. }) => Ok(false),
        Err(e) => Err(e),
    }
}

/// The put's levelling: over `level_steps` the hand turns, rigidly with the object it holds, about the
/// object's centre by the rotation that brings its upright axis (`upright_axis`) vertical (`turn_hand`, with the
/// lowering's impedance); `Some(steps run)` if the physics diverged. Does nothing for an object already level;
/// with `level_min_pivot`, holds the arm still (`hold_kp`/`hold_kd`) for those steps instead unless the object
/// is tilted more than that beyond the hand.
fn level(env: &mut TaskEnv, s: &PutSkill, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    let q = env.quantities();
    let Some((object, _)) = placed_object(&q) else { return Ok(None) };
    let up = upright_axis(&q.objects, &math::quat_to_mat(&object.quat));
    let axis = [up[1], -up[0], 0.0]; // up x world z
    let (norm, tilt) = (axis[0].hypot(axis[1]), up[2].clamp(-1.0, 1.0).acos());
    if s.level_steps == 0 || norm < 1e-9 {
        return Ok(None);
    }
    if s.level_min_pivot.is_some_and(|min| pivot_in_grasp(up[2], &q.ee.quat) <= min) {
        return hold(env, 1.0, still_arm(env, s), s.level_steps, t0, hook);
    }
    let turn = HandTurn { axis: [axis[0] / norm, axis[1] / norm, 0.0], angle: tilt, pivot: object.pos };
    turn_hand(env, &turn, s.level_steps, MotionGains { kp: s.lower_kp, kd: s.lower_kd, gripper: 1.0 }, t0, hook)
}

/// How a put holds the arm still: joint PD to its current pose (`hold_kp`/`hold_kd`), or zero torque when
/// both are 0.
fn still_arm(env: &TaskEnv, s: &PutSkill) -> ArmHold {
    if s.hold_kp > 0.0 || s.hold_kd > 0.0 { ArmHold::Pose(env.sim().arm_q(), s.hold_kp, s.hold_kd) } else { ArmHold::Free }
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

/// The held object's axis (world frame) that levelling brings vertical: the nut's own z axis; for cube A
/// whichever face normal points most nearly up (a cube sits flat on any face, and one turned in the grasp
/// need not be turned back).
fn upright_axis(objects: &Objects, object_mat: &[f64; 9]) -> [f64; 3] {
    let column = |i: usize| [object_mat[i], object_mat[3 + i], object_mat[6 + i]];
    let Objects::Stack { .. } = objects else { return column(2) };
    let best = (0..3).max_by(|&a, &b| column(a)[2].abs().total_cmp(&column(b)[2].abs())).unwrap_or(2);
    let axis = column(best);
    if axis[2] < 0.0 { axis.map(|v| -v) } else { axis }
}

/// The object a put places (the nut, or cube A) and where it goes (the peg's centre, cube B's); `None`
/// for the door.
fn placed_object(q: &Quantities) -> Option<(Pose, [f64; 3])> {
    match &q.objects {
        Objects::Nut { nut, peg_pos, .. } => Some((nut.clone(), *peg_pos)),
        Objects::Stack { block, base } => Some((block.clone(), base.pos)),
        Objects::Door { .. } => None,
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
        let (point, p) = (grasp_point(&env.quantities()), env.sim().grip_pos());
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

/// Where a grasp closes: the door handle, cube A's centre, the nut handle.
fn grasp_point(q: &Quantities) -> [f64; 3] {
    match &q.objects {
        Objects::Door { handle_pos, .. } | Objects::Nut { handle_pos, .. } => *handle_pos,
        Objects::Stack { block, .. } => block.pos,
    }
}

/// Scripted put: hold still (gripper closed), level the object, centre it over its target, lower straight
/// down, open, back away with one joint, then check the placed state.
///
/// # Errors
/// Simulation errors other than instability.
pub fn run_put(env: &mut TaskEnv, s: &PutSkill, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<StageOutcome, SimError> {
    let total = s.settle_steps + s.level_steps + s.centre_steps + s.lower_steps + s.open_steps + s.retreat_steps;
    let unstable = |steps| Ok(StageOutcome { success: false, steps, unstable: true });
    let still = |env: &TaskEnv| still_arm(env, s);
    if let Some(steps) = hold(env, 1.0, still(env), s.settle_steps, 0, hook)? {
        return unstable(steps);
    }
    if let Some(steps) = level(env, s, s.settle_steps, hook)? {
        return unstable(steps);
    }
    let levelled = s.settle_steps + s.level_steps;
    if let Some(steps) = centre(env, s, levelled, hook)? {
        return unstable(steps);
    }
    let centred = levelled + s.centre_steps;
    if let Some(steps) = lower(env, s, centred, hook)? {
        return unstable(steps);
    }
    let (lowered, opened) = (centred + s.lower_steps, centred + s.lower_steps + s.open_steps);
    let retreat = ArmHold::Joint(s.retreat_joint - 1, s.retreat_action);
    for (gripper, arm, steps, t0) in [(-1.0, still(env), s.open_steps, lowered), (-1.0, retreat, s.retreat_steps, opened)] {
        if let Some(steps) = hold(env, gripper, arm, steps, t0, hook)? {
            return unstable(steps);
        }
    }
    Ok(StageOutcome { success: object_placed(env, s), steps: total, unstable: false })
}

/// The put's check on the current state: the block released and resting on the base (stack), or the nut
/// released and seated around its peg (nuts), within the put's tolerances.
pub fn object_placed(env: &TaskEnv, s: &PutSkill) -> bool {
    let (table_z, halves) = match env.objects() {
        ObjectHandles::Stack(h) => (env.config().stack.table_z, (h.half_a, h.half_b)),
        _ => (env.config().nut.table_z, (0.0, 0.0)),
    };
    put_success(s, &env.quantities(), table_z, halves)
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

/// Of a turn of the hand about the vertical by `angle` and the one half a turn the other way (a two-finger
/// gripper is symmetric), `angle` unless it would bring the wrist within `margin` of its limit.
fn wrist_safe_turn(env: &TaskEnv, angle: f64, margin: f64) -> f64 {
    // The wrist's share of a turn about the vertical: its axis's z component (about -1 pointing down).
    let wrist_z = env.sim().grip_jacobian()[5][WRIST];
    let (q7, range) = (env.sim().arm_q()[WRIST], env.sim().handles().arm_range[WRIST]);
    let after = q7 + angle / wrist_z;
    let inside = after > range[0] + margin && after < range[1] - margin;
    if inside || wrist_z.abs() <= f64::EPSILON { angle } else { angle - PI.copysign(angle) }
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

/// The arm moves in joint space from where it is to `target` at a constant rate over `steps`, tracked by
/// the joint impedance (`MotionGains`) with its gripper command; `Some(steps run)` if the physics diverged.
fn move_joints(env: &mut TaskEnv, target: [f64; GRIPPER], steps: usize, MotionGains { kp, kd, gripper }: MotionGains, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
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

/// How a scripted motion of `steps` control steps ended: successful unless the physics diverged after
/// `unstable` steps.
fn motion_outcome(unstable: Option<usize>, steps: usize) -> StageOutcome {
    StageOutcome { success: unstable.is_none(), steps: unstable.unwrap_or(steps), unstable: unstable.is_some() }
}
