//! What the AUVs' centralized critic reads (`train.critic`). The paper's critic reads the
//! concatenation of every AUV's observation and the agent's one-hot id, N·(d + 1) inputs per
//! row, so that its first layer's cost per agent-row grows with the fleet. The pooled critic
//! reads the agent's own observation, then the mean and the largest value of each feature over
//! the other members of the slot's team: 3·d inputs whatever N, invariant to the order of the
//! others (a mean-field summary, with the max beside the mean so that one teammate near Eve or
//! far from delivery is not averaged away).
//!
//! Team membership is read off the observations: an AUV outside the slot's team observes all
//! zeros (the environment's contract, `uwsim::env::observation`), one in it never does (its
//! phase one-hot is set).

use serde::{Deserialize, Serialize};

/// The AUVs' critic input.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CriticInput {
    /// Every AUV's observation concatenated, then the agent's one-hot id (the paper's).
    #[default]
    Concat,
    /// The agent's own observation, then the mean and the max over its teammates' (ours).
    Pooled,
}

impl CriticInput {
    /// Whether this is the paper's, the default (left out of the written settings then, so
    /// that runs from before the setting keep their settings hash and resume).
    pub fn is_concat(&self) -> bool {
        *self == Self::Concat
    }

    /// The width of a critic row for `agents` AUVs of `obs_dim` features.
    pub fn width(self, agents: usize, obs_dim: usize) -> usize {
        match self {
            Self::Concat => agents * (obs_dim + 1),
            Self::Pooled => 3 * obs_dim,
        }
    }
}

/// One environment's summary of its team, from which each agent's pooled row is made in
/// O(d): the sum of the members' observations and, per feature, the largest and second-largest
/// value with the member holding the largest.
#[derive(Debug, Clone, Default)]
pub struct TeamPool {
    members: usize,
    member: Vec<bool>,
    sum: Vec<f64>,
    first: Vec<f32>,
    first_of: Vec<usize>,
    second: Vec<f32>,
}

impl TeamPool {
    /// Summarizes `joint` (`agents × obs_dim`, one environment's observations).
    pub fn of(&mut self, joint: &[f32], obs_dim: usize) {
        let agents = joint.len() / obs_dim;
        self.member.clear();
        self.member
            .extend(joint.chunks(obs_dim).map(|o| o.iter().any(|&x| x != 0.0)));
        self.members = self.member.iter().filter(|&&m| m).count();
        self.sum.clear();
        self.sum.resize(obs_dim, 0.0);
        self.first.clear();
        self.first.resize(obs_dim, f32::NEG_INFINITY);
        self.first_of.clear();
        self.first_of.resize(obs_dim, usize::MAX);
        self.second.clear();
        self.second.resize(obs_dim, f32::NEG_INFINITY);
        for a in (0..agents).filter(|&a| self.member[a]) {
            for (j, &x) in joint[a * obs_dim..(a + 1) * obs_dim].iter().enumerate() {
                self.sum[j] += f64::from(x);
                if x > self.first[j] {
                    self.second[j] = self.first[j];
                    (self.first[j], self.first_of[j]) = (x, a);
                } else if x > self.second[j] {
                    self.second[j] = x;
                }
            }
        }
    }

    /// Appends agent `a`'s row (its observation `own`, then the mean and the max over the other
    /// members; zeros where it has none).
    pub fn push_row(&self, a: usize, own: &[f32], out: &mut Vec<f32>) {
        out.extend_from_slice(own);
        let is_member = self.member[a];
        let others = self.members - usize::from(is_member);
        if others == 0 {
            out.extend(std::iter::repeat_n(0.0, 2 * own.len()));
            return;
        }
        for (j, &x) in own.iter().enumerate() {
            let sum = self.sum[j] - if is_member { f64::from(x) } else { 0.0 };
            out.push((sum / others as f64) as f32);
        }
        for j in 0..own.len() {
            let max = if self.first_of[j] == a {
                self.second[j]
            } else {
                self.first[j]
            };
            out.push(max);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(pool: &TeamPool, joint: &[f32], a: usize, d: usize) -> Vec<f32> {
        let mut out = Vec::new();
        pool.push_row(a, &joint[a * d..(a + 1) * d], &mut out);
        out
    }

    // Mean and max are over the other members only, whatever their order; outsiders' zeros
    // count for nothing, and a lone member sees zeros.
    #[test]
    fn rows_pool_the_other_members_in_any_order() {
        let d = 2;
        let joint = [1.0, -2.0, 0.0, 0.0, 3.0, 4.0, 5.0, -1.0];
        let mut pool = TeamPool::default();
        pool.of(&joint, d);
        assert_eq!(row(&pool, &joint, 0, d), [1.0, -2.0, 4.0, 1.5, 5.0, 4.0]);
        assert_eq!(row(&pool, &joint, 3, d), [5.0, -1.0, 2.0, 1.0, 3.0, 4.0]);
        assert_eq!(
            row(&pool, &joint, 1, d),
            [0.0, 0.0, 3.0, 1.0 / 3.0, 5.0, 4.0]
        );
        let swapped = [5.0, -1.0, 0.0, 0.0, 3.0, 4.0, 1.0, -2.0];
        let mut other = TeamPool::default();
        other.of(&swapped, d);
        assert_eq!(row(&other, &swapped, 3, d), row(&pool, &joint, 0, d));
        let lone = [0.0, 0.0, 2.0, 3.0];
        pool.of(&lone, d);
        assert_eq!(row(&pool, &lone, 1, d), [2.0, 3.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(CriticInput::Pooled.width(50, d), 6);
        assert_eq!(CriticInput::Concat.width(4, d), 12);
    }
}
