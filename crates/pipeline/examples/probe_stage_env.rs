//! Diagnostic: build a stage's start pool as training does, run the stage's policy (sampling) in its stage
//! env, and print how each episode ended (reward of the last step, lost object, cube positions).
//! Usage: cargo run --release -p skillchain-pipeline --features probes --example probe_stage_env -- <run-dir> <task> <stage> <episodes>
use skillchain_pipeline::rollout::StageLimits;
use skillchain_pipeline::stage_env::StageEnv;
use skillchain_pipeline::start_states::{build_pool, PoolSpec};
use skillchain_pipeline::store::load_policies;
use skillchain_rl::Env;
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::PathBuf;

mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(&args[1]);
    let task: TaskKind = args[2].parse().unwrap();
    let episodes: u64 = args[4].parse().unwrap();
    let (cfg, k) = common::load_run(&dir, task, &args[3]);
    let stages = cfg.chains.of(task);
    let mut policies = load_policies(&dir, task, stages, k + 1, 0).unwrap();
    let mut policy = policies[k].take().unwrap();
    let mut env = TaskEnv::new(task, cfg.env.clone()).unwrap();
    let spec = PoolSpec { stage_index: k, size: 20, max_attempts_per_state: 20, limits: StageLimits::of(&cfg.training), seed: 3 };
    let pool = build_pool(&mut env, stages, &mut policies, spec).unwrap();
    let mut senv = StageEnv::new(env, stages[k].clone(), pool, &cfg.training);
    let mut act = vec![0.0f32; senv.action_dim()];
    for e in 0..episodes {
        let mut obs = senv.reset(e).unwrap();
        for t in 0..300 {
            policy.act_into(&obs, false, &mut act);
            let r = senv.step(&act).unwrap();
            obs = r.obs.clone();
            if r.terminated || r.truncated {
                let lost = senv.task_env().object_off_table(cfg.training.off_table_slack);
                let q = senv.task_env().quantities();
                if let skillchain_tasks::quantities::Objects::Stack { block, base } = q.objects {
                    println!("episode {e} ends at {t}: reward {:.3} lost {lost} block {:?} base {:?} ee {:?}", r.reward, block.pos.map(|v| (v * 1000.0).round() / 1000.0), base.pos.map(|v| (v * 1000.0).round() / 1000.0), q.ee.pos.map(|v| (v * 1000.0).round() / 1000.0));
                }
                break;
            }
        }
    }
}
