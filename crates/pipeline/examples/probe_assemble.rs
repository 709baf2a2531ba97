//! Diagnostic: run a nut chain up to its assembly, then the assembly policy (the stage's exported policy, or
//! the actor of its training checkpoint with `ckpt`), and print how each episode ended: the nut's offset
//! from the assembly target, its yaw error modulo the hole's symmetry, and whether it is still held; last, the
//! assemblies by the handle's heading at the hand-over (45 deg bins from the heading toward the robot).
//! Usage: cargo run --release -p skillchain-pipeline --features probes --example probe_assemble -- <run-dir> <task> <episodes> [ckpt|final] [v]
//! (`v`: trace every step of the put as configured)
use skillchain_pipeline::rollout::{run_learned, run_put, StageLimits};
use skillchain_pipeline::store::{load_policies, stage_dir};
use skillchain_rl::{Policy, Trainer};
use skillchain_tasks::quantities::Objects;
use skillchain_tasks::skills::{symmetric_angle, LearnedSkill, PutSkill, ScriptedSkill, Skill};
use skillchain_tasks::{TaskEnv, TaskKind};
use std::path::PathBuf;

mod common;

/// Seated puts per variant label.
static SEATED: std::sync::Mutex<Vec<(&str, usize)>> = std::sync::Mutex::new(Vec::new());

/// From the assembly's end state, runs the put as configured and in variants, and prints where the nut
/// ended relative to its peg; `counted` (the assembly succeeded) adds the outcomes to the tallies.
fn try_puts(env: &mut TaskEnv, put: &Skill, e: u64, counted: bool) {
    let Skill::Scripted(ScriptedSkill::Put(base)) = put else { panic!("put stage") };
    let before = env.snapshot();
    let pivot = {
        let q = env.quantities();
        let Objects::Nut { nut, .. } = &q.objects else { panic!("nut task") };
        skillchain_tasks::skills::pivot_in_grasp(skillchain_tasks::skills::up_axis_cosine(&nut.quat), &q.ee.quat)
    };
    println!("  episode {e}: nut tilt less hand tilt {pivot:+.2} rad");
    let level_if = |min: f64| PutSkill { level_steps: 40, level_min_pivot: Some(min), ..base.clone() };
    let variants = [
        ("as configured", base.clone()),
        ("as configured, levelling pivoted > 0.15", level_if(0.15)),
        ("as configured, levelling pivoted > 0.07", level_if(0.07)),
        ("as configured, levelling in 60", PutSkill { level_steps: 60, ..base.clone() }),
        ("as configured, settling 10", PutSkill { settle_steps: 10, ..base.clone() }),
        ("as configured, lowering in 120 steps", PutSkill { lower_steps: 120, ..base.clone() }),
        ("as configured, centring in 30 steps", PutSkill { centre_steps: 30, ..base.clone() }),
    ];
    for (label, p) in variants {
        env.restore(&before).unwrap();
        let trace = std::env::args().nth(5).is_some_and(|a| a == "v") && label.contains(std::env::args().nth(6).as_deref().unwrap_or("-"));
        let o = run_put(env, &p, &mut |en, t| {
            if trace {
                let q = en.quantities();
                let Objects::Nut { nut, nut_rpy, peg_pos, .. } = &q.objects else { return };
                let d = common::mm([0, 1, 2].map(|i| nut.pos[i] - peg_pos[i]));
                let tilt = [nut_rpy[0], nut_rpy[1]].map(|v| (v * 100.0).round() / 100.0);
                let g = common::mm([0, 1, 2].map(|i| q.ee.pos[i] - peg_pos[i]));
                let yaw = (nut_rpy[2] * 100.0).round() / 100.0;
                let arm = en.sim().arm_q().map(|v| (v * 100.0).round() / 100.0);
                println!("    t {t}: nut - peg {d:?} mm, grip - peg {g:?}, roll/pitch {tilt:?} yaw {yaw}, contacts {:?}, q {arm:?}", common::contact_names(en, "nut").len());
            }
        })
        .unwrap();
        let q = env.quantities();
        let Objects::Nut { nut, nut_rpy, peg_pos, .. } = &q.objects else { return };
        let d = common::mm([0, 1, 2].map(|i| nut.pos[i] - peg_pos[i]));
        let tilt = [nut_rpy[0], nut_rpy[1]].map(|v| (v * 100.0).round() / 100.0);
        println!("  episode {e} put {label}: seated {}, nut - peg {d:?} mm, roll/pitch {tilt:?}, contacts {:?}", o.success, common::contact_names(env, "nut"));
        if !counted {
            continue;
        }
        let mut seated = SEATED.lock().unwrap();
        match seated.iter_mut().find(|(l, _)| *l == label) {
            Some((_, n)) => *n += o.success as usize,
            None => seated.push((label, o.success as usize)),
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let dir = PathBuf::from(&args[1]);
    let task: TaskKind = args[2].parse().unwrap();
    let episodes: u64 = args[3].parse().unwrap();
    let (cfg, k) = common::load_run(&dir, task, "assemble");
    let stages = cfg.chains.of(task);
    let mut policies = load_policies(&dir, task, stages, k, 0).unwrap();
    let mut policy = if args.get(4).is_some_and(|a| a == "ckpt") {
        let trainer = Trainer::load_checkpoint(&stage_dir(&dir, "assemble").join("checkpoint")).unwrap();
        let tmp = std::env::temp_dir().join("probe_assemble_policy.safetensors");
        trainer.agent().export_policy(&tmp).unwrap();
        Policy::load(&tmp, 0).unwrap()
    } else {
        Policy::load(&stage_dir(&dir, "assemble").join("policy.safetensors"), 0).unwrap()
    };
    let Skill::Learned(LearnedSkill::Assemble(s)) = &stages[k].skill else { panic!("assemble stage") };
    let mut env = TaskEnv::new(task, cfg.env.clone()).unwrap();
    let limits = StageLimits::of(&cfg.training);
    let (mut reached, mut ok) = (0, 0);
    // [successes, hand-overs] by the handle's heading off the heading toward the robot, in 45 deg bins from -180.
    let mut by_heading = [[0usize; 2]; 8];
    for e in 0..episodes {
        env.reset(5000 + e);
        if !common::reaches_stage(&mut env, stages, &mut policies, k, limits) {
            continue;
        }
        reached += 1;
        let mut lost: Option<(usize, Vec<String>, [f64; 3])> = None;
        let bin = {
            let q = env.quantities();
            let Objects::Nut { nut, nut_rpy, handle_pos, .. } = &q.objects else { panic!("nut task") };
            let world = [0, 1, 2].map(|i| q.ee.pos[i] - handle_pos[i]);
            let local = common::mm(skillchain_sim::math::mat_vec(&skillchain_sim::math::transpose(&skillchain_sim::math::quat_to_mat(&nut.quat)), &world));
            let heading = (handle_pos[1] - nut.pos[1]).atan2(handle_pos[0] - nut.pos[0]).to_degrees();
            println!("  episode {e}: roll/pitch at hand-over to the assembly {:?}, wrist {:.2} rad, handle heading {heading:.0} deg (180: toward the robot), grip - handle in the nut frame {local:?} mm", [nut_rpy[0], nut_rpy[1]].map(|v| (v * 100.0).round() / 100.0), env.sim().arm_q()[6]);
            // The heading less the one toward the robot (180 deg), in [-180, 180).
            let off_toward = heading.rem_euclid(360.0) - 180.0;
            (((off_toward + 180.0) / 45.0) as usize).min(7)
        };
        let o = run_learned(&mut env, &stages[k], &mut policy, StageLimits { stop_on_success: true, ..limits }, &mut |en, t| {
            if lost.is_none() && !en.quantities().grasping {
                let q = en.quantities();
                let Objects::Nut { nut, .. } = &q.objects else { return };
                lost = Some((t, common::contact_names(en, "nut"), common::mm(nut.pos)));
            }
        })
        .unwrap();
        if let Some((t, contacts, pos)) = &lost {
            println!("  episode {e}: grasp lost at step {t}, nut at {pos:?} mm, nut contacts {contacts:?}");
        }
        ok += o.success as usize;
        by_heading[bin][0] += o.success as usize;
        by_heading[bin][1] += 1;
        let q = env.quantities();
        let Objects::Nut { nut, nut_rpy, peg_pos, .. } = &q.objects else { panic!("nut task") };
        let err = common::mm([0, 1, 2].map(|i| nut.pos[i] - peg_pos[i] - s.offset[i]));
        let dyaw = symmetric_angle(nut_rpy[2], s.symmetry);
        let tilt = [nut_rpy[0], nut_rpy[1]].map(|v| (v * 100.0).round() / 100.0);
        let hand_tilt = skillchain_tasks::skills::tool_down_cosine(&q.ee.quat).clamp(-1.0, 1.0).acos();
        println!("episode {e}: success {} steps {} nut - target {err:?} mm, dyaw {dyaw:+.2}, roll/pitch {tilt:?}, hand tilt {hand_tilt:.2}, grasping {}", o.success, o.steps, q.grasping);
        if o.success {
            try_puts(&mut env, &stages[k + 1].skill, e, true);
        } else if q.grasping {
            let (arm, range) = (env.sim().arm_q(), env.sim().handles().arm_range);
            let at_limit: Vec<usize> = (0..7).filter(|&j| arm[j] < range[j][0] + 0.05 || arm[j] > range[j][1] - 0.05).map(|j| j + 1).collect();
            println!("  episode {e}: failed holding the nut, joints at a limit {at_limit:?}, nut contacts {:?}", common::contact_names(&env, "nut"));
            try_puts(&mut env, &stages[k + 1].skill, e, false);
        }
    }
    println!("{ok}/{reached} assembled");
    for (i, [n, of]) in by_heading.iter().enumerate() {
        println!("handle {:+4} to {:+4} deg off toward the robot: assembled {n}/{of}", i as i64 * 45 - 180, i as i64 * 45 - 135);
    }
    for (label, n) in SEATED.lock().unwrap().iter() {
        println!("put {label}: seated {n}/{ok}");
    }
}
