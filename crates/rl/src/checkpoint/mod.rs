//! Full training checkpoints: one safetensors file holding every network, optimiser moment, log α and
//! RNG state, plus (optionally) the replay buffer as append-only segments beside it (`segments`: a
//! checkpoint writes only the transitions pushed since the previous one), and a human-readable JSON copy
//! of the metadata. The metadata inside the safetensors file is authoritative. Checkpoints of format 2,
//! with the whole buffer inside the file, still load.

pub(crate) mod io;
mod segments;

pub use segments::{Segment, SEGMENT_DIR};

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::config::SacConfig;
use crate::env::Env;
use crate::error::CheckpointError;
use crate::rng::{rng_from_state, rng_state, RNG_STATE_BYTES};
use crate::sac::UpdateStats;
use crate::trainer::{Counters, Trainer};
use io::{parse_json, read_file, write_atomic, TensorReader, TensorSet};

/// Format version written by this code (3: the replay buffer in segments).
pub const CHECKPOINT_FORMAT_VERSION: u32 = 3;
/// The oldest format still read: 2, the replay buffer inside the checkpoint file.
const OLDEST_FORMAT_READ: u32 = 2;
/// File name of the tensors inside a checkpoint directory.
pub const CHECKPOINT_FILE: &str = "checkpoint.safetensors";
/// File name of the human-readable metadata copy.
pub const CHECKPOINT_META_FILE: &str = "checkpoint.json";
/// safetensors metadata key holding [`CheckpointMeta`] as JSON.
const META_KEY: &str = "skillchain_checkpoint";

/// Replay-buffer bookkeeping stored with a checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BufferMeta {
    /// Valid transitions.
    pub len: usize,
    /// Ring write index.
    pub next: usize,
    /// Transitions pushed in all (format 3; absent in format 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pushed: Option<u64>,
    /// The segment files holding the buffer, oldest first (format 3); absent: the `buffer.*` tensors of
    /// the checkpoint file hold it (format 2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub segments: Option<Vec<Segment>>,
}

/// Metadata of a training checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckpointMeta {
    /// [`CHECKPOINT_FORMAT_VERSION`] at write time.
    pub format_version: u32,
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// Master seed of the run.
    pub seed: u64,
    /// Agent configuration.
    pub config: SacConfig,
    /// Step and episode counters.
    pub counters: Counters,
    /// Gradient updates done.
    pub updates: u64,
    /// Adam step counts: actor, critic 0, critic 1, log α (absent for fixed α).
    pub adam_steps: [u64; 3],
    /// Adam step count of log α, if automatic.
    pub alpha_adam_step: Option<u64>,
    /// Replay buffer contents, if included.
    pub buffer: Option<BufferMeta>,
    /// Whether the trainer had update statistics (stored bit-exactly in tensor `stats.trainer`, as
    /// JSON cannot hold non-finite losses; the agent's own are in `stats.agent`).
    pub has_last_update: bool,
    /// The agent was warm-started and holds the actor it started from (tensor `anchor`; absent in older
    /// checkpoints: false).
    #[serde(default)]
    pub has_anchor: bool,
}

/// Bytes of serialised [`UpdateStats`]: six f32 values and one flag byte.
const STATS_BYTES: usize = 6 * 4 + 1;

/// Bit-exact serialisation of update statistics (little-endian f32s, then the flag).
fn stats_bytes(s: &UpdateStats) -> [u8; STATS_BYTES] {
    let mut out = [0u8; STATS_BYTES];
    let values = [s.critic_loss, s.actor_loss, s.alpha_loss, s.alpha, s.q_mean, s.log_pi_mean];
    for (chunk, v) in out.chunks_exact_mut(4).zip(values) {
        chunk.copy_from_slice(&v.to_le_bytes());
    }
    out[STATS_BYTES - 1] = u8::from(s.actor_updated);
    out
}

/// Reads statistics written by [`stats_bytes`] from tensor `name`.
fn read_stats(r: &TensorReader<'_>, name: &str) -> Result<UpdateStats, CheckpointError> {
    let b = r.u8_array::<STATS_BYTES>(name)?;
    let f = |i: usize| f32::from_le_bytes([b[4 * i], b[4 * i + 1], b[4 * i + 2], b[4 * i + 3]]);
    Ok(UpdateStats {
        critic_loss: f(0),
        actor_loss: f(1),
        alpha_loss: f(2),
        alpha: f(3),
        q_mean: f(4),
        log_pi_mean: f(5),
        actor_updated: b[STATS_BYTES - 1] != 0,
    })
}

/// The five trainer/agent RNG streams and their tensor names.
const RNG_NAMES: [&str; 5] = ["rng.update", "rng.act", "rng.sample", "rng.reset", "rng.warmup"];

impl Trainer {
    /// Writes a full checkpoint into directory `dir` (created if needed). Must be called between
    /// episodes; with `include_buffer` the replay buffer is stored so [`Trainer::load_checkpoint`]
    /// continues the run bit for bit.
    ///
    /// The buffer goes into segment files under `dir/replay/`: only the transitions pushed since this
    /// trainer's previous checkpoint into `dir` are written (all of them the first time). The segments are
    /// written before the checkpoint file that lists them and unreferenced ones deleted after it, so a kill
    /// at any moment leaves a complete checkpoint (the previous or this one).
    pub fn save_checkpoint(&mut self, dir: &Path, include_buffer: bool) -> Result<PathBuf, CheckpointError> {
        if !self.at_episode_boundary() {
            return Err(CheckpointError::MidEpisode);
        }
        std::fs::create_dir_all(dir).map_err(io::io_err(dir))?;
        let path = dir.join(CHECKPOINT_FILE);
        let segments = if include_buffer {
            let have = self.saved_segments.as_ref().filter(|(d, _)| d == dir).map_or(&[][..], |(_, s)| s.as_slice());
            Some(segments::write_new(&self.buffer, dir, have)?)
        } else {
            None
        };
        let meta = self.checkpoint_meta(segments.clone());
        let meta_json = serde_json::to_string_pretty(&meta).map_err(|e| CheckpointError::Corrupt { path: path.clone(), reason: e.to_string() })?;
        let mut set = TensorSet::default();
        self.agent_tensors(&mut set);
        for (name, rng) in RNG_NAMES.iter().zip(self.rngs()) {
            // RNG states are small owned byte arrays.
            set.u8(*name, &rng_state(rng));
        }
        set.write_atomic(META_KEY, &meta_json, &path)?;
        write_atomic(&dir.join(CHECKPOINT_META_FILE), meta_json.as_bytes())?;
        let segments = segments.unwrap_or_default();
        segments::remove_unreferenced(dir, &segments);
        self.saved_segments = Some((dir.to_path_buf(), segments));
        Ok(path)
    }

    /// Loads a checkpoint written by [`Trainer::save_checkpoint`] from directory `dir`.
    pub fn load_checkpoint(dir: &Path) -> Result<Trainer, CheckpointError> {
        let path = dir.join(CHECKPOINT_FILE);
        let bytes = read_file(&path)?;
        let reader = TensorReader::parse(&bytes, &path, META_KEY)?;
        let meta: CheckpointMeta = parse_json(reader.meta(META_KEY, &path)?, &path)?;
        if !(OLDEST_FORMAT_READ..=CHECKPOINT_FORMAT_VERSION).contains(&meta.format_version) {
            return Err(CheckpointError::Version { found: meta.format_version, expected: CHECKPOINT_FORMAT_VERSION });
        }
        let mut t = Trainer::new(meta.obs_dim, meta.act_dim, &meta.config, meta.seed)?;
        t.restore_agent(&reader, &meta)?;
        let mut states = Vec::with_capacity(RNG_NAMES.len());
        for name in RNG_NAMES {
            states.push(rng_from_state(&reader.u8_array::<RNG_STATE_BYTES>(name)?));
        }
        let [update, act, sample, reset, warmup]: [_; 5] = states.try_into().expect("five RNG streams");
        (t.sac.update_rng, t.sac.act_rng, t.sample_rng, t.reset_rng, t.warmup_rng) = (update, act, sample, reset, warmup);
        match meta.buffer {
            Some(BufferMeta { segments: Some(segs), pushed: Some(pushed), .. }) => {
                segments::read_into(&mut t.buffer, dir, &segs, pushed)?;
                t.saved_segments = Some((dir.to_path_buf(), segs));
            }
            Some(b) => t.restore_buffer(&reader, b, &path)?,
            None => {}
        }
        t.counters = meta.counters;
        t.last_update = if meta.has_last_update { Some(read_stats(&reader, "stats.trainer")?) } else { None };
        Ok(t)
    }

    /// [`Trainer::load_checkpoint`] and a check that `env` has the checkpoint's dimensions.
    pub fn resume<E: Env>(dir: &Path, env: &E) -> Result<Trainer, CheckpointError> {
        let t = Trainer::load_checkpoint(dir)?;
        for (what, found, expected) in [("obs_dim", t.sac.obs_dim(), env.obs_dim()), ("act_dim", t.sac.act_dim(), env.action_dim())] {
            if found != expected {
                return Err(CheckpointError::EnvMismatch { what, found, expected });
            }
        }
        Ok(t)
    }

    /// Exact states of the five RNG streams (update, act, sample, reset, warm-up), for diagnostics
    /// and reproducibility checks.
    pub fn rng_states(&self) -> [[u8; RNG_STATE_BYTES]; 5] {
        self.rngs().map(rng_state)
    }

    fn rngs(&self) -> [&rand_chacha::ChaCha8Rng; 5] {
        [&self.sac.update_rng, &self.sac.act_rng, &self.sample_rng, &self.reset_rng, &self.warmup_rng]
    }

    fn checkpoint_meta(&self, segments: Option<Vec<Segment>>) -> CheckpointMeta {
        let s = &self.sac;
        CheckpointMeta {
            format_version: CHECKPOINT_FORMAT_VERSION,
            obs_dim: s.obs_dim(),
            act_dim: s.act_dim(),
            seed: self.seed,
            config: s.config().clone(),
            counters: self.counters,
            updates: s.updates,
            adam_steps: [s.actor.adam.t, s.critics[0].adam.t, s.critics[1].adam.t],
            alpha_adam_step: s.alpha_adam.as_ref().map(|a| a.t),
            buffer: segments.map(|segs| BufferMeta { len: self.buffer.len, next: self.buffer.next, pushed: Some(self.buffer.pushed), segments: Some(segs) }),
            has_last_update: self.last_update.is_some(),
            has_anchor: s.anchor.is_some(),
        }
    }

    /// Networks, Adam moments and log α of the agent.
    fn agent_tensors<'a>(&'a self, set: &mut TensorSet<'a>) {
        let s = &self.sac;
        let a_shape = s.actor.net.shape();
        set.net("actor", a_shape, &s.actor.net.params);
        set.net("adam_m.actor", a_shape, &s.actor.adam.m);
        set.net("adam_v.actor", a_shape, &s.actor.adam.v);
        for i in 0..2 {
            let c = &s.critics[i];
            set.net(&format!("critic{i}"), c.net.shape(), &c.net.params);
            set.net(&format!("target{i}"), c.net.shape(), &s.targets[i].params);
            set.net(&format!("adam_m.critic{i}"), c.net.shape(), &c.adam.m);
            set.net(&format!("adam_v.critic{i}"), c.net.shape(), &c.adam.v);
        }
        if let Some(anchor) = &s.anchor {
            set.net("anchor", a_shape, &anchor.params);
        }
        set.f32("log_alpha", vec![1], std::slice::from_ref(&s.log_alpha));
        set.u8("stats.agent", &stats_bytes(&s.last_stats));
        if let Some(stats) = &self.last_update {
            set.u8("stats.trainer", &stats_bytes(stats));
        }
        if let Some(a) = &s.alpha_adam {
            set.f32("adam_m.log_alpha", vec![1], &a.m);
            set.f32("adam_v.log_alpha", vec![1], &a.v);
        }
    }

    /// Restores what [`Trainer::agent_tensors`] wrote.
    fn restore_agent(&mut self, r: &TensorReader<'_>, meta: &CheckpointMeta) -> Result<(), CheckpointError> {
        let s = &mut self.sac;
        let a_shape = s.actor.net.shape().clone();
        r.net_into("actor", &a_shape, &mut s.actor.net.params)?;
        r.net_into("adam_m.actor", &a_shape, &mut s.actor.adam.m)?;
        r.net_into("adam_v.actor", &a_shape, &mut s.actor.adam.v)?;
        s.actor.adam.t = meta.adam_steps[0];
        if meta.has_anchor {
            let mut anchor = s.actor.net.clone();
            r.net_into("anchor", &a_shape, &mut anchor.params)?;
            s.anchor = Some(anchor);
        }
        for i in 0..2 {
            let c = &mut s.critics[i];
            let shape = c.net.shape().clone();
            r.net_into(&format!("critic{i}"), &shape, &mut c.net.params)?;
            r.net_into(&format!("target{i}"), &shape, &mut s.targets[i].params)?;
            r.net_into(&format!("adam_m.critic{i}"), &shape, &mut c.adam.m)?;
            r.net_into(&format!("adam_v.critic{i}"), &shape, &mut c.adam.v)?;
            c.adam.t = meta.adam_steps[1 + i];
        }
        let mut la = [0.0f32];
        r.f32_into("log_alpha", &[1], &mut la)?;
        s.log_alpha = la[0];
        if let Some(a) = s.alpha_adam.as_mut() {
            r.f32_into("adam_m.log_alpha", &[1], &mut a.m)?;
            r.f32_into("adam_v.log_alpha", &[1], &mut a.v)?;
            a.t = meta.alpha_adam_step.unwrap_or(0);
        }
        s.updates = meta.updates;
        s.last_stats = read_stats(r, "stats.agent")?;
        Ok(())
    }

    /// Restores a format-2 buffer: the filled part of the ring as `buffer.*` tensors of the checkpoint file.
    fn restore_buffer(&mut self, r: &TensorReader<'_>, meta: BufferMeta, path: &Path) -> Result<(), CheckpointError> {
        let b = &mut self.buffer;
        if meta.len > b.capacity() || meta.next >= b.capacity() {
            let reason = format!("buffer len {} / index {} exceed capacity {}", meta.len, meta.next, b.capacity());
            return Err(CheckpointError::Corrupt { path: path.to_path_buf(), reason });
        }
        let (n, o, a) = (meta.len, b.obs_dim(), b.act_dim());
        r.f32_into("buffer.obs", &[n, o], &mut b.obs[..n * o])?;
        r.f32_into("buffer.action", &[n, a], &mut b.action[..n * a])?;
        r.f32_into("buffer.reward", &[n], &mut b.reward[..n])?;
        r.f32_into("buffer.next_obs", &[n, o], &mut b.next_obs[..n * o])?;
        r.f32_into("buffer.terminated", &[n], &mut b.terminated[..n])?;
        (b.len, b.next) = (meta.len, meta.next);
        // Push indices consistent with the ring (slot `g % capacity` holds push `g`) for later segments.
        b.pushed = if meta.len < b.capacity() { meta.len as u64 } else { (b.capacity() + meta.next) as u64 };
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn update_stats_round_trip_bit_exactly_even_when_not_finite() {
        let stats = UpdateStats { critic_loss: f32::NAN, actor_loss: f32::INFINITY, alpha_loss: -0.0, alpha: 0.3, q_mean: -1e-30, log_pi_mean: 2.5, actor_updated: true };
        let mut set = TensorSet::default();
        set.u8("stats.agent", &stats_bytes(&stats));
        let dir = tempfile::tempdir().expect("tempdir");
        let path = dir.path().join("s.safetensors");
        set.write_atomic("test", "{}", &path).expect("write");
        let bytes = read_file(&path).expect("read");
        let back = read_stats(&TensorReader::parse(&bytes, &path, "test").expect("parse"), "stats.agent").expect("stats");
        assert_eq!(stats_bytes(&back), stats_bytes(&stats));
    }
}
