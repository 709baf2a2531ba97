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
