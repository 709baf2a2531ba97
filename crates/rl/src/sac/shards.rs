//! Data-parallel updates (`sac.threads` = K > 1): the batch's rows split into K contiguous shards, each
//! shard's critic target, critic gradients and actor gradients computed on its own lane (`crate::lanes`)
//! with its own workspace; then the shards' gradients summed in shard order and the Adam steps and
//! Polyak moves taken range by range on the lanes. Each shard weighs its rows by 1 / (whole batch), so
//! the sum is the batch's gradient; only the order of float additions differs from one thread, so a
//! fixed K replays bit for bit and K = 1 keeps the single-thread results exactly. The noise is drawn for
//! the whole batch first, as with one thread.
use super::losses;
use super::{Sac, Trainable, Workspace};
use crate::adam::AdamStep;
use crate::buffer::Batch;
use crate::mlp::{polyak, Mlp, MlpShape};
use std::sync::Arc;

/// One shard: its rows of the batch and noise, its workspace, its gradients.
#[derive(Debug, Clone)]
pub(crate) struct Shard {
    pub(crate) batch: Batch,
    pub(crate) work: Workspace,
    pub(crate) actor: Vec<f32>,
    critics: [Vec<f32>; 2],
    /// The last phase's (loss, mean) share.
    out: (f32, f32),
}

impl Shard {
    /// Rows per shard for a batch of `batch` rows on `threads` threads: empty (no sharding) for one
    /// thread or a batch too small to split, else `min(threads, batch)` near-equal shards.
    pub(crate) fn split_batch(batch: usize, threads: usize) -> Vec<usize> {
        let k = threads.min(batch);
        if k <= 1 {
            return Vec::new();
        }
        (0..k).map(|i| batch / k + usize::from(i < batch % k)).collect()
    }

    pub(crate) fn new(obs_dim: usize, act_dim: usize, rows: usize, actor: &MlpShape, critic: &MlpShape) -> Self {
        Shard {
            batch: Batch::new(rows, obs_dim, act_dim),
            work: Workspace::new(obs_dim, act_dim, rows, actor, critic),
            actor: vec![0.0; actor.n_params()],
            critics: [vec![0.0; critic.n_params()], vec![0.0; critic.n_params()]],
            out: (0.0, 0.0),
        }
    }

    /// Both critics' gradients of this shard, one after the other (tests).
    #[cfg(test)]
    pub(crate) fn critic_grads(&self) -> Vec<f32> {
        self.critics.iter().flatten().copied().collect()
    }

    /// Copies rows `start..start + rows` of `batch` and of the update's noise into the shard.
    fn load(&mut self, batch: &Batch, start: usize, eps_next: &[f32], eps_pi: &[f32]) {
        let end = start + self.batch.size;
        let (o, a) = (batch.obs_dim, batch.act_dim);
        let span = |width: usize| start * width..end * width;
        self.batch.obs.copy_from_slice(&batch.obs[span(o)]);
        self.batch.next_obs.copy_from_slice(&batch.next_obs[span(o)]);
        self.batch.action.copy_from_slice(&batch.action[span(a)]);
        self.batch.reward.copy_from_slice(&batch.reward[start..end]);
        self.batch.terminated.copy_from_slice(&batch.terminated[start..end]);
        self.work.eps_next.copy_from_slice(&eps_next[span(a)]);
        self.work.eps_pi.copy_from_slice(&eps_pi[span(a)]);
    }
}

/// `dst` = the sum of `parts` in order.
fn sum_into(dst: &mut [f32], parts: &[&[f32]]) {
    if let Some((first, rest)) = parts.split_first() {
        dst.copy_from_slice(first);
        for p in rest {
            dst.iter_mut().zip(*p).for_each(|(d, x)| *d += x);
        }
    }
}

/// One range of a network's parameters: the shards' gradients summed into its gradient buffer, the Adam
/// step, and (for a critic) its target's Polyak move toward the stepped parameters.
struct StepRange<'a> {
    params: &'a mut [f32],
    grads: &'a mut [f32],
    m: &'a mut [f32],
    v: &'a mut [f32],
    parts: Vec<&'a [f32]>,
    target: Option<&'a mut [f32]>,
    step: AdamStep,
    tau: f32,
}

impl StepRange<'_> {
    fn run(&mut self) {
        sum_into(self.grads, &self.parts);
        self.step.apply(self.params, self.grads, self.m, self.v);
        if let Some(target) = self.target.as_deref_mut() {
            polyak(target, self.params, self.tau);
        }
    }
}

/// Cuts a network's step into `pieces` ranges (see [`StepRange`]).
fn step_ranges<'a>(net: &'a mut Trainable, parts: Vec<&'a [f32]>, target: Option<&'a mut Mlp>, tau: f32, pieces: usize) -> Vec<StepRange<'a>> {
    let step = net.adam.begin_step();
    let size = net.net.params.len().div_ceil(pieces).max(1);
    let mut part_chunks: Vec<_> = parts.into_iter().map(|p| p.chunks(size)).collect();
    let mut target_chunks = target.map(|t| t.params.chunks_mut(size));
    let moments = net.adam.m.chunks_mut(size).zip(net.adam.v.chunks_mut(size));
    net.net.params.chunks_mut(size).zip(net.grads.chunks_mut(size)).zip(moments).map(|((params, grads), (m, v))| StepRange {
        params,
        grads,
        m,
        v,
        parts: part_chunks.iter_mut().map(|c| c.next().expect("equal lengths")).collect(),
        target: target_chunks.as_mut().map(|c| c.next().expect("equal lengths")),
        step,
        tau,
    }).collect()
}

impl Sac {
    /// Copies the batch's rows and the update's noise into the shards.
    pub(crate) fn load_shards(&mut self, batch: &Batch) {
        let mut start = 0;
        for shard in &mut self.shards {
            shard.load(batch, start, &self.work.eps_next, &self.work.eps_pi);
            start += shard.batch.size;
        }
    }

    /// Critic targets, losses and gradients on the shards. Returns (loss, mean Q1) of the whole batch.
    pub(crate) fn sharded_critic_grads(&mut self, alpha: f32) -> (f32, f32) {
        let inv_n = 1.0 / self.cfg.batch as f32;
        let lanes = Arc::clone(&self.lanes);
        let (nets, _, _, _, shards) = self.split();
        lanes.run(shards, &|_, s| {
            losses::critic_target(&nets, &mut s.work, &s.batch, alpha);
            let [c0, c1] = &mut s.critics;
            s.out = losses::critic_grads(&nets, &mut s.work, &s.batch, [c0, c1], inv_n);
        });
        shards.iter().fold((0.0, 0.0), |(l, q), s| (l + s.out.0, q + s.out.1))
    }

    /// Both critics' steps from the shards' summed gradients, then their targets' Polyak moves.
    pub(crate) fn sharded_critic_steps(&mut self) {
        let (pieces, tau, lanes) = (self.shards.len(), self.cfg.tau as f32, Arc::clone(&self.lanes));
        let Sac { critics: [c0, c1], targets: [t0, t1], shards, .. } = self;
        let parts = |i: usize| shards.iter().map(|s| s.critics[i].as_slice()).collect::<Vec<_>>();
        let mut ranges = step_ranges(c0, parts(0), Some(t0), tau, pieces);
        ranges.extend(step_ranges(c1, parts(1), Some(t1), tau, pieces));
        lanes.run(&mut ranges, &|_, r| r.run());
    }

    /// Actor losses and gradients on the shards (after the critics' step), then the actor's step from
    /// their summed gradients. Returns (loss, mean log π) of the whole batch.
    pub(crate) fn sharded_actor_step(&mut self, alpha: f32) -> (f32, f32) {
        let inv_n = 1.0 / self.cfg.batch as f32;
        let lanes = Arc::clone(&self.lanes);
        let (nets, _, _, _, shards) = self.split();
        lanes.run(shards, &|_, s| s.out = losses::actor_grads(&nets, &mut s.work, &s.batch, &mut s.actor, alpha, inv_n));
        let out = shards.iter().fold((0.0, 0.0), |(l, p), s| (l + s.out.0, p + s.out.1));
        let pieces = self.shards.len();
        let Sac { actor, shards, .. } = self;
        let mut ranges = step_ranges(actor, shards.iter().map(|s| s.actor.as_slice()).collect(), None, 0.0, pieces);
        lanes.run(&mut ranges, &|_, r| r.run());
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_the_batch_in_near_equal_parts() {
        assert_eq!(Shard::split_batch(256, 1), Vec::<usize>::new());
        assert_eq!(Shard::split_batch(256, 2), vec![128, 128]);
        assert_eq!(Shard::split_batch(7, 3), vec![3, 2, 2]);
        assert_eq!(Shard::split_batch(1, 4), Vec::<usize>::new());
        assert_eq!(Shard::split_batch(3, 8), vec![1, 1, 1]);
    }
}
