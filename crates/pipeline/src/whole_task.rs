//! The whole task as one environment: fresh randomised resets, the task's Table-1 observation, the 8-D
//! torque action (seven joints and the gripper), one horizon, and the chain's final success criterion as a
//! sparse reward: 1 on the step it holds, which ends the episode. A loose object leaving the table also ends
//! it (reward 0); the horizon and physics blow-ups truncate it.
use crate::stage_env::EpisodeFacts;
use skillchain_rl::{Env, StepResult};
use skillchain_sim::SimError;
use skillchain_tasks::chains::StageConfig;
use skillchain_tasks::scripted::object_placed;
use skillchain_tasks::skills::{evaluate, PutSkill, ScriptedSkill, Skill};
use skillchain_tasks::TaskEnv;

/// The horizon of a whole-task episode unless one is given: robosuite's benchmark used 500 control steps.
pub const WHOLE_TASK_HORIZON: usize = 500;

/// The task's final success criterion: that of the chain's last stage.
#[derive(Debug, Clone)]
pub enum TaskGoal {
    /// A learned last stage (the door's pull): its own success criterion.
    Learned(Skill),
    /// A put last stage (stack, nuts): its check of the placed object, released.
    Placed(PutSkill),
}

/// Why a chain has no final criterion a whole-task episode can be judged by.
#[derive(Debug, thiserror::Error)]
#[error("the chain's last stage '{0}' is neither learned nor a put, so it gives no final success criterion")]
pub struct NoTaskGoal(pub String);

impl TaskGoal {
    /// The goal of a chain: its last stage's criterion.
    ///
    /// # Errors
    /// [`NoTaskGoal`] when the last stage is a scripted stage other than a put (or the chain is empty).
    pub fn of_chain(stages: &[StageConfig]) -> Result<Self, NoTaskGoal> {
        let last = stages.last().ok_or_else(|| NoTaskGoal("(empty chain)".into()))?;
        match &last.skill {
            Skill::Scripted(ScriptedSkill::Put(p)) => Ok(TaskGoal::Placed(p.clone())),
            s if s.is_learned() => Ok(TaskGoal::Learned(s.clone())),
            _ => Err(NoTaskGoal(last.name.clone())),
        }
    }

    /// True when the goal holds in the env's current state.
    pub fn holds(&self, env: &TaskEnv) -> bool {
        match self {
            TaskGoal::Learned(skill) => evaluate(skill, &env.quantities()).is_some_and(|(_, success)| success),
            TaskGoal::Placed(put) => object_placed(env, put),
        }
    }
}

/// The whole task wrapped as an [`Env`] with the sparse final-success reward.
pub struct WholeTaskEnv {
    env: TaskEnv,
    goal: TaskGoal,
    horizon: usize,
    /// How far below the table top an object still counts as on it (m), `training.off_table_slack`.
    off_table_slack: f64,
    t: usize,
    obs: Vec<f32>,
    action: Vec<f64>,
    current: EpisodeFacts,
    /// Facts of the most recently finished episode.
    pub last_episode: EpisodeFacts,
}

impl WholeTaskEnv {
    /// Wraps `env` with `goal`, ending episodes after `horizon` steps.
    pub fn new(env: TaskEnv, goal: TaskGoal, horizon: usize, off_table_slack: f64) -> Self {
        let obs = Vec::with_capacity(env.task().obs_dim());
        Self { env, goal, horizon: horizon.max(1), off_table_slack, t: 0, obs, action: vec![0.0; 8], current: EpisodeFacts::default(), last_episode: EpisodeFacts::default() }
    }

    /// The wrapped task environment.
    pub fn task_env(&self) -> &TaskEnv {
        &self.env
    }

    /// Mutable access to the wrapped environment (rendering).
    pub fn task_env_mut(&mut self) -> &mut TaskEnv {
        &mut self.env
    }

    /// Facts of the episode so far.
    pub fn current(&self) -> EpisodeFacts {
        self.current
    }

    /// Steps of the episode so far.
    pub fn steps(&self) -> usize {
        self.t
    }
}

impl Env for WholeTaskEnv {
    type Error = SimError;

    fn obs_dim(&self) -> usize {
        self.env.task().obs_dim()
    }

    fn action_dim(&self) -> usize {
        self.action.len()
    }

    fn reset(&mut self, seed: u64) -> Result<Vec<f32>, SimError> {
        self.env.reset(seed);
        self.t = 0;
        self.current = EpisodeFacts::default();
        self.env.observe_into(&self.env.quantities(), &mut self.obs);
        Ok(self.obs.clone())
    }

    fn step(&mut self, action: &[f32]) -> Result<StepResult, SimError> {
        if action.len() != self.action.len() {
            return Err(SimError::ActionLength { expected: self.action.len(), got: action.len() });
        }
        for (dst, &a) in self.action.iter_mut().zip(action) {
            *dst = f64::from(a);
        }
        self.t += 1;
        match self.env.step(&self.action) {
            Ok(()) => {}
            Err(SimError::Unstable { time, reason }) => {
                tracing::warn!(time, %reason, "physics blow-up: episode truncated");
                self.current = EpisodeFacts { success: false, unstable: true, object_lost: false };
                self.last_episode = self.current;
                return Ok(StepResult { obs: self.obs.clone(), reward: 0.0, terminated: false, truncated: true });
            }
            Err(e) => return Err(e),
        }
        let lost = self.env.object_off_table(self.off_table_slack);
        let success = !lost && self.goal.holds(&self.env);
        self.current = EpisodeFacts { success, unstable: false, object_lost: lost };
        self.env.observe_into(&self.env.quantities(), &mut self.obs);
        let terminated = success || lost;
        let truncated = !terminated && self.t >= self.horizon;
        if terminated || truncated {
            self.last_episode = self.current;
        }
        Ok(StepResult { obs: self.obs.clone(), reward: if success { 1.0 } else { 0.0 }, terminated, truncated })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::RunConfig;
    use skillchain_tasks::skills::LearnedSkill;
    use skillchain_tasks::TaskKind;

    fn door() -> WholeTaskEnv {
        let cfg = RunConfig::default();
        let stages = cfg.chains.of(TaskKind::Door);
        let env = TaskEnv::new(TaskKind::Door, cfg.env.clone()).unwrap();
        WholeTaskEnv::new(env, TaskGoal::of_chain(stages).unwrap(), 5, cfg.training.off_table_slack)
    }

    #[test]
    fn the_door_goal_is_the_pull_and_a_closed_door_does_not_meet_it() {
        let mut e = door();
        assert!(matches!(e.goal, TaskGoal::Learned(Skill::Learned(LearnedSkill::Turn(_)))));
        let obs = e.reset(3).unwrap();
        assert_eq!(obs.len(), TaskKind::Door.obs_dim());
        assert!(!e.goal.holds(e.task_env()));
    }

    #[test]
    fn the_horizon_truncates_with_zero_reward() {
        let mut e = door();
        e.reset(1).unwrap();
        let ends: Vec<(bool, bool, f32)> = (0..5).map(|_| e.step(&[0.0; 8]).map(|r| (r.terminated, r.truncated, r.reward)).unwrap()).collect();
        assert_eq!(ends[..4], [(false, false, 0.0); 4]);
        assert_eq!(ends[4], (false, true, 0.0));
    }

    #[test]
    fn a_wrong_action_length_is_an_error_not_a_panic() {
        let mut e = door();
        e.reset(1).unwrap();
        assert!(matches!(e.step(&[0.0; 3]), Err(SimError::ActionLength { expected: 8, got: 3 })));
    }

    #[test]
    fn a_nut_released_around_its_peg_meets_the_goal_and_ends_the_episode_with_reward_one() {
        let cfg = RunConfig::default();
        let task = TaskKind::NutRound;
        let env = TaskEnv::new(task, cfg.env.clone()).unwrap();
        let mut e = WholeTaskEnv::new(env, TaskGoal::of_chain(cfg.chains.of(task)).unwrap(), 50, cfg.training.off_table_slack);
        e.reset(5).unwrap();
        assert!(!e.goal.holds(e.task_env()), "a fresh reset has the nut on the table, away from the peg");
        let skillchain_tasks::task::ObjectHandles::Nut(h) = e.task_env().objects().clone() else { panic!("nut scene") };
        let skillchain_tasks::quantities::Objects::Nut { peg_pos, .. } = e.task_env().quantities().objects else { panic!("nut quantities") };
        let z = e.task_env().config().nut.table_z + h.half_thickness;
        e.task_env_mut().set_free_pose(&h.nut, [peg_pos[0], peg_pos[1], z], 0.0);
        e.task_env_mut().sim_mut().forward();
        let r = e.step(&[0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0]).unwrap();
        assert_eq!((r.reward, r.terminated, r.truncated), (1.0, true, false));
        assert!(e.last_episode.success && !e.last_episode.object_lost);
    }

    #[test]
    fn the_stack_and_nut_goals_are_their_puts_and_a_scripted_last_stage_other_than_put_has_none() {
        let cfg = RunConfig::default();
        for task in [TaskKind::Stack, TaskKind::NutRound, TaskKind::NutSquare] {
            assert!(matches!(TaskGoal::of_chain(cfg.chains.of(task)), Ok(TaskGoal::Placed(_))), "{task}");
        }
        let door = cfg.chains.of(TaskKind::Door);
        let grasp = door.iter().position(|s| s.name == "grasp").unwrap();
        assert!(TaskGoal::of_chain(&door[..=grasp]).is_err());
    }
}
