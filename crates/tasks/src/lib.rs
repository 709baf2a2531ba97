//! Tasks: the four scenes (door, stack, nut-square, nut-round), their seeded resets, the paper's observations
//! (Table 1), the task quantities rewards need, the reward and success formulas (`skills`, `scripted`), the default
//! chains and the paper-protocol check (`protocol`).
pub mod bench;
pub mod chains;
pub mod config;
pub mod diagnose;
pub mod end_to_end;
pub mod env;
pub mod objects;
pub mod protocol;
pub mod observation;
pub mod quantities;
pub mod scenes;
pub mod scripted;
pub mod skills;
pub mod task;

pub use config::EnvConfig;
pub use env::TaskEnv;
pub use quantities::Quantities;
pub use task::TaskKind;
