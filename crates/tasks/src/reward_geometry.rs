//! The geometry the learned skills' rewards and success criteria read: squared per-axis errors, the reach
//! target point, the held object's offset, tool and body tilt, and angles modulo a symmetry.
use crate::quantities::{Objects, Quantities};
use crate::learned::ReachTarget;
use skillchain_sim::math::wrap_half_turn;

pub(crate) fn add(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sq_errors(a: &[f64; 3], b: &[f64; 3]) -> [f64; 3] {
    [(a[0] - b[0]).powi(2), (a[1] - b[1]).powi(2), (a[2] - b[2]).powi(2)]
}

pub(crate) fn weighted(k: &[f64; 3], e2: &[f64; 3]) -> f64 {
    k[0] * e2[0] + k[1] * e2[1] + k[2] * e2[2]
}

/// Euclidean distance from per-axis squared errors.
pub(crate) fn distance(e2: &[f64; 3]) -> f64 {
    (e2[0] + e2[1] + e2[2]).sqrt()
}

pub(crate) fn below(e2: &[f64; 3], thr: &[f64; 3]) -> bool {
    (0..3).all(|i| e2[i] < thr[i])
}

/// The reach target point of the current state (target + offset), if the scene has it.
pub fn reach_point(target: ReachTarget, offset: &[f64; 3], q: &Quantities) -> Option<[f64; 3]> {
    let p = match (&q.objects, target) {
        (Objects::Door { handle_pos, .. }, ReachTarget::DoorHandle) => *handle_pos,
        (Objects::Stack { block, .. }, ReachTarget::Block) => block.pos,
        (Objects::Stack { base, .. }, ReachTarget::BaseBlock) => base.pos,
        (Objects::Nut { handle_pos, .. }, ReachTarget::NutHandle) => *handle_pos,
        _ => return None,
    };
    Some(add(&p, offset))
}

/// The horizontal distance from the object a put places to where it goes (cube A to cube B's axis), m;
/// `None` in a scene with no such object.
pub(crate) fn held_xy(q: &Quantities) -> Option<f64> {
    let (object, target) = q.objects.placed_object()?;
    Some((object.pos[0] - target[0]).hypot(object.pos[1] - target[1]))
}

/// How far the base block (cube B) is from resting on a face: the angle between the vertical and whichever
/// of its axes is nearest it, rad (0 on any face, π/4 balanced on an edge); `None` outside the stack scene.
pub(crate) fn base_tilt(q: &Quantities) -> Option<f64> {
    let Objects::Stack { base, .. } = &q.objects else { return None };
    Some(cube_tilt(&base.quat))
}

/// The angle between world z and the body axis of a cube (quaternion w, x, y, z) nearest to it, rad: the
/// cube's tilt modulo its quarter-turn symmetry.
pub fn cube_tilt(quat: &[f64; 4]) -> f64 {
    let [w, x, y, z] = *quat;
    // The world-z row of the rotation matrix: each body axis's vertical component.
    let row = [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)];
    row.iter().fold(0.0_f64, |m, c| m.max(c.abs())).min(1.0).acos()
}

/// Energy term r_e = w * sum |F_i| over the 8 actuator forces (Eq. 9, w = -0.00003).
pub fn energy_reward(weight: f64, q: &Quantities) -> f64 {
    weight * q.actuator_force_abs_sum
}

/// The squared pitch and yaw differences (rad^2) between the tool frame and the nut that align's reward and
/// success read (Eq. 10, 18), the yaw modulo a half turn; `None` outside the nut scenes.
pub fn align_errors_sq(q: &Quantities) -> Option<[f64; 2]> {
    let Objects::Nut { nut_rpy, .. } = &q.objects else { return None };
    Some([(q.ee.rpy[1] - nut_rpy[1]).powi(2), wrap_half_turn(q.ee.rpy[2] - nut_rpy[2]).powi(2)])
}

/// Cosine of the angle between the grip site's z (approach) axis and world -z, from its quaternion (w, x, y,
/// z): -R_zz.
pub fn tool_down_cosine(quat: &[f64; 4]) -> f64 {
    -up_axis_cosine(quat)
}

/// Cosine of the angle between a body's z axis and world +z, from its quaternion (w, x, y, z):
/// R_zz = 1 - 2 (x^2 + y^2).
pub fn up_axis_cosine(quat: &[f64; 4]) -> f64 {
    1.0 - 2.0 * (quat[1] * quat[1] + quat[2] * quat[2])
}

/// An angle reduced modulo `period` to [-period/2, period/2).
pub fn symmetric_angle(a: f64, period: f64) -> f64 {
    (a + period / 2.0).rem_euclid(period) - period / 2.0
}
