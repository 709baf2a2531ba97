//! The scripted recentre: the grip site goes back along a straight line to a point over its target with the
//! hand's orientation kept.
use skillchain_pipeline::rollout::run_recentre;
use skillchain_sim::ik;
use skillchain_tasks::skills::{reach_point, ReachTarget, RecentreSkill, ScriptedSkill, Skill};
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};

const RECENTRE: RecentreSkill = RecentreSkill { target: ReachTarget::NutHandle, offset: [0.0, 0.0, 0.1], steps: 40, kp: 1000.0, kd: 40.0 };

#[test]
fn recentre_brings_the_grip_site_over_the_handle_with_the_orientation_kept() {
    let mut env = TaskEnv::new(TaskKind::NutRound, EnvConfig::default()).unwrap();
    env.reset(7);
    let (p0, r0) = (env.sim().grip_pos(), env.sim().grip_mat());
    let goal = reach_point(RECENTRE.target, &RECENTRE.offset, &env.quantities()).unwrap();
    let start_miss = (0..3).map(|i| (p0[i] - goal[i]).powi(2)).sum::<f64>().sqrt();
    assert!(start_miss > 0.1, "set-up: the reset starts {start_miss} m from the goal");
    let out = run_recentre(&mut env, &RECENTRE, &mut |_, _| {}).unwrap();
    assert!(out.success && out.steps == RECENTRE.steps && !out.unstable, "{out:?}");
    let p1 = env.sim().grip_pos();
    let miss = (0..3).map(|i| (p1[i] - goal[i]).powi(2)).sum::<f64>().sqrt();
    let turned = ik::rotation_error(&r0, &env.sim().grip_mat()).iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!(miss < 0.005, "grip site {miss} m from the point over the handle (started {start_miss} m away)");
    assert!(turned < 0.03, "the hand turned {turned} rad");
}

#[test]
fn recentre_is_validated_and_fits_only_scenes_with_its_target() {
    assert!(Skill::Scripted(ScriptedSkill::Recentre(RECENTRE)).validate().is_ok());
    assert!(Skill::Scripted(ScriptedSkill::Recentre(RecentreSkill { steps: 0, ..RECENTRE })).validate().unwrap_err().contains("steps"));
    assert!(Skill::Scripted(ScriptedSkill::Recentre(RecentreSkill { kd: f64::NAN, ..RECENTRE })).validate().unwrap_err().contains("kp/kd"));
    assert!(Skill::Scripted(ScriptedSkill::Recentre(RecentreSkill { offset: [0.0, f64::INFINITY, 0.0], ..RECENTRE })).validate().unwrap_err().contains("offset"));
    let skill = Skill::Scripted(ScriptedSkill::Recentre(RECENTRE));
    assert!(!skill.is_learned());
    let mut stack = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    stack.reset(1);
    assert!(!skill.applies_to(&stack.quantities()), "no nut handle in the stack scene");
    let mut nut = TaskEnv::new(TaskKind::NutSquare, EnvConfig::default()).unwrap();
    nut.reset(1);
    assert!(skill.applies_to(&nut.quantities()));
}
