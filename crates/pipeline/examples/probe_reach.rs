//! Diagnostic: run a chain up to a trained reach stage (or any learned stage: then its end pose and the joints
//! at a limit), then the stage for its full horizon, and print the
//! final per-axis errors (m) to its target and whether the object is still held, with the error (mm) it
//! started from and, for the stack, the cubes' distance and the fingers' angle to the line between them.
//! Usage: cargo run --release -p skillchain-pipeline --features probes --example probe_reach -- <run-dir> <task> [stage] [episodes]
use skillchain_pipeline::rollout::{run_learned, StageLimits};
use skillchain_pipeline::store::load_policies;
use skillchain_tasks::skills::{LearnedSkill, Skill};
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::PathBuf;

mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(&args[1]);
    let task: TaskKind = args[2].parse().unwrap();
    let stage_name = args.get(3).cloned().unwrap_or_else(|| "reach".into());
    let episodes: u64 = args.get(4).map(|s| s.parse().unwrap()).unwrap_or(10);
    let (cfg, k) = common::load_run(&dir, task, &stage_name);
    let stages = cfg.chains.of(task);
    let mut policies = load_policies(&dir, task, stages, k + 1, 0).unwrap();
    let mut env = TaskEnv::new(task, cfg.env.clone()).unwrap();
    for e in 0..episodes {
        env.reset(1000 + e);
        if !common::reaches_stage(&mut env, stages, &mut policies, k, StageLimits::of(&cfg.training)) {
            continue;
        }
        let start = match &stages[k].skill {
            Skill::Learned(LearnedSkill::Reach(r)) => {
                let (q, t) = (env.quantities(), r.target_point(&env.quantities()).unwrap());
                common::mm([0, 1, 2].map(|i| q.ee.pos[i] - t[i]))
            }
            _ => [0.0; 3],
        };
        let geometry = stack_geometry(&env);
        let out = run_learned(&mut env, &stages[k], policies[k].as_mut().unwrap(), StageLimits { horizon: 300, stop_on_success: true, deterministic: true }, &mut |_, _| {}).unwrap();
        let q = env.quantities();
        if let Skill::Learned(LearnedSkill::Reach(r)) = &stages[k].skill {
            let t = r.target_point(&q).unwrap();
            let err: Vec<String> = (0..3).map(|i| format!("{:+.4}", q.ee.pos[i] - t[i])).collect();
            let contacts = common::contact_names(&env, "");
            println!("episode {e}: start {start:?} mm, {geometry} success {} grasping {} err {:?} q {:?} contacts {:?}", out.success, q.grasping, err, env.sim().arm_q().map(|v| (v * 100.0).round() / 100.0), contacts);
        } else {
            let (arm, range) = (env.sim().arm_q(), env.sim().handles().arm_range);
            let at_limit: Vec<usize> = (0..7).filter(|&j| arm[j] < range[j][0] + 0.05 || arm[j] > range[j][1] - 0.05).map(|j| j + 1).collect();
            println!("episode {e}: success {} steps {} rpy {:?} joints at a limit {at_limit:?} q {:?}", out.success, out.steps, q.ee.rpy.map(|v| (v * 100.0).round() / 100.0), arm.map(|v| (v * 100.0).round() / 100.0));
        }
    }
}

/// For the stack: the cubes' xy distance (mm) and the angle (deg, 0..90) between the fingers' closing axis
/// and the line from cube A to cube B, at the reach's start (a small angle points a finger at B).
fn stack_geometry(env: &TaskEnv) -> String {
    let q = env.quantities();
    let skillchain_tasks::quantities::Objects::Stack { block, base } = &q.objects else { return String::new() };
    let r = env.sim().grip_mat();
    // The fingers are square to the line after the turn that squares them: their angle to it is 90 deg less.
    let turn = skillchain_tasks::skills::fingers_across_turn(&q, [r[1], r[4]]).unwrap_or_default();
    let dist = (base.pos[0] - block.pos[0]).hypot(base.pos[1] - block.pos[1]);
    format!("ab {:.0} mm finger-to-b {:.0} deg", dist * 1000.0, 90.0 - turn.abs().to_degrees())
}

