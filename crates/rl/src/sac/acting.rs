//! Acting: one action from the actor for one observation, without allocating (training and shipped
//! policies share it), and the standard-normal noise SAC samples with.
use super::squash::{LogStdBounds, PolicySample};
use crate::mlp::{Mlp, MlpCache, MlpShape};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Single-observation buffers for computing actions without allocating.
#[derive(Debug, Clone)]
pub(crate) struct ActBuffers {
    cache: MlpCache,
    sample: PolicySample,
}

impl ActBuffers {
    /// Buffers for an actor of `shape` with `act_dim` actions.
    pub fn new(shape: &MlpShape, act_dim: usize) -> Self {
        ActBuffers { cache: MlpCache::new(shape, 1), sample: PolicySample::new(1, act_dim) }
    }

    /// One action from `actor`: tanh(μ) if `deterministic`, else a squashed-Gaussian sample.
    pub fn act(&mut self, actor: &Mlp, bounds: LogStdBounds, rng: &mut ChaCha8Rng, obs: &[f32], deterministic: bool, out: &mut [f32]) {
        actor.forward(obs, &mut self.cache);
        let head = self.cache.output();
        if deterministic {
            let act_dim = out.len();
            for (o, &m) in out.iter_mut().zip(&head[..act_dim]) {
                *o = m.tanh();
            }
        } else {
            fill_normal(rng, &mut self.sample.eps);
            self.sample.compute(head, bounds);
            out.copy_from_slice(&self.sample.action);
        }
    }
}

/// Fills `out` with standard-normal samples.
pub(crate) fn fill_normal(rng: &mut ChaCha8Rng, out: &mut [f32]) {
    for x in out {
        *x = rng.sample(StandardNormal);
    }
}
