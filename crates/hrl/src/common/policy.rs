//! What PPO needs of a policy network: the log-probability of given actions and the entropy,
//! for the AUVs' Gaussian actor and the central AUV's Bernoulli selector.

use burn::module::Module;
use burn::tensor::Tensor;

use crate::dist;
use crate::nets::{BernoulliActor, GaussianActor};

/// What a policy network says about a minibatch's actions.
pub struct Scores {
    /// Log-probabilities of the actions: `[B]` of whole actions, or, when scored per choice,
    /// `[B·A]` of each of the A dimensions (row-major: row b's dimension a at b·A + a).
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

/// A policy network PPO can train: it scores given actions.
pub trait PolicyNet: Module + Clone {
    /// The [`Scores`] of `actions` given `obs`; `mask` marks the real rows and `active` is their
    /// number. `per_choice` scores each action dimension on its own (the dimensions are
    /// independent under both distributions), for PPO with one advantage per dimension.
    fn score(
        &self,
        obs: Tensor<2>,
        actions: Tensor<2>,
        mask: Tensor<1>,
        active: f64,
        per_choice: bool,
    ) -> Scores;
}

impl PolicyNet for GaussianActor {
    fn score(
        &self,
        obs: Tensor<2>,
        actions: Tensor<2>,
        mask: Tensor<1>,
        active: f64,
        per_choice: bool,
    ) -> Scores {
        let log_std = self.log_std.val();
        let mean = self.mean(obs);
        let [batch, dim] = mean.dims();
        let first = mean.clone().slice([0..batch, 0..1]);
        let first_square = masked_square(first, mask.clone(), active);
        let mean_square = masked_square(mean.clone(), mask, active);
        let log_prob = if per_choice {
            dist::gaussian_dim_log_probs(mean, log_std.clone(), actions).reshape([batch * dim])
        } else {
            dist::gaussian_log_prob(mean, log_std.clone(), actions)
        };
        Scores {
            log_prob,
            entropy: dist::gaussian_entropy(log_std),
            mean_square: Some(mean_square),
            first_square: Some(first_square),
        }
    }
}

impl PolicyNet for BernoulliActor {
    fn score(
        &self,
        obs: Tensor<2>,
        actions: Tensor<2>,
        mask: Tensor<1>,
        active: f64,
        per_choice: bool,
    ) -> Scores {
        let (residual, logits) = self.residual_and_logits(obs);
        let log_prob = if per_choice {
            let [batch, n] = logits.dims();
            dist::bernoulli_choice_log_probs(logits.clone(), actions).reshape([batch * n])
        } else {
            dist::bernoulli_log_prob(logits.clone(), actions)
        };
        let entropy = (dist::bernoulli_entropy(logits) * mask.clone())
            .sum()
            .div_scalar(active);
        let mean_square = masked_square(residual, mask, active);
        Scores {
            log_prob,
            entropy,
            mean_square: Some(mean_square),
            first_square: None,
        }
    }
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
            let s = a.score(obs(), actions(), mask(), 2.0, false);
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
