//! Work shared out to threads gives what one thread gives: the held-out evaluation that selects a
//! stage's actor, and `eval`'s report.
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillchain_pipeline::config::RunConfig;
use skillchain_pipeline::eval::{evaluate, EvalRequest};
use skillchain_pipeline::recipe::Recipe;
use skillchain_pipeline::rollout::StageLimits;
use skillchain_pipeline::selection::{held_out_episodes, Evaluator, HeldOutEpisode};
use skillchain_pipeline::shared_work::{lanes_for, worker_count};
use skillchain_rl::Policy;
use skillchain_sim::SimState;
use skillchain_tasks::TaskEnv;
use std::path::Path;

fn episodes_with(evaluators: usize, recipe: &Recipe, states: &[SimState], policy: &Policy) -> Vec<HeldOutEpisode> {
    let plan = &recipe.plans[0].cfg;
    let mut evaluators: Vec<Evaluator> = (0..evaluators)
        .map(|_| Evaluator { env: TaskEnv::new(recipe.task, plan.env.clone()).unwrap(), follower_policies: vec![None] })
        .collect();
    let stages = recipe.stages();
    held_out_episodes(&lanes_for(evaluators.len()), &mut evaluators, states, &stages[0], &stages[1..2], policy, StageLimits::of(&plan.training)).unwrap()
}

/// The shipped door reach, then the scripted grasp, from 12 fresh resets: one scene for all (each
/// episode after another's end state), three scenes on three threads, and a fresh scene per episode
/// give the same outcome and length for every episode.
#[test]
fn held_out_episodes_do_not_depend_on_the_number_of_threads() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let recipe = Recipe::load(&root.join("recipes/door/paper.toml")).unwrap();
    assert_eq!(recipe.stages()[1].name, "grasp");
    let policy = Policy::load(&root.join("policies/door/paper/reach/policy.safetensors"), 0).unwrap();
    let mut env = TaskEnv::new(recipe.task, recipe.plans[0].cfg.env.clone()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let states: Vec<SimState> = (0..12).map(|_| { env.reset(rng.next_u64()); env.snapshot() }).collect();
    let serial = episodes_with(1, &recipe, &states, &policy);
    assert_eq!(serial.len(), 12);
    let lengths: std::collections::BTreeSet<usize> = serial.iter().map(|e| e.stage.steps).collect();
    assert!(lengths.len() > 3, "the episodes' lengths should differ from state to state: {lengths:?}");
    assert!(serial.iter().any(|e| e.success), "the shipped reach and grasp should pass some of 12");
    assert_eq!(episodes_with(3, &recipe, &states, &policy), serial, "three threads");
    assert_eq!(episodes_with(12, &recipe, &states, &policy), serial, "a fresh scene per episode");
    assert_eq!(episodes_with(5, &recipe, &states, &policy), serial, "uneven shares");
}

#[test]
fn worker_count_follows_the_setting_and_never_exceeds_the_episodes() {
    assert_eq!(worker_count(3, 200), 3);
    assert_eq!(worker_count(4, 2), 2);
    assert_eq!(worker_count(1, 0), 1);
    let cores = std::thread::available_parallelism().map_or(1, std::num::NonZero::get);
    assert_eq!(worker_count(0, 10_000), cores);
}

/// The shipped door chain cut to 12-step stages (so that some reaches fail), 2 trials x 9 episodes: one
/// thread, two and four give the same report (stage rates, attempts, failure medians, chain).
#[test]
fn the_eval_report_does_not_depend_on_the_number_of_threads() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = root.join("policies/door/paper");
    let mut cfg = RunConfig::load(&dir.join("config.toml")).unwrap();
    cfg.training.horizon = 12;
    for stage in cfg.chains.of_mut(skillchain_tasks::TaskKind::Door) {
        stage.horizon = None;
    }
    let report = |threads| {
        let req = EvalRequest { task: skillchain_tasks::TaskKind::Door, cfg: &cfg, policies_dir: &dir, trials: 2, episodes: 9, seed: 5, stochastic: false, recipe: None, threads };
        let mut done = Vec::new();
        let report = evaluate(&req, &mut |n| done.push(n)).unwrap();
        assert_eq!(done.last(), Some(&18), "progress ends at every episode");
        serde_json::to_string(&report).unwrap()
    };
    let one = report(1);
    assert!(one.contains("\"failures\""), "{one}");
    assert_eq!(report(2), one);
    assert_eq!(report(4), one);
}
