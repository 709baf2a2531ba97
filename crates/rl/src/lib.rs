//! Learning layer: Soft Actor-Critic (Haarnoja et al. 2018), replay buffer, checkpoints.
//! It sees environments only through the [`Env`] trait and knows nothing of MuJoCo.
pub mod env;
pub use env::{Env, StepResult};
