//! The rationing heuristic (`rationed`): the heuristic's team rule under an energy ration, for
//! episodes whose batteries cannot fly every task at the heuristic's pace. Each slot may spend
//! its share of what the fleet's batteries hold, spread evenly over the slots left; of the
//! heuristic's teams (the k nearest AUVs that can afford the trip) it sends the one of the highest
//! estimated η whose estimated energy fits that share. It flies as the heuristic does. A
//! baseline that plans as far as a rule can: it spends no more today than the remaining tasks
//! leave it, where the heuristic and the myopic oracle send the slot's best team whatever it
//! costs the slots after it.

use super::heuristic::{
    TeamPrefixes, candidates, estimated_efficiency, team_of_first, trip_energy_j,
};
use crate::Env;

/// The slot's ration of the fleet's charge, J: what the AUVs' batteries hold (a battery in
/// deficit counts 0), spread evenly over the slots left in the episode, this one included.
pub fn slot_ration_j(env: &Env) -> f64 {
    let slots = env.scenario().episode.slots_per_episode;
    let left = slots.saturating_sub(env.slot()).max(1);
    env.fleet_charge_j() / left as f64
}

/// The rationing heuristic's team for the slot `env` is about to begin: of the teams of the k
/// nearest AUVs that can afford the trip (k = 1, 2, …), those whose summed trip energy
/// ([`trip_energy_j`]) is within [`slot_ration_j`], the one of the highest
/// [`estimated_efficiency`], ties to the larger team. The nearest candidate alone is always
/// allowed, so that a slot is never passed; with an unbounded ration this is the heuristic's team.
pub fn rationed_selection(env: &Env) -> Vec<bool> {
    rationed_within(env, slot_ration_j(env))
}

/// [`rationed_selection`] with the ration `ration_j`, J.
fn rationed_within(env: &Env, ration_j: f64) -> Vec<bool> {
    let found = candidates(env);
    let mut prefixes = TeamPrefixes::new(env, &found.0);
    let mut best = (f64::NEG_INFINITY, team_of_first(env, &found, 1));
    let mut spent_j = 0.0;
    for (i, &n) in found.0.iter().enumerate() {
        spent_j += trip_energy_j(env, n).unwrap_or(f64::INFINITY);
        if i > 0 && spent_j > ration_j {
            break;
        }
        let team = team_of_first(env, &found, i + 1);
        let eta = prefixes
            .next_efficiency()
            .unwrap_or_else(|| estimated_efficiency(env, &team));
        if eta >= best.0 {
            best = (eta, team);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;
    use crate::heuristic::heuristic_selection;

    /// Environments at the start of a few slots of the paper scenario, one per seed.
    fn slot_starts() -> Vec<Env> {
        (0..6)
            .map(|seed| {
                let mut env = Env::new(Scenario::default()).unwrap();
                env.reset(seed);
                env
            })
            .collect()
    }

    fn team_energy_j(env: &Env, team: &[bool]) -> f64 {
        (0..team.len())
            .filter(|&n| team[n])
            .map(|n| trip_energy_j(env, n).unwrap_or(0.0))
            .sum()
    }

    #[test]
    fn an_unbounded_ration_is_the_heuristic() {
        for env in slot_starts() {
            assert_eq!(
                rationed_within(&env, f64::INFINITY),
                heuristic_selection(&env)
            );
        }
    }

    // With a ration below every pair's trips the rule sends one AUV; with a ration between, a
    // team whose trips fit it; never an empty team.
    #[test]
    fn the_team_fits_the_ration_and_is_never_empty() {
        for env in slot_starts() {
            let one = rationed_within(&env, 0.0);
            assert_eq!(one.iter().filter(|&&b| b).count(), 1);
            let full = heuristic_selection(&env);
            let ration = 0.5 * team_energy_j(&env, &full);
            let team = rationed_within(&env, ration);
            let size = team.iter().filter(|&&b| b).count();
            assert!(size >= 1);
            assert!(
                size == 1 || team_energy_j(&env, &team) <= ration,
                "{team:?}"
            );
        }
    }

    // At the episode's start the ration is the fleet's charge over all its slots; on the last
    // slot it is everything left.
    #[test]
    fn the_ration_spreads_the_charge_over_the_slots_left() {
        let env = &slot_starts()[0];
        let charge: f64 = (0..env.num_auvs()).map(|n| env.energy_j(n)).sum();
        let slots = env.scenario().episode.slots_per_episode as f64;
        assert!((slot_ration_j(env) - charge / slots).abs() < 1e-9 * charge);
    }
}
