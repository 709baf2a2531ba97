//! Diagnostic: drop a free nut from above its peg, or cube A from above cube B (no gripper), and report how
//! often it seats / stays stacked, by drop height and xy offset.
//! Usage: cargo run --release -p skillchain-pipeline --features probes --example probe_drop -- <nut-square|nut-round|stack> [yaw]
//! [tilt] (`yaw`: largest nut yaw off a multiple of pi/2, rad, or `any`; `tilt`: nut tilt about its x axis, rad)
use skillchain_tasks::task::ObjectHandles;
use skillchain_tasks::quantities::Objects;
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};

/// Drops cube A from `dz` above its stacked height at `r` from B's axis; prints how often it stays on B and
/// its fastest speed afterwards.
fn drop_cubes() {
    let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    for dz in [0.0, 0.01, 0.02, 0.04] {
        for r in [0.0, 0.005, 0.01, 0.02] {
            let (n, mut stacked, mut vmax) = (12, 0, 0.0f64);
            for k in 0..n {
                env.reset(100 + k);
                let ObjectHandles::Stack(h) = env.objects().clone() else { panic!("stack task") };
                let Objects::Stack { base, .. } = env.quantities().objects else { panic!() };
                let ang = k as f64 * std::f64::consts::TAU / n as f64;
                let p = [base.pos[0] + r * ang.cos(), base.pos[1] + r * ang.sin(), base.pos[2] + h.half_a + h.half_b + 0.001 + dz];
                env.set_free_pose(&h.cube_a, p, k as f64 * 0.37);
                for _ in 0..30 {
                    env.step(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]).unwrap();
                    let v = &env.sim().data().qvel()[h.cube_a.dof..h.cube_a.dof + 3];
                    vmax = vmax.max((v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt());
                }
                let Objects::Stack { block, base } = env.quantities().objects else { panic!() };
                let xy = (block.pos[0] - base.pos[0]).hypot(block.pos[1] - base.pos[1]);
                stacked += (xy < 0.02 && (block.pos[2] - base.pos[2] - h.half_a - h.half_b).abs() < 0.005) as usize;
            }
            println!("dz {dz:.3} r {:4.1} mm: stacked {stacked}/{n}, fastest {vmax:.2} m/s", r * 1000.0);
        }
    }
}

fn main() {
    let task: TaskKind = std::env::args().nth(1).expect("task").parse().expect("task name");
    if task == TaskKind::Stack {
        return drop_cubes();
    }
    let mut env = TaskEnv::new(task, EnvConfig::default()).unwrap();
    let table_z = env.config().nut.table_z;
    let yaw_error: Option<f64> = std::env::args().nth(2).filter(|s| s != "any").map(|s| s.parse().expect("yaw in rad"));
    let tilt: f64 = std::env::args().nth(3).map_or(0.0, |s| s.parse().expect("tilt in rad"));
    for dz in [0.11, 0.12, 0.13, 0.15] {
        for r in [0.0, 0.004, 0.008, 0.011, 0.015] {
            let mut seated = 0;
            let n = 12;
            for k in 0..n {
                env.reset(100 + k);
                let ObjectHandles::Nut(h) = env.objects().clone() else { panic!("nut task") };
                let ang = k as f64 * std::f64::consts::TAU / n as f64;
                let yaw = match yaw_error {
                    Some(e) => (k % 4) as f64 * std::f64::consts::FRAC_PI_2 + e * ((k as f64 * 0.9).sin()),
                    None => k as f64 * 0.37,
                };
                let p = [h.peg_pos[0] + r * ang.cos(), h.peg_pos[1] + r * ang.sin(), h.peg_pos[2] + dz];
                env.set_free_pose(&h.nut, p, yaw);
                let (cy, sy, ct, st) = ((yaw / 2.0).cos(), (yaw / 2.0).sin(), (tilt / 2.0).cos(), (tilt / 2.0).sin());
                env.sim_mut().data_mut().qpos_mut()[h.nut.qpos + 3..h.nut.qpos + 7].copy_from_slice(&[cy * ct, cy * st, sy * st, sy * ct]);
                for _ in 0..40 {
                    env.step(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]).unwrap();
                }
                let q = env.quantities();
                let Objects::Nut { nut, peg_pos, .. } = q.objects else { panic!() };
                let ok = (nut.pos[0] - peg_pos[0]).abs() < 0.03 && (nut.pos[1] - peg_pos[1]).abs() < 0.03 && nut.pos[2] < table_z + 0.05;
                seated += ok as usize;
            }
            println!("dz {dz:.3} r {:4.1} mm: seated {seated}/{n}", r * 1000.0);
        }
    }
}
