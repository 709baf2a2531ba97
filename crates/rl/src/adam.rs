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
        let step = self.begin_step();
        step.apply(params, grads, &mut self.m, &mut self.v);
    }

    /// Advances the step count and returns the step's scalars, to apply to the parameters in one piece
    /// ([`Adam::step`]) or range by range on several threads (the same bits either way).
    pub fn begin_step(&mut self) -> AdamStep {
        self.t += 1;
        let t = self.t as i32;
        let bc1 = 1.0 - self.hp.beta1.powi(t);
        let bc2_sqrt = (1.0 - self.hp.beta2.powi(t)).sqrt();
        AdamStep {
            step: (self.hp.lr / bc1) as f32,
            inv_bc2_sqrt: (1.0 / bc2_sqrt) as f32,
            b1: self.hp.beta1 as f32,
            b2: self.hp.beta2 as f32,
            eps: self.hp.eps as f32,
        }
    }
}

/// The scalars of one Adam step (bias corrections at its step count).
#[derive(Debug, Clone, Copy)]
pub struct AdamStep {
    step: f32,
    inv_bc2_sqrt: f32,
    b1: f32,
    b2: f32,
    eps: f32,
}

impl AdamStep {
    /// Applies the step to `params` with their `grads` and moments `m`, `v` (equal lengths): the whole
    /// vector or any range of it.
    pub fn apply(self, params: &mut [f32], grads: &[f32], m: &mut [f32], v: &mut [f32]) {
        let AdamStep { step, inv_bc2_sqrt, b1, b2, eps } = self;
        for ((p, &g), (m, v)) in params.iter_mut().zip(grads).zip(m.iter_mut().zip(v.iter_mut())) {
            *m = b1 * *m + (1.0 - b1) * g;
            *v = b2 * *v + (1.0 - b2) * g * g;
            *p -= step * *m / (v.sqrt() * inv_bc2_sqrt + eps);
        }
    }
}
