//! Deterministic random streams derived from one master seed, and their exact save/restore.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Independent ChaCha8 streams of one master seed; each purpose has its own stream number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// Network weight initialisation.
    Init = 0,
    /// Reparameterisation noise inside gradient updates.
    Update = 1,
    /// Exploration noise of `Sac::act`.
    Act = 2,
    /// Replay-buffer index sampling.
    Sample = 3,
    /// Environment reset seeds.
    Reset = 4,
    /// Uniform random warm-up actions.
    Warmup = 5,
}

/// The generator for `stream` of `seed`.
pub fn stream(seed: u64, stream: Stream) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream as u64);
    rng
}

/// Bytes in a serialised generator state: 32 seed + 8 stream + 16 word position.
pub const RNG_STATE_BYTES: usize = 56;

/// Serialises the exact state of a generator (seed, stream, word position, little-endian).
pub fn rng_state(rng: &ChaCha8Rng) -> [u8; RNG_STATE_BYTES] {
    let mut out = [0u8; RNG_STATE_BYTES];
    out[..32].copy_from_slice(&rng.get_seed());
    out[32..40].copy_from_slice(&rng.get_stream().to_le_bytes());
    out[40..].copy_from_slice(&rng.get_word_pos().to_le_bytes());
    out
}

/// Rebuilds a generator from [`rng_state`]'s bytes.
pub fn rng_from_state(bytes: &[u8; RNG_STATE_BYTES]) -> ChaCha8Rng {
    let mut seed = [0u8; 32];
    seed.copy_from_slice(&bytes[..32]);
    let mut stream = [0u8; 8];
    stream.copy_from_slice(&bytes[32..40]);
    let mut pos = [0u8; 16];
    pos.copy_from_slice(&bytes[40..]);
    let mut rng = ChaCha8Rng::from_seed(seed);
    rng.set_stream(u64::from_le_bytes(stream));
    rng.set_word_pos(u128::from_le_bytes(pos));
    rng
}
