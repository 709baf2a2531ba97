//! The scripted grasp's centring: the grip site moves onto the grasp point before the gripper closes.
use skillchain_pipeline::rollout::run_grasp;
use skillchain_tasks::quantities::Objects;
use skillchain_tasks::skills::{GraspSkill, Skill};
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};

fn handle_distance(env: &TaskEnv) -> f64 {
    let q = env.quantities();
    let Objects::Door { handle_pos, .. } = q.objects else { panic!("door scene") };
    (0..3).map(|i| (q.ee.pos[i] - handle_pos[i]).powi(2)).sum::<f64>().sqrt()
}

#[test]
fn centring_brings_the_grip_site_onto_the_door_handle_before_closing() {
    let mut env = TaskEnv::new(TaskKind::Door, EnvConfig::default()).unwrap();
    env.reset(4);
    let before = handle_distance(&env);
    let grasp = GraspSkill { close_steps: 1, settle_steps: 0, centre_steps: 40, centre_kp: 1000.0, centre_kd: 40.0 };
    let out = run_grasp(&mut env, &grasp, &mut |_, _| {}).unwrap();
    let after = handle_distance(&env);
    assert_eq!(out.steps, 41);
    // Measured: from 137 mm away to 6.4 mm in 40 steps (the reach hands over within 8.7 mm per axis and the
    // line is then 10x shorter).
    assert!(before > 0.05, "the reset starts away from the handle: {before} m");
    assert!(after < 0.01, "grip site {after} m from the handle after centring");
}

#[test]
fn centring_without_stiffness_is_refused_by_validation() {
    let grasp = GraspSkill { close_steps: 10, settle_steps: 0, centre_steps: 5, centre_kp: 0.0, centre_kd: 0.0 };
    let err = Skill::Grasp(grasp.clone()).validate().unwrap_err();
    assert!(err.contains("centre_kp"), "{err}");
    assert!(Skill::Grasp(GraspSkill { centre_kp: 1000.0, ..grasp }).validate().is_ok());
}
