//! The lookahead oracle (`oracle-lookahead`): a bound on what planning across tasks can gain over
//! the rationing rule. At the start of each slot it tries every team the rules choose from (the
//! k nearest AUVs that can afford the trip, k = 1 … N): on an exact copy of the environment it
//! flies the slot with that team, then plays the rest of the episode with the rationing rule
//! ([`baseline::rationed_selection`]), all flown by the heuristic's rule; it sends the team whose
//! copy ends with the largest sum of slot η over the slots left (the episode's η is their mean,
//! and the slots already played are the same for every team). It sees the slots' future targets
//! and currents, which no policy does; it is a bound, not a method. Its cost grows as N × S²/2
//! slots per episode of S slots (`docs/BENCHMARKS.md`).

use rand_chacha::ChaCha8Rng;
use uwsim::{AuvAction, Env};

use super::evaluate::Method;
use crate::baseline;
use crate::error::Result;

/// The lookahead oracle's team for the slot `env` is about to begin (see the module's doc): of
/// the teams [`baseline::team_of_size`] gives for k = 1 … N (each tried once), the one whose
/// rest of the episode under the rationing rule sums the most slot η; ties to the smaller team.
pub fn lookahead_selection(env: &Env) -> Result<Vec<bool>> {
    let mut tried: Vec<Vec<bool>> = Vec::new();
    let mut best = (f64::NEG_INFINITY, Vec::new());
    for k in 1..=env.num_auvs() {
        let team = baseline::team_of_size(env, k);
        if tried.contains(&team) {
            continue;
        }
        let eta_sum = episode_rest_efficiency(env, &team)?;
        if eta_sum > best.0 {
            best = (eta_sum, team.clone());
        }
        tried.push(team);
    }
    Ok(best.1)
}

/// The sum of slot η (1/s) from the slot `env` is about to begin to the episode's end, on a copy
/// of `env`: this slot with `team`, the later ones with the rationing rule's teams, every slice
/// flown by [`baseline::heuristic_actions`].
fn episode_rest_efficiency(env: &Env, team: &[bool]) -> Result<f64> {
    let mut sim = env.clone();
    let mut acts = vec![AuvAction::default(); sim.num_auvs()];
    let mut eta_sum = 0.0;
    let mut next = team.to_vec();
    while !sim.episode_done() {
        sim.begin_slot(&next)?;
        while sim.in_slot() {
            baseline::heuristic_actions(&sim, &mut acts);
            sim.step(&acts)?;
        }
        eta_sum += sim.slot_outcome().map_or(0.0, |o| o.efficiency_per_s);
        next = baseline::rationed_selection(&sim);
    }
    Ok(eta_sum)
}

/// The lookahead oracle as an evaluation method: [`lookahead_selection`]'s teams, flown by the
/// heuristic's rule.
pub struct LookaheadOracle;

impl Method for LookaheadOracle {
    fn team(&mut self, env: &Env, _: &mut ChaCha8Rng) -> Result<Vec<bool>> {
        lookahead_selection(env)
    }

    fn actions(&mut self, env: &Env, out: &mut [AuvAction]) -> Result<()> {
        baseline::heuristic_actions(env, out);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::evaluate::{Rationed, evaluate};
    use uwsim::Scenario;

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
        let bound = mean_efficiency(&scenario, &mut LookaheadOracle);
        assert!(
            bound >= rule * (1.0 - 1e-9),
            "lookahead {bound} < rule {rule}"
        );
    }

    #[test]
    fn the_team_is_one_of_the_rules_candidates() {
        let mut env = Env::new(tight()).unwrap();
        env.reset(3);
        let team = lookahead_selection(&env).unwrap();
        let k = team.iter().filter(|&&b| b).count();
        assert!(k >= 1);
        assert_eq!(team, baseline::team_of_size(&env, k));
    }
}
