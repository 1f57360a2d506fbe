//! PPO's settings of one level (the `[train.high]` and `[train.low]` tables of a config).

use std::ops::Range;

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
    /// Rows per minibatch (at most; see `min_minibatches`).
    pub minibatch: usize,
    /// The fewest minibatches per epoch: when the update's rows are fewer than this many
    /// minibatches of `minibatch` rows, each epoch splits them into this many near-equal
    /// minibatches instead (above it, into as many as `minibatch` rows give, near-equal too).
    /// The AUVs' rows per round grow with the team (every selected AUV's
    /// slices), so with `minibatch` alone a fleet that sends lone AUVs takes a fraction of the
    /// gradient steps per round of one that sends teams of five; the floor gives small teams
    /// the steps of larger ones. With a `minibatch` above any round's rows it is the fixed
    /// count of MAPPO's reference code (`num_mini_batch`). Absent: `minibatch` rows alone
    /// (left out of the written settings).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_minibatches: Option<usize>,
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
            min_minibatches: None,
            adam_eps: 1e-5,
            normalize_advantages: true,
            normalize_values: true,
        }
    }
}

impl PpoConfig {
    /// The row ranges of one epoch's minibatches over `rows` rows: consecutive runs of
    /// `minibatch` rows (the last one shorter); with `min_minibatches`, the larger of that
    /// count and the number of `minibatch`-row runs, as runs whose lengths differ by at most one
    /// (never more runs than rows).
    pub fn minibatch_ranges(&self, rows: usize) -> Vec<Range<usize>> {
        let size = self.minibatch.max(1);
        match self.min_minibatches {
            Some(least) => {
                let parts = least.max(rows.div_ceil(size)).clamp(1, rows.max(1));
                (0..parts)
                    .map(|i| i * rows / parts..(i + 1) * rows / parts)
                    .filter(|r| !r.is_empty())
                    .collect()
            }
            None => (0..rows)
                .step_by(size)
                .map(|start| start..(start + size).min(rows))
                .collect(),
        }
    }
}

impl LearningRates for PpoConfig {
    fn rates_mut(&mut self) -> [&mut f64; 2] {
        [&mut self.lr_actor, &mut self.lr_critic]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ranges cover `rows` in order, without gaps or overlaps.
    fn assert_tiles(ranges: &[Range<usize>], rows: usize) {
        let mut next = 0;
        for r in ranges {
            assert_eq!(r.start, next, "{ranges:?}");
            assert!(!r.is_empty(), "{ranges:?}");
            next = r.end;
        }
        assert_eq!(next, rows, "{ranges:?}");
    }

    #[test]
    fn fixed_rows_give_runs_of_that_length_and_a_shorter_last() {
        let cfg = PpoConfig {
            minibatch: 4,
            ..PpoConfig::default()
        };
        assert_eq!(cfg.minibatch_ranges(10), vec![0..4, 4..8, 8..10]);
        assert!(cfg.minibatch_ranges(0).is_empty());
    }

    // Below the floor the rows split into that many near-equal minibatches; above it into
    // runs of at most `minibatch` rows, as many as without the floor.
    #[test]
    fn the_floor_splits_small_batches_into_that_many_near_equal_parts() {
        for least in 1..9 {
            let cfg = PpoConfig {
                minibatch: 5,
                min_minibatches: Some(least),
                ..PpoConfig::default()
            };
            for rows in 0..60 {
                let ranges = cfg.minibatch_ranges(rows);
                assert_tiles(&ranges, rows);
                let want = least.max(rows.div_ceil(5)).min(rows);
                assert_eq!(ranges.len(), want, "{least} over {rows}");
                let lens: Vec<usize> = ranges.iter().map(|r| r.len()).collect();
                assert!(lens.iter().all(|&l| l <= 5), "{lens:?}");
                let (lo, hi) = (lens.iter().min(), lens.iter().max());
                assert!(hi.zip(lo).is_none_or(|(h, l)| h - l <= 1), "{lens:?}");
            }
        }
    }
}
