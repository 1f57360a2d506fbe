//! Credit for the central AUV's choices (`train.high_credit`). The selector makes N Bernoulli
//! decisions per slot, one per AUV, and the paper's PPO gives all of them one advantage, that of
//! the whole team. With per-AUV credit each decision gets its own, from a critic of the team:
//! the critic sees the slot's state and the team dispatched, Q(s, G), and the advantage of AUV
//! i's decision g_i is how much better the team did than it would have, on the critic's word,
//! with that one decision redrawn (the counterfactual baseline of COMA, Foerster et al. 2018):
//!
//!   b_i = π_i(g_i) Q(s, G) + (1 − π_i(g_i)) Q(s, G with g_i flipped),
//!   A_i = Q(s, G) − b_i = (1 − π_i(g_i)) (Q(s, G) − Q(s, G with g_i flipped)).
//!
//! The critic is trained on the slots' λ-returns, with its own Q(s, G) as the values GAE uses.
//! An addition to the paper (see `docs/ALGORITHMS.md`).

use serde::{Deserialize, Serialize};
use uwsim::high_obs_dim;

/// How the central AUV's PPO credits its N choices.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum HighCredit {
    /// One advantage for the whole team, from a critic of the state (the paper's PPO).
    #[default]
    Team,
    /// One advantage per AUV's choice, from a critic of the state and the team.
    PerAuv,
}

impl HighCredit {
    /// Width of the central AUV's critic input for `n` AUVs: the high-level observation, plus
    /// the team's N bits with per-AUV credit.
    pub fn critic_dim(self, n: usize) -> usize {
        match self {
            Self::Team => high_obs_dim(n),
            Self::PerAuv => high_obs_dim(n) + n,
        }
    }

    /// Advantages (and log-probabilities) per slot: 1, or N with per-AUV credit.
    pub fn credit_dim(self, n: usize) -> usize {
        match self {
            Self::Team => 1,
            Self::PerAuv => n,
        }
    }
}

/// Appends the critic inputs of one slot for per-AUV credit: `obs` with the dispatched `team`,
/// then `obs` with each AUV's choice flipped in turn (1 + N rows of `obs.len() + N`).
pub fn counterfactual_inputs(obs: &[f32], team: &[bool], out: &mut Vec<f32>) {
    let bit = |b: bool| f32::from(u8::from(b));
    for flip in std::iter::once(None).chain((0..team.len()).map(Some)) {
        out.extend_from_slice(obs);
        out.extend(
            team.iter()
                .enumerate()
                .map(|(i, &b)| bit(b != (flip == Some(i)))),
        );
    }
}

/// The per-choice advantages A_i = (1 − π_i(g_i)) (Q(s, G) − Q(s, G with g_i flipped)) of one
/// slot (see the module's docs): `q_taken` is Q(s, G), `q_flipped[i]` the critic's value with
/// choice i flipped and `log_prob_taken[i]` = ln π_i(g_i), the log-probability of the choice
/// made when it was sampled.
pub fn counterfactual_advantages(
    q_taken: f64,
    q_flipped: &[f64],
    log_prob_taken: &[f32],
    out: &mut [f64],
) {
    for ((a, &q), &lp) in out.iter_mut().zip(q_flipped).zip(log_prob_taken) {
        *a = (1.0 - (lp as f64).exp()) * (q_taken - q);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inputs_flip_one_choice_per_row() {
        let mut out = Vec::new();
        counterfactual_inputs(&[0.5], &[true, false], &mut out);
        assert_eq!(out, [0.5, 1.0, 0.0, 0.5, 0.0, 0.0, 0.5, 1.0, 1.0]);
    }

    // Q(s, G) = 3; flipping choice 0 gives 1 (the choice made was worth 2), flipping choice 1
    // gives 4 (it cost 1). With π(g_0) = 0.75: A_0 = 0.25·2 = 0.5; π(g_1) = 0.5: A_1 = −0.5.
    // The baseline's expectation under the policy is Q: Σ_g π(g) (Q(g) − b) = 0 for each choice.
    #[test]
    fn advantages_are_the_counterfactual_differences() {
        let mut a = [0.0; 2];
        let lp = [0.75f32.ln(), 0.5f32.ln()];
        counterfactual_advantages(3.0, &[1.0, 4.0], &lp, &mut a);
        assert!(
            (a[0] - 0.5).abs() < 1e-6 && (a[1] + 0.5).abs() < 1e-6,
            "{a:?}"
        );
        let b0: f64 = 0.75 * 3.0 + 0.25 * 1.0;
        assert!((0.75 * (3.0 - b0) + 0.25 * (1.0 - b0)).abs() < 1e-12);
    }
}
