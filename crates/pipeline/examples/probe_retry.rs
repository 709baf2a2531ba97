//! Diagnostic: run a chain whose stages may send it back (`retry`) and, for every episode that retried,
//! print where the object was when the retry began (and its tilt when the first put began) and which stage
//! failed on the last pass.
//! Usage: cargo run --release -p skillchain-pipeline --features probes --example probe_retry -- <policies-dir> <config.toml> <task> <episodes>
use skillchain_pipeline::eval::eval_seed;
use skillchain_pipeline::rollout::{run_chain, StageLimits};
use skillchain_pipeline::store::load_policies;
use skillchain_pipeline::RunConfig;
use skillchain_tasks::quantities::Objects;
use skillchain_tasks::skills::up_axis_cosine;
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::PathBuf;

mod common;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(&args[1]);
    let cfg = RunConfig::from_toml(&std::fs::read_to_string(&args[2]).unwrap()).unwrap();
    let (task, episodes) = (args[3].parse::<TaskKind>().unwrap(), args[4].parse::<usize>().unwrap());
    let stages = cfg.chains.of(task);
    let mut policies = load_policies(&dir, task, stages, stages.len(), 2024).unwrap();
    let mut env = TaskEnv::new(task, cfg.env.clone()).unwrap();
    let limits = StageLimits::of(&cfg.training);
    let mut failed_last = vec![0usize; stages.len()];
    for e in 0..episodes {
        env.reset(eval_seed(2024, 0, e));
        let (mut previous, mut at_retry, mut retrying, mut at_put) = (0usize, None, None::<usize>, None);
        let run = run_chain(&mut env, stages, &mut policies, stages.len(), limits, &mut |en, k, _| {
            if k == previous + 1 && retrying.is_none() && stages[k].name == "put" {
                let q = en.quantities();
                let Objects::Nut { nut, .. } = &q.objects else { return };
                at_put = Some((up_axis_cosine(&nut.quat).clamp(-1.0, 1.0).acos(), q.grasping));
            }
            if k < previous && at_retry.is_none() {
                let q = en.quantities();
                let Objects::Nut { nut, peg_pos, .. } = &q.objects else { return };
                let tilt = up_axis_cosine(&nut.quat).clamp(-1.0, 1.0).acos();
                at_retry = Some((common::mm([0, 1, 2].map(|i| nut.pos[i] - peg_pos[i])), tilt, q.grasping));
            }
            if retrying.is_some() && k != previous && std::env::args().nth(5).is_some() {
                let q = en.quantities();
                let Objects::Nut { handle_pos, nut_rpy, .. } = &q.objects else { return };
                let r2 = |v: f64| (v * 100.0).round() / 100.0;
                println!("    entering {}: grip - handle {:?} mm, hand rpy {:?}, nut rpy {:?}, fingers {:?}", stages[k].name, common::mm([0, 1, 2].map(|i| q.ee.pos[i] - handle_pos[i])), q.ee.rpy.map(r2), nut_rpy.map(r2), en.sim().gripper_state().map(|v| (v * 1000.0).round() / 1000.0));
            }
            if k < previous {
                retrying = Some(k);
            }
            previous = k;
        })
        .unwrap();
        if run.retried.is_empty() {
            continue;
        }
        let failed = run.last.len() - 1;
        failed_last[failed] += usize::from(!run.passed(stages, stages.len()));
        let (off, tilt, held) = at_retry.unwrap_or(([0.0; 3], 0.0, false));
        let last: Vec<String> = run.last.iter().zip(stages).map(|(o, s)| format!("{}:{}", s.name, u8::from(o.success))).collect();
        let (put_tilt, put_held) = at_put.unwrap_or((0.0, false));
        println!("episode {e}: after the first put: nut - peg {off:?} mm, tilt {tilt:.2} rad, held {held}; when it began: tilt {put_tilt:.2} rad, held {put_held}; last pass {}", last.join(" "));
    }
    for (s, n) in stages.iter().zip(&failed_last).filter(|(_, &n)| n > 0) {
        println!("retried chains that failed last at {}: {n}", s.name);
    }
}
