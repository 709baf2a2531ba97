//! The three SAC losses and their gradients. Noise is drawn beforehand into the workspace, so each
//! function is a deterministic function of the parameters (which the finite-difference tests rely on).
//! They read the networks through [`Nets`] and write only a workspace and gradient buffers, so that
//! shards of one batch can run them side by side (`sac.threads`, see `shards.rs`). Per-critic work runs
//! through [`run_pair`], sequentially or on two threads with identical results.

use super::squash::LogStdBounds;
use super::Workspace;
use crate::buffer::Batch;
use crate::mlp::Mlp;

/// The networks and settings the losses read, never write.
pub(crate) struct Nets<'a> {
    pub actor: &'a Mlp,
    pub critics: [&'a Mlp; 2],
    pub targets: [&'a Mlp; 2],
    /// The warm start's actor and the weight λ of the pull toward it (`anchor_weight`), when on.
    pub anchor: Option<(&'a Mlp, f32)>,
    pub bounds: LogStdBounds,
    pub obs_dim: usize,
    pub act_dim: usize,
    pub gamma: f32,
    /// Run the two critics' passes on two threads (`parallel_critics`).
    pub parallel: bool,
}

/// Writes the critic input rows `[obs ‖ act]` into `sa`.
fn concat_rows(sa: &mut [f32], obs: &[f32], act: &[f32], obs_dim: usize, act_dim: usize) {
    let rows = sa.chunks_exact_mut(obs_dim + act_dim).zip(obs.chunks_exact(obs_dim).zip(act.chunks_exact(act_dim)));
    for (dst, (o, a)) in rows {
        dst[..obs_dim].copy_from_slice(o);
        dst[obs_dim..].copy_from_slice(a);
    }
}

/// Applies `f` to both items, on two threads if `parallel`; results keep their order.
pub(crate) fn run_pair<A: Send, R: Send>(parallel: bool, pair: [A; 2], f: impl Fn(A) -> R + Sync) -> [R; 2] {
    let [a, b] = pair;
    if parallel {
        std::thread::scope(|s| {
            let handle = s.spawn(|| f(b));
            let ra = f(a);
            [ra, handle.join().expect("critic worker panicked")]
        })
    } else {
        [f(a), f(b)]
    }
}

/// Temperature loss −log α·(mean log π + H̄) and its gradient w.r.t. log α (log π detached).
pub(crate) fn alpha_loss_grad(log_alpha: f32, log_pi_mean: f32, target_entropy: f32) -> (f32, f32) {
    let g = -(log_pi_mean + target_entropy);
    (log_alpha * g, g)
}

/// Bellman targets y = r + γ(1 − terminated)(min Q̄(s', a') − α log π(a'|s')) with a' ~ π(·|s') drawn
/// with `w.eps_next`, into `w.y`. A terminated row gets exactly y = r; truncations are never masked.
pub(crate) fn critic_target(n: &Nets<'_>, w: &mut Workspace, batch: &Batch, alpha: f32) {
        let (o, a, gamma) = (n.obs_dim, n.act_dim, n.gamma);
        n.actor.forward(&batch.next_obs, &mut w.actor_b);
        w.sample_b.eps.copy_from_slice(&w.eps_next);
        w.sample_b.compute(w.actor_b.output(), n.bounds);
        concat_rows(&mut w.sa, &batch.next_obs, &w.sample_b.action, o, a);
        let [c0, c1] = &mut w.critic_b;
        let sa = &w.sa;
        run_pair(n.parallel, [(n.targets[0], c0), (n.targets[1], c1)], |(t, cache)| t.forward(sa, cache));
        let (q1, q2) = (w.critic_b[0].output(), w.critic_b[1].output());
        for i in 0..batch.size {
            w.y[i] = if batch.terminated[i] > 0.5 {
                batch.reward[i]
            } else {
                let soft_v = q1[i].min(q2[i]) - alpha * w.sample_b.log_prob[i];
                batch.reward[i] + gamma * soft_v
            };
        }
}

/// Critic loss Σ_rows inv_n·[½(Q1 − y)² + ½(Q2 − y)²] with gradients into `grads` (one buffer per
/// critic, overwritten); `inv_n` is 1 / the whole batch's size, so that shards' losses and gradients
/// add up to the batch's. Needs [`critic_target`] first. Returns (loss, inv_n·ΣQ1).
pub(crate) fn critic_grads(n: &Nets<'_>, w: &mut Workspace, batch: &Batch, grads: [&mut [f32]; 2], inv_n: f32) -> (f32, f32) {
        let (o, a) = (n.obs_dim, n.act_dim);
        concat_rows(&mut w.sa, &batch.obs, &batch.action, o, a);
        let (sa, y) = (&w.sa, &w.y);
        let [g0, g1] = grads;
        let [c0, c1] = &mut w.critic_b;
        let losses = run_pair(n.parallel, [(n.critics[0], c0, g0), (n.critics[1], c1, g1)], |(net, cache, g)| {
            net.forward(sa, cache);
            let (q, d) = cache.output_and_d_output();
            let mut loss = 0.0f32;
            for ((d, &q), &y) in d.iter_mut().zip(q).zip(y) {
                let diff = q - y;
                loss += 0.5 * diff * diff * inv_n;
                *d = diff * inv_n;
            }
            net.backward(sa, cache, Some(g), None);
            loss
        });
        let q_mean = w.critic_b[0].output().iter().map(|q| q * inv_n).sum();
        (losses[0] + losses[1], q_mean)
}

/// Actor loss Σ_rows inv_n·(α log π(ã|s) − min(Q1, Q2)(s, ã)), ã = tanh(μ + σ·eps_pi), with gradients
/// into `grads` (overwritten; critics held fixed); `inv_n` as in [`critic_grads`]. Returns (loss,
/// inv_n·Σ log π).
pub(crate) fn actor_grads(n: &Nets<'_>, w: &mut Workspace, batch: &Batch, grads: &mut [f32], alpha: f32, inv_n: f32) -> (f32, f32) {
        let (o, a, rows) = (n.obs_dim, n.act_dim, batch.size);
        let par = n.parallel;
        n.actor.forward(&batch.obs, &mut w.actor_b);
        w.sample_b.eps.copy_from_slice(&w.eps_pi);
        w.sample_b.compute(w.actor_b.output(), n.bounds);
        concat_rows(&mut w.sa, &batch.obs, &w.sample_b.action, o, a);
        let sa = &w.sa;
        let [c0, c1] = &mut w.critic_b;
        let [n0, n1] = n.critics;
        run_pair(par, [(n0, &mut *c0), (n1, &mut *c1)], |(c, cache)| c.forward(sa, cache));
        let (c0, c1) = (&*c0, &*c1);
        let (mut loss, mut log_pi_mean) = (0.0f32, 0.0f32);
        let (q1s, q2s) = (c0.output(), c1.output());
        w.min_rows.iter_mut().for_each(Vec::clear);
        for i in 0..rows {
            let (q1, q2) = (q1s[i], q2s[i]);
            let lp = w.sample_b.log_prob[i];
            loss += (alpha * lp - q1.min(q2)) * inv_n;
            log_pi_mean += lp * inv_n;
            w.min_rows[usize::from(q1 > q2)].push(i);
        }
        // ∂(−min Q)/∂a flows only through the critic that gave the min: back-propagate each critic on
        // its own rows only (half the work of a masked full-batch pass).
        let (full, width) = (&w.critic_b, o + a);
        let [s0, s1] = &mut w.sub_b;
        let [x0, x1] = &mut w.sub_sa;
        let [g0, g1] = &mut w.sub_d_act;
        let [r0, r1] = &w.min_rows;
        let jobs = [(n0, &full[0], s0, x0, g0, r0), (n1, &full[1], s1, x1, g1, r1)];
        run_pair(par, jobs, |(c, full, sub, sub_sa, d_act, rows)| {
            if rows.is_empty() {
                return;
            }
            sub.gather_rows(full, rows);
            for (j, &i) in rows.iter().enumerate() {
                sub_sa[j * width..(j + 1) * width].copy_from_slice(&sa[i * width..(i + 1) * width]);
            }
            sub.d_output_mut().fill(-inv_n);
            c.backward(sub_sa, sub, None, Some((&mut d_act[..rows.len() * a], o)));
        });
        for (rows, sub) in w.min_rows.iter().zip(&w.sub_d_act) {
            for (j, &i) in rows.iter().enumerate() {
                w.d_act[i * a..(i + 1) * a].copy_from_slice(&sub[j * a..(j + 1) * a]);
            }
        }
        w.d_logp.fill(alpha * inv_n);
        let (head, d_head) = w.actor_b.output_and_d_output();
        w.sample_b.backward(head, &w.d_act, &w.d_logp, n.bounds, d_head);
        if let Some((anchor, weight)) = n.anchor {
            anchor.forward(&batch.obs, &mut w.anchor_b);
            loss += add_anchor_term(weight * inv_n, a, w.anchor_b.output(), head, d_head);
        }
        n.actor.backward(&batch.obs, &mut w.actor_b, Some(grads), None);
        (loss, log_pi_mean)
}

/// Adds `weight · Σ (μ − μ₀)²` over the rows' pre-tanh action means (the first `act` columns of each
/// `2·act` head row) to the actor loss: its gradient into `d_head`, its value returned.
fn add_anchor_term(weight: f32, act: usize, anchor_head: &[f32], head: &[f32], d_head: &mut [f32]) -> f32 {
    let mut loss = 0.0f32;
    let rows = head.chunks_exact(2 * act).zip(anchor_head.chunks_exact(2 * act)).zip(d_head.chunks_exact_mut(2 * act));
    for ((h, h0), dh) in rows {
        for j in 0..act {
            let diff = h[j] - h0[j];
            loss += weight * diff * diff;
            dh[j] += 2.0 * weight * diff;
        }
    }
    loss
}
