//! The team prior (`train.high_prior`): what the central AUV's selection starts from. With the
//! heuristic prior the selector sees the heuristic's team (`uwsim::heuristic::heuristic_selection`: every
//! AUV that can afford the trip) as N extra 0/1 inputs, and each logit is offset by
//! ±`train.high_prior_logit` towards that team, so that an untrained selector sends the
//! heuristic's team and learns where to differ from it (see `docs/ALGORITHMS.md`). The rationing
//! prior does the same with the rationing heuristic's team (`uwsim::rationing::rationed_selection`:
//! the heuristic's rule within the slot's share of the fleet's charge), for episodes whose
//! batteries bind. The lookahead prior offsets towards the sampled-future planner's team
//! (`uwsim::lookahead`: each team of the k nearest played to the episode's end with the
//! rationing rule on copies of the environment whose futures are drawn afresh), on
//! [`LOOKAHEAD_PRIOR_FUTURES`] futures seeded from what the central AUV observes.

use crate::seed::{Stream, derive};
use crate::stable_hash::fnv1a;
use serde::{Deserialize, Serialize};
use uwsim::heuristic::heuristic_selection;
use uwsim::lookahead::lookahead_selection;
use uwsim::rationing::rationed_selection;
use uwsim::{Env, high_obs_dim};

/// What the central AUV's logits are offset towards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TeamPrior {
    /// Nothing: the logits are the network's alone (the paper's formulation).
    #[default]
    None,
    /// The heuristic's team, as inputs and as a logit offset.
    Heuristic,
    /// The rationing heuristic's team, as inputs and as a logit offset.
    Rationed,
    /// The sampled-future lookahead planner's team, as inputs and as a logit offset.
    Lookahead,
}

/// Futures the lookahead prior plays per candidate team (the `lookahead` evaluation planner
/// plays eight): its cost is a training run's, paid every slot of every training episode.
pub const LOOKAHEAD_PRIOR_FUTURES: usize = 2;

impl TeamPrior {
    /// Width of the selector's input for `n` AUVs: the high-level observation, plus N prior
    /// choices with a prior.
    pub fn actor_obs_dim(self, n: usize) -> usize {
        match self {
            Self::None => high_obs_dim(n),
            Self::Heuristic | Self::Rationed | Self::Lookahead => high_obs_dim(n) + n,
        }
    }

    /// Appends the selector's input in `env` to `out`: its high-level observation, then (with
    /// a prior) 1 for each AUV of the prior's team and 0 for the others.
    pub fn actor_obs(self, env: &Env, out: &mut Vec<f32>) {
        out.extend_from_slice(env.high_observation());
        if let Some(team) = self.team(env) {
            out.extend(team.iter().map(|&b| f32::from(u8::from(b))));
        }
    }

    /// The prior's team in `env` (`None` without a prior).
    pub fn team(self, env: &Env) -> Option<Vec<bool>> {
        match self {
            Self::None => None,
            Self::Heuristic => Some(heuristic_selection(env)),
            Self::Rationed => Some(rationed_selection(env)),
            Self::Lookahead => Some(lookahead_team(env)),
        }
    }

    /// The logit offset of the selector's network: 0 without a prior.
    pub fn logit_offset(self, logit: f64) -> f64 {
        match self {
            Self::None => 0.0,
            Self::Heuristic | Self::Rationed | Self::Lookahead => logit,
        }
    }
}

/// The sampled-future planner's team in `env`, its [`LOOKAHEAD_PRIOR_FUTURES`] futures seeded
/// by a hash of the high-level observation: the same state gives the same team (runs repeat bit
/// for bit), and no seed comes from the environment's own stream, whose draws are the episode's
/// future.
fn lookahead_team(env: &Env) -> Vec<bool> {
    let bytes: Vec<u8> = env
        .high_observation()
        .iter()
        .flat_map(|x| x.to_le_bytes())
        .collect();
    let state = fnv1a(&bytes);
    let futures: Vec<u64> = (0..LOOKAHEAD_PRIOR_FUTURES as u64)
        .map(|k| derive(state, Stream::LookaheadPrior, k))
        .collect();
    lookahead_selection(env, &futures)
        .expect("the planner's copies fly teams of the k nearest, which an environment accepts")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::TrainConfig;
    use crate::hmappo::Hmappo;
    use crate::maddpg::Maddpg;
    use crate::selector::SelectorNet;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use uwsim::heuristic::heuristic_actions;
    use uwsim::{AuvAction, Scenario};

    /// The `prior`'s team at the start of every slot of episode `seed`, which sends it.
    fn prior_slots(env: &mut Env, prior: TeamPrior, seed: u64) -> Vec<(Env, Vec<bool>)> {
        env.reset(seed);
        let mut acts = vec![AuvAction::default(); env.num_auvs()];
        let mut out = Vec::new();
        while !env.episode_done() {
            let team = prior.team(env).unwrap();
            out.push((env.clone(), team.clone()));
            env.begin_slot(&team).unwrap();
            while env.in_slot() {
                heuristic_actions(env, &mut acts);
                env.step(&acts).unwrap();
            }
        }
        out
    }

    /// Untrained H-MAPPO and MADDPG with `prior` send the prior's team greedily in every slot of
    /// an episode of `scenario`, which must leave an AUV out somewhere for the check to tell.
    fn untrained_learners_send(prior: TeamPrior, scenario: Scenario) {
        let mut env = Env::new(scenario).unwrap();
        let slots = prior_slots(&mut env, prior, 4);
        assert!(
            slots.iter().any(|(_, t)| t.iter().any(|&b| !b)),
            "some slot must leave an AUV out for the test to tell"
        );
        let cfg = TrainConfig {
            high_prior: prior,
            ..TrainConfig::default()
        };
        let hmappo = Hmappo::new(env.scenario(), &cfg).unwrap();
        let maddpg = Maddpg::new(env.scenario(), &cfg);
        let by_size = TrainConfig {
            high_selector: SelectorNet::TeamSize,
            ..cfg.clone()
        };
        let by_size = Hmappo::new(env.scenario(), &by_size).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        for (state, team) in &slots {
            let obs = hmappo.selector_obs([state]);
            assert_eq!(obs.len(), cfg.high_prior.actor_obs_dim(state.num_auvs()));
            let picks = hmappo.select(&obs, 1, &mut rng, true).unwrap();
            assert_eq!(&picks[0].0, team);
            let views = maddpg.slot_views(state);
            assert_eq!(&maddpg.teams(&views, 1, None).unwrap()[0].0, team);
            let obs = by_size.selector_obs([state]);
            let size = by_size.select(&obs, 1, &mut rng, true).unwrap();
            assert_eq!(&by_size.selector.team(state, &size[0].0), team);
        }
    }

    // An untrained selector's logits are near zero, so with the prior its greedy team is the
    // heuristic's, in every slot, also when the heuristic leaves AUVs out.
    #[test]
    fn untrained_learners_with_the_prior_send_the_heuristic_team() {
        assert_eq!(TrainConfig::default().high_prior, TeamPrior::Heuristic);
        untrained_learners_send(TeamPrior::Heuristic, Scenario::default());
    }

    /// The paper's scenario on batteries that bind: a tenth of its charge, 15 slots.
    fn binding_batteries() -> Scenario {
        let mut scenario = Scenario::default();
        scenario.fleet.energy_unit_j = 3.0;
        scenario.episode.slots_per_episode = 15;
        scenario
    }

    // The same with the rationing prior, on batteries that bind, where the rationed team is not
    // the heuristic's.
    #[test]
    fn untrained_learners_with_the_rationing_prior_send_the_rationed_team() {
        let scenario = binding_batteries();
        let mut env = Env::new(scenario.clone()).unwrap();
        let slots = prior_slots(&mut env, TeamPrior::Rationed, 4);
        assert!(
            slots
                .iter()
                .any(|(state, team)| *team != heuristic_selection(state)),
            "the ration must bind in some slot for the test to tell"
        );
        untrained_learners_send(TeamPrior::Rationed, scenario);
    }

    // The same with the lookahead prior on those batteries, on an episode (seed 6) where the
    // planner's team differs from the rationing rule's in some slot; the same state plans the
    // same team.
    #[test]
    fn untrained_learners_with_the_lookahead_prior_send_the_planners_team() {
        let scenario = binding_batteries();
        let mut env = Env::new(scenario.clone()).unwrap();
        let slots = prior_slots(&mut env, TeamPrior::Lookahead, 6);
        assert!(
            slots
                .iter()
                .any(|(state, team)| *team != rationed_selection(state)),
            "the planner must differ from the rule in some slot for the test to tell"
        );
        for (state, team) in &slots {
            assert_eq!(
                TeamPrior::Lookahead.team(&state.clone()).as_ref(),
                Some(team)
            );
        }
        untrained_learners_send(TeamPrior::Lookahead, scenario);
    }

    #[test]
    fn without_the_prior_the_input_is_the_observation() {
        let mut env = Env::new(Scenario::default()).unwrap();
        env.reset(1);
        let mut out = Vec::new();
        TeamPrior::None.actor_obs(&env, &mut out);
        assert_eq!(out, env.high_observation());
        assert_eq!(TeamPrior::None.logit_offset(2.0), 0.0);
        out.clear();
        TeamPrior::Heuristic.actor_obs(&env, &mut out);
        let team = heuristic_selection(&env);
        let bits: Vec<f32> = team.iter().map(|&b| if b { 1.0 } else { 0.0 }).collect();
        assert_eq!(&out[high_obs_dim(env.num_auvs())..], &bits[..]);
    }
}
