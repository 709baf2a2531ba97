//! Adam optimiser (Kingma & Ba 2015) with preallocated moments.

/// Adam hyperparameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdamParams {
    /// Learning rate.
    pub lr: f64,
    /// First-moment decay β1.
    pub beta1: f64,
    /// Second-moment decay β2.
    pub beta2: f64,
    /// Denominator ε.
    pub eps: f64,
}

/// Adam state for one parameter vector: first and second moments and the step count.
#[derive(Debug, Clone, PartialEq)]
pub struct Adam {
    /// Hyperparameters.
    pub hp: AdamParams,
    /// First moment m.
    pub m: Vec<f32>,
    /// Second moment v.
    pub v: Vec<f32>,
    /// Steps taken so far.
    pub t: u64,
}

impl Adam {
    /// Zeroed state for `n` parameters.
    pub fn new(n: usize, hp: AdamParams) -> Self {
        Adam { hp, m: vec![0.0; n], v: vec![0.0; n], t: 0 }
    }

    /// One descent step `params ← params − lr·m̂/(√v̂ + ε)` (PyTorch's formulation).
    pub fn step(&mut self, params: &mut [f32], grads: &[f32]) {
        self.t += 1;
        let t = self.t as i32;
        let bc1 = 1.0 - self.hp.beta1.powi(t);
        let bc2_sqrt = (1.0 - self.hp.beta2.powi(t)).sqrt();
        let step = (self.hp.lr / bc1) as f32;
        let inv_bc2_sqrt = (1.0 / bc2_sqrt) as f32;
        let (b1, b2, eps) = (self.hp.beta1 as f32, self.hp.beta2 as f32, self.hp.eps as f32);
        let iter = params.iter_mut().zip(grads).zip(self.m.iter_mut().zip(self.v.iter_mut()));
        for ((p, &g), (m, v)) in iter {
            *m = b1 * *m + (1.0 - b1) * g;
            *v = b2 * *v + (1.0 - b2) * g * g;
            *p -= step * *m / (v.sqrt() * inv_bc2_sqrt + eps);
        }
    }
}
