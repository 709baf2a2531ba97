//! Diagnostic: run the stages before `stage` from fresh resets. Reports, for the first episodes, the tool
//! orientation at the hand-over to the grasp; for successful hand-overs, whether an object is (or within 5
//! held steps goes) off the table; for failed stack and nut grasps, the hand-over state and what the grasp did.
//! Usage: cargo run --release -p skillchain-pipeline --features probes --example probe_pool -- <run-dir> <task> <stage> <episodes>
use skillchain_pipeline::rollout::{run_chain, run_grasp, StageLimits};
use skillchain_pipeline::store::load_policies;
use skillchain_tasks::quantities::Objects;
use skillchain_tasks::skills::{ScriptedSkill, Skill};
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::PathBuf;

mod common;
use common::mm;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(&args[1]);
    let task: TaskKind = args[2].parse().unwrap();
    let episodes: u64 = args[4].parse().unwrap();
    let (cfg, k) = common::load_run(&dir, task, &args[3]);
    let stages = cfg.chains.of(task);
    let mut policies = load_policies(&dir, task, stages, k, 0).unwrap();
    let mut env = TaskEnv::new(task, cfg.env.clone()).unwrap();
    let limits = StageLimits::of(&cfg.training);
    let slack = cfg.training.off_table_slack;
    let grasp = stages.iter().position(|s| s.name == "grasp");
    let (mut handed, mut lost) = (0, 0);
    let mut fails = vec![0; k];
    for e in 0..episodes {
        if let (true, Some(g)) = (e < 8, grasp) {
            env.reset(9000 + e);
            let ok = common::reaches_stage(&mut env, stages, &mut policies, g, limits);
            let (q, m) = (env.quantities(), env.sim().grip_mat());
            let r2 = |v: f64| (v * 100.0).round() / 100.0;
            println!("episode {e}: before grasp ok {ok} rpy {:?} tool z axis {:?}", q.ee.rpy.map(r2), [m[2], m[5], m[8]].map(r2));
        }
        env.reset(9000 + e);
        let out = run_chain(&mut env, stages, &mut policies, k, limits, &mut |_, _, _| {}).unwrap();
        if out.passed(stages, k) {
            handed += 1;
            let off = off_table_while_held(&mut env, slack, e);
            lost += off as usize;
            if let (true, Objects::Stack { block, base }) = (off || e < 5, env.quantities().objects) {
                println!("episode {e}: off {off} block {:?} mm base {:?} mm", mm(block.pos), mm(base.pos));
            }
        } else {
            let failed = out.last.len() - 1;
            fails[failed] += 1;
            if Some(failed) == grasp {
                env.reset(9000 + e);
                run_chain(&mut env, stages, &mut policies, failed, limits, &mut |_, _, _| {}).unwrap();
                let Skill::Scripted(ScriptedSkill::Grasp(g)) = &stages[failed].skill else { unreachable!("grasp stage") };
                show_failed_grasp(&mut env, g, e);
            }
        }
    }
    println!("{handed}/{episodes} handed over to {}; {lost} of them with an object off the table; failures by stage {fails:?}", args[3]);
}

/// Holds the gripper closed for 5 steps; true if an object is or goes off the table.
fn off_table_while_held(env: &mut TaskEnv, slack: f64, e: u64) -> bool {
    let mut off = env.object_off_table(slack);
    let mut a = [0.0; 8];
    a[7] = 1.0;
    for t in 0..5 {
        env.step(&a).unwrap();
        if env.object_off_table(slack) && !off {
            println!("episode {e}: off after {t} held steps");
            off = true;
        }
    }
    off
}

/// Prints the stack hand-over state before a failed grasp, then re-runs the grasp and prints what moved.
fn show_failed_grasp(env: &mut TaskEnv, g: &skillchain_tasks::skills::GraspSkill, e: u64) {
    let q = env.quantities();
    if let Objects::Nut { handle_pos, nut_rpy, .. } = &q.objects {
        let offset = mm([0, 1, 2].map(|i| q.ee.pos[i] - handle_pos[i]));
        let r2 = |v: f64| (v * 100.0).round() / 100.0;
        let (ee_rpy, nut_rpy) = (q.ee.rpy.map(r2), nut_rpy.map(r2));
        run_grasp(env, g, &mut |_, _| {}).unwrap();
        println!("episode {e}: grasp failed; ee - handle {offset:?} mm, ee rpy {ee_rpy:?} nut rpy {nut_rpy:?}; after: fingers {:?} contacts {:?}", mm_vec(env), common::contact_names(env, ""));
        return;
    }
    let Objects::Stack { block, .. } = q.objects else { return };
    let speed = env.sim().arm_qd().iter().map(|v| v * v).sum::<f64>().sqrt();
    let yaw_rel = (q.ee.rpy[2] - 2.0 * block.quat[3].atan2(block.quat[0])).rem_euclid(std::f64::consts::FRAC_PI_2);
    let offset = mm([0, 1, 2].map(|i| q.ee.pos[i] - block.pos[i]));
    println!("episode {e}: grasp failed; ee - block {offset:?} mm, joint speed {speed:.2} rad/s, yaw rel {yaw_rel:.2}, fingers {:?}", mm_vec(env));
    run_grasp(env, g, &mut |en, t| {
        if let (0, Objects::Stack { block: b, .. }) = (e, en.quantities().objects) {
            println!("     t {t}: block {:?} fingers {:?} ee {:?}", mm(b.pos), mm_vec(en), mm(en.quantities().ee.pos));
        }
    })
    .unwrap();
    let q2 = env.quantities();
    if let Objects::Stack { block: b2, .. } = q2.objects {
        let moved = mm([0, 1, 2].map(|i| b2.pos[i] - block.pos[i]));
        let ee2 = mm([0, 1, 2].map(|i| q2.ee.pos[i] - b2.pos[i]));
        println!("   after grasp: block moved {moved:?} mm, ee - block {ee2:?}, fingers {:?}, contacts {:?}", mm_vec(env), common::contact_names(env, ""));
    }
}

/// Finger openings and velocities in mm and mm/s.
fn mm_vec(env: &TaskEnv) -> [f64; 4] {
    env.sim().gripper_state().map(|v| (v * 1000.0).round())
}
