//! Evaluation: every method on the same seeded episodes (same starts, targets and currents), with
//! deterministic policies, and an optional record of one episode's trajectories.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use uwsim::{AuvAction, Env, Scenario};

use crate::action::ACTION_DIM;
use crate::baseline;
use crate::error::{HrlError, Result};
use crate::hmappo::Hmappo;
use crate::maddpg::Maddpg;
use crate::mappo::Mappo;
use crate::seed::{Stream, derive};
use crate::stats::{EpisodeAccumulator, EpisodeStats};

/// A method under evaluation: how a team is picked at the start of each slot and how the
/// selected AUVs act each slice. Learned methods act deterministically.
pub trait Method {
    /// The team for the slot `env` is about to begin.
    fn team(&mut self, env: &Env, rng: &mut ChaCha8Rng) -> Result<Vec<bool>>;
    /// Every AUV's action for the next slice (AUVs outside the team are ignored by `env`).
    fn actions(&mut self, env: &Env, out: &mut [AuvAction]) -> Result<()>;
}

/// H-MAPPO: the trained selector, greedy (each AUV joins when its probability exceeds ½), and
/// the MAPPO actor's mean action.
pub struct HmappoMethod<'a> {
    agent: &'a Hmappo,
    low: Mappo,
}

impl<'a> HmappoMethod<'a> {
    /// Evaluates `agent`.
    pub fn new(agent: &'a Hmappo) -> Self {
        Self {
            agent,
            low: agent.low.clone(),
        }
    }
}

impl Method for HmappoMethod<'_> {
    fn team(&mut self, env: &Env, rng: &mut ChaCha8Rng) -> Result<Vec<bool>> {
        let obs = self.agent.selector_obs([env]);
        let picks = self.agent.select(&obs, 1, rng, true)?;
        first_team(
            picks
                .into_iter()
                .map(|p| self.agent.selector.team(env, &p.0)),
        )
    }

    fn actions(&mut self, env: &Env, out: &mut [AuvAction]) -> Result<()> {
        let mean = self.low.act_mean(env.low_observations(), 1)?;
        debug_assert_eq!(mean.len(), env.num_auvs() * ACTION_DIM);
        self.agent.actuator.actions(env, &mean, out);
        Ok(())
    }
}

/// The team of the first (the only) environment of a one-environment call.
fn first_team(mut teams: impl Iterator<Item = Vec<bool>>) -> Result<Vec<bool>> {
    teams
        .next()
        .ok_or(HrlError::Env(uwsim::UwsimError::EmptySelection))
}

/// MADDPG without exploration noise: each AUV joins when its participation output is
/// positive, then acts with its own actor.
pub struct MaddpgMethod<'a>(pub &'a Maddpg);

impl Method for MaddpgMethod<'_> {
    fn team(&mut self, env: &Env, _: &mut ChaCha8Rng) -> Result<Vec<bool>> {
        let views = self.0.slot_views(env);
        let teams = self.0.teams(&views, 1, None)?;
        first_team(teams.into_iter().map(|t| t.0))
    }

    fn actions(&mut self, env: &Env, out: &mut [AuvAction]) -> Result<()> {
        let raw = self
            .0
            .motions(env.low_observations(), env.selection(), 1, None)?;
        self.0.actuator.actions(env, &raw, out);
        Ok(())
    }
}

/// Random delegation: a uniformly random non-empty team, acting with another method's AUV
/// policy (so that only the selection differs).
pub struct RandomTeams<M>(pub M);

impl<M: Method> Method for RandomTeams<M> {
    fn team(&mut self, env: &Env, rng: &mut ChaCha8Rng) -> Result<Vec<bool>> {
        Ok(baseline::random_selection(env.num_auvs(), rng))
    }

    fn actions(&mut self, env: &Env, out: &mut [AuvAction]) -> Result<()> {
        self.0.actions(env, out)
    }
}

/// The teams of one method flown by another's actions: with the heuristic on one side and a
/// learner on the other, it tells which of the learner's two levels loses to the heuristic.
pub struct Mixed<'a> {
    /// Picks each slot's team.
    pub teams: Box<dyn Method + 'a>,
    /// Acts every slice.
    pub flight: Box<dyn Method + 'a>,
}

impl Method for Mixed<'_> {
    fn team(&mut self, env: &Env, rng: &mut ChaCha8Rng) -> Result<Vec<bool>> {
        self.teams.team(env, rng)
    }

    fn actions(&mut self, env: &Env, out: &mut [AuvAction]) -> Result<()> {
        self.flight.actions(env, out)
    }
}

/// The heuristic rule for both the team and the actions.
pub struct Heuristic;

/// A rule that picks teams only, flown by the heuristic's actions: every such rule is a
/// [`Method`] through this one implementation.
pub trait TeamRule {
    /// The team for the slot `env` is about to begin.
    fn choose_team(&mut self, env: &Env, rng: &mut ChaCha8Rng) -> Result<Vec<bool>>;
}

impl<R: TeamRule> Method for R {
    fn team(&mut self, env: &Env, rng: &mut ChaCha8Rng) -> Result<Vec<bool>> {
        self.choose_team(env, rng)
    }

    fn actions(&mut self, env: &Env, out: &mut [AuvAction]) -> Result<()> {
        baseline::heuristic_actions(env, out);
        Ok(())
    }
}

impl TeamRule for Heuristic {
    fn choose_team(&mut self, env: &Env, _: &mut ChaCha8Rng) -> Result<Vec<bool>> {
        Ok(baseline::heuristic_selection(env))
    }
}

/// The heuristic with a fixed team size k: the k nearest AUVs that can afford the trip
/// ([`baseline::team_of_size`]), flown by the heuristic's rule.
pub struct FixedTeam(pub usize);

impl TeamRule for FixedTeam {
    fn choose_team(&mut self, env: &Env, _: &mut ChaCha8Rng) -> Result<Vec<bool>> {
        Ok(baseline::team_of_size(env, self.0))
    }
}

/// The rationing heuristic: the heuristic's team rule within the slot's share of the fleet's
/// charge ([`baseline::rationed_selection`]), flown by the heuristic's rule.
pub struct Rationed;

impl TeamRule for Rationed {
    fn choose_team(&mut self, env: &Env, _: &mut ChaCha8Rng) -> Result<Vec<bool>> {
        Ok(baseline::rationed_selection(env))
    }
}

/// The myopic oracle: the best team of each slot, flown by the heuristic's rule, found by
/// flying every team ([`baseline::oracle_selection`]) or, with [`Oracle::greedy`], by the
/// bounded local search ([`baseline::greedy_oracle_selection`]). It counts how often the best
/// team is not the whole fleet.
#[derive(Debug, Default)]
pub struct Oracle {
    slots: usize,
    not_everyone: usize,
    greedy: bool,
}

impl Oracle {
    /// The exhaustive oracle for `num_auvs` AUVs; refused above [`baseline::ORACLE_MAX_AUVS`].
    pub fn new(num_auvs: usize) -> Result<Self> {
        if num_auvs > baseline::ORACLE_MAX_AUVS {
            return Err(baseline::too_many_for_oracle(num_auvs));
        }
        Ok(Self::default())
    }

    /// The bounded oracle (greedy add/drop search), for fleets where flying all 2^N − 1 teams
    /// per slot is too slow.
    pub fn greedy() -> Self {
        Self {
            greedy: true,
            ..Self::default()
        }
    }

    /// Share of the slots played so far whose best team was not all N AUVs (NaN before any).
    pub fn not_everyone_share(&self) -> f64 {
        self.not_everyone as f64 / self.slots as f64
    }
}

impl TeamRule for Oracle {
    fn choose_team(&mut self, env: &Env, _: &mut ChaCha8Rng) -> Result<Vec<bool>> {
        let team = if self.greedy {
            baseline::greedy_oracle_selection(env)?
        } else {
            baseline::oracle_selection(env)?
        };
        self.slots += 1;
        self.not_everyone += usize::from(!team.iter().all(|&g| g));
        Ok(team)
    }
}

/// One slot of a recorded episode.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SlotTrace {
    /// Target area centre and size (x, y, z, l, w), m.
    pub area: [f64; 5],
    /// Which AUVs were selected.
    pub selected: Vec<bool>,
    /// Sub-target centres and radii of the selected AUVs, m.
    pub subtargets: Vec<([f64; 3], f64)>,
    /// Per slice, every AUV's position after the slice, m.
    pub positions: Vec<Vec<[f64; 3]>>,
    /// Per slice, whether the team was covert.
    pub covert: Vec<bool>,
}

/// Plays `episodes` evaluation episodes (seeded from `seed`) with one method; with `trace`,
/// records every slot of the first episode.
pub fn evaluate(
    scenario: &Scenario,
    method: &mut dyn Method,
    episodes: usize,
    seed: u64,
    trace: Option<&mut Vec<SlotTrace>>,
) -> Result<Vec<EpisodeStats>> {
    evaluate_range(scenario, method, 0..episodes, seed, trace)
}

/// [`evaluate`] with the episodes shared out over the current thread pool: each worker plays a
/// contiguous block of them with its own method from `make`, and the rows come back in episode
/// order, the same bits for any number of threads (each episode is seeded by its index).
pub fn evaluate_parallel<M: Method>(
    scenario: &Scenario,
    make: impl Fn() -> M + Sync,
    episodes: usize,
    seed: u64,
) -> Result<Vec<EpisodeStats>> {
    use rayon::prelude::*;
    let workers = rayon::current_num_threads().clamp(1, episodes.max(1));
    let per = episodes.div_ceil(workers);
    let blocks: Vec<Result<Vec<EpisodeStats>>> = (0..workers)
        .into_par_iter()
        .map(|w| {
            let range = (w * per).min(episodes)..((w + 1) * per).min(episodes);
            evaluate_range(scenario, &mut make(), range, seed, None)
        })
        .collect();
    let mut stats = Vec::with_capacity(episodes);
    for block in blocks {
        stats.extend(block?);
    }
    Ok(stats)
}

/// Plays the evaluation episodes of `range` (episode e seeded from `seed` and e); with `trace`,
/// records every slot of episode 0 when the range holds it.
fn evaluate_range(
    scenario: &Scenario,
    method: &mut dyn Method,
    range: std::ops::Range<usize>,
    seed: u64,
    mut trace: Option<&mut Vec<SlotTrace>>,
) -> Result<Vec<EpisodeStats>> {
    let mut env = Env::new(scenario.clone())?;
    let n = env.num_auvs();
    let mut stats = Vec::with_capacity(range.len());
    let mut actions = vec![AuvAction::default(); n];
    for e in range {
        env.reset(derive(seed, Stream::EvalEpisode, e as u64));
        let mut rng = ChaCha8Rng::seed_from_u64(derive(seed, Stream::EvalSampling, e as u64));
        let mut acc = EpisodeAccumulator::default();
        while !env.episode_done() {
            let team = method.team(&env, &mut rng)?;
            env.begin_slot(&team)?;
            let mut slot = (e == 0 && trace.is_some()).then(|| start_trace(&env));
            while env.in_slot() {
                method.actions(&env, &mut actions)?;
                let covert = env.step(&actions)?.info.covert;
                if let Some(s) = slot.as_mut() {
                    s.positions
                        .push((0..n).map(|i| env.position_m(i).into()).collect());
                    s.covert.push(covert);
                }
            }
            if let Some(o) = env.slot_outcome() {
                acc.add(o);
            }
            if let (Some(t), Some(s)) = (trace.as_deref_mut(), slot) {
                t.push(s);
            }
        }
        stats.push(acc.finish(e));
    }
    Ok(stats)
}

fn start_trace(env: &Env) -> SlotTrace {
    let a = env.target_area();
    let sel = env.selection().to_vec();
    SlotTrace {
        area: [
            a.centre_m.x,
            a.centre_m.y,
            a.centre_m.z,
            a.length_m,
            a.width_m,
        ],
        subtargets: (0..env.num_auvs())
            .filter(|&i| sel[i])
            .map(|i| (env.subtarget_m(i).into(), env.radius_m(i)))
            .collect(),
        selected: sel,
        positions: vec![
            (0..env.num_auvs())
                .map(|i| env.position_m(i).into())
                .collect(),
        ],
        covert: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Shared out over threads, the episodes come back in order and to the bit.
    #[test]
    fn a_parallel_evaluation_equals_the_sequential_one() {
        let s = Scenario::default();
        let one = evaluate(&s, &mut Heuristic, 5, 9, None).unwrap();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let three = pool
            .install(|| evaluate_parallel(&s, || Heuristic, 5, 9))
            .unwrap();
        assert_eq!(one, three);
    }

    #[test]
    fn methods_see_the_same_episodes() {
        let s = Scenario::default();
        let a = evaluate(&s, &mut Heuristic, 2, 9, None).unwrap();
        let b = evaluate(&s, &mut Heuristic, 2, 9, None).unwrap();
        assert_eq!(a, b);
        let mut trace = Vec::new();
        let r = evaluate(&s, &mut RandomTeams(Heuristic), 1, 9, Some(&mut trace)).unwrap();
        assert_eq!(trace.len(), s.episode.slots_per_episode);
        assert!(r[0].completion_ratio > 0.5);
    }

    // Mixed takes the team from one method and every action from the other.
    #[test]
    fn mixed_takes_each_level_from_its_own_method() {
        let mut env = Env::new(Scenario::default()).unwrap();
        env.reset(3);
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let cfg = crate::config::TrainConfig {
            low_prior: crate::action::FlightPrior::None,
            ..Default::default()
        };
        let agent = Hmappo::new(env.scenario(), &cfg).unwrap();
        let mut mixed = Mixed {
            teams: Box::new(FixedTeam(1)),
            flight: Box::new(HmappoMethod::new(&agent)),
        };
        let team = mixed.team(&env, &mut rng).unwrap();
        assert_eq!(team, baseline::team_of_size(&env, 1));
        env.begin_slot(&team).unwrap();
        let mut got = vec![AuvAction::default(); env.num_auvs()];
        let (mut want, mut heuristic) = (got.clone(), got.clone());
        mixed.actions(&env, &mut got).unwrap();
        HmappoMethod::new(&agent).actions(&env, &mut want).unwrap();
        baseline::heuristic_actions(&env, &mut heuristic);
        assert_eq!(got, want);
        assert_ne!(got, heuristic, "the flight is not the team method's");
    }
}
