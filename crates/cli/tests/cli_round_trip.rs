//! CLI round trips on the real binary: train a stage into a temp dir (updates really running), evaluate it,
//! read the CSV/plot/JSON outputs, resume bit-identically, and reject bad input clearly.
use std::path::Path;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_skillchain");

use common::TINY;

mod common;

fn run(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(BIN).args(args).output().expect("binary runs");
    (out.status.success(), String::from_utf8_lossy(&out.stdout).into(), String::from_utf8_lossy(&out.stderr).into())
}

fn write_config(dir: &Path) -> String {
    let path = dir.join("tiny.toml");
    std::fs::write(&path, TINY).unwrap();
    path.to_string_lossy().into()
}

fn train(config: &str, out: &Path, episodes: &str, resume: bool) {
    train_with(config, out, episodes, &[], resume);
}

/// `train` with further arguments.
fn train_with(config: &str, out: &Path, episodes: &str, extra: &[&str], resume: bool) {
    let out_s = out.to_string_lossy();
    let mut args = vec!["train", "stack", "--config", config, "--out", &out_s, "--seed", "5", "--episodes", episodes];
    args.extend_from_slice(extra);
    if resume {
        args.push("--resume");
    }
    let (ok, stdout, stderr) = run(&args);
    assert!(ok, "train failed: {stdout}\n{stderr}");
}

/// A `train.csv` row without its wall-clock column (`wall_s`, the 13th), the one field a rerun changes.
fn without_wall_clock(row: &str) -> String {
    row.split(',').enumerate().filter(|(i, _)| *i != 12).map(|(_, f)| f).collect::<Vec<_>>().join(",")
}

fn csv_rows(dir: &Path) -> Vec<String> {
    std::fs::read_to_string(dir.join("reach/train.csv")).unwrap().lines().skip(1).map(String::from).collect()
}

/// The reach's `train.csv` rows without their wall-clock column.
fn csv_rows_without_wall_clock(dir: &Path) -> Vec<String> {
    csv_rows(dir).iter().map(|r| without_wall_clock(r)).collect()
}

#[test]
fn train_then_eval_produces_csv_plot_policy_and_json() {
    let tmp = tempfile::tempdir().unwrap();
    let config = write_config(tmp.path());
    let run_dir = tmp.path().join("run");
    train(&config, &run_dir, "6", false);
    let rows = csv_rows(&run_dir);
    assert_eq!(rows.len(), 6);
    let last: Vec<&str> = rows[5].split(',').collect();
    assert_eq!(last[1], "240", "6 episodes x 40 steps");
    assert!(last[6].parse::<f64>().unwrap() > 0.0, "critic loss logged: updates ran");
    // Every reward term is named, and an episode's terms sum to its return.
    let text = std::fs::read_to_string(run_dir.join("reach/train.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    assert_eq!(header[13..], ["r_position", "r_distance", "r_tilt", "r_held_xy", "r_energy", "r_success_bonus", "r_object_lost"]);
    for row in &rows {
        let f: Vec<f64> = row.split(',').map(|v| v.parse().unwrap()).collect();
        let terms: f64 = f[13..].iter().sum();
        assert!((terms - f[3]).abs() < 1e-4 * (1.0 + f[3].abs()), "terms {terms} vs return {}: {row}", f[3]);
    }
    for f in ["reach/policy.safetensors", "reach/reward.png", "reach/summary.json", "config.toml", "run.json"] {
        assert!(run_dir.join(f).exists(), "missing {f}");
    }
    let summary: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(run_dir.join("reach/summary.json")).unwrap()).unwrap();
    assert!(summary["updates"].as_u64().unwrap() > 100, "{summary}");
    assert_eq!(summary["seed"], 5, "the run's seed is kept with the stage");
    let (ok, stdout, stderr) = run(&["eval", "stack", "--policies", &run_dir.to_string_lossy(), "--trials", "2", "--episodes", "3", "--json"]);
    assert!(ok, "{stderr}");
    let report: serde_json::Value = serde_json::from_str(stdout.trim()).unwrap();
    assert_eq!(report["task"], "stack");
    assert_eq!(report["stages"][0]["name"], "reach");
    assert_eq!(report["stages"][0]["trials"].as_array().unwrap().len(), 2);
    let mean = report["chain"]["mean"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&mean));
    // A 6-episode reach fails: its failed episodes' end states are summarised.
    let failures = &report["stages"][0]["failures"];
    assert_eq!(failures["episodes"], 6, "{report}");
    assert!(failures["median"]["xy_error_m"].as_f64().unwrap() > 0.0, "{failures}");
    let (ok, stdout, _) = run(&["plot", &run_dir.to_string_lossy(), &run_dir.to_string_lossy(), "--out", &tmp.path().to_string_lossy()]);
    assert!(ok && stdout.contains("reach.png"), "{stdout}");
    let (ok, stdout, stderr) = run(&["plot", "--versus-steps", &run_dir.to_string_lossy(), "--out", &tmp.path().to_string_lossy()]);
    assert!(ok && stdout.contains("success_vs_env_steps.png") && tmp.path().join("success_vs_env_steps.png").exists(), "{stdout}{stderr}");
    let (ok, _, stderr) = run(&["plot", "--versus-steps", &tmp.path().to_string_lossy()]);
    assert!(!ok && stderr.contains("run.json"), "a directory that is not a run is named: {stderr}");
}

#[test]
fn resuming_keeps_a_finished_stage_that_has_no_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let config = write_config(tmp.path());
    let run_dir = tmp.path().join("run");
    train(&config, &run_dir, "4", false);
    // As when shipped policies are copied into a run directory: policy, CSV and summary, no checkpoint.
    std::fs::remove_dir_all(run_dir.join("reach/checkpoint")).unwrap();
    let files = ["reach/policy.safetensors", "reach/train.csv", "reach/summary.json"];
    let before: Vec<Vec<u8>> = files.iter().map(|f| std::fs::read(run_dir.join(f)).unwrap()).collect();
    train(&config, &run_dir, "6", true);
    for (f, old) in files.iter().zip(&before) {
        assert_eq!(&std::fs::read(run_dir.join(f)).unwrap(), old, "{f} was rewritten");
    }
    assert!(!run_dir.join("reach/checkpoint").exists(), "the stage was retrained");
}

#[test]
fn resumed_training_equals_uninterrupted_training_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let config = write_config(tmp.path());
    let (whole, split) = (tmp.path().join("whole"), tmp.path().join("split"));
    train(&config, &whole, "6", false);
    train(&config, &split, "4", false);
    train(&config, &split, "6", true);
    let policy = |d: &Path| std::fs::read(d.join("reach/policy.safetensors")).unwrap();
    assert_eq!(policy(&whole), policy(&split), "resumed policy differs from the uninterrupted one");
    assert_eq!(csv_rows_without_wall_clock(&whole), csv_rows_without_wall_clock(&split));
}

/// Raising a stage's step budget and resuming (what `--max-steps` or an edited `recipe.toml` budget does)
/// trains exactly as a run given the larger budget from the start: the old budget only ended the loop.
#[test]
fn a_raised_step_budget_resumes_to_the_run_trained_with_it_from_the_start() {
    let tmp = tempfile::tempdir().unwrap();
    let config = write_config(tmp.path());
    let (whole, split) = (tmp.path().join("whole"), tmp.path().join("split"));
    let train_steps = |dir: &Path, steps: &str, resume: bool| train_with(&config, dir, "20", &["--max-steps", steps], resume);
    train_steps(&whole, "230", false);
    // 90 steps end the loop after the 3rd 40-step episode (the first end past the budget), off the
    // 2-episode checkpoint grid, so that stop writes a checkpoint the longer run never wrote; the resume
    // goes on to the 6th episode.
    train_steps(&split, "90", false);
    assert_eq!(csv_rows(&split).len(), 3);
    train_steps(&split, "230", true);
    let policy = |d: &Path| std::fs::read(d.join("reach/policy.safetensors")).unwrap();
    assert_eq!(policy(&whole), policy(&split), "the resumed policy differs from the one trained with the larger budget");
    assert_eq!(csv_rows(&whole).len(), 6);
    assert_eq!(csv_rows_without_wall_clock(&whole), csv_rows_without_wall_clock(&split));
}

#[test]
fn tasks_json_lists_sizes_and_stages() {
    let (ok, stdout, _) = run(&["tasks", "--json"]);
    assert!(ok);
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    let door = &v[0];
    assert_eq!((door["task"].as_str(), door["obs_dim"].as_u64(), door["action_dim"].as_u64()), (Some("door"), Some(46), Some(8)));
    let names: Vec<&str> = door["stages"].as_array().unwrap().iter().map(|s| s["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["reach", "grasp", "turn", "pull"]);
    assert_eq!(door["stages"][1]["kind"], "scripted");
    assert_eq!(v[3]["obs_dim"], 57);
}

#[test]
fn bad_input_gives_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let (ok, _, stderr) = run(&["eval", "cupboard"]);
    assert!(!ok && stderr.contains("unknown task 'cupboard'"), "{stderr}");
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, "[training]\nhorizonn = 3\n").unwrap();
    let (ok, _, stderr) = run(&["config", "--check", &bad.to_string_lossy()]);
    assert!(!ok && stderr.contains("horizonn"), "{stderr}");
    std::fs::write(&bad, "[training]\nhorizon = 0\n").unwrap();
    let (ok, _, stderr) = run(&["config", "--check", &bad.to_string_lossy()]);
    assert!(!ok && stderr.contains("training.horizon"), "{stderr}");
    let (ok, _, stderr) = run(&["eval", "door", "--policies", &tmp.path().to_string_lossy(), "--episodes", "1", "--trials", "1"]);
    assert!(!ok && stderr.contains("no trained policy for stage 'reach'"), "{stderr}");
    let corrupt = tmp.path().join("reach");
    std::fs::create_dir_all(&corrupt).unwrap();
    std::fs::write(corrupt.join("policy.safetensors"), b"not a safetensors file").unwrap();
    let (ok, _, stderr) = run(&["eval", "door", "--policies", &tmp.path().to_string_lossy(), "--episodes", "1", "--trials", "1"]);
    assert!(!ok && stderr.to_lowercase().contains("policy.safetensors"), "{stderr}");
}

#[test]
fn export_xml_writes_a_self_contained_scene() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("door.xml");
    let (ok, _, stderr) = run(&["export-xml", "door", "--out", &out.to_string_lossy()]);
    assert!(ok, "{stderr}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("latch") && !text.contains("<include"), "exported scene must be self-contained");
}

#[test]
fn export_xml_writes_the_configured_nut_material() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tmp.path().join("nut.toml");
    std::fs::write(&config, "[env.nut]\ndensity = 100.0\nfriction = [0.95, 0.3, 0.1]\n").unwrap();
    let (light, heavy) = (tmp.path().join("light.xml"), tmp.path().join("heavy.xml"));
    let (ok, _, stderr) = run(&["export-xml", "nut-square", "--config", &config.to_string_lossy(), "--out", &light.to_string_lossy()]);
    assert!(ok, "{stderr}");
    let (ok, _, stderr) = run(&["export-xml", "nut-square", "--out", &heavy.to_string_lossy()]);
    assert!(ok, "{stderr}");
    let (light, heavy) = (std::fs::read_to_string(light).unwrap(), std::fs::read_to_string(heavy).unwrap());
    // MuJoCo's writer leaves out values equal to its defaults (the rolling friction 0.0001).
    assert!(light.contains(r#"friction="0.95 0.3 0.1""#) && light.contains(r#"density="100""#), "{light}");
    assert!(heavy.contains(r#"friction="0.95 0.02""#) && heavy.contains(r#"density="300""#), "{heavy}");
}

#[test]
fn selection_ships_the_best_deterministic_actor_and_keeps_the_last() {
    let tmp = tempfile::tempdir().unwrap();
    // A success box every state is in, with full-length episodes so that updates run: the first
    // evaluation (episode 2) scores 1.0 and later ties do not replace it, so the shipped policy is episode
    // 2's actor, not the last one.
    let select = "terminate_on_success = false\nselect_every_episodes = 2\nselect_episodes = 3";
    let config = TINY.replace("early_stop_window = 50", select)
        .replace("success_sq = [1.25e-4, 1.25e-4, 1.75e-4]", "success_sq = [10.0, 10.0, 10.0]");
    let path = tmp.path().join("select.toml");
    std::fs::write(&path, config).unwrap();
    let run_dir = tmp.path().join("run");
    train(&path.to_string_lossy(), &run_dir, "6", false);
    let read = |f: &str| std::fs::read(run_dir.join("reach").join(f)).unwrap();
    let summary: serde_json::Value = serde_json::from_slice(&read("summary.json")).unwrap();
    assert_eq!(summary["selected"]["episode"], 2, "{summary}");
    assert_eq!(summary["selected"]["success_rate"], 1.0);
    assert!(read("policy.safetensors") == read("best_policy.safetensors"), "the best actor is shipped");
    assert!(read("policy.safetensors") != read("final_policy.safetensors"), "the last actor is kept apart");
    let bad = TINY.replace("early_stop_window = 50", "select_every_episodes = 3");
    std::fs::write(&path, bad).unwrap();
    let (ok, _, stderr) = run(&["train", "stack", "--config", &path.to_string_lossy(), "--out", &tmp.path().join("bad").to_string_lossy()]);
    assert!(!ok && stderr.contains("select_every_episodes"), "{stderr}");
}

#[test]
fn a_selection_that_never_succeeds_ships_the_last_actor() {
    let tmp = tempfile::tempdir().unwrap();
    // A success box no state reaches: every evaluation scores 0, so no evaluation says which actor is
    // better, and the last one ships (a tie would otherwise keep the first, barely trained one).
    let select = "terminate_on_success = false\nselect_every_episodes = 2\nselect_episodes = 3";
    let config = TINY.replace("early_stop_window = 50", select).replace("success_sq = [1.25e-4, 1.25e-4, 1.75e-4]", "success_sq = [1e-12, 1e-12, 1e-12]");
    let path = tmp.path().join("never.toml");
    std::fs::write(&path, config).unwrap();
    let run_dir = tmp.path().join("run");
    train(&path.to_string_lossy(), &run_dir, "6", false);
    let read = |f: &str| std::fs::read(run_dir.join("reach").join(f)).unwrap();
    let summary: serde_json::Value = serde_json::from_slice(&read("summary.json")).unwrap();
    assert!(summary.get("selected").is_none(), "{summary}");
    let selection: serde_json::Value = serde_json::from_slice(&read("selection.json")).unwrap();
    assert_eq!(selection["success_rate"], 0.0, "the evaluations ran");
    assert!(read("policy.safetensors") != read("best_policy.safetensors"), "the first evaluated actor is not shipped");
}

#[test]
fn selection_scope_scripted_scores_the_grasp_after_the_hand_over() {
    let tmp = tempfile::tempdir().unwrap();
    // Every state is in the reach's success box, so each held-out reach hands over at once, with the open
    // hand far above the cube: scored alone it succeeds, scored through the grasp that follows it fails.
    let grasp = "\n[[chains.stack]]\nname = \"grasp\"\ngripper = \"closed\"\n[chains.stack.skill]\nkind = \"grasp\"\nclose_steps = 10\n";
    let rate_with = |scope: &str| {
        let select = format!("select_every_episodes = 2\nselect_episodes = 3\nselect_scope = \"{scope}\"");
        let config = TINY.replace("early_stop_window = 50", &select).replace("success_sq = [1.25e-4, 1.25e-4, 1.75e-4]", "success_sq = [10.0, 10.0, 10.0]") + grasp;
        let path = tmp.path().join(format!("scope_{scope}.toml"));
        std::fs::write(&path, config).unwrap();
        let run_dir = tmp.path().join(format!("run_{scope}"));
        train(&path.to_string_lossy(), &run_dir, "2", false);
        // selection.json holds the best evaluation (summary.json names it only when it ships, rate > 0).
        let selection: serde_json::Value = serde_json::from_slice(&std::fs::read(run_dir.join("reach/selection.json")).unwrap()).unwrap();
        selection["success_rate"].as_f64().unwrap()
    };
    assert_eq!(rate_with("stage"), 1.0);
    assert_eq!(rate_with("scripted"), 0.0);
}

#[test]
fn selection_scope_chain_needs_the_later_stages_policies_and_says_which() {
    let tmp = tempfile::tempdir().unwrap();
    let later = "\n[[chains.stack]]\nname = \"reach-again\"\ngripper = \"open\"\nepisodes = 2\n[chains.stack.skill]\nkind = \"reach\"\ntarget = \"block\"\nk = [-2.0, -2.0, -1.0]\nsuccess_sq = [1.25e-4, 1.25e-4, 1.75e-4]\n";
    let select = "select_every_episodes = 2\nselect_episodes = 3\nselect_scope = \"chain\"";
    let path = tmp.path().join("chain.toml");
    std::fs::write(&path, TINY.replace("early_stop_window = 50", select) + later).unwrap();
    let out = tmp.path().join("run").to_string_lossy().to_string();
    let (ok, _, stderr) = run(&["train", "stack", "--stage", "reach", "--config", &path.to_string_lossy(), "--out", &out, "--episodes", "2"]);
    assert!(!ok && stderr.contains("reach-again"), "{stderr}");
}

#[test]
fn a_run_resumed_into_selection_considers_the_actor_it_starts_from() {
    let tmp = tempfile::tempdir().unwrap();
    let (plain, select) = ("early_stop_window = 50", "select_every_episodes = 4\nselect_episodes = 3");
    let always = |c: String| c.replace("success_sq = [1.25e-4, 1.25e-4, 1.75e-4]", "success_sq = [10.0, 10.0, 10.0]");
    let (first, second) = (tmp.path().join("plain.toml"), tmp.path().join("select.toml"));
    std::fs::write(&first, always(TINY.replace("early_stop_window = 50", plain))).unwrap();
    std::fs::write(&second, always(TINY.replace("early_stop_window = 50", select))).unwrap();
    let run_dir = tmp.path().join("run");
    train(&first.to_string_lossy(), &run_dir, "2", false);
    train(&second.to_string_lossy(), &run_dir, "4", true);
    // Every actor scores 1.0 and ties keep the first: the resumed actor (episode 2), not episode 4's.
    let summary: serde_json::Value = serde_json::from_slice(&std::fs::read(run_dir.join("reach/summary.json")).unwrap()).unwrap();
    assert_eq!(summary["selected"]["episode"], 2, "{summary}");
}

#[test]
fn start_pool_refresh_and_balance_change_the_starts_and_resume_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    // The reach hands over at once (every state is in its box); the second reach trains from its pool of 3
    // states, rebuilt every 2 episodes from a fresh reset stream when refreshing, or drawn toward the cube
    // headings it fails when balancing (64 bins: the cubes' yaw spans 0.25 rad).
    let later = "\n[[chains.stack]]\nname = \"reach-again\"\ngripper = \"open\"\nepisodes = 6\n[chains.stack.skill]\nkind = \"reach\"\ntarget = \"base-block\"\nk = [-2.0, -2.0, -1.0]\nsuccess_sq = [1.25e-4, 1.25e-4, 1.75e-4]\n";
    let config = |name: &str, extra: &str| {
        let training = format!("start_pool_size = 3\n{extra}");
        let text = TINY.replacen("success_sq = [1.25e-4, 1.25e-4, 1.75e-4]", "success_sq = [10.0, 10.0, 10.0]", 1).replace("early_stop_window = 50", &training) + later;
        let path = tmp.path().join(format!("{name}.toml"));
        std::fs::write(&path, text).unwrap();
        path.to_string_lossy().to_string()
    };
    let fixed = config("fixed", "");
    let refreshed = config("refreshed", "start_pool_refresh_episodes = 2");
    let balanced = config("balanced", "start_balance = { bins = 64, share = 1.0, rate = 0.5 }");
    let run_stage = |stage: &str, config: &str, dir: &Path, episodes: &str, resume: bool| {
        let out = dir.to_string_lossy();
        let mut args = vec!["train", "stack", "--stage", stage, "--config", config, "--out", &out, "--seed", "5", "--episodes", episodes];
        if resume {
            args.push("--resume");
        }
        let (ok, stdout, stderr) = run(&args);
        assert!(ok, "train failed: {stdout}\n{stderr}");
    };
    let rows = |dir: &Path| -> Vec<String> {
        let text = std::fs::read_to_string(dir.join("reach-again/train.csv")).unwrap();
        text.lines().skip(1).map(without_wall_clock).collect()
    };
    let dir = |name: &str| tmp.path().join(name);
    let (plain, whole, split, balanced_whole, balanced_split) = (dir("plain"), dir("whole"), dir("split"), dir("bw"), dir("bs"));
    let stage_run = |config: &str, dir: &Path, episodes: &str, resume: bool| run_stage("reach-again", config, dir, episodes, resume);
    for dir in [&plain, &whole, &split, &balanced_whole, &balanced_split] {
        run_stage("reach", &fixed, dir, "2", false);
    }
    stage_run(&fixed, &plain, "6", false);
    stage_run(&refreshed, &whole, "6", false);
    stage_run(&refreshed, &split, "4", false);
    stage_run(&refreshed, &split, "6", true);
    stage_run(&balanced, &balanced_whole, "12", false);
    stage_run(&balanced, &balanced_split, "4", false);
    stage_run(&balanced, &balanced_split, "12", true);
    let (plain_rows, whole_rows) = (rows(&plain), rows(&whole));
    assert_eq!(plain_rows[..2], whole_rows[..2], "the first pool is the same");
    assert_ne!(plain_rows[2..], whole_rows[2..], "refreshed pools start elsewhere");
    assert_eq!(whole_rows, rows(&split), "a resumed run refreshes as the uninterrupted one");
    assert_ne!(plain_rows, rows(&balanced_whole), "balanced starts are drawn otherwise");
    assert!(balanced_split.join("reach-again/checkpoint/start_balance.json").exists(), "the rates are checkpointed");
    assert_eq!(rows(&balanced_whole), rows(&balanced_split), "a resumed run balances as the uninterrupted one");
    // A checkpoint whose rates are missing resumes, saying that the run now differs.
    std::fs::remove_file(balanced_whole.join("reach-again/checkpoint/start_balance.json")).unwrap();
    let out = balanced_whole.to_string_lossy();
    let (ok, _, stderr) = run(&["train", "stack", "--stage", "reach-again", "--config", &balanced, "--out", &out, "--seed", "5", "--episodes", "14", "--resume"]);
    assert!(ok && stderr.contains("no start-balance rates saved"), "{stderr}");
}

#[test]
fn config_check_validates_a_recipe_as_train_loads_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let door = root.join("recipes/door/paper.toml");
    let (ok, stdout, stderr) = run(&["config", "--check", &door.to_string_lossy()]);
    assert!(ok, "{stderr}");
    assert!(stdout.contains("recipe 'paper' for door (protocol paper): valid"), "{stdout}");
    assert!(stdout.contains("#   reach: learned, at most") && stdout.contains("#   grasp: scripted, not trained"), "{stdout}");
    assert!(stdout.contains("[sac]"), "the run-wide configuration follows: {stdout}");
    let tmp = tempfile::tempdir().unwrap();
    let bad = tmp.path().join("retry.toml");
    let text = std::fs::read_to_string(&door).unwrap();
    let grasp = "skill = { kind = \"grasp\"";
    assert!(text.contains(grasp), "the door recipe has a scripted grasp");
    std::fs::write(&bad, text.replacen(grasp, "retry = { from = \"reach\", times = 1 }\nskill = { kind = \"grasp\"", 1)).unwrap();
    let (ok, _, stderr) = run(&["config", "--check", &bad.to_string_lossy()]);
    assert!(!ok && stderr.contains("protocol = \"paper\"") && stderr.contains("grasp"), "{stderr}");
}

#[cfg(unix)]
#[test]
fn output_into_a_closed_pipe_ends_quietly_without_a_panic() {
    use std::os::unix::process::ExitStatusExt;
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = Command::new(BIN).arg("config").stdout(writer).output().expect("binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_eq!(out.status.signal(), Some(13), "ended by SIGPIPE: {:?}", out.status);
}
