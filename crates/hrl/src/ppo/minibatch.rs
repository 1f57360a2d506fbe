//! PPO's minibatches: rows gathered from the samples in plain numbers, and the advantage
//! normalization over the active rows.

use crate::buffer::Samples;

/// One minibatch in plain numbers, row-major. Rows with `mask = 0` are padding: they change
/// nothing.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Minibatch {
    /// Rows in the minibatch.
    pub rows: usize,
    /// Actor inputs, `rows × actor_dim`.
    pub actor_obs: Vec<f32>,
    /// Critic inputs, `rows × critic_dim`.
    pub critic_obs: Vec<f32>,
    /// Actions as sampled (before any mapping to physical bounds), `rows × action_dim`.
    pub actions: Vec<f32>,
    /// Log-probabilities under the policy that sampled them.
    pub old_log_prob: Vec<f32>,
    /// Advantages, normalized.
    pub advantages: Vec<f32>,
    /// Returns, normalized by the value normalizer.
    pub returns: Vec<f32>,
    /// Critic outputs (normalized) when the data was collected.
    pub old_values: Vec<f32>,
    /// 1 for real rows, 0 for padding.
    pub mask: Vec<f32>,
}

/// Rows `start..end` of a [`Minibatch`], borrowed: what one shard of the update works on.
#[derive(Debug, Clone, Copy)]
pub struct Rows<'a> {
    /// Rows in the range.
    pub rows: usize,
    /// Actor inputs, `rows × actor_dim`.
    pub actor_obs: &'a [f32],
    /// Critic inputs, `rows × critic_dim`.
    pub critic_obs: &'a [f32],
    /// Actions as sampled, `rows × action_dim`.
    pub actions: &'a [f32],
    /// Log-probabilities under the policy that sampled them.
    pub old_log_prob: &'a [f32],
    /// Advantages, normalized.
    pub advantages: &'a [f32],
    /// Returns, normalized.
    pub returns: &'a [f32],
    /// Critic outputs (normalized) when the data was collected.
    pub old_values: &'a [f32],
    /// 1 for real rows, 0 for padding.
    pub mask: &'a [f32],
}

impl Minibatch {
    /// Rows `range` of the minibatch.
    pub fn slice(&self, range: std::ops::Range<usize>) -> Rows<'_> {
        let n = self.rows.max(1);
        let r = &range;
        fn part<'a>(v: &'a [f32], n: usize, r: &std::ops::Range<usize>) -> &'a [f32] {
            let w = v.len() / n;
            &v[r.start * w..r.end * w]
        }
        let part = |v| part(v, n, r);
        Rows {
            rows: range.len(),
            actor_obs: part(&self.actor_obs),
            critic_obs: part(&self.critic_obs),
            actions: part(&self.actions),
            old_log_prob: part(&self.old_log_prob),
            advantages: part(&self.advantages),
            returns: part(&self.returns),
            old_values: part(&self.old_values),
            mask: part(&self.mask),
        }
    }

    /// Every row.
    pub fn all(&self) -> Rows<'_> {
        self.slice(0..self.rows)
    }
}

/// Copies the rows `idx` of `s` into `mb` (all active), with their advantages `adv`, `returns`
/// and `old_values`.
pub fn fill_minibatch(
    mb: &mut Minibatch,
    s: &Samples,
    idx: &[usize],
    adv: &[f64],
    returns: &[f32],
    old_values: &[f32],
) {
    let gather = |out: &mut Vec<f32>, src: &[f32], width: usize| {
        out.clear();
        for &i in idx {
            out.extend_from_slice(&src[i * width..(i + 1) * width]);
        }
    };
    mb.rows = idx.len();
    gather(&mut mb.actor_obs, &s.actor_obs, s.actor_dim);
    gather(&mut mb.critic_obs, &s.critic_obs, s.critic_dim);
    gather(&mut mb.actions, &s.actions, s.action_dim);
    gather(&mut mb.old_log_prob, &s.log_prob, 1);
    gather(&mut mb.returns, returns, 1);
    gather(&mut mb.old_values, old_values, 1);
    mb.advantages.clear();
    mb.advantages.extend(idx.iter().map(|&i| adv[i] as f32));
    mb.mask.clear();
    mb.mask.resize(idx.len(), 1.0);
}

/// Normalizes advantages to zero mean and unit variance over active rows (`mask` true) only.
pub fn normalize_advantages(adv: &mut [f64], mask: &[bool]) {
    let active: Vec<f64> = adv
        .iter()
        .zip(mask)
        .filter(|(_, m)| **m)
        .map(|(a, _)| *a)
        .collect();
    if active.is_empty() {
        return;
    }
    let n = active.len() as f64;
    let mean = active.iter().sum::<f64>() / n;
    let var = active.iter().map(|a| (a - mean).powi(2)).sum::<f64>() / n;
    let std = var.sqrt() + 1e-8;
    for (a, m) in adv.iter_mut().zip(mask) {
        *a = if *m { (*a - mean) / std } else { 0.0 };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn advantage_normalization_uses_active_rows_only() {
        let mut adv = vec![1.0, 3.0, 1000.0];
        normalize_advantages(&mut adv, &[true, true, false]);
        assert!((adv[0] + 1.0).abs() < 1e-6 && (adv[1] - 1.0).abs() < 1e-6 && adv[2] == 0.0);
    }
}
