//! Chain order, start-state hand-over and config validation.
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillchain_pipeline::config::RunConfig;
use skillchain_pipeline::eval::Tally;
use skillchain_pipeline::rollout::{chain_passed, run_chain, run_learned, ChainPolicies, ChainRun, StageLimits, StageOutcome};
use skillchain_pipeline::start_states::{build_pool, PoolSpec};
use skillchain_rl::{Policy, Sac, SacConfig};
use skillchain_tasks::chains::{GripperMode, Retry, StageConfig};
use skillchain_tasks::skills::{LearnedSkill, ReachSkill, ReachTarget, Skill};
use skillchain_tasks::{EnvConfig, TaskEnv, TaskKind};

fn loose_reach(name: &str) -> StageConfig {
    StageConfig {
        name: name.into(),
        skill: Skill::Learned(LearnedSkill::Reach(ReachSkill { target: ReachTarget::Block, offset: [0.0; 3], along_handle: 0.0, k: [-1.0; 3], success_sq: [10.0; 3], require_grasp: false, k_distance: 0.0, k_tilt: 0.0, success_speed: None, k_held_xy: 0.0, success_held_xy: None, success_base_tilt: None })),
        gripper: GripperMode::Open,
        episodes: Some(1),
        continue_on_failure: false,
        retry: None,
        horizon: None,
        terminate_on_success: None,
    }
}

fn random_policy(dir: &std::path::Path, seed: u64) -> Policy {
    let cfg = SacConfig { hidden: vec![16, 16], ..SacConfig::default() };
    let sac = Sac::new(TaskKind::Stack.obs_dim(), 8, &cfg, seed).unwrap();
    let path = dir.join(format!("p{seed}.safetensors"));
    sac.export_policy(&path).unwrap();
    Policy::load(&path, 0).unwrap()
}

#[test]
fn start_states_are_the_states_the_previous_stage_ended_in() {
    let tmp = tempfile::tempdir().unwrap();
    let stages = vec![loose_reach("first"), loose_reach("second")];
    let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    let mut policies: ChainPolicies = vec![Some(random_policy(tmp.path(), 1)), Some(random_policy(tmp.path(), 2))];
    let spec = |size, attempts, horizon, seed| PoolSpec { stage_index: 1, size, max_attempts_per_state: attempts, limits: StageLimits { horizon, stop_on_success: true, deterministic: true }, seed };
    let pool = build_pool(&mut env, &stages, &mut policies, spec(3, 2, 50, 99)).unwrap();
    assert_eq!(pool.states.len(), 3);
    assert_eq!(pool.attempts, 3, "a criterion that always holds succeeds every time");
    // Replay by hand: same reset seeds, the first stage's policy, stop at success.
    let mut rng = ChaCha8Rng::seed_from_u64(99);
    let mut policy = random_policy(tmp.path(), 1);
    for state in &pool.states {
        env.reset(rng.next_u64());
        let out = run_learned(&mut env, &stages[0], &mut policy, StageLimits { horizon: 50, stop_on_success: true, deterministic: true }, &mut |_, _| {}).unwrap();
        assert!(out.success && out.steps == 1);
        assert_eq!(&env.snapshot(), state);
    }
    assert_ne!(pool.states[0], pool.states[1], "different resets give different start states");
}

#[test]
fn a_pool_that_cannot_fill_fails_clearly() {
    let tmp = tempfile::tempdir().unwrap();
    let mut first = loose_reach("first");
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut first.skill {
        r.success_sq = [1e-12; 3];
    }
    let stages = vec![first, loose_reach("second")];
    let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    let mut policies: ChainPolicies = vec![Some(random_policy(tmp.path(), 1)), None];
    let spec = PoolSpec { stage_index: 1, size: 2, max_attempts_per_state: 2, limits: StageLimits { horizon: 5, stop_on_success: true, deterministic: true }, seed: 1 };
    let err = build_pool(&mut env, &stages, &mut policies, spec).unwrap_err().to_string();
    assert!(err.contains("0 times in 4 attempts"), "{err}");
}

#[test]
fn a_stage_that_may_fail_hands_over_its_end_state_and_the_pool_keeps_it() {
    let tmp = tempfile::tempdir().unwrap();
    let mut first = loose_reach("first");
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut first.skill {
        r.success_sq = [1e-12; 3];
    }
    let limits = StageLimits { horizon: 5, stop_on_success: true, deterministic: true };
    let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    let mut policies: ChainPolicies = vec![Some(random_policy(tmp.path(), 1)), Some(random_policy(tmp.path(), 2))];
    for continue_on_failure in [false, true] {
        let stages = vec![StageConfig { continue_on_failure, ..first.clone() }, loose_reach("second")];
        env.reset(3);
        let out = run_chain(&mut env, &stages, &mut policies, 2, limits, &mut |_, _, _| {}).unwrap();
        assert!(!out.first[0].success && out.first[0].steps == 5, "{out:?}");
        assert_eq!(out.last.len(), if continue_on_failure { 2 } else { 1 }, "the chain goes on only past a stage that may fail");
        assert_eq!(chain_passed(&stages, &out.last, 2), continue_on_failure);
        assert_eq!(out.first, out.last, "no retries");
        let spec = PoolSpec { stage_index: 1, size: 2, max_attempts_per_state: 1, limits, seed: 4 };
        assert_eq!(build_pool(&mut env, &stages, &mut policies, spec).is_ok(), continue_on_failure);
    }
    let text = RunConfig::default().to_toml();
    assert!(!text.contains("continue_on_failure"), "the paper's chains stop at a failed stage and do not write the key");
}

#[test]
fn default_config_round_trips_through_toml() {
    let cfg = RunConfig::default();
    let again = RunConfig::from_toml(&cfg.to_toml()).unwrap();
    assert_eq!(cfg, again);
    let door: Vec<&str> = cfg.chains.of(TaskKind::Door).iter().map(|s| s.name.as_str()).collect();
    assert_eq!(door, ["reach", "grasp", "turn", "pull"]);
}

#[test]
fn invalid_configs_name_the_key() {
    let cases = [
        ("[sac]\nbatchh = 3\n", "batchh"),
        ("[training]\nhorizon = 0\n", "training.horizon"),
        ("[env]\ninit_noise_std = -1.0\n", "env.init_noise_std"),
        ("[env.stack]\nxy = [0.1, -0.1]\n", "env.stack.xy"),
        ("[training]\nenergy_weight = 0.5\n", "training.energy_weight"),
        ("[training]\nearly_stop_window = 0\n", "training.early_stop_window"),
        ("[training]\nearly_stop_success = nan\n", "training.early_stop_success"),
        ("[training]\nearly_stop_success = -0.5\n", "training.early_stop_success"),
        ("[training]\nearly_stop_success = 2.0\n", "training.early_stop_success"),
        ("[training]\nearly_stop_success = 1.01\n", "leave it out"),
        ("[training]\nearly_stop_success = 0.0\n", "(0, 1]"),
        ("[[chains.door]]\nname = \"reach\"\n[chains.door.skill]\nkind = \"reach\"\ntarget = \"block\"\nk = [-1.0, -1.0, -1.0]\nsuccess_sq = [1e-4, 1e-4, 1e-4]\n", "skill does not apply"),
        ("[[chains.stack]]\nname = \"reach\"\n[chains.stack.skill]\nkind = \"reach\"\ntarget = \"block\"\nk = [1.0, -1.0, -1.0]\nsuccess_sq = [1e-4, 1e-4, 1e-4]\n", "k must be finite and <= 0"),
    ];
    for (text, needle) in cases {
        let err = RunConfig::from_toml(text).unwrap_err().to_string();
        assert!(err.contains(needle), "config {text:?}: error '{err}' does not mention '{needle}'");
    }
}

#[test]
fn sampled_actions_differ_from_the_mean_and_replay_identically_from_the_same_seed() {
    let tmp = tempfile::tempdir().unwrap();
    let mut stage = loose_reach("reach");
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut stage.skill {
        r.success_sq = [1e-12; 3];
    }
    let run = |deterministic: bool| {
        let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
        env.reset(5);
        let mut policy = random_policy(tmp.path(), 3);
        run_learned(&mut env, &stage, &mut policy, StageLimits { horizon: 10, stop_on_success: true, deterministic }, &mut |_, _| {}).unwrap();
        env.sim().arm_q()
    };
    assert_eq!(run(false), run(false), "same policy seed, same samples");
    assert_ne!(run(false), run(true), "samples are not the mean action");
    assert_eq!(run(true), run(true));
}

#[test]
fn the_tally_counts_stages_after_a_continued_failure_apart_from_the_papers_protocol() {
    let stages = vec![StageConfig { continue_on_failure: true, ..loose_reach("a") }, loose_reach("b"), loose_reach("c")];
    let out = |success: bool| StageOutcome { success, steps: 1, unstable: false };
    let mut tally = Tally::new(3, 1);
    let once = |outcomes: Vec<StageOutcome>| ChainRun { first: outcomes.clone(), last: outcomes, retried: vec![], first_end: vec![] };
    tally.record(0, &stages, &once(vec![out(false), out(true), out(false)]));
    tally.record(0, &stages, &once(vec![out(true), out(true), out(true)]));
    assert_eq!(tally.attempts, [[2], [2], [2]]);
    assert_eq!(tally.successes, [[1], [2], [1]]);
    assert_eq!(tally.continued, [[1], [0], [0]]);
    assert_eq!(tally.clean_attempts, [[2], [1], [1]], "after a's failure, b and c are outside the paper's sample");
    assert_eq!(tally.clean_successes, [[1], [1], [1]]);
}

#[test]
fn a_failed_stage_with_a_retry_sends_the_chain_back_at_most_its_times() {
    let tmp = tempfile::tempdir().unwrap();
    let mut never = loose_reach("c");
    if let Skill::Learned(LearnedSkill::Reach(r)) = &mut never.skill {
        r.success_sq = [1e-12; 3];
    }
    let limits = StageLimits { horizon: 4, stop_on_success: true, deterministic: true };
    let mut env = TaskEnv::new(TaskKind::Stack, EnvConfig::default()).unwrap();
    let mut policies: ChainPolicies = (1..=3).map(|s| Some(random_policy(tmp.path(), s))).collect();
    let stages = vec![loose_reach("a"), loose_reach("b"), StageConfig { retry: Some(Retry { from: "b".into(), times: 2, skip: vec![] }), ..never.clone() }];
    env.reset(3);
    let mut steps = 0;
    let run = run_chain(&mut env, &stages, &mut policies, 3, limits, &mut |_, _, _| steps += 1).unwrap();
    assert_eq!(run.retried, [2, 2], "c failed three times and sent the chain back twice");
    assert_eq!(steps, 1 + 3 * (1 + 4), "a once, then b (loose: 1 step) and c (4 steps) three times");
    assert!(!run.passed(&stages, 3) && run.first.len() == 3 && run.last.len() == 3);
    let mut tally = Tally::new(3, 1);
    tally.record(0, &stages, &run);
    assert_eq!((tally.attempts, tally.retried), (vec![vec![1], vec![1], vec![1]], vec![vec![0], vec![0], vec![2]]), "rates count the first pass");
    let saved = ChainRun { last: vec![run.first[0], run.first[1], StageOutcome { success: true, ..run.first[2] }], ..run };
    assert!(saved.passed(&stages, 3), "the last pass decides the chain");
    let skipping = vec![loose_reach("a"), loose_reach("b"), StageConfig { retry: Some(Retry { from: "a".into(), times: 2, skip: vec!["b".into()] }), ..never }];
    env.reset(3);
    let mut ran = vec![];
    let run = run_chain(&mut env, &skipping, &mut policies, 3, limits, &mut |_, k, t| ran.extend((t == 0).then_some(k))).unwrap();
    assert_eq!(ran, [0, 1, 2, 0, 2, 0, 2], "the passes after a return leave b out");
    assert_eq!(run.last[1], run.first[1], "b keeps its first outcome");
    let text = RunConfig::default().to_toml();
    assert!(!text.contains("retry"), "the paper's chains do not retry and do not write the key");
}

#[test]
fn a_retry_must_go_back_to_an_earlier_stage() {
    let mut cfg = RunConfig::default();
    let cases = [("reach", 1, "", true), ("turn", 1, "", false), ("pull", 1, "", false), ("nowhere", 1, "", false), ("reach", 0, "", false), ("reach", 1, "grasp", true), ("reach", 1, "reach", false), ("reach", 1, "turn", false)];
    for (from, times, skip, ok) in cases {
        let skip = if skip.is_empty() { vec![] } else { vec![skip.to_string()] };
        cfg.chains.of_mut(TaskKind::Door)[2].retry = Some(Retry { from: from.into(), times, skip });
        let err = RunConfig::from_toml(&cfg.to_toml()).err().map(|e| e.to_string());
        assert_eq!(err.is_none(), ok, "retry from {from} x{times}: {err:?}");
        assert!(err.is_none_or(|e| e.contains("retry")));
    }
}
