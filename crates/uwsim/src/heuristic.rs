//! The heuristic, a hand-written rule for both decisions of the task: the team (every AUV whose
//! battery covers the trip to the target area at a cruising speed), the flight (straight at the
//! sub-target at that speed over the ground) and the powers (the uploaders share the covert
//! budget at Eve). It is a baseline of the learners and the prior they learn residuals on, and
//! the Python binding exposes it; `docs/ALGORITHMS.md` ("Baselines") describes it.

use nalgebra::Vector3;

use crate::{AuvAction, Env, TaskPhase};

/// Cruising speed of the heuristic through the water, m/s (drag 138 W; 100 m cost 9 kJ).
pub const CRUISE_SPEED_MPS: f64 = 1.5;

/// Share of the covert SNR budget γ* the heuristic uses (a margin against the clamp at P_min).
pub const COVERT_MARGIN: f64 = 0.9;

/// Energy to fly `distance_m` at the cruising speed and hover out the rest of a slot, J.
fn trip_energy_j(env: &Env, distance_m: f64) -> f64 {
    let s = env.scenario();
    let v = Vector3::new(CRUISE_SPEED_MPS, 0.0, 0.0);
    let per_slice = crate::energy::mobility_energy_j(&v, s.episode.slice_s, &s.energy);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;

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
}
