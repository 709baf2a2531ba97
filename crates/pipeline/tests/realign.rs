//! The scripted realign: a hand that misses the align criterion (Eq. 18) turns rigidly about the grip site
//! until it points down with its yaw on the nut's; an aligned hand is left alone.
use skillchain_pipeline::rollout::{run_realign, turn_hand, HandTurn, MotionGains};
use skillchain_tasks::skills::{align_errors_sq, RealignSkill, ScriptedSkill, Skill};
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};

const REALIGN: RealignSkill = RealignSkill { steps: 60, kp: 1000.0, kd: 40.0, joint_margin: 0.3, home_steps: 0, success_pitch_sq: 0.01, success_yaw_sq: 0.001 };

fn misaligned(seed: u64, axis: [f64; 3], angle: f64) -> TaskEnv {
    let mut env = TaskEnv::new(TaskKind::NutRound, EnvConfig::default()).unwrap();
    env.reset(seed);
    let turn = HandTurn { axis, angle, pivot: env.sim().grip_pos() };
    assert!(turn_hand(&mut env, &turn, 30, MotionGains { kp: 1000.0, kd: 40.0, gripper: -1.0 }, 0, &mut |_, _| {}).unwrap().is_none());
    env
}

#[test]
fn realign_turns_a_rolled_and_misturned_hand_onto_the_nut() {
    let norm = 3f64.sqrt();
    for (seed, axis, angle) in [(7, [1.0 / norm, 1.0 / norm, 1.0 / norm], 0.9), (8, [0.0, 0.0, 1.0], 1.2), (9, [0.0, 1.0, 0.0], -0.6)] {
        let mut env = misaligned(seed, axis, angle);
        let [p0, y0] = align_errors_sq(&env.quantities()).unwrap();
        assert!(p0 > REALIGN.success_pitch_sq || y0 > REALIGN.success_yaw_sq, "set-up: seed {seed} starts aligned ({p0}, {y0})");
        let p_start = env.sim().grip_pos();
        let out = run_realign(&mut env, &REALIGN, &mut |_, _| {}).unwrap();
        let [p1, y1] = align_errors_sq(&env.quantities()).unwrap();
        assert!(out.success && out.steps == REALIGN.steps && !out.unstable, "seed {seed}: {out:?}, errors {p1} {y1}");
        assert!(env.quantities().ee.rpy[0].abs() < 0.05, "seed {seed}: the hand points down (roll {})", env.quantities().ee.rpy[0]);
        let moved = (0..3).map(|i| (env.sim().grip_pos()[i] - p_start[i]).powi(2)).sum::<f64>().sqrt();
        assert!(moved < 0.01, "seed {seed}: the turn is about the grip site, which moved {moved} m");
    }
}

#[test]
fn realign_leaves_an_aligned_hand_alone_and_is_validated() {
    let mut env = misaligned(7, [0.0, 0.0, 1.0], 1.0);
    run_realign(&mut env, &REALIGN, &mut |_, _| {}).unwrap();
    let state = env.snapshot();
    let out = run_realign(&mut env, &REALIGN, &mut |_, _| {}).unwrap();
    assert!(out.success && out.steps == 0, "{out:?}");
    assert_eq!(env.snapshot(), state);
    assert!(Skill::Scripted(ScriptedSkill::Realign(RealignSkill { steps: 0, ..REALIGN })).validate().unwrap_err().contains("steps"));
    assert!(Skill::Scripted(ScriptedSkill::Realign(RealignSkill { joint_margin: 2.0, ..REALIGN })).validate().unwrap_err().contains("joint_margin"));
    assert!(Skill::Scripted(ScriptedSkill::Realign(RealignSkill { success_yaw_sq: 0.0, ..REALIGN })).validate().unwrap_err().contains("success_pitch_sq/success_yaw_sq"));
    let mut stack = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    stack.reset(1);
    assert!(!Skill::Scripted(ScriptedSkill::Realign(REALIGN)).applies_to(&stack.quantities()) && !Skill::Scripted(ScriptedSkill::Realign(REALIGN)).is_learned());
}
