//! The baselines' rules: random delegation (a uniformly random non-empty team) and the heuristic
//! (nearest AUVs that can afford the trip, straight flight at a cruising speed, the largest
//! power the covertness bound allows the team). See `docs/ALGORITHMS.md`.

use nalgebra::Vector3;
use rand::Rng;
use uwsim::{AuvAction, Env};

/// Cruising speed of the heuristic through the water, m/s (drag 138 W; 100 m cost 9 kJ).
pub const CRUISE_SPEED_MPS: f64 = 1.5;

/// Share of the covert SNR budget the heuristic uses (a margin against the clamp at P_min).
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

/// The heuristic team: every AUV whose battery covers the trip to the target area at the
/// cruising speed (nearest first; at least the nearest one), one sub-target each.
pub fn heuristic_selection(env: &Env) -> Vec<bool> {
    let n = env.num_auvs();
    let centre = env.target_area().centre_m;
    let mut order: Vec<usize> = (0..n).collect();
    let dist = |i: usize| (env.position_m(i) - centre).norm();
    order.sort_by(|&a, &b| dist(a).total_cmp(&dist(b)));
    let mut bits = vec![false; n];
    for &i in &order {
        bits[i] = env.energy_j(i) > trip_energy_j(env, dist(i));
    }
    if !bits.iter().any(|&b| b) {
        bits[order[0]] = true;
    }
    bits
}

/// The heuristic control of every AUV for one slice: head straight for the sub-target at the
/// cruising speed over the ground (thrust compensates the current), hold station once arrived,
/// and transmit at an equal share of the team's covert SNR budget, clamped to [P_min, P_max].
pub fn heuristic_actions(env: &Env, out: &mut [AuvAction]) {
    let s = env.scenario();
    let team = env.selection().iter().filter(|&&g| g).count().max(1) as f64;
    let eve = Vector3::from(s.geometry.eavesdropper_m);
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
        let share = COVERT_MARGIN * env.max_covert_snr() / team;
        let power = share * env.path_loss_between(&p, &eve) * env.noise_power_w();
        *act = AuvAction {
            power_w: power.clamp(s.fleet.p_min_w, s.fleet.p_max_w),
            thrust_mps: [thrust.x, thrust.y, thrust.z],
        };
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
}
