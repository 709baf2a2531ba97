//! Environments a user drives step by step (the Python bindings): one learned stage of a recipe, started
//! from the states its trained predecessors hand over (Remark 1), or the whole task from fresh resets.
use crate::recipe::Recipe;
use crate::rollout::StageLimits;
use crate::stage_env::{EpisodeFacts, StageEnv};
use crate::start_states::{build_pool, PoolError, PoolSpec, StartPool};
use crate::store::{load_policies, StoreError};
use crate::whole_task::{NoTaskGoal, TaskGoal, WholeTaskEnv, WHOLE_TASK_HORIZON};
use skillchain_rl::{Env, StepResult};
use skillchain_sim::SimError;
use skillchain_tasks::TaskEnv;
use std::path::Path;

/// What to build.
#[derive(Debug, Clone, Copy)]
pub struct UserEnvRequest<'a> {
    pub recipe: &'a Recipe,
    /// A learned stage of the recipe's chain; `None`: the whole task.
    pub stage: Option<&'a str>,
    /// Where the earlier stages' policies are (a run or policy directory).
    pub policies_dir: &'a Path,
    /// Start states to build for a stage after the first (default: the stage's `training.start_pool_size`).
    pub pool_size: Option<usize>,
    /// Seed of the fresh resets the start states are built from.
    pub pool_seed: u64,
    /// Whole task only: steps per episode (default [`WHOLE_TASK_HORIZON`]).
    pub horizon: Option<usize>,
}

/// Why an environment could not be built.
#[derive(Debug, thiserror::Error)]
pub enum UserEnvError {
    #[error("{task} ({recipe} recipe) has no stage '{stage}' (learned stages: {learned})")]
    UnknownStage { task: String, recipe: String, stage: String, learned: String },
    #[error("stage '{stage}' of {task} is scripted: it has no reward to learn from (learned stages: {learned})")]
    Scripted { task: String, stage: String, learned: String },
    #[error("pool_size must be at least 1")]
    EmptyPool,
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error("building the stage's start states: {0}")]
    Pool(#[from] PoolError),
    #[error(transparent)]
    Sim(#[from] SimError),
    #[error(transparent)]
    NoGoal(#[from] NoTaskGoal),
}

/// A stage env or the whole task.
pub enum UserEnv {
    Stage(Box<StageEnv>),
    Whole(Box<WholeTaskEnv>),
}

impl UserEnv {
    /// Builds the environment `req` asks for.
    ///
    /// # Errors
    /// [`UserEnvError`] naming the stage, the missing policy or why the start states could not be built.
    pub fn build(req: &UserEnvRequest<'_>) -> Result<Self, UserEnvError> {
        let recipe = req.recipe;
        let task = recipe.task;
        let Some(name) = req.stage else {
            let env = TaskEnv::new(task, recipe.base.env.clone())?;
            let goal = TaskGoal::of_chain(recipe.stages())?;
            let horizon = req.horizon.unwrap_or(WHOLE_TASK_HORIZON);
            return Ok(UserEnv::Whole(Box::new(WholeTaskEnv::new(env, goal, horizon, recipe.base.training.off_table_slack))));
        };
        let stages = recipe.stages();
        let learned = || stages.iter().filter(|s| s.skill.is_learned()).map(|s| s.name.as_str()).collect::<Vec<_>>().join(", ");
        let index = stages.iter().position(|s| s.name == name).ok_or_else(|| UserEnvError::UnknownStage { task: task.name().into(), recipe: recipe.name.clone(), stage: name.into(), learned: learned() })?;
        let stage = &stages[index];
        if !stage.skill.is_learned() {
            return Err(UserEnvError::Scripted { task: task.name().into(), stage: name.into(), learned: learned() });
        }
        let cfg = &recipe.plans[index].cfg;
        let t = &cfg.training;
        let size = req.pool_size.unwrap_or(t.start_pool_size);
        if size == 0 {
            return Err(UserEnvError::EmptyPool);
        }
        let mut env = TaskEnv::new(task, cfg.env.clone())?;
        let pool = if index == 0 {
            StartPool::default()
        } else {
            let mut policies = load_policies(req.policies_dir, task, stages, index, req.pool_seed)?;
            let spec = PoolSpec { stage_index: index, size, max_attempts_per_state: t.start_pool_max_attempts_per_state, limits: StageLimits::of(t), seed: req.pool_seed };
            build_pool(&mut env, stages, &mut policies, spec)?
        };
        Ok(UserEnv::Stage(Box::new(StageEnv::new(env, stage.clone(), pool, t))))
    }

    /// The task environment (rendering, quantities).
    pub fn task_env(&self) -> &TaskEnv {
        match self {
            UserEnv::Stage(e) => e.task_env(),
            UserEnv::Whole(e) => e.task_env(),
        }
    }

    /// Mutable access to the task environment (rendering).
    pub fn task_env_mut(&mut self) -> &mut TaskEnv {
        match self {
            UserEnv::Stage(e) => e.task_env_mut(),
            UserEnv::Whole(e) => e.task_env_mut(),
        }
    }

    /// Facts of the episode so far.
    pub fn current(&self) -> EpisodeFacts {
        match self {
            UserEnv::Stage(e) => e.current(),
            UserEnv::Whole(e) => e.current(),
        }
    }

    /// Start states the stage resets from (0: fresh resets).
    pub fn pool_len(&self) -> usize {
        match self {
            UserEnv::Stage(e) => e.pool_len(),
            UserEnv::Whole(_) => 0,
        }
    }
}

impl Env for UserEnv {
    type Error = SimError;

    fn obs_dim(&self) -> usize {
        self.task_env().task().obs_dim()
    }

    /// Always 8 (seven joint torques and the gripper); a stage that holds the gripper open or closed
    /// overrides the gripper channel.
    fn action_dim(&self) -> usize {
        crate::rollout::GRIPPER + 1
    }

    fn reset(&mut self, seed: u64) -> Result<Vec<f32>, SimError> {
        match self {
            UserEnv::Stage(e) => e.reset(seed),
            UserEnv::Whole(e) => e.reset(seed),
        }
    }

    fn step(&mut self, action: &[f32]) -> Result<StepResult, SimError> {
        if action.len() != self.action_dim() {
            return Err(SimError::ActionLength { expected: self.action_dim(), got: action.len() });
        }
        match self {
            UserEnv::Stage(e) => e.step(action),
            UserEnv::Whole(e) => e.step(action),
        }
    }
}
