//! The assembly's `heading_progress`: each step's reward adds the change of the potential k * dyaw^2 (dyaw
//! from the nearest listed heading), so an episode's `potential` term sums to the potential's change only.
use skillchain_pipeline::config::TrainingConfig;
use skillchain_pipeline::stage_env::StageEnv;
use skillchain_pipeline::start_states::StartPool;
use skillchain_pipeline::RunConfig;
use skillchain_rl::Env;
use skillchain_tasks::chains::StageConfig;
use skillchain_tasks::skills::{HeadingProgress, LearnedSkill, Skill};
use skillchain_tasks::task::ObjectHandles;
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};
use std::f64::consts::{FRAC_PI_2, PI};

const K: f64 = -4.0;

/// The square nut's assembly with `heading_progress` (sides and toward the robot), starting from the reset
/// state with the nut turned to world yaw `yaw` on the table, in episodes of 6 steps.
fn assembly_from_yaw(yaw: f64) -> StageEnv {
    let mut env = TaskEnv::new(TaskKind::NutSquare, EnvConfig::default()).unwrap();
    env.reset(1);
    set_nut_yaw(&mut env, yaw);
    let mut stage: StageConfig = RunConfig::default().chains.of(TaskKind::NutSquare).iter().find(|s| s.name == "assemble").unwrap().clone();
    let Skill::Learned(LearnedSkill::Assemble(s)) = &mut stage.skill else { panic!("assemble stage") };
    s.heading_progress = Some(HeadingProgress { k: K, headings: vec![FRAC_PI_2, PI, -FRAC_PI_2] });
    let pool = StartPool { states: vec![env.snapshot()], attempts: 1 };
    StageEnv::new(env, stage, pool, &TrainingConfig { horizon: 6, end_when_object_off_table: false, ..TrainingConfig::default() })
}

/// Turns the nut about the vertical to world yaw `yaw`, where it lies.
fn set_nut_yaw(env: &mut TaskEnv, yaw: f64) {
    let ObjectHandles::Nut(h) = env.objects().clone() else { panic!("nut scene") };
    let q = &mut env.sim_mut().data_mut().qpos_mut()[h.nut.qpos + 3..h.nut.qpos + 7];
    q.copy_from_slice(&[(yaw / 2.0).cos(), 0.0, 0.0, (yaw / 2.0).sin()]);
    env.sim_mut().forward();
}

fn potential_term(senv: &StageEnv) -> f64 {
    senv.last_episode_terms().iter().find(|(n, _)| n == "potential").expect("a potential term").1
}

#[test]
fn turning_the_nut_from_away_to_a_side_pays_the_potential_change_and_no_more() {
    // Pointing away (yaw 0.3 rad off it): the potential is K (pi/2 - 0.3)^2 from the nearer side.
    let mut senv = assembly_from_yaw(0.3);
    senv.reset(0).unwrap();
    let mut rewards = Vec::new();
    for t in 0..6 {
        if t == 3 {
            set_nut_yaw(senv.task_env_mut(), FRAC_PI_2);
        }
        rewards.push(senv.step(&[0.0; 7]).unwrap().reward);
    }
    let start = K * (FRAC_PI_2 - 0.3_f64).powi(2);
    let sum = potential_term(&senv);
    assert!((sum - (0.0 - start)).abs() < 0.02, "the episode's potential term {sum} is the change {}", -start);
    assert!(rewards[3] as f64 - rewards[2] as f64 > 0.9 * -start, "the turn's step is paid for: {rewards:?}");
}

#[test]
fn without_a_turn_the_potential_term_sums_to_nothing() {
    let mut senv = assembly_from_yaw(0.3);
    senv.reset(0).unwrap();
    for _ in 0..6 {
        senv.step(&[0.0; 7]).unwrap();
    }
    assert!(potential_term(&senv).abs() < 0.02, "{}", potential_term(&senv));
}
