//! The scripted grasp's centring (the grip site moves onto the grasp point before the gripper closes) and
//! lift (the closed hand rises with the object).
use skillchain_pipeline::rollout::run_grasp;
use skillchain_tasks::quantities::Objects;
use skillchain_tasks::skills::{GraspSkill, ScriptedSkill, Skill};
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};

mod common;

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
    let grasp = GraspSkill { close_steps: 1, settle_steps: 0, centre_steps: 40, centre_kp: 1000.0, centre_kd: 40.0, lift_steps: 0, lift_distance: 0.0 };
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
    let grasp = GraspSkill { close_steps: 10, settle_steps: 0, centre_steps: 5, centre_kp: 0.0, centre_kd: 0.0, lift_steps: 0, lift_distance: 0.0 };
    let err = Skill::Scripted(ScriptedSkill::Grasp(grasp.clone())).validate().unwrap_err();
    assert!(err.contains("centre_kp"), "{err}");
    assert!(Skill::Scripted(ScriptedSkill::Grasp(GraspSkill { centre_kp: 1000.0, ..grasp })).validate().is_ok());
}

/// Cube A (4 cm) floating level between the fingers at the reset pose, each pad 1 mm from it, then grasped
/// by `grasp`; returns the outcome and how far cube A rose (m).
fn grasp_cube_between_the_fingers(grasp: &GraspSkill) -> (skillchain_pipeline::rollout::StageOutcome, f64) {
    let (mut env, h) = common::cube_between_the_fingers();
    let z = |env: &TaskEnv| env.sim().data().qpos()[h.cube_a.qpos + 2];
    let z0 = z(&env);
    let out = run_grasp(&mut env, grasp, &mut |_, _| {}).unwrap();
    (out, z(&env) - z0)
}

#[test]
fn lifting_raises_the_grasped_object_by_the_lift_distance() {
    let still = GraspSkill { close_steps: 10, settle_steps: 0, centre_steps: 0, centre_kp: 1000.0, centre_kd: 40.0, lift_steps: 0, lift_distance: 0.0 };
    let lifted = GraspSkill { lift_steps: 20, lift_distance: 0.05, ..still.clone() };
    let ((held, dz_held), (up, dz_up)) = (grasp_cube_between_the_fingers(&still), grasp_cube_between_the_fingers(&lifted));
    assert!(held.success && up.success, "both grasps hold the cube: {held:?} {up:?}");
    assert_eq!((held.steps, up.steps), (10, 30));
    // Measured: the cube slips 7.3 mm while the fingers close; the lift leaves it 48.4 mm higher than that.
    assert!((dz_up - dz_held - 0.05).abs() < 0.005, "lifted {} m more than held", dz_up - dz_held);
}

#[test]
fn lifting_needs_stiffness_and_a_finite_distance() {
    let grasp = GraspSkill { close_steps: 10, settle_steps: 0, centre_steps: 0, centre_kp: 0.0, centre_kd: 0.0, lift_steps: 20, lift_distance: 0.04 };
    assert!(Skill::Scripted(ScriptedSkill::Grasp(grasp.clone())).validate().unwrap_err().contains("centre_kp"));
    let stiff = GraspSkill { centre_kp: 1000.0, centre_kd: 40.0, ..grasp };
    assert!(Skill::Scripted(ScriptedSkill::Grasp(stiff.clone())).validate().is_ok());
    assert!(Skill::Scripted(ScriptedSkill::Grasp(GraspSkill { lift_distance: f64::NAN, ..stiff })).validate().unwrap_err().contains("lift_distance"));
}
