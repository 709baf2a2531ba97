//! A generic off-policy training loop with step-wise control.

use rand::{Rng, RngCore};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::buffer::{Batch, ReplayBuffer};
use crate::config::SacConfig;
use crate::env::Env;
use crate::error::{SacError, TrainError};
use crate::policy::Policy;
use crate::rng::{stream, Stream};
use crate::sac::{Sac, UpdateStats};

/// What [`Trainer::step`] reports when an episode ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeSummary {
    /// Index of the episode that ended (0-based).
    pub episode: u64,
    /// Steps in the episode.
    pub length: u64,
    /// Undiscounted sum of rewards.
    pub episode_return: f64,
    /// The episode ended in a true terminal state.
    pub terminated: bool,
    /// The episode was cut (time limit or abort).
    pub truncated: bool,
    /// The env seed the episode was reset with.
    pub reset_seed: u64,
    /// Total environment steps after this episode.
    pub env_steps: u64,
    /// Total gradient updates after this episode.
    pub updates: u64,
    /// Statistics of the most recent update, if any update ran yet.
    pub last_update: Option<UpdateStats>,
    /// The final observation of the episode.
    pub final_obs: Vec<f32>,
}

/// Progress counters of a [`Trainer`].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Counters {
    /// Environment steps taken.
    pub env_steps: u64,
    /// Episodes finished.
    pub episodes: u64,
}

/// Owns the agent, the replay buffer and the loop's RNG streams; drives any [`Env`] one step at a time.
#[derive(Debug, Clone)]
pub struct Trainer {
    pub(crate) sac: Sac,
    pub(crate) buffer: ReplayBuffer,
    pub(crate) batch: Batch,
    pub(crate) seed: u64,
    pub(crate) sample_rng: ChaCha8Rng,
    pub(crate) reset_rng: ChaCha8Rng,
    pub(crate) warmup_rng: ChaCha8Rng,
    pub(crate) counters: Counters,
    pub(crate) last_update: Option<UpdateStats>,
    /// `None` between episodes (the next step resets the env).
    pub(crate) episode: Option<EpisodeState>,
    action: Vec<f32>,
    /// The checkpoint directory last written or loaded and the replay segments it holds.
    pub(crate) saved_segments: Option<(std::path::PathBuf, Vec<crate::checkpoint::Segment>)>,
}

/// The in-progress episode.
#[derive(Debug, Clone)]
pub(crate) struct EpisodeState {
    obs: Vec<f32>,
    length: u64,
    ret: f64,
    reset_seed: u64,
}

impl Trainer {
    /// A fresh trainer for an environment of the given dimensions; all randomness derives from `seed`.
    pub fn new(obs_dim: usize, act_dim: usize, cfg: &SacConfig, seed: u64) -> Result<Trainer, SacError> {
        let sac = Sac::new(obs_dim, act_dim, cfg, seed)?;
        Ok(Trainer {
            sac,
            buffer: ReplayBuffer::new(obs_dim, act_dim, cfg.buffer_size),
            batch: Batch::new(cfg.batch, obs_dim, act_dim),
            seed,
            sample_rng: stream(seed, Stream::Sample),
            reset_rng: stream(seed, Stream::Reset),
            warmup_rng: stream(seed, Stream::Warmup),
            counters: Counters::default(),
            last_update: None,
            episode: None,
            action: vec![0.0; act_dim],
            saved_segments: None,
        })
    }

    /// One environment step: resets the env first if between episodes (seed from the reset stream),
    /// acts (uniform random before `learning_starts` unless warm-started, then the stochastic policy),
    /// stores the transition (`terminated` only masks bootstrapping; a truncated step keeps its real final obs),
    /// runs `updates_per_step` updates once the buffer holds max(batch, learning_starts), and returns a
    /// summary when the episode ended.
    pub fn step<E: Env>(&mut self, env: &mut E) -> Result<Option<EpisodeSummary>, TrainError<E::Error>> {
        let (obs_dim, act_dim) = (self.sac.obs_dim(), self.sac.act_dim());
        check_len("action_dim", act_dim, env.action_dim())?;
        let mut ep = match self.episode.take() {
            Some(ep) => ep,
            None => {
                let reset_seed = self.reset_rng.next_u64();
                let obs = env.reset(reset_seed).map_err(TrainError::Env)?;
                check_len("reset observation", obs_dim, obs.len())?;
                EpisodeState { obs, length: 0, ret: 0.0, reset_seed }
            }
        };
        if !self.is_warm_started() && self.counters.env_steps < self.sac.config().learning_starts as u64 {
            self.action.iter_mut().for_each(|a| *a = self.warmup_rng.gen_range(-1.0..=1.0));
        } else {
            self.sac.act_into(&ep.obs, false, &mut self.action);
        }
        let result = env.step(&self.action).map_err(TrainError::Env)?;
        check_len("step observation", obs_dim, result.obs.len())?;
        self.buffer.push(&ep.obs, &self.action, result.reward, &result.obs, result.terminated);
        self.counters.env_steps += 1;
        ep.length += 1;
        ep.ret += f64::from(result.reward);
        self.maybe_update()?;
        if result.terminated || result.truncated {
            let summary = EpisodeSummary {
                episode: self.counters.episodes,
                length: ep.length,
                episode_return: ep.ret,
                terminated: result.terminated,
                truncated: result.truncated,
                reset_seed: ep.reset_seed,
                env_steps: self.counters.env_steps,
                updates: self.sac.updates(),
                last_update: self.last_update,
                final_obs: result.obs,
            };
            self.counters.episodes += 1;
            return Ok(Some(summary));
        }
        ep.obs = result.obs;
        self.episode = Some(ep);
        Ok(None)
    }

    /// Starts training from a trained actor (critics, α and optimisers stay fresh): copies `policy`'s
    /// weights into the actor, which then acts from the first step, and keeps them as the anchor of
    /// `anchor_weight`. Pair it with `actor_warmup_updates`, so the critics learn this actor's values
    /// before it is changed.
    ///
    /// # Errors
    /// [`SacError::WarmStartMismatch`] if the policy's dimensions, hidden widths or log-std bounds differ
    /// from the agent's; the trainer is left unchanged.
    pub fn warm_start(&mut self, policy: &Policy) -> Result<(), SacError> {
        let (m, cfg) = (policy.meta(), self.sac.config());
        let bounds = |lo: f32, hi: f32| format!("[{lo}, {hi}]");
        let checks = [
            ("obs_dim", m.obs_dim.to_string(), self.sac.obs_dim().to_string()),
            ("act_dim", m.act_dim.to_string(), self.sac.act_dim().to_string()),
            ("hidden", format!("{:?}", m.hidden), format!("{:?}", cfg.hidden)),
            ("log_std bounds", bounds(m.log_std_min, m.log_std_max), bounds(self.sac.bounds.min, self.sac.bounds.max)),
        ];
        if let Some((what, found, expected)) = checks.into_iter().find(|(_, f, e)| f != e) {
            return Err(SacError::WarmStartMismatch { what, found, expected });
        }
        self.sac.actor.net.params.copy_from_slice(policy.actor_params());
        self.sac.set_anchor();
        Ok(())
    }

    /// Whether the actor was warm-started from a trained policy (it then holds that policy as its anchor).
    pub fn is_warm_started(&self) -> bool {
        self.sac.anchor.is_some()
    }

    /// Runs the configured number of updates if the buffer is warm enough.
    fn maybe_update(&mut self) -> Result<(), SacError> {
        let cfg = self.sac.config();
        if self.buffer.len() < cfg.batch.max(cfg.learning_starts) {
            return Ok(());
        }
        for _ in 0..cfg.updates_per_step {
            self.buffer.sample_into(&mut self.sample_rng, &mut self.batch);
            self.last_update = Some(self.sac.update(&self.batch)?);
        }
        Ok(())
    }

    /// Steps until `episodes` more episodes have ended, returning their summaries.
    pub fn run_episodes<E: Env>(&mut self, env: &mut E, episodes: usize) -> Result<Vec<EpisodeSummary>, TrainError<E::Error>> {
        let mut out = Vec::with_capacity(episodes);
        while out.len() < episodes {
            if let Some(s) = self.step(env)? {
                out.push(s);
            }
        }
        Ok(out)
    }

    /// The agent.
    pub fn agent(&self) -> &Sac {
        &self.sac
    }

    /// The agent, mutably (e.g. for evaluation with its own act stream).
    pub fn agent_mut(&mut self) -> &mut Sac {
        &mut self.sac
    }

    /// The replay buffer.
    pub fn buffer(&self) -> &ReplayBuffer {
        &self.buffer
    }

    /// Step and episode counters.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// Environment steps taken.
    pub fn env_steps(&self) -> u64 {
        self.counters.env_steps
    }

    /// Episodes finished.
    pub fn episodes(&self) -> u64 {
        self.counters.episodes
    }

    /// Gradient updates performed.
    pub fn updates(&self) -> u64 {
        self.sac.updates()
    }

    /// Whether no episode is in progress (checkpoints can be taken only here).
    pub fn at_episode_boundary(&self) -> bool {
        self.episode.is_none()
    }

    /// The master seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }
}

/// Checks a vector length reported by the environment.
fn check_len<E: std::error::Error + 'static>(what: &'static str, expected: usize, got: usize) -> Result<(), TrainError<E>> {
    if expected == got {
        Ok(())
    } else {
        Err(TrainError::EnvShape { what, expected, got })
    }
}

/// Runs one evaluation episode per seed with the deterministic (or stochastic) policy and returns
/// the episode returns. Episodes end at termination or truncation. Stochastic evaluation advances the
/// agent's exploration stream (and so changes later training); deterministic evaluation does not.
pub fn evaluate<E: Env>(agent: &mut Sac, env: &mut E, seeds: &[u64], deterministic: bool) -> Result<Vec<f64>, E::Error> {
    let mut returns = Vec::with_capacity(seeds.len());
    let mut action = vec![0.0; agent.act_dim()];
    for &seed in seeds {
        let mut obs = env.reset(seed)?;
        let mut ret = 0.0;
        loop {
            agent.act_into(&obs, deterministic, &mut action);
            let r = env.step(&action)?;
            ret += f64::from(r.reward);
            if r.terminated || r.truncated {
                break;
            }
            obs = r.obs;
        }
        returns.push(ret);
    }
    Ok(returns)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::toy::PointMass;

    fn small_config(learning_starts: usize) -> SacConfig {
        SacConfig { hidden: vec![8, 8], batch: 16, buffer_size: 1000, learning_starts, ..SacConfig::default() }
    }

    #[test]
    fn truncation_stores_real_final_obs_and_is_not_terminal() {
        let mut env = PointMass::new(0.1, 5);
        let mut t = Trainer::new(4, 2, &small_config(100), 1).expect("valid");
        let s = t.run_episodes(&mut env, 1).expect("toy env").remove(0);
        assert!(s.truncated && !s.terminated);
        assert_eq!((s.length, s.episode, t.episodes(), t.env_steps()), (5, 0, 1, 5));
        let last = t.buffer.len() - 1;
        assert_eq!(&t.buffer.next_obs[last * 4..last * 4 + 4], s.final_obs.as_slice());
        assert_eq!(t.buffer.terminated[last], 0.0);
        assert!(t.at_episode_boundary());
    }

    #[test]
    fn termination_is_stored_as_terminal() {
        let mut env = PointMass::new(0.1, 200);
        env.goal_radius = 10.0; // any position is "at the goal": the first step terminates
        let mut t = Trainer::new(4, 2, &small_config(100), 1).expect("valid");
        let s = t.step(&mut env).expect("toy env").expect("episode ended");
        assert!(s.terminated && !s.truncated);
        assert_eq!(t.buffer.terminated[0], 1.0);
    }

    #[test]
    fn updates_start_at_learning_starts_and_follow_update_ratio() {
        let mut env = PointMass::new(0.1, 50);
        let cfg = SacConfig { updates_per_step: 2, ..small_config(40) };
        let mut t = Trainer::new(4, 2, &cfg, 1).expect("valid");
        for _ in 0..39 {
            t.step(&mut env).expect("toy env");
        }
        assert_eq!(t.updates(), 0);
        t.step(&mut env).expect("toy env");
        assert_eq!(t.updates(), 2);
        for _ in 0..10 {
            t.step(&mut env).expect("toy env");
        }
        assert_eq!(t.updates(), 22);
    }

    #[test]
    fn reset_seeds_come_from_the_trainer_stream() {
        let env = PointMass::new(0.1, 3);
        let run = |seed| Trainer::new(4, 2, &small_config(100), seed).expect("valid").run_episodes(&mut env.clone(), 3).expect("toy env");
        let (a, b) = (run(4), run(4));
        assert_eq!(a, b);
        assert_ne!(a[0].reset_seed, a[1].reset_seed);
        assert_ne!(run(5)[0].reset_seed, a[0].reset_seed);
    }
}
