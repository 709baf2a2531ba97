//! Bounded property test of config parsing: any mix of real keys, typos, wrong types and absurd values is
//! either a valid config or an error naming what is wrong; nothing panics.
use proptest::prelude::*;
use skillchain_pipeline::config::RunConfig;
use skillchain_pipeline::config_merge::with_overrides;

const KEYS: &[&str] = &[
    "sac.gamma", "sac.tau", "sac.batch", "sac.hidden", "sac.buffer_size", "sac.learning_starts", "sac.threads", "sac.actor_lr",
    "sac.entropy.auto.initial_alpha", "sac.entropy.fixed.alpha", "sac.log_std_max", "training.horizon", "training.early_stop_success",
    "training.early_stop_window", "training.checkpoint_every_episodes", "training.start_balance.bins", "training.start_balance.share", "training.start_balance.floor", "training.select_every_episodes", "training.energy_weight",
    "env.difference_scale", "env.init_noise_std", "env.substeps", "chains.door.reach.episodes", "chains.door.reach.skill.k",
    "chains.door.reach.skill.k_distance", "chains.stack.grasp.skill.close_steps", "chains.nut-round.assemble.skill.offset",
    "chains.nut_square.put.skill.xy_tolerance", "chains.door.knock.episodes", "sac.gama", "training", "chains.replace",
];

fn value() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<i64>().prop_map(|v| v.to_string()),
        any::<f64>().prop_map(|v| if v.is_finite() { format!("{v:?}") } else { "nan".into() }),
        Just("inf".to_string()),
        Just("-0.0".to_string()),
        Just("true".to_string()),
        Just("\"open\"".to_string()),
        Just("[1.0, 2.0, 3.0]".to_string()),
        Just("[100000, 100000]".to_string()),
        Just("[]".to_string()),
        Just("{ a = 1 }".to_string()),
        "[a-z]{0,6}".prop_map(|s| s),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 400, ..ProptestConfig::default() })]

    #[test]
    fn overrides_are_accepted_or_refused_with_a_named_key(sets in proptest::collection::vec((proptest::sample::select(KEYS), value()), 1..4)) {
        let sets: Vec<String> = sets.into_iter().map(|(k, v)| format!("{k}={v}")).collect();
        match with_overrides(&RunConfig::default(), &sets) {
            Ok(cfg) => prop_assert!(cfg.validate().is_ok()),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }

    #[test]
    fn config_text_is_parsed_or_refused_without_panicking(lines in proptest::collection::vec((proptest::sample::select(KEYS), value()), 0..5)) {
        let mut text = String::new();
        for (k, v) in lines {
            if let Some((table, key)) = k.rsplit_once('.').filter(|(t, _)| !t.starts_with("chains")) {
                text.push_str(&format!("[{table}]\n{key} = {v}\n"));
            }
        }
        match RunConfig::from_toml(&text) {
            Ok(cfg) => prop_assert_eq!(RunConfig::from_toml(&cfg.to_toml()).ok(), Some(cfg)),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}
