//! `bench env`: environment step throughput against raw `mj_step` on the same model and start state.
use crate::config::EnvConfig;
use crate::env::TaskEnv;
use crate::task::TaskKind;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use skillchain_sim::SimError;
use std::time::Instant;

/// Result of one environment benchmark.
#[derive(Debug, Clone, Serialize)]
pub struct EnvBench {
    pub task: String,
    /// Control steps per second of `TaskEnv::step` + observation, with uniform random actions.
    pub env_steps_per_s: f64,
    /// Raw `mj_step` calls per second replaying the same controls from the same start state.
    pub physics_steps_per_s: f64,
    pub substeps: usize,
    /// env_steps_per_s * substeps / physics_steps_per_s (1.0 = no overhead beyond MuJoCo).
    pub overhead_ratio: f64,
}

/// Alternating rounds of each measurement; the best round of each counts (robust to a busy machine).
const ROUNDS: usize = 3;

/// Runs `steps` random-action env steps (one episode, no resets) from a seeded reset, recording every
/// substep's controls, then replays exactly those controls through plain `mj_step` from the same snapshot,
/// so both follow the same trajectory. Alternates the two [`ROUNDS`] times and keeps the best of each.
///
/// # Errors
/// Physics failures.
pub fn bench_env(task: TaskKind, steps: usize, seed: u64) -> Result<EnvBench, SimError> {
    let mut env = TaskEnv::new(task, EnvConfig::default())?;
    env.reset(seed);
    let start = env.snapshot();
    let substeps = env.sim().substeps();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let actions: Vec<[f64; 8]> = (0..steps).map(|_| std::array::from_fn(|_| rng.gen_range(-1.0..=1.0))).collect();
    let mut obs = Vec::with_capacity(task.obs_dim());
    let (mut env_time, mut raw_time) = (f64::MAX, f64::MAX);
    for _ in 0..ROUNDS {
        env.restore(&start)?;
        env.sim_mut().record_ctrl(true);
        let t0 = Instant::now();
        for a in &actions {
            env.step(a)?;
            env.observe_into(&env.quantities(), &mut obs);
        }
        env_time = env_time.min(t0.elapsed().as_secs_f64());
        let trace = env.sim_mut().record_ctrl(false).unwrap_or_default();
        env.restore(&start)?;
        let t1 = Instant::now();
        env.sim_mut().replay_raw(&trace);
        raw_time = raw_time.min(t1.elapsed().as_secs_f64());
    }
    let env_steps_per_s = steps as f64 / env_time;
    let physics_steps_per_s = (steps * substeps) as f64 / raw_time;
    Ok(EnvBench {
        task: task.name().into(),
        env_steps_per_s,
        physics_steps_per_s,
        substeps,
        overhead_ratio: env_steps_per_s * substeps as f64 / physics_steps_per_s,
    })
}
