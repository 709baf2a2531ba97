//! A tiny continuous-control environment for tests and smoke runs: a 2-D point driven to a goal.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::env::{Env, StepResult};

/// Half-width of the square arena; positions and goals lie in [−ARENA, ARENA]².
pub const ARENA: f32 = 1.0;

/// Point-mass reaching task: obs = (x, y, goal_x, goal_y), action = velocity in [−1, 1]² scaled by
/// `max_step`, reward = −‖pos − goal‖ after the move. Episodes are truncated at `horizon`; if
/// `goal_radius` is positive, reaching within it terminates the episode (with reward 0 for that step).
#[derive(Debug, Clone)]
pub struct PointMass {
    /// Distance moved per step at full action.
    pub max_step: f32,
    /// Steps before truncation.
    pub horizon: usize,
    /// Termination radius around the goal (0 disables termination).
    pub goal_radius: f32,
    pos: [f32; 2],
    goal: [f32; 2],
    t: usize,
}

/// Error type of [`PointMass`] (invalid action length).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("action has length {got}, expected 2")]
pub struct PointMassError {
    /// Length of the rejected action.
    pub got: usize,
}

impl PointMass {
    /// A point mass with the given step size and horizon, without goal termination.
    pub fn new(max_step: f32, horizon: usize) -> Self {
        PointMass { max_step, horizon, goal_radius: 0.0, pos: [0.0; 2], goal: [0.0; 2], t: 0 }
    }

    fn obs(&self) -> Vec<f32> {
        vec![self.pos[0], self.pos[1], self.goal[0], self.goal[1]]
    }

    fn distance(&self) -> f32 {
        ((self.pos[0] - self.goal[0]).powi(2) + (self.pos[1] - self.goal[1]).powi(2)).sqrt()
    }
}

impl Env for PointMass {
    type Error = PointMassError;

    fn obs_dim(&self) -> usize {
        4
    }

    fn action_dim(&self) -> usize {
        2
    }

    fn reset(&mut self, seed: u64) -> Result<Vec<f32>, Self::Error> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for i in 0..2 {
            self.pos[i] = rng.gen_range(-ARENA..ARENA);
            self.goal[i] = rng.gen_range(-ARENA..ARENA);
        }
        self.t = 0;
        Ok(self.obs())
    }

    fn step(&mut self, action: &[f32]) -> Result<StepResult, Self::Error> {
        if action.len() != 2 {
            return Err(PointMassError { got: action.len() });
        }
        for (p, &a) in self.pos.iter_mut().zip(action) {
            *p = (*p + self.max_step * a.clamp(-1.0, 1.0)).clamp(-ARENA, ARENA);
        }
        self.t += 1;
        let d = self.distance();
        let terminated = self.goal_radius > 0.0 && d < self.goal_radius;
        let reward = if terminated { 0.0 } else { -d };
        Ok(StepResult { obs: self.obs(), reward, terminated, truncated: !terminated && self.t >= self.horizon })
    }
}
