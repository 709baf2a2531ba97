//! Diagnostic: run a whole chain from fresh resets and print, at every stage's hand-over, the grip site's
//! speed (m/s, from the arm's Jacobian), a reach's error to its target (mm) and the first stage that failed; then the speed histogram of the
//! chosen stage's hand-overs split by whether the chain went on to succeed.
//! Usage: cargo run --release -p skillchain-pipeline --features probes --example probe_handover -- <run-dir> <task> <stage> <episodes> [config]
use skillchain_pipeline::config::RunConfig;
use skillchain_pipeline::rollout::{run_stage, StageLimits};
use skillchain_pipeline::store::load_policies;
use skillchain_tasks::skills::{LearnedSkill, Skill};
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::PathBuf;

fn grip_speed(env: &TaskEnv) -> f64 {
    let (jac, qd) = (env.sim().grip_jacobian(), env.sim().arm_qd());
    (0..3).map(|i| (0..7).map(|k| jac[i][k] * qd[k]).sum::<f64>().powi(2)).sum::<f64>().sqrt()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (dir, task): (PathBuf, TaskKind) = (PathBuf::from(&args[1]), args[2].parse().unwrap());
    let (stage_name, episodes) = (&args[3], args[4].parse::<u64>().unwrap());
    let cfg_path = args.get(5).map(PathBuf::from).unwrap_or_else(|| dir.join("config.toml"));
    let cfg = RunConfig::load(&cfg_path).unwrap();
    let stages = cfg.chains.of(task);
    let k = stages.iter().position(|s| &s.name == stage_name).expect("stage");
    let mut policies = load_policies(&dir, task, stages, stages.len(), 0).unwrap();
    let mut env = TaskEnv::new(task, cfg.env.clone()).unwrap();
    let limits = StageLimits::of(&cfg.training);
    let mut speeds: (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    for e in 0..episodes {
        env.reset(7000 + e);
        let (mut failed, mut speed, mut err) = (None, None, None);
        for (i, stage) in stages.iter().enumerate() {
            let out = run_stage(&mut env, stage, policies[i].as_mut(), limits, &mut |_, _| {}).unwrap();
            if i == k && out.success {
                speed = Some(grip_speed(&env));
                if let Skill::Learned(LearnedSkill::Reach(r)) = &stage.skill {
                    let q = env.quantities();
                    let t = r.target_point(&q).unwrap();
                    err = Some([0, 1, 2].map(|a| ((q.ee.pos[a] - t[a]) * 1000.0).round()));
                }
            }
            if !out.success {
                failed = Some(stage.name.clone());
                break;
            }
        }
        if let Some(v) = speed {
            if failed.is_none() { speeds.0.push(v) } else { speeds.1.push(v) }
        }
        println!("episode {e}: {stage_name} hand-over speed {:?} m/s, reach error {err:?} mm, failed at {failed:?}", speed.map(|v| (v * 1000.0).round() / 1000.0));
    }
    for (label, v) in [("chain succeeded", &speeds.0), ("chain failed later", &speeds.1)] {
        let mut v = v.clone();
        v.sort_by(f64::total_cmp);
        let q = |p: f64| v.get(((v.len() as f64 - 1.0) * p) as usize).copied().unwrap_or(f64::NAN);
        println!("{label}: {} hand-overs, speed quartiles {:.3} / {:.3} / {:.3} m/s, max {:.3}", v.len(), q(0.25), q(0.5), q(0.75), q(1.0));
    }
}
