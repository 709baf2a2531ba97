//! Tanh-squashed diagonal Gaussian policy head: sampling, log-probability and its backward pass.
//!
//! The actor network outputs `2·act_dim` values per row: the mean μ (first `act_dim`) and a raw
//! log-std `r`. The log-std is squashed smoothly into `[log_std_min, log_std_max]` with CleanRL's
//! rescaled tanh, `log σ = min + ½(max − min)(tanh r + 1)`, which keeps gradients flowing at the bounds
//! (unlike a hard clamp). A sample is `u = μ + σ·ε`, `a = tanh u`, with
//! `log π(a|s) = Σ_j [log N(u_j; μ_j, σ_j) − log(1 − tanh²u_j)]` and the stable form
//! `log(1 − tanh²u) = 2(log 2 − u − softplus(−2u))`.

/// ½·ln(2π).
const HALF_LN_2PI: f32 = 0.918_938_5;

/// Beyond this |x|, ln(1 + e^(−|x|)) < 1e-13 and softplus(x) is taken as max(x, 0). Besides being exact
/// to f32 precision, this avoids libm's slow underflow path for very negative exponents.
const SOFTPLUS_LINEAR_CUTOFF: f32 = 30.0;

/// softplus(x) = ln(1 + eˣ), computed without overflow.
pub fn softplus(x: f32) -> f32 {
    if x.abs() > SOFTPLUS_LINEAR_CUTOFF {
        x.max(0.0)
    } else {
        x.max(0.0) + (-x.abs()).exp().ln_1p()
    }
}

/// log(1 − tanh²u) in the numerically stable form 2(log 2 − u − softplus(−2u)).
pub fn log_one_minus_tanh_sq(u: f32) -> f32 {
    2.0 * (std::f32::consts::LN_2 - u - softplus(-2.0 * u))
}

/// Bounds of the squashed log standard deviation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LogStdBounds {
    /// Lower bound.
    pub min: f32,
    /// Upper bound.
    pub max: f32,
}

impl LogStdBounds {
    /// Maps a raw network output to log σ ∈ [min, max].
    pub fn squash(&self, raw: f32) -> f32 {
        self.min + 0.5 * (self.max - self.min) * (raw.tanh() + 1.0)
    }

    /// d log σ / d raw.
    fn d_squash(&self, raw: f32) -> f32 {
        let t = raw.tanh();
        0.5 * (self.max - self.min) * (1.0 - t * t)
    }
}

/// Log-probability of one squashed sample dimension given its noise ε, log σ and pre-squash u.
pub fn log_prob_term(eps: f32, log_std: f32, u: f32) -> f32 {
    -0.5 * eps * eps - log_std - HALF_LN_2PI - log_one_minus_tanh_sq(u)
}

/// Per-row samples of the squashed Gaussian, preallocated for a fixed batch.
#[derive(Debug, Clone)]
pub struct PolicySample {
    act_dim: usize,
    /// Standard-normal noise ε (`batch × act_dim`); filled by the caller before [`PolicySample::compute`].
    pub eps: Vec<f32>,
    /// σ (`batch × act_dim`).
    pub std: Vec<f32>,
    /// Squashed actions a = tanh(u) (`batch × act_dim`).
    pub action: Vec<f32>,
    /// log π(a|s) per row (`batch`).
    pub log_prob: Vec<f32>,
}

impl PolicySample {
    /// Buffers for `batch` rows of `act_dim` actions.
    pub fn new(batch: usize, act_dim: usize) -> Self {
        let n = batch * act_dim;
        PolicySample { act_dim, eps: vec![0.0; n], std: vec![0.0; n], action: vec![0.0; n], log_prob: vec![0.0; batch] }
    }

    /// Computes actions and log-probabilities from the actor's head output (`batch × 2·act_dim`)
    /// and the noise already in `self.eps`.
    pub fn compute(&mut self, head: &[f32], bounds: LogStdBounds) {
        let k = self.act_dim;
        for (row, h) in head.chunks_exact(2 * k).enumerate() {
            let mut lp = 0.0f32;
            for j in 0..k {
                let idx = row * k + j;
                let log_std = bounds.squash(h[k + j]);
                let std = log_std.exp();
                let eps = self.eps[idx];
                let u = h[j] + std * eps;
                self.std[idx] = std;
                self.action[idx] = u.tanh();
                lp += log_prob_term(eps, log_std, u);
            }
            self.log_prob[row] = lp;
        }
    }

    /// Backward pass: given ∂L/∂a (`batch × act_dim`) and ∂L/∂log π per row, writes ∂L/∂head
    /// (`batch × 2·act_dim`) through the reparameterisation u = μ + σε and the tanh squash.
    /// Uses d log π/du = 2·tanh(u), d log π/d log σ = −1 (ε held fixed).
    pub fn backward(&self, head: &[f32], d_action: &[f32], d_log_prob: &[f32], bounds: LogStdBounds, d_head: &mut [f32]) {
        let k = self.act_dim;
        let rows = head.chunks_exact(2 * k).zip(d_head.chunks_exact_mut(2 * k));
        for (row, (h, dh)) in rows.enumerate() {
            let dlp = d_log_prob[row];
            for j in 0..k {
                let idx = row * k + j;
                let a = self.action[idx];
                let d_u = d_action[idx] * (1.0 - a * a) + dlp * 2.0 * a;
                dh[j] = d_u;
                let d_log_std = d_u * self.std[idx] * self.eps[idx] - dlp;
                dh[k + j] = d_log_std * bounds.d_squash(h[k + j]);
            }
        }
    }
}
