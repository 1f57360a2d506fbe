//! PPO's settings of one level (the `[train.high]` and `[train.low]` tables of a config).

use serde::{Deserialize, Serialize};

/// PPO hyperparameters of one level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Actor learning rate (Table II: 3e-5; 3e-4 here, see `docs/ALGORITHMS.md`).
    pub lr_actor: f64,
    /// Critic learning rate (Table II: 5e-5; 5e-4 here).
    pub lr_critic: f64,
    /// Clip range ε of the ratio (Table II: 0.2).
    pub clip: f64,
    /// Clip range of the value update, in normalized units (0.2).
    pub value_clip: f64,
    /// Weight of the entropy bonus.
    pub entropy_coef: f64,
    /// Weight of the value loss.
    pub value_coef: f64,
    /// Weight of the residual's squared norm in the actor loss (0: none): the Gaussian's mean
    /// (with the flight prior, a residual on the heuristic's action) or the selector network's
    /// logits (with the team prior, a residual on the heuristic's team). It pulls the policy back
    /// towards the prior where the reward does not push it away (see `docs/ALGORITHMS.md`).
    pub mean_reg: f64,
    /// The AUVs' level only: the regularizer's weight on the raw power (the Gaussian's first
    /// dimension) in place of `mean_reg`, which then weighs the thrust alone; absent:
    /// `mean_reg` on every dimension. Measured: a free power residual uploads slower than the
    /// heuristic and costs η; held at 10, it does not (see `docs/ALGORITHMS.md`, "The power's
    /// residual").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub power_mean_reg: Option<f64>,
    /// Largest global gradient norm of each network (10, as the official MAPPO code).
    pub max_grad_norm: f64,
    /// Passes over the batch per update.
    pub epochs: usize,
    /// Rows per minibatch.
    pub minibatch: usize,
    /// Adam ε (1e-5).
    pub adam_eps: f64,
    /// Early stop of an update (SB3's `target_kl`): once a minibatch's approximate KL of the
    /// policy from the one that collected the batch exceeds 1.5 × this, the update's remaining
    /// minibatches and epochs are skipped (the step that crossed it is kept). Absent: every
    /// epoch runs. Left out of the written settings when absent, so that earlier runs keep
    /// their settings hash.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub target_kl: Option<f64>,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            lr_actor: 3e-4,
            lr_critic: 5e-4,
            clip: 0.2,
            value_clip: 0.2,
            entropy_coef: 0.01,
            value_coef: 1.0,
            mean_reg: 0.0,
            power_mean_reg: None,
            max_grad_norm: 10.0,
            epochs: 5,
            minibatch: 512,
            adam_eps: 1e-5,
            target_kl: None,
        }
    }
}

impl PpoConfig {
    /// This configuration with both learning rates multiplied by `scale` (the schedule of
    /// `TrainConfig::lr_scale`).
    pub fn with_lr_scale(&self, scale: f64) -> Self {
        Self {
            lr_actor: self.lr_actor * scale,
            lr_critic: self.lr_critic * scale,
            ..self.clone()
        }
    }

    /// Whether an update stops after a minibatch whose approximate KL is `approx_kl`
    /// (see [`target_kl`](Self::target_kl)).
    pub fn stops_at(&self, approx_kl: Option<f64>) -> bool {
        match (self.target_kl, approx_kl) {
            (Some(target), Some(kl)) => kl > 1.5 * target,
            _ => false,
        }
    }
}
