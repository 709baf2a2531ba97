//! What the CLI tests share.

/// A tiny, fast configuration: one learned stage (stack reach), short horizon, small network, updates from
/// step 64 on.
pub const TINY: &str = r#"
[sac]
hidden = [32, 32]
batch = 32
learning_starts = 64
buffer_size = 10000

[training]
horizon = 40
checkpoint_every_episodes = 2
early_stop_window = 50

[chains]
replace = true

[[chains.stack]]
name = "reach"
gripper = "open"
episodes = 6
[chains.stack.skill]
kind = "reach"
target = "block"
k = [-2.0, -2.0, -1.0]
success_sq = [1.25e-4, 1.25e-4, 1.75e-4]
"#;
