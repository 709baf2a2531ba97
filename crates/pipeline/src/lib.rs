//! Pipeline: chains of stages, start states (paper Remark 1), training of each learned stage with SAC,
//! evaluation (per stage, as the paper's Tables 4-12, and the full chain), run directories and plots.
pub mod animation;
pub mod bench_train;
pub mod config;
pub mod config_merge;
pub mod curves;
pub mod eval;
pub mod plot;
pub mod recipe;
pub mod rollout;
pub mod selection;
pub mod shared_work;
pub mod stage_env;
pub mod stage_request;
pub mod start_balance;
pub mod start_states;
pub mod store;
pub mod train;
pub mod user_env;
pub mod whole_task;

pub use config::RunConfig;
