//! Networks: an MLP with ReLU hidden layers and orthogonal initialization, a diagonal Gaussian
//! actor with a learned state-independent log-std, a multi-binary (Bernoulli) selector and a
//! value critic.

use burn::module::{Module, Param};
use burn::nn::Linear;
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor, TensorData};
use nalgebra::DMatrix;
use rand::Rng;
use rand_distr::StandardNormal;

use super::dense::DenseNet;
use super::dist;
use super::tensor_io::read_f32;
use crate::error::Result;

/// Gain of orthogonal initialization for ReLU hidden layers.
pub const HIDDEN_GAIN: f64 = std::f64::consts::SQRT_2;
/// Gain of a policy head (small: the initial policy is near its mean).
pub const POLICY_HEAD_GAIN: f64 = 0.01;
/// Gain of a value head.
pub const VALUE_HEAD_GAIN: f64 = 1.0;
/// The widest hidden layer a config may ask for.
pub const MAX_HIDDEN_WIDTH: usize = 4096;

/// A multilayer perceptron: ReLU between layers, linear output.
#[derive(Module, Debug)]
pub struct Mlp {
    layers: Vec<Linear>,
}

impl Mlp {
    /// Layers `input → hidden[0] → … → output`, weights orthogonal (gain √2 hidden,
    /// `head_gain` on the last), biases zero, drawn from `rng`.
    pub fn new(
        input: usize,
        hidden: &[usize],
        output: usize,
        head_gain: f64,
        rng: &mut impl Rng,
        device: &Device,
    ) -> Self {
        let mut sizes = vec![input];
        sizes.extend_from_slice(hidden);
        sizes.push(output);
        let last = sizes.len() - 2;
        let layers = sizes
            .windows(2)
            .enumerate()
            .map(|(i, w)| {
                let gain = if i == last { head_gain } else { HIDDEN_GAIN };
                orthogonal_linear(w[0], w[1], gain, rng, device)
            })
            .collect();
        Self { layers }
    }

    /// An MLP of the given layers (for tests that need chosen weights).
    #[cfg(test)]
    pub(crate) fn from_layers(layers: Vec<Linear>) -> Self {
        Self { layers }
    }

    /// The same network on plain buffers (the update's and the policy call's form).
    pub fn to_dense(&self) -> Result<DenseNet> {
        let sizes: Vec<(usize, usize)> = self
            .layers
            .iter()
            .map(|l| {
                let [d_in, d_out] = l.weight.val().dims();
                (d_in, d_out)
            })
            .collect();
        let mut net = DenseNet::zeros(&sizes);
        for (l, shape) in self.layers.iter().zip(net.layers().to_vec()) {
            net.params[shape.weight()].copy_from_slice(&values(l.weight.val())?);
            if let Some(b) = &l.bias {
                net.params[shape.bias()].copy_from_slice(&values(b.val())?);
            }
        }
        Ok(net)
    }

    /// This network's layers holding the parameters of `net` (of the same shapes), for a
    /// checkpoint record.
    pub fn with_dense(&self, net: &DenseNet) -> Self {
        let layers = self
            .layers
            .iter()
            .zip(net.layers())
            .map(|(l, shape)| {
                let device = l.weight.val().device();
                let w = &net.params[shape.weight()];
                let b = &net.params[shape.bias()];
                Linear {
                    weight: Param::from_tensor(Tensor::from_data(
                        TensorData::new(w.to_vec(), [shape.d_in, shape.d_out]),
                        &device,
                    )),
                    bias: Some(Param::from_tensor(Tensor::from_data(
                        TensorData::new(b.to_vec(), [shape.d_out]),
                        &device,
                    ))),
                }
            })
            .collect();
        Self { layers }
    }

    /// Forward pass, `[batch, input] → [batch, output]`.
    pub fn forward(&self, x: Tensor<2>) -> Tensor<2> {
        let last = self.layers.len() - 1;
        let mut h = x;
        for (i, layer) in self.layers.iter().enumerate() {
            h = layer.forward(h);
            if i < last {
                h = relu(h);
            }
        }
        h
    }
}

/// The values of a parameter tensor (`f32` on these networks; an error naming the read if not).
fn values<const D: usize>(t: Tensor<D>) -> Result<Vec<f32>> {
    read_f32(t, "network parameter")
}

/// A linear layer with an orthogonal `[d_in, d_out]` weight scaled by `gain` and a zero bias.
fn orthogonal_linear(
    d_in: usize,
    d_out: usize,
    gain: f64,
    rng: &mut impl Rng,
    device: &Device,
) -> Linear {
    let w = orthogonal(d_in, d_out, gain, rng);
    Linear {
        weight: Param::from_tensor(Tensor::from_data(TensorData::new(w, [d_in, d_out]), device)),
        bias: Some(Param::from_tensor(Tensor::zeros([d_out], device))),
    }
}

/// A `rows × cols` matrix (row-major) with orthonormal rows or columns, times `gain`: the QR
/// factor of a Gaussian matrix with the signs of R's diagonal folded in (Saxe et al.).
pub fn orthogonal(rows: usize, cols: usize, gain: f64, rng: &mut impl Rng) -> Vec<f32> {
    let (tall, short) = (rows.max(cols), rows.min(cols));
    let g = DMatrix::<f64>::from_fn(tall, short, |_, _| rng.sample(StandardNormal));
    let qr = g.qr();
    let (q, r) = (qr.q(), qr.r());
    let mut q = q.columns(0, short).into_owned();
    for j in 0..short {
        if r[(j, j)] < 0.0 {
            q.column_mut(j).neg_mut();
        }
    }
    let m = if rows >= cols { q } else { q.transpose() };
    let mut out = Vec::with_capacity(rows * cols);
    for i in 0..rows {
        for j in 0..cols {
            out.push((gain * m[(i, j)]) as f32);
        }
    }
    out
}

/// Policy network with a diagonal Gaussian head: mean from the MLP, a learned log-std per
/// action dimension and, for the first `state_std` dimensions (the power, `crate::power_std`),
/// one more network output per dimension added to it row by row (the sum clamped into
/// [`dist::ROW_LOG_STD_MIN`], [`dist::ROW_LOG_STD_MAX`]).
#[derive(Module, Debug)]
pub struct GaussianActor {
    /// Maps observations to action means (then the log σ offsets, `state_std` of them).
    pub mlp: Mlp,
    /// log σ per action dimension.
    pub log_std: Param<Tensor<1>>,
    /// Dimensions, from the first, whose log σ the network's last outputs offset (0: none).
    #[module(skip)]
    pub state_std: usize,
}

impl GaussianActor {
    /// A new actor; `log_std_init` holds the initial log σ of each action dimension.
    pub fn new(
        obs_dim: usize,
        hidden: &[usize],
        log_std_init: &[f64],
        rng: &mut impl Rng,
        device: &Device,
    ) -> Self {
        Self::with_state_std(obs_dim, hidden, log_std_init, 0, rng, device)
    }

    /// A new actor whose first `state_std` dimensions' log σ the network offsets (the same
    /// draws as [`new`](Self::new) when 0).
    pub fn with_state_std(
        obs_dim: usize,
        hidden: &[usize],
        log_std_init: &[f64],
        state_std: usize,
        rng: &mut impl Rng,
        device: &Device,
    ) -> Self {
        let action_dim = log_std_init.len();
        assert!(state_std <= action_dim, "more log σ offsets than actions");
        let init: Vec<f32> = log_std_init.iter().map(|&x| x as f32).collect();
        let outputs = action_dim + state_std;
        Self {
            mlp: Mlp::new(obs_dim, hidden, outputs, POLICY_HEAD_GAIN, rng, device),
            log_std: Param::from_tensor(Tensor::from_data(
                TensorData::new(init, [action_dim]),
                device,
            )),
            state_std,
        }
    }

    /// Action means, `[batch, action_dim]`.
    pub fn mean(&self, obs: Tensor<2>) -> Tensor<2> {
        self.mean_and_log_std(obs).0
    }

    /// Action means and each row's log σ, both `[batch, action_dim]`.
    pub fn mean_and_log_std(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let out = self.mlp.forward(obs);
        let [rows, outputs] = out.dims();
        let dim = outputs - self.state_std;
        let log_std = self.log_std.val().reshape([1, dim]).repeat_dim(0, rows);
        if self.state_std == 0 {
            return (out, log_std);
        }
        let mean = out.clone().slice([0..rows, 0..dim]);
        let offset = out.slice([0..rows, dim..outputs]);
        let state_std = self.state_std;
        let offset_cols = (log_std.clone().slice([0..rows, 0..state_std]) + offset)
            .clamp(dist::ROW_LOG_STD_MIN, dist::ROW_LOG_STD_MAX);
        if state_std == dim {
            return (mean, offset_cols);
        }
        let learned_cols = log_std.slice([0..rows, state_std..dim]);
        (mean, Tensor::cat(vec![offset_cols, learned_cols], 1))
    }
}

/// Policy network for N independent binary choices (the central AUV's selection): one logit each,
/// optionally offset towards a prior's choices.
#[derive(Module, Debug)]
pub struct BernoulliActor {
    /// Maps observations to logits.
    pub mlp: Mlp,
    /// Offset of each logit towards a prior's choice (0: no prior). When positive, the last
    /// `choices` input columns hold the prior's choices (0/1) and choice i's logit is the
    /// network's plus `prior_logit·(2·prior_i − 1)`.
    #[module(skip)]
    pub prior_logit: f64,
    /// Whether the choices exclude each other: the logits are those of one categorical choice
    /// among `choices` (the team-size selector), not of `choices` independent Bernoulli ones.
    #[module(skip)]
    pub one_of: bool,
}

impl BernoulliActor {
    /// A new selector over `choices` binary decisions, with logits offset by `prior_logit`
    /// towards the prior's choices in the last `choices` inputs (0: no prior).
    pub fn new(
        obs_dim: usize,
        hidden: &[usize],
        choices: usize,
        prior_logit: f64,
        rng: &mut impl Rng,
        device: &Device,
    ) -> Self {
        Self {
            mlp: Mlp::new(obs_dim, hidden, choices, POLICY_HEAD_GAIN, rng, device),
            prior_logit,
            one_of: false,
        }
    }

    /// This network's logits read as one categorical choice among its outputs.
    pub fn one_of(mut self) -> Self {
        self.one_of = true;
        self
    }

    /// Logits, `[batch, choices]`.
    pub fn logits(&self, obs: Tensor<2>) -> Tensor<2> {
        self.residual_and_logits(obs).1
    }

    /// The network's own logits (the residual on the prior) and the logits with the prior's
    /// offset, both `[batch, choices]` (equal without a prior).
    pub fn residual_and_logits(&self, obs: Tensor<2>) -> (Tensor<2>, Tensor<2>) {
        let residual = self.mlp.forward(obs.clone());
        if self.prior_logit == 0.0 {
            return (residual.clone(), residual);
        }
        let logits = offset_towards_prior(residual.clone(), obs, self.prior_logit);
        (residual, logits)
    }
}

/// `z` (`[batch, choices]`) offset by ±`g` towards the prior's choices, which are the last
/// `choices` columns of `obs` (0/1): `z + g·(2·prior − 1)`. The team prior of both learners.
pub fn offset_towards_prior(z: Tensor<2>, obs: Tensor<2>, g: f64) -> Tensor<2> {
    let [batch, dim] = obs.dims();
    let choices = z.dims()[1];
    let prior = obs.slice([0..batch, dim - choices..dim]);
    z + prior.mul_scalar(2.0 * g).sub_scalar(g)
}

/// A state-value network, `[batch, input] → [batch]`.
#[derive(Module, Debug)]
pub struct Critic {
    /// Maps states to one value.
    pub mlp: Mlp,
}

impl Critic {
    /// A new critic over `input` features.
    pub fn new(input: usize, hidden: &[usize], rng: &mut impl Rng, device: &Device) -> Self {
        Self {
            mlp: Mlp::new(input, hidden, 1, VALUE_HEAD_GAIN, rng, device),
        }
    }

    /// The same network on plain buffers.
    pub fn to_dense(&self) -> Result<DenseNet> {
        self.mlp.to_dense()
    }

    /// This network holding the parameters of `net`, for a checkpoint record.
    pub fn with_dense(&self, net: &DenseNet) -> Self {
        Self {
            mlp: self.mlp.with_dense(net),
        }
    }

    /// Values, `[batch]`.
    pub fn value(&self, state: Tensor<2>) -> Tensor<1> {
        let v = self.mlp.forward(state);
        let batch = v.dims()[0];
        v.reshape([batch])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn orthogonal_rows_or_columns() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for (r, c) in [(6, 3), (3, 6), (4, 4)] {
            let w = orthogonal(r, c, 2.0, &mut rng);
            let m = DMatrix::from_row_slice(r, c, &w.iter().map(|&x| x as f64).collect::<Vec<_>>());
            let gram = if r >= c {
                m.transpose() * &m
            } else {
                &m * m.transpose()
            };
            let eye = DMatrix::<f64>::identity(gram.nrows(), gram.ncols()) * 4.0;
            assert!((gram - eye).abs().max() < 1e-5);
        }
    }

    #[test]
    fn shapes() {
        let device = Device::flex();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
        let actor = GaussianActor::new(5, &[8, 8], &[-0.5; 3], &mut rng, &device);
        let x = Tensor::<2>::zeros([7, 5], &device);
        assert_eq!(actor.mean(x.clone()).dims(), [7, 3]);
        let critic = Critic::new(5, &[8], &mut rng, &device);
        assert_eq!(critic.value(x).dims(), [7]);
    }

    // The prior's offset is ±prior_logit on top of the network's logits, read from the last
    // `choices` inputs.
    #[test]
    fn the_prior_offsets_each_logit_towards_its_choice() {
        let device = Device::flex();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut plain = BernoulliActor::new(5, &[8], 2, 0.0, &mut rng, &device);
        let x = Tensor::<2>::from_data(
            TensorData::new(vec![0.3f32, -1.0, 2.0, 1.0, 0.0], [1, 5]),
            &device,
        );
        let base: Vec<f32> = plain.logits(x.clone()).into_data().try_to_vec().unwrap();
        plain.prior_logit = 1.5;
        let got: Vec<f32> = plain.logits(x).into_data().try_to_vec().unwrap();
        assert!(
            (got[0] - (base[0] + 1.5)).abs() < 1e-6,
            "{got:?} vs {base:?}"
        );
        assert!(
            (got[1] - (base[1] - 1.5)).abs() < 1e-6,
            "{got:?} vs {base:?}"
        );
    }
}
