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
        let last = self.layers.len() - 1;
        for (i, l) in self.layers.iter().enumerate() {
            let (done, rest) = acts.outputs.split_at_mut(i);
            let input = if i == 0 { x } else { &done[i - 1] };
            let y = &mut rest[0];
            y.resize(rows * l.d_out, 0.0);
            matmul::forward(y, input, &self.params[l.weight()], rows, l.d_in, l.d_out);
            let bias = &self.params[l.bias()];
            for row in y.chunks_exact_mut(l.d_out) {
                for (v, b) in row.iter_mut().zip(bias) {
                    *v += b;
                }
                if i < last {
                    for v in row.iter_mut() {
                        *v = v.max(0.0);
                    }
                }
            }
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
