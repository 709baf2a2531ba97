//! Diagnostic: run a stack chain up to the put, then the put, and print where cube A ended relative to B.
//! Usage: cargo run --release -p skillchain-pipeline --example probe_put -- <policies-dir> <episodes> [v]
//! (`v`: also print every put step)
use skillchain_pipeline::rollout::{run_chain, StageLimits};
use skillchain_pipeline::store::load_policies;
use skillchain_tasks::quantities::Objects;
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::PathBuf;

mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(&args[1]);
    let episodes: u64 = args[2].parse().unwrap();
    let task = TaskKind::Stack;
    let (cfg, put) = common::load_run(&dir, task, "put");
    let stages = cfg.chains.of(task);
    let mut policies = load_policies(&dir, task, stages, stages.len(), 0).unwrap();
    let mut env = TaskEnv::new(task, cfg.env.clone()).unwrap();
    let limits = StageLimits::of(&cfg.training);
    let show = |env: &TaskEnv, label: &str| {
        let q = env.quantities();
        if let Objects::Stack { block, base } = q.objects {
            let d = common::mm([0, 1, 2].map(|i| block.pos[i] - base.pos[i]));
            let e = common::mm([0, 1, 2].map(|i| q.ee.pos[i] - block.pos[i]));
            println!("  {label}: A - B {d:?} mm, ee - A {e:?} mm, grasping {}, A quat {:?}", q.grasping, block.quat.map(|v| (v * 100.0).round() / 100.0));
        }
    };
    for e in 0..episodes {
        env.reset(7000 + e);
        let out = run_chain(&mut env, stages, &mut policies, put, limits, &mut |_, _, _| {}).unwrap();
        if out.len() < put || !out.iter().all(|o| o.success) {
            continue;
        }
        println!("episode {e}");
        show(&env, "before put");
        let skillchain_tasks::skills::Skill::Put(p) = &stages[put].skill else { panic!("put stage") };
        let o = skillchain_pipeline::rollout::run_put(&mut env, p, &mut |en, t| {
            if args.len() > 3 { if let Objects::Stack { block, base } = en.quantities().objects {
                let d = common::mm([0, 1, 2].map(|i| block.pos[i] - base.pos[i]));
                let names = common::contact_names(en, "cube_a");
                println!("    t {t}: A - B {d:?} fingers {:?} contacts {names:?}", en.sim().gripper_state().map(|v| (v * 1000.0).round()));
            } }
        }).unwrap();
        show(&env, &format!("after put (success {})", o.success));
    }
}

