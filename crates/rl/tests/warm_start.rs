//! Warm starts: a trainer started from an exported actor acts with it from the first step, keeps it
//! unchanged through `actor_warmup_updates` while the critics learn, then trains it; mismatched policies
//! are refused; the flag survives a checkpoint.

use skillchain_rl::toy::PointMass;
use skillchain_rl::{EntropyCoef, Policy, SacConfig, SacError, Trainer};

const MAX_STEP: f32 = 0.1;
const HORIZON: usize = 50;
/// Steps that teach the point mass to reach its goal (as in tests/learn.rs).
const TEACH_STEPS: u64 = 6000;

fn config(learning_starts: usize, actor_warmup_updates: u64) -> SacConfig {
    SacConfig {
        hidden: vec![64, 64],
        batch: 64,
        buffer_size: 20_000,
        learning_starts,
        actor_warmup_updates,
        actor_lr: 1e-3,
        critic_lr: 1e-3,
        entropy: EntropyCoef::Auto { initial_alpha: 0.2, target_entropy: None, lr: 1e-3 },
        ..SacConfig::default()
    }
}

/// A policy file of an actor that has learnt the point mass.
fn taught_policy(dir: &std::path::Path) -> Policy {
    let mut env = PointMass::new(MAX_STEP, HORIZON);
    let mut t = Trainer::new(4, 2, &config(500, 0), 7).expect("valid");
    while t.env_steps() < TEACH_STEPS {
        t.step(&mut env).expect("toy env");
    }
    let path = dir.join("policy.safetensors");
    t.agent().export_policy(&path).expect("export");
    Policy::load(&path, 0).expect("load")
}

/// Mean return of the first `episodes` training episodes.
fn first_episodes_return(t: &mut Trainer, episodes: usize) -> f64 {
    let mut env = PointMass::new(MAX_STEP, HORIZON);
    let s = t.run_episodes(&mut env, episodes).expect("toy env");
    s.iter().map(|e| e.episode_return).sum::<f64>() / episodes as f64
}

fn critic_bits(t: &Trainer) -> Vec<u32> {
    t.agent().critic_params(0).0.iter().map(|v| v.to_bits()).collect()
}

#[test]
fn warm_started_actor_acts_from_the_first_step() {
    let dir = tempfile::tempdir().expect("tempdir");
    let policy = taught_policy(dir.path());
    // Both act for 10 episodes (500 steps) before learning_starts: random actions, or the taught actor.
    let mut fresh = Trainer::new(4, 2, &config(1000, 0), 3).expect("valid");
    let mut warm = Trainer::new(4, 2, &config(1000, 0), 3).expect("valid");
    warm.warm_start(&policy).expect("same architecture");
    assert!(warm.is_warm_started() && !fresh.is_warm_started());
    assert_eq!(warm.agent().actor_params(), policy.actor_params());
    let (r_fresh, r_warm) = (first_episodes_return(&mut fresh, 10), first_episodes_return(&mut warm, 10));
    eprintln!("first 10 episodes: fresh {r_fresh:.2}, warm {r_warm:.2}");
    assert!(r_warm > -12.0 && r_fresh < -30.0, "fresh {r_fresh}, warm {r_warm}");
}

#[test]
fn actor_stays_fixed_through_the_warmup_updates_then_learns() {
    let dir = tempfile::tempdir().expect("tempdir");
    let policy = taught_policy(dir.path());
    let mut env = PointMass::new(MAX_STEP, HORIZON);
    let mut t = Trainer::new(4, 2, &config(100, 40), 5).expect("valid");
    t.warm_start(&policy).expect("same architecture");
    let critic_before = critic_bits(&t);
    while t.updates() < 40 {
        t.step(&mut env).expect("toy env");
    }
    assert_eq!(t.agent().actor_params(), policy.actor_params(), "actor changed during the warm-up");
    assert_ne!(critic_bits(&t), critic_before, "critics did not learn during the warm-up");
    t.step(&mut env).expect("toy env");
    assert_eq!(t.updates(), 41);
    assert_ne!(t.agent().actor_params(), policy.actor_params(), "actor not updated after the warm-up");
}

#[test]
fn mismatched_policy_is_refused_and_trainer_unchanged() {
    let dir = tempfile::tempdir().expect("tempdir");
    let policy = taught_policy(dir.path());
    let mut t = Trainer::new(4, 2, &SacConfig { hidden: vec![32, 32], ..config(100, 0) }, 5).expect("valid");
    let before = t.agent().actor_params().to_vec();
    let err = t.warm_start(&policy).expect_err("hidden widths differ");
    assert_eq!(err, SacError::WarmStartMismatch { what: "hidden", found: "[64, 64]".into(), expected: "[32, 32]".into() });
    assert_eq!(t.agent().actor_params(), before.as_slice());
    assert!(!t.is_warm_started());
    let mut bounds = Trainer::new(4, 2, &SacConfig { log_std_max: 0.0, ..config(100, 0) }, 5).expect("valid");
    let err = bounds.warm_start(&policy).expect_err("log-std bounds differ");
    assert!(matches!(err, SacError::WarmStartMismatch { what: "log_std bounds", .. }), "{err}");
}

#[test]
fn a_warm_started_anchored_run_resumes_bit_for_bit() {
    let dir = tempfile::tempdir().expect("tempdir");
    let policy = taught_policy(dir.path());
    let cfg = SacConfig { anchor_weight: 0.5, ..config(100, 20) };
    let mut whole = Trainer::new(4, 2, &cfg, 5).expect("valid");
    whole.warm_start(&policy).expect("same architecture");
    let mut env = PointMass::new(MAX_STEP, HORIZON);
    whole.run_episodes(&mut env, 3).expect("toy env");
    whole.save_checkpoint(&dir.path().join("ckpt"), true).expect("save");
    let mut back = Trainer::load_checkpoint(&dir.path().join("ckpt")).expect("load");
    assert!(back.is_warm_started());
    let (mut env_a, mut env_b) = (PointMass::new(MAX_STEP, HORIZON), PointMass::new(MAX_STEP, HORIZON));
    whole.run_episodes(&mut env_a, 3).expect("toy env");
    back.run_episodes(&mut env_b, 3).expect("toy env");
    assert!(whole.updates() > 20, "the actor never updated");
    assert_eq!(back.agent().actor_params(), whole.agent().actor_params(), "anchor or warm-up lost in the checkpoint");
}

#[test]
fn the_anchor_keeps_the_fine_tuned_actor_nearer_its_start() {
    let dir = tempfile::tempdir().expect("tempdir");
    let policy = taught_policy(dir.path());
    let drift = |anchor_weight: f64| {
        let mut t = Trainer::new(4, 2, &SacConfig { anchor_weight, ..config(100, 0) }, 5).expect("valid");
        t.warm_start(&policy).expect("same architecture");
        first_episodes_return(&mut t, 20);
        t.agent().actor_params().iter().zip(policy.actor_params()).map(|(a, b)| f64::from(a - b).powi(2)).sum::<f64>()
    };
    let (free, anchored) = (drift(0.0), drift(10.0));
    eprintln!("squared parameter drift after 1000 steps: free {free:.4}, anchored {anchored:.4}");
    assert!(anchored < 0.5 * free, "free {free}, anchored {anchored}");
}
