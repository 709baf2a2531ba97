//! Scripted grasp-and-lift of cube A: joint-space P control toward damped-least-squares IK poses (test only).
use mujoco_rs::prelude::*;
use skillchain_tasks::task::ObjectHandles;
use skillchain_tasks::quantities::Objects;
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};

/// Position-only IK of the grip site by damped least squares, starting from the current arm pose.
fn ik(env: &mut TaskEnv, target: [f64; 3]) -> [f64; 7] {
    let saved = env.snapshot();
    let hand = env.sim().model().name_to_id(MjtObjBase::mjOBJ_BODY, "hand").unwrap();
    let dofs = env.sim().handles().arm_dof;
    let mut q = env.sim().arm_q();
    for _ in 0..200 {
        env.sim_mut().set_arm_q(&q);
        env.sim_mut().forward();
        let p = env.sim().grip_pos();
        let e = [target[0] - p[0], target[1] - p[1], target[2] - p[2]];
        let (jacp, _) = env.sim().data().jac(true, false, &p, hand);
        let nv = jacp.len() / 3;
        let j = |r: usize, c: usize| jacp[r * nv + dofs[c]];
        // (J J^T + l^2 I) y = e, dq = J^T y
        let mut a = [[0.0; 3]; 3];
        for (r, row) in a.iter_mut().enumerate() {
            for (c, v) in row.iter_mut().enumerate() {
                *v = (0..7).map(|k| j(r, k) * j(c, k)).sum::<f64>() + if r == c { 1e-4 } else { 0.0 };
            }
        }
        let y = solve3(a, e);
        for (k, qk) in q.iter_mut().enumerate() {
            *qk += (0..3).map(|r| j(r, k) * y[r]).sum::<f64>();
        }
    }
    env.restore(&saved).unwrap();
    q
}

fn solve3(a: [[f64; 3]; 3], b: [f64; 3]) -> [f64; 3] {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(a);
    std::array::from_fn(|c| {
        let mut m = a;
        for r in 0..3 {
            m[r][c] = b[r];
        }
        det(m) / d
    })
}

/// Drives the arm toward `q_target` with a proportional joint action for `steps`, gripper command `grip`.
fn drive(env: &mut TaskEnv, q_target: &[f64; 7], grip: f64, steps: usize) {
    for _ in 0..steps {
        let q = env.sim().arm_q();
        let mut a = [0.0; 8];
        for i in 0..7 {
            a[i] = (4.0 * (q_target[i] - q[i])).clamp(-1.0, 1.0);
        }
        a[7] = grip;
        env.step(&a).unwrap();
    }
}

fn cube_a(env: &TaskEnv) -> [f64; 3] {
    let Objects::Stack { block, .. } = env.quantities().objects else { panic!() };
    block.pos
}

#[test]
fn scripted_grasp_lifts_the_cube_ten_centimetres() {
    let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    env.reset(11);
    let ObjectHandles::Stack(h) = env.objects().clone() else { panic!() };
    env.set_free_pose(&h.cube_a, [0.0, 0.0, 0.82], 0.0);
    env.set_free_pose(&h.cube_b, [0.0, 0.15, 0.825], 0.0);
    env.sim_mut().forward();
    let c = cube_a(&env);
    let above = ik(&mut env, [c[0], c[1], c[2] + 0.1]);
    drive(&mut env, &above, -1.0, 60);
    let at = ik(&mut env, c);
    drive(&mut env, &at, -1.0, 40);
    drive(&mut env, &at, 1.0, 10);
    assert!(env.quantities().grasping, "pads do not both touch the cube after closing");
    let lift = ik(&mut env, [c[0], c[1], c[2] + 0.12]);
    drive(&mut env, &lift, 1.0, 60);
    let z = cube_a(&env)[2];
    assert!(z > c[2] + 0.1, "cube rose only {} m", z - c[2]);
    assert!(env.quantities().grasping, "cube slipped out of the grasp");
}

#[test]
fn without_closing_the_cube_stays_on_the_table() {
    let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    env.reset(11);
    let ObjectHandles::Stack(h) = env.objects().clone() else { panic!() };
    env.set_free_pose(&h.cube_a, [0.0, 0.0, 0.82], 0.0);
    env.sim_mut().forward();
    let c = cube_a(&env);
    let at = ik(&mut env, c);
    drive(&mut env, &at, -1.0, 80);
    let lift = ik(&mut env, [c[0], c[1], c[2] + 0.12]);
    drive(&mut env, &lift, -1.0, 60);
    assert!(cube_a(&env)[2] < c[2] + 0.01);
}
