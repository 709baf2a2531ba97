//! Gradient, target and determinism tests of the SAC losses on a tiny network.

use rand::Rng;

use super::*;
use crate::rng::{stream, Stream};
use crate::testutil::check_gradient;

/// obs 3, act 2, hidden [5, 4], batch 4.
fn tiny() -> (Sac, Batch) {
    let cfg = SacConfig { hidden: vec![5, 4], batch: 4, buffer_size: 16, ..SacConfig::default() };
    let sac = Sac::new(3, 2, &cfg, 11).expect("valid config");
    let mut rng = stream(99, Stream::Sample);
    let mut b = Batch::new(4, 3, 2);
    let mut fill = |v: &mut Vec<f32>| v.iter_mut().for_each(|x| *x = rng.gen_range(-1.0..1.0));
    fill(&mut b.obs);
    fill(&mut b.action);
    fill(&mut b.reward);
    fill(&mut b.next_obs);
    b.terminated = vec![0.0, 1.0, 0.0, 0.0];
    (sac, b)
}

/// Draws the update noise the way [`Sac::update`] does.
fn draw_noise(sac: &mut Sac) {
    fill_normal(&mut sac.update_rng, &mut sac.work.eps_next);
    fill_normal(&mut sac.update_rng, &mut sac.work.eps_pi);
}

#[test]
fn critic_gradients_match_finite_differences() {
    let (mut sac, batch) = tiny();
    draw_noise(&mut sac);
    sac.critic_target(&batch, 0.3);
    sac.critic_grads(&batch);
    for c in 0..2 {
        let analytic = sac.critics[c].grads.clone();
        let n = check_gradient("critic", &analytic, |i, d| {
            sac.critics[c].net.params[i] += d;
            let loss = sac.critic_grads(&batch).0;
            sac.critics[c].net.params[i] -= d;
            loss
        });
        assert!(n > 5, "critic {c}: only {n} significant gradients");
    }
}

/// Checks the actor loss's analytic gradient against finite differences and returns the loss.
fn check_actor_gradients(name: &str, sac: &mut Sac, batch: &Batch, alpha: f32) -> f32 {
    let loss = sac.actor_grads(batch, alpha).0;
    let analytic = sac.actor.grads.clone();
    let n = check_gradient(name, &analytic, |i, d| {
        sac.actor.net.params[i] += d;
        let loss = sac.actor_grads(batch, alpha).0;
        sac.actor.net.params[i] -= d;
        loss
    });
    assert!(n > 5, "{name}: only {n} significant actor gradients");
    loss
}

#[test]
fn actor_gradients_match_finite_differences() {
    let (mut sac, batch) = tiny();
    draw_noise(&mut sac);
    check_actor_gradients("actor", &mut sac, &batch, 0.7);
}

#[test]
fn anchored_actor_gradients_match_finite_differences() {
    let (mut sac, batch) = tiny();
    sac.cfg.anchor_weight = 0.8;
    sac.set_anchor();
    let mut rng = stream(5, Stream::Sample);
    sac.actor.net.params.iter_mut().for_each(|p| *p += rng.gen_range(-0.3..0.3));
    draw_noise(&mut sac);
    let anchored = check_actor_gradients("anchored actor", &mut sac, &batch, 0.7);
    sac.cfg.anchor_weight = 0.0;
    let plain = sac.actor_grads(&batch, 0.7).0;
    assert!(anchored - plain > 1e-3, "the anchor term adds nothing: {anchored} vs {plain}");
}

#[test]
fn alpha_gradient_matches_finite_differences() {
    for (log_pi, target) in [(-1.3f32, -2.0f32), (3.0, -2.0)] {
        let (_, g) = losses::alpha_loss_grad(0.4, log_pi, target);
        check_gradient("log_alpha", &[g], |_, d| losses::alpha_loss_grad(0.4 + d, log_pi, target).0);
        // Entropy −log π above the target must lower α (positive gradient on log α), below must raise it.
        assert_eq!(g > 0.0, -log_pi > target, "log π {log_pi}, target {target}, gradient {g}");
    }
}

#[test]
fn terminated_target_is_reward_and_truncated_bootstraps() {
    let (mut sac, mut batch) = tiny();
    batch.reward = vec![0.5, -0.25, 1.0, 2.0];
    batch.terminated = vec![1.0, 1.0, 0.0, 0.0];
    draw_noise(&mut sac);
    sac.critic_target(&batch, 0.2);
    assert_eq!(sac.work.y[0], 0.5);
    assert_eq!(sac.work.y[1], -0.25);
    let gamma = sac.cfg.gamma as f32;
    let (q1, q2) = (sac.work.critic_b[0].output()[2], sac.work.critic_b[1].output()[2]);
    let soft = q1.min(q2) - 0.2 * sac.work.sample_b.log_prob[2];
    assert_eq!(sac.work.y[2], 1.0 + gamma * soft, "non-terminal (e.g. truncated) rows bootstrap");
    assert_ne!(sac.work.y[2], 1.0);
}

#[test]
fn same_seed_is_bit_identical_and_different_seed_differs() {
    let run = |seed: u64| {
        let cfg = SacConfig { hidden: vec![8, 8], batch: 4, buffer_size: 16, ..SacConfig::default() };
        let mut sac = Sac::new(3, 2, &cfg, seed).expect("valid config");
        let (_, batch) = tiny();
        for _ in 0..20 {
            sac.update(&batch).expect("batch fits");
        }
        let mut all = sac.actor.net.params.clone();
        for i in 0..2 {
            all.extend_from_slice(&sac.critics[i].net.params);
            all.extend_from_slice(&sac.targets[i].params);
        }
        all.push(sac.log_alpha);
        all.extend(sac.act(&[0.1, 0.2, 0.3], false));
        all.into_iter().map(f32::to_bits).collect::<Vec<u32>>()
    };
    assert_eq!(run(5), run(5));
    assert_ne!(run(5), run(6));
}

#[test]
fn parallel_critics_are_bit_identical_to_sequential() {
    let (_, batch) = tiny();
    let run = |parallel_critics: bool| {
        let cfg = SacConfig { hidden: vec![5, 4], batch: 4, buffer_size: 16, parallel_critics, ..SacConfig::default() };
        let mut sac = Sac::new(3, 2, &cfg, 2).expect("valid");
        let stats: Vec<UpdateStats> = (0..10).map(|_| sac.update(&batch).expect("fits")).collect();
        (stats, sac.critics[1].net.params.clone(), sac.actor.net.params.clone())
    };
    assert_eq!(run(true), run(false));
}

#[test]
fn update_moves_targets_by_polyak_average() {
    let (mut sac, batch) = tiny();
    let before = sac.targets[0].params.clone();
    sac.update(&batch).expect("batch fits");
    let tau = sac.cfg.tau as f32;
    for ((t, &b), &c) in sac.targets[0].params.iter().zip(&before).zip(&sac.critics[0].net.params) {
        assert_eq!(*t, tau * c + (1.0 - tau) * b);
    }
    assert_ne!(sac.targets[0].params, before);
}

#[test]
fn fixed_alpha_stays_fixed_and_auto_alpha_moves() {
    let (_, batch) = tiny();
    let cfg = SacConfig { hidden: vec![5, 4], batch: 4, buffer_size: 16, entropy: EntropyCoef::Fixed { alpha: 0.05 }, ..SacConfig::default() };
    let mut fixed = Sac::new(3, 2, &cfg, 1).expect("valid");
    let (mut auto, _) = tiny();
    for _ in 0..5 {
        fixed.update(&batch).expect("fits");
        auto.update(&batch).expect("fits");
    }
    assert!((fixed.alpha() - 0.05).abs() < 1e-7);
    assert_ne!(auto.alpha(), 1.0);
}

#[test]
fn wrong_batch_shape_is_a_typed_error() {
    let (mut sac, _) = tiny();
    let err = sac.update(&Batch::new(5, 3, 2)).unwrap_err();
    assert_eq!(err, SacError::BatchShape { what: "batch size", expected: 4, got: 5 });
}

#[test]
fn deterministic_action_is_tanh_of_mean_and_in_range() {
    let (mut sac, _) = tiny();
    let obs = [0.3, -0.2, 0.9];
    let a = sac.act(&obs, true);
    let mut cache = MlpCache::new(sac.actor.net.shape(), 1);
    sac.actor.net.forward(&obs, &mut cache);
    let head = cache.output();
    assert_eq!(a, vec![head[0].tanh(), head[1].tanh()]);
    for _ in 0..100 {
        assert!(sac.act(&obs, false).iter().all(|x| (-1.0..=1.0).contains(x)));
    }
}


/// Per-phase timing of one update at the benchmark size (run with `--ignored --nocapture`).
#[test]
#[ignore]
fn phase_timing() {
    use std::time::Instant;
    let cfg = SacConfig { batch: 256, buffer_size: 256, ..SacConfig::default() };
    let mut sac = Sac::new(57, 8, &cfg, 0).expect("valid");
    let mut rng = stream(1, Stream::Sample);
    let mut b = Batch::new(256, 57, 8);
    for v in [&mut b.obs, &mut b.action, &mut b.reward, &mut b.next_obs] {
        v.iter_mut().for_each(|x| *x = rng.gen_range(-1.0..1.0));
    }
    let mut t = [0.0f64; 6];
    for _ in 0..200 {
        let s = Instant::now();
        draw_noise(&mut sac);
        t[0] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        sac.critic_target(&b, 0.5);
        t[1] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        sac.critic_grads(&b);
        t[2] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        sac.critic_steps();
        t[3] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        sac.actor_grads(&b, 0.5);
        t[4] += s.elapsed().as_secs_f64();
        let s = Instant::now();
        sac.actor.step();
        for (tg, c) in sac.targets.iter_mut().zip(&sac.critics) {
            tg.polyak_from(&c.net, 0.005);
        }
        t[5] += s.elapsed().as_secs_f64();
    }
    let (mut tf, mut tb, mut tbx) = (0.0, 0.0, 0.0);
    let sa = b.obs.iter().chain(&b.action).copied().take(256 * 65).collect::<Vec<f32>>();
    let c = &mut sac.critics[0];
    let cache = &mut sac.work.critic_b[0];
    for _ in 0..200 {
        let s = Instant::now();
        c.net.forward(&sa, cache);
        tf += s.elapsed().as_secs_f64();
        let s = Instant::now();
        c.net.backward(&sa, cache, Some(&mut c.grads), None);
        tb += s.elapsed().as_secs_f64();
        let s = Instant::now();
        c.net.backward(&sa, cache, None, Some((&mut sac.work.d_act, 57)));
        tbx += s.elapsed().as_secs_f64();
    }
    eprintln!("critic fwd {:.3} ms, bwd {:.3} ms, bwd-input-only {:.3} ms", tf / 0.2, tb / 0.2, tbx / 0.2);
    let names = ["noise", "target", "critic_grads", "critic_adam", "actor_grads", "actor_adam+polyak"];
    for (n, v) in names.iter().zip(t) {
        eprintln!("{n:>20}: {:.3} ms", v / 200.0 * 1e3);
    }
}

#[test]
fn sharded_updates_replay_bit_for_bit_and_match_one_thread() {
    let (obs, act, n) = (12, 3, 64);
    let mut rng = crate::rng::stream(3, crate::rng::Stream::Sample);
    let mut batch = crate::buffer::Batch::new(n, obs, act);
    for v in batch.obs.iter_mut().chain(batch.next_obs.iter_mut()).chain(batch.action.iter_mut()).chain(batch.reward.iter_mut()) {
        *v = rand::Rng::gen_range(&mut rng, -1.0..1.0);
    }
    let run = |threads: usize| {
        let cfg = SacConfig { hidden: vec![16, 16], batch: n, buffer_size: n, threads, ..SacConfig::default() };
        let mut sac = Sac::new(obs, act, &cfg, 4).expect("valid");
        let stats: Vec<UpdateStats> = (0..3).map(|_| sac.update(&batch).expect("fits")).collect();
        let params: Vec<f32> = [&sac.actor.net.params, &sac.critics[0].net.params, &sac.critics[1].net.params, &sac.targets[1].params].into_iter().flatten().copied().collect();
        (params, stats, sac.log_alpha)
    };
    let bits = |p: &[f32]| p.iter().map(|v| v.to_bits()).collect::<Vec<u32>>();
    let (one, two, three) = (run(1), run(2), run(3));
    assert_eq!(bits(&two.0), bits(&run(2).0), "the same thread count replays bit for bit");
    assert_eq!(bits(&one.0), bits(&run(1).0));
    // Shards give the batch's gradients up to the order of float additions: after three Adam steps of
    // 3e-4 the parameters agree far below one step, and so do the losses.
    for (k, other) in [(2, &two), (3, &three)] {
        let worst = one.0.iter().zip(&other.0).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        assert!(worst < 1e-5, "{k} threads: parameters differ by up to {worst}");
        assert_ne!(bits(&one.0), bits(&other.0), "{k} threads: the sharded path ran");
        for (s1, sk) in one.1.iter().zip(&other.1) {
            for (x, y) in [(s1.critic_loss, sk.critic_loss), (s1.actor_loss, sk.actor_loss), (s1.q_mean, sk.q_mean), (s1.log_pi_mean, sk.log_pi_mean)] {
                assert!((x - y).abs() <= 1e-5 * (1.0 + x.abs()), "{k} threads: {x} vs {y}");
            }
        }
        assert!((one.2 - other.2).abs() < 1e-6);
    }
}

#[test]
fn sharded_gradients_equal_the_whole_batch_gradients() {
    let (obs, act, n) = (12, 3, 64);
    let mut rng = crate::rng::stream(5, crate::rng::Stream::Sample);
    let mut batch = crate::buffer::Batch::new(n, obs, act);
    for v in batch.obs.iter_mut().chain(batch.next_obs.iter_mut()).chain(batch.action.iter_mut()).chain(batch.reward.iter_mut()) {
        *v = rand::Rng::gen_range(&mut rng, -1.0..1.0);
    }
    batch.terminated[3] = 1.0;
    let grads = |threads: usize| {
        let cfg = SacConfig { hidden: vec![16, 16], batch: n, buffer_size: n, threads, ..SacConfig::default() };
        let mut sac = Sac::new(obs, act, &cfg, 9).expect("valid");
        sac.update(&batch).expect("fits"); // move off the initial parameters
        draw_noise(&mut sac);
        let alpha = 0.3;
        let (closs, _) = if threads == 1 {
            sac.critic_target(&batch, alpha);
            sac.critic_grads(&batch)
        } else {
            sac.load_shards(&batch);
            sac.sharded_critic_grads(alpha)
        };
        let critic: Vec<f32> = if threads == 1 {
            sac.critics.iter().flat_map(|c| c.grads.clone()).collect()
        } else {
            // The sharded path sums the shards' critic gradients in its step phase: sum them here.
            let mut g: Vec<f32> = vec![0.0; sac.critics[0].grads.len() * 2];
            for s in &sac.shards {
                for (i, x) in s.critic_grads().iter().enumerate() {
                    g[i] += x;
                }
            }
            g
        };
        // The actor gradient on the same critics (no critic step in between here).
        let (aloss, _) = if threads == 1 {
            sac.actor_grads(&batch, alpha)
        } else {
            let (nets, _, grads, _, shards) = sac.split();
            let inv_n = 1.0 / n as f32;
            let parts: Vec<(f32, f32)> = shards.iter_mut().map(|s| losses::actor_grads(&nets, &mut s.work, &s.batch, &mut s.actor, alpha, inv_n)).collect();
            for (i, g) in grads.iter_mut().enumerate() {
                *g = shards.iter().map(|s| s.actor[i]).sum();
            }
            parts.iter().fold((0.0, 0.0), |(l, p), &(a, b)| (l + a, p + b))
        };
        (closs, critic, aloss, sac.actor.grads.clone())
    };
    let (one, two) = (grads(1), grads(2));
    let close = |a: &[f32], b: &[f32], what: &str| {
        let scale = a.iter().map(|x| x.abs()).fold(0.0f32, f32::max);
        let worst = a.iter().zip(b).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max);
        assert!(scale > 0.0 && worst <= 1e-5 * scale, "{what}: worst {worst} of scale {scale}");
    };
    assert!((one.0 - two.0).abs() <= 1e-5 * one.0.abs());
    close(&one.1, &two.1, "critic gradients");
    assert!((one.2 - two.2).abs() <= 1e-5 * (1.0 + one.2.abs()));
    close(&one.3, &two.3, "actor gradients");
}
