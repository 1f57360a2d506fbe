//! What PPO needs of a policy network: the log-probability of given actions and the entropy,
//! for the AUVs' Gaussian actor and the central AUV's Bernoulli selector.

use burn::module::Module;
use burn::tensor::Tensor;

use crate::dist;
use crate::nets::{BernoulliActor, GaussianActor};

/// A policy network PPO can train: it scores given actions.
pub trait PolicyNet: Module + Clone {
    /// Log-probabilities `[B]` of `actions` given `obs`, and the mean entropy over the rows
    /// where `mask` is 1 (`[1]`); `active` is the number of such rows.
    fn log_prob_and_entropy(
        &self,
        obs: Tensor<2>,
        actions: Tensor<2>,
        mask: Tensor<1>,
        active: f64,
    ) -> (Tensor<1>, Tensor<1>);
}

impl PolicyNet for GaussianActor {
    fn log_prob_and_entropy(
        &self,
        obs: Tensor<2>,
        actions: Tensor<2>,
        _mask: Tensor<1>,
        _active: f64,
    ) -> (Tensor<1>, Tensor<1>) {
        let log_std = self.log_std.val();
        let lp = dist::gaussian_log_prob(self.mean(obs), log_std.clone(), actions);
        (lp, dist::gaussian_entropy(log_std))
    }
}

impl PolicyNet for BernoulliActor {
    fn log_prob_and_entropy(
        &self,
        obs: Tensor<2>,
        actions: Tensor<2>,
        mask: Tensor<1>,
        active: f64,
    ) -> (Tensor<1>, Tensor<1>) {
        let logits = self.logits(obs);
        let lp = dist::bernoulli_log_prob(logits.clone(), actions);
        let h = (dist::bernoulli_entropy(logits) * mask)
            .sum()
            .div_scalar(active);
        (lp, h)
    }
}
