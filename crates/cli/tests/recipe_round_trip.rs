//! `train --recipe FILE` over a whole chain on a tiny budget, then `eval --json` of the run: every learned
//! stage trained in chain order under its own settings, the recipe kept in the run directory, and the
//! report naming the recipe, the protocol and which stages are learned.
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_skillchain");

/// The stack chain with loose success boxes; grasp and put may fail (so the later stages' start pools fill
/// with untrained earlier stages): an assisted recipe, since `continue_on_failure` is beyond the paper.
const TINY_STACK: &str = r#"
name = "tiny"
task = "stack"
protocol = "assisted"
[sac]
hidden = [32, 32]
batch = 32
learning_starts = 64
buffer_size = 10000
[training]
horizon = 30
checkpoint_every_episodes = 2
start_pool_size = 2
[[stages]]
name = "reach"
gripper = "open"
episodes = 4
training = { horizon = 20, terminate_on_success = false }
skill = { kind = "reach", target = "block", k = [-2.0, -2.0, -1.0], success_sq = [10.0, 10.0, 10.0] }
[[stages]]
name = "grasp"
gripper = "closed"
continue_on_failure = true
skill = { kind = "grasp", close_steps = 5 }
[[stages]]
name = "reach-over"
gripper = "closed"
episodes = 3
max_env_steps = 50
sac = { hidden = [16, 16] }
training = { terminate_on_success = false }
skill = { kind = "reach", target = "base-block", offset = [0.0, 0.0, 0.05], k = [-2.0, -2.0, -1.0], success_sq = [10.0, 10.0, 10.0] }
[[stages]]
name = "put"
gripper = "open"
continue_on_failure = true
skill = { kind = "put", check = "stacked", open_steps = 5, retreat_joint = 4, retreat_action = -0.5, retreat_steps = 5, xy_tolerance = 0.02, z_tolerance = 0.005 }
"#;

fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(BIN).args(args).output().expect("binary runs");
    (out.status.success(), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

fn summary(dir: &std::path::Path, stage: &str) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join(stage).join("summary.json")).unwrap()).unwrap()
}

#[test]
fn a_recipe_trains_its_whole_chain_and_eval_reports_recipe_protocol_and_learned_stages() {
    let tmp = tempfile::tempdir().unwrap();
    let recipe = tmp.path().join("tiny.toml");
    std::fs::write(&recipe, TINY_STACK).unwrap();
    let out = tmp.path().join("run");
    let (ok, stdout, stderr) = run(&["train", "stack", "--recipe", &recipe.to_string_lossy(), "--out", &out.to_string_lossy(), "--seed", "3"]);
    assert!(ok, "{stdout}\n{stderr}");
    assert_eq!(std::fs::read_to_string(out.join("recipe.toml")).unwrap(), TINY_STACK, "the recipe is kept with the run");
    let (reach, over) = (summary(&out, "reach"), summary(&out, "reach-over"));
    assert_eq!(reach["episodes"], 4);
    assert_eq!(reach["env_steps"], 80, "4 episodes x the stage's own horizon of 20");
    assert_eq!((over["env_steps"].as_u64(), over["episodes"].as_u64()), (Some(60), Some(2)), "the 50-step budget ends the stage after the episode that passes it: {over}");
    let over_cfg = std::fs::read_to_string(out.join("reach-over/config.toml")).unwrap();
    assert!(over_cfg.contains("hidden = [\n    16,\n    16,\n]"), "the stage's own network size");

    let policies = std::fs::read(out.join("reach/policy.safetensors")).unwrap();
    let (ok, _, stderr) = run(&["train", "stack", "--out", &out.to_string_lossy(), "--seed", "3", "--resume"]);
    assert!(ok, "resuming from the run's own recipe: {stderr}");
    assert_eq!(std::fs::read(out.join("reach/policy.safetensors")).unwrap(), policies, "a finished stage is not retrained");

    let (ok, stdout, stderr) = run(&["eval", "stack", "--policies", &out.to_string_lossy(), "--trials", "1", "--episodes", "2", "--json"]);
    assert!(ok, "{stderr}");
    let report: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(report["recipe"], "tiny");
    assert_eq!(report["protocol"], "assisted");
    let stages: Vec<(String, bool)> = report["stages"].as_array().unwrap().iter().map(|s| (s["name"].as_str().unwrap().to_string(), s["learned"].as_bool().unwrap())).collect();
    let expected = [("reach", true), ("grasp", false), ("reach-over", true), ("put", false)];
    assert_eq!(stages, expected.map(|(n, l)| (n.to_string(), l)));
}

#[test]
fn an_unknown_recipe_or_one_for_another_task_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let (ok, _, stderr) = run(&["eval", "door", "--recipe", "no-such-recipe", "--episodes", "1", "--trials", "1"]);
    assert!(!ok && stderr.contains("no recipe 'no-such-recipe' for door") && stderr.contains("assisted"), "{stderr}");
    let recipe = tmp.path().join("tiny.toml");
    std::fs::write(&recipe, TINY_STACK).unwrap();
    let (ok, _, stderr) = run(&["train", "door", "--recipe", &recipe.to_string_lossy(), "--out", &tmp.path().join("r").to_string_lossy()]);
    assert!(!ok && stderr.contains("is for stack, not door"), "{stderr}");
    let (ok, _, stderr) = run(&["train", "door", "--recipe", "paper", "--config", &recipe.to_string_lossy()]);
    assert!(!ok && stderr.contains("--config"), "--recipe and --config exclude each other: {stderr}");
}

#[test]
fn a_stage_ends_once_its_selection_scores_every_held_out_episode_when_asked() {
    let tmp = tempfile::tempdir().unwrap();
    // The reach's box holds every state: the first selection (after 2 episodes) scores 1.0.
    let recipe = TINY_STACK.replace("start_pool_size = 2", "start_pool_size = 2\nselect_every_episodes = 2\nselect_episodes = 3\nselect_stop_when_perfect = true");
    let path = tmp.path().join("stop.toml");
    std::fs::write(&path, &recipe).unwrap();
    let out = tmp.path().join("run");
    let (ok, stdout, stderr) = run(&["train", "stack", "--recipe", &path.to_string_lossy(), "--out", &out.to_string_lossy(), "--stage", "reach"]);
    assert!(ok, "{stdout}\n{stderr}");
    let reach = summary(&out, "reach");
    assert_eq!(reach["episodes"], 2, "stopped at the first perfect selection, not the budget of 4: {reach}");
    assert_eq!(reach["selected"]["success_rate"], 1.0);
}

#[test]
fn the_end_to_end_recipe_trains_one_policy_and_evaluates_in_the_same_shape() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("e2e");
    let out_s = out.to_str().unwrap();
    let (ok, _, stderr) = run(&["train", "door", "--recipe", "end-to-end", "--max-steps", "600", "--seed", "2", "--out", out_s,
        "--set", "sac.hidden=[16, 16]", "--set", "sac.learning_starts=100", "--set", "training.select_episodes=2"]);
    assert!(ok, "{stderr}");
    let stage = out.join("whole-task");
    for file in ["train.csv", "policy.safetensors", "summary.json", "selection.json"] {
        assert!(stage.join(file).exists(), "{file} missing");
    }
    let csv = std::fs::read_to_string(stage.join("train.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2, "600 steps are two 500-step episodes (the budget ends at an episode end)");
    let (ok, stdout, stderr) = run(&["eval", "door", "--policies", out_s, "--trials", "1", "--episodes", "2", "--json"]);
    assert!(ok, "{stderr}");
    let e2e: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!((e2e["recipe"].as_str(), e2e["protocol"].as_str()), (Some("end-to-end"), Some("end-to-end")));
    assert_eq!(e2e["stages"].as_array().unwrap().len(), 1);
    assert_eq!(e2e["stages"][0]["learned"], true);
    let (ok, stdout, stderr) = run(&["eval", "door", "--recipe", "paper", "--trials", "1", "--episodes", "1", "--json"]);
    assert!(ok, "{stderr}");
    let paper: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    // `failures` appears only for a stage that failed somewhere.
    let keys = |v: &serde_json::Value| v.as_object().unwrap().keys().filter(|k| *k != "failures").cloned().collect::<Vec<_>>();
    assert_eq!(keys(&e2e), keys(&paper), "the same report shape as the paper recipe's");
    assert_eq!(keys(&e2e["stages"][0]), keys(&paper["stages"][0]));
}
