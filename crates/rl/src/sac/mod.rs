//! The Soft Actor-Critic agent (Haarnoja et al. 2018, SAC-v2 with automatic temperature).

pub(crate) mod acting;
mod losses;
mod shards;
pub mod squash;
#[cfg(test)]
mod tests;

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::adam::{Adam, AdamParams};
use crate::buffer::Batch;
use crate::config::{EntropyCoef, SacConfig};
use crate::error::SacError;
use crate::mlp::{Mlp, MlpCache, MlpShape};
use crate::rng::{stream, Stream};
use acting::ActBuffers;
pub(crate) use acting::fill_normal;
use squash::{LogStdBounds, PolicySample};

/// Diagnostics of one gradient update.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct UpdateStats {
    /// Critic loss: batch mean of ½(Q1 − y)² + ½(Q2 − y)² (equals SB3's ½·ΣMSE).
    pub critic_loss: f32,
    /// Actor loss mean(α log π − min(Q1, Q2)) (last actor update if this one skipped it).
    pub actor_loss: f32,
    /// Temperature loss −mean(log α · (log π + target entropy)); 0 with a fixed α.
    pub alpha_loss: f32,
    /// α used in this update.
    pub alpha: f32,
    /// Batch mean of Q1(s, a) on the replayed actions.
    pub q_mean: f32,
    /// Batch mean of log π(a|s) of fresh policy samples (the entropy estimate is its negative).
    pub log_pi_mean: f32,
    /// Whether the actor and α were updated in this update (see `policy_delay`).
    pub actor_updated: bool,
}

/// Preallocated per-update buffers.
#[derive(Debug, Clone)]
pub(crate) struct Workspace {
    pub actor_b: MlpCache,
    /// Single-observation buffers of `act`.
    pub act_1: ActBuffers,
    pub critic_b: [MlpCache; 2],
    pub sample_b: PolicySample,
    /// Noise for the next-state actions of the critic target (`batch × act`).
    pub eps_next: Vec<f32>,
    /// Noise for the actor-loss actions (`batch × act`).
    pub eps_pi: Vec<f32>,
    /// Concatenated critic input (`batch × (obs + act)`).
    pub sa: Vec<f32>,
    /// Bellman targets y.
    pub y: Vec<f32>,
    /// ∂L/∂a of the actor loss (`batch × act`), each row from the critic that gave the min.
    pub d_act: Vec<f32>,
    /// Rows of the batch where critic `c` gave the min (preallocated capacity `batch`).
    pub min_rows: [Vec<usize>; 2],
    /// Activations of those rows, for the critic backward on the subset.
    pub sub_b: [MlpCache; 2],
    /// Critic inputs of those rows.
    pub sub_sa: [Vec<f32>; 2],
    /// ∂L/∂a of those rows.
    pub sub_d_act: [Vec<f32>; 2],
    /// ∂L/∂log π per row.
    pub d_logp: Vec<f32>,
    /// Activations of the anchor actor on the batch (see `SacConfig::anchor_weight`).
    pub anchor_b: MlpCache,
}

/// A trainable network: parameters, gradient buffer, optimiser.
#[derive(Debug, Clone)]
pub(crate) struct Trainable {
    pub net: Mlp,
    pub grads: Vec<f32>,
    pub adam: Adam,
}

impl Trainable {
    fn new(net: Mlp, hp: AdamParams) -> Self {
        let n = net.params.len();
        Trainable { net, grads: vec![0.0; n], adam: Adam::new(n, hp) }
    }

    fn step(&mut self) {
        self.adam.step(&mut self.net.params, &self.grads);
    }
}

/// The SAC agent: actor, twin critics with Polyak targets, temperature, optimisers and RNG streams.
#[derive(Debug, Clone)]
pub struct Sac {
    pub(crate) cfg: SacConfig,
    pub(crate) obs_dim: usize,
    pub(crate) act_dim: usize,
    pub(crate) bounds: LogStdBounds,
    pub(crate) target_entropy: f32,
    pub(crate) actor: Trainable,
    pub(crate) critics: [Trainable; 2],
    pub(crate) targets: [Mlp; 2],
    /// The actor the run was warm-started from, which `anchor_weight` keeps the actor's means near.
    pub(crate) anchor: Option<Mlp>,
    pub(crate) log_alpha: f32,
    /// Adam state of log α (`None` for a fixed α).
    pub(crate) alpha_adam: Option<Adam>,
    pub(crate) update_rng: ChaCha8Rng,
    pub(crate) act_rng: ChaCha8Rng,
    pub(crate) updates: u64,
    pub(crate) last_stats: UpdateStats,
    pub(crate) work: Workspace,
    /// The batch's shards with their own workspaces and gradients when `threads` > 1 (else empty).
    pub(crate) shards: Vec<shards::Shard>,
    /// The threads the shards run on (shared by clones; one update at a time).
    pub(crate) lanes: std::sync::Arc<crate::lanes::Lanes>,
}

/// Adam hyperparameters from the config at learning rate `lr`.
fn adam_params(cfg: &SacConfig, lr: f64) -> AdamParams {
    AdamParams { lr, beta1: cfg.adam_beta1, beta2: cfg.adam_beta2, eps: cfg.adam_eps }
}

impl Workspace {
    /// Buffers for batches of `b` rows.
    pub(crate) fn new(obs_dim: usize, act_dim: usize, b: usize, actor: &MlpShape, critic: &MlpShape) -> Self {
        let zeros = |n: usize| vec![0.0f32; n];
        Workspace {
            actor_b: MlpCache::new(actor, b),
            act_1: ActBuffers::new(actor, act_dim),
            critic_b: [MlpCache::new(critic, b), MlpCache::new(critic, b)],
            sample_b: PolicySample::new(b, act_dim),
            eps_next: zeros(b * act_dim),
            eps_pi: zeros(b * act_dim),
            sa: zeros(b * (obs_dim + act_dim)),
            y: zeros(b),
            d_act: zeros(b * act_dim),
            min_rows: [Vec::with_capacity(b), Vec::with_capacity(b)],
            sub_b: [MlpCache::new(critic, b), MlpCache::new(critic, b)],
            sub_sa: [zeros(b * (obs_dim + act_dim)), zeros(b * (obs_dim + act_dim))],
            sub_d_act: [zeros(b * act_dim), zeros(b * act_dim)],
            d_logp: zeros(b),
            anchor_b: MlpCache::new(actor, b),
        }
    }
}

impl Sac {
    /// Builds an agent with freshly initialised networks; all randomness derives from `seed`.
    pub fn new(obs_dim: usize, act_dim: usize, cfg: &SacConfig, seed: u64) -> Result<Sac, SacError> {
        cfg.validate()?;
        if obs_dim == 0 {
            return Err(SacError::ZeroDim { name: "obs_dim" });
        }
        if act_dim == 0 {
            return Err(SacError::ZeroDim { name: "act_dim" });
        }
        let mut init = stream(seed, Stream::Init);
        let actor_shape = MlpShape::new(obs_dim, &cfg.hidden, 2 * act_dim);
        let critic_shape = MlpShape::new(obs_dim + act_dim, &cfg.hidden, 1);
        let actor = Trainable::new(Mlp::new(actor_shape.clone(), &mut init), adam_params(cfg, cfg.actor_lr));
        let c0 = Mlp::new(critic_shape.clone(), &mut init);
        let c1 = Mlp::new(critic_shape.clone(), &mut init);
        let targets = [c0.clone(), c1.clone()];
        let critic_hp = adam_params(cfg, cfg.critic_lr);
        let shard_rows = shards::Shard::split_batch(cfg.batch, cfg.threads);
        let (log_alpha, alpha_adam, target_entropy) = match cfg.entropy {
            EntropyCoef::Fixed { alpha } => ((alpha as f32).ln(), None, 0.0),
            EntropyCoef::Auto { initial_alpha, target_entropy, lr } => (
                (initial_alpha as f32).ln(),
                Some(Adam::new(1, adam_params(cfg, lr))),
                target_entropy.unwrap_or(-(act_dim as f64)) as f32,
            ),
        };
        Ok(Sac {
            cfg: cfg.clone(),
            obs_dim,
            act_dim,
            bounds: LogStdBounds { min: cfg.log_std_min as f32, max: cfg.log_std_max as f32 },
            target_entropy,
            actor,
            critics: [Trainable::new(c0, critic_hp), Trainable::new(c1, critic_hp)],
            targets,
            anchor: None,
            log_alpha,
            alpha_adam,
            update_rng: stream(seed, Stream::Update),
            act_rng: stream(seed, Stream::Act),
            updates: 0,
            last_stats: UpdateStats::default(),
            work: Workspace::new(obs_dim, act_dim, cfg.batch, &actor_shape, &critic_shape),
            lanes: std::sync::Arc::new(crate::lanes::Lanes::new(shard_rows.len())),
            shards: shard_rows.into_iter().map(|rows| shards::Shard::new(obs_dim, act_dim, rows, &actor_shape, &critic_shape)).collect(),
        })
    }

    /// Chooses an action in [-1, 1]^act_dim; `deterministic` gives tanh(μ), otherwise a policy sample.
    pub fn act(&mut self, obs: &[f32], deterministic: bool) -> Vec<f32> {
        let mut out = vec![0.0; self.act_dim];
        self.act_into(obs, deterministic, &mut out);
        out
    }

    /// [`Sac::act`] writing into `out` (length `act_dim`) without allocating.
    ///
    /// # Panics
    /// If `obs.len() != obs_dim` or `out.len() != act_dim`.
    pub fn act_into(&mut self, obs: &[f32], deterministic: bool, out: &mut [f32]) {
        assert_eq!(obs.len(), self.obs_dim, "observation length");
        assert_eq!(out.len(), self.act_dim, "action length");
        let w = &mut self.work;
        w.act_1.act(&self.actor.net, self.bounds, &mut self.act_rng, obs, deterministic, out);
    }

    /// One SAC gradient update on `batch`: critics, then (every `policy_delay` updates, once
    /// `actor_warmup_updates` are done) actor and α, then Polyak averaging of the targets. α in all losses
    /// is its value at the start of the update.
    pub fn update(&mut self, batch: &Batch) -> Result<UpdateStats, SacError> {
        self.check_batch(batch)?;
        fill_normal(&mut self.update_rng, &mut self.work.eps_next);
        fill_normal(&mut self.update_rng, &mut self.work.eps_pi);
        let alpha = self.alpha();
        let sharded = !self.shards.is_empty();
        // The targets' Polyak move reads only the stepped critics, so it comes right after their step.
        let (critic_loss, q_mean) = if sharded {
            self.load_shards(batch);
            let out = self.sharded_critic_grads(alpha);
            self.sharded_critic_steps();
            out
        } else {
            self.critic_target(batch, alpha);
            let out = self.critic_grads(batch);
            self.critic_steps();
            let tau = self.cfg.tau as f32;
            for (t, c) in self.targets.iter_mut().zip(&self.critics) {
                t.polyak_from(&c.net, tau);
            }
            out
        };
        let mut stats = UpdateStats { critic_loss, q_mean, alpha, actor_updated: false, ..self.last_stats };
        let actor_due = self.updates >= self.cfg.actor_warmup_updates && self.updates.checked_rem(self.cfg.policy_delay as u64) == Some(0);
        if actor_due {
            let (actor_loss, log_pi_mean) = if sharded {
                self.sharded_actor_step(alpha)
            } else {
                let out = self.actor_grads(batch, alpha);
                self.actor.step();
                out
            };
            stats.alpha_loss = self.alpha_step(log_pi_mean);
            stats.actor_loss = actor_loss;
            stats.log_pi_mean = log_pi_mean;
            stats.actor_updated = true;
        }
        self.updates += 1;
        self.last_stats = stats;
        Ok(stats)
    }

    /// The read-only networks beside what the losses write: the workspace and the gradient buffers of
    /// the actor and of both critics.
    pub(crate) fn split(&mut self) -> (losses::Nets<'_>, &mut Workspace, &mut Vec<f32>, [&mut Vec<f32>; 2], &mut [shards::Shard]) {
        let Sac { cfg, actor, critics: [c0, c1], targets: [t0, t1], anchor, bounds, obs_dim, act_dim, work, shards, .. } = self;
        let anchor = anchor.as_ref().filter(|_| cfg.anchor_weight > 0.0).map(|a| (a, cfg.anchor_weight as f32));
        let nets = losses::Nets { actor: &actor.net, critics: [&c0.net, &c1.net], targets: [t0, t1], anchor, bounds: *bounds, obs_dim: *obs_dim, act_dim: *act_dim, gamma: cfg.gamma as f32, parallel: cfg.parallel_critics };
        (nets, work, &mut actor.grads, [&mut c0.grads, &mut c1.grads], shards)
    }

    /// Bellman targets of the whole batch into `work.y` (see [`losses::critic_target`]).
    pub(crate) fn critic_target(&mut self, batch: &Batch, alpha: f32) {
        let (nets, work, ..) = self.split();
        losses::critic_target(&nets, work, batch, alpha);
    }

    /// Critic loss and gradients of the whole batch (see [`losses::critic_grads`]). Returns (loss, mean Q1).
    pub(crate) fn critic_grads(&mut self, batch: &Batch) -> (f32, f32) {
        let (nets, work, _, [g0, g1], _) = self.split();
        losses::critic_grads(&nets, work, batch, [g0, g1], 1.0 / batch.size as f32)
    }

    /// Actor loss and gradients of the whole batch (see [`losses::actor_grads`]). Returns (loss, mean log π).
    pub(crate) fn actor_grads(&mut self, batch: &Batch, alpha: f32) -> (f32, f32) {
        let (nets, work, grads, ..) = self.split();
        losses::actor_grads(&nets, work, batch, grads, alpha, 1.0 / batch.size as f32)
    }

    /// Adam steps of both critics.
    pub(crate) fn critic_steps(&mut self) {
        let [t0, t1] = &mut self.critics;
        losses::run_pair(self.cfg.parallel_critics, [t0, t1], |c| c.step());
    }

    /// Checks the batch against the agent's dimensions and configured batch size.
    fn check_batch(&self, batch: &Batch) -> Result<(), SacError> {
        let checks = [("batch size", self.cfg.batch, batch.size), ("obs_dim", self.obs_dim, batch.obs_dim), ("act_dim", self.act_dim, batch.act_dim)];
        for (what, expected, got) in checks {
            if expected != got {
                return Err(SacError::BatchShape { what, expected, got });
            }
        }
        Ok(())
    }

    /// Takes one Adam step on log α (if automatic) and returns the temperature loss.
    fn alpha_step(&mut self, log_pi_mean: f32) -> f32 {
        let Some(adam) = self.alpha_adam.as_mut() else { return 0.0 };
        let (loss, grad) = losses::alpha_loss_grad(self.log_alpha, log_pi_mean, self.target_entropy);
        let mut p = [self.log_alpha];
        adam.step(&mut p, &[grad]);
        self.log_alpha = p[0];
        loss
    }

    /// Current temperature α = exp(log α).
    pub fn alpha(&self) -> f32 {
        self.log_alpha.exp()
    }

    /// Makes the current actor the anchor of `anchor_weight` (done by a warm start).
    pub(crate) fn set_anchor(&mut self) {
        self.anchor = Some(self.actor.net.clone());
    }

    /// Gradient updates performed so far.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action width.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// The configuration the agent was built with.
    pub fn config(&self) -> &SacConfig {
        &self.cfg
    }

    /// Flat actor parameters (layout in [`crate::mlp`]).
    pub fn actor_params(&self) -> &[f32] {
        &self.actor.net.params
    }

    /// Flat parameters of critic `i` (0 or 1) and of its target.
    pub fn critic_params(&self, i: usize) -> (&[f32], &[f32]) {
        (&self.critics[i].net.params, &self.targets[i].params)
    }

    /// Algorithmic FLOPs of one full update (critic target, critic step, actor step; α is negligible),
    /// counting 2·m·n·k per GEMM: forward = F, backward with parameter gradients = 2F, input-gradient
    /// backward ≈ F per critic. (The implementation runs the actor-step critic backward only on the rows
    /// where each critic gave the min, so it executes about 6% fewer FLOPs than counted here.)
    pub fn update_flops(&self) -> f64 {
        let b = self.cfg.batch;
        let fa = self.actor.net.shape().forward_flops(b);
        let fc = self.critics[0].net.shape().forward_flops(b);
        let target = fa + 2.0 * fc;
        let critic = 2.0 * (fc + 2.0 * fc);
        let actor = fa + 2.0 * fc + 2.0 * fc + 2.0 * fa;
        target + critic + actor
    }
}

