//! Diagnostic: how level can the hand be while it holds a nut over (or down around) its peg? For each
//! heading of the nut's handle and each height of the nut's centre over the peg's origin, damped least
//! squares from several start poses puts the grip site where the grasp holds the handle (`along_handle`
//! out along it from the handle site) and turns the hand toward pointing straight down, within the joint
//! limits, giving the orientation less weight phase by phase until the position is reached. It prints the
//! smallest tilt (deg) of the hand at which the grip site is within 2 mm of that point, once with the
//! hand's yaw free and once with the fingers closing across the handle (the grasp's yaw, either way
//! round), or "-" where no start got there.
//! Usage: cargo run --release -p skillchain-pipeline --example probe_peg_reach -- [nut-square|nut-round] [along_handle]
use skillchain_sim::ik::{dls_step, rotation_error, DAMPING};
use skillchain_tasks::quantities::Objects;
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};

const HEADINGS_DEG: [f64; 8] = [0.0, 45.0, 90.0, 135.0, 180.0, -135.0, -90.0, -45.0];
const HEIGHTS: [f64; 3] = [0.0, 0.05, 0.1];
const STARTS: usize = 12;
const ITERATIONS: usize = 150;
/// Weights of the orientation rows, phase by phase (0: the position alone).
const ORIENTATION_WEIGHTS: [f64; 6] = [1.0, 0.3, 0.1, 0.03, 0.01, 0.0];
const REACHED: f64 = 0.002;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let task: TaskKind = args.get(1).map_or("nut-square", String::as_str).parse().expect("a nut task");
    let along: f64 = args.get(2).map_or(0.0075, |s| s.parse().expect("along_handle in m"));
    let mut env = TaskEnv::new(task, EnvConfig::default()).expect("scene loads");
    env.reset(0);
    let Objects::Nut { nut, handle_pos, peg_pos, .. } = env.quantities().objects else { panic!("{task} has no nut") };
    let handle_arm = (handle_pos[0] - nut.pos[0]).hypot(handle_pos[1] - nut.pos[1]) + along;
    let handle_dz = handle_pos[2] - nut.pos[2];
    let home = env.home_qpos();
    println!("{task}: peg at {peg_pos:.3?}, grip point {:.1} mm from the ring's centre; min hand tilt (deg), yaw free / grasp yaw", handle_arm * 1e3);
    for dz in HEIGHTS {
        let cells: Vec<String> = HEADINGS_DEG
            .iter()
            .map(|&deg| {
                let psi = deg.to_radians();
                let target = [peg_pos[0] + handle_arm * psi.cos(), peg_pos[1] + handle_arm * psi.sin(), peg_pos[2] + dz + handle_dz];
                let free = min_tilt(&mut env, &home, &target, None);
                let grasp = [psi, psi + std::f64::consts::PI].iter().filter_map(|&p| min_tilt(&mut env, &home, &target, Some(p))).reduce(f64::min);
                format!("{deg:>5.0}: {:>4} / {:>4}", fmt(free), fmt(grasp))
            })
            .collect();
        println!("nut {:>3.0} mm over the peg's origin | {}", dz * 1e3, cells.join(" | "));
    }
}

fn fmt(tilt: Option<f64>) -> String {
    tilt.map_or("-".into(), |t| format!("{t:.0}"))
}

/// The smallest hand tilt (deg) over the start poses at which the grip site reached `target`; with
/// `heading = Some(psi)` the hand is also turned so that the fingers close square to the handle's heading
/// `psi` in the table's plane.
fn min_tilt(env: &mut TaskEnv, home: &[f64; 7], target: &[f64; 3], heading: Option<f64>) -> Option<f64> {
    (0..STARTS).filter_map(|s| solve(env, &start_pose(home, s), target, heading)).reduce(f64::min)
}

/// Start `s`: the home pose, then deterministic spreads of joints 1, 4 and 7.
fn start_pose(home: &[f64; 7], s: usize) -> [f64; 7] {
    let mut q = *home;
    let f = s as f64 / STARTS as f64;
    q[0] += 0.8 * (f - 0.5);
    q[3] += 0.6 * ((3.0 * f).fract() - 0.5);
    q[6] += 4.0 * ((7.0 * f).fract() - 0.5);
    q
}

/// Damped least squares from `q0` in phases of falling orientation weight (level first, then giving way to
/// the position): the hand's tilt (deg) after the first phase that ends with the grip site within
/// `REACHED` of `target`, or none.
fn solve(env: &mut TaskEnv, q0: &[f64; 7], target: &[f64; 3], heading: Option<f64>) -> Option<f64> {
    let range = env.sim().handles().arm_range;
    let sim = env.sim_mut();
    let mut q = *q0;
    for w in ORIENTATION_WEIGHTS {
        for _ in 0..ITERATIONS {
            sim.set_arm_q(&q);
            sim.forward();
            let (p, g) = (sim.grip_pos(), sim.grip_mat());
            let rot = heading.map_or_else(|| level_error(&g), |psi| rotation_error(&grasp_orientation(psi), &g));
            let mut jac = sim.grip_jacobian();
            jac[3..].iter_mut().flatten().for_each(|v| *v *= w);
            let twist = [target[0] - p[0], target[1] - p[1], target[2] - p[2], w * rot[0], w * rot[1], w * rot[2]];
            let dq = dls_step(&jac, &twist, DAMPING);
            q = std::array::from_fn(|j| (q[j] + 0.5 * dq[j]).clamp(range[j][0], range[j][1]));
        }
        sim.set_arm_q(&q);
        sim.forward();
        let (p, g) = (sim.grip_pos(), sim.grip_mat());
        let err = ((p[0] - target[0]).powi(2) + (p[1] - target[1]).powi(2) + (p[2] - target[2]).powi(2)).sqrt();
        if err < REACHED {
            return Some((-g[8]).clamp(-1.0, 1.0).acos().to_degrees());
        }
    }
    None
}

/// The rotation vector that turns the grip site's z axis (the fingers' pointing) straight down.
fn level_error(g: &[f64; 9]) -> [f64; 3] {
    // z x (0, 0, -1)
    [-g[5], g[2], 0.0]
}

/// Row-major orientation of a hand pointing down whose fingers close square to the heading `psi` in the
/// table's plane: the z column straight down and the y column, the fingers' closing axis (as the scripted
/// orient stage takes it), along (sin psi, -cos psi); the x column is y x z.
fn grasp_orientation(psi: f64) -> [f64; 9] {
    let (x, y) = ([psi.cos(), psi.sin(), 0.0], [psi.sin(), -psi.cos(), 0.0]);
    [x[0], y[0], 0.0, x[1], y[1], 0.0, x[2], y[2], -1.0]
}
