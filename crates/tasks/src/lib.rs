//! Tasks: the four scenes, one module each under `task` (handles, seeded placement, how the quantities
//! are read, the observation layout of Table 1, the default chain); the simulated environment (`env`); the
//! skills a stage runs, learned (`learned`: the paper's rewards and success criteria) or scripted
//! (`scripted`: grasp, put and our corrections, each with its execution); the chains as data (`chains`)
//! and the paper-protocol check (`protocol`).
pub mod assembly_shaping;
pub mod bench;
pub mod chains;
pub mod config;
pub mod diagnose;
pub mod end_to_end;
pub mod env;
pub mod learned;
pub mod protocol;
pub mod observation;
pub mod quantities;
pub mod reward_geometry;
pub mod scripted;
pub mod skills;
pub mod task;

pub use config::EnvConfig;
pub use env::TaskEnv;
pub use quantities::Quantities;
pub use task::TaskKind;
