//! Per-episode training logs: the CSV rows, their moving averages, and CSV read/write.
use crate::stage_env::EpisodeFacts;
use crate::store::{write_atomic, StoreError};
use skillchain_rl::EpisodeSummary;
use std::collections::VecDeque;
use std::path::Path;

/// CSV header of `train.csv`.
pub const CSV_HEADER: &str =
    "episode,env_steps,length,return,success,unstable,critic_loss,actor_loss,alpha,q_mean,moving_return,success_rate,wall_s";

/// Columns of `CSV_HEADER`; the reward terms follow them.
const BASE_COLUMNS: usize = 13;

/// Prefix of a reward term's column.
const TERM_PREFIX: &str = "r_";

/// One finished training episode.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeLog {
    pub episode: u64,
    pub env_steps: u64,
    pub length: u64,
    pub episode_return: f64,
    pub success: bool,
    pub unstable: bool,
    pub critic_loss: f64,
    pub actor_loss: f64,
    pub alpha: f64,
    pub q_mean: f64,
    /// Moving-average return over the window.
    pub moving_return: f64,
    /// Moving success rate over the window.
    pub success_rate: f64,
    /// Wall-clock seconds since the stage's training started (summed over resumes).
    pub wall_s: f64,
    /// The episode's sum of each reward term (`r_<name>` columns after `wall_s`): the skill's own terms
    /// (`LearnedSkill::term_names`), then `energy` (r_e), `success_bonus` and `object_lost`. Empty in logs
    /// written before the terms were logged.
    pub terms: Vec<(String, f64)>,
}

impl EpisodeLog {
    /// Builds the row of a finished episode.
    pub fn new(s: &EpisodeSummary, facts: EpisodeFacts, stats: &MovingStats, wall_s: f64, terms: Vec<(String, f64)>) -> Self {
        let u = s.last_update.unwrap_or_default();
        Self {
            episode: s.episode,
            env_steps: s.env_steps,
            length: s.length,
            episode_return: s.episode_return,
            success: facts.success,
            unstable: facts.unstable,
            critic_loss: u.critic_loss.into(),
            actor_loss: u.actor_loss.into(),
            alpha: u.alpha.into(),
            q_mean: u.q_mean.into(),
            moving_return: stats.mean_return(),
            success_rate: stats.success_rate(),
            wall_s,
            terms,
        }
    }

    fn to_csv(&self) -> String {
        let mut line = format!(
            // The return is written exactly (shortest round-trip form): resume rebuilds the moving averages
            // from it, and must get the same numbers as the uninterrupted run.
            "{},{},{},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.4},{:.2}",
            self.episode, self.env_steps, self.length, self.episode_return, u8::from(self.success), u8::from(self.unstable),
            self.critic_loss, self.actor_loss, self.alpha, self.q_mean, self.moving_return, self.success_rate, self.wall_s
        );
        for (_, v) in &self.terms {
            line.push_str(&format!(",{v:.6}"));
        }
        line
    }

    /// Parses a row under a header whose term columns are `term_names`.
    fn from_csv(line: &str, term_names: &[String]) -> Option<Self> {
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != BASE_COLUMNS + term_names.len() {
            return None;
        }
        let num = |i: usize| f[i].parse::<f64>().ok();
        Some(Self {
            episode: f[0].parse().ok()?,
            env_steps: f[1].parse().ok()?,
            length: f[2].parse().ok()?,
            episode_return: num(3)?,
            success: f[4] == "1",
            unstable: f[5] == "1",
            critic_loss: num(6)?,
            actor_loss: num(7)?,
            alpha: num(8)?,
            q_mean: num(9)?,
            moving_return: num(10)?,
            success_rate: num(11)?,
            wall_s: num(12)?,
            terms: term_names.iter().enumerate().map(|(k, n)| Some((n.clone(), num(BASE_COLUMNS + k)?))).collect::<Option<_>>()?,
        })
    }
}

/// Moving averages of return and success over a fixed window.
#[derive(Debug, Clone)]
pub struct MovingStats {
    window: usize,
    returns: VecDeque<f64>,
    successes: VecDeque<bool>,
}

impl MovingStats {
    /// Empty statistics over `window` episodes.
    pub fn new(window: usize) -> Self {
        Self { window, returns: VecDeque::with_capacity(window), successes: VecDeque::with_capacity(window) }
    }

    /// Statistics continued from logged rows (for resume).
    pub fn from_rows(rows: &[EpisodeLog], window: usize) -> Self {
        let mut s = Self::new(window);
        for r in rows {
            s.push(r.episode_return, r.success);
        }
        s
    }

    /// Adds one episode.
    pub fn push(&mut self, episode_return: f64, success: bool) {
        if self.returns.len() == self.window {
            self.returns.pop_front();
            self.successes.pop_front();
        }
        self.returns.push_back(episode_return);
        self.successes.push_back(success);
    }

    /// True once the window is full.
    pub fn full(&self) -> bool {
        self.returns.len() == self.window
    }

    /// Mean return over the window (0 when empty).
    pub fn mean_return(&self) -> f64 {
        if self.returns.is_empty() { 0.0 } else { self.returns.iter().sum::<f64>() / self.returns.len() as f64 }
    }

    /// Success rate over the window (0 when empty).
    pub fn success_rate(&self) -> f64 {
        if self.successes.is_empty() { 0.0 } else { self.successes.iter().filter(|&&s| s).count() as f64 / self.successes.len() as f64 }
    }
}

/// Writes all rows atomically.
///
/// # Errors
/// I/O errors.
pub fn write_csv(path: &Path, rows: &[EpisodeLog]) -> Result<(), StoreError> {
    let mut text = String::with_capacity(96 * (rows.len() + 1));
    text.push_str(CSV_HEADER);
    for (name, _) in rows.first().map_or(&[][..], |r| &r.terms[..]) {
        text.push_str(&format!(",{TERM_PREFIX}{name}"));
    }
    text.push('\n');
    for r in rows {
        text.push_str(&r.to_csv());
        text.push('\n');
    }
    write_atomic(path, text.as_bytes())
}

/// Reads the rows of a `train.csv`, skipping malformed lines.
///
/// # Errors
/// I/O errors.
pub fn read_csv(path: &Path) -> Result<Vec<EpisodeLog>, StoreError> {
    let text = std::fs::read_to_string(path).map_err(|source| StoreError::Io { path: path.to_path_buf(), source })?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default();
    let term_names: Vec<String> = header.split(',').skip(BASE_COLUMNS).map(|c| c.strip_prefix(TERM_PREFIX).unwrap_or(c).to_string()).collect();
    Ok(lines.filter_map(|l| EpisodeLog::from_csv(l, &term_names)).collect())
}
