//! Start states drawn toward the ones a stage still fails (our extension; off by default). The pool's
//! states are binned by which way the carried object points (`Quantities::object_bearing`: the nut's
//! handle, the cube's yaw), each bin keeps a moving failure rate of the episodes started from it, and a
//! share of the episodes start from a bin drawn in proportion to that rate. A square-nut assembly settles
//! on part of the handle's headings and rarely samples its way to the rest; the bins carry over pool
//! refreshes, since a heading is not tied to one state.
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;
use std::path::Path;

/// `training.start_balance`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StartBalance {
    /// Equal bins of the bearing over the full turn.
    pub bins: usize,
    /// Share of the episodes that start from a bin drawn by its failure rate, in [0, 1]; the others draw a
    /// state uniformly, as without balancing.
    pub share: f64,
    /// Weight of each episode in its bin's moving failure rate, in (0, 1].
    pub rate: f64,
    /// How a bin's failure rate f weighs its draw (default `failure`).
    #[serde(default)]
    pub weight: BalanceWeight,
    /// The least weight of a bin under `weight = "frontier"` (one that always fails or always succeeds), in
    /// [0, 1]; default 0.05.
    #[serde(default = "default_floor")]
    pub floor: f64,
}

fn default_floor() -> f64 {
    0.05
}

/// A bin's weight in the balanced draws, from its moving failure rate f.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BalanceWeight {
    /// f: the bins failed most.
    #[default]
    Failure,
    /// 4 f (1 - f) + floor: the bins of intermediate success, where learning is under way, most (1 + floor
    /// at f = 0.5), a bin that always fails or always succeeds least (`floor`), as goals of intermediate
    /// difficulty are drawn in automatic curricula.
    Frontier,
}

impl BalanceWeight {
    fn of(self, failure: f64, floor: f64) -> f64 {
        match self {
            Self::Failure => failure,
            Self::Frontier => 4.0 * failure * (1.0 - failure) + floor,
        }
    }
}

impl StartBalance {
    /// Checks the values; the error names the offending one.
    ///
    /// # Errors
    /// A message for `training.start_balance`.
    pub fn validate(&self) -> Result<(), String> {
        if !(2..=64).contains(&self.bins) {
            return Err(format!("bins must be 2..=64, got {}", self.bins));
        }
        if !(0.0..=1.0).contains(&self.share) {
            return Err(format!("share must be in [0, 1], got {}", self.share));
        }
        if !(self.rate > 0.0 && self.rate <= 1.0) {
            return Err(format!("rate must be in (0, 1], got {}", self.rate));
        }
        if !(0.0..=1.0).contains(&self.floor) {
            return Err(format!("floor must be in [0, 1], got {}", self.floor));
        }
        Ok(())
    }
}

/// The running failure rates and the current pool's bins.
#[derive(Debug, Clone)]
pub struct StartBalancer {
    cfg: StartBalance,
    /// Moving failure rate per bin (0.5 before any episode: an unseen bin weighs half a failing one).
    failure: Vec<f64>,
    /// The pool's state indices in each bin.
    members: Vec<Vec<usize>>,
    /// Each pool state's bin.
    bin_of_state: Vec<usize>,
    /// The bin the running episode started from.
    current: Option<usize>,
}

/// What a checkpoint keeps of a balancer: its failure rates after `episodes` episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BalanceState {
    pub episodes: u64,
    pub failure: Vec<f64>,
}

/// File of a stage checkpoint holding the last two [`BalanceState`]s. It is written before the checkpoint
/// and keeps the one before, so that a kill between the two writes still finds the rates of the checkpoint
/// it resumes from.
pub const BALANCE_FILE: &str = "start_balance.json";

/// The file's new contents: the latest of `saved` older than `now`, then `now`.
pub fn balance_history(saved: Vec<BalanceState>, now: BalanceState) -> Vec<BalanceState> {
    let before = saved.into_iter().filter(|s| s.episodes < now.episodes).max_by_key(|s| s.episodes);
    before.into_iter().chain(std::iter::once(now)).collect()
}

/// The states saved in a checkpoint directory (none when missing or unreadable).
pub fn read_balance_history(dir: &Path) -> Vec<BalanceState> {
    std::fs::read(dir.join(BALANCE_FILE)).ok().and_then(|b| serde_json::from_slice(&b).ok()).unwrap_or_default()
}

impl StartBalancer {
    pub fn new(cfg: StartBalance) -> Self {
        Self { cfg, failure: vec![0.5; cfg.bins], members: vec![Vec::new(); cfg.bins], bin_of_state: Vec::new(), current: None }
    }

    /// The bin of a bearing (rad, any turn).
    pub fn bin_of(&self, bearing: f64) -> usize {
        let unit = (bearing + PI).rem_euclid(2.0 * PI) / (2.0 * PI);
        ((unit * self.cfg.bins as f64) as usize).min(self.cfg.bins - 1)
    }

    /// Bins a new pool, whose state `i` has bearing `bearings[i]`.
    pub fn assign(&mut self, bearings: &[f64]) {
        self.members.iter_mut().for_each(Vec::clear);
        self.bin_of_state = bearings.iter().map(|&b| self.bin_of(b)).collect();
        for (i, &bin) in self.bin_of_state.iter().enumerate() {
            self.members[bin].push(i);
        }
    }

    /// The state an episode starts from, out of `pool_len`, drawn with `rng`.
    pub fn pick(&mut self, rng: &mut ChaCha8Rng, pool_len: usize) -> usize {
        let balanced = rng.gen::<f64>() < self.cfg.share;
        let index = match self.failing_bin(rng).filter(|_| balanced) {
            Some(bin) => self.members[bin][rng.gen_range(0..self.members[bin].len())],
            None => rng.gen_range(0..pool_len),
        };
        self.current = self.bin_of_state.get(index).copied();
        index
    }

    /// A bin with states, drawn in proportion to its failure rate (`None`: every such bin succeeds).
    fn failing_bin(&self, rng: &mut ChaCha8Rng) -> Option<usize> {
        let weight = |b: usize| if self.members[b].is_empty() { 0.0 } else { self.cfg.weight.of(self.failure[b], self.cfg.floor) };
        let total: f64 = (0..self.cfg.bins).map(weight).sum();
        if total <= 0.0 {
            return None;
        }
        let mut u = rng.gen::<f64>() * total;
        let drawn = (0..self.cfg.bins).filter(|&b| weight(b) > 0.0).find(|&b| {
            u -= weight(b);
            u < 0.0
        });
        // Rounding can leave u at 0 past the last bin: that bin.
        drawn.or_else(|| (0..self.cfg.bins).rev().find(|&b| weight(b) > 0.0))
    }

    /// Counts the finished episode in its start's bin.
    pub fn record(&mut self, success: bool) {
        if let Some(b) = self.current.take() {
            let failed = if success { 0.0 } else { 1.0 };
            self.failure[b] += self.cfg.rate * (failed - self.failure[b]);
        }
    }

    /// The moving failure rate of each bin.
    pub fn failure(&self) -> &[f64] {
        &self.failure
    }

    /// The state to checkpoint after `episodes` episodes.
    pub fn state(&self, episodes: u64) -> BalanceState {
        BalanceState { episodes, failure: self.failure.clone() }
    }

    /// Restores the rates a checkpoint of `episodes` episodes saved in `dir`; false (rates kept) when the
    /// file is missing or unreadable or holds none of that episode and bin count.
    pub fn restore(&mut self, dir: &Path, episodes: u64) -> bool {
        let saved = read_balance_history(dir).into_iter().find(|s| s.episodes == episodes && s.failure.len() == self.cfg.bins);
        match saved {
            Some(s) => {
                self.failure = s.failure;
                true
            }
            None => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn balancer(share: f64) -> StartBalancer {
        StartBalancer::new(StartBalance { bins: 4, share, rate: 0.5, weight: BalanceWeight::Failure, floor: 0.05 })
    }

    #[test]
    fn bearings_fall_in_equal_bins_over_the_full_turn() {
        let b = balancer(1.0);
        assert_eq!(b.bin_of(-PI), 0);
        assert_eq!(b.bin_of(-0.01), 1);
        assert_eq!(b.bin_of(0.01), 2);
        assert_eq!(b.bin_of(PI - 1e-9), 3);
        assert_eq!(b.bin_of(PI), 0, "pi and -pi are one heading");
        assert_eq!(b.bin_of(0.01 + 2.0 * PI), 2);
    }

    #[test]
    fn the_failure_rate_moves_toward_each_outcome_by_the_rate() {
        let mut b = balancer(1.0);
        b.assign(&[-3.0, 3.0]);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let i = b.pick(&mut rng, 2);
        let bin = b.bin_of([-3.0, 3.0][i]);
        b.record(false);
        assert_eq!(b.failure()[bin], 0.75, "0.5 + 0.5 * (1 - 0.5)");
        b.current = Some(bin);
        b.record(true);
        assert_eq!(b.failure()[bin], 0.375, "0.75 + 0.5 * (0 - 0.75)");
        b.record(false);
        assert_eq!(b.failure()[bin], 0.375, "no episode running: nothing counted");
    }

    #[test]
    fn balanced_starts_come_from_failing_bins_in_proportion_to_their_rate() {
        let mut b = balancer(1.0);
        // Bins 0 and 3 have states; bin 3 succeeds always, bin 0 never.
        b.assign(&[-3.0, -2.9, 3.0, 2.9]);
        b.failure = vec![1.0, 1.0, 1.0, 0.0];
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        assert!((0..200).all(|_| b.pick(&mut rng, 4) < 2), "only the failing bin is drawn");
        b.failure = vec![0.25, 1.0, 1.0, 0.75];
        let from_bin_0 = (0..4000).filter(|_| b.pick(&mut rng, 4) < 2).count();
        assert!((900..1100).contains(&from_bin_0), "a quarter of the weight: {from_bin_0} of 4000");
    }

    #[test]
    fn frontier_draws_favour_bins_of_intermediate_success() {
        for (floor, expected_share) in [(0.05, 1.05 / 1.1), (0.5, 1.5 / 2.0)] {
            let cfg = StartBalance { bins: 4, share: 1.0, rate: 0.5, weight: BalanceWeight::Frontier, floor };
            let mut b = StartBalancer::new(cfg);
            // Bin 0 (states 0, 1) half fails: weight 1 + floor; bin 3 (states 2, 3) always fails: floor.
            b.assign(&[-3.0, -2.9, 3.0, 2.9]);
            b.failure = vec![0.5, 1.0, 1.0, 1.0];
            let mut rng = ChaCha8Rng::seed_from_u64(11);
            let from_bin_0 = (0..4000).filter(|_| b.pick(&mut rng, 4) < 2).count();
            let expected = 4000.0 * expected_share;
            assert!((from_bin_0 as f64 - expected).abs() < 100.0, "floor {floor}: {from_bin_0} of 4000, expected about {expected:.0}");
        }
    }

    #[test]
    fn unbalanced_starts_stay_uniform_and_a_zero_share_never_balances() {
        let mut b = balancer(0.0);
        b.assign(&[-3.0, -2.9, 3.0, 2.9]);
        b.failure = vec![1.0, 0.0, 0.0, 0.0];
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let from_bin_0 = (0..4000).filter(|_| b.pick(&mut rng, 4) < 2).count();
        assert!((1850..2150).contains(&from_bin_0), "half the states, half the starts: {from_bin_0}");
    }

    #[test]
    fn a_checkpointed_state_restores_only_for_its_own_episode_and_bin_count() {
        let dir = tempfile::tempdir().unwrap();
        let mut b = balancer(1.0);
        b.failure = vec![0.1, 0.2, 0.3, 0.4];
        let at_20 = BalanceState { episodes: 20, failure: vec![0.9; 4] };
        let history = balance_history(vec![at_20.clone()], b.state(40));
        std::fs::write(dir.path().join(BALANCE_FILE), serde_json::to_vec(&history).unwrap()).unwrap();
        let mut fresh = balancer(1.0);
        assert!(!fresh.restore(dir.path(), 60), "another episode's rates");
        assert_eq!(fresh.failure(), &[0.5; 4]);
        assert!(fresh.restore(dir.path(), 20), "the one before is kept, for a kill before the checkpoint");
        assert_eq!(fresh.failure(), &[0.9; 4]);
        assert!(fresh.restore(dir.path(), 40));
        assert_eq!(fresh.failure(), &[0.1, 0.2, 0.3, 0.4]);
        let mut eight = StartBalancer::new(StartBalance { bins: 8, share: 1.0, rate: 0.5, weight: BalanceWeight::Failure, floor: 0.05 });
        assert!(!eight.restore(dir.path(), 40), "another bin count");
    }

    #[test]
    fn the_history_keeps_the_latest_older_state_and_the_new_one() {
        let at = |episodes| BalanceState { episodes, failure: vec![episodes as f64] };
        let kept: Vec<u64> = balance_history(vec![at(20), at(40)], at(60)).iter().map(|s| s.episodes).collect();
        assert_eq!(kept, [40, 60]);
        // A resume from 40 after a kill that left 60's rates: 60 is dropped, 40 kept.
        let kept: Vec<u64> = balance_history(vec![at(40), at(60)], at(60)).iter().map(|s| s.episodes).collect();
        assert_eq!(kept, [40, 60]);
        assert_eq!(balance_history(Vec::new(), at(20)).len(), 1);
    }

    #[test]
    fn bad_settings_are_named() {
        let ok = StartBalance { bins: 8, share: 0.5, rate: 0.05, weight: BalanceWeight::Frontier, floor: 0.05 };
        assert!(ok.validate().is_ok());
        assert!(StartBalance { bins: 1, ..ok }.validate().unwrap_err().contains("bins"));
        assert!(StartBalance { share: 1.5, ..ok }.validate().unwrap_err().contains("share"));
        assert!(StartBalance { rate: 0.0, ..ok }.validate().unwrap_err().contains("rate"));
        assert!(StartBalance { floor: -0.1, ..ok }.validate().unwrap_err().contains("floor"));
        assert!(StartBalance { floor: f64::NAN, ..ok }.validate().unwrap_err().contains("floor"));
    }
}
