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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil::check_gradient;

    /// Independent f64 reference: log N(u; μ, σ) − log(1 − tanh²u), using
    /// 1 − tanh²u = sech²u = 4 / (eᵘ + e⁻ᵘ)², which stays exact for large |u|.
    fn reference_log_prob(mu: f64, log_std: f64, u: f64) -> f64 {
        let std = log_std.exp();
        let z = (u - mu) / std;
        let log_normal = -0.5 * z * z - log_std - 0.5 * (2.0 * std::f64::consts::PI).ln();
        let log_sech2 = 4.0f64.ln() - 2.0 * (u.exp() + (-u).exp()).ln();
        log_normal - log_sech2
    }

    #[test]
    fn log_prob_matches_f64_reference_including_large_u() {
        let bounds = LogStdBounds { min: -5.0, max: 2.0 };
        // (μ, raw log-std, ε) chosen so that u spans small and large magnitudes.
        let cases = [(0.0f32, 0.0f32, 0.0f32), (0.3, -1.0, 0.7), (-2.0, 0.5, -1.5), (6.0, 1.0, 2.0), (-12.0, -0.2, -3.0), (25.0, 2.0, 1.0), (-40.0, -3.0, 0.1)];
        for (mu, raw, eps) in cases {
            let mut s = PolicySample::new(1, 1);
            s.eps[0] = eps;
            s.compute(&[mu, raw], bounds);
            let log_std = bounds.squash(raw);
            let u = mu + log_std.exp() * eps;
            let want = reference_log_prob(f64::from(mu), f64::from(log_std), f64::from(u));
            let got = f64::from(s.log_prob[0]);
            assert!((got - want).abs() <= 1e-4 * want.abs().max(1.0), "u = {u}: got {got}, want {want}");
            assert!((f64::from(s.action[0]) - f64::from(u).tanh()).abs() < 1e-6);
        }
    }

    #[test]
    fn log_std_squash_respects_bounds() {
        let b = LogStdBounds { min: -5.0, max: 2.0 };
        assert!((b.squash(-100.0) - -5.0).abs() < 1e-6);
        assert!((b.squash(100.0) - 2.0).abs() < 1e-6);
        assert!((b.squash(0.0) - -1.5).abs() < 1e-6);
    }

    #[test]
    fn head_backward_matches_finite_differences() {
        let bounds = LogStdBounds { min: -5.0, max: 2.0 };
        let (rows, k) = (3, 2);
        let head: Vec<f32> = (0..rows * 2 * k).map(|i| (i as f32 * 0.77).sin() * 1.5).collect();
        let d_action: Vec<f32> = (0..rows * k).map(|i| (i as f32 * 1.3).cos()).collect();
        let d_log_prob = [0.4f32, -0.7, 1.1];
        let mut s = PolicySample::new(rows, k);
        s.eps.iter_mut().enumerate().for_each(|(i, e)| *e = (i as f32 * 2.1).sin());
        s.compute(&head, bounds);
        let mut d_head = vec![0.0; head.len()];
        s.backward(&head, &d_action, &d_log_prob, bounds, &mut d_head);
        let mut h = head.clone();
        let mut probe = s.clone();
        check_gradient("head", &d_head, |i, d| {
            h[i] += d;
            probe.compute(&h, bounds);
            h[i] -= d;
            let da: f32 = probe.action.iter().zip(&d_action).map(|(a, g)| a * g).sum();
            da + probe.log_prob.iter().zip(&d_log_prob).map(|(l, g)| l * g).sum::<f32>()
        });
    }
}
