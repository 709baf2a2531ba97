//! `training.end_after_grasp_lost_steps`: a closed-gripper stage that starts holding its object ends, with
//! `object_lost_penalty`, once the object has been out of the grasp for that many steps in a row; with
//! `object_lost_costs_to_horizon` that step also costs its own reward for every step left.
use skillchain_pipeline::config::TrainingConfig;
use skillchain_pipeline::rollout::run_grasp;
use skillchain_pipeline::stage_env::StageEnv;
use skillchain_pipeline::start_states::StartPool;
use skillchain_pipeline::RunConfig;
use skillchain_rl::Env;
use skillchain_tasks::task::ObjectHandles;
use skillchain_tasks::skills::GraspSkill;
use skillchain_tasks::{TaskEnv, TaskKind};

mod common;

/// The stack scene with cube A grasped at the reset pose (placed between the fingers, then closed on).
fn cube_in_hand() -> TaskEnv {
    let (mut env, _) = common::cube_between_the_fingers();
    let grasp = GraspSkill { close_steps: 10, settle_steps: 0, centre_steps: 0, centre_kp: 1000.0, centre_kd: 40.0, lift_steps: 0, lift_distance: 0.0 };
    assert!(run_grasp(&mut env, &grasp, &mut |_, _| {}).unwrap().success, "the cube is held");
    env
}

/// The stack's reach-over (gripper closed) as an env starting from the held cube.
fn reach_over(limit: usize) -> StageEnv {
    reach_over_with(TrainingConfig { end_after_grasp_lost_steps: limit, ..TrainingConfig::default() })
}

fn reach_over_with(training: TrainingConfig) -> StageEnv {
    let env = cube_in_hand();
    let stage = RunConfig::default().chains.of(TaskKind::Stack).iter().find(|s| s.name == "reach-over").unwrap().clone();
    let pool = StartPool { states: vec![env.snapshot()], attempts: 1 };
    StageEnv::new(env, stage, pool, &training)
}

/// Moves cube A 30 cm to the side, on the table, out of the hand.
fn knock_cube_away(senv: &mut StageEnv) {
    let env = senv.task_env_mut();
    let ObjectHandles::Stack(h) = env.objects().clone() else { panic!("stack scene") };
    let q = &mut env.sim_mut().data_mut().qpos_mut()[h.cube_a.qpos..h.cube_a.qpos + 3];
    q[1] += 0.3;
    env.sim_mut().forward();
}

/// Steps with zero torques until the episode ends or `steps` have passed; the step it ended at and its reward.
fn run(senv: &mut StageEnv, steps: usize) -> Option<(usize, f32)> {
    (1..=steps).find_map(|t| {
        let r = senv.step(&[0.0; 7]).unwrap();
        (r.terminated || r.truncated).then_some((t, r.reward))
    })
}

#[test]
fn a_dropped_object_ends_the_episode_after_the_configured_steps() {
    let mut senv = reach_over(3);
    senv.reset(0).unwrap();
    knock_cube_away(&mut senv);
    let (t, reward) = run(&mut senv, 10).expect("the episode ends");
    assert_eq!(t, 3);
    assert!(reward <= -10.0, "the step carries object_lost_penalty: {reward}");
    assert!(senv.last_episode.object_lost && !senv.last_episode.success);
}

#[test]
fn a_held_object_or_the_option_off_does_not_end_the_episode() {
    let mut held = reach_over(3);
    held.reset(0).unwrap();
    assert_eq!(run(&mut held, 20), None, "the cube stays in the hand");
    let mut off = reach_over(0);
    off.reset(0).unwrap();
    knock_cube_away(&mut off);
    assert_eq!(run(&mut off, 20), None, "without the option a drop does not end the episode");
}

#[test]
fn with_costs_to_horizon_the_losing_step_also_costs_its_reward_for_every_step_left() {
    let lost_at_3 = |to_horizon: bool| {
        let training = TrainingConfig { end_after_grasp_lost_steps: 3, object_lost_costs_to_horizon: to_horizon, ..TrainingConfig::default() };
        let mut senv = reach_over_with(training);
        senv.reset(0).unwrap();
        knock_cube_away(&mut senv);
        let (t, reward) = run(&mut senv, 10).expect("the episode ends");
        assert_eq!(t, 3);
        (f64::from(reward), senv.last_episode_terms())
    };
    let ((fixed, _), (to_horizon, terms)) = (lost_at_3(false), lost_at_3(true));
    let step_reward = fixed + 10.0;
    assert!(step_reward < -1e-3, "the knocked-away cube costs its distance: {step_reward}");
    // The horizon is 300: after step 3, 297 steps are left.
    let expected = step_reward * (1.0 + 297.0) - 10.0;
    assert!((to_horizon - expected).abs() < 1e-3 * expected.abs(), "{to_horizon} vs {expected}");
    let lost_term = terms.iter().find(|(name, _)| name == "object_lost").map(|t| t.1).expect("an object_lost term");
    assert!((lost_term - (-10.0 + 297.0 * step_reward)).abs() < 1e-3 * lost_term.abs(), "the object_lost term carries it: {terms:?}");
}
