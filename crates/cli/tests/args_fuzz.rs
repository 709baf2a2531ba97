//! Bounded property test of CLI arguments: bad counts, seeds, names and paths end with a clear error and an
//! exit code, never a panic or an abort.
use proptest::prelude::*;
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_skillchain");

fn bad_number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("-1".to_string()),
        Just("1e9".to_string()),
        Just("99999999999999999999999".to_string()),
        Just("".to_string()),
        Just("NaN".to_string()),
        "[a-z]{1,5}".prop_map(|s| s),
    ]
}

/// A command with one bad or edge-case number and an output path no one can create (below a file, so
/// that even root fails): a valid `--seed 0` must still end with an error, not a training run.
fn command() -> impl Strategy<Value = Vec<String>> {
    let task = prop_oneof![Just("door"), Just("stack"), Just("nut-round"), Just("Door"), Just("nuts"), Just("")].prop_map(String::from);
    let flag = prop_oneof![Just("--episodes"), Just("--trials"), Just("--frame-every"), Just("--steps"), Just("--seed"), Just("--width"), Just("--threads")].prop_map(String::from);
    let sub = prop_oneof![Just("eval"), Just("render"), Just("train"), Just("tasks"), Just("export-xml")].prop_map(String::from);
    (sub, task, flag, bad_number()).prop_map(|(sub, task, flag, n)| vec![sub, task, flag, n, "--out".into(), "/dev/null/x".into()])
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn bad_arguments_fail_cleanly(args in command()) {
        let o = Command::new(BIN).args(&args).env("RUST_BACKTRACE", "0").output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        prop_assert!(o.status.code().is_some(), "{args:?} was killed by a signal: {stderr}");
        prop_assert!(!stderr.contains("panicked"), "{args:?} panicked: {stderr}");
        prop_assert!(!o.status.success(), "{args:?} succeeded: {stderr}");
        prop_assert!(!stderr.trim().is_empty(), "{args:?} failed without a message");
    }

    #[test]
    fn bad_config_files_fail_cleanly(text in "[a-z_\\[\\]=. \"0-9\n]{0,80}") {
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("c.toml");
        std::fs::write(&path, &text).unwrap();
        let o = Command::new(BIN).args(["config", "--check", &path.to_string_lossy()]).env("RUST_BACKTRACE", "0").output().unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        prop_assert!(o.status.code().is_some() && !stderr.contains("panicked"), "{text:?}: {stderr}");
        prop_assert!(o.status.success() || stderr.contains("config"), "{text:?}: {stderr}");
    }
}
