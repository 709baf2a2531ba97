//! Diagnostic: run a chain up to its grasp, then each grasp variant followed by the next learned stage (the
//! run's exported policy), and count how often that stage succeeds and keeps hold of the object.
//! Usage: cargo run --release -p skillchain-pipeline --features probes --example probe_grasp -- <run-dir> <task> <episodes>
use skillchain_pipeline::rollout::{run_learned, run_stage, StageLimits};
use skillchain_pipeline::store::load_policies;
use skillchain_tasks::skills::{GraspSkill, ScriptedSkill, Skill};
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::PathBuf;

mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (dir, task, episodes) = (PathBuf::from(&args[1]), args[2].parse::<TaskKind>().unwrap(), args[3].parse::<u64>().unwrap());
    let (cfg, k) = common::load_run(&dir, task, "grasp");
    let stages = cfg.chains.of(task);
    let mut policies = load_policies(&dir, task, stages, k + 2, 0).unwrap();
    let Skill::Scripted(ScriptedSkill::Grasp(base)) = &stages[k].skill else { panic!("grasp stage") };
    let lifted = |centre_steps, lift_steps, lift_distance| GraspSkill { centre_steps, centre_kp: 1000.0, centre_kd: 40.0, lift_steps, lift_distance, ..base.clone() };
    let variants = [
        ("as configured", base.clone()),
        ("lift 2 cm in 10 steps", lifted(0, 10, 0.02)),
        ("lift 4 cm in 20 steps", lifted(0, 20, 0.04)),
        ("lift 6 cm in 30 steps", lifted(0, 30, 0.06)),
        ("centre 10, lift 4 cm in 20", lifted(10, 20, 0.04)),
    ];
    let mut next = policies[k + 1].take().expect("learned stage after the grasp");
    let mut env = TaskEnv::new(task, cfg.env.clone()).unwrap();
    let limits = StageLimits::of(&cfg.training);
    let mut tally = vec![(0usize, 0usize, 0usize); variants.len()];
    let mut reached = 0;
    for e in 0..episodes {
        env.reset(5000 + e);
        if !common::reaches_stage(&mut env, stages, &mut policies, k, limits) {
            continue;
        }
        reached += 1;
        let before = env.snapshot();
        for (v, (_, g)) in variants.iter().enumerate() {
            env.restore(&before).unwrap();
            let stage = skillchain_tasks::chains::StageConfig { skill: Skill::Scripted(ScriptedSkill::Grasp(g.clone())), ..stages[k].clone() };
            let grasp = run_stage(&mut env, &stage, None, limits, &mut |_, _| {}).unwrap();
            if !grasp.success {
                continue;
            }
            tally[v].0 += 1;
            let o = run_learned(&mut env, &stages[k + 1], &mut next, StageLimits { stop_on_success: true, ..limits }, &mut |_, _| {}).unwrap();
            tally[v].1 += o.success as usize;
            tally[v].2 += env.quantities().grasping as usize;
        }
    }
    for ((label, _), (grasped, ok, held)) in variants.iter().zip(tally) {
        println!("{label}: grasped {grasped}/{reached}, {} succeeded {ok}, still holding at the end {held}", stages[k + 1].name);
    }
}
