//! Small rotation helpers (quaternions are (w, x, y, z); matrices are row-major 3x3 as MuJoCo stores them).
use std::f64::consts::PI;

/// Row-major rotation matrix of a unit quaternion (w, x, y, z).
pub fn quat_to_mat(q: &[f64; 4]) -> [f64; 9] {
    let [w, x, y, z] = *q;
    [
        1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y),
        2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x),
        2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y),
    ]
}

/// Unit quaternion (w, x, y, z) of a row-major rotation matrix (MuJoCo's `mju_mat2Quat`).
pub fn mat_to_quat(r: &[f64; 9]) -> [f64; 4] {
    let mut q = [0.0; 4];
    // SAFETY: both pointers refer to live, correctly sized arrays.
    unsafe { mujoco_rs::mujoco_c::mju_mat2Quat(&mut q, r) };
    q
}

/// Unit quaternion (w, x, y, z) of a rotation by `angle` about the world z axis.
pub fn yaw_quat(angle: f64) -> [f64; 4] {
    [(angle / 2.0).cos(), 0.0, 0.0, (angle / 2.0).sin()]
}

/// `q` (w, x, y, z) turned about its own z axis by the multiple of `period` that brings its yaw (`yaw`, rad)
/// within half a period of 0, with w >= 0: the same pose of a body that repeats every `period` about that
/// axis. `period` 0 returns `q` as it is.
pub fn quat_modulo_yaw(q: &[f64; 4], yaw: f64, period: f64) -> [f64; 4] {
    if period <= 0.0 {
        return *q;
    }
    let turns = (yaw / period).round();
    let r = mat_mul(&quat_to_mat(q), &axis_angle_mat(&[0.0, 0.0, 1.0], -turns * period));
    let out = mat_to_quat(&r);
    if out[0] < 0.0 { out.map(|v| -v) } else { out }
}

/// Z-Y-X Euler angles (roll, pitch, yaw) of a row-major rotation matrix: R = Rz(yaw) Ry(pitch) Rx(roll).
pub fn mat_to_rpy(r: &[f64; 9]) -> [f64; 3] {
    let pitch = (-r[6]).clamp(-1.0, 1.0).asin();
    let roll = r[7].atan2(r[8]);
    let yaw = r[3].atan2(r[0]);
    [roll, pitch, yaw]
}

/// Matrix product a * b of row-major 3x3 matrices.
pub fn mat_mul(a: &[f64; 9], b: &[f64; 9]) -> [f64; 9] {
    let mut out = [0.0; 9];
    for i in 0..3 {
        for j in 0..3 {
            out[i * 3 + j] = (0..3).map(|k| a[i * 3 + k] * b[k * 3 + j]).sum();
        }
    }
    out
}

/// Row-major rotation by `angle` about the unit `axis` (Rodrigues' formula).
pub fn axis_angle_mat(axis: &[f64; 3], angle: f64) -> [f64; 9] {
    let ([x, y, z], c, s) = (*axis, angle.cos(), angle.sin());
    let t = 1.0 - c;
    [
        t * x * x + c, t * x * y - s * z, t * x * z + s * y,
        t * x * y + s * z, t * y * y + c, t * y * z - s * x,
        t * x * z - s * y, t * y * z + s * x, t * z * z + c,
    ]
}

/// Transpose (for a rotation, its inverse) of a row-major 3x3 matrix.
pub fn transpose(m: &[f64; 9]) -> [f64; 9] {
    std::array::from_fn(|k| m[(k % 3) * 3 + k / 3])
}

/// Unit axis and angle (rad, in [0, pi]) of a row-major rotation matrix, through its quaternion; the axis
/// is +z for the identity.
pub fn mat_to_axis_angle(r: &[f64; 9]) -> ([f64; 3], f64) {
    let q = mat_to_quat(r);
    let (w, v) = if q[0] < 0.0 { (-q[0], [-q[1], -q[2], -q[3]]) } else { (q[0], [q[1], q[2], q[3]]) };
    let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if norm < 1e-12 {
        return ([0.0, 0.0, 1.0], 0.0);
    }
    (v.map(|x| x / norm), 2.0 * norm.atan2(w))
}

/// Row-major matrix times vector.
pub fn mat_vec(m: &[f64; 9], v: &[f64; 3]) -> [f64; 3] {
    std::array::from_fn(|i| (0..3).map(|k| m[i * 3 + k] * v[k]).sum())
}

/// Wraps an angle to [-pi, pi).
pub fn wrap_angle(a: f64) -> f64 {
    (a + PI).rem_euclid(2.0 * PI) - PI
}

/// Wraps an angle to [-pi/2, pi/2): the difference of two headings of a symmetric two-finger gripper.
pub fn wrap_half_turn(a: f64) -> f64 {
    (a + PI / 2.0).rem_euclid(PI) - PI / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn rpy_recovers_composed_rotation() {
        let (roll, pitch, yaw) = (0.3_f64, -0.2_f64, 1.1_f64);
        let rx = [1.0, 0.0, 0.0, 0.0, roll.cos(), -roll.sin(), 0.0, roll.sin(), roll.cos()];
        let ry = [pitch.cos(), 0.0, pitch.sin(), 0.0, 1.0, 0.0, -pitch.sin(), 0.0, pitch.cos()];
        let rz = quat_to_mat(&yaw_quat(yaw));
        let r = mat_mul(&rz, &mat_mul(&ry, &rx));
        let rpy = mat_to_rpy(&r);
        assert_relative_eq!(rpy[0], roll, epsilon = 1e-12);
        assert_relative_eq!(rpy[1], pitch, epsilon = 1e-12);
        assert_relative_eq!(rpy[2], yaw, epsilon = 1e-12);
    }

    #[test]
    fn a_yaw_modulo_a_quarter_turn_lands_within_an_eighth_turn_of_zero() {
        let quarter = PI / 2.0;
        // (yaw, expected yaw after the reduction)
        for (yaw, expected) in [(0.3, 0.3), (1.2, 1.2 - quarter), (3.0, 3.0 - 2.0 * quarter), (-2.0, -2.0 + quarter), (5.9, 5.9 - 4.0 * quarter)] {
            let q = quat_modulo_yaw(&yaw_quat(yaw), yaw, quarter);
            let e = yaw_quat(expected);
            let e = if e[0] < 0.0 { e.map(|v| -v) } else { e };
            for i in 0..4 {
                assert_relative_eq!(q[i], e[i], epsilon = 1e-9);
            }
            assert!(q[0] >= 0.0);
        }
        // A tilted body turns about its own axis: the tilt (where its z axis points) is kept.
        let tilted = mat_to_quat(&mat_mul(&quat_to_mat(&yaw_quat(2.0)), &axis_angle_mat(&[1.0, 0.0, 0.0], 0.2)));
        let reduced = quat_modulo_yaw(&tilted, 2.0, quarter);
        let (a, b) = (quat_to_mat(&tilted), quat_to_mat(&reduced));
        for i in [2, 5, 8] {
            assert_relative_eq!(a[i], b[i], epsilon = 1e-9);
        }
        assert_eq!(quat_modulo_yaw(&yaw_quat(1.2), 1.2, 0.0), yaw_quat(1.2), "period 0: unchanged");
    }

    #[test]
    fn axis_angle_matches_the_quaternion_of_the_same_rotation() {
        let (axis, angle) = ([0.6, 0.0, 0.8], 0.7_f64);
        let q = [(angle / 2.0).cos(), 0.6 * (angle / 2.0).sin(), 0.0, 0.8 * (angle / 2.0).sin()];
        let (a, b) = (axis_angle_mat(&axis, angle), quat_to_mat(&q));
        for i in 0..9 {
            assert_relative_eq!(a[i], b[i], epsilon = 1e-12);
        }
        let v = mat_vec(&axis_angle_mat(&[0.0, 0.0, 1.0], PI / 2.0), &[1.0, 0.0, 0.0]);
        assert_relative_eq!(v[1], 1.0, epsilon = 1e-12);
        assert_relative_eq!(v[0], 0.0, epsilon = 1e-12);
    }

    #[test]
    fn axis_angle_is_recovered_from_the_matrix_and_the_transpose_inverts_it() {
        let axis = [2.0_f64 / 7.0, -3.0 / 7.0, 6.0 / 7.0];
        for angle in [0.4, 2.5, PI - 1e-9] {
            let r = axis_angle_mat(&axis, angle);
            let (a, th) = mat_to_axis_angle(&r);
            assert_relative_eq!(th, angle, epsilon = 1e-6);
            for i in 0..3 {
                assert_relative_eq!(a[i], axis[i], epsilon = 1e-6);
            }
            let identity = mat_mul(&r, &transpose(&r));
            for (i, v) in identity.iter().enumerate() {
                assert_relative_eq!(*v, if i % 4 == 0 { 1.0 } else { 0.0 }, epsilon = 1e-12);
            }
        }
        assert_eq!(mat_to_axis_angle(&axis_angle_mat(&axis, 0.0)).1, 0.0);
    }

    #[test]
    fn wraps_headings() {
        assert_relative_eq!(wrap_angle(3.0 * PI / 2.0), -PI / 2.0, epsilon = 1e-12);
        assert_relative_eq!(wrap_half_turn(PI - 0.1), -0.1, epsilon = 1e-12);
        assert_relative_eq!(wrap_half_turn(0.2), 0.2, epsilon = 1e-12);
    }
}
