//! One module per subcommand.
pub mod bench;
pub mod common;
pub mod config;
pub mod eval;
pub mod export;
pub mod plot;
pub mod render;
pub mod run_guard;
pub mod tasks;
pub mod train;
