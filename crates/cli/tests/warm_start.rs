//! `train --warm-start` and `--max-steps` on the real binary: the stage starts from another run's actor,
//! keeps it through `sac.actor_warmup_updates`, records where it came from and stops at its step budget.
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_skillchain");

mod common;

/// [`common::TINY`] with the actor not updated during the first 10 000 updates.
fn tiny_warm() -> String {
    common::TINY.replace("buffer_size = 10000", "buffer_size = 10000\nactor_warmup_updates = 10000")
}

fn run(args: &[&str]) -> (bool, String) {
    let out = Command::new(BIN).args(args).output().expect("binary runs");
    (out.status.success(), format!("{}\n{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr)))
}

fn train(config: &Path, out: &Path, extra: &[&str]) -> (bool, String) {
    let (config, out) = (config.to_string_lossy(), out.to_string_lossy());
    let mut args = vec!["train", "stack", "--config", &config, "--out", &out, "--seed", "5"];
    args.extend_from_slice(extra);
    run(&args)
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("reach/summary.json")).unwrap()).unwrap()
}

#[test]
fn warm_start_keeps_the_source_actor_records_it_and_stops_at_the_step_budget() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tmp.path().join("tiny.toml");
    std::fs::write(&config, common::TINY).unwrap();
    let (source, warm) = (tmp.path().join("source"), tmp.path().join("warm"));
    let (ok, out) = train(&config, &source, &["--episodes", "4"]);
    assert!(ok, "{out}");
    std::fs::write(&config, tiny_warm()).unwrap();
    let source_s = source.to_string_lossy().to_string();
    let (ok, out) = train(&config, &warm, &["--stage", "reach", "--episodes", "100", "--max-steps", "100", "--warm-start", &source_s]);
    assert!(ok, "{out}");
    let read = |dir: &Path| std::fs::read(dir.join("reach/policy.safetensors")).unwrap();
    assert!(read(&warm) == read(&source), "the actor changed during its warm-up updates");
    let (s, src) = (summary(&warm), summary(&source));
    assert_eq!(s["warm_start"]["from"], source_s.as_str(), "{s}");
    assert_eq!(s["warm_start"]["env_steps"], src["env_steps"]);
    let steps = s["env_steps"].as_u64().unwrap();
    assert!((100..140).contains(&steps), "stopped at {steps} steps, budget 100, horizon 40");
    assert!(s["updates"].as_u64().unwrap() > 0, "no update ran: {s}");
    // A stage warm-started from a warm-started one counts both sources' steps.
    let (again, warm_s) = (tmp.path().join("again"), warm.to_string_lossy().to_string());
    let (ok, out) = train(&config, &again, &["--stage", "reach", "--episodes", "2", "--warm-start", &warm_s]);
    assert!(ok, "{out}");
    assert_eq!(summary(&again)["warm_start"]["env_steps"].as_u64().unwrap(), steps + src["env_steps"].as_u64().unwrap());
    // Trained again without a warm start (overwriting it on purpose), the stage no longer claims one.
    let (ok, out) = train(&config, &warm, &["--stage", "reach", "--episodes", "2", "--force"]);
    assert!(ok, "{out}");
    assert!(summary(&warm).get("warm_start").is_none() && !warm.join("reach/warm_start.json").exists());
}

#[test]
fn warm_start_refuses_a_missing_policy_or_a_missing_stage() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tmp.path().join("tiny.toml");
    std::fs::write(&config, tiny_warm()).unwrap();
    let empty = tmp.path().join("empty");
    std::fs::create_dir_all(&empty).unwrap();
    let empty_s = empty.to_string_lossy().to_string();
    let (ok, out) = train(&config, &tmp.path().join("a"), &["--stage", "reach", "--episodes", "2", "--warm-start", &empty_s]);
    assert!(!ok && out.contains("policy.safetensors"), "{out}");
    let (ok, out) = train(&config, &tmp.path().join("b"), &["--episodes", "2", "--warm-start", &empty_s]);
    assert!(!ok && out.contains("--stage"), "{out}");
}
