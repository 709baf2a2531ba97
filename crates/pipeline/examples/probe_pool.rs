//! Diagnostic: run the stages before `stage` from fresh resets and report, for the successful hand-overs,
//! how many leave an object off the table and where the objects are.
//! Usage: cargo run --release -p skillchain-pipeline --example probe_pool -- <run-dir> <task> <stage> <episodes>
use skillchain_pipeline::rollout::{run_chain, StageLimits};
use skillchain_pipeline::store::{load_policies, stored_config};
use skillchain_tasks::quantities::Objects;
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::PathBuf;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(&args[1]);
    let task: TaskKind = args[2].parse().unwrap();
    let episodes: u64 = args[4].parse().unwrap();
    let cfg = stored_config(&dir).unwrap().unwrap_or_default();
    let stages = cfg.chains.of(task);
    let k = stages.iter().position(|s| s.name == args[3]).unwrap();
    let mut policies = load_policies(&dir, task, stages, k, 0).unwrap();
    let mut env = TaskEnv::new(task, cfg.env.clone()).unwrap();
    let limits = StageLimits::of(&cfg.training);
    let (mut handed, mut lost) = (0, 0);
    let mut fails = vec![0; k];
    for e in 0..episodes {
        env.reset(9000 + e);
        let out = run_chain(&mut env, stages, &mut policies, k, limits, &mut |en, st, t| {
            if e < 8 && st + 1 < stages.len() && stages[st + 1].name == "grasp" && t == 0 { let _ = en; }
        }).unwrap();
        if e < 8 {
            // Hand-over to the grasp: replay up to it and print the tool orientation.
            let g = stages.iter().position(|s| s.name == "grasp").unwrap_or(k);
            let mut env2 = TaskEnv::new(task, cfg.env.clone()).unwrap();
            env2.reset(9000 + e);
            let o2 = run_chain(&mut env2, stages, &mut policies, g, limits, &mut |_, _, _| {}).unwrap();
            let q = env2.quantities();
            let m = env2.sim().grip_mat();
            println!("episode {e}: before grasp ok {} rpy {:?} tool z axis {:?}", o2.iter().all(|o| o.success), q.ee.rpy.map(|v| (v * 100.0).round() / 100.0), [m[2], m[5], m[8]].map(|v| (v * 100.0).round() / 100.0));
        }
        if out.len() == k && out.iter().all(|o| o.success) {
            handed += 1;
            let mut off = env.object_off_table(cfg.training.off_table_slack);
            let mut a = [0.0; 8];
            a[7] = 1.0;
            for t in 0..5 {
                env.step(&a).unwrap();
                if env.object_off_table(cfg.training.off_table_slack) && !off { println!("episode {e}: off after {t} zero steps"); off = true; }
            }
            lost += off as usize;
            if off || e < 5 {
                if let Objects::Stack { block, base } = env.quantities().objects {
                    println!("episode {e}: off {off} block {:?} base {:?}", block.pos.map(|v| (v * 1000.0).round() / 1000.0), base.pos.map(|v| (v * 1000.0).round() / 1000.0));
                }
            }
        } else {
            fails[out.len() - 1] += 1;
            if stages[out.len() - 1].name == "grasp" {
                // Re-run up to the grasp to see the hand-over state.
                env.reset(9000 + e);
                run_chain(&mut env, stages, &mut policies, out.len() - 1, limits, &mut |_, _, _| {}).unwrap();
                let q = env.quantities();
                let qd = env.sim().arm_qd();
                let speed: f64 = qd.iter().map(|v| v * v).sum::<f64>().sqrt();
                if let Objects::Stack { block, .. } = q.objects {
                    let d = [0, 1, 2].map(|i| ((q.ee.pos[i] - block.pos[i]) * 1000.0).round());
                    let yaw_rel = q.ee.rpy[2] - 2.0 * (block.quat[3].atan2(block.quat[0]));
                    let before = [0, 1, 2].map(|i| block.pos[i]);
                    let g = skillchain_tasks::skills::GraspSkill { close_steps: 10, settle_steps: 0, hold_kp: 0.0, hold_kd: 0.0 };
                    let mut snap = env.snapshot();
                    skillchain_pipeline::rollout::run_grasp(&mut env, &g, &mut |en, t| {
                        if e == 0 { if let Objects::Stack { block: b, .. } = en.quantities().objects {
                            println!("     t {t}: block {:?} fingers {:?} ee {:?}", b.pos.map(|v| (v * 1000.0).round()), en.sim().gripper_state().map(|v| (v * 1000.0).round()), en.quantities().ee.pos.map(|v| (v * 1000.0).round()));
                        } }
                    }).unwrap();
                    let q2 = env.quantities();
                    if let Objects::Stack { block: b2, .. } = q2.objects {
                        let moved = [0, 1, 2].map(|i| ((b2.pos[i] - before[i]) * 1000.0).round());
                        let ee2 = [0, 1, 2].map(|i| ((q2.ee.pos[i] - b2.pos[i]) * 1000.0).round());
                        let m = env.sim().model(); let d = env.sim().data();
                        let n = d.ffi().ncon as usize;
                        let names: Vec<String> = d.contact()[..n].iter().map(|c| format!("{}-{}", m.id_to_name(mujoco_rs::prelude::MjtObjBase::mjOBJ_GEOM, c.geom1 as usize).unwrap_or("?"), m.id_to_name(mujoco_rs::prelude::MjtObjBase::mjOBJ_GEOM, c.geom2 as usize).unwrap_or("?"))).collect();
                        println!("   after grasp: block moved {moved:?} mm, ee - block {ee2:?}, fingers {:?}, contacts {names:?}", env.sim().gripper_state().map(|v| (v * 1000.0).round()));
                    }
                    env.restore(&mut snap).unwrap();
                    println!("episode {e}: grasp failed; ee - block {d:?} mm, joint speed {speed:.2} rad/s, yaw rel {:.2}, fingers {:?}", yaw_rel.rem_euclid(std::f64::consts::FRAC_PI_2), env.sim().gripper_state().map(|v| (v * 1000.0).round()));
                }
            }
        }
    }
    println!("{handed}/{episodes} handed over to {}; {lost} of them with an object off the table; failures by stage {fails:?}", args[3]);
}
