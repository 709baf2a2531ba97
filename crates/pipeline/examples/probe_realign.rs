//! Diagnostic: episodes whose learned align fails, and what the scripted stage after it (the realign) makes
//! of them: the hand's roll/pitch/yaw and the nut's yaw, the align errors and the joints at a limit before
//! and after.
//! Usage: cargo run --release -p skillchain-pipeline --features probes --example probe_realign -- <run-dir> <task> [episodes]
use skillchain_pipeline::rollout::{run_stage, StageLimits};
use skillchain_pipeline::store::load_policies;
use skillchain_tasks::quantities::Objects;
use skillchain_tasks::skills::align_errors_sq;
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::PathBuf;

mod common;

fn describe(env: &TaskEnv) -> String {
    let q = env.quantities();
    let Objects::Nut { nut_rpy, .. } = &q.objects else { return String::new() };
    let (arm, range) = (env.sim().arm_q(), env.sim().handles().arm_range);
    let at_limit: Vec<usize> = (0..7).filter(|&j| arm[j] < range[j][0] + 0.05 || arm[j] > range[j][1] - 0.05).map(|j| j + 1).collect();
    let r2 = |v: f64| (v * 100.0).round() / 100.0;
    let errors = align_errors_sq(&q).unwrap_or_default().map(|v| (v * 1e4).round() / 1e4);
    format!("rpy {:?} nut yaw {:.2} errors {errors:?} at limit {at_limit:?} q {:?}", q.ee.rpy.map(r2), nut_rpy[2], arm.map(r2))
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(&args[1]);
    let task: TaskKind = args[2].parse().unwrap();
    let episodes: u64 = args.get(3).map(|s| s.parse().unwrap()).unwrap_or(100);
    let (cfg, k) = common::load_run(&dir, task, "align");
    let stages = cfg.chains.of(task);
    let mut policies = load_policies(&dir, task, stages, k + 2, 0).unwrap();
    let mut env = TaskEnv::new(task, cfg.env.clone()).unwrap();
    let limits = StageLimits::of(&cfg.training);
    let (mut failed, mut fixed) = (0, 0);
    for e in 0..episodes {
        env.reset(1000 + e);
        if !common::reaches_stage(&mut env, stages, &mut policies, k, limits) {
            continue;
        }
        if run_stage(&mut env, &stages[k], policies[k].as_mut(), limits, &mut |_, _| {}).unwrap().success {
            continue;
        }
        failed += 1;
        println!("episode {e}: align failed: {}", describe(&env));
        let out = run_stage(&mut env, &stages[k + 1], policies[k + 1].as_mut(), limits, &mut |_, _| {}).unwrap();
        fixed += usize::from(out.success);
        println!("  {} {:?}: {}", stages[k + 1].name, out, describe(&env));
    }
    println!("{fixed} of {failed} failed aligns fixed by {}", stages[k + 1].name);
}
