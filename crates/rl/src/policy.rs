//! Inference-only policies: a small export of the actor for shipping trained skills.

use std::path::Path;

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::checkpoint::io::{parse_json, read_file, TensorReader, TensorSet};
use crate::error::CheckpointError;
use crate::mlp::{Mlp, MlpShape};
use crate::rng::{stream, Stream};
use crate::sac::squash::LogStdBounds;
use crate::sac::acting::ActBuffers;
use crate::sac::Sac;

/// Format version of policy files.
pub const POLICY_FORMAT_VERSION: u32 = 1;
/// safetensors metadata key holding [`PolicyMeta`] as JSON.
const POLICY_META_KEY: &str = "skillchain_policy";
/// Tensor-name prefix of the actor layers.
const ACTOR_PREFIX: &str = "actor";

/// What a policy file records besides the actor weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PolicyMeta {
    /// [`POLICY_FORMAT_VERSION`] at write time.
    pub format_version: u32,
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// Hidden layer widths.
    pub hidden: Vec<usize>,
    /// Lower log-std bound of the squashed Gaussian.
    pub log_std_min: f32,
    /// Upper log-std bound of the squashed Gaussian.
    pub log_std_max: f32,
}

/// A trained actor for inference only.
#[derive(Debug, Clone)]
pub struct Policy {
    meta: PolicyMeta,
    actor: Mlp,
    buffers: ActBuffers,
    rng: ChaCha8Rng,
}

impl Policy {
    /// Loads a policy file written by [`Sac::export_policy`]; stochastic actions use noise stream
    /// `seed`.
    pub fn load(path: &Path, seed: u64) -> Result<Policy, CheckpointError> {
        let bytes = read_file(path)?;
        let reader = TensorReader::parse(&bytes, path, POLICY_META_KEY)?;
        let meta: PolicyMeta = parse_json(reader.meta(POLICY_META_KEY, path)?, path)?;
        if meta.format_version != POLICY_FORMAT_VERSION {
            return Err(CheckpointError::Version { found: meta.format_version, expected: POLICY_FORMAT_VERSION });
        }
        let shape = MlpShape::new(meta.obs_dim, &meta.hidden, 2 * meta.act_dim);
        let mut params = vec![0.0; shape.n_params()];
        reader.net_into(ACTOR_PREFIX, &shape, &mut params)?;
        let actor = Mlp::from_params(shape.clone(), params).expect("parameter count matches the shape");
        Ok(Policy {
            buffers: ActBuffers::new(&shape, meta.act_dim),
            rng: stream(seed, Stream::Act),
            actor,
            meta,
        })
    }

    /// An action in [-1, 1]^act_dim for `obs`.
    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> Vec<f32> {
        let mut out = vec![0.0; self.meta.act_dim];
        self.act_into(obs, deterministic, &mut out);
        out
    }

    /// [`Policy::act`] into `out` without allocating.
    ///
    /// # Panics
    /// If `obs` or `out` have the wrong length.
    pub fn act_into(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) {
        assert_eq!(obs.len(), self.meta.obs_dim, "observation length");
        assert_eq!(out.len(), self.meta.act_dim, "action length");
        let bounds = LogStdBounds { min: self.meta.log_std_min, max: self.meta.log_std_max };
        self.buffers.act(&self.actor, bounds, &mut self.rng, obs, deterministic, out);
    }

    /// Dimensions and architecture of the policy.
    pub fn meta(&self) -> &PolicyMeta {
        &self.meta
    }

    /// Flat actor parameters (layout in [`crate::mlp`]).
    pub fn actor_params(&self) -> &[f32] {
        &self.actor.params
    }
}

impl Sac {
    /// Writes the actor alone (weights, dimensions, hidden sizes) as one small safetensors file,
    /// atomically.
    pub fn export_policy(&self, path: &Path) -> Result<(), CheckpointError> {
        let meta = PolicyMeta {
            format_version: POLICY_FORMAT_VERSION,
            obs_dim: self.obs_dim,
            act_dim: self.act_dim,
            hidden: self.cfg.hidden.clone(),
            log_std_min: self.bounds.min,
            log_std_max: self.bounds.max,
        };
        let json = serde_json::to_string(&meta).map_err(|e| CheckpointError::Corrupt { path: path.to_path_buf(), reason: e.to_string() })?;
        let mut set = TensorSet::default();
        set.net(ACTOR_PREFIX, self.actor.net.shape(), &self.actor.net.params);
        set.write_atomic(POLICY_META_KEY, &json, path)
    }
}
