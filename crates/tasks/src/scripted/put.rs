//! The scripted put: release the held object and back away on one joint (the paper's), optionally
//! settling, levelling, centring and lowering first (our extension); then the placed-state check.
use super::motion::{follow_line, hold, turn_hand, ArmHold, HandTurn, MotionGains};
use super::StageOutcome;
use crate::env::TaskEnv;
use crate::quantities::{Objects, Quantities};
use crate::skills::ok;
use serde::{Deserialize, Serialize};
use skillchain_sim::{math, SimError};
use std::f64::consts::PI;

/// What a put checks after releasing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PutCheck {
    /// Cube A rests on cube B.
    Stacked,
    /// The nut is down around its peg.
    Seated,
}

/// Scripted put: hold still for `settle_steps`, lower by `lower_distance` over `lower_steps`, open the
/// gripper for `open_steps`, then drive one joint for `retreat_steps` to back away, then check the placed
/// state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PutSkill {
    pub check: PutCheck,
    /// Control steps to hold the arm (zero torque on top of compensation; the joint damping brakes it) with
    /// the gripper still closed before opening (our extension; default 0 = the paper's release at once). A
    /// learned stage hands over on its first step in the success box, often still moving.
    #[serde(default)]
    pub settle_steps: usize,
    /// Joint-space PD gains holding the arm at the pose it has when settling (the hand-over pose) and when
    /// opening (the pose after settling and lowering) begin, N m/rad and N m s/rad (our extension; default
    /// 0 = zero torque, where the arm coasts on and sags).
    #[serde(default)]
    pub hold_kp: f64,
    #[serde(default)]
    pub hold_kd: f64,
    /// After settling and before opening, lower the hand this far straight down with the gripper closed, m
    /// (our extension; default 0 = release where the learned stage handed over). Tracked by damped
    /// least-squares IK under the impedance below, keeping the hand's orientation; the nut puts use it to
    /// bring the hole down over the peg's top before letting go.
    #[serde(default)]
    pub lower_distance: f64,
    /// Before lowering, turn the hand over this many control steps so that the held object comes upright
    /// (the nut's z axis vertical; for cube A its most nearly upright face normal), rotating hand and object
    /// rigidly about the object's centre (our extension; default 0 = no levelling). The learned nut
    /// assemblies carry the nut with the hand tilted up to 0.9 rad, and a tilted square nut jams on its
    /// peg's top; a cube tilted in the grasp topples off cube B. Tracked like the lowering (IK under
    /// `lower_kp`/`lower_kd`).
    #[serde(default)]
    pub level_steps: usize,
    /// Level only an object that has pivoted in the grasp: one tilted more than `level_min_pivot` rad beyond
    /// the hand's own tilt (our extension; absent = level every tilted object). Others are held still for
    /// the levelling's steps instead. The round-nut assembly hands over with hand and nut both tilted
    /// 0.4-0.9 rad; a nut tilted as the hand is seats when lowered as it is, and levelling it fails where
    /// the turn stretches the arm (134 of 171 seated, against 139 without levelling), while a nut pivoted
    /// beyond the hand jams on the peg's rim unless levelled (`examples/probe_assemble`: 24 of the 31
    /// pivoted 0.125 rad or more failed, 8 of the other 140; levelling those pivoted over 0.1 rad, 168 of
    /// 171 seated).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub level_min_pivot: Option<f64>,
    /// After levelling and before lowering, move the hand horizontally over this many control steps by the
    /// held object's offset from where it is placed (cube B's axis, the peg's), so that the object rather
    /// than the grip site is centred over it (our extension; default 0 = no centring). The learned
    /// reach-over and assembly hand over on the grip site's (or nut's) box, and a cube held off-centre in the
    /// grasp can hand over 4 cm beside cube B. Tracked like the lowering.
    #[serde(default)]
    pub centre_steps: usize,
    /// Control steps the lowering takes (the line is followed at a constant rate).
    #[serde(default)]
    pub lower_steps: usize,
    /// Joint stiffness (N m/rad) and damping (N m s/rad) of the impedance that tracks the lowering,
    /// evaluated every physics substep (required > 0 when lowering).
    #[serde(default)]
    pub lower_kp: f64,
    #[serde(default)]
    pub lower_kd: f64,
    /// Steps with gripper action -1 (default 10).
    pub open_steps: usize,
    /// Joint (1-7) moved to back away (default 4, the elbow, whose negative action lifts the hand).
    pub retreat_joint: usize,
    /// Action on that joint while backing away (default -0.5).
    pub retreat_action: f64,
    /// Steps of backing away (default 10).
    pub retreat_steps: usize,
    /// Stacked: largest xy offset of A from B, m (default 0.02); seated: per-axis xy tolerance around the
    /// peg, m (default 0.03, robosuite's on-peg test).
    pub xy_tolerance: f64,
    /// Stacked: |z_A - z_B - (h_A + h_B)| tolerance, m (default 0.005); seated: largest nut height above
    /// the table top, m (default 0.05, robosuite's).
    pub z_tolerance: f64,
}

impl PutSkill {
    /// # Errors
    /// A message naming the offending field.
    pub fn validate(&self) -> Result<(), String> {
        let s = self;
        ok((1..=7).contains(&s.retreat_joint), "retreat_joint", "must be a joint number 1..=7")?;
        ok(s.retreat_action.is_finite() && s.retreat_action.abs() <= 1.0, "retreat_action", "must be in [-1, 1]")?;
        ok([s.hold_kp, s.hold_kd].iter().all(|g| g.is_finite() && *g >= 0.0), "hold_kp/hold_kd", "must be finite and >= 0")?;
        ok(s.lower_distance.is_finite() && s.lower_distance >= 0.0, "lower_distance", "must be finite and >= 0")?;
        let lowers = s.lower_distance > 0.0;
        ok([s.lower_kp, s.lower_kd].iter().all(|g| g.is_finite() && *g >= 0.0), "lower_kp/lower_kd", "must be finite and >= 0")?;
        ok(!lowers || (s.lower_steps >= 1 && s.lower_kp > 0.0), "lower_steps/lower_kp", "must be >= 1 and > 0 when lower_distance > 0")?;
        ok(s.level_min_pivot.is_none_or(|p| p.is_finite() && p.abs() < PI), "level_min_pivot", "must be in (-pi, pi)")?;
        ok(s.level_steps + s.centre_steps == 0 || s.lower_kp > 0.0, "level_steps/centre_steps/lower_kp", "lower_kp must be > 0 when levelling or centring")?;
        ok([s.xy_tolerance, s.z_tolerance].iter().all(|x| x.is_finite() && *x > 0.0), "xy_tolerance/z_tolerance", "must be finite and > 0")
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
    let (table_z, halves) = env.objects().scene().put_reference(env.config());
    put_success(s, &env.quantities(), table_z, halves)
}

/// The placed-state check of a put (after release and retreat).
pub fn put_success(s: &PutSkill, q: &Quantities, table_z: f64, half_sizes: (f64, f64)) -> bool {
    placed_within(s.check, s.xy_tolerance, s.z_tolerance, q, table_z, half_sizes)
}

/// The check of [`put_success`] with explicit tolerances, m: the object released and stacked on the base
/// (plane offset below `xy_tolerance`, height gap below `z_tolerance`) or seated around its peg (per-axis
/// plane offset below `xy_tolerance`, centre below `table_z + z_tolerance`).
pub fn placed_within(check: PutCheck, xy_tolerance: f64, z_tolerance: f64, q: &Quantities, table_z: f64, half_sizes: (f64, f64)) -> bool {
    match (&q.objects, check) {
        (Objects::Stack { block, base }, PutCheck::Stacked) => {
            let xy = (block.pos[0] - base.pos[0]).hypot(block.pos[1] - base.pos[1]);
            let dz = block.pos[2] - base.pos[2] - (half_sizes.0 + half_sizes.1);
            xy < xy_tolerance && dz.abs() < z_tolerance && !q.grasping
        }
        (Objects::Nut { nut, peg_pos, .. }, PutCheck::Seated) => {
            let near = (nut.pos[0] - peg_pos[0]).abs() < xy_tolerance && (nut.pos[1] - peg_pos[1]).abs() < xy_tolerance;
            near && nut.pos[2] < table_z + z_tolerance && !q.grasping
        }
        _ => false,
    }
}

/// The put's levelling: over `level_steps` the hand turns, rigidly with the object it holds, about the
/// object's centre by the rotation that brings its upright axis (`upright_axis`) vertical (`turn_hand`, with the
/// lowering's impedance); `Some(steps run)` if the physics diverged. Does nothing for an object already level;
/// with `level_min_pivot`, holds the arm still (`hold_kp`/`hold_kd`) for those steps instead unless the object
/// is tilted more than that beyond the hand.
fn level(env: &mut TaskEnv, s: &PutSkill, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    let q = env.quantities();
    let Some((object, _)) = q.objects.placed_object() else { return Ok(None) };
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

/// The put's centring: over `centre_steps` the hand moves horizontally by the held object's offset from
/// where it is placed (cube B's axis, the peg's), so that the object rather than the grip site is over
/// it; `Some(steps run)` if the physics diverged.
fn centre(env: &mut TaskEnv, s: &PutSkill, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    let Some((object, target)) = env.quantities().objects.placed_object() else { return Ok(None) };
    follow_line(env, [target[0] - object.pos[0], target[1] - object.pos[1], 0.0], s.centre_steps, MotionGains { kp: s.lower_kp, kd: s.lower_kd, gripper: 1.0 }, t0, hook)
}

/// The put's lowering: the grip site goes `lower_distance` straight down over `lower_steps`
/// (`follow_line`); `Some(steps run)` if the physics diverged.
fn lower(env: &mut TaskEnv, s: &PutSkill, t0: usize, hook: &mut dyn FnMut(&mut TaskEnv, usize)) -> Result<Option<usize>, SimError> {
    follow_line(env, [0.0, 0.0, -s.lower_distance], s.lower_steps, MotionGains { kp: s.lower_kp, kd: s.lower_kd, gripper: 1.0 }, t0, hook)
}

/// How a put holds the arm still: joint PD to its current pose (`hold_kp`/`hold_kd`), or zero torque when
/// both are 0.
fn still_arm(env: &TaskEnv, s: &PutSkill) -> ArmHold {
    if s.hold_kp > 0.0 || s.hold_kd > 0.0 { ArmHold::Pose(env.sim().arm_q(), s.hold_kp, s.hold_kd) } else { ArmHold::Free }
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

/// How far (rad) a held object is tilted beyond the hand: the tilt from vertical of the object's upright
/// axis, whose world z component is `object_up_z`, less that of the grip site's approach axis from straight
/// down (`hand_quat`, w x y z). What the put's `level_min_pivot` compares.
pub fn pivot_in_grasp(object_up_z: f64, hand_quat: &[f64; 4]) -> f64 {
    let tilt = |cosine: f64| cosine.clamp(-1.0, 1.0).acos();
    tilt(object_up_z) - tilt(crate::skills::tool_down_cosine(hand_quat))
}
