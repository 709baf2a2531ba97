//! Diagnostic: success rate of the first learned stage of a run from fresh resets, acting with the policy's
//! mean (deterministic) or sampling from it, stopping at success as a chain does.
//! Usage: cargo run --release -p skillchain-pipeline --features probes --example probe_stage -- <run-dir> <task> <stage> <episodes> [stoch]
use skillchain_pipeline::rollout::{gripper_channel, GRIPPER};
use skillchain_pipeline::store::load_policies;
use skillchain_tasks::skills::evaluate;
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::PathBuf;

mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(&args[1]);
    let task: TaskKind = args[2].parse().unwrap();
    let episodes: u64 = args[4].parse().unwrap();
    let deterministic = args.get(5).is_none_or(|s| s != "stoch");
    let (cfg, k) = common::load_run(&dir, task, &args[3]);
    let stages = cfg.chains.of(task);
    let mut policies = load_policies(&dir, task, stages, k + 1, 7).unwrap();
    let policy = policies[k].as_mut().unwrap();
    let mut env = TaskEnv::new(task, cfg.env.clone()).unwrap();
    let (mut ok, mut steps) = (0, 0);
    for e in 0..episodes {
        env.reset(5000 + e);
        let mut act = vec![0.0f32; policy.meta().act_dim];
        let mut best = [f64::INFINITY; 3];
        let mut succeeded = false;
        for t in 0..300 {
            let q = env.quantities();
            let obs = { let mut o = Vec::new(); env.observe_into(&q, &mut o); o };
            policy.act_into(&obs, deterministic, &mut act);
            let mut a = [0.0f64; 8];
            for (d, &v) in a.iter_mut().zip(&act) { *d = v as f64; }
            a[GRIPPER] = gripper_channel(stages[k].gripper, act.get(GRIPPER).map_or(0.0, |&v| v as f64));
            if env.step(&a).is_err() { break; }
            let q = env.quantities();
            if let skillchain_tasks::skills::Skill::Learned(skillchain_tasks::skills::LearnedSkill::Reach(r)) = &stages[k].skill {
                let p = r.target_point(&q).unwrap();
                let e: f64 = (0..3).map(|i| (q.ee.pos[i] - p[i]).powi(2)).sum::<f64>().sqrt();
                if e < best.iter().map(|v| v * v).sum::<f64>().sqrt() { best = [0, 1, 2].map(|i| q.ee.pos[i] - p[i]); }
            }
            if evaluate(&stages[k].skill, &q).unwrap().1 { ok += 1; steps += t + 1; succeeded = true; break; }
        }
        if !succeeded && args.len() > 6 { println!("episode {e}: closest error {:?}", best.map(|v| (v * 1000.0).round() / 1000.0)); }
    }
    println!("{} deterministic={deterministic}: {ok}/{episodes} successes, mean steps {:.1}", args[3], steps as f64 / ok.max(1) as f64);
}
