//! The heuristic, a hand-written rule for both decisions of the task: the team (the nearest
//! AUVs whose batteries cover the trip to the target area, as many as its estimate of the slot's
//! η asks for, the uploads sharing one covert budget), the flight (straight at the sub-target at that speed over the ground) and the powers (the
//! uploaders share the covert budget at Eve). It is a baseline of the learners and the prior
//! they learn residuals on, and the Python binding exposes it; `docs/ALGORITHMS.md`
//! ("Baselines") describes it.

use nalgebra::Vector3;

use crate::acoustics::link::{shannon_rate_bps, snr};
use crate::{AuvAction, Env, TaskPhase};

/// Cruising speed of the heuristic over the ground, m/s (in still water: drag 138 W, 100 m for
/// 9 kJ).
pub const CRUISE_SPEED_MPS: f64 = 1.5;

/// Share of the covert SNR budget γ* the heuristic uses (a margin against the clamp at P_min).
pub const COVERT_MARGIN: f64 = 0.9;

/// Seconds of station-keeping the heuristic budgets at the sub-target after the trip: the 10 s
/// scan and about 30 s of upload (the heuristic's mean upload delay on `configs/paper.toml`).
pub const HOLD_ALLOWANCE_S: f64 = 40.0;

/// Reserve on the estimated energy of a trip: an AUV is sent only if its battery holds this many
/// times the estimate (the estimate flies to the area's centre, not to the sub-target).
pub const ENERGY_RESERVE: f64 = 1.2;

/// The heuristic's velocity over the ground towards a point `to_m` away: straight at it at the
/// cruising speed, slowing down to land on it within the slice.
fn cruise_ground_velocity(to_m: Vector3<f64>, slice_s: f64) -> Vector3<f64> {
    let distance_m = to_m.norm();
    if distance_m < 1e-9 {
        return Vector3::zeros();
    }
    to_m / distance_m * (distance_m / slice_s).min(CRUISE_SPEED_MPS)
}

/// Estimated energy of AUV `n`'s task, J (Eq. 13 along the heuristic's own flight): fly straight
/// to the target area's centre at the cruising speed over the ground, slice by slice, with the
/// thrust compensating the current where the AUV is, then hold station against the current there
/// for [`HOLD_ALLOWANCE_S`]. `None` when the area is out of reach within the slot. The scan's
/// and the upload's own energies (about 0.1 kJ each) are left out.
pub fn trip_energy_j(env: &Env, n: usize) -> Option<f64> {
    let s = env.scenario();
    let dt = s.episode.slice_s;
    let goal = env.target_area().centre_m;
    let thrust_energy_j = |ground: Vector3<f64>, p: &Vector3<f64>| {
        crate::vehicle::energy::mobility_energy_j(
            &(ground - env.current().velocity_mps(p)),
            dt,
            &s.energy,
        )
    };
    let mut p = env.position_m(n);
    let mut energy_j = 0.0;
    for _ in 0..s.episode.slices_per_slot {
        if (goal - p).norm() < 1e-9 {
            let hold_slices = (HOLD_ALLOWANCE_S / dt).ceil();
            return Some(energy_j + hold_slices * thrust_energy_j(Vector3::zeros(), &goal));
        }
        let ground = cruise_ground_velocity(goal - p, dt);
        energy_j += thrust_energy_j(ground, &p);
        p += ground * dt;
    }
    None
}

/// Whether AUV `n`'s battery covers [`trip_energy_j`] with the [`ENERGY_RESERVE`].
fn can_afford_trip(env: &Env, n: usize) -> bool {
    trip_energy_j(env, n).is_some_and(|e| env.energy_j(n) > ENERGY_RESERVE * e)
}

/// The AUVs that can afford the trip ([`trip_energy_j`] with the [`ENERGY_RESERVE`]), nearest to
/// the target area's centre first, and the nearest AUV of all.
pub(crate) fn candidates(env: &Env) -> (Vec<usize>, usize) {
    let centre = env.target_area().centre_m;
    let mut order: Vec<usize> = (0..env.num_auvs()).collect();
    let dist = |i: usize| (env.position_m(i) - centre).norm();
    order.sort_by(|&a, &b| dist(a).total_cmp(&dist(b)).then(a.cmp(&b)));
    let nearest = order[0];
    order.retain(|&i| can_afford_trip(env, i));
    (order, nearest)
}

/// The team of the first `k` of `candidates` (the output of [`candidates`]), or of `nearest`
/// alone when there are none.
pub(crate) fn team_of_first(
    env: &Env,
    (candidates, nearest): &(Vec<usize>, usize),
    k: usize,
) -> Vec<bool> {
    let mut bits = vec![false; env.num_auvs()];
    for &i in candidates.iter().take(k) {
        bits[i] = true;
    }
    if candidates.is_empty() {
        bits[*nearest] = true;
    }
    bits
}

/// The team of at most `k` AUVs: the `k` nearest to the target area's centre among those that
/// can afford the trip ([`trip_energy_j`] with the [`ENERGY_RESERVE`]); the nearest AUV alone
/// when none can.
pub fn team_of_size(env: &Env, k: usize) -> Vec<bool> {
    team_of_first(env, &candidates(env), k)
}

/// The heuristic team: of the teams [`team_of_size`] makes (the k nearest AUVs that can afford
/// the trip, for k = 1 up to all that can), the one of the highest [`estimated_efficiency`],
/// ties to the larger team. A larger team covers more of the area but shares the covert budget
/// at Eve among more concurrent uploads, each slower; where covertness binds the estimate stops
/// adding AUVs before everyone who can afford the trip is sent. The candidates (and their trip
/// estimates) are worked out once for every k.
pub fn heuristic_selection(env: &Env) -> Vec<bool> {
    let found = candidates(env);
    let mut prefixes = TeamPrefixes::new(env, &found.0);
    let mut best = (f64::NEG_INFINITY, team_of_first(env, &found, 1));
    for k in 1..=found.0.len().max(1) {
        let team = team_of_first(env, &found, k);
        let eta = prefixes
            .next_efficiency()
            .unwrap_or_else(|| estimated_efficiency(env, &team));
        if eta >= best.0 {
            best = (eta, team);
        }
    }
    best.1
}

/// The heuristic's estimate of the η (Eq. 10 with Eq. 9's coverage) of the slot about to begin,
/// if `team` flies it as [`heuristic_actions`] does and all of its uploads overlap: the slot's
/// sub-targets are placed for the team as the environment places them; each member travels
/// straight to its sub-target at the cruising speed, scans it, then uploads its D′ = φπr² bits
/// at the Shannon rate to the central AUV that a power putting its SNR at Eve at 1/k of
/// [`COVERT_MARGIN`]·γ* gives (clamped to [P_min, P_max]); T_task is the slowest member's time.
/// A team that cannot finish within the slot scores 0, and so does one outside a slot's start
/// (a slot running, the episode over) or an empty one. The estimate ignores the current and the
/// dispatch, and assumes the worst overlap (uploads that start at different times share less).
pub fn estimated_efficiency(env: &Env, team: &[bool]) -> f64 {
    if env.in_slot() || env.episode_done() || team.len() != env.num_auvs() {
        return 0.0;
    }
    let members: Vec<usize> = (0..team.len()).filter(|&n| team[n]).collect();
    let radii: Vec<f64> = members.iter().map(|&n| env.radius_m(n)).collect();
    let at: Vec<Vector3<f64>> = members.iter().map(|&n| env.position_m(n)).collect();
    let centres = crate::task::place_subtargets(env.target_area(), &radii, &at);
    estimate(env, members.iter().copied().zip(centres))
}

/// The estimate of [`estimated_efficiency`] for the members and sub-target centres of
/// `placed`, in the order of the members' indices (the coverage sums their areas in that
/// order); 0 for no members.
fn estimate(env: &Env, placed: impl Iterator<Item = (usize, Vector3<f64>)> + Clone) -> f64 {
    let k = placed.clone().count();
    if k == 0 {
        return 0.0;
    }
    let s = env.scenario();
    let snr_share_at_eve = COVERT_MARGIN * env.max_covert_snr() / k as f64;
    let scan_s = std::f64::consts::TAU / s.task.scan_rate_rad_per_s;
    let task_s = placed
        .clone()
        .map(|(n, at)| {
            let travel_s = (at - env.position_m(n)).norm() / CRUISE_SPEED_MPS;
            travel_s + scan_s + upload_time_s(env, n, &at, snr_share_at_eve)
        })
        .fold(0.0, f64::max);
    if task_s > s.episode.slice_s * s.episode.slices_per_slot as f64 {
        return 0.0;
    }
    let radii = placed.map(|(n, _)| env.radius_m(n));
    crate::task::coverage(radii, env.target_area()) / task_s
}

/// [`estimated_efficiency`] of the teams of the first 1, 2, … of the candidates of
/// [`candidates`], one team at a time, each placing one more sub-target: the candidates are in
/// the environment's order of service (nearest to the area's centre first, ties by index), so
/// the first k of them get the centres a team of those k gets, as long as the grid is the same.
/// When a candidate's radius makes the grid finer, the placement starts again on the new grid.
/// Worth N placements for all N teams where one team at a time would place N²/2.
pub(crate) struct TeamPrefixes<'a> {
    env: &'a Env,
    candidates: &'a [usize],
    placement: crate::task::Placement<'a>,
    centres: Vec<Vector3<f64>>,
}

impl<'a> TeamPrefixes<'a> {
    /// The teams of `candidates` in `env`, none placed yet.
    pub(crate) fn new(env: &'a Env, candidates: &'a [usize]) -> Self {
        Self {
            env,
            candidates,
            placement: crate::task::Placement::new(env.target_area(), &[]),
            centres: Vec::with_capacity(candidates.len()),
        }
    }

    /// The estimate for the next team (one candidate more than the last), or `None` when every
    /// candidate is in.
    pub(crate) fn next_efficiency(&mut self) -> Option<f64> {
        let env = self.env;
        let k = self.centres.len() + 1;
        if k > self.candidates.len() || env.in_slot() || env.episode_done() {
            return None;
        }
        let first = &self.candidates[..k];
        let radii: Vec<f64> = first.iter().map(|&n| env.radius_m(n)).collect();
        let step_m = crate::task::grid_step_m(&radii);
        if k == 1 || step_m != self.placement.step_m() {
            self.placement = crate::task::Placement::new(env.target_area(), &radii);
            self.centres.clear();
            for &n in &first[..k - 1] {
                let c = self.placement.place(env.radius_m(n), &env.position_m(n));
                self.centres.push(c);
            }
        }
        let n = first[k - 1];
        let c = self.placement.place(env.radius_m(n), &env.position_m(n));
        self.centres.push(c);
        let mut placed: Vec<(usize, Vector3<f64>)> = first
            .iter()
            .copied()
            .zip(self.centres.iter().copied())
            .collect();
        placed.sort_by_key(|p| p.0);
        Some(estimate(env, placed.into_iter()))
    }
}

/// Seconds AUV `n` needs to upload its sub-target's D′ = φπr² bits from the sub-target at `at`,
/// at the power that puts its SNR at Eve at `snr_at_eve` (within [P_min, P_max]).
fn upload_time_s(env: &Env, n: usize, at: &Vector3<f64>, snr_at_eve: f64) -> f64 {
    let s = env.scenario();
    let sigma2 = env.noise_power_w();
    let loss_to = |p: [f64; 3]| env.path_loss_between(at, &Vector3::from(p));
    let power_w = (snr_at_eve * loss_to(s.geometry.eavesdropper_m) * sigma2)
        .clamp(s.fleet.p_min_w, s.fleet.p_max_w);
    let snr_at_central = snr(power_w, loss_to(s.geometry.central_m), sigma2);
    let r = env.radius_m(n);
    let bits = s.task.data_density_bit_per_m2 * std::f64::consts::PI * r * r;
    bits / shannon_rate_bps(s.acoustics.bandwidth_hz, snr_at_central)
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
        let ground = if env.arrived(n) {
            Vector3::zeros()
        } else {
            cruise_ground_velocity(env.subtarget_m(n) - p, s.episode.slice_s)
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

    // One placement for all the candidates' teams gives each team's estimate to the bit, with
    // radii that differ (the grid gets finer as smaller ones join) and with equal ones; and the
    // one-team estimate equals one on the slot begun for that team.
    #[test]
    fn team_prefixes_estimate_every_team_as_one_at_a_time_does() {
        for (capability_min, seed) in [(5.0, 1), (1.0, 2), (1.0, 3)] {
            let mut s = Scenario::default();
            s.fleet.num_auvs = 20;
            s.fleet.capability_min = capability_min;
            s.covert.epsilon = 0.02;
            let mut env = Env::new(s).unwrap();
            env.reset(seed);
            let found = candidates(&env);
            let mut prefixes = TeamPrefixes::new(&env, &found.0);
            for k in 1..=found.0.len() {
                let team = team_of_first(&env, &found, k);
                let one = estimated_efficiency(&env, &team);
                assert_eq!(
                    prefixes.next_efficiency(),
                    Some(one),
                    "k = {k}, seed {seed}"
                );
            }
            assert_eq!(prefixes.next_efficiency(), None);
            let team = team_of_first(&env, &found, 3);
            let mut begun = env.clone();
            begun.begin_slot(&team).unwrap();
            for n in (0..20).filter(|&n| team[n]) {
                let alone = crate::task::place_subtargets(
                    env.target_area(),
                    &(0..20)
                        .filter(|&i| team[i])
                        .map(|i| env.radius_m(i))
                        .collect::<Vec<_>>(),
                    &(0..20)
                        .filter(|&i| team[i])
                        .map(|i| env.position_m(i))
                        .collect::<Vec<_>>(),
                );
                assert!(alone.contains(&begun.subtarget_m(n)));
            }
            assert_eq!(
                estimated_efficiency(&begun, &team),
                0.0,
                "not at a slot's start"
            );
        }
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

    /// In still water the estimate is the cruise's drag and lift, slice by slice, plus the hold's
    /// lift; an area beyond the slot's reach has none.
    #[test]
    fn trip_energy_in_still_water_is_the_cruise_and_the_hold() {
        let mut s = Scenario::default();
        s.current.num_vortices = 0;
        let mut env = Env::new(s.clone()).unwrap();
        env.reset(5);
        let dt = s.episode.slice_s;
        let per_slice =
            |v: Vector3<f64>| crate::vehicle::energy::mobility_energy_j(&v, dt, &s.energy);
        for n in 0..env.num_auvs() {
            let to = env.target_area().centre_m - env.position_m(n);
            let d = to.norm();
            let full = (d / (CRUISE_SPEED_MPS * dt)).floor();
            let last_mps = (d - full * CRUISE_SPEED_MPS * dt) / dt;
            let hold = (HOLD_ALLOWANCE_S / dt) * per_slice(Vector3::zeros());
            let mut want = full * per_slice(to / d * CRUISE_SPEED_MPS) + hold;
            if last_mps > 1e-9 {
                want += per_slice(to / d * last_mps);
            }
            let got = trip_energy_j(&env, n).unwrap();
            assert!(
                (got - want).abs() < 1e-6 * want,
                "AUV {n}: {got} J against {want} J"
            );
        }
        s.episode.slices_per_slot = 2;
        let mut env = Env::new(s).unwrap();
        env.reset(5);
        assert!((0..env.num_auvs()).all(|n| trip_energy_j(&env, n).is_none()));
    }

    /// Counting the current and the hold, the heuristic's own flight seldom empties the battery
    /// of an AUV that could afford the trip: none of 373 on these ten episodes, where the earlier
    /// estimate (the cruise in still water) sent 366 and 20 of them ran out of energy.
    #[test]
    fn heuristic_teams_seldom_run_out_of_energy() {
        let mut env = Env::new(Scenario::default()).unwrap();
        let mut acts = vec![AuvAction::default(); env.num_auvs()];
        let (mut sent, mut emptied) = (0, 0);
        for seed in 0..10 {
            env.reset(seed);
            while !env.episode_done() {
                let team = heuristic_selection(&env);
                let afforded: Vec<bool> =
                    (0..team.len()).map(|n| can_afford_trip(&env, n)).collect();
                env.begin_slot(&team).unwrap();
                while env.in_slot() {
                    heuristic_actions(&env, &mut acts);
                    env.step(&acts).unwrap();
                }
                for n in (0..env.num_auvs()).filter(|&n| team[n] && afforded[n]) {
                    sent += 1;
                    emptied += usize::from(env.energy_j(n) <= 0.0);
                }
            }
        }
        assert!(
            emptied * 100 <= sent,
            "{emptied} of {sent} AUVs sent ran out of energy"
        );
    }

    /// η of the slot `env` is about to begin, flown by `team` with the heuristic's actions.
    fn slot_efficiency(env: &Env, team: &[bool]) -> f64 {
        let mut slot = env.clone();
        slot.begin_slot(team).unwrap();
        let mut acts = vec![AuvAction::default(); slot.num_auvs()];
        while slot.in_slot() {
            heuristic_actions(&slot, &mut acts);
            slot.step(&acts).unwrap();
        }
        slot.slot_outcome().unwrap().efficiency_per_s
    }

    /// Where covertness binds (ε = 0.01), sending everyone who can afford the trip makes every
    /// upload slow: the estimate sends fewer, and those slots deliver more η; at ε = 0.1, where
    /// it does not bind, the estimate sends nearly everyone.
    #[test]
    fn the_estimate_sizes_the_team_to_the_covert_budget() {
        let count = |team: &[bool]| team.iter().filter(|&&g| g).count();
        for (epsilon, tight) in [(0.01, true), (0.1, false)] {
            let mut s = Scenario::default();
            s.covert.epsilon = epsilon;
            let mut env = Env::new(s).unwrap();
            let (mut fewer, mut eta_rule, mut eta_all) = (0, 0.0, 0.0);
            for seed in 0..6 {
                env.reset(seed);
                let all = team_of_size(&env, env.num_auvs());
                let team = heuristic_selection(&env);
                assert!(count(&team) <= count(&all), "ε {epsilon}, seed {seed}");
                fewer += usize::from(count(&team) < count(&all));
                eta_rule += slot_efficiency(&env, &team);
                eta_all += slot_efficiency(&env, &all);
            }
            if tight {
                assert!(fewer >= 4, "ε {epsilon}: fewer on {fewer} slots of 6");
                assert!(
                    eta_rule > eta_all,
                    "ε {epsilon}: {eta_rule} against {eta_all}"
                );
            } else {
                assert!(fewer <= 3, "ε {epsilon}: fewer on {fewer} slots of 6");
            }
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
    }
}
