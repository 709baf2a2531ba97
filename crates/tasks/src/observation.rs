//! The paper's observations (Table 1) with a documented, named layout.
//!
//! Robot part (32 values, every task): `p_ee` (3, grip site, world m), `q_ee` (4, grip-site quaternion
//! w,x,y,z), `joint_cos` (7), `joint_sin` (7), `joint_vel` (7, rad/s), `gripper` (4: left and right finger
//! opening in m, then their velocities) — S_ee, Theta_cos, Theta_sin, Theta_vel and S_g of Table 1.
//!
//! Differences follow the paper's definitions: P~_h = P_ee - P_h, P~_d = P_ee - P_d, P~_b = P_ee - P_b,
//! P~_s = P_ee - P_s, P~_o = P_b - P_s, S~_n = S_ee - S_n, P~_nh = P_ee - P_nh, P~_p = P_n - P_p.
//! S~_n (6 values) is the position difference (3) and the orientation difference as (roll, pitch, yaw) of
//! the tool frame minus those of the nut (3; yaw wrapped to [-pi/2, pi/2) because the two-finger gripper is
//! symmetric under a half turn). That gives 32 + 14 = 46 (door), 32 + 19 = 51 (stack), 32 + 25 = 57 (nuts).
use crate::quantities::{Objects, Quantities};
use crate::task::TaskKind;
use skillchain_sim::math::{wrap_angle, wrap_half_turn};
use skillchain_sim::Simulation;
use std::ops::Range;

/// Named slices of an observation vector.
#[derive(Debug, Clone, Copy)]
pub struct ObsLayout {
    /// (name, length) in order.
    pub fields: &'static [(&'static str, usize)],
}

const ROBOT: [(&str, usize); 6] =
    [("p_ee", 3), ("q_ee", 4), ("joint_cos", 7), ("joint_sin", 7), ("joint_vel", 7), ("gripper", 4)];

const DOOR: &[(&str, usize)] = &[
    ROBOT[0], ROBOT[1], ROBOT[2], ROBOT[3], ROBOT[4], ROBOT[5],
    ("p_handle", 3), ("ee_minus_handle", 3), ("p_door", 3), ("ee_minus_door", 3), ("hinge_angle", 1), ("handle_angle", 1),
];
const STACK: &[(&str, usize)] = &[
    ROBOT[0], ROBOT[1], ROBOT[2], ROBOT[3], ROBOT[4], ROBOT[5],
    ("p_block", 3), ("q_block", 4), ("ee_minus_block", 3), ("p_base", 3), ("ee_minus_base", 3), ("block_minus_base", 3),
];
const NUT: &[(&str, usize)] = &[
    ROBOT[0], ROBOT[1], ROBOT[2], ROBOT[3], ROBOT[4], ROBOT[5],
    ("p_nut", 3), ("q_nut", 4), ("ee_minus_nut_pos", 3), ("ee_minus_nut_rpy", 3),
    ("p_nut_handle", 3), ("ee_minus_nut_handle", 3), ("p_peg", 3), ("nut_minus_peg", 3),
];

/// The layout of a task's observation.
pub fn layout(task: TaskKind) -> ObsLayout {
    ObsLayout {
        fields: match task {
            TaskKind::Door => DOOR,
            TaskKind::Stack => STACK,
            TaskKind::NutSquare | TaskKind::NutRound => NUT,
        },
    }
}

impl ObsLayout {
    /// Total length.
    pub fn dim(&self) -> usize {
        self.fields.iter().map(|f| f.1).sum()
    }

    /// The slice of a named field, if present.
    pub fn range(&self, name: &str) -> Option<Range<usize>> {
        let mut start = 0;
        for &(field, len) in self.fields {
            if field == name {
                return Some(start..start + len);
            }
            start += len;
        }
        None
    }
}

/// Writes the observation of the current state into `out` (cleared first), in the layout of `layout()`.
/// Every positional difference is multiplied by `difference_scale` (`env.difference_scale`, 1 = paper).
pub fn write(sim: &Simulation, q: &Quantities, difference_scale: f64, out: &mut Vec<f32>) {
    let sub = |a: &[f64; 3], b: &[f64; 3]| [0, 1, 2].map(|i| (a[i] - b[i]) * difference_scale);
    out.clear();
    let mut put = |vals: &[f64]| out.extend(vals.iter().map(|&v| v as f32));
    let ee = &q.ee;
    put(&ee.pos);
    put(&ee.quat);
    let joints = sim.arm_q();
    put(&joints.map(f64::cos));
    put(&joints.map(f64::sin));
    put(&sim.arm_qd());
    put(&sim.gripper_state());
    match &q.objects {
        Objects::Door { handle_pos, door_pos, hinge, latch } => {
            put(handle_pos);
            put(&sub(&ee.pos, handle_pos));
            put(door_pos);
            put(&sub(&ee.pos, door_pos));
            put(&[*hinge, *latch]);
        }
        Objects::Stack { block, base } => {
            put(&block.pos);
            put(&block.quat);
            put(&sub(&ee.pos, &block.pos));
            put(&base.pos);
            put(&sub(&ee.pos, &base.pos));
            put(&sub(&block.pos, &base.pos));
        }
        Objects::Nut { nut, nut_rpy, handle_pos, peg_pos, .. } => {
            put(&nut.pos);
            put(&nut.quat);
            put(&sub(&ee.pos, &nut.pos));
            put(&orientation_difference(&ee.rpy, nut_rpy));
            put(handle_pos);
            put(&sub(&ee.pos, handle_pos));
            put(peg_pos);
            put(&sub(&nut.pos, peg_pos));
        }
    }
}

/// Tool-frame (roll, pitch, yaw) minus the nut's, wrapped: the orientation half of S~_n.
pub fn orientation_difference(ee_rpy: &[f64; 3], nut_rpy: &[f64; 3]) -> [f64; 3] {
    [
        wrap_angle(ee_rpy[0] - nut_rpy[0]),
        wrap_angle(ee_rpy[1] - nut_rpy[1]),
        wrap_half_turn(ee_rpy[2] - nut_rpy[2]),
    ]
}
