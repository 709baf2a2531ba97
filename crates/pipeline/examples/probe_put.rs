//! Diagnostic: run a stack chain up to the put, then try several put variants from the same hand-over state
//! (restored from a snapshot) and count how often each stacks cube A on B.
//! Usage: cargo run --release -p skillchain-pipeline --features probes --example probe_put -- <policies-dir> <episodes> [v | vv [k]]
//! (`v`: print where cube A ended after each variant; `vv [k]`: also trace every step of variant k, default 0)
use skillchain_pipeline::rollout::{run_put, StageLimits};
use skillchain_pipeline::store::load_policies;
use skillchain_tasks::quantities::Objects;
use skillchain_tasks::skills::{PutSkill, ScriptedSkill, Skill};
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::PathBuf;

mod common;

/// A put variant: a label and what it changes in the run's put stage.
type Variant = (&'static str, fn(&mut PutSkill));
const VARIANTS: [Variant; 13] = [
    ("as configured", |_| {}),
    ("no retreat", |p| p.retreat_steps = 0),
    ("retreat at action -0.25", |p| p.retreat_action = -0.25),
    ("retreat on joint 2 at -0.25", |p| (p.retreat_joint, p.retreat_action) = (2, -0.25)),
    ("open 20 steps", |p| p.open_steps = 20),
    ("level in 5, then as configured", |p| p.level_steps = 5),
    ("level in 10, then as configured", |p| p.level_steps = 10),
    ("level in 20, then as configured", |p| p.level_steps = 20),
    ("centre in 10, then as configured", |p| p.centre_steps = 10),
    ("centre in 20, then as configured", |p| p.centre_steps = 20),
    ("lower 5 mm in 5 (impedance 1000/40)", |p| (p.lower_distance, p.lower_steps, p.lower_kp, p.lower_kd) = (0.005, 5, 1000.0, 40.0)),
    ("lower 1 cm in 10 (impedance 1000/40)", |p| (p.lower_distance, p.lower_steps, p.lower_kp, p.lower_kd) = (0.01, 10, 1000.0, 40.0)),
    ("lower 0 cm in 10 (impedance 1000/40: settle)", |p| (p.lower_distance, p.lower_steps, p.lower_kp, p.lower_kd) = (1e-9, 10, 1000.0, 40.0)),
];

fn variant(base: &PutSkill, (_, change): Variant) -> PutSkill {
    let mut p = base.clone();
    change(&mut p);
    p
}

/// One line per put step: A relative to B, B, the grip site, finger state and the cubes' contacts.
fn print_step(env: &TaskEnv, t: usize) {
    let Objects::Stack { block, base } = env.quantities().objects else { return };
    let d = common::mm([0, 1, 2].map(|i| block.pos[i] - base.pos[i]));
    let fingers = env.sim().gripper_state().map(|v| (v * 1000.0).round());
    let ee = common::mm(env.quantities().ee.pos);
    let tilt_b = skillchain_tasks::reward_geometry::cube_tilt(&base.quat).to_degrees().round();
    println!("    t {t}: A - B {d:?} B {:?} (tilted {tilt_b} deg) ee {ee:?} mm, fingers {fingers:?}, contacts {:?}", common::mm(base.pos), common::contact_names(env, "cube"));
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(&args[1]);
    let episodes: u64 = args[2].parse().unwrap();
    let verbose = args.len() > 3;
    let trace = args.get(3).is_some_and(|a| a == "vv");
    let traced: usize = args.get(4).map_or(0, |a| a.parse().unwrap());
    let task = TaskKind::Stack;
    let (cfg, put) = common::load_run(&dir, task, "put");
    let stages = cfg.chains.of(task);
    let Skill::Scripted(ScriptedSkill::Put(base)) = &stages[put].skill else { panic!("put stage") };
    let mut policies = load_policies(&dir, task, stages, stages.len(), 0).unwrap();
    let mut env = TaskEnv::new(task, cfg.env.clone()).unwrap();
    let limits = StageLimits::of(&cfg.training);
    let (mut tried, mut stacked) = (0, [0usize; VARIANTS.len()]);
    for e in 0..episodes {
        env.reset(7000 + e);
        if !common::reaches_stage(&mut env, stages, &mut policies, put, limits) {
            continue;
        }
        tried += 1;
        let before = env.snapshot();
        for (k, &v) in VARIANTS.iter().enumerate() {
            let label = v.0;
            env.restore(&before).unwrap();
            let o = run_put(&mut env, &variant(base, v), &mut |en, t| {
                if trace && k == traced {
                    print_step(en, t);
                }
            })
            .unwrap();
            stacked[k] += o.success as usize;
            if verbose {
                if let Objects::Stack { block, base } = env.quantities().objects {
                    let d = common::mm([0, 1, 2].map(|i| block.pos[i] - base.pos[i]));
                    println!("episode {e} {label}: success {}, A - B {d:?} mm", o.success);
                }
            }
        }
    }
    for (k, (label, ..)) in VARIANTS.iter().enumerate() {
        println!("{label}: stacked {}/{tried}", stacked[k]);
    }
}
