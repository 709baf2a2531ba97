//! SAC learns the 2-D point-mass reaching task; a random policy does not.

use std::time::Instant;

use skillchain_rl::toy::PointMass;
use skillchain_rl::{evaluate, EntropyCoef, SacConfig, Trainer};

/// Distance per step at full action.
const MAX_STEP: f32 = 0.1;
/// Episode length.
const HORIZON: usize = 50;
/// Mean evaluation return the trained policy must exceed (random policy: about −45).
const THRESHOLD: f64 = -12.0;
/// Radius of the terminating variant (reaching the goal ends the episode with reward 0).
const GOAL_RADIUS: f32 = 0.1;
/// Environment steps of training.
const TRAIN_STEPS: usize = 6000;

fn config() -> SacConfig {
    SacConfig {
        hidden: vec![64, 64],
        batch: 64,
        buffer_size: 20_000,
        learning_starts: 500,
        actor_lr: 1e-3,
        critic_lr: 1e-3,
        entropy: EntropyCoef::Auto { initial_alpha: 0.2, target_entropy: None, lr: 1e-3 },
        ..SacConfig::default()
    }
}

fn eval_seeds() -> Vec<u64> {
    (1_000..1_020).collect()
}

/// Trains on `env` and asserts the learned policy beats [`THRESHOLD`] while a random one does not.
fn assert_learns(mut env: PointMass, seed: u64) {
    let start = Instant::now();
    let mut trainer = Trainer::new(4, 2, &config(), seed).expect("valid config");
    let random = evaluate_random(&mut env);
    assert!(random < THRESHOLD, "random policy already meets the threshold: {random}");
    while trainer.env_steps() < TRAIN_STEPS as u64 {
        trainer.step(&mut env).expect("toy env never fails");
    }
    assert!(trainer.updates() > 0, "no gradient update ran");
    let returns = evaluate(trainer.agent_mut(), &mut env, &eval_seeds(), true).expect("toy env never fails");
    let mean = returns.iter().sum::<f64>() / returns.len() as f64;
    eprintln!("random {random:.2}, trained {mean:.2}, updates {}, {:?}", trainer.updates(), start.elapsed());
    assert!(mean > THRESHOLD, "trained mean return {mean} does not beat {THRESHOLD}");
}

#[test]
fn sac_learns_point_mass_and_random_does_not() {
    assert_learns(PointMass::new(MAX_STEP, HORIZON), 7);
}

#[test]
fn sac_learns_point_mass_with_goal_termination() {
    let mut env = PointMass::new(MAX_STEP, HORIZON);
    env.goal_radius = GOAL_RADIUS;
    assert_learns(env, 8);
}

/// Mean return of uniform random actions on the evaluation seeds.
fn evaluate_random(env: &mut PointMass) -> f64 {
    use rand::{Rng, SeedableRng};
    use skillchain_rl::Env;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    let mut total = 0.0;
    for &seed in &eval_seeds() {
        env.reset(seed).expect("reset");
        loop {
            let a = [rng.gen_range(-1.0..1.0), rng.gen_range(-1.0..1.0)];
            let r = env.step(&a).expect("step");
            total += f64::from(r.reward);
            if r.terminated || r.truncated {
                break;
            }
        }
    }
    total / eval_seeds().len() as f64
}
