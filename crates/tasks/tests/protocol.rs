//! The paper-protocol check: the paper's chains pass, and every construct beyond the paper is rejected,
//! naming the stage that has it.
use skillchain_tasks::chains::{default_chain, Retry, StageConfig};
use skillchain_tasks::protocol::{check_paper_protocol, protocol_of, Protocol};
use skillchain_tasks::skills::{LearnedSkill, ReachTarget, RecentreSkill, ScriptedSkill, Skill};
use skillchain_tasks::TaskKind;

fn rejected_stage(task: TaskKind, chain: &[StageConfig]) -> String {
    check_paper_protocol(task, chain).expect_err("the chain must be rejected").stage
}

fn with_stage(task: TaskKind, name: &str, change: impl FnOnce(&mut StageConfig)) -> Vec<StageConfig> {
    let mut chain = default_chain(task);
    change(chain.iter_mut().find(|s| s.name == name).expect("stage exists"));
    chain
}

#[test]
fn the_paper_chains_pass() {
    for task in TaskKind::ALL {
        assert_eq!(check_paper_protocol(task, &default_chain(task)), Ok(()), "{task}");
        assert_eq!(protocol_of(task, &default_chain(task)), Protocol::Paper);
    }
}

#[test]
fn a_stage_outside_the_paper_chain_is_named() {
    let mut chain = default_chain(TaskKind::NutRound);
    let recentre = Skill::Scripted(ScriptedSkill::Recentre(RecentreSkill { target: ReachTarget::NutHandle, offset: [0.0, 0.0, 0.1], steps: 20, kp: 1000.0, kd: 40.0 }));
    chain.insert(2, StageConfig { name: "recentre".into(), skill: recentre, ..chain[1].clone() });
    assert_eq!(rejected_stage(TaskKind::NutRound, &chain), "recentre");
    assert_eq!(protocol_of(TaskKind::NutRound, &chain), Protocol::Assisted);
}

#[test]
fn a_renamed_or_missing_stage_is_named() {
    let renamed = with_stage(TaskKind::Door, "turn", |s| s.name = "twist".into());
    assert_eq!(rejected_stage(TaskKind::Door, &renamed), "twist");
    let mut short = default_chain(TaskKind::Stack);
    short.pop();
    assert_eq!(rejected_stage(TaskKind::Stack, &short), "put", "the missing stage");
    let mut long = default_chain(TaskKind::Door);
    long.push(StageConfig { name: "extra".into(), ..long[2].clone() });
    assert_eq!(rejected_stage(TaskKind::Door, &long), "extra");
}

#[test]
fn a_retry_is_rejected() {
    let chain = with_stage(TaskKind::Stack, "put", |s| s.retry = Some(Retry { from: "reach".into(), times: 1, skip: vec![] }));
    assert_eq!(rejected_stage(TaskKind::Stack, &chain), "put");
}

#[test]
fn continue_on_failure_is_rejected() {
    let chain = with_stage(TaskKind::NutSquare, "align", |s| s.continue_on_failure = true);
    assert_eq!(rejected_stage(TaskKind::NutSquare, &chain), "align");
}

#[test]
fn a_grasp_that_centres_or_lifts_by_ik_is_rejected() {
    let centring = with_stage(TaskKind::Door, "grasp", |s| if let Skill::Scripted(ScriptedSkill::Grasp(g)) = &mut s.skill { (g.centre_steps, g.centre_kp, g.centre_kd) = (10, 1000.0, 40.0) });
    assert_eq!(rejected_stage(TaskKind::Door, &centring), "grasp");
    let lifting = with_stage(TaskKind::NutSquare, "grasp", |s| if let Skill::Scripted(ScriptedSkill::Grasp(g)) = &mut s.skill { (g.lift_steps, g.lift_distance, g.centre_kp) = (20, 0.04, 1000.0) });
    assert_eq!(rejected_stage(TaskKind::NutSquare, &lifting), "grasp");
    let settling = with_stage(TaskKind::Door, "grasp", |s| if let Skill::Scripted(ScriptedSkill::Grasp(g)) = &mut s.skill { g.settle_steps = 5 });
    assert_eq!(check_paper_protocol(TaskKind::Door, &settling), Ok(()), "holding still with zero torque is no motion");
}

#[test]
fn a_put_that_lowers_levels_centres_or_holds_the_pose_is_rejected() {
    type Change = fn(&mut skillchain_tasks::skills::PutSkill);
    let changes: [Change; 4] = [
        |p| (p.lower_distance, p.lower_steps, p.lower_kp, p.lower_kd) = (0.03, 20, 1000.0, 40.0),
        |p| (p.level_steps, p.lower_kp, p.lower_kd) = (20, 1000.0, 40.0),
        |p| (p.centre_steps, p.lower_kp, p.lower_kd) = (20, 1000.0, 40.0),
        |p| (p.hold_kp, p.hold_kd) = (300.0, 20.0),
    ];
    for change in changes {
        let chain = with_stage(TaskKind::NutRound, "put", |s| if let Skill::Scripted(ScriptedSkill::Put(p)) = &mut s.skill { change(p) });
        assert_eq!(rejected_stage(TaskKind::NutRound, &chain), "put");
    }
    let settling = with_stage(TaskKind::Stack, "put", |s| if let Skill::Scripted(ScriptedSkill::Put(p)) = &mut s.skill { p.settle_steps = 5 });
    assert_eq!(check_paper_protocol(TaskKind::Stack, &settling), Ok(()));
}

#[test]
fn an_assembly_whose_box_is_off_the_peg_is_rejected() {
    let chain = with_stage(TaskKind::NutRound, "assemble", |s| if let Skill::Learned(LearnedSkill::Assemble(a)) = &mut s.skill { a.offset = [0.0, 0.0, 0.06] });
    let err = check_paper_protocol(TaskKind::NutRound, &chain).unwrap_err();
    assert_eq!(err.stage, "assemble");
    assert!(err.reason.contains("peg"), "{err}");
}
