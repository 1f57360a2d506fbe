//! The baselines' rules: random delegation (a uniformly random non-empty team), the heuristic
//! (nearest AUVs that can afford the trip, straight flight at a cruising speed, uploads sharing
//! the covert budget at Eve), its rationing variant (the team within the slot's share of the
//! fleet's charge), teams of a fixed size, and the myopic oracle (the best team of each slot,
//! found by flying them all). The heuristic (`uwsim::heuristic`), its rationing
//! (`uwsim::rationing`) and random delegation (`uwsim::delegation`) live in the simulator, where
//! the Python binding uses them too, and are re-exported here. See `docs/ALGORITHMS.md`.

use std::collections::HashMap;

use uwsim::{AuvAction, Env};

use crate::error::{HrlError, Result};

pub use uwsim::delegation::random_selection;
pub use uwsim::heuristic::{
    COVERT_MARGIN, CRUISE_SPEED_MPS, heuristic_actions, heuristic_selection, team_of_size,
};
pub use uwsim::rationing::{rationed_selection, slot_ration_j};

/// The myopic oracle's team: flies every non-empty team (2^N − 1 of them) through the slot that
/// `env` is about to begin, on a copy of the environment, with [`heuristic_actions`], and
/// returns the team of the highest η = ς/T_task of that slot (ties go to the larger team, the
/// fuller bit pattern first). It ignores what the choice costs later slots.
pub fn oracle_selection(env: &Env) -> Result<Vec<bool>> {
    let n = env.num_auvs();
    if n > ORACLE_MAX_AUVS {
        return Err(too_many_for_oracle(n));
    }
    let mut slot = SlotTrial::new(env);
    for mask in 1..=full_mask(n) {
        slot.efficiency(mask)?;
    }
    Ok(team_of_mask(slot.best.1, n))
}

/// The bounded oracle's team, a local search where the exhaustive one is too slow: it flies
/// every team of one and of two AUVs, then climbs from each of the [`GREEDY_STARTS`] best of
/// them, from the whole fleet and from the heuristic's team: at each step it flies every team
/// one AUV away (one added or one dropped) and moves to the best if it raises η, until none does.
/// It returns the best team it flew (ties as [`oracle_selection`]'s), never worse than those
/// starts, and flies about N²/2 + a few N teams instead of 2^N − 1. At most 64 AUVs.
pub fn greedy_oracle_selection(env: &Env) -> Result<Vec<bool>> {
    let n = env.num_auvs();
    if n > GREEDY_ORACLE_MAX_AUVS {
        return Err(HrlError::Unsupported {
            method: "oracle-greedy",
            reason: format!("it takes at most {GREEDY_ORACLE_MAX_AUVS} AUVs, got N = {n}"),
        });
    }
    let mut slot = SlotTrial::new(env);
    let mut small: Vec<(f64, u64)> = Vec::new();
    for i in 0..n {
        for j in i..n {
            let mask = 1 << i | 1 << j;
            small.push((slot.efficiency(mask)?, mask));
        }
    }
    small.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.cmp(&a.1)));
    let heuristic = heuristic_selection(env);
    let mut starts: Vec<u64> = small.iter().take(GREEDY_STARTS).map(|s| s.1).collect();
    starts.extend([full_mask(n), mask_of_team(&heuristic)]);
    for start in starts {
        slot.climb(start, n)?;
    }
    Ok(team_of_mask(slot.best.1, n))
}

/// How many of the best teams of one and two AUVs [`greedy_oracle_selection`] climbs from.
pub const GREEDY_STARTS: usize = 3;

/// The largest fleet the bounded oracle takes (teams are bit masks of a `u64`).
pub const GREEDY_ORACLE_MAX_AUVS: usize = 64;

/// One slot about to begin, with the η of every team flown through it so far.
struct SlotTrial<'a> {
    env: &'a Env,
    acts: Vec<AuvAction>,
    flown: HashMap<u64, f64>,
    /// The best (η, mask) flown: ties go to the larger mask.
    best: (f64, u64),
}

impl<'a> SlotTrial<'a> {
    fn new(env: &'a Env) -> Self {
        Self {
            env,
            acts: vec![AuvAction::default(); env.num_auvs()],
            flown: HashMap::new(),
            best: (f64::NEG_INFINITY, 0),
        }
    }

    /// η of the slot flown with team `mask` and the heuristic's actions, on a copy of the
    /// environment (each team is flown once).
    fn efficiency(&mut self, mask: u64) -> Result<f64> {
        if let Some(&eta) = self.flown.get(&mask) {
            return Ok(eta);
        }
        let team = team_of_mask(mask, self.env.num_auvs());
        let mut sim = self.env.clone();
        sim.begin_slot(&team)?;
        while sim.in_slot() {
            heuristic_actions(&sim, &mut self.acts);
            sim.step(&self.acts)?;
        }
        let eta = sim.slot_outcome().map_or(0.0, |o| o.efficiency_per_s);
        self.flown.insert(mask, eta);
        if (eta, mask) > self.best {
            self.best = (eta, mask);
        }
        Ok(eta)
    }

    /// Hill-climbs from `mask` over the teams one AUV away until none raises η.
    fn climb(&mut self, mut mask: u64, n: usize) -> Result<()> {
        let mut eta = self.efficiency(mask)?;
        loop {
            let mut step = (eta, mask);
            for i in 0..n {
                let next = mask ^ 1 << i;
                if next != 0 {
                    let e = self.efficiency(next)?;
                    if e > step.0 {
                        step = (e, next);
                    }
                }
            }
            if step.1 == mask {
                return Ok(());
            }
            (eta, mask) = step;
        }
    }
}

/// The team of all `n` AUVs as a bit mask.
fn full_mask(n: usize) -> u64 {
    u64::MAX >> (64 - n)
}

/// The team whose members are the set bits of `mask`.
fn team_of_mask(mask: u64, n: usize) -> Vec<bool> {
    (0..n).map(|i| mask >> i & 1 == 1).collect()
}

/// The bit mask of `team`.
fn mask_of_team(team: &[bool]) -> u64 {
    team.iter()
        .enumerate()
        .filter(|t| *t.1)
        .fold(0, |m, (i, _)| m | 1 << i)
}

/// The largest fleet the oracle searches (2^12 − 1 = 4095 teams per slot).
pub const ORACLE_MAX_AUVS: usize = 12;

/// The error for a fleet larger than [`ORACLE_MAX_AUVS`].
pub fn too_many_for_oracle(num_auvs: usize) -> HrlError {
    HrlError::Unsupported {
        method: "oracle",
        reason: format!(
            "it flies all 2^N - 1 teams and takes at most {ORACLE_MAX_AUVS} AUVs, got N = {num_auvs}"
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use uwsim::{Scenario, TaskPhase};

    /// Plays one slot from `env` (cloned) with `team` and the heuristic's actions; returns η and
    /// the slices in which uploads overlapped and were covert, and those that were not.
    fn play(env: &Env, team: &[bool]) -> (f64, usize, usize) {
        let mut sim = env.clone();
        sim.begin_slot(team).unwrap();
        let mut acts = vec![AuvAction::default(); sim.num_auvs()];
        let (mut shared, mut breaches) = (0, 0);
        while sim.in_slot() {
            heuristic_actions(&sim, &mut acts);
            let uploading = (0..sim.num_auvs())
                .filter(|&n| sim.selection()[n] && sim.task_phase(n) == TaskPhase::Uploading)
                .count();
            let covert = sim.step(&acts).unwrap().info.covert;
            shared += usize::from(uploading >= 2 && covert);
            breaches += usize::from(!covert);
        }
        (
            sim.slot_outcome().unwrap().efficiency_per_s,
            shared,
            breaches,
        )
    }

    #[test]
    fn concurrent_uploads_share_the_budget_at_every_epsilon() {
        for epsilon in [0.01, 0.02, 0.05, 0.1] {
            let mut s = Scenario::default();
            s.covert.epsilon = epsilon;
            let mut env = Env::new(s).unwrap();
            let (mut shared, mut breaches) = (0, 0);
            for seed in 0..6 {
                env.reset(seed);
                let (_, sh, br) = play(&env, &[true; 5]);
                shared += sh;
                breaches += br;
            }
            assert!(
                shared > 20,
                "ε {epsilon}: only {shared} shared upload slices"
            );
            assert_eq!(breaches, 0, "ε {epsilon}: {breaches} breaches");
        }
    }

    /// The oracle's team is the best of all 31 on the slot it is about to play.
    #[test]
    fn the_oracle_beats_every_team_on_its_slot() {
        let mut s = Scenario::default();
        s.covert.epsilon = 0.02;
        let mut env = Env::new(s).unwrap();
        let mut strictly_better = 0;
        for seed in 0..4 {
            env.reset(seed);
            let best = oracle_selection(&env).unwrap();
            let (eta_best, _, _) = play(&env, &best);
            for mask in 1u32..32 {
                let team: Vec<bool> = (0..5).map(|i| mask >> i & 1 == 1).collect();
                assert!(play(&env, &team).0 <= eta_best, "seed {seed}, mask {mask}");
            }
            strictly_better += usize::from(play(&env, &[true; 5]).0 < eta_best);
        }
        assert!(strictly_better >= 1, "the whole fleet was always best");
        let mut big = Scenario::default();
        big.fleet.num_auvs = ORACLE_MAX_AUVS + 1;
        let mut env = Env::new(big).unwrap();
        env.reset(0);
        assert!(matches!(
            oracle_selection(&env),
            Err(HrlError::Unsupported { .. })
        ));
    }

    /// The bounded search finds the exhaustive oracle's η, or nearly, on slots where the whole
    /// fleet is not the best team (7 AUVs at ε = 0.02, Eve in a corner: the scenario where
    /// team choice matters), and never does worse than the whole fleet or the heuristic's team.
    #[test]
    fn the_greedy_oracle_comes_close_to_the_exhaustive_one() {
        let mut s = Scenario::default();
        s.fleet.num_auvs = 7;
        s.covert.epsilon = 0.02;
        s.geometry.eavesdropper_m = [-95.0, -95.0, -5.0];
        let mut env = Env::new(s).unwrap();
        let (mut greedy_sum, mut exhaustive_sum) = (0.0, 0.0);
        let (mut same, mut not_everyone) = (0, 0);
        for seed in 0..6 {
            env.reset(seed);
            let exhaustive = oracle_selection(&env).unwrap();
            let greedy = greedy_oracle_selection(&env).unwrap();
            let (eta_e, eta_g) = (play(&env, &exhaustive).0, play(&env, &greedy).0);
            assert!(eta_g <= eta_e, "seed {seed}");
            assert!(eta_g >= play(&env, &[true; 7]).0, "seed {seed}");
            assert!(
                eta_g >= play(&env, &heuristic_selection(&env)).0,
                "seed {seed}"
            );
            greedy_sum += eta_g;
            exhaustive_sum += eta_e;
            same += usize::from(greedy == exhaustive);
            not_everyone += usize::from(exhaustive.iter().any(|&g| !g));
        }
        // Half of these slots' best teams leave an AUV home, so sending everyone fails this.
        assert!(not_everyone >= 3, "{not_everyone} slots leave an AUV home");
        assert!(same >= 5, "the same team on {same} slots of 6");
        assert!(
            greedy_sum >= 0.99 * exhaustive_sum,
            "{greedy_sum} against {exhaustive_sum}"
        );
    }
}
