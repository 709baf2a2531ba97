//! Recipes: the shipped ones load, per-stage overrides reach only their stage, hand-over settings travel
//! with the chain, and bad recipes are rejected naming the key or stage.
use skillchain_pipeline::recipe::{Recipe, RecipeError};
use skillchain_pipeline::train::StageSummary;
use skillchain_tasks::protocol::Protocol;
use skillchain_tasks::TaskKind;
use std::path::Path;

const DOOR: &str = r#"
name = "t"
task = "door"
protocol = "paper"
[training]
horizon = 300
[[stages]]
name = "reach"
gripper = "open"
episodes = 10
max_env_steps = 1234
sac = { hidden = [32, 32] }
training = { terminate_on_success = false, success_bonus = 0.0 }
skill = { kind = "reach", target = "door-handle", k = [-0.5, -2.0, -4.0], success_sq = [7.5e-5, 7.5e-5, 7.5e-5] }
[[stages]]
name = "grasp"
gripper = "closed"
skill = { kind = "grasp", close_steps = 10 }
[[stages]]
name = "turn"
gripper = "closed"
episodes = 10
skill = { kind = "turn", angle = "handle", target = 1.3089969389957472, k = -10.0, success_sq = 0.0025 }
[[stages]]
name = "pull"
gripper = "closed"
episodes = 10
training = { horizon = 100 }
skill = { kind = "turn", angle = "hinge", target = 0.5235987755982988, k = -10.0, success_sq = 0.02 }
"#;

fn load(text: &str) -> Result<Recipe, RecipeError> {
    Recipe::from_toml(text, "test")
}

#[test]
fn stage_overrides_apply_to_their_stage_only_and_hand_over_settings_travel_with_the_chain() {
    let r = load(DOOR).unwrap();
    assert_eq!((r.task, r.protocol, r.name.as_str()), (TaskKind::Door, Protocol::Paper, "t"));
    assert_eq!(r.plans[0].cfg.sac.hidden, vec![32, 32]);
    assert_eq!(r.plans[0].max_env_steps, Some(1234));
    assert!(!r.plans[0].cfg.training.terminate_on_success);
    assert_eq!(r.plans[2].cfg.sac.hidden, vec![256, 256], "turn keeps the run's network");
    assert!(r.plans[2].cfg.training.terminate_on_success);
    assert_eq!(r.plans[2].max_env_steps, None);
    assert_eq!(r.plans[3].cfg.training.horizon, 100);
    // Every plan shares one chain, in which each learned stage states how it hands over.
    for plan in &r.plans {
        let chain = plan.cfg.chains.of(TaskKind::Door);
        assert_eq!(chain[0].terminate_on_success, Some(false));
        assert_eq!(chain[2].terminate_on_success, Some(true));
        assert_eq!((chain[2].horizon, chain[3].horizon), (Some(300), Some(100)));
        assert_eq!(chain[1].horizon, None, "scripted stages have no horizon");
    }
    assert_eq!(r.base.chains.of(TaskKind::Door), r.plans[0].cfg.chains.of(TaskKind::Door));
}

#[test]
fn a_paper_recipe_with_a_retry_is_rejected_naming_the_stage() {
    let text = DOOR.replace("skill = { kind = \"grasp\", close_steps = 10 }", "skill = { kind = \"grasp\", close_steps = 10 }\nretry = { from = \"reach\", times = 1 }");
    let err = load(&text).unwrap_err();
    assert!(matches!(&err, RecipeError::Protocol { source, .. } if source.stage == "grasp"), "{err}");
    let assisted = text.replace("protocol = \"paper\"", "protocol = \"assisted\"");
    assert!(load(&assisted).is_ok(), "the same chain is fine as an assisted recipe");
}

#[test]
fn bad_recipes_are_rejected_naming_what_is_wrong() {
    let cases = [
        (DOOR.replace("name = \"t\"\n", "name = \"t\"\nseeds = 3\n"), "seeds"),
        (DOOR.replace("protocol = \"paper\"", "protocol = \"mine\""), "protocol"),
        (DOOR.replace("task = \"door\"", "task = \"drawer\""), "drawer"),
        (DOOR.replace("max_env_steps = 1234", "max_env_steps = 0"), "max_env_steps"),
        (DOOR.replace("skill = { kind = \"grasp\", close_steps = 10 }", "skill = { kind = \"grasp\", close_steps = 10 }\nmax_env_steps = 5"), "scripted"),
        (DOOR.replace("sac = { hidden = [32, 32] }", "sac = { hidden = [32, 32], gama = 0.9 }"), "gama"),
        (DOOR.replace("training = { horizon = 100 }", "training = { horizon = 0 }"), "horizon"),
    ];
    for (text, needle) in cases {
        let err = load(&text).expect_err(needle).to_string();
        assert!(err.contains(needle), "'{needle}' not in: {err}");
    }
}

#[test]
fn the_shipped_recipes_load_and_the_paper_ones_are_the_paper_protocol() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../recipes");
    for task in TaskKind::ALL {
        let assisted = Recipe::load(&root.join(task.name()).join("assisted.toml")).unwrap();
        assert_eq!((assisted.task, assisted.protocol), (task, Protocol::Assisted));
        // Declared paper, the assisted chains are refused.
        let as_paper = assisted.text.replace("protocol = \"assisted\"", "protocol = \"paper\"");
        assert!(matches!(Recipe::from_toml(&as_paper, "x"), Err(RecipeError::Protocol { .. })), "{task}");
        let paper = root.join(task.name()).join("paper.toml");
        if paper.exists() {
            let paper = Recipe::load(&paper).unwrap();
            assert_eq!((paper.task, paper.protocol), (task, Protocol::Paper));
            for (stage, plan) in paper.stages().iter().zip(&paper.plans) {
                assert!(!stage.skill.is_learned() || plan.max_env_steps.is_some(), "{task}/{}: a learned stage states its step budget", stage.name);
            }
        }
    }
}

#[test]
fn the_end_to_end_recipes_are_one_staged_stage_and_other_chains_declared_end_to_end_are_refused() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../recipes");
    for task in TaskKind::ALL {
        let r = Recipe::load(&root.join(task.name()).join("end-to-end.toml")).unwrap();
        assert_eq!((r.task, r.protocol, r.stages().len()), (task, Protocol::EndToEnd, 1), "{task}");
        assert!(r.stages()[0].skill.is_learned() && r.plans[0].max_env_steps.is_some(), "{task}: one learned stage with its budget");
        assert_eq!(skillchain_tasks::protocol::protocol_of(task, r.stages()), Protocol::EndToEnd);
        let paper = std::fs::read_to_string(root.join(task.name()).join("assisted.toml")).unwrap().replace("protocol = \"assisted\"", "protocol = \"end-to-end\"");
        assert!(matches!(Recipe::from_toml(&paper, "x"), Err(RecipeError::Protocol { .. })), "{task}: a chain declared end-to-end");
    }
    let door = std::fs::read_to_string(root.join("door/end-to-end.toml")).unwrap();
    let cases = [
        (door.replace("task = \"door\" }", "task = \"stack\" }"), "does not apply to the door scene"),
        (door.replace("gripper = \"policy\"", "gripper = \"open\""), "end-to-end\", but stage 'whole-task' breaks it: the end-to-end policy drives the gripper"),
    ];
    for (text, needle) in cases {
        let err = Recipe::from_toml(&text, "x").expect_err(needle).to_string();
        assert!(err.contains(needle), "'{needle}' not in: {err}");
    }
}

/// Every shipped paper-protocol stage was trained with what its recipe now resolves to: the learner,
/// training and env settings in `policies/<task>/paper/<stage>/config.toml` equal the recipe's plan for
/// that stage, so `train --recipe paper` reproduces the shipped policies (a recipe edit that changes a
/// shipped stage's settings, skill or step budget fails here). The assisted policies were assembled from earlier runs and are
/// documented as not reproduced by their recipe.
#[test]
fn shipped_stage_configs_equal_what_their_recipes_resolve_to() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut checked = 0;
    for task in TaskKind::ALL {
        for name in ["paper"] {
            let dir = root.join("policies").join(task.name()).join(name);
            if !dir.is_dir() {
                continue;
            }
            let recipe = Recipe::load(&root.join("recipes").join(task.name()).join(format!("{name}.toml"))).expect("shipped recipe loads");
            // The copy of the recipe the run stored: the same chain (every skill's reward and success
            // settings) and the same step budgets.
            let stored = Recipe::load(&dir.join("recipe.toml")).expect("the run's stored recipe loads");
            assert_eq!(stored.stages(), recipe.stages(), "{task} {name}: the chain differs from the shipped run's recipe.toml");
            let budgets = |r: &Recipe| r.plans.iter().map(|p| p.max_env_steps).collect::<Vec<_>>();
            assert_eq!(budgets(&stored), budgets(&recipe), "{task} {name}: step budgets differ from the shipped run's recipe.toml");
            for (i, stage) in recipe.stages().iter().enumerate() {
                let path = dir.join(&stage.name).join("config.toml");
                if !path.exists() {
                    continue;
                }
                let shipped = skillchain_pipeline::config::RunConfig::load(&path).expect("shipped stage config loads");
                let plan = &recipe.plans[i].cfg;
                let what = format!("{task} {name} {}", stage.name);
                assert_eq!(plan.training, shipped.training, "{what}: [training]");
                assert_eq!(plan.sac, shipped.sac, "{what}: [sac]");
                assert_eq!(plan.env, shipped.env, "{what}: [env]");
                checked += 1;
            }
        }
    }
    assert!(checked >= 9, "only {checked} shipped stages found");
}

/// Each end-to-end recipe observes the same scene as its task's paper recipe, so only the decomposition differs.
#[test]
fn end_to_end_recipes_see_the_paper_recipes_scene_and_observation() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for task in TaskKind::ALL {
        let load = |name: &str| Recipe::load(&root.join("recipes").join(task.name()).join(format!("{name}.toml"))).expect("recipe loads");
        assert_eq!(load("end-to-end").base.env, load("paper").base.env, "{task}: [env] of end-to-end.toml against paper.toml");
    }
}

/// Each end-to-end recipe's budget is the env steps its task's shipped paper-protocol chain used (the sum
/// of the shipped learned stages' `summary.json` env steps), so "same budget" in RESULTS is what the
/// recipe trains (retraining a shipped chain without updating the baseline's budget fails here).
#[test]
fn end_to_end_budgets_equal_the_shipped_paper_chains_env_steps() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    for task in TaskKind::ALL {
        let paper = Recipe::load(&root.join("recipes").join(task.name()).join("paper.toml")).expect("paper recipe loads");
        let shipped = root.join("policies").join(task.name()).join("paper");
        let chain_steps: u64 = paper
            .stages()
            .iter()
            .filter(|stage| stage.skill.is_learned())
            .map(|stage| {
                let path = shipped.join(&stage.name).join("summary.json");
                let text = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
                serde_json::from_slice::<StageSummary>(&text).expect("summary.json parses").env_steps
            })
            .sum();
        let end_to_end = Recipe::load(&root.join("recipes").join(task.name()).join("end-to-end.toml")).expect("end-to-end recipe loads");
        let budget = end_to_end.plans[0].max_env_steps.expect("the end-to-end recipe states its budget");
        assert_eq!(budget, chain_steps, "{task}: end-to-end budget against the shipped chain's env steps");
    }
}
