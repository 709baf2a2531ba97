//! The three SAC losses and their gradients. Noise is drawn beforehand into the workspace, so each
//! function is a deterministic function of the parameters (which the finite-difference tests rely on).
//! Per-critic work runs through [`run_pair`], sequentially or on two threads with identical results.

use super::Sac;
use crate::buffer::Batch;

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

impl Sac {
    /// Bellman targets y = r + γ(1 − terminated)(min Q̄(s', a') − α log π(a'|s')) with a' ~ π(·|s')
    /// drawn with `work.eps_next`. A terminated row gets exactly y = r; truncations are never masked.
    pub(crate) fn critic_target(&mut self, batch: &Batch, alpha: f32) {
        let (o, a, gamma) = (self.obs_dim, self.act_dim, self.cfg.gamma as f32);
        let w = &mut self.work;
        self.actor.net.forward(&batch.next_obs, &mut w.actor_b);
        w.sample_b.eps.copy_from_slice(&w.eps_next);
        w.sample_b.compute(w.actor_b.output(), self.bounds);
        concat_rows(&mut w.sa, &batch.next_obs, &w.sample_b.action, o, a);
        let [c0, c1] = &mut w.critic_b;
        let sa = &w.sa;
        run_pair(self.cfg.parallel_critics, [(&self.targets[0], c0), (&self.targets[1], c1)], |(t, cache)| t.forward(sa, cache));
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

    /// Critic loss mean_b[½(Q1 − y)² + ½(Q2 − y)²] with gradients into each critic's buffer.
    /// Needs [`Sac::critic_target`] first. Returns (loss, mean Q1).
    pub(crate) fn critic_grads(&mut self, batch: &Batch) -> (f32, f32) {
        let (o, a, n) = (self.obs_dim, self.act_dim, batch.size);
        let w = &mut self.work;
        concat_rows(&mut w.sa, &batch.obs, &batch.action, o, a);
        let inv_n = 1.0 / n as f32;
        let (sa, y) = (&w.sa, &w.y);
        let [t0, t1] = &mut self.critics;
        let [c0, c1] = &mut w.critic_b;
        let losses = run_pair(self.cfg.parallel_critics, [(t0, c0), (t1, c1)], |(c, cache)| {
            c.net.forward(sa, cache);
            let (q, d) = cache.output_and_d_output();
            let mut loss = 0.0f32;
            for ((d, &q), &y) in d.iter_mut().zip(q).zip(y) {
                let diff = q - y;
                loss += 0.5 * diff * diff * inv_n;
                *d = diff * inv_n;
            }
            c.net.backward(sa, cache, Some(&mut c.grads), None);
            loss
        });
        let q_mean = w.critic_b[0].output().iter().map(|q| q * inv_n).sum();
        (losses[0] + losses[1], q_mean)
    }

    /// Adam steps of both critics.
    pub(crate) fn critic_steps(&mut self) {
        let [t0, t1] = &mut self.critics;
        run_pair(self.cfg.parallel_critics, [t0, t1], |c| c.step());
    }

    /// Actor loss mean_b(α log π(ã|s) − min(Q1, Q2)(s, ã)), ã = tanh(μ + σ·eps_pi), with gradients
    /// into the actor's buffer (critics are held fixed). Returns (loss, mean log π).
    pub(crate) fn actor_grads(&mut self, batch: &Batch, alpha: f32) -> (f32, f32) {
        let (o, a, n) = (self.obs_dim, self.act_dim, batch.size);
        let (inv_n, par) = (1.0 / n as f32, self.cfg.parallel_critics);
        let w = &mut self.work;
        self.actor.net.forward(&batch.obs, &mut w.actor_b);
        w.sample_b.eps.copy_from_slice(&w.eps_pi);
        w.sample_b.compute(w.actor_b.output(), self.bounds);
        concat_rows(&mut w.sa, &batch.obs, &w.sample_b.action, o, a);
        let sa = &w.sa;
        let [c0, c1] = &mut w.critic_b;
        let [n0, n1] = &self.critics;
        run_pair(par, [(n0, &mut *c0), (n1, &mut *c1)], |(c, cache)| c.net.forward(sa, cache));
        let (c0, c1) = (&*c0, &*c1);
        let (mut loss, mut log_pi_mean) = (0.0f32, 0.0f32);
        let (q1s, q2s) = (c0.output(), c1.output());
        w.min_rows.iter_mut().for_each(Vec::clear);
        for i in 0..n {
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
            c.net.backward(sub_sa, sub, None, Some((&mut d_act[..rows.len() * a], o)));
        });
        for (rows, sub) in w.min_rows.iter().zip(&w.sub_d_act) {
            for (j, &i) in rows.iter().enumerate() {
                w.d_act[i * a..(i + 1) * a].copy_from_slice(&sub[j * a..(j + 1) * a]);
            }
        }
        w.d_logp.fill(alpha * inv_n);
        let (head, d_head) = w.actor_b.output_and_d_output();
        w.sample_b.backward(head, &w.d_act, &w.d_logp, self.bounds, d_head);
        if let Some(anchor) = self.anchor.as_ref().filter(|_| self.cfg.anchor_weight > 0.0) {
            anchor.forward(&batch.obs, &mut w.anchor_b);
            loss += add_anchor_term(self.cfg.anchor_weight as f32 * inv_n, a, w.anchor_b.output(), head, d_head);
        }
        self.actor.net.backward(&batch.obs, &mut w.actor_b, Some(&mut self.actor.grads), None);
        (loss, log_pi_mean)
    }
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
