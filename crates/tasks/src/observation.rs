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
use skillchain_sim::math::{wrap_angle, wrap_half_turn};
use std::ops::Range;

/// Named slices of an observation vector.
#[derive(Debug, Clone, Copy)]
pub struct ObsLayout {
    /// (name, length) in order.
    pub fields: &'static [(&'static str, usize)],
}

/// The robot part of every task's observation (32 values).
pub const ROBOT: [(&str, usize); 6] =
    [("p_ee", 3), ("q_ee", 4), ("joint_cos", 7), ("joint_sin", 7), ("joint_vel", 7), ("gripper", 4)];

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

/// Appends `vals` to an observation.
pub(crate) fn push(out: &mut Vec<f32>, vals: &[f64]) {
    out.extend(vals.iter().map(|&v| v as f32));
}

/// Appends the positional difference `a - b`, times `scale`.
pub(crate) fn push_difference(out: &mut Vec<f32>, a: &[f64; 3], b: &[f64; 3], scale: f64) {
    push(out, &[0, 1, 2].map(|i| (a[i] - b[i]) * scale));
}

/// Tool-frame (roll, pitch, yaw) minus the nut's, wrapped: the orientation half of S~_n.
pub fn orientation_difference(ee_rpy: &[f64; 3], nut_rpy: &[f64; 3]) -> [f64; 3] {
    [
        wrap_angle(ee_rpy[0] - nut_rpy[0]),
        wrap_angle(ee_rpy[1] - nut_rpy[1]),
        wrap_half_turn(ee_rpy[2] - nut_rpy[2]),
    ]
}
