//! The policies we ship under policies/<task>/<recipe>/ load and score above a modest floor on a handful of
//! episodes (a fast regression check; the full 4 x 500 evaluations are in RESULTS.md).
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_skillchain");

/// Paper-protocol policies: (task, stage, floor on its success rate over the smoke episodes), as below.
const PAPER_FLOORS: &[(&str, &str, f64)] = &[
    ("door", "reach", 0.9),
    ("door", "grasp", 0.9),
    ("door", "turn", 0.9),
    ("door", "pull", 0.9),
    ("door", "chain", 0.9),
    // Seed 2 of the stack's paper recipe (4 x 500: chain 96.80 %); the smoke episodes score reach 1.0,
    // grasp 1.0, reach-over 0.9, put 1.0, chain 0.9.
    ("stack", "reach", 0.8),
    ("stack", "grasp", 0.9),
    ("stack", "reach-over", 0.9),
    ("stack", "put", 0.6),
    ("stack", "chain", 0.6),
    // Seed 3 of the round nut's paper recipe (4 x 500: chain 99.55 %); the smoke episodes score 1.0 at
    // every stage and for the chain.
    ("nut-round", "reach-above", 0.9),
    ("nut-round", "align", 0.8),
    ("nut-round", "reach-handle", 0.8),
    ("nut-round", "grasp", 0.8),
    ("nut-round", "assemble", 0.8),
    ("nut-round", "chain", 0.7),
    // Seed 2 of the square nut's paper recipe (4 x 500: assembly 81.73 %, chain 80.15 %); the smoke
    // episodes score 1.0 at every stage but the assembly (0.9) and the chain (0.9).
    ("nut-square", "reach-above", 0.9),
    ("nut-square", "align", 0.9),
    ("nut-square", "reach-handle", 0.9),
    ("nut-square", "grasp", 0.9),
    ("nut-square", "assemble", 0.6),
    ("nut-square", "put", 0.9),
    ("nut-square", "chain", 0.6),
];

/// Assisted policies: (task, stage, floor on its success rate over the smoke episodes); "chain" is the full chain, "grasp",
/// "orient", "finish-reach", "finish-above", "realign", "recentre", "finish-handle" and "put" the scripted
/// stages (no policy file). Floors sit at or below what the 10 smoke episodes (seed 77, one evaluation per
/// task) score and above what they scored before the scripted corrections they guard (RESULTS.md has the
/// full 4 x 500 evaluations: door chain 100 %, stack 99.55 %, nut-round 96.35 %, nut-square 85.35 %). The
/// door grasp and chain fail without the grasp's centring under the shipped reach (smoke: grasp 0.6, chain 0.5); the square
/// put fails without its levelling (smoke: 5 of 7 puts seated against 6 of 7) and also runs after failed
/// assemblies. With the shipped square assembly the put seats 8 of 10 and the chain scores 0.8 (an earlier
/// assembly: put 0.6, chain 0.7; both assemble 0.8).
const FLOORS: &[(&str, &str, f64)] = &[
    ("door", "reach", 0.9),
    ("door", "grasp", 0.9),
    ("door", "pull", 0.9),
    ("door", "chain", 0.9),
    ("stack", "reach-above", 0.9),
    ("stack", "finish-above", 1.0),
    ("stack", "orient", 1.0),
    ("stack", "finish-reach", 1.0),
    ("stack", "reach", 0.9),
    ("stack", "reach-over", 0.9),
    ("stack", "put", 0.9),
    ("stack", "chain", 0.9),
    ("nut-round", "reach-above", 0.7),
    ("nut-round", "align", 0.7),
    ("nut-round", "finish-above", 1.0),
    ("nut-round", "realign", 1.0),
    ("nut-round", "recentre", 1.0),
    ("nut-round", "reach-handle", 0.9),
    ("nut-round", "finish-handle", 1.0),
    ("nut-round", "assemble", 0.8),
    ("nut-round", "put", 0.9),
    ("nut-round", "chain", 0.8),
    ("nut-square", "reach-above", 0.7),
    ("nut-square", "finish-above", 1.0),
    ("nut-square", "realign", 1.0),
    ("nut-square", "recentre", 1.0),
    ("nut-square", "reach-handle", 0.7),
    ("nut-square", "finish-handle", 1.0),
    ("nut-square", "assemble", 0.7),
    ("nut-square", "put", 0.7),
    ("nut-square", "chain", 0.8),
];

/// The smoke evaluation's JSON report for one task's shipped policies.
fn smoke_report(dir: &std::path::Path, task: &str) -> serde_json::Value {
    let out = Command::new(BIN)
        .args(["eval", task, "--policies", &dir.to_string_lossy(), "--trials", "1", "--episodes", "10", "--seed", "77", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn shipped_paper_protocol_policies_load_and_score_above_a_floor() {
    check_floors("paper", PAPER_FLOORS);
}

#[test]
fn shipped_assisted_policies_load_and_score_above_a_floor() {
    check_floors("assisted", FLOORS);
}

fn check_floors(recipe: &str, floors: &[(&str, &str, f64)]) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../policies");
    let mut reports: Vec<(&str, serde_json::Value)> = Vec::new();
    for &(task, stage, floor) in floors {
        let dir = root.join(task).join(recipe);
        let learned = !["chain", "grasp", "orient", "finish-reach", "finish-above", "realign", "recentre", "finish-handle", "put"].contains(&stage);
        assert!(!learned || dir.join(stage).join("policy.safetensors").exists(), "no shipped policy for {task}/{stage}");
        if !reports.iter().any(|(t, _)| *t == task) {
            let report = smoke_report(&dir, task);
            let expected = if recipe == "paper" { "paper" } else { "assisted" };
            assert_eq!(report["protocol"], expected, "{task}/{recipe}: the chain's protocol");
            reports.push((task, report));
        }
        let report = &reports.iter().find(|(t, _)| *t == task).unwrap().1;
        let stages = report["stages"].as_array().unwrap();
        let rate = if stage == "chain" {
            report["chain"]["mean"].as_f64().unwrap()
        } else {
            stages.iter().find(|s| s["name"] == stage).unwrap()["mean"].as_f64().unwrap()
        };
        assert!(rate >= floor, "{task}/{recipe}/{stage}: {rate} < floor {floor}");
    }
}
