//! Uniform experience replay with preallocated flat storage and a reusable [`Batch`].

use rand::Rng;

/// A minibatch of transitions, row-major, reused across samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Batch {
    /// Rows in the batch.
    pub size: usize,
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// Observations (`size × obs_dim`).
    pub obs: Vec<f32>,
    /// Actions (`size × act_dim`).
    pub action: Vec<f32>,
    /// Rewards (`size`).
    pub reward: Vec<f32>,
    /// Next observations (`size × obs_dim`).
    pub next_obs: Vec<f32>,
    /// 1.0 where the transition ended in a true terminal state, else 0.0 (`size`).
    pub terminated: Vec<f32>,
}

impl Batch {
    /// A zeroed batch of `size` rows.
    pub fn new(size: usize, obs_dim: usize, act_dim: usize) -> Self {
        Batch {
            size,
            obs_dim,
            act_dim,
            obs: vec![0.0; size * obs_dim],
            action: vec![0.0; size * act_dim],
            reward: vec![0.0; size],
            next_obs: vec![0.0; size * obs_dim],
            terminated: vec![0.0; size],
        }
    }
}

/// A ring buffer of transitions; once full, the oldest entries are overwritten.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayBuffer {
    obs_dim: usize,
    act_dim: usize,
    capacity: usize,
    /// Number of valid transitions (≤ capacity).
    pub(crate) len: usize,
    /// Index the next push writes to.
    pub(crate) next: usize,
    /// Transitions pushed since creation (the push index of the next one); slot `g % capacity` holds push `g`.
    pub(crate) pushed: u64,
    pub(crate) obs: Vec<f32>,
    pub(crate) action: Vec<f32>,
    pub(crate) reward: Vec<f32>,
    pub(crate) next_obs: Vec<f32>,
    pub(crate) terminated: Vec<f32>,
}

impl ReplayBuffer {
    /// Preallocates storage for `capacity` transitions.
    ///
    /// # Panics
    /// If `capacity` is 0.
    pub fn new(obs_dim: usize, act_dim: usize, capacity: usize) -> Self {
        assert!(capacity > 0, "replay buffer capacity must be > 0");
        ReplayBuffer {
            obs_dim,
            act_dim,
            capacity,
            len: 0,
            next: 0,
            pushed: 0,
            obs: vec![0.0; capacity * obs_dim],
            action: vec![0.0; capacity * act_dim],
            reward: vec![0.0; capacity],
            next_obs: vec![0.0; capacity * obs_dim],
            terminated: vec![0.0; capacity],
        }
    }

    /// Stores one transition, overwriting the oldest when full. `terminated` is a true MDP end;
    /// for a truncated episode pass `false` and the real final observation as `next_obs`.
    ///
    /// # Panics
    /// If a slice length differs from the buffer's dimensions.
    pub fn push(&mut self, obs: &[f32], action: &[f32], reward: f32, next_obs: &[f32], terminated: bool) {
        assert_eq!(obs.len(), self.obs_dim, "obs length");
        assert_eq!(action.len(), self.act_dim, "action length");
        assert_eq!(next_obs.len(), self.obs_dim, "next_obs length");
        let (i, o, a) = (self.next, self.obs_dim, self.act_dim);
        self.obs[i * o..(i + 1) * o].copy_from_slice(obs);
        self.action[i * a..(i + 1) * a].copy_from_slice(action);
        self.reward[i] = reward;
        self.next_obs[i * o..(i + 1) * o].copy_from_slice(next_obs);
        self.terminated[i] = if terminated { 1.0 } else { 0.0 };
        self.next = (i + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
        self.pushed += 1;
    }

    /// Fills `batch` with `batch.size` transitions drawn uniformly with replacement.
    ///
    /// # Panics
    /// If the buffer is empty or the batch dimensions differ from the buffer's.
    pub fn sample_into<R: Rng>(&self, rng: &mut R, batch: &mut Batch) {
        assert!(self.len > 0, "cannot sample from an empty replay buffer");
        assert_eq!((batch.obs_dim, batch.act_dim), (self.obs_dim, self.act_dim), "batch dimensions");
        let (o, a) = (self.obs_dim, self.act_dim);
        for row in 0..batch.size {
            let i = rng.gen_range(0..self.len);
            batch.obs[row * o..(row + 1) * o].copy_from_slice(&self.obs[i * o..(i + 1) * o]);
            batch.action[row * a..(row + 1) * a].copy_from_slice(&self.action[i * a..(i + 1) * a]);
            batch.reward[row] = self.reward[i];
            batch.next_obs[row * o..(row + 1) * o].copy_from_slice(&self.next_obs[i * o..(i + 1) * o]);
            batch.terminated[row] = self.terminated[i];
        }
    }

    /// Number of stored transitions.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether no transition is stored.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Maximum number of transitions.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action width.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, Stream};

    /// Pushes transition `i` whose every field encodes `i`.
    fn push_marked(buf: &mut ReplayBuffer, i: usize) {
        let v = i as f32;
        buf.push(&[v, v], &[-v], v, &[v + 0.5, v + 0.5], i & 1 == 0);
    }

    #[test]
    fn ring_wraps_and_overwrites_oldest() {
        let mut buf = ReplayBuffer::new(2, 1, 3);
        for i in 0..5 {
            push_marked(&mut buf, i);
        }
        assert_eq!(buf.len(), 3);
        assert_eq!(buf.next, 2);
        // Slots hold transitions 3, 4, 2.
        assert_eq!(buf.reward, vec![3.0, 4.0, 2.0]);
        assert_eq!(buf.obs, vec![3.0, 3.0, 4.0, 4.0, 2.0, 2.0]);
        assert_eq!(buf.terminated, vec![0.0, 1.0, 1.0]);
    }

    #[test]
    fn sampling_stays_within_filled_part_and_rows_are_consistent() {
        let mut buf = ReplayBuffer::new(2, 1, 100);
        for i in 0..10 {
            push_marked(&mut buf, i);
        }
        let mut rng = stream(1, Stream::Sample);
        let mut batch = Batch::new(64, 2, 1);
        let mut seen = [false; 10];
        for _ in 0..10 {
            buf.sample_into(&mut rng, &mut batch);
            for r in 0..batch.size {
                let v = batch.reward[r];
                assert!((0.0..10.0).contains(&v), "sampled an unfilled slot: {v}");
                assert_eq!(batch.obs[2 * r], v);
                assert_eq!(batch.action[r], -v);
                assert_eq!(batch.next_obs[2 * r + 1], v + 0.5);
                assert_eq!(batch.terminated[r], if v as usize & 1 == 0 { 1.0 } else { 0.0 });
                seen[v as usize] = true;
            }
        }
        assert!(seen.iter().all(|&s| s), "uniform sampling should reach every stored transition");
    }

    #[test]
    fn same_rng_state_gives_same_batch() {
        let mut buf = ReplayBuffer::new(2, 1, 50);
        for i in 0..50 {
            push_marked(&mut buf, i);
        }
        let (mut a, mut b) = (Batch::new(8, 2, 1), Batch::new(8, 2, 1));
        buf.sample_into(&mut stream(4, Stream::Sample), &mut a);
        buf.sample_into(&mut stream(4, Stream::Sample), &mut b);
        assert_eq!(a, b);
        buf.sample_into(&mut stream(5, Stream::Sample), &mut b);
        assert_ne!(a, b);
    }
}
