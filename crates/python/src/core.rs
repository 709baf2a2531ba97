//! One environment as the bindings drive it: a [`UserEnv`] plus its episode-seed stream, action checks and
//! the step-or-autoreset rule of Gymnasium's vector envs. Free of Python, so that the vector env can step
//! many of them on worker threads.
use pyo3::exceptions::{PyFileNotFoundError, PyRuntimeError, PyValueError};
use pyo3::PyErr;
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillchain_pipeline::recipe::{find, shipped_policies, Recipe, RecipeError};
use skillchain_pipeline::stage_env::EpisodeFacts;
use skillchain_pipeline::store::StoreError;
use skillchain_pipeline::user_env::{UserEnv, UserEnvError, UserEnvRequest};
use skillchain_rl::Env as _;
use skillchain_sim::SimError;
use skillchain_tasks::TaskKind;
use std::path::{Path, PathBuf};

/// Width of every action: seven joint torques and the gripper, in [-1, 1].
pub const ACTION_DIM: usize = 8;

/// The repository this module was built from.
pub fn repo_root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR")).ancestors().nth(2).expect("crates/python lies two levels down")
}

/// A task by name, as a Python `ValueError` when unknown.
pub fn task(name: &str) -> Result<TaskKind, PyErr> {
    name.parse().map_err(|e: skillchain_tasks::task::UnknownTask| PyValueError::new_err(e.to_string()))
}

/// The recipe `name` (shipped name or path) of `task`.
pub fn recipe(task_name: &str, name: &str) -> Result<Recipe, PyErr> {
    let task = task(task_name)?;
    let cwd = Path::new(".");
    find(task, name, &[cwd, repo_root()]).map_err(recipe_error)
}

fn recipe_error(e: RecipeError) -> PyErr {
    match e {
        RecipeError::NotFound { .. } | RecipeError::Read { .. } => PyFileNotFoundError::new_err(e.to_string()),
        _ => PyValueError::new_err(e.to_string()),
    }
}

/// A build failure as the Python exception that fits it.
pub fn build_error(e: UserEnvError) -> PyErr {
    match e {
        UserEnvError::Store(StoreError::MissingPolicy { .. }) => PyFileNotFoundError::new_err(e.to_string()),
        UserEnvError::UnknownStage { .. } | UserEnvError::Scripted { .. } | UserEnvError::EmptyPool | UserEnvError::NoGoal(_) => PyValueError::new_err(e.to_string()),
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

/// A simulation failure during reset or step.
pub fn sim_error(e: SimError) -> PyErr {
    match e {
        SimError::ActionLength { .. } | SimError::NonFiniteAction { .. } => PyValueError::new_err(e.to_string()),
        _ => PyRuntimeError::new_err(e.to_string()),
    }
}

/// What `make` asks for.
pub struct EnvArgs<'a> {
    pub task: &'a str,
    pub stage: Option<&'a str>,
    pub recipe: &'a str,
    pub policies: Option<PathBuf>,
    pub pool_size: Option<usize>,
    pub pool_seed: u64,
    pub horizon: Option<usize>,
    /// Whole task only: "staged" (the end-to-end recipe's staged reward) or "sparse" (1 at the final
    /// criterion).
    pub reward: &'a str,
}

/// The end of one step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepEnd {
    pub reward: f32,
    pub terminated: bool,
    pub truncated: bool,
    pub facts: EpisodeFacts,
}

/// Checks an action before it reaches the simulation.
///
/// # Errors
/// A message naming the wrong length or the first non-finite entry.
pub fn check_action(action: &[f32]) -> Result<(), String> {
    if action.len() != ACTION_DIM {
        return Err(format!("action must have {ACTION_DIM} entries (7 joint torques and the gripper, in [-1, 1]), got {}", action.len()));
    }
    match action.iter().position(|a| !a.is_finite()) {
        Some(i) => Err(format!("action[{i}] is {} (actions must be finite)", action[i])),
        None => Ok(()),
    }
}

/// The whole task under the end-to-end recipe's staged reward: that recipe's one stage, with `horizon`
/// (when given) as its episode length.
fn staged_whole_task(args: &EnvArgs<'_>) -> Result<(Recipe, Option<String>), PyErr> {
    let mut r = recipe(args.task, "end-to-end")?;
    let name = r.stages()[0].name.clone();
    if let Some(h) = args.horizon {
        if h == 0 {
            return Err(PyValueError::new_err("horizon must be at least 1"));
        }
        let task = r.task;
        for cfg in std::iter::once(&mut r.base).chain(r.plans.iter_mut().map(|p| &mut p.cfg)) {
            cfg.chains.of_mut(task)[0].horizon = Some(h);
        }
    }
    Ok((r, Some(name)))
}

/// One environment with its seed stream.
pub struct EnvCore {
    env: UserEnv,
    pub task: TaskKind,
    pub stage: Option<String>,
    seeds: ChaCha8Rng,
    seeded: bool,
    pub obs: Vec<f32>,
    started: bool,
    /// The last step ended the episode: the vector env resets this env on its next step.
    pub ended: bool,
}

impl EnvCore {
    /// Builds the environment.
    ///
    /// # Errors
    /// Unknown task, recipe or stage; missing policies of earlier stages; start states that cannot be built.
    pub fn build(args: &EnvArgs<'_>) -> Result<Self, PyErr> {
        let (recipe, stage) = match (args.stage, args.reward) {
            (Some(stage), _) => (recipe(args.task, args.recipe)?, Some(stage.to_string())),
            // The named recipe is still checked, so that a misspelt one is an error, not ignored.
            (None, "staged") => recipe(args.task, args.recipe).and_then(|_| staged_whole_task(args))?,
            (None, "sparse") => (recipe(args.task, args.recipe)?, None),
            (None, other) => return Err(PyValueError::new_err(format!("reward must be 'staged' or 'sparse', got '{other}'"))),
        };
        let dir = args.policies.clone().unwrap_or_else(|| shipped_policies(repo_root(), recipe.task, &recipe.name));
        let req = UserEnvRequest { recipe: &recipe, stage: stage.as_deref(), policies_dir: &dir, pool_size: args.pool_size, pool_seed: args.pool_seed, horizon: args.horizon };
        let env = UserEnv::build(&req).map_err(build_error)?;
        let obs = vec![0.0; env.obs_dim()];
        Ok(Self { env, task: recipe.task, stage: args.stage.map(str::to_string), seeds: ChaCha8Rng::seed_from_u64(0), seeded: false, obs, started: false, ended: false })
    }

    /// The wrapped environment.
    pub fn env(&self) -> &UserEnv {
        &self.env
    }

    /// The wrapped environment, mutably (rendering).
    pub fn env_mut(&mut self) -> &mut UserEnv {
        &mut self.env
    }

    /// Seconds of simulated time per step.
    pub fn control_dt(&self) -> f64 {
        let sim = self.env.task_env().sim();
        sim.timestep() * sim.substeps() as f64
    }

    /// Starts an episode. A seed restarts the episode-seed stream; without one the stream goes on (seeded
    /// from the OS the first time).
    ///
    /// # Errors
    /// Simulation failures.
    pub fn reset(&mut self, seed: Option<u64>) -> Result<(), SimError> {
        match seed {
            Some(s) => self.seeds = ChaCha8Rng::seed_from_u64(s),
            None if !self.seeded => self.seeds = ChaCha8Rng::from_entropy(),
            None => {}
        }
        self.seeded = true;
        self.obs = self.env.reset(self.seeds.next_u64())?;
        self.started = true;
        self.ended = false;
        Ok(())
    }

    /// Applies one (checked) action.
    ///
    /// # Errors
    /// A step before the first reset, or simulation failures.
    pub fn step(&mut self, action: &[f32]) -> Result<StepEnd, String> {
        if !self.started {
            return Err("step() before reset(): call reset() first".into());
        }
        check_action(action)?;
        let r = self.env.step(action).map_err(|e| e.to_string())?;
        self.obs = r.obs;
        self.ended = r.terminated || r.truncated;
        Ok(StepEnd { reward: r.reward, terminated: r.terminated, truncated: r.truncated, facts: self.env.current() })
    }

    /// Gymnasium's next-step autoreset: if the previous step ended the episode, reset (ignoring `action`)
    /// and report reward 0, not terminated, not truncated; otherwise step.
    ///
    /// # Errors
    /// As [`EnvCore::step`] and [`EnvCore::reset`].
    pub fn step_or_autoreset(&mut self, action: &[f32]) -> Result<StepEnd, String> {
        check_action(action)?;
        if self.ended {
            self.reset(None).map_err(|e| e.to_string())?;
            return Ok(StepEnd::default());
        }
        self.step(action)
    }
}
