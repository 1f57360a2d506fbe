//! What PPO needs of a policy network: the log-probability of given actions and the entropy,
//! for the AUVs' Gaussian actor and the central AUV's Bernoulli selector.

use burn::module::Module;
use burn::tensor::Tensor;

use crate::dist;
use crate::nets::{BernoulliActor, GaussianActor};

/// What a policy network says about a minibatch's actions.
pub struct Scores {
    /// Log-probabilities `[B]` of the actions.
    pub log_prob: Tensor<1>,
    /// The mean entropy over the rows where the mask is 1, `[1]`.
    pub entropy: Tensor<1>,
    /// The Gaussian's squared mean, summed over the action's dimensions and averaged over the
    /// masked rows, `[1]` (`None` for a policy without a mean): the size of a residual on a
    /// prior.
    pub mean_square: Option<Tensor<1>>,
}

/// A policy network PPO can train: it scores given actions.
pub trait PolicyNet: Module + Clone {
    /// The [`Scores`] of `actions` given `obs`; `mask` marks the real rows and `active` is their
    /// number.
    fn score(&self, obs: Tensor<2>, actions: Tensor<2>, mask: Tensor<1>, active: f64) -> Scores;
}

impl PolicyNet for GaussianActor {
    fn score(&self, obs: Tensor<2>, actions: Tensor<2>, mask: Tensor<1>, active: f64) -> Scores {
        let log_std = self.log_std.val();
        let mean = self.mean(obs);
        let mean_square = (mean.clone().square().sum_dim(1).squeeze_dim::<1>(1) * mask)
            .sum()
            .div_scalar(active);
        Scores {
            log_prob: dist::gaussian_log_prob(mean, log_std.clone(), actions),
            entropy: dist::gaussian_entropy(log_std),
            mean_square: Some(mean_square),
        }
    }
}

impl PolicyNet for BernoulliActor {
    fn score(&self, obs: Tensor<2>, actions: Tensor<2>, mask: Tensor<1>, active: f64) -> Scores {
        let logits = self.logits(obs);
        let log_prob = dist::bernoulli_log_prob(logits.clone(), actions);
        let entropy = (dist::bernoulli_entropy(logits) * mask)
            .sum()
            .div_scalar(active);
        Scores {
            log_prob,
            entropy,
            mean_square: None,
        }
    }
}
