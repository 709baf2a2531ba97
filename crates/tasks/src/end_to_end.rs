//! The reward of the end-to-end baseline: one policy for the whole task, rewarded with robosuite's staged
//! ("reward_shaping=True") terms restated on our scenes (facts: robosuite v1.4/1.5 source, summarised in
//! the shared robosuite-staged-rewards.md, sections B, D and E), normalised so that success is worth 1 per
//! step. Success is the paper's final criterion of the task: the door's pull (Eq. 15's hinge angle),
//! and for stack and nuts the put's check of the released, placed object.
use crate::quantities::{Objects, Quantities};
use crate::scripted::{placed_within, PutCheck};
use serde::{Deserialize, Serialize};

/// The staged reward of one task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "task", rename_all = "kebab-case", deny_unknown_fields)]
pub enum StagedReward {
    Door(DoorStaged),
    Stack(StackStaged),
    Nut(NutStaged),
}

/// Door (robosuite Door, facts 6-9): before success, reach + latch; at success 1.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DoorStaged {
    /// Weight of the reach term `w (1 - tanh(s d))`, d = grip site to handle (robosuite: 0.25).
    pub reach: f64,
    /// Sharpness `s` of every distance term, 1/m (robosuite: 10).
    pub reach_sharpness: f64,
    /// Weight of the latch term `clip(w |theta_latch / (pi/2)|, -w, w)` (robosuite: 0.25).
    pub latch: f64,
    /// Success: hinge angle target, rad, and squared tolerance, rad^2 (the paper's pull, Eq. 15: pi/6, 0.02).
    pub hinge_target: f64,
    pub hinge_success_sq: f64,
}

impl Default for DoorStaged {
    fn default() -> Self {
        Self { reach: 0.25, reach_sharpness: 10.0, latch: 0.25, hinge_target: std::f64::consts::PI / 6.0, hinge_success_sq: 0.02 }
    }
}

/// Stack (robosuite Stack, facts 16-18): max(reach, lift, stack) / `normaliser`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct StackStaged {
    /// Reach term weight, to cube A's centre (0.25), and sharpness (10 / m).
    pub reach: f64,
    pub reach_sharpness: f64,
    /// Added while cube A is grasped (0.25).
    pub grasp: f64,
    /// Lift reward while cube A's centre is `lift_height` above the table top (1.0, 0.04 m) ...
    pub lift: f64,
    pub lift_height: f64,
    /// ... plus `hover (1 - tanh(h))`, h = cube A to cube B in the plane, m (0.5; no sharpness in robosuite).
    pub hover: f64,
    /// Reward once stacked (2.0) and the divisor of all terms (2.0).
    pub stacked: f64,
    pub normaliser: f64,
    /// Success: the put's check of cube A released on cube B: plane and height-gap tolerances, m (the paper
    /// recipe's put: 0.02, 0.005).
    pub xy_tolerance: f64,
    pub z_tolerance: f64,
}

impl Default for StackStaged {
    fn default() -> Self {
        Self { reach: 0.25, reach_sharpness: 10.0, grasp: 0.25, lift: 1.0, lift_height: 0.04, hover: 0.5, stacked: 2.0, normaliser: 2.0, xy_tolerance: 0.02, z_tolerance: 0.005 }
    }
}

/// Nut assembly (robosuite NutAssemblySquare/Round, facts 22-25): 1 while on the peg, else the max of
/// reach, grasp, lift and hover.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct NutStaged {
    /// Reach to the nut's handle (0.1, sharpness 10 / m).
    pub reach: f64,
    pub reach_sharpness: f64,
    /// While grasped (0.35).
    pub grasp: f64,
    /// Lift while grasped: `grasp + (1 - tanh(s dz)) (lift - grasp)`, dz = height still to go to
    /// `lift_height` above the table top (0.5, s = 15 / m, 0.175 m: robosuite's 0.2 above the table body).
    pub lift: f64,
    pub lift_sharpness: f64,
    pub lift_height: f64,
    /// Hover: `lift term + (1 - tanh(s xy)) (hover - lift)`, xy = nut to peg in the plane (0.7, 10 / m).
    pub hover: f64,
    /// Success, seated and released (the put's check): per-axis plane tolerance and height above the
    /// table top, m (robosuite's on_peg: 0.03 and 0.05).
    pub xy_tolerance: f64,
    pub z_tolerance: f64,
}

impl Default for NutStaged {
    fn default() -> Self {
        Self { reach: 0.1, reach_sharpness: 10.0, grasp: 0.35, lift: 0.5, lift_sharpness: 15.0, lift_height: 0.175, hover: 0.7, xy_tolerance: 0.03, z_tolerance: 0.05 }
    }
}

fn dist(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn plane(a: &[f64; 3], b: &[f64; 3]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// The staged reward and whether the task's final criterion holds; `None` when the scene lacks the objects.
pub fn evaluate(s: &StagedReward, q: &Quantities) -> Option<(f64, bool)> {
    let near = |w: f64, sharp: f64, d: f64| w * (1.0 - (sharp * d).tanh());
    match (s, &q.objects) {
        (StagedReward::Door(d), Objects::Door { handle_pos, hinge, latch, .. }) => {
            if (hinge - d.hinge_target).powi(2) < d.hinge_success_sq {
                return Some((1.0, true));
            }
            let latch_term = (d.latch * (latch / std::f64::consts::FRAC_PI_2).abs()).clamp(-d.latch, d.latch);
            Some((near(d.reach, d.reach_sharpness, dist(&q.ee.pos, handle_pos)) + latch_term, false))
        }
        (StagedReward::Stack(st), Objects::Stack { block, base }) => {
            let [half_a, half_b] = q.scene.half_heights;
            if placed_within(PutCheck::Stacked, st.xy_tolerance, st.z_tolerance, q, q.scene.table_z, (half_a, half_b)) {
                return Some((st.stacked / st.normaliser, true));
            }
            let reach = near(st.reach, st.reach_sharpness, dist(&q.ee.pos, &block.pos)) + if q.grasping { st.grasp } else { 0.0 };
            let lifted = block.pos[2] > q.scene.table_z + st.lift_height;
            let lift = if lifted { st.lift + near(st.hover, 1.0, plane(&block.pos, &base.pos)) } else { 0.0 };
            Some((reach.max(lift) / st.normaliser, false))
        }
        (StagedReward::Nut(n), Objects::Nut { nut, handle_pos, peg_pos, .. }) => {
            if placed_within(PutCheck::Seated, n.xy_tolerance, n.z_tolerance, q, q.scene.table_z, (0.0, 0.0)) {
                return Some((1.0, true));
            }
            let reach = near(n.reach, n.reach_sharpness, dist(&q.ee.pos, handle_pos));
            let grasp = if q.grasping { n.grasp } else { 0.0 };
            let dz = (q.scene.table_z + n.lift_height - nut.pos[2]).max(0.0);
            let lift = if q.grasping { n.grasp + (1.0 - (n.lift_sharpness * dz).tanh()) * (n.lift - n.grasp) } else { 0.0 };
            let hover = lift + (1.0 - (n.reach_sharpness * plane(&nut.pos, peg_pos)).tanh()) * (n.hover - n.lift);
            Some((reach.max(grasp).max(lift).max(hover), false))
        }
        _ => None,
    }
}

/// Checks the weights and tolerances: finite, weights >= 0, sharpness, heights and tolerances > 0.
///
/// # Errors
/// A message naming the offending field.
pub fn validate(s: &StagedReward) -> Result<(), String> {
    let fields: Vec<(&str, f64, bool)> = match s {
        StagedReward::Door(d) => vec![("reach", d.reach, false), ("reach_sharpness", d.reach_sharpness, true), ("latch", d.latch, false), ("hinge_target", d.hinge_target, false), ("hinge_success_sq", d.hinge_success_sq, true)],
        StagedReward::Stack(t) => vec![("reach", t.reach, false), ("reach_sharpness", t.reach_sharpness, true), ("grasp", t.grasp, false), ("lift", t.lift, false), ("lift_height", t.lift_height, true), ("hover", t.hover, false), ("stacked", t.stacked, false), ("normaliser", t.normaliser, true), ("xy_tolerance", t.xy_tolerance, true), ("z_tolerance", t.z_tolerance, true)],
        StagedReward::Nut(n) => vec![("reach", n.reach, false), ("reach_sharpness", n.reach_sharpness, true), ("grasp", n.grasp, false), ("lift", n.lift, false), ("lift_sharpness", n.lift_sharpness, true), ("lift_height", n.lift_height, true), ("hover", n.hover, false), ("xy_tolerance", n.xy_tolerance, true), ("z_tolerance", n.z_tolerance, true)],
    };
    for (name, v, positive) in fields {
        let ok = v.is_finite() && if positive { v > 0.0 } else { v >= 0.0 || name == "hinge_target" };
        if !ok {
            return Err(format!("{name} must be finite and {} (got {v})", if positive { "> 0" } else { ">= 0" }));
        }
    }
    Ok(())
}
