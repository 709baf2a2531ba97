//! The learned skills: the paper's task-specific rewards (Eq. 9-11, Tables 2-3) and success criteria
//! (Eq. 12-20), with our optional shaping terms. Every weight, target and threshold is a config value whose
//! default is the paper's; the doc comment of each names its equation.
use crate::quantities::{Objects, Quantities};
use crate::reward_geometry::{add, base_tilt, below, distance, held_xy, sq_errors, weighted};
pub use crate::reward_geometry::{align_errors_sq, energy_reward, reach_point, symmetric_angle, tool_down_cosine, up_axis_cosine};
pub use crate::assembly_shaping::{Approach, Clearance};
use crate::skills::ok;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// What a reaching skill moves the end effector to (Table 2), plus a configurable offset.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ReachTarget {
    /// P_h, the door handle.
    DoorHandle,
    /// P_b, the target block (cube A).
    Block,
    /// P_s, the base block (cube B); "over" it via the offset.
    BaseBlock,
    /// P_nh, the nut handle; "above" it via the offset.
    NutHandle,
}

/// Which angle a turning/pulling skill drives (Table 3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DoorAngle {
    /// Theta_h, the handle (latch) angle.
    Handle,
    /// Theta_i, the hinge angle.
    Hinge,
}

/// Reaching: r = P_e^T K P_e + r_e with P_e = P_ee - (P_t + offset) (Eq. 9); success when every squared
/// axis error is below its threshold (Eq. 12, 15, 16, 17, 19).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReachSkill {
    pub target: ReachTarget,
    /// Target offset added to the target point, m (e.g. "over the base block", "above the nut handle").
    #[serde(default)]
    pub offset: [f64; 3],
    /// Moves the target this far along the nut's handle, away from the ring, m (our extension; default 0 =
    /// Eq. 19's target, the handle site). The square nut's handle site is 10.25 mm from its ring and a finger
    /// pad is 18 mm wide, so a hand centred on the site has 1.25 mm between pad and ring; one that comes
    /// down a little short lands on the ring and tips the nut.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub along_handle: f64,
    /// Diagonal of K (Table 2): door (-0.5, -2, -4), other reaches (-2, -2, -1).
    pub k: [f64; 3],
    /// Squared-error success thresholds per axis, m^2: door 7.5e-5 each (Eq. 12); others
    /// (1.25e-4, 1.25e-4, 1.75e-4) (Eq. 15-17, 19).
    pub success_sq: [f64; 3],
    /// Success also requires the object to be held (stack reach-over, Eq. 16: "grasped the target block").
    #[serde(default)]
    pub require_grasp: bool,
    /// Weight of an added linear distance term `k_distance * |P_e|` (our extension; default 0 = the paper's
    /// Eq. 9). The quadratic term's slope vanishes at the target (4 cm^-1 smaller at 1 cm than at 25 cm),
    /// the linear one's does not, so the last centimetres into the success box still pay.
    #[serde(default)]
    pub k_distance: f64,
    /// Weight of an added tilt term `k_tilt * (1 - cos tilt)`, tilt = angle between the grip site's approach
    /// axis and straight down (our extension; default 0 = the paper's Eq. 9). The paper's reach rewards
    /// position only; a stack reach that arrives 20-50 deg tilted squeezes the cube against the hand.
    #[serde(default)]
    pub k_tilt: f64,
    /// Success also requires the grip site's speed below this, m/s (our extension; default none = the
    /// paper's Eq. 12-19, position only). A stricter criterion than the paper's: the stage then hands over
    /// with the hand nearly at rest, which a put that only opens the gripper needs (a cube released while
    /// the hand still moves lands beside cube B).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub success_speed: Option<f64>,
    /// Weight of an added cost `k_held_xy * d`, d = horizontal distance from the held object to where it is
    /// placed (cube A's centre to cube B's axis), m (our extension; default 0 = the paper's Eq. 9, which
    /// measures the grip site only). A cube held off-centre in the grasp hands over beside cube B even with
    /// the grip site in Eq. 16's box.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub k_held_xy: f64,
    /// Success also requires that distance below this, m (our extension; default none = Eq. 16, the grip
    /// site only): stricter than the paper's criterion, for a put that only opens the gripper.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub success_held_xy: Option<f64>,
    /// Success also requires the base block (cube B) to rest on a face: the angle between the vertical and
    /// whichever of its axes is nearest it below this, rad (our extension; default none = Eq. 16, which does
    /// not look at cube B). A reach-over that has propped cube B on an edge hands over a base that drops
    /// back as the put opens the gripper and throws cube A off it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub success_base_tilt: Option<f64>,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl ReachSkill {
    /// The point the reach drives the grip site to: the target plus `offset`, moved `along_handle` along the
    /// line from the nut's centre to its handle; `None` where the target (or, with `along_handle`, a nut) is
    /// not in the scene.
    pub fn target_point(&self, q: &Quantities) -> Option<[f64; 3]> {
        let p = reach_point(self.target, &self.offset, q)?;
        if self.along_handle == 0.0 {
            return Some(p);
        }
        let Objects::Nut { nut, handle_pos, .. } = &q.objects else { return None };
        let d = [0, 1, 2].map(|i| handle_pos[i] - nut.pos[i]);
        let n = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        (n > 0.0).then(|| [0, 1, 2].map(|i| p[i] + self.along_handle * d[i] / n))
    }
}

/// Turning/pulling: r = K_o (Theta_o - Theta)^2 + r_e (Table 3); success (Theta_o - Theta)^2 < threshold
/// (Eq. 13: 0.0025 for the handle at 5 pi/12; Eq. 14: 0.02 for the hinge at pi/6).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AngleSkill {
    pub angle: DoorAngle,
    /// Target angle Theta, rad (Table 3: 5 pi/12 turning, pi/6 pulling).
    pub target: f64,
    /// K_o (Table 3: -10).
    pub k: f64,
    /// Success threshold on the squared angle error, rad^2.
    pub success_sq: f64,
}

/// Aligning: r = K_theta dtheta^2 + K_phi dphi^2 + r_e on the pitch and yaw differences between the tool
/// frame and the nut (Eq. 10); success dtheta^2 < 0.01 and dphi^2 < 0.001 (Eq. 18). The yaw difference is
/// taken modulo a half turn (the two-finger gripper is symmetric).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlignSkill {
    /// K_theta (Eq. 10: -1).
    pub k_pitch: f64,
    /// K_phi (Eq. 10: -1).
    pub k_yaw: f64,
    /// Eq. 18: 0.01.
    pub success_pitch_sq: f64,
    /// Eq. 18: 0.001.
    pub success_yaw_sq: f64,
    /// Holding the hand near a point while it turns (our shaping; default none = the paper's Eq. 10 and 18,
    /// orientation only, under which the arm is free to carry the hand away while it turns).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold: Option<AlignHold>,
}

/// The align's hold point: the reward adds `k * |P_ee - (P_nh + offset)|` (linear, m), and, with `radius`
/// set, success also needs that distance below `radius`, so the stage hands over with the hand where the
/// stage before left it (10 cm over the handle: the reach-handle then only comes straight down).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AlignHold {
    /// Weight per metre from the hold point (<= 0).
    pub k: f64,
    /// The hold point's offset from the nut handle, m (the reach-above's: 10 cm up).
    pub offset: [f64; 3],
    /// Success also needs the grip site within this distance of the hold point, m (none: orientation only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius: Option<f64>,
}

impl AlignHold {
    /// The grip site's distance from the hold point, m; `None` outside the nut scenes.
    pub fn distance(&self, q: &Quantities) -> Option<f64> {
        let t = reach_point(ReachTarget::NutHandle, &self.offset, q)?;
        Some(distance(&sq_errors(&q.ee.pos, &t)))
    }
}

/// Assembly: r = P_e^T K P_e + r_e with P_e = P_n - (P_p + offset) (Eq. 11, K = diag(-2, -2, -1));
/// success per axis squared error (Eq. 20: 1.25e-4, 1.25e-4, 1.75e-4). The optional orientation term
/// `k_orientation * dyaw^2` (dyaw = nut yaw relative to the peg, modulo `symmetry`) is our extension for the
/// square nut (paper section 6); its default 0 is the paper's reward.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AssembleSkill {
    pub k: [f64; 3],
    pub success_sq: [f64; 3],
    /// Offset of the target from the peg origin, m (default 0: the nut's centre at the peg body's origin,
    /// 10 cm below the peg's top and 3 cm above the table, which is only reachable with the nut around the
    /// peg; a nut resting flat on the table lies just below the box).
    #[serde(default)]
    pub offset: [f64; 3],
    /// Weight of the squared nut-yaw error (default 0 = paper).
    #[serde(default)]
    pub k_orientation: f64,
    /// Rotational symmetry of the nut's hole, rad (pi/2 square, 2 pi round).
    #[serde(default = "default_symmetry")]
    pub symmetry: f64,
    /// Weight of an added linear distance term `k_distance * |P_e|` (our extension, as on the reaches;
    /// default 0 = the paper's Eq. 11).
    #[serde(default)]
    pub k_distance: f64,
    /// Success also requires |dyaw| (modulo `symmetry`) below this, rad (our extension; default none = the
    /// paper's Eq. 20, position only). A square nut dropped over its peg seats only when roughly square to it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub success_yaw: Option<f64>,
    /// Weight of an added tilt term `k_tilt * (1 - cos tilt)`, tilt = angle between the nut's axis and the
    /// vertical (our extension; default 0 = the paper's Eq. 11). A nut carried by its handle hangs tilted with
    /// the hand, and one released more than about 0.5 rad tilted jams on the peg.
    #[serde(default)]
    pub k_tilt: f64,
    /// Success also requires the nut's tilt below this, rad (our extension; default none = Eq. 20).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub success_tilt: Option<f64>,
    /// Success also requires the nut's speed below this, m/s (our extension; default none = Eq. 20). A nut
    /// released while still moving drifts by its speed times the fall time and catches the peg's rim.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub success_speed: Option<f64>,
    /// A cost for carrying the nut below the peg's top while it is not over the peg (our shaping; default
    /// none = the paper's Eq. 11, whose straight line to the peg's origin runs into the peg's side).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub clearance: Option<Clearance>,
    /// Measures the linear distance term (`k_distance`) along the way over the peg's top instead of the
    /// straight line (our shaping; default none = the straight line to Eq. 11's target).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub approach: Option<Approach>,
}

impl AssembleSkill {
    /// The reward's terms for a nut at `nut` (orientation `nut_rpy`) and a peg whose origin is `peg`, in
    /// [`LearnedSkill::term_names`]' order: Eq. 11's quadratic, orientation (the yaw modulo `symmetry`),
    /// distance, tilt, clearance.
    fn terms(&self, nut: &crate::quantities::Pose, nut_rpy: &[f64; 3], peg: &[f64; 3]) -> [f64; 5] {
        let target = add(peg, &self.offset);
        let e2 = sq_errors(&nut.pos, &target);
        let dyaw = symmetric_angle(nut_rpy[2], self.symmetry);
        let d = self.approach.map_or_else(|| distance(&e2), |a| a.distance(&nut.pos, peg, &target));
        let clear = self.clearance.map_or(0.0, |c| c.reward(&nut.pos, peg));
        let tilt = self.k_tilt * (1.0 - up_axis_cosine(&nut.quat));
        [weighted(&self.k, &e2), self.k_orientation * dyaw * dyaw, self.k_distance * d, tilt, clear]
    }
}

fn default_symmetry() -> f64 {
    PI / 2.0
}

/// A skill trained with SAC: its task-specific reward and success criterion.
#[derive(Debug, Clone, PartialEq)]
pub enum LearnedSkill {
    Reach(ReachSkill),
    Turn(AngleSkill),
    Align(AlignSkill),
    Assemble(AssembleSkill),
    /// The whole task under robosuite's staged reward: the end-to-end baseline's one learned stage.
    Staged(crate::end_to_end::StagedReward),
}

impl LearnedSkill {
    /// Checks the parameters: reward weights finite and <= 0 (costs), thresholds finite and > 0.
    ///
    /// # Errors
    /// A message naming the offending field.
    pub fn validate(&self) -> Result<(), String> {
        let cost = |name: &str, v: &[f64]| ok(v.iter().all(|x| x.is_finite() && *x <= 0.0), name, "must be finite and <= 0");
        let thr = |name: &str, v: &[f64]| ok(v.iter().all(|x| x.is_finite() && *x > 0.0), name, "must be finite and > 0");
        match self {
            LearnedSkill::Staged(s) => crate::end_to_end::validate(s),
            LearnedSkill::Reach(s) => {
                cost("k", &s.k)?;
                cost("k_distance/k_tilt", &[s.k_distance, s.k_tilt])?;
                thr("success_sq", &s.success_sq)?;
                thr("success_speed", &s.success_speed.into_iter().collect::<Vec<_>>())?;
                cost("k_held_xy", &[s.k_held_xy])?;
                thr("success_held_xy/success_base_tilt", &[s.success_held_xy, s.success_base_tilt].iter().flatten().copied().collect::<Vec<_>>())?;
                ok(s.offset.iter().all(|x| x.is_finite()), "offset", "must be finite")?;
                ok(s.along_handle.is_finite(), "along_handle", "must be finite")?;
                ok(s.along_handle == 0.0 || s.target == ReachTarget::NutHandle, "along_handle", "applies to the nut-handle target only")
            }
            LearnedSkill::Turn(s) => {
                cost("k", &[s.k])?;
                thr("success_sq", &[s.success_sq])?;
                ok(s.target.is_finite(), "target", "must be finite")
            }
            LearnedSkill::Align(s) => {
                cost("k_pitch/k_yaw", &[s.k_pitch, s.k_yaw])?;
                thr("success_pitch_sq/success_yaw_sq", &[s.success_pitch_sq, s.success_yaw_sq])?;
                let Some(h) = &s.hold else { return Ok(()) };
                cost("hold.k", &[h.k])?;
                thr("hold.radius", &h.radius.into_iter().collect::<Vec<_>>())?;
                ok(h.offset.iter().all(|x| x.is_finite()), "hold.offset", "must be finite")
            }
            LearnedSkill::Assemble(s) => {
                cost("k/k_orientation/k_distance/k_tilt", &[s.k[0], s.k[1], s.k[2], s.k_orientation, s.k_distance, s.k_tilt])?;
                thr("success_sq/symmetry", &[s.success_sq[0], s.success_sq[1], s.success_sq[2], s.symmetry])?;
                thr("success_yaw/success_tilt/success_speed", &[s.success_yaw, s.success_tilt, s.success_speed].iter().flatten().copied().collect::<Vec<_>>())?;
                if let Some(c) = &s.clearance {
                    cost("clearance.k", &[c.k])?;
                    thr("clearance.height/clearance.radius", &[c.height, c.radius])?;
                    ok(c.ramp.is_none_or(|outer| outer.is_finite() && outer > c.radius), "clearance.ramp", "must be finite and > clearance.radius")?;
                }
                if let Some(a) = &s.approach {
                    thr("approach.height/approach.radius", &[a.height, a.radius])?;
                    ok(s.k_distance < 0.0, "approach", "measures the k_distance term, which is 0")?;
                }
                ok(s.offset.iter().all(|x| x.is_finite()), "offset", "must be finite")
            }
        }
    }

    /// The names of the reward's terms, in the order [`LearnedSkill::terms`] writes them (`train.csv` logs
    /// each episode's sums as `r_<name>`): reach `position` (Eq. 9's quadratic), `distance`, `tilt`, `held_xy`; turn
    /// `angle` (Table 3); align `pitch`, `yaw` (Eq. 10), `hold`; assemble `position` (Eq. 11), `orientation`,
    /// `distance`, `tilt`, `clearance`; the end-to-end stage `staged`. Shaping terms whose weight is 0 are 0.
    pub fn term_names(&self) -> &'static [&'static str] {
        match self {
            LearnedSkill::Reach(_) => &["position", "distance", "tilt", "held_xy"],
            LearnedSkill::Turn(_) => &["angle"],
            LearnedSkill::Align(_) => &["pitch", "yaw", "hold"],
            LearnedSkill::Assemble(_) => &["position", "orientation", "distance", "tilt", "clearance"],
            LearnedSkill::Staged(_) => &["staged"],
        }
    }

    /// Writes the reward's terms in the state `q` into `out` (length `term_names().len()`); they sum to
    /// [`LearnedSkill::evaluate`]'s reward up to rounding. Writes zeros where the skill does not fit `q`.
    pub fn terms(&self, q: &Quantities, out: &mut [f64]) {
        out.fill(0.0);
        match self {
            LearnedSkill::Reach(s) => {
                let Some(t) = s.target_point(q) else { return };
                let e2 = sq_errors(&q.ee.pos, &t);
                let held = if s.k_held_xy == 0.0 { 0.0 } else { s.k_held_xy * held_xy(q).unwrap_or(0.0) };
                out.copy_from_slice(&[weighted(&s.k, &e2), s.k_distance * distance(&e2), s.k_tilt * (1.0 - tool_down_cosine(&q.ee.quat)), held]);
            }
            LearnedSkill::Align(s) => {
                let Some([dpitch2, dyaw2]) = align_errors_sq(q) else { return };
                let hold = s.hold.and_then(|h| Some(h.k * h.distance(q)?)).unwrap_or(0.0);
                out.copy_from_slice(&[s.k_pitch * dpitch2, s.k_yaw * dyaw2, hold]);
            }
            LearnedSkill::Assemble(s) => {
                let Objects::Nut { nut, nut_rpy, peg_pos, .. } = &q.objects else { return };
                out.copy_from_slice(&s.terms(nut, nut_rpy, peg_pos));
            }
            LearnedSkill::Turn(s) => {
                let Objects::Door { hinge, latch, .. } = q.objects else { return };
                let theta = if s.angle == DoorAngle::Handle { latch } else { hinge };
                out[0] = s.k * (theta - s.target).powi(2);
            }
            LearnedSkill::Staged(s) => out[0] = crate::end_to_end::evaluate(s, q).map_or(0.0, |(r, _)| r),
        }
    }

    /// Task-specific part of the reward (without r_e) and the success flag. Returns `None` when the skill
    /// does not fit the task's objects (a config error caught at load).
    pub fn evaluate(&self, q: &Quantities) -> Option<(f64, bool)> {
        match self {
            LearnedSkill::Staged(s) => crate::end_to_end::evaluate(s, q),
            LearnedSkill::Reach(s) => {
                let t = s.target_point(q)?;
                let e2 = sq_errors(&q.ee.pos, &t);
                let linear = s.k_distance * distance(&e2);
                let tilt = s.k_tilt * (1.0 - tool_down_cosine(&q.ee.quat));
                let still = s.success_speed.is_none_or(|max| q.ee.speed < max);
                let (held_cost, held_ok) = if s.k_held_xy == 0.0 && s.success_held_xy.is_none() {
                    (0.0, true)
                } else {
                    let d = held_xy(q)?;
                    (s.k_held_xy * d, s.success_held_xy.is_none_or(|max| d < max))
                };
                let base_ok = match s.success_base_tilt {
                    None => true,
                    Some(max) => base_tilt(q)? < max,
                };
                let reward = weighted(&s.k, &e2) + linear + tilt;
                let reward = if s.k_held_xy != 0.0 { reward + held_cost } else { reward };
                Some((reward, below(&e2, &s.success_sq) && (!s.require_grasp || q.grasping) && still && held_ok && base_ok))
            }
            LearnedSkill::Turn(s) => {
                let Objects::Door { hinge, latch, .. } = q.objects else { return None };
                let theta = if s.angle == DoorAngle::Handle { latch } else { hinge };
                let e2 = (theta - s.target).powi(2);
                Some((s.k * e2, e2 < s.success_sq))
            }
            LearnedSkill::Align(s) => {
                let [dpitch2, dyaw2] = align_errors_sq(q)?;
                let r = s.k_pitch * dpitch2 + s.k_yaw * dyaw2;
                let aligned = dpitch2 < s.success_pitch_sq && dyaw2 < s.success_yaw_sq;
                let Some(h) = &s.hold else { return Some((r, aligned)) };
                let d = h.distance(q)?;
                Some((r + h.k * d, aligned && h.radius.is_none_or(|max| d < max)))
            }
            LearnedSkill::Assemble(s) => {
                let Objects::Nut { nut, nut_rpy, peg_pos, nut_vel, .. } = &q.objects else { return None };
                let e2 = sq_errors(&nut.pos, &add(peg_pos, &s.offset));
                let dyaw = symmetric_angle(nut_rpy[2], s.symmetry);
                let square = s.success_yaw.is_none_or(|max| dyaw.abs() < max);
                let level = s.success_tilt.is_none_or(|max| up_axis_cosine(&nut.quat) > max.cos());
                let still = s.success_speed.is_none_or(|max| nut_vel.iter().map(|v| v * v).sum::<f64>() < max * max);
                let r = s.terms(nut, nut_rpy, peg_pos).iter().sum();
                Some((r, below(&e2, &s.success_sq) && square && level && still))
            }
        }
    }
}
