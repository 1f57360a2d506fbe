//! What PPO needs of a policy network, for the AUVs' Gaussian actor and the central AUV's
//! Bernoulli selector: its plain-buffer twin, which the update and the policy call run on
//! ([`DensePolicy`]), and the log-probability of given actions and the entropy on burn's
//! tensors ([`PolicyNet`]), the reference the hand-written gradients are tested against.

use burn::module::Module;
use burn::tensor::Tensor;

use crate::dense::{BernoulliHead, DenseNet, GaussianHead, Head};
use crate::dist;
use crate::nets::{BernoulliActor, GaussianActor};
use crate::tensor_io::read_f32;

/// A burn policy module and its plain-buffer twin: the network and the head.
pub trait DensePolicy: Module + burn::module::ModuleDisplay + Clone {
    /// The head on the network's output.
    type Head: Head;
    /// The twin of this module.
    fn to_dense(&self) -> (DenseNet, Self::Head);
    /// This module holding the values of `net` and `head` (for a checkpoint record).
    fn with_dense(&self, net: &DenseNet, head: &Self::Head) -> Self;
}

impl DensePolicy for GaussianActor {
    type Head = GaussianHead;
    fn to_dense(&self) -> (DenseNet, GaussianHead) {
        let log_std = read_f32(self.log_std.val(), "actor log-std").unwrap_or_default();
        (self.mlp.to_dense(), GaussianHead { log_std })
    }
    fn with_dense(&self, net: &DenseNet, head: &GaussianHead) -> Self {
        let device = self.log_std.val().device();
        let dim = head.log_std.len();
        Self {
            mlp: self.mlp.with_dense(net),
            log_std: burn::module::Param::from_tensor(Tensor::from_data(
                burn::tensor::TensorData::new(head.log_std.clone(), [dim]),
                &device,
            )),
        }
    }
}

impl DensePolicy for BernoulliActor {
    type Head = BernoulliHead;
    fn to_dense(&self) -> (DenseNet, BernoulliHead) {
        let head = BernoulliHead {
            prior_logit: self.prior_logit,
        };
        (self.mlp.to_dense(), head)
    }
    fn with_dense(&self, net: &DenseNet, head: &BernoulliHead) -> Self {
        Self {
            mlp: self.mlp.with_dense(net),
            prior_logit: head.prior_logit,
        }
    }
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
        let log_std = self.log_std.val();
        let mean = self.mean(b.obs);
        let rows = mean.dims()[0];
        let first = mean.clone().slice([0..rows, 0..1]);
        let first_square = masked_square(first, b.mask.clone(), b.active);
        let mean_square = masked_square(mean.clone(), b.mask, b.active);
        let parts = dist::gaussian_dim_log_probs(mean, log_std.clone(), b.actions);
        Scores {
            log_prob: joint(parts),
            entropy: dist::gaussian_entropy(log_std),
            mean_square: Some(mean_square),
            first_square: Some(first_square),
        }
    }
}

impl PolicyNet for BernoulliActor {
    fn score(&self, b: ScoreBatch) -> Scores {
        let (residual, logits) = self.residual_and_logits(b.obs);
        let parts = dist::bernoulli_choice_log_probs(logits.clone(), b.actions);
        let entropy = (dist::bernoulli_entropy(logits) * b.mask.clone())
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
    use burn::tensor::{Device, TensorData};
    use rand::SeedableRng;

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
