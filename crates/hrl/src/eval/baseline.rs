//! The baselines' rules: random delegation (a uniformly random non-empty team), the heuristic
//! (nearest AUVs that can afford the trip, straight flight at a cruising speed, uploads sharing
//! the covert budget at Eve), teams of a fixed size, and the myopic oracle (the best team of each
//! slot, found by flying them all). The heuristic (`uwsim::heuristic`) and random
//! delegation (`uwsim::delegation`) live in the simulator, where the Python binding uses them
//! too, and are re-exported here. See `docs/ALGORITHMS.md`.

use uwsim::{AuvAction, Env};

use crate::error::{HrlError, Result};

pub use uwsim::delegation::random_selection;
pub use uwsim::heuristic::{
    COVERT_MARGIN, CRUISE_SPEED_MPS, heuristic_actions, heuristic_selection, team_of_size,
};

/// The myopic oracle's team: flies every non-empty team (2^N − 1 of them) through the slot that
/// `env` is about to begin, on a copy of the environment, with [`heuristic_actions`], and
/// returns the team of the highest η = ς/T_task of that slot (ties go to the larger team, the
/// fuller bit pattern first). It ignores what the choice costs later slots.
pub fn oracle_selection(env: &Env) -> Result<Vec<bool>> {
    let n = env.num_auvs();
    if n > ORACLE_MAX_AUVS {
        return Err(too_many_for_oracle(n));
    }
    let mut acts = vec![AuvAction::default(); n];
    let mut best = (f64::NEG_INFINITY, vec![true; n]);
    for mask in (1u32..(1 << n)).rev() {
        let team: Vec<bool> = (0..n).map(|i| mask >> i & 1 == 1).collect();
        let mut sim = env.clone();
        sim.begin_slot(&team)?;
        while sim.in_slot() {
            heuristic_actions(&sim, &mut acts);
            sim.step(&acts)?;
        }
        let eta = sim.slot_outcome().map_or(0.0, |o| o.efficiency_per_s);
        if eta > best.0 {
            best = (eta, team);
        }
    }
    Ok(best.1)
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
}
