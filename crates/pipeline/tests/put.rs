//! The scripted put's phases: settling and opening with the arm free or held by the joint PD.
use skillchain_pipeline::rollout::run_put;
use skillchain_tasks::chains::default_chain;
use skillchain_tasks::skills::{PutSkill, Skill};
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};

fn stack_put() -> PutSkill {
    let put = default_chain(TaskKind::Stack).into_iter().find(|s| s.name == "put").unwrap();
    let Skill::Put(p) = put.skill else { panic!("put stage") };
    PutSkill { retreat_steps: 0, ..p }
}

/// Joint-space distance the arm travels during `put`, starting from a reset with the shoulder and elbow
/// swinging at 0.5 rad/s (a learned stage hands over while the arm still moves).
fn arm_travel(put: &PutSkill) -> (f64, usize) {
    let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    env.reset(3);
    let dofs = env.sim().handles().arm_dof;
    for j in [1, 3] {
        env.sim_mut().data_mut().qvel_mut()[dofs[j]] = 0.5;
    }
    let q0 = env.sim().arm_q();
    let out = run_put(&mut env, put, &mut |_, _| {}).unwrap();
    let q1 = env.sim().arm_q();
    (q0.iter().zip(&q1).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt(), out.steps)
}

#[test]
fn pd_hold_keeps_a_moving_arm_near_its_hand_over_pose_while_the_gripper_opens() {
    let free = stack_put();
    let held = PutSkill { hold_kp: 1000.0, hold_kd: 10.0, ..free.clone() };
    let ((drift_free, _), (drift_held, _)) = (arm_travel(&free), arm_travel(&held));
    // Measured: 0.023 rad held, 0.048 rad free over the 10 opening steps.
    assert!(drift_held < 0.6 * drift_free, "held {drift_held} rad vs free {drift_free} rad");
}

#[test]
fn settle_steps_come_before_opening_and_count_in_the_put() {
    let put = PutSkill { settle_steps: 3, retreat_steps: 2, ..stack_put() };
    let (_, steps) = arm_travel(&put);
    assert_eq!(steps, 3 + put.open_steps + 2);
}

#[test]
fn lowering_moves_the_hand_straight_down_by_the_configured_distance() {
    let put = PutSkill { lower_distance: 0.05, lower_steps: 20, lower_kp: 1000.0, lower_kd: 40.0, open_steps: 0, ..stack_put() };
    let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    env.reset(3);
    let (p0, z0) = (env.sim().grip_pos(), env.sim().grip_mat()[8]);
    let out = run_put(&mut env, &put, &mut |_, _| {}).unwrap();
    let (p1, z1) = (env.sim().grip_pos(), env.sim().grip_mat()[8]);
    assert_eq!(out.steps, 20);
    assert!((p0[2] - p1[2] - 0.05).abs() < 0.004, "lowered {} m", p0[2] - p1[2]);
    assert!(((p1[0] - p0[0]).powi(2) + (p1[1] - p0[1]).powi(2)).sqrt() < 0.003, "xy drift");
    assert!((z1 - z0).abs() < 0.01, "the hand's orientation is kept");
}

#[test]
fn lowering_without_stiffness_is_refused_by_validation() {
    let put = PutSkill { lower_distance: 0.05, lower_steps: 20, ..stack_put() };
    let err = Skill::Put(put.clone()).validate().unwrap_err();
    assert!(err.contains("lower_kp"), "{err}");
    assert!(Skill::Put(PutSkill { lower_kp: 500.0, ..put }).validate().is_ok());
}
