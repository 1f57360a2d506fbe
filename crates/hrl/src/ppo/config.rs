//! PPO's settings of one level (the `[train.high]` and `[train.low]` tables of a config).

use serde::{Deserialize, Serialize};

use crate::learning_rates::LearningRates;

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
    /// Whether each update scales its advantages to zero mean and unit variance (true, as the
    /// official MAPPO code); false feeds the GAE advantages in the reward's own units, as
    /// BenchMARL's MAPPO. Left out of the written settings at its default.
    #[serde(skip_serializing_if = "is_true")]
    pub normalize_advantages: bool,
    /// Whether the critic predicts returns scaled by a running mean and variance
    /// ([`ValueNorm`](crate::valuenorm::ValueNorm), true, as the official MAPPO code); false:
    /// the critic predicts the returns themselves, as BenchMARL's MAPPO. Left out of the written
    /// settings at its default.
    #[serde(skip_serializing_if = "is_true")]
    pub normalize_values: bool,
}

/// Whether a flag is on (a setting left out of the written settings at its default).
fn is_true(b: &bool) -> bool {
    *b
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
            normalize_advantages: true,
            normalize_values: true,
        }
    }
}

impl LearningRates for PpoConfig {
    fn rates_mut(&mut self) -> [&mut f64; 2] {
        [&mut self.lr_actor, &mut self.lr_critic]
    }
}
