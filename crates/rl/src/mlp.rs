//! A purpose-built multilayer perceptron with hand-written forward and backward passes.
//!
//! Layout: parameters live in one flat `Vec<f32>`; layer `l` stores its weight as a row-major
//! `fan_in × fan_out` matrix followed by its bias (`fan_out`). Batches are row-major
//! `batch × features`. Hidden layers use ReLU, the last layer is linear. Every buffer the passes need
//! lives in an [`MlpCache`] allocated once, so forward and backward allocate nothing.

use rand::Rng;

use crate::linalg::{gemm, View};

/// Layer widths of an MLP: `[input, hidden..., output]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct MlpShape {
    dims: Vec<usize>,
}

impl MlpShape {
    /// Shape with the given input width, hidden widths and output width.
    pub fn new(input: usize, hidden: &[usize], output: usize) -> Self {
        let mut dims = Vec::with_capacity(hidden.len() + 2);
        dims.push(input);
        dims.extend_from_slice(hidden);
        dims.push(output);
        MlpShape { dims }
    }

    /// Widths `[input, hidden..., output]`.
    pub fn dims(&self) -> &[usize] {
        &self.dims
    }

    /// Number of affine layers.
    pub fn n_layers(&self) -> usize {
        self.dims.len() - 1
    }

    /// Input width.
    pub fn input(&self) -> usize {
        self.dims[0]
    }

    /// Output width.
    pub fn output(&self) -> usize {
        self.dims[self.dims.len() - 1]
    }

    /// Offset of layer `l`'s weight in the flat parameter vector.
    fn offset(&self, l: usize) -> usize {
        self.dims.windows(2).take(l).map(|w| w[0] * w[1] + w[1]).sum()
    }

    /// Range of layer `l`'s weight (`fan_in × fan_out`, row-major) in the flat parameter vector.
    pub fn weight_range(&self, l: usize) -> std::ops::Range<usize> {
        let start = self.offset(l);
        start..start + self.dims[l] * self.dims[l + 1]
    }

    /// Range of layer `l`'s bias in the flat parameter vector.
    pub fn bias_range(&self, l: usize) -> std::ops::Range<usize> {
        let start = self.weight_range(l).end;
        start..start + self.dims[l + 1]
    }

    /// Total number of parameters.
    pub fn n_params(&self) -> usize {
        self.offset(self.n_layers())
    }

    /// FLOPs of one forward pass over `batch` rows (2·m·n·k per GEMM).
    pub fn forward_flops(&self, batch: usize) -> f64 {
        self.dims.windows(2).map(|w| 2.0 * (batch * w[0] * w[1]) as f64).sum()
    }
}

/// Preallocated activations and gradient buffers for up to `capacity` rows; the passes use the first
/// `rows` rows (equal to the capacity unless changed with [`MlpCache::set_rows`]).
#[derive(Debug, Clone)]
pub struct MlpCache {
    rows: usize,
    capacity: usize,
    /// `outs[l]`: output of layer `l` after its activation (`rows × dims[l+1]`).
    pub(crate) outs: Vec<Vec<f32>>,
    /// `dz[l]`: loss gradient w.r.t. layer `l`'s pre-activation.
    dz: Vec<Vec<f32>>,
}

impl MlpCache {
    /// Buffers for `shape` holding `batch` rows.
    pub fn new(shape: &MlpShape, batch: usize) -> Self {
        let outs: Vec<Vec<f32>> = shape.dims[1..].iter().map(|&d| vec![0.0; batch * d]).collect();
        MlpCache { rows: batch, capacity: batch, dz: outs.clone(), outs }
    }

    /// Rows the passes currently use.
    pub fn batch(&self) -> usize {
        self.rows
    }

    /// Uses only the first `rows` rows from now on.
    ///
    /// # Panics
    /// If `rows` exceeds the capacity.
    pub fn set_rows(&mut self, rows: usize) {
        assert!(rows <= self.capacity, "{rows} rows exceed the cache capacity {}", self.capacity);
        self.rows = rows;
    }

    /// Width of layer `l`'s output.
    fn width(&self, l: usize) -> usize {
        self.outs[l].len() / self.capacity.max(1)
    }

    /// Copies the activations of rows `idx` of `src` (same shape) into rows `0..idx.len()` of `self`
    /// and uses that many rows, so a backward pass can run on a subset of a batch.
    pub fn gather_rows(&mut self, src: &MlpCache, idx: &[usize]) {
        self.set_rows(idx.len());
        for l in 0..self.outs.len() {
            let w = self.width(l);
            for (j, &i) in idx.iter().enumerate() {
                self.outs[l][j * w..(j + 1) * w].copy_from_slice(&src.outs[l][i * w..(i + 1) * w]);
            }
        }
    }

    /// The network output of the last forward pass (`rows × output`).
    pub fn output(&self) -> &[f32] {
        let l = self.outs.len() - 1;
        &self.outs[l][..self.rows * self.width(l)]
    }

    /// The last output together with the ∂loss/∂output buffer (for heads that need both).
    pub fn output_and_d_output(&mut self) -> (&[f32], &mut [f32]) {
        let l = self.outs.len() - 1;
        let n = self.rows * self.width(l);
        (&self.outs[l][..n], &mut self.dz[l][..n])
    }

    /// Where the caller writes ∂loss/∂output before calling [`Mlp::backward`].
    pub fn d_output_mut(&mut self) -> &mut [f32] {
        self.output_and_d_output().1
    }
}

/// Adds the bias to every row and optionally applies ReLU in place (fused, branch-free).
fn bias_act(out: &mut [f32], bias: &[f32], relu: bool) {
    for row in out.chunks_exact_mut(bias.len()) {
        if relu {
            for (z, &b) in row.iter_mut().zip(bias) {
                *z = (*z + b).max(0.0);
            }
        } else {
            for (z, &b) in row.iter_mut().zip(bias) {
                *z += b;
            }
        }
    }
}

/// Sums the rows of a `batch × width` matrix into `dst`.
fn column_sums(dst: &mut [f32], src: &[f32]) {
    dst.fill(0.0);
    for row in src.chunks_exact(dst.len()) {
        for (d, &s) in dst.iter_mut().zip(row) {
            *d += s;
        }
    }
}

/// Zeroes gradient entries where the ReLU output was not positive (branch-free select).
fn relu_mask(grad: &mut [f32], out: &[f32]) {
    for (g, &o) in grad.iter_mut().zip(out) {
        let keep = if o > 0.0 { u32::MAX } else { 0 };
        *g = f32::from_bits(g.to_bits() & keep);
    }
}

/// An MLP: a shape plus its flat parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Mlp {
    shape: MlpShape,
    /// Flat parameters (see the module docs for the layout).
    pub params: Vec<f32>,
}

impl Mlp {
    /// PyTorch-`Linear`-style initialisation: weights and biases ~ U(±1/√fan_in).
    pub fn new<R: Rng>(shape: MlpShape, rng: &mut R) -> Self {
        let mut params = vec![0.0f32; shape.n_params()];
        for l in 0..shape.n_layers() {
            let bound = 1.0 / (shape.dims[l] as f32).sqrt();
            let range = shape.weight_range(l).start..shape.bias_range(l).end;
            for p in &mut params[range] {
                *p = rng.gen_range(-bound..bound);
            }
        }
        Mlp { shape, params }
    }

    /// An MLP with the given parameters; `None` if their count does not fit the shape.
    pub fn from_params(shape: MlpShape, params: Vec<f32>) -> Option<Self> {
        (params.len() == shape.n_params()).then_some(Mlp { shape, params })
    }

    /// The layer widths.
    pub fn shape(&self) -> &MlpShape {
        &self.shape
    }

    /// Forward pass of `cache.batch()` rows of `x` (`batch × input`); the result is `cache.output()`.
    pub fn forward(&self, x: &[f32], cache: &mut MlpCache) {
        let (b, last) = (cache.rows, self.shape.n_layers() - 1);
        for l in 0..=last {
            let (fan_in, fan_out) = (self.shape.dims[l], self.shape.dims[l + 1]);
            let (before, rest) = cache.outs.split_at_mut(l);
            let input = if l == 0 { x } else { &before[l - 1][..b * fan_in] };
            let out = &mut rest[0][..b * fan_out];
            let w = View::new(&self.params[self.shape.weight_range(l)], fan_in, fan_out);
            gemm(out, View::new(input, b, fan_in), w);
            bias_act(out, &self.params[self.shape.bias_range(l)], l < last);
        }
    }

    /// Backward pass after [`Mlp::forward`] on the same `x`, with ∂loss/∂output already written to
    /// [`MlpCache::d_output_mut`]. Writes parameter gradients into `grads` if given (overwriting), and
    /// ∂loss/∂x for input columns `col0..input` into `d_in` (`batch × (input − col0)`) if given.
    pub fn backward(&self, x: &[f32], cache: &mut MlpCache, mut grads: Option<&mut [f32]>, mut d_in: Option<(&mut [f32], usize)>) {
        let b = cache.rows;
        for l in (0..self.shape.n_layers()).rev() {
            let (fan_in, fan_out) = (self.shape.dims[l], self.shape.dims[l + 1]);
            let (dz_before, dz_rest) = cache.dz.split_at_mut(l);
            let dz_l = &dz_rest[0][..b * fan_out];
            let dz = View::new(dz_l, b, fan_out);
            let input = if l == 0 { &x[..b * fan_in] } else { &cache.outs[l - 1][..b * fan_in] };
            if let Some(g) = grads.as_deref_mut() {
                gemm(&mut g[self.shape.weight_range(l)], View::new(input, b, fan_in).t(), dz);
                column_sums(&mut g[self.shape.bias_range(l)], dz_l);
            }
            let weights = &self.params[self.shape.weight_range(l)];
            if l > 0 {
                let d_prev = &mut dz_before[l - 1][..b * fan_in];
                gemm(d_prev, dz, View::new(weights, fan_in, fan_out).t());
                relu_mask(d_prev, input);
            } else if let Some((d_in, col0)) = d_in.take() {
                let w_part = View::rows(weights, fan_out, col0, fan_in - col0);
                gemm(d_in, dz, w_part.t());
            }
        }
    }

    /// Polyak averaging toward `source`: θ ← τ·θ_source + (1 − τ)·θ.
    pub fn polyak_from(&mut self, source: &Mlp, tau: f32) {
        polyak(&mut self.params, &source.params, tau);
    }
}

/// Polyak averaging of a parameter range: θ ← τ·θ_source + (1 − τ)·θ.
pub(crate) fn polyak(target: &mut [f32], source: &[f32], tau: f32) {
    for (t, &s) in target.iter_mut().zip(source) {
        *t = tau * s + (1.0 - tau) * *t;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::{stream, Stream};
    use crate::testutil::check_gradient;

    /// Loss Σ c ⊙ output with fixed random coefficients.
    fn loss(net: &Mlp, x: &[f32], cache: &mut MlpCache, coef: &[f32]) -> f32 {
        net.forward(x, cache);
        cache.output().iter().zip(coef).map(|(o, c)| o * c).sum()
    }

    #[test]
    fn forward_matches_hand_computation() {
        let shape = MlpShape::new(2, &[2], 1);
        // layer0 W = [[1, -1], [2, 0.5]], b = [0.5, -3]; layer1 W = [[2], [1]], b = [0.25]
        let params = vec![1.0, -1.0, 2.0, 0.5, 0.5, -3.0, 2.0, 1.0, 0.25];
        let net = Mlp::from_params(shape.clone(), params).expect("9 params");
        let mut cache = MlpCache::new(&shape, 1);
        net.forward(&[1.0, 2.0], &mut cache);
        // h = relu([1 + 4 + 0.5, -1 + 1 - 3]) = [5.5, 0]; y = 11 + 0 + 0.25
        assert_eq!(cache.output(), &[11.25]);
    }

    #[test]
    fn backward_matches_finite_differences() {
        let mut rng = stream(3, Stream::Init);
        let shape = MlpShape::new(3, &[5, 4], 2);
        let mut net = Mlp::new(shape.clone(), &mut rng);
        let batch = 4;
        let x: Vec<f32> = (0..batch * 3).map(|i| (i as f32 * 0.37).sin()).collect();
        let coef: Vec<f32> = (0..batch * 2).map(|i| (i as f32 * 0.91).cos()).collect();
        let mut cache = MlpCache::new(&shape, batch);
        let mut grads = vec![0.0; shape.n_params()];
        let mut d_in = vec![0.0; batch * 2];
        net.forward(&x, &mut cache);
        cache.d_output_mut().copy_from_slice(&coef);
        net.backward(&x, &mut cache, Some(&mut grads), Some((&mut d_in, 1)));
        let n = check_gradient("params", &grads, |i, d| {
            net.params[i] += d;
            let l = loss(&net, &x, &mut cache, &coef);
            net.params[i] -= d;
            l
        });
        assert!(n > shape.n_params() / 3, "too few significant gradients: {n}");
        let mut xs = x.clone();
        let d_in_full: Vec<f32> = (0..batch * 3).filter(|i| i % 3 != 0).map(|i| d_in[i / 3 * 2 + i % 3 - 1]).collect();
        let cols: Vec<usize> = (0..batch * 3).filter(|i| i % 3 != 0).collect();
        check_gradient("input", &d_in_full, |j, d| {
            xs[cols[j]] += d;
            let l = loss(&net, &xs, &mut cache, &coef);
            xs[cols[j]] -= d;
            l
        });
    }

    #[test]
    fn polyak_update_is_exact_convex_combination() {
        let shape = MlpShape::new(1, &[1], 1);
        let src = Mlp::from_params(shape.clone(), vec![1.0, 2.0, 3.0, 4.0]).expect("4 params");
        let mut dst = Mlp::from_params(shape, vec![0.0, -2.0, 3.0, 8.0]).expect("4 params");
        dst.polyak_from(&src, 0.25);
        assert_eq!(dst.params, vec![0.25, -1.0, 3.0, 7.0]);
        let before = dst.clone();
        dst.polyak_from(&src, 1.0);
        assert_eq!(dst.params, src.params, "tau = 1 copies");
        assert_ne!(before.params, dst.params);
    }
}
