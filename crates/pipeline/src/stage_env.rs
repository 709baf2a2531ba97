//! A learned stage as an RL environment: start states from the pool (or fresh resets for the first stage),
//! the stage's task-specific reward plus the energy term, success as a true termination, the horizon and
//! physics blow-ups as truncations.
use crate::config::TrainingConfig;
use crate::rollout::{gripper_channel, policy_action_dim, GRIPPER};
use crate::start_balance::StartBalancer;
use crate::start_states::StartPool;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use skillchain_rl::{Env, StepResult};
use skillchain_sim::SimError;
use skillchain_tasks::chains::{GripperMode, StageConfig};
use skillchain_tasks::skills::{energy_reward, evaluate, Skill};
use skillchain_tasks::TaskEnv;

/// Per-episode facts the training loop logs.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct EpisodeFacts {
    /// The success criterion held at the end of the episode.
    pub success: bool,
    /// The episode was cut by a physics blow-up.
    pub unstable: bool,
    /// The episode was cut because an object left the table (or, with `end_after_grasp_lost_steps`, the
    /// grasp).
    pub object_lost: bool,
}

/// One learned stage wrapped as an [`Env`].
pub struct StageEnv {
    env: TaskEnv,
    stage: StageConfig,
    pool: StartPool,
    /// Start states drawn toward failing headings (`training.start_balance`), if on.
    balancer: Option<StartBalancer>,
    horizon: usize,
    terminate_on_success: bool,
    energy_weight: f64,
    success_bonus: f64,
    end_when_object_off_table: bool,
    object_lost_penalty: f64,
    object_lost_costs_to_horizon: bool,
    off_table_slack: f64,
    grasp_lost_limit: usize,
    /// The grasp-lost end applies this episode: the option is on, the stage keeps the gripper closed and
    /// the episode started with the object grasped (set at reset).
    grasp_can_be_lost: bool,
    /// Consecutive steps without the grasp.
    ungrasped_steps: usize,
    t: usize,
    obs: Vec<f32>,
    action: Vec<f64>,
    current: EpisodeFacts,
    /// Facts of the most recently finished episode.
    pub last_episode: EpisodeFacts,
    /// Episodes cut by physics blow-ups so far.
    pub unstable_episodes: u64,
    /// The reward terms' names (the skill's, then `STAGE_TERMS`), this step's values and this episode's
    /// sums, and the last finished episode's sums.
    term_names: Vec<&'static str>,
    step_terms: Vec<f64>,
    term_sums: Vec<f64>,
    last_terms: Vec<f64>,
}

/// The terms every stage's reward adds to its skill's own: r_e (Eq. 9), the success bonus and the
/// object-lost penalty.
const STAGE_TERMS: [&str; 3] = ["energy", "success_bonus", "object_lost"];

impl StageEnv {
    /// Wraps `env` for `stage`. An empty pool means fresh randomised resets.
    pub fn new(env: TaskEnv, stage: StageConfig, pool: StartPool, training: &TrainingConfig) -> Self {
        let obs = Vec::with_capacity(env.task().obs_dim());
        let horizon = stage.horizon.unwrap_or(training.horizon);
        let terminate_on_success = stage.terminate_on_success.unwrap_or(training.terminate_on_success);
        Self {
            env, stage, pool, balancer: training.start_balance.map(StartBalancer::new), horizon, terminate_on_success,
            energy_weight: training.energy_weight, success_bonus: training.success_bonus,
            end_when_object_off_table: training.end_when_object_off_table, object_lost_penalty: training.object_lost_penalty,
            object_lost_costs_to_horizon: training.object_lost_costs_to_horizon,
            off_table_slack: training.off_table_slack, grasp_lost_limit: training.end_after_grasp_lost_steps,
            grasp_can_be_lost: false, ungrasped_steps: 0, t: 0, obs, action: vec![0.0; 8],
            current: EpisodeFacts::default(), last_episode: EpisodeFacts::default(), unstable_episodes: 0,
            term_names: Vec::new(), step_terms: Vec::new(), term_sums: Vec::new(), last_terms: Vec::new(),
        }
        .with_terms()
        .with_balanced_pool()
    }

    fn with_balanced_pool(mut self) -> Self {
        self.bin_pool();
        self
    }

    /// Bins the pool's states by the carried object's bearing (a state without one counts as bearing 0).
    fn bin_pool(&mut self) {
        let Some(balancer) = self.balancer.as_mut() else { return };
        let mut bearings = Vec::with_capacity(self.pool.states.len());
        for state in &self.pool.states {
            let bearing = self.env.restore(state).ok().and_then(|()| self.env.quantities().object_bearing());
            bearings.push(bearing.unwrap_or(0.0));
        }
        balancer.assign(&bearings);
    }

    /// The balancer's state, to checkpoint with the trainer (`None` when balancing is off).
    pub fn balancer(&self) -> Option<&StartBalancer> {
        self.balancer.as_ref()
    }

    /// Mutable access to the balancer (to restore it on resume).
    pub fn balancer_mut(&mut self) -> Option<&mut StartBalancer> {
        self.balancer.as_mut()
    }

    fn with_terms(mut self) -> Self {
        let skill_terms = match &self.stage.skill {
            Skill::Learned(l) => l.term_names(),
            Skill::Scripted(_) => &[],
        };
        self.term_names = skill_terms.iter().chain(&STAGE_TERMS).copied().collect();
        self.step_terms = vec![0.0; self.term_names.len()];
        self.term_sums = vec![0.0; self.term_names.len()];
        self
    }

    /// The last finished episode's sum of each reward term, named.
    pub fn last_episode_terms(&self) -> Vec<(String, f64)> {
        self.term_names.iter().zip(&self.last_terms).map(|(n, v)| ((*n).to_string(), *v)).collect()
    }

    fn add_terms(&mut self, q: &skillchain_tasks::Quantities, stage_terms: [f64; 3]) {
        let n = self.term_names.len() - STAGE_TERMS.len();
        if let Skill::Learned(l) = &self.stage.skill {
            l.terms(q, &mut self.step_terms[..n]);
        }
        self.step_terms[n..].copy_from_slice(&stage_terms);
        for (sum, t) in self.term_sums.iter_mut().zip(&self.step_terms) {
            *sum += t;
        }
    }

    /// Replaces the start-state pool (refresh).
    pub fn set_pool(&mut self, pool: StartPool) {
        self.pool = pool;
        self.bin_pool();
    }

    /// Facts of the episode so far.
    pub fn current(&self) -> EpisodeFacts {
        self.current
    }

    /// Start states in the pool (0: fresh resets).
    pub fn pool_len(&self) -> usize {
        self.pool.states.len()
    }

    /// The wrapped task environment.
    pub fn task_env(&self) -> &TaskEnv {
        &self.env
    }

    /// Mutable access to the wrapped environment (to build pools with it between episodes).
    pub fn task_env_mut(&mut self) -> &mut TaskEnv {
        &mut self.env
    }

    /// The reward term of the step that loses the object, whose own reward is `step_reward`
    /// (`object_lost_penalty`, plus `step_reward` for every step left with `object_lost_costs_to_horizon`).
    fn lost_penalty(&self, step_reward: f64) -> f64 {
        let steps_left = if self.object_lost_costs_to_horizon { self.horizon.saturating_sub(self.t) } else { 0 };
        self.object_lost_penalty + step_reward * steps_left as f64
    }

    /// Counts steps without the grasp; true once `end_after_grasp_lost_steps` in a row have passed in a
    /// closed-gripper stage that started holding its object.
    fn grasp_lost(&mut self, grasping: bool) -> bool {
        if !self.grasp_can_be_lost {
            return false;
        }
        self.ungrasped_steps = if grasping { 0 } else { self.ungrasped_steps + 1 };
        self.ungrasped_steps >= self.grasp_lost_limit
    }

    fn end_episode(&mut self) {
        self.last_episode = self.current;
        self.last_terms.clone_from(&self.term_sums);
        if let Some(b) = self.balancer.as_mut() {
            b.record(self.current.success);
        }
    }
}

impl Env for StageEnv {
    type Error = SimError;

    fn obs_dim(&self) -> usize {
        self.env.task().obs_dim()
    }

    /// 8 (seven joint torques and the gripper) when the policy drives the gripper; 7 when the stage holds it
    /// open or closed, so that the critic never sees an action dimension without effect.
    fn action_dim(&self) -> usize {
        policy_action_dim(self.stage.gripper)
    }

    fn reset(&mut self, seed: u64) -> Result<Vec<f32>, SimError> {
        if self.pool.states.is_empty() {
            self.env.reset(seed);
        } else {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let n = self.pool.states.len();
            let i = match self.balancer.as_mut() {
                Some(b) => b.pick(&mut rng, n),
                None => rng.gen_range(0..n),
            };
            self.env.restore(&self.pool.states[i])?;
        }
        self.t = 0;
        self.current = EpisodeFacts::default();
        self.term_sums.fill(0.0);
        let q = self.env.quantities();
        self.grasp_can_be_lost = self.grasp_lost_limit > 0 && self.stage.gripper == GripperMode::Closed && q.grasping;
        self.ungrasped_steps = 0;
        self.env.observe_into(&q, &mut self.obs);
        Ok(self.obs.clone())
    }

    fn step(&mut self, action: &[f32]) -> Result<StepResult, SimError> {
        for (dst, &a) in self.action.iter_mut().zip(action) {
            *dst = a as f64;
        }
        let policy_gripper = if action.len() > GRIPPER { self.action[GRIPPER] } else { 0.0 };
        self.action[GRIPPER] = gripper_channel(self.stage.gripper, policy_gripper);
        self.t += 1;
        match self.env.step(&self.action) {
            Ok(()) => {}
            Err(SimError::Unstable { time, reason }) => {
                tracing::warn!(stage = %self.stage.name, time, %reason, "physics blow-up: episode truncated");
                self.unstable_episodes += 1;
                self.current = EpisodeFacts { success: false, unstable: true, object_lost: false };
                self.end_episode();
                return Ok(StepResult { obs: self.obs.clone(), reward: 0.0, terminated: false, truncated: true });
            }
            Err(e) => return Err(e),
        }
        let q = self.env.quantities();
        let (task_reward, success) = evaluate(&self.stage.skill, &q).expect("skill validated against the scene");
        let bonus = if success && !self.current.success { self.success_bonus } else { 0.0 };
        let lost = (self.end_when_object_off_table && self.env.object_off_table(self.off_table_slack)) || self.grasp_lost(q.grasping);
        let energy = energy_reward(self.energy_weight, &q);
        let penalty = if lost { self.lost_penalty(task_reward + energy) } else { 0.0 };
        let reward = task_reward + energy + bonus + penalty;
        self.add_terms(&q, [energy, bonus, penalty]);
        self.env.observe_into(&q, &mut self.obs);
        self.current.success = success && !lost;
        self.current.object_lost = lost;
        let terminated = lost || (success && self.terminate_on_success);
        let truncated = !terminated && self.t >= self.horizon;
        if terminated || truncated {
            self.end_episode();
        }
        Ok(StepResult { obs: self.obs.clone(), reward: reward as f32, terminated, truncated })
    }
}
