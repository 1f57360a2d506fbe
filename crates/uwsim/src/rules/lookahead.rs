//! The lookahead planners' core: at the start of a slot, try every team the rules choose from
//! (the k nearest AUVs that can afford the trip, k = 1 … N); on a copy of the environment fly
//! the slot with that team, then play the rest of the episode with the rationing rule
//! ([`rationed_selection`]), every slice flown by the heuristic's rule, and keep the team whose
//! copy ends with the largest sum of slot η over the slots left. On the exact copy it sees the
//! episode's future target areas (a bound); on copies whose futures are drawn afresh
//! ([`Env::reseed_future`]) it is a planner with the simulator as its model. The evaluation's
//! planners and the central AUV's lookahead prior (`hrl`) both call it.

use crate::env::{AuvAction, Env};
use crate::error::Result;
use crate::heuristic::{heuristic_actions, team_of_size};
use crate::rationing::rationed_selection;

/// The team for the slot `env` is about to begin (see the module's doc): of the teams
/// [`team_of_size`] gives for k = 1 … N (each tried once), the one whose rest of the
/// episode under the rationing rule sums the most slot η, on the exact copy (`futures` empty) or
/// on average over copies whose futures are drawn from each seed of `futures` (the same seeds
/// for every team); ties to the smaller team.
pub fn lookahead_selection(env: &Env, futures: &[u64]) -> Result<Vec<bool>> {
    let mut tried: Vec<Vec<bool>> = Vec::new();
    let mut best = (f64::NEG_INFINITY, Vec::new());
    for k in 1..=env.num_auvs() {
        let team = team_of_size(env, k);
        if tried.contains(&team) {
            continue;
        }
        let eta_sum = if futures.is_empty() {
            episode_rest_efficiency(env.clone(), &team)?
        } else {
            let mut total = 0.0;
            for &seed in futures {
                let mut sim = env.clone();
                sim.reseed_future(seed);
                total += episode_rest_efficiency(sim, &team)?;
            }
            total / futures.len() as f64
        };
        if eta_sum > best.0 {
            best = (eta_sum, team.clone());
        }
        tried.push(team);
    }
    Ok(best.1)
}

/// The sum of slot η (1/s) from the slot `sim` (a copy) is about to begin to the episode's end:
/// this slot with `team`, the later ones with the rationing rule's teams, every slice flown by
/// [`heuristic_actions`].
fn episode_rest_efficiency(mut sim: Env, team: &[bool]) -> Result<f64> {
    let mut acts = vec![AuvAction::default(); sim.num_auvs()];
    let mut eta_sum = 0.0;
    let mut next = team.to_vec();
    while !sim.episode_done() {
        sim.begin_slot(&next)?;
        while sim.in_slot() {
            heuristic_actions(&sim, &mut acts);
            sim.step(&acts)?;
        }
        eta_sum += sim.slot_outcome().map_or(0.0, |o| o.efficiency_per_s);
        next = rationed_selection(&sim);
    }
    Ok(eta_sum)
}
