//! The baselines' rules: random delegation (a uniformly random non-empty team), the heuristic
//! (nearest AUVs that can afford the trip, straight flight at a cruising speed, uploads sharing
//! the covert budget at Eve), teams of a fixed size, and the myopic oracle (the best team of each
//! slot, found by flying them all). See `docs/ALGORITHMS.md`.

use nalgebra::Vector3;
use rand::Rng;
use uwsim::{AuvAction, Env, TaskPhase};

use crate::error::{HrlError, Result};

/// Cruising speed of the heuristic through the water, m/s (drag 138 W; 100 m cost 9 kJ).
pub const CRUISE_SPEED_MPS: f64 = 1.5;

/// Share of the covert SNR budget γ* the heuristic uses (a margin against the clamp at P_min).
pub const COVERT_MARGIN: f64 = 0.9;

/// A uniformly random non-empty subset of `n` AUVs (each of the 2ⁿ − 1 equally likely).
pub fn random_selection(n: usize, rng: &mut impl Rng) -> Vec<bool> {
    loop {
        let bits: Vec<bool> = (0..n).map(|_| rng.random::<bool>()).collect();
        if bits.iter().any(|&b| b) {
            return bits;
        }
    }
}

/// Energy to fly `distance_m` at the cruising speed and hover out the rest of a slot, J.
fn trip_energy_j(env: &Env, distance_m: f64) -> f64 {
    let s = env.scenario();
    let v = Vector3::new(CRUISE_SPEED_MPS, 0.0, 0.0);
    let per_slice = uwsim::energy::mobility_energy_j(&v, s.episode.slice_s, &s.energy);
    per_slice * (distance_m / (CRUISE_SPEED_MPS * s.episode.slice_s)).ceil()
}

/// The team of at most `k` AUVs: the `k` nearest to the target area's centre among those whose
/// battery covers the trip at the cruising speed; the nearest AUV alone when none can.
pub fn team_of_size(env: &Env, k: usize) -> Vec<bool> {
    let n = env.num_auvs();
    let centre = env.target_area().centre_m;
    let mut order: Vec<usize> = (0..n).collect();
    let dist = |i: usize| (env.position_m(i) - centre).norm();
    order.sort_by(|&a, &b| dist(a).total_cmp(&dist(b)).then(a.cmp(&b)));
    let mut bits = vec![false; n];
    for &i in order
        .iter()
        .filter(|&&i| env.energy_j(i) > trip_energy_j(env, dist(i)))
        .take(k)
    {
        bits[i] = true;
    }
    if !bits.iter().any(|&b| b) {
        bits[order[0]] = true;
    }
    bits
}

/// The heuristic team: every AUV whose battery covers the trip to the target area at the
/// cruising speed (at least the nearest one), one sub-target each.
pub fn heuristic_selection(env: &Env) -> Vec<bool> {
    team_of_size(env, env.num_auvs())
}

/// The heuristic control of every AUV for one slice. Flight: head straight for the sub-target
/// at the cruising speed over the ground (thrust compensates the current), hold station while
/// uploading (the environment holds it during the scan). Power: AUVs not uploading transmit at
/// P_min; the uploaders share what is left of [`COVERT_MARGIN`]·γ* at Eve, each getting the
/// power that puts its SNR at its share (at its own distance to Eve), clamped to
/// [P_min, P_max], with the share of an uploader held at P_max passed on to the others.
pub fn heuristic_actions(env: &Env, out: &mut [AuvAction]) {
    let s = env.scenario();
    for (n, act) in out.iter_mut().enumerate() {
        let p = env.position_m(n);
        let current = env.current().velocity_mps(&p);
        let to_sub = env.subtarget_m(n) - p;
        let ground = if env.arrived(n) || to_sub.norm() < 1e-9 {
            Vector3::zeros()
        } else {
            let step = (to_sub.norm() / s.episode.slice_s).min(CRUISE_SPEED_MPS);
            to_sub.normalize() * step
        };
        let thrust = ground - current;
        *act = AuvAction {
            power_w: s.fleet.p_min_w,
            thrust_mps: [thrust.x, thrust.y, thrust.z],
        };
    }
    share_covert_budget(env, out);
}

/// Sets the uploaders' powers of [`heuristic_actions`] (see there) by water-filling the SNR
/// budget left at Eve after the other transmitting AUVs' P_min.
fn share_covert_budget(env: &Env, out: &mut [AuvAction]) {
    let s = env.scenario();
    let eve = Vector3::from(s.geometry.eavesdropper_m);
    let sigma2 = env.noise_power_w();
    // Per transmitting AUV, the power that gives Eve an SNR of 1: P = γ·A(d_e)·σ².
    let unit_power = |n: usize| env.path_loss_between(&env.position_m(n), &eve) * sigma2;
    let transmitting = |n: usize| env.selection()[n] && env.task_phase(n) != TaskPhase::Delivered;
    let uploading = |n: usize| transmitting(n) && env.task_phase(n) == TaskPhase::Uploading;
    let mut budget = COVERT_MARGIN * env.max_covert_snr();
    for n in (0..out.len()).filter(|&n| transmitting(n) && !uploading(n)) {
        budget -= s.fleet.p_min_w / unit_power(n);
    }
    let mut open: Vec<usize> = (0..out.len()).filter(|&n| uploading(n)).collect();
    while !open.is_empty() {
        let share = budget.max(0.0) / open.len() as f64;
        let capped: Vec<usize> = open
            .iter()
            .copied()
            .filter(|&n| share * unit_power(n) >= s.fleet.p_max_w)
            .collect();
        if capped.is_empty() {
            for &n in &open {
                out[n].power_w = (share * unit_power(n)).clamp(s.fleet.p_min_w, s.fleet.p_max_w);
            }
            return;
        }
        for &n in &capped {
            out[n].power_w = s.fleet.p_max_w;
            budget -= s.fleet.p_max_w / unit_power(n);
        }
        open.retain(|n| !capped.contains(n));
    }
}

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
    use rand::SeedableRng;
    use uwsim::Scenario;

    #[test]
    fn random_selection_is_never_empty_and_covers_all_subsets() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        let mut seen = std::collections::HashSet::new();
        for _ in 0..2000 {
            let b = random_selection(3, &mut rng);
            assert!(b.iter().any(|&x| x));
            seen.insert(b);
        }
        assert_eq!(seen.len(), 7);
    }

    #[test]
    fn heuristic_stays_covert_and_completes() {
        let mut env = Env::new(Scenario::default()).unwrap();
        env.reset(3);
        let sel = heuristic_selection(&env);
        env.begin_slot(&sel).unwrap();
        let mut acts = vec![AuvAction::default(); env.num_auvs()];
        let mut breaches = 0;
        while env.in_slot() {
            heuristic_actions(&env, &mut acts);
            breaches += usize::from(!env.step(&acts).unwrap().info.covert);
        }
        let out = env.slot_outcome().unwrap();
        assert_eq!(out.completion_ratio, 1.0, "{out:?}");
        assert!(breaches <= 1, "{breaches} breaches");
    }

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

    #[test]
    fn team_of_size_takes_the_nearest_affordable_auvs() {
        let mut env = Env::new(Scenario::default()).unwrap();
        env.reset(4);
        let centre = env.target_area().centre_m;
        let dist = |n: usize| (env.position_m(n) - centre).norm();
        for k in 1..=5 {
            let team = team_of_size(&env, k);
            let picked: Vec<usize> = (0..5).filter(|&n| team[n]).collect();
            assert_eq!(
                picked.len(),
                k,
                "full batteries: every AUV can afford the trip"
            );
            let farthest = picked.iter().map(|&n| dist(n)).fold(0.0, f64::max);
            assert!((0..5).filter(|n| !team[*n]).all(|n| dist(n) >= farthest));
        }
        assert_eq!(team_of_size(&env, 5), heuristic_selection(&env));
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
