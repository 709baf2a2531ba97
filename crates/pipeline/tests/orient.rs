//! The scripted finger orientation: the hand turns about the vertical until the fingers close across the
//! line from cube A to cube B, taking the turn that keeps the wrist off its limit.
use skillchain_pipeline::rollout::run_orient;
use skillchain_tasks::task::ObjectHandles;
use skillchain_tasks::skills::OrientSkill;
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};

const ORIENT: OrientSkill = OrientSkill { steps: 20, kp: 1000.0, kd: 40.0, joint_margin: 0.1 };

/// A stack reset (seed 3) with the wrist at `wrist_from_upper_limit` rad below its upper limit, if given,
/// and cube B moved 7 cm from cube A in the direction `line_from_fingers` rad (counter-clockwise from above)
/// from the fingers' closing axis: 0 points the fingers at B, the worst case.
fn cube_b_at(line_from_fingers: f64, wrist_from_upper_limit: Option<f64>) -> TaskEnv {
    let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    env.reset(3);
    if let Some(gap) = wrist_from_upper_limit {
        let (wrist, range) = (env.sim().handles().arm_qpos[6], env.sim().handles().arm_range[6]);
        env.sim_mut().data_mut().qpos_mut()[wrist] = range[1] - gap;
        env.sim_mut().forward();
    }
    let ObjectHandles::Stack(h) = env.objects().clone() else { panic!("stack scene") };
    let r = env.sim().grip_mat();
    let line = r[4].atan2(r[1]) + line_from_fingers;
    let (qa, qb) = (h.cube_a.qpos, h.cube_b.qpos);
    let a: [f64; 3] = std::array::from_fn(|i| env.sim().data().qpos()[qa + i]);
    let b_z = env.sim().data().qpos()[qb + 2];
    env.sim_mut().data_mut().qpos_mut()[qb..qb + 3].copy_from_slice(&[a[0] + 0.07 * line.cos(), a[1] + 0.07 * line.sin(), b_z]);
    env.sim_mut().forward();
    env
}

/// Angle (deg, 0..90) between the fingers' closing axis and the line from cube A to cube B.
fn finger_to_line_deg(env: &TaskEnv) -> f64 {
    let ObjectHandles::Stack(h) = env.objects().clone() else { panic!("stack scene") };
    let (q, r) = (env.sim().data().qpos(), env.sim().grip_mat());
    let (dx, dy) = (q[h.cube_b.qpos] - q[h.cube_a.qpos], q[h.cube_b.qpos + 1] - q[h.cube_a.qpos + 1]);
    ((r[1] * dx + r[4] * dy) / (r[1].hypot(r[4]) * dx.hypot(dy))).abs().min(1.0).acos().to_degrees()
}

#[test]
fn the_fingers_close_along_the_grip_site_y_axis() {
    let env = cube_b_at(0.0, None);
    let [left, right] = env.sim().handles().pads.map(|g| env.sim().data().geom_xpos()[g]);
    let r = env.sim().grip_mat();
    let d: [f64; 3] = std::array::from_fn(|i| left[i] - right[i]);
    let cos = (d[0] * r[1] + d[1] * r[4] + d[2] * r[7]).abs() / (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    assert!(cos > 0.999, "pad-to-pad line at acos({cos}) from the grip site's y axis");
}

#[test]
fn orientation_turns_fingers_pointing_at_cube_b_square_to_the_line_in_place() {
    let mut env = cube_b_at(0.0, None);
    assert!(finger_to_line_deg(&env) < 1.0, "set-up: fingers along the line");
    let p0 = env.sim().grip_pos();
    let out = run_orient(&mut env, &ORIENT, &mut |_, _| {}).unwrap();
    let p1 = env.sim().grip_pos();
    assert!(out.success && out.steps == ORIENT.steps && !out.unstable, "{out:?}");
    assert!(finger_to_line_deg(&env) > 87.0, "fingers at {} deg to the line", finger_to_line_deg(&env));
    let moved = (0..3).map(|i| (p1[i] - p0[i]).powi(2)).sum::<f64>().sqrt();
    assert!(moved < 0.005, "the grip site moved {moved} m");
}

#[test]
fn orientation_takes_the_turn_that_keeps_the_wrist_off_its_limit() {
    // The shorter turn squaring the fingers is -pi/4 (clockwise from above), which turns the wrist, pointing
    // down, up by pi/4: from 0.05 rad below its upper limit only the other, 3 pi/4 the other way, fits.
    let mut env = cube_b_at(-3.0 * std::f64::consts::FRAC_PI_4, Some(0.05));
    let range = env.sim().handles().arm_range[6];
    run_orient(&mut env, &ORIENT, &mut |_, _| {}).unwrap();
    let q7 = env.sim().arm_q()[6];
    assert!(q7 < range[1] - 1.0, "wrist at {q7} rad (limit {})", range[1]);
    assert!(finger_to_line_deg(&env) > 85.0, "fingers at {} deg to the line", finger_to_line_deg(&env));
}
