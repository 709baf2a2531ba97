//! A config file is laid over the defaults: chain entries override stages by name, a whole chain is replaced
//! only on purpose, partial sub-tables keep their defaults, and resolved configs load back to themselves.
use skillchain_pipeline::config::RunConfig;
use skillchain_pipeline::config_merge::{chain_origins, StageOrigin};
use skillchain_rl::EntropyCoef;
use skillchain_tasks::skills::{LearnedSkill, ScriptedSkill, Skill};
use skillchain_tasks::TaskKind;

#[test]
fn one_chain_entry_overrides_the_stage_of_that_name_and_keeps_the_rest_of_the_chain() {
    let cfg = RunConfig::from_toml("[[chains.door]]\nname = \"reach\"\nepisodes = 7\n[chains.door.skill]\nk_distance = -1.0\n").unwrap();
    let names: Vec<&str> = cfg.chains.of(TaskKind::Door).iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["reach", "grasp", "turn", "pull"], "the chain keeps its four stages");
    let default = RunConfig::default();
    let (reach, base) = (&cfg.chains.of(TaskKind::Door)[0], &default.chains.of(TaskKind::Door)[0]);
    assert_eq!(reach.episodes, Some(7));
    let (Skill::Learned(LearnedSkill::Reach(r)), Skill::Learned(LearnedSkill::Reach(b))) = (&reach.skill, &base.skill) else { panic!("reach") };
    assert_eq!(r.k_distance, -1.0);
    assert_eq!((r.k, r.success_sq, r.target), (b.k, b.success_sq, b.target), "a partial skill table keeps the default's other keys");
    assert_eq!(cfg.chains.of(TaskKind::Door)[1..], default.chains.of(TaskKind::Door)[1..]);
    let origins = chain_origins(&cfg, TaskKind::Door).unwrap();
    assert_eq!(origins[0], ("reach".to_string(), StageOrigin::Changed));
    assert_eq!(origins[1].1, StageOrigin::Default);
    assert!(chain_origins(&cfg, TaskKind::Stack).is_none(), "an untouched chain reports nothing");
}

#[test]
fn an_unknown_stage_name_is_refused_unless_the_chain_is_replaced() {
    let entry = "[[chains.door]]\nname = \"knock\"\ngripper = \"open\"\nepisodes = 3\n[chains.door.skill]\nkind = \"reach\"\ntarget = \"door-handle\"\nk = [-1.0, -1.0, -1.0]\nsuccess_sq = [1e-4, 1e-4, 1e-4]\n";
    let err = RunConfig::from_toml(entry).unwrap_err().to_string();
    assert!(err.contains("chains.door") && err.contains("knock") && err.contains("replace = true"), "{err}");
    let cfg = RunConfig::from_toml(&format!("[chains]\nreplace = true\n\n{entry}")).unwrap();
    assert_eq!(cfg.chains.of(TaskKind::Door).len(), 1, "replace = true gives the whole chain");
    assert_eq!(chain_origins(&cfg, TaskKind::Door).unwrap(), [("knock".to_string(), StageOrigin::Added)]);
    assert_eq!(cfg.chains.of(TaskKind::Stack), RunConfig::default().chains.of(TaskKind::Stack), "chains the file does not list stay default");
    let err = RunConfig::from_toml("[chains]\nreplace = 1\n").unwrap_err().to_string();
    assert!(err.contains("chains.replace"), "{err}");
    let err = RunConfig::from_toml("[[chains.door]]\nepisodes = 3\n").unwrap_err().to_string();
    assert!(err.contains("needs a `name`"), "{err}");
}

#[test]
fn partial_sub_tables_take_their_missing_keys_from_the_defaults() {
    let cfg = RunConfig::from_toml("[sac.entropy.auto]\ninitial_alpha = 0.01\n").unwrap();
    let EntropyCoef::Auto { initial_alpha, lr, .. } = cfg.sac.entropy else { panic!("auto") };
    let EntropyCoef::Auto { lr: default_lr, .. } = RunConfig::default().sac.entropy else { panic!("auto") };
    assert_eq!((initial_alpha, lr), (0.01, default_lr));
    let fixed = RunConfig::from_toml("[sac.entropy.fixed]\nalpha = 0.2\n").unwrap();
    assert_eq!(fixed.sac.entropy, EntropyCoef::Fixed { alpha: 0.2 }, "another variant replaces the default one");
    let kind = RunConfig::from_toml("[[chains.door]]\nname = \"grasp\"\n[chains.door.skill]\nkind = \"grasp\"\nclose_steps = 4\n").unwrap();
    let Skill::Scripted(ScriptedSkill::Grasp(g)) = &kind.chains.of(TaskKind::Door)[1].skill else { panic!("grasp") };
    assert_eq!(g.close_steps, 4);
    let err = RunConfig::from_toml("[sac.entropy.auto]\ninitial_alphaa = 0.01\n").unwrap_err().to_string();
    assert!(err.contains("initial_alphaa"), "a typo in a partial table is still named: {err}");
}

#[test]
fn a_resolved_config_loads_back_to_itself() {
    let mut cfg = RunConfig::default();
    cfg.chains.of_mut(TaskKind::Door).truncate(2);
    cfg.chains.of_mut(TaskKind::Door)[1].name = "close".into();
    let again = RunConfig::from_toml(&cfg.to_toml()).unwrap();
    assert_eq!(again, cfg, "to_toml writes `replace = true`, so a shortened or renamed chain survives");
}

#[test]
fn set_overrides_address_keys_and_stages_by_name_and_name_bad_ones() {
    use skillchain_pipeline::config_merge::with_overrides;
    let base = RunConfig::default();
    let sets = ["sac.gamma=0.98", "sac.hidden=[128, 128]", "chains.door.reach.skill.k_distance=-1.0", "chains.nut-round.assemble.episodes=5"].map(String::from);
    let cfg = with_overrides(&base, &sets).unwrap();
    assert_eq!((cfg.sac.gamma, cfg.sac.hidden.clone()), (0.98, vec![128, 128]));
    let Skill::Learned(LearnedSkill::Reach(r)) = &cfg.chains.of(TaskKind::Door)[0].skill else { panic!("reach") };
    assert_eq!(r.k_distance, -1.0);
    assert_eq!(cfg.chains.of(TaskKind::NutRound)[4].episodes, Some(5));
    assert_eq!(cfg.chains.of(TaskKind::Door)[1..], base.chains.of(TaskKind::Door)[1..]);
    for (bad, needle) in [("sac.gamma", "key=value"), ("chains.door.knock.episodes=3", "no stage 'knock'"), ("sac.gamma=2.0", "gamma"), ("sac.gama=0.9", "gama")] {
        let err = with_overrides(&base, &[bad.to_string()]).unwrap_err().to_string();
        assert!(err.contains(needle), "--set {bad}: {err}");
    }
}

#[test]
fn a_config_extends_another_file_and_stores_only_what_it_changes() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("base.toml"), "[sac]\ngamma = 0.98\nbatch = 64\n").unwrap();
    std::fs::write(tmp.path().join("child.toml"), "extends = \"base.toml\"\n[sac]\nbatch = 32\n").unwrap();
    let cfg = RunConfig::load(&tmp.path().join("child.toml")).unwrap();
    assert_eq!((cfg.sac.gamma, cfg.sac.batch), (0.98, 32), "the base's keys, then the child's");
    std::fs::write(tmp.path().join("loop.toml"), "extends = \"loop.toml\"\n").unwrap();
    let err = RunConfig::load(&tmp.path().join("loop.toml")).unwrap_err().to_string();
    assert!(err.contains("extends") && err.contains("cycle"), "{err}");
    std::fs::write(tmp.path().join("missing.toml"), "extends = \"nowhere.toml\"\n").unwrap();
    let err = RunConfig::load(&tmp.path().join("missing.toml")).unwrap_err().to_string();
    assert!(err.contains("nowhere.toml"), "{err}");
}

#[test]
fn chains_are_keyed_by_task_and_an_unknown_key_is_rejected_naming_the_valid_ones() {
    let err = RunConfig::from_toml("[[chains.nut-round]]\nname = \"reach-above\"\nepisodes = 3\n").unwrap_err().to_string();
    assert!(err.contains("nut-round") && err.contains("nut_round") && err.contains("door"), "{err}");
    let cfg = RunConfig::from_toml("[[chains.nut_round]]\nname = \"reach-above\"\nepisodes = 3\n").unwrap();
    assert_eq!(cfg.chains.of(TaskKind::NutRound)[0].episodes, Some(3));
    let default = RunConfig::default();
    for task in TaskKind::ALL {
        assert_eq!(default.chains.of(task), task.default_chain(), "{task}");
    }
    // The resolved file lists the chains in the paper's order under their keys, and loads back to itself.
    let text = toml::to_string(&default).unwrap();
    let at = |key: &str| text.find(&format!("[[chains.{key}]]")).unwrap_or_else(|| panic!("{key} in the resolved file"));
    assert!(at("door") < at("stack") && at("stack") < at("nut_square") && at("nut_square") < at("nut_round"));
    assert_eq!(RunConfig::from_toml(&text).unwrap(), default);
}
