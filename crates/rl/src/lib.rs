//! Learning layer: Soft Actor-Critic (Haarnoja et al. 2018), replay buffer, checkpoints.
//! It sees environments only through the [`Env`] trait and knows nothing of MuJoCo.
//!
//! - [`Sac`]: the agent (tanh-squashed Gaussian actor, twin critics with Polyak targets, automatic or
//!   fixed temperature, Adam), built from a validated [`SacConfig`]; `act`, `act_into`, `update`.
//! - [`ReplayBuffer`] / [`Batch`]: preallocated ring buffer and reusable minibatch.
//! - [`Trainer`]: step-wise off-policy loop over any [`Env`], with exact checkpoint/resume
//!   ([`Trainer::save_checkpoint`], [`Trainer::load_checkpoint`], [`Trainer::resume`]).
//! - [`Policy`]: inference-only actor loaded from [`Sac::export_policy`] files.
//! - [`bench_sac`]: update throughput against the GEMM roofline.
//!
//! Networks are hand-written MLPs over faer's single-threaded f32 GEMM ([`linalg`], [`mlp`]); an
//! update allocates nothing. All randomness comes from ChaCha8 streams of one master seed ([`rng`]),
//! so equal seeds give bit-identical runs on the same machine and build.
#![warn(missing_docs)]
pub mod adam;
pub mod bench;
pub mod buffer;
pub mod config;
pub mod env;
pub mod error;
pub mod lanes;
pub mod linalg;
pub mod mlp;
pub mod rng;
pub mod sac;

pub use buffer::{Batch, ReplayBuffer};
pub use config::{EntropyCoef, SacConfig};
pub use env::{Env, StepResult};
pub use error::{CheckpointError, ConfigError, SacError, TrainError};
pub use sac::{Sac, UpdateStats};
pub use bench::{bench_checkpoint, bench_sac, bench_sac_config, CheckpointBench, SacBench};
#[cfg(test)]
pub(crate) mod testutil;
pub mod toy;
pub mod trainer;
pub use trainer::{evaluate, Counters, EpisodeSummary, Trainer};
pub mod checkpoint;
pub use checkpoint::{CheckpointMeta, Segment, CHECKPOINT_FILE, CHECKPOINT_FORMAT_VERSION, CHECKPOINT_META_FILE, SEGMENT_DIR};
pub mod policy;
pub use policy::{Policy, PolicyMeta, POLICY_FORMAT_VERSION};
