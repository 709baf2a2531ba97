//! `train` never overwrites a trained stage by accident, a resume continues the same run or is refused
//! without touching a file, and its stdout is one JSON object a script can parse.
use std::path::Path;
use std::process::Command;

mod common;

const BIN: &str = env!("CARGO_BIN_EXE_skillchain");

fn train(dir: &Path, config: &str, out: &Path, extra: &[&str]) -> (bool, String, String) {
    let path = dir.join("cfg.toml");
    std::fs::write(&path, config).unwrap();
    let (path, out) = (path.to_string_lossy().to_string(), out.to_string_lossy().to_string());
    let mut args = vec!["train", "stack", "--config", &path, "--out", &out, "--seed", "5"];
    if !extra.contains(&"--episodes") {
        args.extend(["--episodes", "2"]);
    }
    args.extend_from_slice(extra);
    let o = Command::new(BIN).args(&args).output().unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into(), String::from_utf8_lossy(&o.stderr).into())
}

/// Every file under `dir` with its bytes.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let p = entry.path();
        if p.is_dir() {
            out.extend(snapshot(&p));
        } else {
            out.push((p.display().to_string(), std::fs::read(&p).unwrap()));
        }
    }
    out.sort();
    out
}

#[test]
fn training_onto_a_trained_run_is_refused_unless_forced_and_changes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let (ok, stdout, stderr) = train(tmp.path(), common::TINY, &run, &[]);
    assert!(ok, "{stderr}");
    let report: serde_json::Value = serde_json::from_str(stdout.trim()).expect("stdout is one JSON object");
    assert_eq!(report["run_dir"], run.display().to_string());
    assert_eq!(report["stages"][0]["stage"], "reach");
    assert!(!stderr.contains('\x1b'), "no colour codes when stderr is not a terminal: {stderr}");
    let before = snapshot(&run);
    let (ok, _, stderr) = train(tmp.path(), common::TINY, &run, &[]);
    assert!(!ok && stderr.contains("already holds a trained stage 'reach'") && stderr.contains("--resume"), "{stderr}");
    assert_eq!(snapshot(&run), before, "a refused train writes nothing");
    let (ok, _, stderr) = train(tmp.path(), common::TINY, &run, &["--force"]);
    assert!(ok, "--force overwrites on purpose: {stderr}");
}

#[test]
fn a_resume_with_another_seed_or_setting_is_refused_naming_both_values() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    assert!(train(tmp.path(), common::TINY, &run, &[]).0);
    let before = snapshot(&run);
    let other_seed = ["--resume", "--seed", "6"];
    let path = tmp.path().join("cfg.toml").to_string_lossy().to_string();
    let o = Command::new(BIN).args(["train", "stack", "--config", &path, "--out", &run.to_string_lossy(), "--episodes", "4"]).args(other_seed).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && stderr.contains("seed: run 5 vs now 6"), "{stderr}");
    let (ok, _, stderr) = train(tmp.path(), &common::TINY.replace("hidden = [32, 32]", "hidden = [16, 16]"), &run, &["--resume"]);
    assert!(!ok && stderr.contains("sac.hidden"), "{stderr}");
    let (ok, _, stderr) = train(tmp.path(), &common::TINY.replace("horizon = 40", "horizon = 30"), &run, &["--resume"]);
    assert!(!ok && stderr.contains("training.horizon: run 40 vs now 30"), "{stderr}");
    std::fs::write(tmp.path().join("cfg.toml"), common::TINY).unwrap();
    assert_eq!(snapshot(&run), before, "a refused resume writes nothing, run.json included");
    let (ok, _, stderr) = train(tmp.path(), common::TINY, &run, &["--resume", "--episodes", "4"]);
    assert!(ok, "the same settings with a larger budget resume: {stderr}");
}

#[test]
fn a_run_of_another_task_is_not_trained_over() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    assert!(train(tmp.path(), common::TINY, &run, &[]).0);
    let o = Command::new(BIN).args(["train", "door", "--stage", "reach", "--out", &run.to_string_lossy(), "--episodes", "1"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && stderr.contains("holds a stack run, not door"), "{stderr}");
}

#[test]
fn a_render_that_fails_leaves_an_existing_animation_intact() {
    let tmp = tempfile::tempdir().unwrap();
    let (out, empty) = (tmp.path().join("door.gif"), tmp.path().join("no-policies"));
    std::fs::create_dir_all(&empty).unwrap();
    std::fs::write(&out, b"an earlier animation").unwrap();
    // No policy for the first stage: nothing to render, after the output was opened.
    let o = Command::new(BIN).args(["render", "door", "--policies", &empty.to_string_lossy(), "--out", &out.to_string_lossy()]).output().unwrap();
    assert!(!o.status.success());
    assert_eq!(std::fs::read(&out).unwrap(), b"an earlier animation", "{}", String::from_utf8_lossy(&o.stderr));
    let leftovers: Vec<_> = std::fs::read_dir(tmp.path()).unwrap().flatten().map(|e| e.file_name()).collect();
    assert_eq!(leftovers.len(), 2, "no temporary file is left behind: {leftovers:?}");
}

#[test]
fn zero_counts_are_refused_with_exit_code_2_and_nothing_written() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("run").to_string_lossy().to_string();
    let cases: [&[&str]; 12] = [
        &["bench", "train", "--task", "door", "--stage", "reach", "--steps", "0"],
        &["bench", "train", "--task", "door", "--stage", "reach", "--threads", "0"],
        &["eval", "door", "--episodes", "0"],
        &["eval", "door", "--trials", "0"],
        &["train", "door", "--episodes", "0", "--out", &out],
        &["train", "door", "--max-steps", "0", "--out", &out],
        &["render", "door", "--episodes", "0", "--out", &out],
        &["render", "door", "--frame-every", "0", "--out", &out],
        &["bench", "env", "--task", "door", "--steps", "0"],
        &["bench", "sac", "--updates", "0"],
        &["bench", "sac", "--batch", "0"],
        &["bench", "sac", "--hidden", "0"],
    ];
    for args in cases {
        let o = Command::new(BIN).args(args).output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {stderr}");
        assert!(stderr.contains("0"), "{args:?} names the value: {stderr}");
    }
    assert!(!tmp.path().join("run").exists(), "no run directory was made");
}

#[test]
fn bench_train_refuses_a_stage_that_is_not_learned() {
    let o = Command::new(BIN).args(["bench", "train", "--task", "door", "--stage", "grasp", "--steps", "5"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && stderr.contains("grasp"), "{stderr}");
}

#[test]
fn export_xml_names_the_path_and_the_os_cause() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("missing-dir").join("door.xml");
    let o = Command::new(BIN).args(["export-xml", "door", "--out", &out.to_string_lossy()]).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && stderr.contains(&*out.to_string_lossy()) && stderr.contains("No such file or directory"), "{stderr}");
    assert!(!stderr.contains("File not found"), "MuJoCo's generic message is replaced: {stderr}");
}

#[test]
fn a_learner_larger_than_the_memory_is_refused_before_any_file_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    for (edit, key) in [("hidden = [32, 32]", "hidden = [100000, 100000]"), ("buffer_size = 10000", "buffer_size = 100000000000")] {
        let config = common::TINY.replace(edit, key);
        let run = tmp.path().join("big");
        let (ok, _, stderr) = train(tmp.path(), &config, &run, &[]);
        let name = if key.starts_with("hidden") { "sac.hidden" } else { "sac.buffer_size" };
        assert!(!ok && stderr.contains(name) && stderr.contains("GiB available"), "{stderr}");
        assert!(!run.exists(), "no run directory is made");
        let o = Command::new(BIN).args(["config", "--check", &tmp.path().join("cfg.toml").to_string_lossy()]).output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && stderr.contains(name), "config --check estimates memory too: {stderr}");
    }
}

/// `train.csv` without its wall-clock column.
fn rows_without_wall_clock(run: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(run.join("reach").join("train.csv")).unwrap();
    text.lines().map(|l| l.split(',').enumerate().filter(|(i, _)| *i != 12).map(|(_, f)| f).collect::<Vec<_>>().join(",")).collect()
}

#[test]
fn a_kill_at_any_write_of_a_checkpoint_resumes_to_the_uninterrupted_rows_and_policy() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    let (ok, _, stderr) = train(tmp.path(), common::TINY, &whole, &["--episodes", "6"]);
    assert!(ok, "{stderr}");
    let (rows, policy) = (rows_without_wall_clock(&whole), std::fs::read(whole.join("reach").join("policy.safetensors")).unwrap());
    assert_eq!(rows.len(), 7, "header and 6 episodes");
    for point in ["csv", "checkpoint", "policy"] {
        for n in [1, 2] {
            let run = tmp.path().join(format!("killed-{point}-{n}"));
            let cfg = tmp.path().join("cfg.toml");
            let o = Command::new(BIN)
                .args(["train", "stack", "--config", &cfg.to_string_lossy(), "--out", &run.to_string_lossy(), "--seed", "5", "--episodes", "6"])
                .env("SKILLCHAIN_TEST_KILL_AFTER", format!("{point}:{n}"))
                .output()
                .unwrap();
            assert!(!o.status.success(), "killed after {point} #{n}");
            let (ok, _, stderr) = train(tmp.path(), common::TINY, &run, &["--episodes", "6", "--resume"]);
            assert!(ok, "resume after a kill after {point} #{n}: {stderr}");
            assert_eq!(rows_without_wall_clock(&run), rows, "rows after a kill after {point} #{n}");
            assert!(std::fs::read(run.join("reach").join("policy.safetensors")).unwrap() == policy, "policy after a kill after {point} #{n}");
        }
    }
}

#[test]
fn a_kill_between_the_start_balance_and_the_checkpoint_resumes_with_the_checkpoints_rates() {
    let tmp = tempfile::tempdir().unwrap();
    // A second reach from a pool of 3 hand-overs, its starts balanced over the cube's yaw.
    let later = "\n[[chains.stack]]\nname = \"reach-again\"\ngripper = \"open\"\nepisodes = 6\n[chains.stack.skill]\nkind = \"reach\"\ntarget = \"base-block\"\nk = [-2.0, -2.0, -1.0]\nsuccess_sq = [1.25e-4, 1.25e-4, 1.75e-4]\n";
    let training = "start_pool_size = 3\nstart_balance = { bins = 64, share = 1.0, rate = 0.5 }";
    let config = common::TINY.replacen("success_sq = [1.25e-4, 1.25e-4, 1.75e-4]", "success_sq = [10.0, 10.0, 10.0]", 1).replace("early_stop_window = 50", training) + later;
    let stage = |run: &Path, extra: &[&str], kill: Option<&str>| {
        let mut args = vec!["--stage", "reach-again", "--episodes", "6"];
        args.extend_from_slice(extra);
        let cfg = tmp.path().join("cfg.toml");
        std::fs::write(&cfg, &config).unwrap();
        let (cfg, out) = (cfg.to_string_lossy().to_string(), run.to_string_lossy().to_string());
        let mut cmd = Command::new(BIN);
        cmd.args(["train", "stack", "--config", &cfg, "--out", &out, "--seed", "5"]).args(&args);
        if let Some(k) = kill {
            cmd.env("SKILLCHAIN_TEST_KILL_AFTER", k);
        }
        let o = cmd.output().unwrap();
        (o.status.success(), String::from_utf8_lossy(&o.stderr).to_string())
    };
    let (whole, killed) = (tmp.path().join("whole"), tmp.path().join("killed"));
    for run in [&whole, &killed] {
        assert!(train(tmp.path(), &config, run, &["--stage", "reach"]).0);
    }
    assert!(stage(&whole, &[], None).0);
    let (ok, _) = stage(&killed, &[], Some("balance:2"));
    assert!(!ok, "killed after the second write of the rates, before its checkpoint");
    let (ok, stderr) = stage(&killed, &["--resume"], None);
    assert!(ok && !stderr.contains("no start-balance rates"), "the rates of the checkpoint it resumes from are kept: {stderr}");
    let rows = |run: &Path| std::fs::read_to_string(run.join("reach-again/train.csv")).unwrap().lines().map(|l| l.split(',').enumerate().filter(|(i, _)| *i != 12).map(|(_, f)| f).collect::<Vec<_>>().join(",")).collect::<Vec<_>>();
    assert_eq!(rows(&killed), rows(&whole));
}

#[test]
fn set_overrides_reach_the_resolved_config_and_bad_ones_are_named() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    let (ok, _, stderr) = train(tmp.path(), common::TINY, &run, &["--set", "training.horizon=30"]);
    assert!(ok, "{stderr}");
    let stored = std::fs::read_to_string(run.join("config.toml")).unwrap();
    assert!(stored.contains("horizon = 30"), "the resolved config in the run holds the override");
    let csv = std::fs::read_to_string(run.join("reach").join("train.csv")).unwrap();
    assert!(csv.lines().nth(1).unwrap().starts_with("0,30,30,"), "episodes of 30 steps: {csv}");
    let o = Command::new(BIN).args(["eval", "door", "--episodes", "1", "--set", "training.horizon=abc"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && stderr.contains("horizon"), "{stderr}");
}

#[test]
fn a_failed_training_marks_its_run_and_eval_warns() {
    let tmp = tempfile::tempdir().unwrap();
    // The reach never succeeds in 2 episodes, so the second stage's start pool cannot be filled.
    let later = "\n[[chains.stack]]\nname = \"reach-again\"\ngripper = \"open\"\nepisodes = 2\n[chains.stack.skill]\nkind = \"reach\"\ntarget = \"block\"\nk = [-2.0, -2.0, -1.0]\nsuccess_sq = [1.25e-4, 1.25e-4, 1.75e-4]\n";
    let config = common::TINY.replace("early_stop_window = 50", "early_stop_window = 50\nstart_pool_size = 2\nstart_pool_max_attempts_per_state = 2") + later;
    let run = tmp.path().join("run");
    let (ok, _, stderr) = train(tmp.path(), &config, &run, &[]);
    assert!(!ok, "{stderr}");
    let failed: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(run.join("failed.json")).expect("failed.json")).unwrap();
    assert_eq!(failed["stage"], "reach-again");
    assert!(failed["error"].as_str().unwrap().contains("succeeded only"), "{failed}");
    let o = Command::new(BIN).args(["eval", "stack", "--policies", &run.to_string_lossy(), "--episodes", "1", "--trials", "1"]).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success() && stderr.contains("training failed"), "{stderr}");
    let (_, _, _) = train(tmp.path(), common::TINY, &run, &["--force"]);
    assert!(!run.join("failed.json").exists(), "a later train removes the mark");
}

#[test]
fn progress_goes_to_stderr_as_lines_when_it_is_not_a_terminal() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("cfg.toml");
    std::fs::write(&cfg, common::TINY).unwrap();
    let out = tmp.path().join("run");
    let o = Command::new(BIN)
        .args(["train", "stack", "--config", &cfg.to_string_lossy(), "--out", &out.to_string_lossy(), "--seed", "5", "--episodes", "4"])
        .env("SKILLCHAIN_TEST_PROGRESS_EVERY_MS", "0")
        .env("NO_COLOR", "1")
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    let lines: Vec<&str> = stderr.lines().filter(|l| l.contains("progress") && l.contains("stage=reach")).collect();
    assert!(o.status.success() && lines.len() >= 3, "{stderr}");
    assert!(lines[0].contains("episode=") && lines[0].contains("env_steps=") && lines[0].contains("success_rate=") && lines[0].contains("eta_s="), "{}", lines[0]);
    assert!(!stderr.contains('\x1b'), "NO_COLOR: {stderr}");
}

#[test]
fn training_into_the_shipped_policies_is_refused_without_force() {
    let tmp = tempfile::tempdir().unwrap();
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).ancestors().nth(2).unwrap();
    let target = repo.join("policies").join("stack").join("never-trained-here");
    let (ok, _, stderr) = train(tmp.path(), common::TINY, &target, &[]);
    assert!(!ok && stderr.contains("shipped policies") && stderr.contains("--force"), "{stderr}");
    assert!(!target.exists(), "nothing written into policies/");
}
