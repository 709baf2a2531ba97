//! The scripted put's phases: settling and opening with the arm free or held by the joint PD, levelling and
//! lowering under the joint impedance.
use skillchain_pipeline::rollout::run_put;
use skillchain_sim::{ik, math};
use skillchain_tasks::task::ObjectHandles;
use skillchain_tasks::chains::default_chain;
use skillchain_tasks::skills::{PutSkill, ScriptedSkill, Skill};
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};

fn stack_put() -> PutSkill {
    let put = default_chain(TaskKind::Stack).into_iter().find(|s| s.name == "put").unwrap();
    let Skill::Scripted(ScriptedSkill::Put(p)) = put.skill else { panic!("put stage") };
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
    let err = Skill::Scripted(ScriptedSkill::Put(put.clone())).validate().unwrap_err();
    assert!(err.contains("lower_kp"), "{err}");
    assert!(Skill::Scripted(ScriptedSkill::Put(PutSkill { lower_kp: 500.0, ..put })).validate().is_ok());
}

/// Levels cube A held 10 cm below the grip site, tilted `tilt` rad about world x (it falls away while the
/// hand turns), and returns how far (m, rad) the hand ended from the pose turned by `expected` rad about x
/// about the cube's centre, and how far it moved on its arc; with `level_min_pivot`, cubes tilted no more
/// than that beyond the hand are held instead.
fn level_tilted_cube(tilt: f64, expected: f64, level_min_pivot: Option<f64>) -> (f64, f64, f64) {
    let steps = 30;
    let put = PutSkill { level_steps: steps, level_min_pivot, lower_kp: 1000.0, lower_kd: 40.0, hold_kp: 1000.0, hold_kd: 10.0, open_steps: 0, ..stack_put() };
    let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    env.reset(3);
    let ObjectHandles::Stack(h) = env.objects().clone() else { panic!("stack scene") };
    let (p0, r0) = (env.sim().grip_pos(), env.sim().grip_mat());
    let centre = [p0[0], p0[1], p0[2] - 0.1];
    let quat = [(tilt / 2.0).cos(), (tilt / 2.0).sin(), 0.0, 0.0];
    env.sim_mut().data_mut().qpos_mut()[h.cube_a.qpos..h.cube_a.qpos + 7].copy_from_slice(&[centre[0], centre[1], centre[2], quat[0], quat[1], quat[2], quat[3]]);
    env.sim_mut().forward();
    let out = run_put(&mut env, &put, &mut |_, _| {}).unwrap();
    assert_eq!(out.steps, steps);
    let turn = math::axis_angle_mat(&[1.0, 0.0, 0.0], expected);
    let lever = math::mat_vec(&turn, &[0.0, 0.0, 0.1]);
    let (goal_pos, goal_mat) = (std::array::from_fn::<f64, 3, _>(|i| centre[i] + lever[i]), math::mat_mul(&turn, &r0));
    let (p1, r1) = (env.sim().grip_pos(), env.sim().grip_mat());
    let miss = (0..3).map(|i| (p1[i] - goal_pos[i]).powi(2)).sum::<f64>().sqrt();
    let angle_miss = ik::rotation_error(&goal_mat, &r1).iter().map(|v| v * v).sum::<f64>().sqrt();
    (miss, angle_miss, ((p1[1] - p0[1]).powi(2) + (p1[2] - p0[2]).powi(2)).sqrt())
}

#[test]
fn levelling_turns_the_hand_about_the_object_centre_by_the_object_tilt() {
    // The cube's z axis is (0, -sin, cos): levelling turns by -0.3 rad about x, about the cube's centre.
    let (miss, angle_miss, arc) = level_tilted_cube(0.3, -0.3, None);
    // Measured: the hand moved 29 mm on its arc and ended 0.7 mm and 4.4 mrad from its goal.
    assert!(arc > 0.02, "the hand moved on its arc: {arc} m");
    assert!(miss < 0.005, "grip site {miss} m from its goal");
    assert!(angle_miss < 0.03, "orientation {angle_miss} rad from its goal");
}

#[test]
fn levelling_a_cube_brings_its_most_upright_face_normal_vertical() {
    // Turned a quarter turn and 0.2 rad about x, the cube's y axis is 0.2 rad from vertical: levelling turns
    // back 0.2 rad, not the 1.77 rad that would bring its z axis up.
    let (miss, angle_miss, _) = level_tilted_cube(std::f64::consts::FRAC_PI_2 + 0.2, -0.2, None);
    assert!(miss < 0.005, "grip site {miss} m from its goal");
    assert!(angle_miss < 0.03, "orientation {angle_miss} rad from its goal");
}

#[test]
fn levelling_turns_only_objects_pivoted_in_the_grasp_beyond_its_threshold() {
    // Tilted 0.3 rad under the reset's hand, itself tilted 0.166 rad from straight down (measured): the cube
    // is 0.134 rad beyond the hand, so a 0.1 rad threshold levels it and a 0.17 rad one holds the hand.
    let (miss, angle_miss, _) = level_tilted_cube(0.3, -0.3, Some(0.1));
    assert!(miss < 0.005 && angle_miss < 0.03, "levelled: {miss} m, {angle_miss} rad from the turned pose");
    let (miss, angle_miss, arc) = level_tilted_cube(0.3, 0.0, Some(0.17));
    assert!(miss < 0.005 && angle_miss < 0.01 && arc < 0.005, "held: {miss} m, {angle_miss} rad from the start pose, moved {arc} m");
    let put = PutSkill { level_steps: 20, level_min_pivot: Some(f64::NAN), lower_kp: 500.0, ..stack_put() };
    assert!(Skill::Scripted(ScriptedSkill::Put(put)).validate().unwrap_err().contains("level_min_pivot"));
}

#[test]
fn levelling_without_stiffness_is_refused_by_validation() {
    let put = PutSkill { level_steps: 20, ..stack_put() };
    let err = Skill::Scripted(ScriptedSkill::Put(put.clone())).validate().unwrap_err();
    assert!(err.contains("level_steps"), "{err}");
    assert!(Skill::Scripted(ScriptedSkill::Put(PutSkill { lower_kp: 500.0, ..put })).validate().is_ok());
}

#[test]
fn centring_moves_the_hand_horizontally_by_the_held_object_offset_from_its_target() {
    let put = PutSkill { centre_steps: 20, lower_kp: 1000.0, lower_kd: 40.0, open_steps: 0, ..stack_put() };
    let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    env.reset(3);
    let ObjectHandles::Stack(h) = env.objects().clone() else { panic!("stack scene") };
    // Cube A 3 cm beside cube B's axis (x +2 cm, y -2 cm) and 10 cm up: the hand must move by (-2, +2) cm.
    let qb = h.cube_b.qpos;
    let b: [f64; 3] = std::array::from_fn(|i| env.sim().data().qpos()[qb + i]);
    let qa = h.cube_a.qpos;
    env.sim_mut().data_mut().qpos_mut()[qa..qa + 7].copy_from_slice(&[b[0] + 0.02, b[1] - 0.02, b[2] + 0.1, 1.0, 0.0, 0.0, 0.0]);
    env.sim_mut().forward();
    let (p0, r0) = (env.sim().grip_pos(), env.sim().grip_mat());
    let out = run_put(&mut env, &put, &mut |_, _| {}).unwrap();
    let (p1, r1) = (env.sim().grip_pos(), env.sim().grip_mat());
    assert_eq!(out.steps, 20);
    let moved = [p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]];
    // Measured: (-19.5, +19.5, -0.05) mm, orientation kept within 0.3 mrad.
    assert!((moved[0] + 0.02).abs() < 0.003 && (moved[1] - 0.02).abs() < 0.003, "moved {moved:?}");
    assert!(moved[2].abs() < 0.003, "height kept: {moved:?}");
    assert!(ik::rotation_error(&r0, &r1).iter().map(|v| v * v).sum::<f64>().sqrt() < 0.02, "orientation kept");
}
