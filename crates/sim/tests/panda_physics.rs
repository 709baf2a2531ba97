//! Physics invariants of our Panda model and controller, on the robot-only scene.
use skillchain_sim::assets::ROBOT_ONLY_SCENE;
use skillchain_sim::{ControllerConfig, Simulation};
use std::f64::consts::PI;

/// robosuite's nominal Panda start pose (also our default).
const HOME: [f64; 7] = [0.0, PI / 16.0, 0.0, -PI / 2.0 - PI / 3.0, 0.0, PI - 0.2, PI / 4.0];
const BASE: [f64; 3] = [-0.56, 0.0, 0.912];

fn sim_at(q: &[f64; 7]) -> Simulation {
    let mut sim = Simulation::new(ROBOT_ONLY_SCENE.0, &[], ControllerConfig::default(), 25).unwrap();
    sim.set_arm_q(q);
    sim.set_gripper(0.04);
    sim.forward();
    sim
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt()
}

#[test]
fn zero_action_holds_the_arm_for_five_seconds() {
    let mut sim = sim_at(&HOME);
    let start = sim.grip_pos();
    for _ in 0..100 {
        sim.step(&[0.0; 8]).unwrap();
    }
    let drift = dist(start, sim.grip_pos());
    assert!(drift < 0.01, "end effector drifted {drift} m in 5 s");
    assert!(sim.data().qpos().iter().all(|v| v.is_finite()));
}

#[test]
fn without_compensation_the_arm_sags() {
    // The hold above must be due to bias compensation, not friction alone.
    let cfg = ControllerConfig { bias_compensation: false, ..ControllerConfig::default() };
    let mut sim = Simulation::new(ROBOT_ONLY_SCENE.0, &[], cfg, 25).unwrap();
    sim.set_arm_q(&HOME);
    sim.forward();
    let start = sim.grip_pos();
    for _ in 0..20 {
        sim.step(&[0.0; 8]).unwrap();
    }
    assert!(dist(start, sim.grip_pos()) > 0.02);
}

#[test]
fn positive_action_increases_each_joint_angle() {
    for joint in 0..7 {
        let mut sim = sim_at(&HOME);
        let q0 = sim.arm_q()[joint];
        let mut action = [0.0; 8];
        action[joint] = 0.5;
        for _ in 0..4 {
            sim.step(&action).unwrap();
        }
        let dq = sim.arm_q()[joint] - q0;
        assert!(dq > 0.01, "joint {} moved {dq} rad for a positive action", joint + 1);
    }
}

#[test]
fn gripper_plus_closes_minus_opens() {
    let mut sim = sim_at(&HOME);
    let mut close = [0.0; 8];
    close[7] = 1.0;
    for _ in 0..10 {
        sim.step(&close).unwrap();
    }
    let g = sim.gripper_state();
    assert!(g[0] < 0.003 && g[1] < 0.003, "fingers after closing: {g:?}");
    close[7] = -1.0;
    for _ in 0..10 {
        sim.step(&close).unwrap();
    }
    let g = sim.gripper_state();
    assert!(g[0] > 0.035 && g[1] > 0.035, "fingers after opening: {g:?}");
}

#[test]
fn nan_and_wrong_length_actions_are_rejected() {
    let mut sim = sim_at(&HOME);
    let mut a = [0.0; 8];
    a[3] = f64::NAN;
    let err = sim.step(&a).unwrap_err().to_string();
    assert!(err.contains("action[3]"), "{err}");
    assert!(sim.step(&[0.0; 7]).is_err());
    let clipped = Simulation::checked_action(&[5.0, -5.0, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0]).unwrap();
    assert_eq!(&clipped[..3], &[1.0, -1.0, 0.5]);
}

#[test]
fn snapshot_restore_continues_bit_identically() {
    let actions: Vec<[f64; 8]> = (0..30)
        .map(|t| std::array::from_fn(|j| ((t * 7 + j * 3) as f64 * 0.37).sin()))
        .collect();
    let mut sim = sim_at(&HOME);
    for a in &actions[..10] {
        sim.step(a).unwrap();
    }
    let snap = sim.snapshot();
    for a in &actions[10..] {
        sim.step(a).unwrap();
    }
    let uninterrupted = sim.snapshot();
    let mut other = sim_at(&[0.1, 0.0, 0.0, -1.5, 0.0, 1.5, 0.0]);
    other.restore(&snap).unwrap();
    for a in &actions[10..] {
        other.step(a).unwrap();
    }
    assert_eq!(other.snapshot(), uninterrupted);
}

#[test]
fn snapshot_of_wrong_size_is_refused() {
    let mut sim = sim_at(&HOME);
    let mut snap = sim.snapshot();
    snap.qpos.pop();
    let err = sim.restore(&snap).unwrap_err().to_string();
    assert!(err.contains("qpos"), "{err}");
}

/// Forward kinematics from Franka's published modified-DH table (Craig convention), flange + hand + TCP.
fn dh_tcp(q: &[f64; 7]) -> [f64; 3] {
    let a = [0.0, 0.0, 0.0, 0.0825, -0.0825, 0.0, 0.088, 0.0];
    let d = [0.333, 0.0, 0.316, 0.0, 0.384, 0.0, 0.0, 0.107];
    let alpha = [0.0, -PI / 2.0, PI / 2.0, PI / 2.0, -PI / 2.0, PI / 2.0, PI / 2.0, 0.0];
    let mut t = mat4_identity();
    for i in 0..8 {
        let theta = if i < 7 { q[i] } else { -PI / 4.0 };
        t = mat4_mul(&t, &mdh(a[i], d[i], alpha[i], theta));
    }
    let tcp = mat4_mul(&t, &mdh(0.0, 0.1034, 0.0, 0.0));
    [tcp[3] + BASE[0], tcp[7] + BASE[1], tcp[11] + BASE[2]]
}

fn mdh(a: f64, d: f64, alpha: f64, theta: f64) -> [f64; 16] {
    let (ca, sa, ct, st) = (alpha.cos(), alpha.sin(), theta.cos(), theta.sin());
    [ct, -st, 0.0, a, st * ca, ct * ca, -sa, -d * sa, st * sa, ct * sa, ca, d * ca, 0.0, 0.0, 0.0, 1.0]
}

fn mat4_identity() -> [f64; 16] {
    std::array::from_fn(|k| if k % 5 == 0 { 1.0 } else { 0.0 })
}

fn mat4_mul(x: &[f64; 16], y: &[f64; 16]) -> [f64; 16] {
    std::array::from_fn(|k| (0..4).map(|m| x[(k / 4) * 4 + m] * y[m * 4 + k % 4]).sum())
}

#[test]
fn forward_kinematics_matches_published_dh_within_a_millimetre() {
    let configs = [
        HOME,
        [0.0; 7],
        [0.5, -0.3, 0.2, -1.8, 0.4, 1.9, -0.6],
        [-1.2, 0.8, -0.7, -2.4, 1.1, 0.6, 2.0],
        [2.0, 1.2, 1.5, -0.5, -2.0, 3.0, -2.5],
    ];
    for q in configs {
        let sim = sim_at(&q);
        let err = dist(sim.grip_pos(), dh_tcp(&q));
        assert!(err < 1e-3, "FK error {err} m at q = {q:?}");
    }
}

#[test]
fn grip_jacobian_matches_finite_differences_of_the_grip_pose() {
    let sim = sim_at(&HOME);
    let (jac, p0, r0) = (sim.grip_jacobian(), sim.grip_pos(), sim.grip_mat());
    let eps = 1e-6;
    for k in 0..7 {
        let mut q = HOME;
        q[k] += eps;
        let moved = sim_at(&q);
        let (p, r) = (moved.grip_pos(), moved.grip_mat());
        let rot = skillchain_sim::ik::rotation_error(&r, &r0);
        for i in 0..3 {
            assert!(((p[i] - p0[i]) / eps - jac[i][k]).abs() < 1e-4, "linear row {i}, joint {k}");
            assert!((rot[i] / eps - jac[3 + i][k]).abs() < 1e-4, "angular row {i}, joint {k}");
        }
    }
}

#[test]
fn a_damped_least_squares_step_moves_the_grip_straight_down() {
    let sim = sim_at(&HOME);
    let dq = skillchain_sim::ik::dls_step(&sim.grip_jacobian(), &[0.0, 0.0, -0.005, 0.0, 0.0, 0.0], 1e-3);
    let moved = sim_at(&std::array::from_fn(|k| HOME[k] + dq[k]));
    let (p0, p) = (sim.grip_pos(), moved.grip_pos());
    assert!((p[2] - p0[2] + 0.005).abs() < 2e-4, "dz {}", p[2] - p0[2]);
    assert!(dist([p[0], p[1], 0.0], [p0[0], p0[1], 0.0]) < 2e-4);
}

#[test]
fn joint_impedance_brings_the_arm_to_its_target_and_rejects_nan() {
    use skillchain_sim::{JointImpedance, SimError};
    let mut sim = sim_at(&HOME);
    let mut target = HOME;
    target[3] += 0.1;
    target[5] -= 0.1;
    for _ in 0..20 {
        sim.step_impedance(JointImpedance { target, kp: 1000.0, kd: 40.0 }, 0.0).unwrap();
    }
    let q = sim.arm_q();
    assert!((0..7).all(|i| (q[i] - target[i]).abs() < 0.005), "q {q:?} vs target {target:?}");
    let bad = JointImpedance { target, kp: f64::NAN, kd: 40.0 };
    assert!(matches!(sim.step_impedance(bad, 0.0), Err(SimError::NonFiniteAction { index: 7, .. })));
}
