//! Throughput benchmark of SAC updates against the GEMM roofline of the same process.

use std::time::Instant;

use rand::Rng;
use serde::Serialize;

use crate::buffer::{Batch, ReplayBuffer};
use crate::config::SacConfig;
use crate::error::SacError;
use crate::linalg::{gemm, View};
use crate::rng::{stream, Stream};
use crate::sac::Sac;

/// Side of the square GEMM used as the roofline reference.
pub const ROOFLINE_GEMM_SIZE: usize = 256;
/// Repetitions of the roofline GEMM; the best is kept.
pub const ROOFLINE_REPS: usize = 50;
/// Untimed updates before timing starts.
pub const WARMUP_UPDATES: usize = 10;
/// Timed updates are split into this many equal chunks; the median chunk gives `updates_per_s`.
pub const TIMING_CHUNKS: usize = 10;
/// Transitions of random data the benchmark buffer holds.
pub const BENCH_BUFFER: usize = 10_000;

/// Result of [`bench_sac`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SacBench {
    /// Full SAC updates per second: the median over [`TIMING_CHUNKS`] chunks of the timed updates
    /// (robust to bursts of other load on a shared machine).
    pub updates_per_s: f64,
    /// Updates per second over all timed updates (mean rate).
    pub updates_per_s_overall: f64,
    /// Best-of-reps GFLOP/s of a 256³ f32 GEMM with the networks' GEMM.
    pub gemm_gflops: f64,
    /// Analytic FLOPs of one update divided by the measured time per update, in GFLOP/s.
    pub update_gflops: f64,
    /// `update_gflops / gemm_gflops`.
    pub roofline_fraction: f64,
    /// Analytic FLOPs of one update (GFLOP).
    pub gflop_per_update: f64,
}

/// Best-of-[`ROOFLINE_REPS`] GFLOP/s of an `n × n × n` f32 GEMM.
pub fn gemm_gflops(n: usize) -> f64 {
    let mut rng = stream(0, Stream::Init);
    let a: Vec<f32> = (0..n * n).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let b: Vec<f32> = (0..n * n).map(|_| rng.gen_range(-1.0..1.0)).collect();
    let mut c = vec![0.0f32; n * n];
    let mut best = f64::INFINITY;
    for _ in 0..ROOFLINE_REPS {
        let t = Instant::now();
        gemm(&mut c, View::new(&a, n, n), View::new(&b, n, n));
        best = best.min(t.elapsed().as_secs_f64());
    }
    std::hint::black_box(&c);
    2.0 * (n * n * n) as f64 / best / 1e9
}

/// Times about `updates` (rounded up to a multiple of [`TIMING_CHUNKS`]) single-threaded SAC updates with hidden layers `[hidden, hidden]` on random replay
/// data.
pub fn bench_sac(hidden: usize, batch: usize, obs: usize, act: usize, updates: usize, seed: u64) -> Result<SacBench, SacError> {
    let cfg = SacConfig { hidden: vec![hidden, hidden], batch, buffer_size: BENCH_BUFFER.max(batch), ..SacConfig::default() };
    bench_sac_config(&cfg, obs, act, updates, seed)
}

/// [`bench_sac`] for an arbitrary configuration (e.g. with `parallel_critics`).
pub fn bench_sac_config(cfg: &SacConfig, obs: usize, act: usize, updates: usize, seed: u64) -> Result<SacBench, SacError> {
    let batch = cfg.batch;
    let mut sac = Sac::new(obs, act, cfg, seed)?;
    let mut rng = stream(seed, Stream::Sample);
    let mut buffer = ReplayBuffer::new(obs, act, cfg.buffer_size);
    let mut o = vec![0.0f32; obs];
    let mut a = vec![0.0f32; act];
    let mut o2 = vec![0.0f32; obs];
    for _ in 0..cfg.buffer_size {
        o.iter_mut().chain(o2.iter_mut()).for_each(|x| *x = rng.gen_range(-1.0..1.0));
        a.iter_mut().for_each(|x| *x = rng.gen_range(-1.0..1.0));
        buffer.push(&o, &a, rng.gen_range(-1.0..0.0), &o2, rng.gen_bool(0.01));
    }
    let mut b = Batch::new(batch, obs, act);
    for _ in 0..WARMUP_UPDATES {
        buffer.sample_into(&mut rng, &mut b);
        sac.update(&b)?;
    }
    let chunk = updates.div_ceil(TIMING_CHUNKS).max(1);
    let mut chunk_secs = Vec::with_capacity(TIMING_CHUNKS);
    for _ in 0..TIMING_CHUNKS {
        let t = Instant::now();
        for _ in 0..chunk {
            buffer.sample_into(&mut rng, &mut b);
            sac.update(&b)?;
        }
        chunk_secs.push(t.elapsed().as_secs_f64());
    }
    let overall = chunk_secs.iter().sum::<f64>() / (chunk * TIMING_CHUNKS) as f64;
    chunk_secs.sort_by(f64::total_cmp);
    let per_update = chunk_secs[TIMING_CHUNKS / 2] / chunk as f64;
    let gflop = sac.update_flops() / 1e9;
    let gemm = gemm_gflops(ROOFLINE_GEMM_SIZE);
    let update_gflops = gflop / per_update;
    Ok(SacBench { updates_per_s: 1.0 / per_update, updates_per_s_overall: 1.0 / overall, gemm_gflops: gemm, update_gflops, roofline_fraction: update_gflops / gemm, gflop_per_update: gflop })
}

/// Result of [`bench_checkpoint`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CheckpointBench {
    /// Transitions in the buffer at the timed checkpoints.
    pub transitions: usize,
    /// Transitions pushed between the two checkpoints of the incremental case.
    pub interval: usize,
    /// Seconds of a checkpoint that writes the whole buffer: the first one into a directory, and every
    /// one before the buffer went into segments.
    pub full_s: f64,
    /// Seconds of a checkpoint `interval` transitions after the previous one into the same directory.
    pub incremental_s: f64,
    /// Bytes the full checkpoint wrote.
    pub full_bytes: u64,
    /// Bytes the incremental checkpoint wrote.
    pub incremental_bytes: u64,
}

fn dir_bytes(dir: &std::path::Path) -> u64 {
    let Ok(entries) = std::fs::read_dir(dir) else { return 0 };
    entries.flatten().map(|e| if e.path().is_dir() { dir_bytes(&e.path()) } else { e.metadata().map_or(0, |m| m.len()) }).sum()
}

/// Times checkpoints of a trainer of configuration `cfg` whose buffer holds `transitions` random
/// transitions: a full one into a fresh directory, and an incremental one `interval` transitions after a
/// previous checkpoint; both under `scratch`, removed afterwards.
///
/// # Errors
/// An invalid configuration or file-system failures.
pub fn bench_checkpoint(cfg: &SacConfig, obs: usize, act: usize, transitions: usize, interval: usize, scratch: &std::path::Path) -> Result<CheckpointBench, Box<dyn std::error::Error + Send + Sync>> {
    let cfg = SacConfig { buffer_size: cfg.buffer_size.max(transitions), ..cfg.clone() };
    let mut t = crate::Trainer::new(obs, act, &cfg, 0)?;
    let mut rng = stream(0, Stream::Sample);
    let mut push = |t: &mut crate::Trainer, n: usize| {
        let (mut o, mut a, mut o2) = (vec![0.0f32; obs], vec![0.0f32; act], vec![0.0f32; obs]);
        for _ in 0..n {
            o.iter_mut().chain(o2.iter_mut()).chain(a.iter_mut()).for_each(|x| *x = rng.gen_range(-1.0..1.0));
            t.buffer.push(&o, &a, rng.gen_range(-1.0..0.0), &o2, false);
        }
    };
    let (incremental, full) = (scratch.join("incremental"), scratch.join("full"));
    push(&mut t, transitions.saturating_sub(interval));
    t.save_checkpoint(&incremental, true)?;
    let before = dir_bytes(&incremental);
    push(&mut t, interval.min(transitions));
    let clock = Instant::now();
    t.save_checkpoint(&incremental, true)?;
    let incremental_s = clock.elapsed().as_secs_f64();
    let incremental_bytes = dir_bytes(&incremental).saturating_sub(before);
    let mut fresh = t.clone();
    fresh.saved_segments = None;
    let clock = Instant::now();
    fresh.save_checkpoint(&full, true)?;
    let full_s = clock.elapsed().as_secs_f64();
    let full_bytes = dir_bytes(&full);
    for d in [&incremental, &full] {
        let _ = std::fs::remove_dir_all(d);
    }
    Ok(CheckpointBench { transitions, interval, full_s, incremental_s, full_bytes, incremental_bytes })
}
