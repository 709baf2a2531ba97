//! Hyperparameters of Soft Actor-Critic, with documented defaults and validation.

use serde::{Deserialize, Serialize};

use crate::error::ConfigError;

/// How the entropy temperature α is chosen.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "snake_case")]
pub enum EntropyCoef {
    /// A constant temperature α (SAC-v1 style).
    Fixed {
        /// The temperature; must be ≥ 0.
        alpha: f64,
    },
    /// Automatic tuning of log α by gradient descent toward a target entropy (SAC-v2).
    Auto {
        /// α at the start of training (log α is initialised to its logarithm).
        initial_alpha: f64,
        /// Target entropy; `None` means the usual heuristic −|A| (minus the action dimension).
        target_entropy: Option<f64>,
        /// Adam learning rate of log α.
        lr: f64,
    },
}

impl Default for EntropyCoef {
    /// `Auto { initial_alpha: 1.0, target_entropy: None (−|A|), lr: 3e-4 }` (SB3's `"auto"`).
    fn default() -> Self {
        EntropyCoef::Auto { initial_alpha: 1.0, target_entropy: None, lr: 3e-4 }
    }
}

/// Soft Actor-Critic configuration. Every field has a default (see [`SacConfig::default`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SacConfig {
    /// Hidden layer widths shared by actor and critics. Default `[256, 256]`.
    pub hidden: Vec<usize>,
    /// Minibatch size per gradient update. Default 256.
    pub batch: usize,
    /// Actor Adam learning rate. Default 3e-4.
    pub actor_lr: f64,
    /// Critic Adam learning rate (both critics). Default 3e-4.
    pub critic_lr: f64,
    /// Discount factor, in [0, 1). Default 0.99.
    pub gamma: f64,
    /// Polyak coefficient of the target critics, in (0, 1]: θ̄ ← τθ + (1−τ)θ̄. Default 0.005.
    pub tau: f64,
    /// Replay buffer capacity in transitions. Default 1_000_000.
    pub buffer_size: usize,
    /// Environment steps taken with uniform random actions before the policy acts; updates start once
    /// the buffer holds max(batch, learning_starts) transitions. Default 5000.
    pub learning_starts: usize,
    /// Gradient updates per environment step (update-to-data ratio). Default 1.
    pub updates_per_step: usize,
    /// Actor and α are updated every `policy_delay` critic updates. Default 1 (every update).
    pub policy_delay: usize,
    /// Critic-only updates at the start of training: the actor and α are first updated once this many
    /// updates are done. Meant for an actor warm-started from a trained policy ([`crate::Trainer::warm_start`]),
    /// which an untrained critic would otherwise pull away from what it does well. Default 0.
    pub actor_warmup_updates: u64,
    /// Weight λ of an added actor-loss term λ·mean over the batch of ‖μ(s) − μ₀(s)‖², μ the actor's pre-tanh
    /// action mean and μ₀ that of the actor a warm start began from (a behaviour-cloning anchor in the
    /// manner of TD3+BC), so that fine-tuning with fresh critics improves on the trained actor instead of
    /// drifting away from it. No effect without a warm start. Default 0.
    pub anchor_weight: f64,
    /// Run the two critics' forward/backward passes on two threads (`std::thread::scope`). Results are
    /// bit-identical to the sequential path; worth it only when a second core is free. Default false.
    pub parallel_critics: bool,
    /// Threads of a gradient update: K > 1 splits the batch into K shards computed side by side and sums
    /// their gradients (data parallelism; `sac/shards.rs`). The same math as one thread up to the order of
    /// float additions, so a fixed count replays bit for bit but K gives other bits than 1. 1.7-1.9x the
    /// updates/s of 1 on a free 2-core machine (`benchmarks/RESULTS.md`); the helper threads spin between
    /// phases, so leave it at 1 when other runs share the cores. Default 1, with which the shipped policies
    /// were trained.
    pub threads: usize,
    /// Entropy temperature mode. Default automatic (see [`EntropyCoef::default`]).
    pub entropy: EntropyCoef,
    /// Lower bound of the actor's log standard deviation. Default −5 (CleanRL).
    pub log_std_min: f64,
    /// Upper bound of the actor's log standard deviation. Default 2 (CleanRL).
    pub log_std_max: f64,
    /// Adam β1. Default 0.9.
    pub adam_beta1: f64,
    /// Adam β2. Default 0.999.
    pub adam_beta2: f64,
    /// Adam ε. Default 1e-8.
    pub adam_eps: f64,
}

impl Default for SacConfig {
    fn default() -> Self {
        SacConfig {
            hidden: vec![256, 256],
            batch: 256,
            actor_lr: 3e-4,
            critic_lr: 3e-4,
            gamma: 0.99,
            tau: 0.005,
            buffer_size: 1_000_000,
            learning_starts: 5000,
            updates_per_step: 1,
            policy_delay: 1,
            actor_warmup_updates: 0,
            anchor_weight: 0.0,
            parallel_critics: false,
            threads: 1,
            entropy: EntropyCoef::default(),
            log_std_min: -5.0,
            log_std_max: 2.0,
            adam_beta1: 0.9,
            adam_beta2: 0.999,
            adam_eps: 1e-8,
        }
    }
}

/// Checks that a learning rate is finite and positive.
fn check_lr(field: &'static str, value: f64) -> Result<(), ConfigError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::OutOfRange { field, value, expected: "finite and > 0" })
    }
}

/// Estimated memory of a SAC learner, bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MemoryEstimate {
    /// Replay buffer: observation, next observation, action, reward and terminal flag per transition (f32).
    pub replay_buffer: u128,
    /// Actor, twin critics and their targets, with gradients and Adam's two moments, and one minibatch's
    /// activations.
    pub networks: u128,
}

impl MemoryEstimate {
    /// Replay buffer plus networks.
    pub fn total(&self) -> u128 {
        self.replay_buffer + self.networks
    }
}

impl SacConfig {
    /// The memory this learner allocates for `obs_dim`-sized observations and `act_dim`-sized actions, in
    /// exact integer arithmetic (absurd sizes do not overflow).
    pub fn memory_estimate(&self, obs_dim: usize, act_dim: usize) -> MemoryEstimate {
        const F32: u128 = 4;
        let row = 2 * obs_dim as u128 + act_dim as u128 + 2;
        let replay_buffer = self.buffer_size as u128 * row * F32;
        let params = |input: usize, output: usize| -> u128 {
            let dims: Vec<u128> = std::iter::once(input).chain(self.hidden.iter().copied()).chain(std::iter::once(output)).map(|d| d as u128).collect();
            dims.windows(2).map(|w| w[0] * w[1] + w[1]).sum()
        };
        let actor = params(obs_dim, 2 * act_dim);
        let critic = params(obs_dim + act_dim, 1);
        // Trained nets carry parameters, gradients and two Adam moments; the two target critics only parameters.
        let weights = 4 * (actor + 2 * critic) + 2 * critic;
        // Forward outputs and backward deltas of every layer for one minibatch, for the actor and both critics.
        let width: u128 = self.hidden.iter().map(|&h| h as u128).sum::<u128>() + obs_dim as u128 + 2 * act_dim as u128;
        let activations = 3 * 2 * self.batch as u128 * width;
        MemoryEstimate { replay_buffer, networks: (weights + activations) * F32 }
    }

    /// Validates every field; the error names the first offending field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if self.hidden.is_empty() {
            return Err(ConfigError::EmptyHidden);
        }
        if let Some(index) = self.hidden.iter().position(|&h| h == 0) {
            return Err(ConfigError::ZeroHiddenWidth { index });
        }
        for (field, value) in [("batch", self.batch), ("updates_per_step", self.updates_per_step), ("policy_delay", self.policy_delay), ("threads", self.threads)] {
            if value == 0 {
                return Err(ConfigError::Zero { field });
            }
        }
        if self.buffer_size < self.batch {
            return Err(ConfigError::BufferSmallerThanBatch { buffer_size: self.buffer_size, batch: self.batch });
        }
        check_lr("actor_lr", self.actor_lr)?;
        check_lr("critic_lr", self.critic_lr)?;
        if !(self.gamma >= 0.0 && self.gamma < 1.0) {
            return Err(ConfigError::OutOfRange { field: "gamma", value: self.gamma, expected: "[0, 1)" });
        }
        if !(self.tau > 0.0 && self.tau <= 1.0) {
            return Err(ConfigError::OutOfRange { field: "tau", value: self.tau, expected: "(0, 1]" });
        }
        if !(self.log_std_min.is_finite() && self.log_std_max.is_finite() && self.log_std_min < self.log_std_max) {
            return Err(ConfigError::OutOfRange { field: "log_std_min", value: self.log_std_min, expected: "finite and < log_std_max" });
        }
        if !(self.adam_beta1 >= 0.0 && self.adam_beta1 < 1.0) {
            return Err(ConfigError::OutOfRange { field: "adam_beta1", value: self.adam_beta1, expected: "[0, 1)" });
        }
        if !(self.adam_beta2 >= 0.0 && self.adam_beta2 < 1.0) {
            return Err(ConfigError::OutOfRange { field: "adam_beta2", value: self.adam_beta2, expected: "[0, 1)" });
        }
        if !(self.anchor_weight.is_finite() && self.anchor_weight >= 0.0) {
            return Err(ConfigError::OutOfRange { field: "anchor_weight", value: self.anchor_weight, expected: "finite and >= 0" });
        }
        if !(self.adam_eps.is_finite() && self.adam_eps > 0.0) {
            return Err(ConfigError::OutOfRange { field: "adam_eps", value: self.adam_eps, expected: "finite and > 0" });
        }
        self.validate_entropy()
    }

    /// Validates the entropy-coefficient settings.
    fn validate_entropy(&self) -> Result<(), ConfigError> {
        match self.entropy {
            EntropyCoef::Fixed { alpha } if !(alpha.is_finite() && alpha >= 0.0) => {
                Err(ConfigError::OutOfRange { field: "entropy.alpha", value: alpha, expected: "finite and >= 0" })
            }
            EntropyCoef::Auto { initial_alpha, target_entropy, lr } => {
                if !(initial_alpha.is_finite() && initial_alpha > 0.0) {
                    return Err(ConfigError::OutOfRange { field: "entropy.initial_alpha", value: initial_alpha, expected: "finite and > 0" });
                }
                if let Some(t) = target_entropy.filter(|t| !t.is_finite()) {
                    return Err(ConfigError::OutOfRange { field: "entropy.target_entropy", value: t, expected: "finite" });
                }
                check_lr("entropy.lr", lr)
            }
            EntropyCoef::Fixed { .. } => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_documented_values_and_valid() {
        let c = SacConfig::default();
        assert_eq!((c.hidden.clone(), c.batch, c.buffer_size, c.learning_starts), (vec![256, 256], 256, 1_000_000, 5000));
        assert_eq!((c.gamma, c.tau, c.actor_lr, c.critic_lr), (0.99, 0.005, 3e-4, 3e-4));
        c.validate().expect("defaults are valid");
    }

    #[test]
    fn validation_names_the_offending_field() {
        let base = SacConfig::default();
        let field = |c: SacConfig| match c.validate() {
            Err(ConfigError::OutOfRange { field, .. }) | Err(ConfigError::Zero { field }) => field.to_string(),
            Err(e) => e.to_string(),
            Ok(()) => "ok".to_string(),
        };
        assert_eq!(field(SacConfig { batch: 0, ..base.clone() }), "batch");
        assert_eq!(field(SacConfig { tau: 0.0, ..base.clone() }), "tau");
        assert_eq!(field(SacConfig { tau: 1.5, ..base.clone() }), "tau");
        assert_eq!(field(SacConfig { gamma: 1.0, ..base.clone() }), "gamma");
        assert_eq!(field(SacConfig { actor_lr: -1.0, ..base.clone() }), "actor_lr");
        assert_eq!(field(SacConfig { critic_lr: 0.0, ..base.clone() }), "critic_lr");
        assert_eq!(field(SacConfig { anchor_weight: -1.0, ..base.clone() }), "anchor_weight");
        assert_eq!(field(SacConfig { entropy: EntropyCoef::Auto { initial_alpha: 1.0, target_entropy: None, lr: 0.0 }, ..base.clone() }), "entropy.lr");
        assert_eq!(SacConfig { hidden: vec![], ..base.clone() }.validate(), Err(ConfigError::EmptyHidden));
        assert_eq!(SacConfig { buffer_size: 10, ..base.clone() }.validate(), Err(ConfigError::BufferSmallerThanBatch { buffer_size: 10, batch: 256 }));
        assert_eq!(field(SacConfig { tau: 1.0, gamma: 0.0, ..base }), "ok");
    }

    #[test]
    fn serde_round_trips_fills_defaults_and_rejects_unknown_fields() {
        let c = SacConfig { entropy: EntropyCoef::Fixed { alpha: 0.1 }, ..SacConfig::default() };
        let back: SacConfig = serde_json::from_str(&serde_json::to_string(&c).expect("serialise")).expect("parse");
        assert_eq!(back, c);
        let partial: SacConfig = serde_json::from_str(r#"{"batch": 64}"#).expect("partial config");
        assert_eq!(partial, SacConfig { batch: 64, ..SacConfig::default() });
        assert!(serde_json::from_str::<SacConfig>(r#"{"batch_size": 64}"#).is_err());
    }

    #[test]
    fn memory_estimate_counts_the_buffer_rows_and_every_network_copy() {
        let c = SacConfig { hidden: vec![4], buffer_size: 10, batch: 1, ..SacConfig::default() };
        let m = c.memory_estimate(2, 1);
        // 10 rows of (2 + 2 + 1 + 2) f32.
        assert_eq!(m.replay_buffer, 10 * 7 * 4);
        // Actor 2-4-2: 22 parameters; critic 3-4-1: 21. 4 copies (params, grads, 2 moments) of the actor and
        // both critics, plus the 2 target critics: 4 * 64 + 42 = 298; activations 3 nets * 2 * (4 + 2 + 2) = 48.
        assert_eq!(m.networks, (298 + 48) * 4);
        let huge = SacConfig { hidden: vec![100_000, 100_000], ..SacConfig::default() }.memory_estimate(57, 8);
        assert!(huge.networks > 100 * (1u128 << 30), "about 40 GB of parameters alone, times the copies");
    }
}
