//! The lookahead planners as evaluation methods: what planning across tasks can gain over the
//! rationing rule. At the start of each slot they try every team the rules choose from (the k
//! nearest AUVs that can afford the trip, k = 1 … N): on a copy of the environment they fly the
//! slot with that team, then play the rest of the episode with the rationing rule, all flown by
//! the heuristic's rule, and send the team whose copy ends with the largest sum of slot η over
//! the slots left (the episode's η is their mean, and the slots already played are the same for
//! every team; [`uwsim::lookahead`] plays the copies).
//!
//! - `oracle-lookahead` plays one exact copy: it sees the episode's future target areas, which
//!   no policy does, so it is a bound, not a method.
//! - `lookahead` plays [`SAMPLED_FUTURES`] copies whose futures are drawn afresh
//!   ([`Env::reseed_future`]) and ranks the teams by the mean: a planner with the simulator as
//!   its model and no sight of the future, what a learner that plans could reach.
//!
//! Their cost grows as N × S²/2 slots per episode of S slots, times the futures
//! (`docs/BENCHMARKS.md`).

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use uwsim::Env;
pub use uwsim::lookahead::lookahead_selection;

use super::evaluate::TeamRule;
use crate::error::Result;

/// How many futures [`LookaheadPlanner`] draws per team in its sampled form.
pub const SAMPLED_FUTURES: usize = 8;

/// A lookahead planner as an evaluation method, its teams flown by the heuristic's rule: the
/// exact-copy bound ([`LookaheadPlanner::oracle`]) or the sampled-future planner
/// ([`LookaheadPlanner::sampled`]), whose futures' seeds come from the episode's sampling stream.
#[derive(Debug, Clone, Copy)]
pub struct LookaheadPlanner {
    futures: usize,
}

impl LookaheadPlanner {
    /// `oracle-lookahead`: one exact copy, the episode's own future.
    pub fn oracle() -> Self {
        Self { futures: 0 }
    }

    /// `lookahead`: [`SAMPLED_FUTURES`] futures drawn afresh per slot.
    pub fn sampled() -> Self {
        Self {
            futures: SAMPLED_FUTURES,
        }
    }
}

impl TeamRule for LookaheadPlanner {
    fn choose_team(&mut self, env: &Env, rng: &mut ChaCha8Rng) -> Result<Vec<bool>> {
        let futures: Vec<u64> = (0..self.futures).map(|_| rng.random()).collect();
        Ok(lookahead_selection(env, &futures)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::baseline;
    use crate::eval::evaluate::{Method, Rationed, evaluate};
    use uwsim::{AuvAction, Scenario};

    /// A short episode whose batteries cover about half its tasks.
    fn tight() -> Scenario {
        let mut s = Scenario::default();
        s.fleet.energy_unit_j = 3.0;
        s.episode.slots_per_episode = 6;
        s
    }

    fn mean_efficiency(scenario: &Scenario, method: &mut dyn Method) -> f64 {
        let stats = evaluate(scenario, method, 4, 11, None).unwrap();
        stats.iter().map(|s| s.efficiency).sum::<f64>() / stats.len() as f64
    }

    // The lookahead oracle can always send the rationing rule's own team, so on the same episodes
    // it is never worse than that rule (it keeps the rule's choice unless another team's future
    // is better, and every later slot it plans again).
    #[test]
    fn lookahead_is_no_worse_than_the_rule_it_plays_out() {
        let scenario = tight();
        let rule = mean_efficiency(&scenario, &mut Rationed);
        let bound = mean_efficiency(&scenario, &mut LookaheadPlanner::oracle());
        assert!(
            bound >= rule * (1.0 - 1e-9),
            "lookahead {bound} < rule {rule}"
        );
    }

    // A reseeded copy plays a future of its own: the next slot's target area differs from the
    // episode's, while the present (this slot's area) stays.
    #[test]
    fn a_sampled_future_is_not_the_episodes_own() {
        let mut env = Env::new(tight()).unwrap();
        env.reset(3);
        let mut copy = env.clone();
        copy.reseed_future(99);
        assert_eq!(copy.target_area().centre_m, env.target_area().centre_m);
        let team = baseline::team_of_size(&env, 1);
        let mut acts = vec![AuvAction::default(); env.num_auvs()];
        for sim in [&mut env, &mut copy] {
            sim.begin_slot(&team).unwrap();
            while sim.in_slot() {
                baseline::heuristic_actions(sim, &mut acts);
                sim.step(&acts).unwrap();
            }
        }
        assert_ne!(copy.target_area().centre_m, env.target_area().centre_m);
    }

    #[test]
    fn the_team_is_one_of_the_rules_candidates() {
        let mut env = Env::new(tight()).unwrap();
        env.reset(3);
        let team = lookahead_selection(&env, &[]).unwrap();
        let sampled = lookahead_selection(&env, &[1, 2]).unwrap();
        assert_eq!(
            sampled,
            baseline::team_of_size(&env, sampled.iter().filter(|&&b| b).count())
        );
        let k = team.iter().filter(|&&b| b).count();
        assert!(k >= 1);
        assert_eq!(team, baseline::team_of_size(&env, k));
    }
}
