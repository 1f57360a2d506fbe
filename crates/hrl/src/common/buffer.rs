//! Rollout buffers: rows of (actor input, critic input, action, log-prob, value) grouped into
//! trajectories, with advantages and returns filled in by GAE when a trajectory closes.
//!
//! H-MAPPO keeps two: a slot buffer for the central AUV (one trajectory per environment, one row
//! per slot) and a slice buffer for the AUVs (one trajectory per environment and selected AUV,
//! one row per slice). AUVs not selected in a slot add no rows, so nothing masked reaches a loss,
//! an entropy or an advantage statistic.

use crate::gae::{GaeStep, gae};
use crate::nets::push_one_hot;

/// Collected rows, flat and row-major.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Samples {
    /// Actor input width.
    pub actor_dim: usize,
    /// Critic input width.
    pub critic_dim: usize,
    /// Action width.
    pub action_dim: usize,
    /// Actor inputs.
    pub actor_obs: Vec<f32>,
    /// Critic inputs.
    pub critic_obs: Vec<f32>,
    /// Raw sampled actions.
    pub actions: Vec<f32>,
    /// Log-probabilities of the actions when sampled.
    pub log_prob: Vec<f32>,
    /// Critic values when sampled, de-normalized.
    pub value: Vec<f64>,
    /// GAE advantages (valid once the row's trajectory closed).
    pub advantage: Vec<f64>,
    /// GAE returns, advantage + value.
    pub returns: Vec<f64>,
}

impl Samples {
    /// An empty store for rows of the given widths.
    pub fn new(widths: Widths) -> Self {
        Self {
            actor_dim: widths.actor,
            critic_dim: widths.critic,
            action_dim: widths.action,
            ..Self::default()
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.value.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.value.is_empty()
    }

    /// Drops every row, keeping the capacity.
    pub fn clear(&mut self) {
        self.actor_obs.clear();
        self.critic_obs.clear();
        self.actions.clear();
        self.log_prob.clear();
        self.value.clear();
        self.advantage.clear();
        self.returns.clear();
    }
}

/// The widths of a buffer's rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Widths {
    /// Actor input.
    pub actor: usize,
    /// Critic input.
    pub critic: usize,
    /// Raw action.
    pub action: usize,
}

/// One row to record.
#[derive(Debug, Clone, Copy)]
pub struct Row<'a> {
    /// Actor input (`actor_dim` values).
    pub actor_obs: &'a [f32],
    /// Critic input (`critic_dim` values), or its first part when `critic_one_hot` follows.
    pub critic_obs: &'a [f32],
    /// The rest of the critic input, a one-hot code written out: `(hot index, width)`.
    pub critic_one_hot: Option<(usize, usize)>,
    /// Raw action (`action_dim` values).
    pub action: &'a [f32],
    /// Its log-probability when sampled.
    pub log_prob: f64,
    /// The critic's value of the state, de-normalized.
    pub value: f64,
}

/// Rows grouped into open trajectories, one per key (e.g. environment × agent).
#[derive(Debug, Clone, Default)]
pub struct TrajectoryBuffer {
    /// Every row recorded since the last `clear`.
    pub samples: Samples,
    open: Vec<Vec<(usize, f64)>>,
}

impl TrajectoryBuffer {
    /// A buffer for `keys` parallel trajectories of rows of the given widths.
    pub fn new(keys: usize, widths: Widths) -> Self {
        Self {
            samples: Samples::new(widths),
            open: vec![Vec::new(); keys],
        }
    }

    /// Appends a row to trajectory `key`; its reward follows with [`TrajectoryBuffer::reward`].
    pub fn record(&mut self, key: usize, row: Row<'_>) {
        let s = &mut self.samples;
        debug_assert_eq!(row.actor_obs.len(), s.actor_dim);
        let code_width = row.critic_one_hot.map_or(0, |(_, w)| w);
        debug_assert_eq!(row.critic_obs.len() + code_width, s.critic_dim);
        debug_assert_eq!(row.action.len(), s.action_dim);
        let index = s.len();
        s.actor_obs.extend_from_slice(row.actor_obs);
        s.critic_obs.extend_from_slice(row.critic_obs);
        if let Some((hot, width)) = row.critic_one_hot {
            push_one_hot(&mut s.critic_obs, hot, width);
        }
        s.actions.extend_from_slice(row.action);
        s.log_prob.push(row.log_prob as f32);
        s.value.push(row.value);
        s.advantage.push(0.0);
        s.returns.push(0.0);
        self.open[key].push((index, 0.0));
    }

    /// Sets the reward of trajectory `key`'s last row.
    pub fn reward(&mut self, key: usize, reward: f64) {
        if let Some(last) = self.open[key].last_mut() {
            last.1 = reward;
        }
    }

    /// Adds `reward` to the reward of trajectory `key`'s last row.
    pub fn add_reward(&mut self, key: usize, reward: f64) {
        if let Some(last) = self.open[key].last_mut() {
            last.1 += reward;
        }
    }

    /// Whether trajectory `key` has rows waiting for GAE.
    pub fn is_open(&self, key: usize) -> bool {
        !self.open[key].is_empty()
    }

    /// Closes trajectory `key`: `terminated` (no bootstrap) or cut by a time limit or a buffer
    /// boundary (bootstrap from `bootstrap_value`, de-normalized). Fills advantages and returns.
    pub fn finish(
        &mut self,
        key: usize,
        terminated: bool,
        bootstrap_value: f64,
        gamma: f64,
        lambda: f64,
    ) {
        let rows = std::mem::take(&mut self.open[key]);
        if rows.is_empty() {
            return;
        }
        let values: Vec<f64> = rows.iter().map(|&(i, _)| self.samples.value[i]).collect();
        let steps: Vec<GaeStep> = rows
            .iter()
            .enumerate()
            .map(|(t, &(_, reward))| {
                let last = t + 1 == rows.len();
                GaeStep {
                    reward,
                    value: values[t],
                    terminated: last && terminated,
                    truncated: last && !terminated,
                    next_value: if last { bootstrap_value } else { values[t + 1] },
                }
            })
            .collect();
        let (adv, ret) = gae(&steps, gamma, lambda);
        for (t, &(i, _)) in rows.iter().enumerate() {
            self.samples.advantage[i] = adv[t];
            self.samples.returns[i] = ret[t];
        }
    }

    /// Drops every row; every trajectory must have been finished.
    pub fn clear(&mut self) {
        self.samples.clear();
        self.open.iter_mut().for_each(Vec::clear);
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A buffer of `keys` trajectories of one-wide rows, for the tests of trajectories.
    pub(crate) fn one_wide(keys: usize) -> TrajectoryBuffer {
        let widths = Widths {
            actor: 1,
            critic: 1,
            action: 1,
        };
        TrajectoryBuffer::new(keys, widths)
    }

    /// A one-wide row with critic value `v`, for the tests of trajectories.
    pub(crate) fn row(v: f64) -> Row<'static> {
        Row {
            actor_obs: &[0.0],
            critic_obs: &[0.0],
            critic_one_hot: None,
            action: &[0.0],
            log_prob: 0.0,
            value: v,
        }
    }

    // Two interleaved trajectories give the same advantages as each alone.
    #[test]
    fn interleaved_trajectories_are_independent() {
        let mut b = one_wide(2);
        for t in 0..3 {
            b.record(0, row(t as f64));
            b.reward(0, 1.0);
            b.record(1, row(0.5));
            b.reward(1, -1.0);
        }
        b.finish(0, true, 0.0, 0.9, 0.95);
        b.finish(1, false, 2.0, 0.9, 0.95);
        let mut alone = one_wide(1);
        for t in 0..3 {
            alone.record(0, row(t as f64));
            alone.reward(0, 1.0);
        }
        alone.finish(0, true, 0.0, 0.9, 0.95);
        let a0: Vec<f64> = [0, 2, 4].iter().map(|&i| b.samples.advantage[i]).collect();
        assert_eq!(a0, alone.samples.advantage);
        // The truncated one bootstraps: last δ = −1 + 0.9·2 − 0.5 = 0.3.
        assert!((b.samples.advantage[5] - 0.3).abs() < 1e-12);
        assert!(!b.is_open(0) && !b.is_open(1));
    }
}
