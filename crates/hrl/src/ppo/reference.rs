//! The tests' reference for the hand-written losses and gradients: the distributions on burn's
//! tensors and each policy's scores of given actions ([`PolicyNet`]), which burn's autodiff
//! differentiates (`autodiff_check.rs`). Built for tests only; the learners run on the plain
//! forms of `nets::dist` and the heads.

use burn::module::Module;
use burn::tensor::Tensor;
use burn::tensor::activation::{log_sigmoid, log_softmax, sigmoid};

use crate::nets::{BernoulliActor, GaussianActor};

/// ½ ln(2π).
const HALF_LN_2PI: f64 = 0.918_938_533_204_672_7;

/// Log-density of `actions` under N(mean, diag(exp(log_std))²), summed over dimensions:
/// Σ_i [−½((a_i − μ_i)/σ_i)² − ln σ_i − ½ ln 2π]. Shapes `[B, A]`, `[B, A]`, `[A]` → `[B]`.
pub fn tensor_gaussian_log_prob(
    mean: Tensor<2>,
    log_std: Tensor<1>,
    actions: Tensor<2>,
) -> Tensor<1> {
    let batch = mean.dims()[0];
    tensor_gaussian_dim_log_probs(mean, log_std, actions)
        .sum_dim(1)
        .reshape([batch])
}

/// Log-density of each dimension of `actions`, −½((a_i − μ_i)/σ_i)² − ln σ_i − ½ ln 2π, not
/// summed: `[B, A]`.
pub fn tensor_gaussian_dim_log_probs(
    mean: Tensor<2>,
    log_std: Tensor<1>,
    actions: Tensor<2>,
) -> Tensor<2> {
    let [rows, dim] = mean.dims();
    let log_std = log_std.reshape([1, dim]).repeat_dim(0, rows);
    tensor_gaussian_row_log_probs(mean, log_std, actions)
}

/// [`tensor_gaussian_dim_log_probs`] with a log σ per row (`[B, A]`, the state-dependent
/// power's): `[B, A]`.
pub fn tensor_gaussian_row_log_probs(
    mean: Tensor<2>,
    log_std: Tensor<2>,
    actions: Tensor<2>,
) -> Tensor<2> {
    let z = (actions - mean) * log_std.clone().neg().exp();
    z.square().mul_scalar(-0.5) - log_std - HALF_LN_2PI
}

/// Entropy of the diagonal Gaussian, Σ_i (ln σ_i + ½ ln 2πe), the same for every row: `[1]`.
pub fn tensor_gaussian_entropy(log_std: Tensor<1>) -> Tensor<1> {
    let dim = log_std.dims()[0];
    log_std.sum().add_scalar(dim as f64 * (HALF_LN_2PI + 0.5))
}

/// Log-probability of binary `actions` (0/1) under independent Bernoullis with `logits`,
/// summed over choices: Σ a ln σ(l) + (1 − a) ln σ(−l). `[B, N]` → `[B]`.
pub fn tensor_bernoulli_log_prob(logits: Tensor<2>, actions: Tensor<2>) -> Tensor<1> {
    let batch = logits.dims()[0];
    tensor_bernoulli_choice_log_probs(logits, actions)
        .sum_dim(1)
        .reshape([batch])
}

/// Log-probability of each binary choice, a ln σ(l) + (1 − a) ln σ(−l), not summed: `[B, N]`.
pub fn tensor_bernoulli_choice_log_probs(logits: Tensor<2>, actions: Tensor<2>) -> Tensor<2> {
    let on = log_sigmoid(logits.clone());
    let off = log_sigmoid(logits.neg());
    actions.clone() * on + (actions.neg().add_scalar(1.0)) * off
}

/// Entropy of independent Bernoullis, summed over choices. `[B, N]` → `[B]`.
pub fn tensor_bernoulli_entropy(logits: Tensor<2>) -> Tensor<1> {
    let batch = logits.dims()[0];
    let p = sigmoid(logits.clone());
    let on = log_sigmoid(logits.clone());
    let off = log_sigmoid(logits.neg());
    let h = (p.clone() * on + p.neg().add_scalar(1.0) * off).neg();
    h.sum_dim(1).reshape([batch])
}

/// Log-probability of one-hot choices `actions` under softmax(`logits`): Σⱼ aⱼ ln pⱼ.
/// `[B, N]`, `[B, N]` → `[B]`.
pub fn tensor_categorical_log_prob(logits: Tensor<2>, actions: Tensor<2>) -> Tensor<1> {
    let batch = logits.dims()[0];
    (actions * log_softmax(logits, 1))
        .sum_dim(1)
        .reshape([batch])
}

/// Entropy of softmax(`logits`), −Σⱼ pⱼ ln pⱼ. `[B, N]` → `[B]`.
pub fn tensor_categorical_entropy(logits: Tensor<2>) -> Tensor<1> {
    let batch = logits.dims()[0];
    let log_p = log_softmax(logits, 1);
    (log_p.clone().exp() * log_p)
        .sum_dim(1)
        .reshape([batch])
        .neg()
}

/// What a policy network says about a minibatch's actions.
pub struct Scores {
    /// Log-probabilities of the actions, `[B]`.
    pub log_prob: Tensor<1>,
    /// The mean entropy over the rows where the mask is 1, `[1]`.
    pub entropy: Tensor<1>,
    /// The size of a residual on a prior, `[1]`: the Gaussian's squared mean or the Bernoulli
    /// network's squared logits (without the prior's offset), summed over the action's
    /// dimensions and averaged over the masked rows; `None` when not computed.
    pub mean_square: Option<Tensor<1>>,
    /// The first action dimension's part of `mean_square` (the Gaussian's raw power), `[1]`;
    /// `None` for the selector.
    pub first_square: Option<Tensor<1>>,
}

/// A minibatch to score: `obs` and `actions` row by row, `mask` marking the real rows (`active`
/// of them).
pub struct ScoreBatch {
    /// Policy inputs, `[B, obs]`.
    pub obs: Tensor<2>,
    /// Raw actions as sampled, `[B, A]`.
    pub actions: Tensor<2>,
    /// 1 for real rows, 0 for padding, `[B]`.
    pub mask: Tensor<1>,
    /// The number of real rows.
    pub active: f64,
}

/// A policy network PPO can train: it scores given actions.
pub trait PolicyNet: Module + Clone {
    /// The [`Scores`] of the batch's actions given its inputs.
    fn score(&self, batch: ScoreBatch) -> Scores;
}

impl PolicyNet for GaussianActor {
    fn score(&self, b: ScoreBatch) -> Scores {
        let (mean, log_std) = self.mean_and_log_std(b.obs);
        let [rows, dim] = mean.dims();
        let first = mean.clone().slice([0..rows, 0..1]);
        let first_square = masked_square(first, b.mask.clone(), b.active);
        let mean_square = masked_square(mean.clone(), b.mask.clone(), b.active);
        let parts = tensor_gaussian_row_log_probs(mean, log_std.clone(), b.actions);
        // Σᵢ ln σᵢ of each row, averaged over the real rows (every row's when σ is a parameter).
        let log_std_sum = (log_std.sum_dim(1).reshape([rows]) * b.mask)
            .sum()
            .div_scalar(b.active);
        Scores {
            log_prob: joint(parts),
            entropy: log_std_sum.add_scalar(dim as f64 * (HALF_LN_2PI + 0.5)),
            mean_square: Some(mean_square),
            first_square: Some(first_square),
        }
    }
}

impl PolicyNet for BernoulliActor {
    fn score(&self, b: ScoreBatch) -> Scores {
        let (residual, logits) = self.residual_and_logits(b.obs);
        let parts = tensor_bernoulli_choice_log_probs(logits.clone(), b.actions);
        let entropy = (tensor_bernoulli_entropy(logits) * b.mask.clone())
            .sum()
            .div_scalar(b.active);
        Scores {
            log_prob: joint(parts),
            entropy,
            mean_square: Some(masked_square(residual, b.mask, b.active)),
            first_square: None,
        }
    }
}

/// The whole action's log-probability `[B]` from the per-dimension ones `[B, A]` (the
/// dimensions are independent under both distributions).
fn joint(parts: Tensor<2>) -> Tensor<1> {
    let [rows, _] = parts.dims();
    parts.sum_dim(1).reshape([rows])
}

/// `x`'s squares summed over its columns and averaged over the rows where `mask` is 1
/// (`active` of them), `[1]`.
fn masked_square(x: Tensor<2>, mask: Tensor<1>, active: f64) -> Tensor<1> {
    (x.square().sum_dim(1).squeeze_dim::<1>(1) * mask)
        .sum()
        .div_scalar(active)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dist;
    use burn::tensor::{Device, TensorData};
    use rand::SeedableRng;

    fn t2(v: Vec<f32>, r: usize, c: usize) -> Tensor<2> {
        Tensor::from_data(TensorData::new(v, [r, c]), &Device::flex())
    }
    fn t1(v: Vec<f32>) -> Tensor<1> {
        let n = v.len();
        Tensor::from_data(TensorData::new(v, [n]), &Device::flex())
    }
    fn vec1(t: Tensor<1>) -> Vec<f32> {
        t.into_data().try_to_vec::<f32>().unwrap()
    }

    // The closed forms of `nets::dist`'s tests: a = 1.5, μ = 0.5, σ = e^{0.2} and a = μ = 0,
    // σ = 1 give ln p = −1.454099 − 0.918939; the entropy of log σ = 0.2, 0 is
    // 0.2 + 2·1.418939 = 3.037877.
    #[test]
    fn the_tensor_gaussian_matches_the_plain_one_and_the_closed_form() {
        let lp = vec1(tensor_gaussian_log_prob(
            t2(vec![0.5, 0.0], 1, 2),
            t1(vec![0.2, 0.0]),
            t2(vec![1.5, 0.0], 1, 2),
        ));
        assert!(
            (lp[0] as f64 - (-1.454_099 - 0.918_939)).abs() < 1e-5,
            "{lp:?}"
        );
        let plain = dist::gaussian_log_prob(&[0.5, 0.0], &[0.2, 0.0], &[1.5, 0.0]);
        assert!((plain - lp[0] as f64).abs() < 1e-5);
        let h = vec1(tensor_gaussian_entropy(t1(vec![0.2, 0.0])));
        assert!((h[0] - 3.037_877).abs() < 1e-5);
    }

    // logit 0: ln ½; logit 2 on: ln σ(2) = −0.126928; off: ln σ(−2) = −2.126928; the entropy at
    // logit 0 is ln 2.
    #[test]
    fn the_tensor_bernoulli_matches_the_plain_one_and_the_closed_form() {
        let lp = vec1(tensor_bernoulli_log_prob(
            t2(vec![0.0, 2.0, 2.0], 1, 3),
            t2(vec![1.0, 1.0, 0.0], 1, 3),
        ));
        let want = (0.5f64).ln() - 0.126_928 - 2.126_928;
        assert!((lp[0] as f64 - want).abs() < 1e-5, "{lp:?}");
        let plain = dist::bernoulli_log_prob(&[0.0, 2.0, 2.0], &[true, true, false]);
        assert!((plain - want).abs() < 1e-5);
        let h = vec1(tensor_bernoulli_entropy(t2(vec![0.0], 1, 1)));
        assert!((h[0] as f64 - 2f64.ln()).abs() < 1e-6);
    }

    // The selector's regularized size is its network's logits, not the prior's offset: with the
    // prior on, the offset logits differ from the residual but the squared size does not.
    #[test]
    fn the_selector_residual_excludes_the_prior_offset() {
        let device = Device::flex();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let mut actor = BernoulliActor::new(4, &[8], 2, 0.0, &mut rng, &device);
        let obs = || {
            Tensor::<2>::from_data(
                TensorData::new(vec![0.5f32, -0.4, 1.0, 0.0, -0.2, 0.9, 0.0, 1.0], [2, 4]),
                &device,
            )
        };
        let actions = || Tensor::<2>::from_data(TensorData::new(vec![1.0f32; 4], [2, 2]), &device);
        let mask = || Tensor::<1>::from_data(TensorData::new(vec![1.0f32, 1.0], [2]), &device);
        let size = |a: &BernoulliActor| {
            let s = a.score(ScoreBatch {
                obs: obs(),
                actions: actions(),
                mask: mask(),
                active: 2.0,
            });
            s.mean_square
                .unwrap()
                .into_data()
                .try_to_vec::<f32>()
                .unwrap()[0]
        };
        let logits: Vec<f32> = actor.logits(obs()).into_data().try_to_vec().unwrap();
        let want =
            (logits[0].powi(2) + logits[1].powi(2) + logits[2].powi(2) + logits[3].powi(2)) / 2.0;
        let plain = size(&actor);
        assert!((plain - want).abs() < 1e-6, "{plain} vs {want}");
        actor.prior_logit = 2.0;
        assert!((size(&actor) - plain).abs() < 1e-7);
        let offset: Vec<f32> = actor.logits(obs()).into_data().try_to_vec().unwrap();
        assert!((offset[0] - logits[0] - 2.0).abs() < 1e-6, "{offset:?}");
    }
}
