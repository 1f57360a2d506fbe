//! The shape of the central AUV's selector network (`train.high_selector`).
//!
//! - **Joint** (the default): one network reads the slot's whole high-level observation (and the
//!   team prior's N bits) and puts out N logits, one per AUV. Each AUV's logit has its own
//!   output unit and its own input columns, so what the network learns about AUV 0 teaches it
//!   nothing about AUV 3.
//! - **Per AUV**: one network, shared by the N AUVs, puts out AUV i's logit from a row of its
//!   own: AUV i's block of the observation, the task's block and the fleet's mean block (a
//!   "deep sets" encoding: the same function of every AUV, invariant to their order). Every
//!   slot then trains the network N times, once per AUV, and a rule such as "send the AUVs near
//!   the area that can afford the trip" is learned once for all of them.
//! - **Per AUV, ranked** (ours): the per-AUV row followed by the AUV's rank in the fleet by
//!   distance to the area, distance to Eve and energy ([`RANKED_FEATURES`]). The mean alone
//!   cannot say whether an AUV is the third nearest, so "send the k nearest" was out of the
//!   shared network's reach; with the ranks it is a threshold on one input.
//!
//! - **Team size** (ours, for long horizons): the joint network's N outputs are the logits of
//!   one categorical choice, how many of the nearest AUVs that can afford the trip to send
//!   (k = 1 … N, `uwsim::heuristic::team_of_size`). Its input is the observation, then for each
//!   k that team's estimated η and its estimated energy over the slot's ration (what the rules
//!   weigh, [`SIZE_OPTION_FEATURES`]), then the team prior's size, one-hot. Exploring sends a
//!   team of another size, never a far AUV at random.
//!
//! Joint and per AUV, the policy is N independent Bernoulli choices; only the network's shape
//! differs.
//! Per AUV, one slot's input is N rows of [`PER_AUV_INPUT`] features laid end to end, which is
//! the same buffer as N network rows.

use serde::{Deserialize, Serialize};
use uwsim::{Env, HIGH_OBS_PER_AUV, HIGH_OBS_TASK};

use crate::team_prior::TeamPrior;

/// Features of one AUV's row in the per-AUV selector: its own block, the task's block, and the
/// mean of the N AUVs' blocks.
pub const PER_AUV_INPUT: usize = 2 * HIGH_OBS_PER_AUV + HIGH_OBS_TASK;

/// The AUV's features the ranked per-AUV row ranks the fleet by, as indices into its block of
/// the high-level observation: distance to the area, distance to Eve, energy.
pub const RANKED_FEATURES: [usize; 3] = [4, 5, 3];

/// Features of one AUV's row in the ranked per-AUV selector: the per-AUV row, then one rank per
/// [`RANKED_FEATURES`] entry.
pub const PER_AUV_RANKED_INPUT: usize = PER_AUV_INPUT + RANKED_FEATURES.len();

/// The selector network's shape.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SelectorNet {
    /// One network over the whole observation, N logits.
    #[default]
    Joint,
    /// One network shared by the AUVs, one logit per AUV from that AUV's row.
    PerAuv,
    /// As `PerAuv`, each row followed by the AUV's ranks in the fleet.
    PerAuvRanked,
    /// The joint network's logits as one choice of a team size among N.
    TeamSize,
}

impl SelectorNet {
    /// Whether this is the default, joint network (left out of the written settings then).
    pub fn is_joint(&self) -> bool {
        *self == Self::Joint
    }

    /// Network rows per slot for `n` AUVs: 1 (joint) or N (per AUV).
    pub fn rows_per_slot(self, n: usize) -> usize {
        match self {
            Self::Joint | Self::TeamSize => 1,
            Self::PerAuv | Self::PerAuvRanked => n,
        }
    }

    /// Whether one network is shared by the AUVs, each logit from its AUV's row.
    pub fn is_per_auv(&self) -> bool {
        matches!(self, Self::PerAuv | Self::PerAuvRanked)
    }

    /// Whether the choice is one team size (a categorical) rather than N AUVs' (Bernoulli).
    pub fn is_team_size(&self) -> bool {
        *self == Self::TeamSize
    }

    /// The team a choice dispatches in `env`: the chosen AUVs themselves, or for the team-size
    /// selector (`choice` one-hot at k − 1) the k nearest that can afford the trip.
    pub fn team(self, env: &Env, choice: &[bool]) -> Vec<bool> {
        match self {
            Self::Joint | Self::PerAuv | Self::PerAuvRanked => choice.to_vec(),
            Self::TeamSize => {
                let k = choice.iter().position(|&c| c).map_or(1, |i| i + 1);
                uwsim::heuristic::team_of_size(env, k)
            }
        }
    }

    /// The network's input width.
    pub fn net_input_dim(self, prior: TeamPrior, n: usize) -> usize {
        match self {
            Self::Joint => prior.actor_obs_dim(n),
            Self::TeamSize => prior.actor_obs_dim(n) + SIZE_OPTION_FEATURES * n,
            Self::PerAuv => PER_AUV_INPUT,
            Self::PerAuvRanked => PER_AUV_RANKED_INPUT,
        }
    }

    /// The network's outputs per row: N logits (joint) or one (per AUV).
    pub fn net_outputs(self, n: usize) -> usize {
        match self {
            Self::Joint | Self::TeamSize => n,
            Self::PerAuv | Self::PerAuvRanked => 1,
        }
    }

    /// Width of one slot's selector input (what the central AUV's buffer stores per slot).
    pub fn slot_input_dim(self, prior: TeamPrior, n: usize) -> usize {
        self.rows_per_slot(n) * self.net_input_dim(prior, n)
    }

    /// Appends the selector's input in `env` to `out`: the prior's input (joint), or the N
    /// AUVs' rows (per AUV; validation refuses it with a team prior).
    pub fn write(self, prior: TeamPrior, env: &Env, out: &mut Vec<f32>) {
        match self {
            Self::Joint => prior.actor_obs(env, out),
            Self::PerAuv => write_per_auv(env.high_observation(), env.num_auvs(), out),
            Self::PerAuvRanked => write_per_auv_ranked(env.high_observation(), env.num_auvs(), out),
            Self::TeamSize => write_team_size(prior, env, out),
        }
    }
}

/// Features per team size of the team-size selector's input.
pub const SIZE_OPTION_FEATURES: usize = 2;

/// The largest energy-over-ration feature (a team that cannot fly counts as this).
const MAX_RATION_SHARE: f64 = 10.0;

/// Appends the team-size selector's input in `env` to `out`: the high-level observation; for
/// k = 1 … N the team of the k nearest that can afford the trip, its estimated η in 1/ks
/// (`uwsim::heuristic::estimated_efficiency`) and its summed trip energy over the slot's
/// ration (`uwsim::rationing::slot_ration_j`, at most [`MAX_RATION_SHARE`]); then, with a
/// prior, the prior team's size one-hot (at index size − 1), last, where the offset reads it.
fn write_team_size(prior: TeamPrior, env: &Env, out: &mut Vec<f32>) {
    use uwsim::heuristic::{estimated_efficiency, team_of_size, trip_energy_j};
    out.extend_from_slice(env.high_observation());
    let n = env.num_auvs();
    let ration_j = uwsim::rationing::slot_ration_j(env).max(f64::MIN_POSITIVE);
    for k in 1..=n {
        let team = team_of_size(env, k);
        let energy_j: Option<f64> = (0..n)
            .filter(|&i| team[i])
            .map(|i| trip_energy_j(env, i))
            .sum();
        let share = energy_j.map_or(MAX_RATION_SHARE, |e| (e / ration_j).min(MAX_RATION_SHARE));
        out.push((estimated_efficiency(env, &team) * 1000.0) as f32);
        out.push(share as f32);
    }
    if let Some(team) = prior.team(env) {
        let size = team.iter().filter(|&&b| b).count().max(1);
        out.extend((1..=n).map(|k| f32::from(u8::from(k == size))));
    }
}

/// Appends the `n` per-AUV rows of a high-level observation `obs` (N blocks of
/// [`HIGH_OBS_PER_AUV`], then the task's [`HIGH_OBS_TASK`]) to `out`.
fn write_per_auv(obs: &[f32], n: usize, out: &mut Vec<f32>) {
    let (blocks, task) = obs.split_at(n * HIGH_OBS_PER_AUV);
    let mut mean = [0.0_f32; HIGH_OBS_PER_AUV];
    for block in blocks.chunks_exact(HIGH_OBS_PER_AUV) {
        mean.iter_mut().zip(block).for_each(|(m, &x)| *m += x);
    }
    mean.iter_mut().for_each(|m| *m /= n as f32);
    for block in blocks.chunks_exact(HIGH_OBS_PER_AUV) {
        out.extend_from_slice(block);
        out.extend_from_slice(task);
        out.extend_from_slice(&mean);
    }
}

/// Appends the `n` ranked per-AUV rows of `obs`: each AUV's per-AUV row (see
/// [`write_per_auv`]), then for each of [`RANKED_FEATURES`] the share of the other AUVs whose
/// value is smaller, #{j : x_j < x_i} / (N − 1) (0 for the nearest or the emptiest, 1 for the
/// farthest or the fullest; ties share the lower rank; 0 when N = 1).
fn write_per_auv_ranked(obs: &[f32], n: usize, out: &mut Vec<f32>) {
    let mut rows = Vec::with_capacity(n * PER_AUV_INPUT);
    write_per_auv(obs, n, &mut rows);
    let value = |i: usize, f: usize| obs[i * HIGH_OBS_PER_AUV + f];
    let others = (n.max(2) - 1) as f32;
    for (i, row) in rows.chunks_exact(PER_AUV_INPUT).enumerate() {
        out.extend_from_slice(row);
        for &f in &RANKED_FEATURES {
            let below = (0..n).filter(|&j| value(j, f) < value(i, f)).count();
            out.push(below as f32 / others);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwsim::{Scenario, high_obs_dim};

    // Each row holds its AUV's block, the task's and the fleet's mean; permuting the AUVs
    // permutes the rows and nothing else.
    #[test]
    fn each_auv_row_holds_its_block_the_task_and_the_mean() {
        let mut env = Env::new(Scenario::default()).unwrap();
        env.reset(3);
        let n = env.num_auvs();
        let obs = env.high_observation().to_vec();
        assert_eq!(obs.len(), high_obs_dim(n));
        let mut out = Vec::new();
        SelectorNet::PerAuv.write(TeamPrior::None, &env, &mut out);
        assert_eq!(
            out.len(),
            SelectorNet::PerAuv.slot_input_dim(TeamPrior::None, n)
        );
        let b = HIGH_OBS_PER_AUV;
        for i in 0..n {
            let row = &out[i * PER_AUV_INPUT..(i + 1) * PER_AUV_INPUT];
            assert_eq!(&row[..b], &obs[i * b..(i + 1) * b]);
            assert_eq!(&row[b..b + HIGH_OBS_TASK], &obs[n * b..]);
            for j in 0..b {
                let mean = (0..n).map(|k| obs[k * b + j]).sum::<f32>() / n as f32;
                assert!((row[b + HIGH_OBS_TASK + j] - mean).abs() < 1e-6);
            }
        }
        let mut swapped = obs.clone();
        for j in 0..b {
            swapped.swap(j, b + j);
        }
        let mut out2 = Vec::new();
        write_per_auv(&swapped, n, &mut out2);
        assert_eq!(out2[..PER_AUV_INPUT], out[PER_AUV_INPUT..2 * PER_AUV_INPUT]);
        assert_eq!(out2[PER_AUV_INPUT..2 * PER_AUV_INPUT], out[..PER_AUV_INPUT]);
        assert_eq!(out2[2 * PER_AUV_INPUT..], out[2 * PER_AUV_INPUT..]);
    }

    // A ranked row is the per-AUV row and the AUV's ranks; the nearest AUV ranks 0, the
    // farthest 1, and permuting the AUVs permutes the rows.
    #[test]
    fn a_ranked_row_adds_the_auvs_rank_in_the_fleet() {
        let mut env = Env::new(Scenario::default()).unwrap();
        env.reset(5);
        let n = env.num_auvs();
        let (mut plain, mut ranked) = (Vec::new(), Vec::new());
        SelectorNet::PerAuv.write(TeamPrior::None, &env, &mut plain);
        SelectorNet::PerAuvRanked.write(TeamPrior::None, &env, &mut ranked);
        assert_eq!(
            ranked.len(),
            SelectorNet::PerAuvRanked.slot_input_dim(TeamPrior::None, n)
        );
        let obs = env.high_observation();
        let dist = |i: usize| obs[i * HIGH_OBS_PER_AUV + RANKED_FEATURES[0]];
        let nearest = (0..n).min_by(|&a, &b| dist(a).total_cmp(&dist(b))).unwrap();
        let farthest = (0..n).max_by(|&a, &b| dist(a).total_cmp(&dist(b))).unwrap();
        let rows: Vec<&[f32]> = ranked.chunks(PER_AUV_RANKED_INPUT).collect();
        for (i, row) in rows.iter().enumerate() {
            assert_eq!(
                &row[..PER_AUV_INPUT],
                &plain[i * PER_AUV_INPUT..(i + 1) * PER_AUV_INPUT]
            );
            assert!(row[PER_AUV_INPUT..].iter().all(|r| (0.0..=1.0).contains(r)));
        }
        assert_eq!(rows[nearest][PER_AUV_INPUT], 0.0);
        assert_eq!(rows[farthest][PER_AUV_INPUT], 1.0);
        let mut swapped = obs.to_vec();
        for j in 0..HIGH_OBS_PER_AUV {
            swapped.swap(j, HIGH_OBS_PER_AUV + j);
        }
        let mut out = Vec::new();
        write_per_auv_ranked(&swapped, n, &mut out);
        assert_eq!(
            out[..PER_AUV_RANKED_INPUT],
            ranked[PER_AUV_RANKED_INPUT..2 * PER_AUV_RANKED_INPUT]
        );
        assert_eq!(
            out[2 * PER_AUV_RANKED_INPUT..],
            ranked[2 * PER_AUV_RANKED_INPUT..]
        );
    }

    // The ranked features are, by the names the observation gives them, the distance to the
    // area, the distance to Eve and the energy.
    #[test]
    fn the_ranked_features_are_the_distances_and_the_energy() {
        use uwsim::env::observation::HIGH_FEATURES_PER_AUV;
        let names: Vec<&str> = RANKED_FEATURES
            .iter()
            .map(|&f| HIGH_FEATURES_PER_AUV[f].0)
            .collect();
        assert_eq!(names, ["dist_to_area", "dist_to_eve", "energy"]);
    }

    #[test]
    fn the_joint_selector_reads_the_prior_input() {
        let mut env = Env::new(Scenario::default()).unwrap();
        env.reset(1);
        let (mut a, mut b) = (Vec::new(), Vec::new());
        SelectorNet::Joint.write(TeamPrior::Heuristic, &env, &mut a);
        TeamPrior::Heuristic.actor_obs(&env, &mut b);
        assert_eq!(a, b);
        let n = env.num_auvs();
        assert_eq!(
            SelectorNet::Joint.slot_input_dim(TeamPrior::Heuristic, n),
            a.len()
        );
    }

    // The team-size selector's input: the observation, two features per size, then the prior
    // team's size one-hot (last, where the offset reads it); a choice of size k dispatches the
    // k nearest that can afford the trip.
    #[test]
    fn the_team_size_input_ends_with_the_prior_size_and_a_choice_is_the_k_nearest() {
        let mut env = Env::new(Scenario::default()).unwrap();
        env.reset(4);
        let n = env.num_auvs();
        let mut out = Vec::new();
        SelectorNet::TeamSize.write(TeamPrior::Heuristic, &env, &mut out);
        assert_eq!(
            out.len(),
            SelectorNet::TeamSize.slot_input_dim(TeamPrior::Heuristic, n)
        );
        assert_eq!(&out[..high_obs_dim(n)], env.high_observation());
        let size = uwsim::heuristic::heuristic_selection(&env)
            .iter()
            .filter(|&&b| b)
            .count();
        let one_hot: Vec<f32> = (1..=n).map(|k| f32::from(u8::from(k == size))).collect();
        assert_eq!(&out[out.len() - n..], &one_hot[..]);
        let options = &out[high_obs_dim(n)..out.len() - n];
        assert_eq!(options.len(), SIZE_OPTION_FEATURES * n);
        // A larger team spends at least as much of the ration.
        assert!(
            options
                .chunks(2)
                .zip(options.chunks(2).skip(1))
                .all(|(a, b)| b[1] >= a[1])
        );
        for k in 1..=n {
            let choice: Vec<bool> = (1..=n).map(|j| j == k).collect();
            assert_eq!(
                SelectorNet::TeamSize.team(&env, &choice),
                uwsim::heuristic::team_of_size(&env, k)
            );
        }
        let bits = vec![true, false, true, false, false];
        assert_eq!(SelectorNet::Joint.team(&env, &bits), bits);
    }
}
