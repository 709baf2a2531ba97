//! The scripted skills: grasp, finger orientation, recentring, realign and put (their parameters,
//! validation and the put's placed-state check). `skillchain-pipeline` runs them on the simulation.
use crate::quantities::{Objects, Quantities};
use crate::skills::{ok, ReachTarget};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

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

/// A scripted motion's step count (>= 1) and tracking gains (finite, > 0).
fn motion_ok(steps: usize, kp: f64, kd: f64) -> Result<(), String> {
    ok(steps >= 1, "steps", "must be >= 1")?;
    ok([kp, kd].iter().all(|g| g.is_finite() && *g > 0.0), "kp/kd", "must be finite and > 0")
}

/// The wrist margin of orient and realign, rad, in [0, pi/2).
fn joint_margin_ok(margin: f64) -> Result<(), String> {
    ok(margin.is_finite() && (0.0..PI / 2.0).contains(&margin), "joint_margin", "must be in [0, pi/2)")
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

impl OrientSkill {
    /// # Errors
    /// A message naming the offending field.
    pub fn validate(&self) -> Result<(), String> {
        motion_ok(self.steps, self.kp, self.kd)?;
        joint_margin_ok(self.joint_margin)
    }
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

/// The turn about the vertical (rad, in (-pi/2, pi/2], positive counter-clockwise seen from above) that
/// brings the fingers' horizontal closing axis `finger_axis` (x, y; any length) square to the line from cube
/// A to cube B; `None` outside the stack. The turn half a turn further squares them too.
pub fn fingers_across_turn(q: &Quantities, finger_axis: [f64; 2]) -> Option<f64> {
    let Objects::Stack { block, base } = &q.objects else { return None };
    let line = (base.pos[1] - block.pos[1]).atan2(base.pos[0] - block.pos[0]);
    let turn = (line + PI / 2.0 - finger_axis[1].atan2(finger_axis[0])).rem_euclid(PI);
    Some(if turn > PI / 2.0 { turn - PI } else { turn })
}

/// How far (rad) a held object is tilted beyond the hand: the tilt from vertical of the object's upright
/// axis, whose world z component is `object_up_z`, less that of the grip site's approach axis from straight
/// down (`hand_quat`, w x y z). What the put's `level_min_pivot` compares.
pub fn pivot_in_grasp(object_up_z: f64, hand_quat: &[f64; 4]) -> f64 {
    let tilt = |cosine: f64| cosine.clamp(-1.0, 1.0).acos();
    tilt(object_up_z) - tilt(crate::skills::tool_down_cosine(hand_quat))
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
