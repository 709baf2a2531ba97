//! The environment contract the learner sees.

/// What one environment step returns. `terminated` (a true end of the MDP: the Bellman target is masked)
/// and `truncated` (a time limit or an aborted episode: the target still bootstraps) are kept separate.
#[derive(Debug, Clone, PartialEq)]
pub struct StepResult {
    /// Observation after the step.
    pub obs: Vec<f32>,
    /// Scalar reward of the transition.
    pub reward: f32,
    /// The episode reached a terminal state; no bootstrapping from `obs`.
    pub terminated: bool,
    /// The episode was cut (horizon, physics blow-up); `obs` is still a valid state to bootstrap from.
    pub truncated: bool,
}

/// A reset/step environment with continuous actions in [-1, 1]^action_dim.
pub trait Env {
    /// Error the environment may report (invalid action, simulation failure).
    type Error: std::error::Error + Send + Sync + 'static;
    /// Length of every observation vector.
    fn obs_dim(&self) -> usize;
    /// Length of every action vector.
    fn action_dim(&self) -> usize;
    /// Starts a new episode; the same seed gives the same initial observation.
    fn reset(&mut self, seed: u64) -> Result<Vec<f32>, Self::Error>;
    /// Applies one action.
    fn step(&mut self, action: &[f32]) -> Result<StepResult, Self::Error>;
}
