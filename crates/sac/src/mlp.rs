//! Batched multi-layer perceptrons with hand-written backward passes on faer matrix products.
//!
//! Layout: a batch of `B` inputs of width `n` is one column-major `B x n` matrix stored in a flat
//! slice (element `(sample i, feature j)` at `j * B + i`). All parameters of a network live in one
//! flat vector: for each layer the weight matrix `W` (`n_in x n_out`, column-major) followed by the
//! bias (`n_out`). A layer computes `Z = X W + 1 b^T`; hidden layers apply the activation, the
//! last layer is linear.

use faer::linalg::matmul::matmul;
use faer::traits::pulp::Arch;
use faer::{Accum, MatMut, MatRef, Par};
use serde::{Deserialize, Serialize};

use crate::adam::{Adam, AdamStep};
use crate::buffer::Buffer;
use crate::{Rng, Scalar};

/// Hidden-layer nonlinearity.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Activation {
    /// Hyperbolic tangent (the paper's choice).
    #[default]
    Tanh,
    /// Rectified linear unit (Stable-Baselines3's default).
    Relu,
}

impl Activation {
    fn apply<T: Scalar>(self, xs: &mut [T]) {
        match self {
            Self::Tanh => T::tanh_in_place(xs),
            Self::Relu => {
                let zero = T::of(0.0);
                for x in xs.iter_mut() {
                    *x = x.max(zero);
                }
            }
        }
    }

    /// `d <- d * f'(z)` where `a = f(z)` is the stored post-activation value.
    fn backprop<T: Scalar>(self, d: &mut [T], a: &[T]) {
        match self {
            Self::Tanh => {
                let one = T::of(1.0);
                Arch::new().dispatch(
                    #[inline(always)]
                    || {
                        for (d, &a) in d.iter_mut().zip(a) {
                            *d *= one - a * a;
                        }
                    },
                );
            }
            Self::Relu => {
                let zero = T::of(0.0);
                for (d, &a) in d.iter_mut().zip(a) {
                    if a <= zero {
                        *d = zero;
                    }
                }
            }
        }
    }
}

/// A multi-layer perceptron; see the module docs for the parameter layout.
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp<T: Scalar> {
    sizes: Vec<usize>,
    activation: Activation,
    params: Buffer<T>,
}

/// Per-batch buffers of one network: layer outputs kept for the backward pass, plus scratch.
#[derive(Clone, Debug, Default)]
pub struct MlpCache<T> {
    batch: usize,
    acts: Vec<Vec<T>>,
    scratch: [Vec<T>; 2],
    grad: Vec<T>,
}

impl<T> MlpCache<T> {
    /// An empty cache (buffers are sized on first use).
    pub fn new() -> Self {
        Self {
            batch: 0,
            acts: Vec::new(),
            scratch: [Vec::new(), Vec::new()],
            grad: Vec::new(),
        }
    }
}

impl<T: Scalar> MlpCache<T> {
    /// The output of the last forward pass (`batch x n_out`, column-major).
    pub fn output(&self) -> &[T] {
        self.acts.last().map_or(&[], Vec::as_slice)
    }

    /// Batch size of the last forward pass.
    pub fn batch(&self) -> usize {
        self.batch
    }
}

/// Sum with eight interleaved partial sums (vectorizes; fixed order, so deterministic).
fn column_sum<T: Scalar>(col: &[T]) -> T {
    let zero = T::of(0.0);
    let mut acc = [zero; 8];
    let mut chunks = col.chunks_exact(8);
    for c in &mut chunks {
        for (a, &v) in acc.iter_mut().zip(c) {
            *a += v;
        }
    }
    let mut s = zero;
    for v in chunks.remainder() {
        s += *v;
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + s
}

fn mat<T>(s: &[T], rows: usize, cols: usize) -> MatRef<'_, T> {
    MatRef::from_column_major_slice(s, rows, cols)
}
fn mat_mut<T>(s: &mut [T], rows: usize, cols: usize) -> MatMut<'_, T> {
    MatMut::from_column_major_slice_mut(s, rows, cols)
}

impl<T: Scalar> Mlp<T> {
    /// A network with layer widths `sizes` (`[n_in, hidden.., n_out]`), initialised like PyTorch's
    /// `nn.Linear`: weights and biases uniform in `±1/sqrt(fan_in)`.
    ///
    /// # Panics
    /// If `sizes` has fewer than two entries or a zero width (settings validation prevents this).
    pub fn new(sizes: &[usize], activation: Activation, rng: &mut Rng) -> Self {
        assert!(
            sizes.len() >= 2 && sizes.iter().all(|&s| s > 0),
            "bad MLP sizes {sizes:?}"
        );
        let n = Self::param_count(sizes);
        let mut params = Vec::with_capacity(n);
        for w in sizes.windows(2) {
            let bound = 1.0 / (w[0] as f64).sqrt();
            for _ in 0..(w[0] * w[1] + w[1]) {
                params.push(T::of(rng.uniform_in(-bound, bound)));
            }
        }
        Self {
            sizes: sizes.to_vec(),
            activation,
            params: params.into(),
        }
    }

    /// A network with the given flat parameters.
    ///
    /// # Errors
    /// [`crate::Error::LengthMismatch`] if `params` does not fit `sizes`.
    pub fn from_params(
        sizes: &[usize],
        activation: Activation,
        params: Vec<T>,
    ) -> crate::Result<Self> {
        let expected = Self::param_count(sizes);
        if params.len() != expected || sizes.len() < 2 {
            return Err(crate::Error::LengthMismatch {
                what: "MLP parameters",
                expected,
                got: params.len(),
            });
        }
        Ok(Self {
            sizes: sizes.to_vec(),
            activation,
            params: params.into(),
        })
    }

    /// Number of parameters of a network with layer widths `sizes`.
    pub fn param_count(sizes: &[usize]) -> usize {
        sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum()
    }

    /// [`Mlp::param_count`], or `None` if it does not fit in a `usize` (widths read from a
    /// file).
    pub fn checked_param_count(sizes: &[usize]) -> Option<usize> {
        sizes.windows(2).try_fold(0usize, |acc, w| {
            w[0].checked_mul(w[1])?.checked_add(w[1])?.checked_add(acc)
        })
    }

    /// Layer widths `[n_in, hidden.., n_out]`.
    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    /// Input width.
    pub fn n_in(&self) -> usize {
        self.sizes[0]
    }

    /// Output width.
    pub fn n_out(&self) -> usize {
        self.sizes[self.sizes.len() - 1]
    }

    /// Hidden activation.
    pub fn activation(&self) -> Activation {
        self.activation
    }

    /// All parameters, flat.
    pub fn params(&self) -> &[T] {
        &self.params
    }

    /// All parameters, flat and mutable.
    pub fn params_mut(&mut self) -> &mut [T] {
        &mut self.params
    }

    /// The output layer's parameters: its `n_in x n_out` weights (column-major, column `j` feeds
    /// output `j`) and its `n_out` biases.
    pub fn output_layer_mut(&mut self) -> (&mut [T], &mut [T]) {
        let w = &self.sizes[self.sizes.len() - 2..];
        let start = self.params.len() - (w[0] * w[1] + w[1]);
        self.params[start..].split_at_mut(w[0] * w[1])
    }

    /// Multiply-adds of one forward pass over `batch` samples (matrix products only).
    pub fn forward_macs(&self, batch: usize) -> u64 {
        self.sizes
            .windows(2)
            .map(|w| (batch * w[0] * w[1]) as u64)
            .sum()
    }

    fn offsets(&self, layer: usize) -> (usize, usize) {
        let mut off = 0;
        for w in self.sizes.windows(2).take(layer) {
            off += w[0] * w[1] + w[1];
        }
        (off, off + self.sizes[layer] * self.sizes[layer + 1])
    }

    /// Forward pass over `batch` samples `x` (`batch x n_in`, column-major); the layer outputs
    /// stay in `cache` for [`Mlp::backward`]. Returns the output (`batch x n_out`).
    ///
    /// # Panics
    /// If `x.len() != batch * n_in` (an internal invariant of the callers).
    pub fn forward<'c>(
        &self,
        x: &[T],
        batch: usize,
        cache: &'c mut MlpCache<T>,
        par: Par,
    ) -> &'c [T] {
        assert_eq!(x.len(), batch * self.n_in(), "MLP input length");
        let n_layers = self.sizes.len() - 1;
        cache.batch = batch;
        cache.acts.resize_with(n_layers, Vec::new);
        for l in 0..n_layers {
            let (n_in, n_out) = (self.sizes[l], self.sizes[l + 1]);
            let (w_off, b_off) = self.offsets(l);
            let w = mat(&self.params[w_off..b_off], n_in, n_out);
            let b = &self.params[b_off..b_off + n_out];
            let (done, rest) = cache.acts.split_at_mut(l);
            let z = &mut rest[0];
            z.resize(batch * n_out, T::of(0.0));
            for (col, &bj) in z.chunks_exact_mut(batch).zip(b) {
                col.fill(bj);
            }
            let input = if l == 0 { x } else { &done[l - 1] };
            matmul(
                mat_mut(z, batch, n_out),
                Accum::Add,
                mat(input, batch, n_in),
                w,
                T::of(1.0),
                par,
            );
            if l + 1 < n_layers {
                self.activation.apply(z);
            }
        }
        cache.output()
    }

    /// Backward pass for the loss gradient `d_out` (`batch x n_out`) at the last forward pass
    /// over `x` stored in `cache`.
    ///
    /// * `grad`: if given, receives d loss / d parameters (overwritten, same layout as
    ///   [`Mlp::params`]).
    /// * `d_input`: if given as `(buffer, first)`, receives d loss / d input columns
    ///   `first..first + buffer.len() / batch` (`batch x k`, column-major).
    ///
    /// # Panics
    /// On buffer lengths that do not match the network (internal invariants).
    pub fn backward(
        &self,
        x: &[T],
        cache: &mut MlpCache<T>,
        d_out: &[T],
        grad: Option<&mut [T]>,
        d_input: Option<(&mut [T], usize)>,
        par: Par,
    ) {
        if let Some(g) = grad.as_deref() {
            assert_eq!(g.len(), self.params.len(), "MLP gradient length");
        }
        let mut sink = StoreGrad {
            params: &self.params,
            grad,
        };
        backward_core(
            &self.sizes,
            self.activation,
            x,
            cache,
            d_out,
            d_input,
            par,
            &mut sink,
        );
    }

    /// [`Mlp::backward`] fused with the optimizer: each block of the parameter gradient is
    /// applied by Adam step `k` right after it is computed (while it is in cache), together with
    /// the Polyak update of `target` (`(target params, tau)`) when given. No full gradient vector
    /// is formed. The blocks of layer `l` are stepped after the input gradient of layer `l` has
    /// used the old weights, so the result equals [`Mlp::backward`] followed by
    /// [`Adam::apply`] on the whole vector.
    ///
    /// # Panics
    /// On buffer lengths that do not match the network (internal invariants).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn backward_step(
        &mut self,
        x: &[T],
        cache: &mut MlpCache<T>,
        d_out: &[T],
        d_input: Option<(&mut [T], usize)>,
        par: Par,
        adam: &mut Adam<T>,
        k: &AdamStep<T>,
        target: Option<(&mut [T], f64)>,
    ) {
        if let Some((t, _)) = &target {
            assert_eq!(t.len(), self.params.len(), "Polyak target length");
        }
        let mut scratch = std::mem::take(&mut cache.grad);
        let mut sink = StepGrad {
            params: &mut self.params,
            adam,
            k,
            target,
            scratch: &mut scratch,
        };
        backward_core(
            &self.sizes,
            self.activation,
            x,
            cache,
            d_out,
            d_input,
            par,
            &mut sink,
        );
        cache.grad = scratch;
    }
}

/// Weight matrices at least this large are read once in order ([`touch`]) before the product
/// that needs their transpose.
const TOUCH_MIN_WEIGHTS: usize = 1 << 16;

/// Reads one element per cache line of `w`, in order, and discards the sum.
///
/// The input gradient `dZ W^T` reads `W` across its columns (4 neighbouring elements of each
/// column in turn, columns 2 kB apart at 512 inputs), a pattern the hardware prefetcher does not
/// follow: when `W` has left the core's L2 cache, faer's kernel waits on memory and runs at 55-80
/// GFLOP/s instead of 105-115. A sequential pass first (a 1 MB matrix in 10-40 us, which the
/// prefetcher streams) brings it back into L2/L3. In A/B runs of the whole update this made it
/// 4-6 % faster (crate README, Performance). It reads only, so results do not change.
fn touch<T: Scalar>(w: &[T]) {
    let step = (64 / std::mem::size_of::<T>()).max(1);
    let mut acc = T::of(0.0);
    let mut i = 0;
    while i < w.len() {
        acc += w[i];
        i += step;
    }
    std::hint::black_box(acc);
}

/// Output columns per block of the weight gradient: the block (`n_in x 128`, 365 kB for
/// `n_in = 712`) stays in the core's L2 cache between its matrix product and its Adam step.
const GRAD_BLOCK_COLS: usize = 128;

/// Receives the parameter gradient of a backward pass block by block.
trait GradSink<T> {
    /// All parameters of the network (the backward pass reads the weights from here).
    fn params(&self) -> &[T];
    /// Whether parameter gradients are wanted at all.
    fn wants_grad(&self) -> bool;
    /// A buffer for the gradient of `params[range]` (contents unspecified; overwritten).
    fn buffer(&mut self, range: std::ops::Range<usize>) -> &mut [T];
    /// The buffer of `range` is filled.
    fn filled(&mut self, range: std::ops::Range<usize>);
}

/// Writes the gradient into a full-length vector.
struct StoreGrad<'a, T> {
    params: &'a [T],
    grad: Option<&'a mut [T]>,
}

impl<T> GradSink<T> for StoreGrad<'_, T> {
    fn params(&self) -> &[T] {
        self.params
    }
    fn wants_grad(&self) -> bool {
        self.grad.is_some()
    }
    fn buffer(&mut self, range: std::ops::Range<usize>) -> &mut [T] {
        match &mut self.grad {
            Some(g) => &mut g[range],
            None => &mut [],
        }
    }
    fn filled(&mut self, _range: std::ops::Range<usize>) {}
}

/// Applies an Adam step (and a Polyak target update) to each gradient block as it arrives.
struct StepGrad<'a, 'k, T: Scalar> {
    params: &'a mut [T],
    adam: &'a mut Adam<T>,
    k: &'k AdamStep<T>,
    target: Option<(&'a mut [T], f64)>,
    scratch: &'a mut Vec<T>,
}

impl<T: Scalar> GradSink<T> for StepGrad<'_, '_, T> {
    fn params(&self) -> &[T] {
        self.params
    }
    fn wants_grad(&self) -> bool {
        true
    }
    fn buffer(&mut self, range: std::ops::Range<usize>) -> &mut [T] {
        let n = range.len();
        if self.scratch.len() < n {
            self.scratch.resize(n, T::of(0.0));
        }
        &mut self.scratch[..n]
    }
    fn filled(&mut self, range: std::ops::Range<usize>) {
        let n = range.len();
        let target = self
            .target
            .as_mut()
            .map(|(t, tau)| (&mut t[range.clone()], *tau));
        self.adam.apply(
            self.k,
            range.start,
            &mut self.params[range],
            &self.scratch[..n],
            target,
        );
    }
}

/// The backward pass shared by [`Mlp::backward`] and [`Mlp::backward_step`]. Per layer, from
/// the last: the gradient with respect to the layer input (old weights), then the weight and
/// bias gradients in blocks of [`GRAD_BLOCK_COLS`] output columns, each handed to `sink`.
#[allow(clippy::too_many_arguments)]
fn backward_core<T: Scalar, S: GradSink<T>>(
    sizes: &[usize],
    activation: Activation,
    x: &[T],
    cache: &mut MlpCache<T>,
    d_out: &[T],
    d_input: Option<(&mut [T], usize)>,
    par: Par,
    sink: &mut S,
) {
    let batch = cache.batch;
    let n_layers = sizes.len() - 1;
    assert_eq!(
        d_out.len(),
        batch * sizes[n_layers],
        "MLP output gradient length"
    );
    let MlpCache { acts, scratch, .. } = cache;
    let [s0, s1] = scratch;
    // `cur` holds dL/dZ of layer l; the next one is written into `nxt`.
    let (mut cur, mut nxt) = (s0, s1);
    cur.clear();
    cur.extend_from_slice(d_out);
    let mut d_input = d_input;
    // Layers are visited last to first; `end` is where the current layer's parameters end.
    let mut end = sink.params().len();
    for l in (0..n_layers).rev() {
        let (n_in, n_out) = (sizes[l], sizes[l + 1]);
        let w_off = end - (n_in * n_out + n_out);
        let b_off = w_off + n_in * n_out;
        end = w_off;
        let input = if l == 0 { x } else { &acts[l - 1] };
        {
            let w = mat(&sink.params()[w_off..b_off], n_in, n_out);
            let dz = mat(cur, batch, n_out);
            if l > 0 {
                nxt.resize(batch * n_in, T::of(0.0));
                if n_in * n_out >= TOUCH_MIN_WEIGHTS {
                    touch(&sink.params()[w_off..b_off]);
                }
                matmul(
                    mat_mut(nxt, batch, n_in),
                    Accum::Replace,
                    dz,
                    w.transpose(),
                    T::of(1.0),
                    par,
                );
                activation.backprop(nxt, &acts[l - 1]);
            } else if let Some((buf, first)) = d_input.take() {
                let k = buf.len() / batch.max(1);
                assert!(
                    first + k <= n_in && buf.len() == k * batch,
                    "MLP input gradient shape"
                );
                matmul(
                    mat_mut(buf, batch, k),
                    Accum::Replace,
                    dz,
                    w.subrows(first, k).transpose(),
                    T::of(1.0),
                    par,
                );
            }
        }
        if sink.wants_grad() {
            let x_t = mat(input, batch, n_in).transpose();
            let mut j0 = 0;
            while j0 < n_out {
                let j1 = (j0 + GRAD_BLOCK_COLS).min(n_out);
                let range = w_off + j0 * n_in..w_off + j1 * n_in;
                let gw = sink.buffer(range.clone());
                matmul(
                    mat_mut(gw, n_in, j1 - j0),
                    Accum::Replace,
                    x_t,
                    mat(&cur[j0 * batch..j1 * batch], batch, j1 - j0),
                    T::of(1.0),
                    par,
                );
                sink.filled(range);
                let range = b_off + j0..b_off + j1;
                let gb = sink.buffer(range.clone());
                for (gbj, col) in gb
                    .iter_mut()
                    .zip(cur[j0 * batch..j1 * batch].chunks_exact(batch))
                {
                    *gbj = column_sum(col);
                }
                sink.filled(range);
                j0 = j1;
            }
        }
        if l > 0 {
            std::mem::swap(&mut cur, &mut nxt);
        }
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;

    fn loss(net: &Mlp<f64>, x: &[f64], batch: usize, c: &[f64]) -> f64 {
        let mut cache = MlpCache::new();
        let y = net.forward(x, batch, &mut cache, Par::Seq);
        y.iter().zip(c).map(|(y, c)| 0.5 * c * y * y + y).sum()
    }

    fn check(activation: Activation) {
        let mut rng = Rng::new(11);
        let sizes = [5, 7, 6, 3];
        let net = Mlp::<f64>::new(&sizes, activation, &mut rng);
        let batch = 4;
        let mut x = vec![0.0; batch * 5];
        rng.fill_normal(&mut x);
        let c: Vec<f64> = (0..batch * 3).map(|i| 0.3 + 0.1 * i as f64).collect();
        let mut cache = MlpCache::new();
        let y = net.forward(&x, batch, &mut cache, Par::Seq).to_vec();
        let d_out: Vec<f64> = y.iter().zip(&c).map(|(y, c)| c * y + 1.0).collect();
        let mut grad = vec![0.0; net.params().len()];
        let mut dx = vec![0.0; batch * 2];
        net.backward(
            &x,
            &mut cache,
            &d_out,
            Some(&mut grad),
            Some((&mut dx, 3)),
            Par::Seq,
        );
        let h = 1e-6;
        let mut worst = 0.0_f64;
        for p in 0..net.params().len() {
            let (mut a, mut b) = (net.clone(), net.clone());
            a.params_mut()[p] += h;
            b.params_mut()[p] -= h;
            let fd = (loss(&a, &x, batch, &c) - loss(&b, &x, batch, &c)) / (2.0 * h);
            worst = worst.max((fd - grad[p]).abs() / (1.0 + fd.abs()));
        }
        for col in 0..2 {
            for i in 0..batch {
                let (mut xa, mut xb) = (x.clone(), x.clone());
                xa[(3 + col) * batch + i] += h;
                xb[(3 + col) * batch + i] -= h;
                let fd = (loss(&net, &xa, batch, &c) - loss(&net, &xb, batch, &c)) / (2.0 * h);
                worst = worst.max((fd - dx[col * batch + i]).abs() / (1.0 + fd.abs()));
            }
        }
        assert!(
            worst < 1e-7,
            "{activation:?}: worst relative gradient error {worst}"
        );
    }

    #[test]
    fn gradients_match_finite_differences_tanh() {
        check(Activation::Tanh);
    }

    #[test]
    fn gradients_match_finite_differences_relu() {
        check(Activation::Relu);
    }

    #[test]
    fn f32_forward_matches_f64() {
        let mut rng = Rng::new(5);
        let n64 = Mlp::<f64>::new(&[9, 16, 16, 2], Activation::Tanh, &mut rng);
        let n32 = Mlp::<f32>::from_params(
            n64.sizes(),
            Activation::Tanh,
            n64.params().iter().map(|&p| p as f32).collect(),
        )
        .unwrap();
        let mut x = vec![0.0_f64; 3 * 9];
        rng.fill_normal(&mut x);
        let x32: Vec<f32> = x.iter().map(|&v| v as f32).collect();
        let (mut c64, mut c32) = (MlpCache::new(), MlpCache::new());
        let y64 = n64.forward(&x, 3, &mut c64, Par::Seq);
        let y32 = n32.forward(&x32, 3, &mut c32, Par::Seq);
        for (a, b) in y64.iter().zip(y32) {
            assert!((a - f64::from(*b)).abs() < 1e-5, "{a} vs {b}");
        }
    }
}
