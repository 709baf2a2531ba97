//! Differential inverse kinematics of the grip site: damped least squares on the arm's 6 x 7 Jacobian
//! (the scripted put's straight-down lowering uses it; learned stages act in joint torques).
use crate::panda::ARM_DOF;

/// Damping of [`dls_step`] (m or rad): steps are exact where the Jacobian's singular values are well above
/// it, and shrink near singular poses instead of blowing up.
pub const DAMPING: f64 = 0.01;

/// Rows: world linear (x, y, z) then angular (x, y, z) velocity per unit joint velocity; columns: arm joints.
pub type ArmJacobian = [[f64; ARM_DOF]; 6];

/// Joint step `dq = J^T (J J^T + damping^2 I)^-1 twist` moving the grip site by `twist` (linear m, then
/// rotation vector rad) to first order; the damping keeps it bounded near singular poses.
pub fn dls_step(jac: &ArmJacobian, twist: &[f64; 6], damping: f64) -> [f64; ARM_DOF] {
    let mut a = [[0.0; 6]; 6];
    for (i, row) in a.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..ARM_DOF).map(|k| jac[i][k] * jac[j][k]).sum::<f64>() + if i == j { damping * damping } else { 0.0 };
        }
    }
    let y = solve_spd(a, *twist);
    std::array::from_fn(|k| (0..6).map(|i| jac[i][k] * y[i]).sum())
}

/// Solves `a x = b` for a symmetric positive definite 6 x 6 `a` (Cholesky).
fn solve_spd(a: [[f64; 6]; 6], b: [f64; 6]) -> [f64; 6] {
    let mut l = [[0.0; 6]; 6];
    for i in 0..6 {
        for j in 0..=i {
            let s: f64 = a[i][j] - (0..j).map(|k| l[i][k] * l[j][k]).sum::<f64>();
            l[i][j] = if i == j { s.max(f64::MIN_POSITIVE).sqrt() } else { s / l[j][j] };
        }
    }
    let mut z = [0.0; 6];
    for i in 0..6 {
        z[i] = (b[i] - (0..i).map(|k| l[i][k] * z[k]).sum::<f64>()) / l[i][i];
    }
    let mut x = [0.0; 6];
    for i in (0..6).rev() {
        x[i] = (z[i] - (i + 1..6).map(|k| l[k][i] * x[k]).sum::<f64>()) / l[i][i];
    }
    x
}

/// Small-angle rotation vector (world frame) that turns the row-major orientation `current` into
/// `target`: half the sum over axes of `current_axis x target_axis`.
pub fn rotation_error(target: &[f64; 9], current: &[f64; 9]) -> [f64; 3] {
    let col = |m: &[f64; 9], i: usize| [m[i], m[3 + i], m[6 + i]];
    let mut e = [0.0; 3];
    for i in 0..3 {
        let (c, t) = (col(current, i), col(target, i));
        let cross = [c[1] * t[2] - c[2] * t[1], c[2] * t[0] - c[0] * t[2], c[0] * t[1] - c[1] * t[0]];
        for k in 0..3 {
            e[k] += 0.5 * cross[k];
        }
    }
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn test_jacobian() -> ArmJacobian {
        // A full-rank, non-symmetric Jacobian with hand-picked entries.
        let mut j = [[0.0; ARM_DOF]; 6];
        for (i, row) in j.iter_mut().enumerate() {
            for (k, v) in row.iter_mut().enumerate() {
                *v = ((i * 7 + k * 3) % 11) as f64 / 10.0 - 0.4 + if i == k { 1.0 } else { 0.0 };
            }
        }
        j
    }

    #[test]
    fn undamped_step_reproduces_the_twist() {
        let (jac, twist) = (test_jacobian(), [0.01, -0.02, 0.03, 0.1, 0.0, -0.05]);
        let dq = dls_step(&jac, &twist, 0.0);
        for i in 0..6 {
            let achieved: f64 = (0..ARM_DOF).map(|k| jac[i][k] * dq[k]).sum();
            assert_relative_eq!(achieved, twist[i], epsilon = 1e-12);
        }
    }

    #[test]
    fn damping_shortens_the_step() {
        let (jac, twist) = (test_jacobian(), [0.01, -0.02, 0.03, 0.1, 0.0, -0.05]);
        let norm = |v: [f64; ARM_DOF]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        assert!(norm(dls_step(&jac, &twist, 1.0)) < 0.9 * norm(dls_step(&jac, &twist, 0.0)));
    }

    #[test]
    fn rotation_error_of_a_small_yaw_is_that_yaw_about_z() {
        let yaw = |a: f64| [a.cos(), -a.sin(), 0.0, a.sin(), a.cos(), 0.0, 0.0, 0.0, 1.0];
        let e = rotation_error(&yaw(0.01), &yaw(0.0));
        assert_relative_eq!(e[2], 0.01f64.sin(), epsilon = 1e-12);
        assert_relative_eq!(e[0].abs() + e[1].abs(), 0.0, epsilon = 1e-12);
        assert_eq!(rotation_error(&yaw(0.3), &yaw(0.3)), [0.0; 3]);
    }
}
