//! A multilayer perceptron on plain buffers: ReLU between layers, a linear output, every
//! parameter in one flat vector (per layer its `d_in × d_out` weight, row-major as burn's
//! `Linear` stores it, then its bias). The forward pass keeps each layer's output for the
//! backward pass, which writes the gradient of every parameter into a vector of the same layout.

use super::matmul;

/// One layer's place in the flat parameter vector.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LayerShape {
    /// Inputs.
    pub d_in: usize,
    /// Outputs.
    pub d_out: usize,
    /// Index of the weight's first entry; the bias follows the weight.
    pub offset: usize,
}

impl LayerShape {
    /// The weight's range in the parameter vector.
    pub fn weight(&self) -> std::ops::Range<usize> {
        self.offset..self.offset + self.d_in * self.d_out
    }

    /// The bias's range in the parameter vector.
    pub fn bias(&self) -> std::ops::Range<usize> {
        let start = self.offset + self.d_in * self.d_out;
        start..start + self.d_out
    }
}

/// Input rows that share prefixes, for [`DenseNet::forward_coded`].
#[derive(Debug, Clone, Copy)]
pub struct CodedRows<'a> {
    /// The distinct prefixes, one row after another.
    pub prefixes: &'a [f32],
    /// Width of the one-hot code after the prefix.
    pub code_width: usize,
    /// Per input row: its prefix's index and its code's hot index.
    pub codes: &'a [(usize, usize)],
}

/// Appends the one-hot code of `hot` among `width`: the code a [`CodedRows`] row ends with.
pub fn push_one_hot(out: &mut Vec<f32>, hot: usize, width: usize) {
    out.extend((0..width).map(|i| if i == hot { 1.0 } else { 0.0 }));
}

impl CodedRows<'_> {
    /// Width of a prefix.
    fn prefix_dim(&self, input_dim: usize) -> usize {
        input_dim - self.code_width
    }

    /// The rows written out, `codes.len() × input_dim`.
    fn written_out(&self, input_dim: usize) -> Vec<f32> {
        let p = self.prefix_dim(input_dim);
        let mut full = Vec::with_capacity(self.codes.len() * input_dim);
        for &(g, h) in self.codes {
            full.extend_from_slice(&self.prefixes[g * p..(g + 1) * p]);
            push_one_hot(&mut full, h, self.code_width);
        }
        full
    }
}

/// The network: its layer shapes and parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct DenseNet {
    layers: Vec<LayerShape>,
    /// Every weight and bias, layer by layer.
    pub params: Vec<f32>,
}

/// The outputs of every layer of one forward pass (`rows ×` that layer's width), kept for the
/// backward pass; reused from call to call so that the hot loop does not allocate.
#[derive(Debug, Clone, Default)]
pub struct Activations {
    rows: usize,
    outputs: Vec<Vec<f32>>,
    delta: Vec<f32>,
    delta_in: Vec<f32>,
}

impl Activations {
    /// The last layer's output, `rows × d_out`.
    pub fn output(&self) -> &[f32] {
        self.outputs.last().map_or(&[], |o| o.as_slice())
    }
}

impl DenseNet {
    /// A network of the given `(d_in, d_out)` layers, parameters all zero.
    pub fn zeros(sizes: &[(usize, usize)]) -> Self {
        let mut offset = 0;
        let layers = sizes
            .iter()
            .map(|&(d_in, d_out)| {
                let l = LayerShape {
                    d_in,
                    d_out,
                    offset,
                };
                offset += d_in * d_out + d_out;
                l
            })
            .collect();
        Self {
            layers,
            params: vec![0.0; offset],
        }
    }

    /// The layers, input first.
    pub fn layers(&self) -> &[LayerShape] {
        &self.layers
    }

    /// Input width.
    pub fn input_dim(&self) -> usize {
        self.layers.first().map_or(0, |l| l.d_in)
    }

    /// Output width.
    pub fn output_dim(&self) -> usize {
        self.layers.last().map_or(0, |l| l.d_out)
    }

    /// Forward pass of `rows` rows of `x` (`rows × input_dim`), keeping every layer's output in
    /// `acts`; the result is `acts.output()`.
    pub fn forward(&self, x: &[f32], rows: usize, acts: &mut Activations) {
        acts.rows = rows;
        acts.outputs.resize_with(self.layers.len(), Vec::new);
        let l = self.layers[0];
        let y = &mut acts.outputs[0];
        y.resize(rows * l.d_out, 0.0);
        matmul::forward(y, x, &self.params[l.weight()], rows, l.d_in, l.d_out);
        self.finish_layer(0, acts);
        for i in 1..self.layers.len() {
            self.layer_forward(i, acts);
        }
    }

    /// Layer `i > 0` of a forward pass, from layer `i − 1`'s output in `acts`.
    fn layer_forward(&self, i: usize, acts: &mut Activations) {
        let l = self.layers[i];
        let rows = acts.rows;
        let (done, rest) = acts.outputs.split_at_mut(i);
        let y = &mut rest[0];
        y.resize(rows * l.d_out, 0.0);
        matmul::forward(
            y,
            &done[i - 1],
            &self.params[l.weight()],
            rows,
            l.d_in,
            l.d_out,
        );
        self.finish_layer(i, acts);
    }

    /// Adds layer `i`'s bias to its product in `acts` and, below the last layer, applies the
    /// ReLU.
    fn finish_layer(&self, i: usize, acts: &mut Activations) {
        let l = self.layers[i];
        let hidden = i + 1 < self.layers.len();
        let bias = &self.params[l.bias()];
        for row in acts.outputs[i].chunks_exact_mut(l.d_out) {
            for (v, b) in row.iter_mut().zip(bias) {
                *v += b;
            }
            if hidden {
                for v in row.iter_mut() {
                    *v = v.max(0.0);
                }
            }
        }
    }

    /// The same as [`forward`](Self::forward), bit for bit, of rows that are each a shared
    /// prefix followed by a one-hot code: row r is `rows.prefixes[g]` then the one-hot code of
    /// `h`, for `(g, h) = rows.codes[r]`. The first layer multiplies each prefix once and adds
    /// the code's weight row to it, instead of multiplying every row in full: the centralized
    /// critic's rows repeat one environment's state for each agent.
    ///
    /// The bits are those of the full rows because the kernel sums a row's products in input
    /// order (`matmul::forward_sums_in_input_order`): the code's zeros add nothing and its one
    /// adds its weight to the prefix's sum. Where a shape would leave the kernel, the rows are
    /// written out and go through [`forward`](Self::forward).
    pub fn forward_coded(&self, rows: &CodedRows<'_>, acts: &mut Activations) {
        let n = rows.codes.len();
        let first = self.layers[0];
        let prefix_dim = rows.prefix_dim(first.d_in);
        let prefix_rows = rows.prefixes.len() / prefix_dim.max(1);
        let padded = prefix_rows.max(matmul::SMALLEST_KERNEL_ROWS);
        if !matmul::forward_sums_in_input_order(n, first.d_in, first.d_out)
            || !matmul::forward_sums_in_input_order(padded, prefix_dim, first.d_out)
        {
            return self.forward(&rows.written_out(first.d_in), n, acts);
        }
        let mut prefixes = std::borrow::Cow::Borrowed(&rows.prefixes[..prefix_rows * prefix_dim]);
        if padded > prefix_rows {
            prefixes.to_mut().resize(padded * prefix_dim, 0.0);
        }
        let w = &self.params[first.weight()];
        let width = first.d_out;
        let mut sums = vec![0.0f32; padded * width];
        matmul::forward(&mut sums, &prefixes, w, padded, prefix_dim, width);
        acts.rows = n;
        acts.outputs.resize_with(self.layers.len(), Vec::new);
        let y = &mut acts.outputs[0];
        y.clear();
        for &(g, h) in rows.codes {
            let code_w = &w[(prefix_dim + h) * width..(prefix_dim + h + 1) * width];
            y.extend(
                sums[g * width..(g + 1) * width]
                    .iter()
                    .zip(code_w)
                    .map(|(s, c)| s + c),
            );
        }
        self.finish_layer(0, acts);
        for i in 1..self.layers.len() {
            self.layer_forward(i, acts);
        }
    }

    /// Backward pass after [`forward`](Self::forward) on the same `x`: from the gradient of the
    /// loss with respect to the output, `d_output` (`rows × output_dim`), writes the gradient
    /// with respect to every parameter into `grads` (the layout of `params`; overwritten).
    pub fn backward(&self, x: &[f32], acts: &mut Activations, d_output: &[f32], grads: &mut [f32]) {
        let rows = acts.rows;
        let Activations {
            outputs,
            delta,
            delta_in,
            ..
        } = acts;
        delta.clear();
        delta.extend_from_slice(&d_output[..rows * self.output_dim()]);
        for i in (0..self.layers.len()).rev() {
            let l = self.layers[i];
            let input: &[f32] = if i == 0 { x } else { &outputs[i - 1] };
            matmul::weight_gradient(&mut grads[l.weight()], input, delta, rows, l.d_in, l.d_out);
            let db = &mut grads[l.bias()];
            db.fill(0.0);
            for row in delta.chunks_exact(l.d_out) {
                for (g, d) in db.iter_mut().zip(row) {
                    *g += d;
                }
            }
            if i == 0 {
                break;
            }
            delta_in.resize(rows * l.d_in, 0.0);
            matmul::input_gradient(
                delta_in,
                delta,
                &self.params[l.weight()],
                rows,
                l.d_in,
                l.d_out,
            );
            // Through the ReLU of the layer below: no gradient where its output was 0.
            // (A select, not a branch, so that the loop vectorizes.)
            for (d, h) in delta_in.iter_mut().zip(input) {
                *d = if *h > 0.0 { *d } else { 0.0 };
            }
            std::mem::swap(delta, delta_in);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::Backend;
    use crate::grad::{assert_close, gradients_of};
    use crate::nets::Mlp;
    use burn::tensor::{Tensor, TensorData};
    use rand::{Rng, SeedableRng};

    // A layer stack's forward values are burn's on the same weights, and its backward pass gives
    // burn's autodiff gradients of Σ output·g, for any g: every weight and bias, three layers,
    // ReLUs active and inactive (rows of both signs).
    #[test]
    fn forward_values_and_backward_gradients_are_burns() {
        let device = Backend::Flex.device();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(21);
        let mlp = Mlp::new(5, &[7, 6], 3, 1.0, &mut rng, &device);
        let net = mlp.to_dense().unwrap();
        let rows = 9;
        let x: Vec<f32> = (0..rows * 5).map(|_| rng.random_range(-1.5..1.5)).collect();
        let g: Vec<f32> = (0..rows * 3).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut acts = Activations::default();
        net.forward(&x, rows, &mut acts);
        let xt = Tensor::<2>::from_data(TensorData::new(x.clone(), [rows, 5]), &device);
        let out = mlp.forward(xt);
        let want: Vec<f32> = out.clone().into_data().try_to_vec().unwrap();
        assert_close("forward", acts.output(), &want);
        let gt = Tensor::<2>::from_data(TensorData::new(g.clone(), [rows, 3]), &device);
        let mut grads = (out * gt).sum().backward();
        let want = gradients_of(&mlp, &mut grads);
        let mut got = vec![0.0; net.params.len()];
        net.backward(&x, &mut acts, &g, &mut got);
        assert_close("backward", &got, &want);
        assert!(got.iter().any(|v| *v != 0.0));
    }

    /// A network of `sizes` with varied parameters of both signs.
    fn net(sizes: &[(usize, usize)]) -> DenseNet {
        let mut n = DenseNet::zeros(sizes);
        for (i, p) in n.params.iter_mut().enumerate() {
            *p = (((i * 7919) % 211) as f32 - 105.0) / 97.0;
        }
        n
    }

    /// Prefixes with zero stretches (AUVs not selected observe zeros) and signs mixed.
    fn prefixes(rows: usize, dim: usize) -> Vec<f32> {
        (0..rows * dim)
            .map(|i| {
                if (i / 7) % 3 == 0 {
                    0.0
                } else {
                    (((i * 104_729) % 1009) as f32 - 504.0) / 113.0
                }
            })
            .collect()
    }

    /// The coded forward pass gives the full rows' bits: on the critic's shape, with fewer
    /// prefixes than the kernel takes (padded), and on shapes that leave the kernel.
    #[test]
    fn coded_rows_give_the_bits_of_the_rows_in_full() {
        // (layer sizes, code width, prefixes)
        type Case = (&'static [(usize, usize)], usize, usize);
        let cases: [Case; 4] = [
            (&[(145, 64), (64, 64), (64, 1)], 5, 16),
            (&[(145, 64), (64, 64), (64, 1)], 5, 2),
            (&[(290, 64), (64, 64), (64, 1)], 10, 16),
            (&[(12, 4), (4, 1)], 3, 4),
        ];
        for (sizes, code_width, groups) in cases {
            let n = net(sizes);
            let dim = sizes[0].0 - code_width;
            let pre = prefixes(groups, dim);
            let codes: Vec<(usize, usize)> = (0..groups * code_width)
                .filter(|r| r % 4 != 1)
                .map(|r| (r / code_width, (r * 3) % code_width))
                .collect();
            let rows = CodedRows {
                prefixes: &pre,
                code_width,
                codes: &codes,
            };
            let mut coded = Activations::default();
            n.forward_coded(&rows, &mut coded);
            let mut full = Activations::default();
            n.forward(&rows.written_out(sizes[0].0), codes.len(), &mut full);
            let bits = |a: &Activations| a.output().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            assert_eq!(
                bits(&coded),
                bits(&full),
                "shape {sizes:?}, {groups} prefixes"
            );
            assert_eq!(coded.output().len(), codes.len());
        }
    }
}
