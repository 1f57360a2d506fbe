//! Behaviour of the dual-timescale environment: phases, masks, determinism and robustness.

use proptest::prelude::*;
use uwsim::{AuvAction, Env, LOW_OBS_DIM, Scenario, UwsimError, high_obs_dim};

fn env() -> Env {
    Env::new(Scenario::default()).unwrap()
}

/// Flies every selected AUV straight at its sub-target at `speed` with `power_w`.
fn straight_actions(env: &Env, speed: f64, power_w: f64) -> Vec<AuvAction> {
    (0..env.num_auvs())
        .map(|n| {
            let d = env.subtarget_m(n) - env.position_m(n);
            let v = if d.norm() > 1e-9 {
                d / d.norm() * speed
            } else {
                d
            };
            AuvAction {
                power_w,
                thrust_mps: [v.x, v.y, v.z],
            }
        })
        .collect()
}

/// Runs a whole episode with the straight policy, returning every observation and reward bit.
fn trajectory_bits(seed: u64) -> Vec<u64> {
    let mut e = env();
    let mut bits: Vec<u64> = e.reset(seed).iter().map(|x| x.to_bits() as u64).collect();
    let all = vec![true; e.num_auvs()];
    while !e.episode_done() {
        e.begin_slot(&all).unwrap();
        while e.in_slot() {
            let a = straight_actions(&e, 2.0, 0.05);
            e.step(&a).unwrap();
            bits.extend(e.low_observations().iter().map(|x| x.to_bits() as u64));
            bits.extend(e.rewards().iter().map(|x| x.to_bits()));
        }
        bits.push(e.slot_outcome().unwrap().high_reward.to_bits());
    }
    bits
}

#[test]
fn same_seed_same_bits_other_seed_other_run() {
    let a = trajectory_bits(11);
    assert_eq!(a, trajectory_bits(11));
    assert_ne!(a, trajectory_bits(12));
}

#[test]
fn observation_sizes_follow_the_contract() {
    let mut e = env();
    assert_eq!(e.reset(1).len(), high_obs_dim(5));
    let obs = e.begin_slot(&[true, false, true, false, false]).unwrap();
    assert_eq!(obs.len(), 5 * LOW_OBS_DIM);
    // AUVs not selected observe zeros.
    assert!(obs[LOW_OBS_DIM..2 * LOW_OBS_DIM].iter().all(|&x| x == 0.0));
    assert!(obs[..LOW_OBS_DIM].iter().any(|&x| x != 0.0));
}

#[test]
fn phases_are_enforced() {
    let mut e = env();
    e.reset(1);
    let a = vec![AuvAction::default(); 5];
    assert!(matches!(e.step(&a), Err(UwsimError::WrongPhase(_))));
    assert_eq!(
        e.begin_slot(&[false; 5]).unwrap_err(),
        UwsimError::EmptySelection
    );
    assert!(matches!(
        e.begin_slot(&[true; 4]),
        Err(UwsimError::WrongLength {
            expected: 5,
            got: 4,
            ..
        })
    ));
    e.begin_slot(&[true; 5]).unwrap();
    assert!(matches!(
        e.begin_slot(&[true; 5]),
        Err(UwsimError::WrongPhase(_))
    ));
    assert!(matches!(
        e.step(&a[..3]),
        Err(UwsimError::WrongLength { .. })
    ));
}

#[test]
fn nan_action_is_refused_and_changes_nothing() {
    let mut e = env();
    e.reset(4);
    e.begin_slot(&[true; 5]).unwrap();
    let before = e.low_observations().to_vec();
    let mut a = vec![AuvAction::default(); 5];
    a[2].thrust_mps[1] = f64::NAN;
    let err = e.step(&a).unwrap_err();
    assert!(matches!(
        err,
        UwsimError::NonFiniteAction {
            auv: 2,
            what: "thrust_mps[1]",
            ..
        }
    ));
    a[2].thrust_mps[1] = 0.0;
    a[3].power_w = f64::INFINITY;
    assert!(matches!(
        e.step(&a),
        Err(UwsimError::NonFiniteAction { auv: 3, .. })
    ));
    assert_eq!(before, e.low_observations());
    // A NaN in an AUV that is not selected is ignored.
    let mut e = env();
    e.reset(4);
    e.begin_slot(&[true, false, false, false, false]).unwrap();
    let mut a = vec![AuvAction::default(); 5];
    a[1].power_w = f64::NAN;
    e.step(&a).unwrap();
}

#[test]
fn unselected_auvs_neither_move_nor_spend() {
    let mut e = env();
    e.reset(9);
    let sel = [true, false, true, false, true];
    e.begin_slot(&sel).unwrap();
    let p1 = e.position_m(1);
    let e1 = e.energy_j(1);
    while e.in_slot() {
        let a = straight_actions(&e, 3.0, 2.0);
        e.step(&a).unwrap();
        assert_eq!(e.rewards()[1], 0.0);
    }
    assert_eq!(e.position_m(1), p1);
    assert_eq!(e.energy_j(1), e1);
    let out = e.slot_outcome().unwrap();
    assert!(!out.auvs[1].selected && out.auvs[1].energy_j == 0.0);
    assert_eq!(out.selected, 3);
}

#[test]
fn flying_straight_completes_the_task() {
    let mut e = env();
    e.reset(21);
    e.begin_slot(&[true; 5]).unwrap();
    let mut last = None;
    while e.in_slot() {
        let a = straight_actions(&e, 4.0, 0.5);
        last = Some(e.step(&a).unwrap().clone());
    }
    let last = last.unwrap();
    assert!(last.terminated && !last.truncated);
    let out = e.slot_outcome().unwrap();
    assert_eq!(out.completion_ratio, 1.0);
    assert!((out.coverage - 0.3103).abs() < 1e-3, "{}", out.coverage);
    assert!(out.task_time_s > 10.0 && out.efficiency_per_s > 0.0);
    let longest = out.auvs.iter().map(|a| a.total_s()).fold(0.0, f64::max);
    assert_eq!(out.task_time_s, longest);
    for a in &out.auvs {
        assert!(a.arrived && a.scan_s == 10.0 && a.upload_s > 0.0 && a.dispatch_s > 0.0);
    }
}

#[test]
fn standing_still_is_truncated_at_the_time_limit() {
    let mut e = env();
    e.reset(5);
    e.begin_slot(&[true; 5]).unwrap();
    let a = vec![
        AuvAction {
            power_w: 0.01,
            thrust_mps: [0.0; 3]
        };
        5
    ];
    let mut slices = 0;
    let mut last = None;
    while e.in_slot() {
        last = Some(e.step(&a).unwrap().clone());
        slices += 1;
    }
    assert_eq!(slices, 100);
    let last = last.unwrap();
    // Drifting in the current might bring an AUV in; it must not bring all of them.
    assert!(last.truncated && !last.terminated);
    let out = e.slot_outcome().unwrap();
    assert!(out.completion_ratio < 1.0);
    assert_eq!(out.slices, 100);
}

#[test]
fn loud_team_near_eve_breaks_covertness() {
    let mut s = Scenario::default();
    s.current.num_vortices = 0;
    let mut e = Env::new(s).unwrap();
    e.reset(3);
    e.begin_slot(&[true; 5]).unwrap();
    let loud = vec![
        AuvAction {
            power_w: 2.0,
            thrust_mps: [0.0; 3]
        };
        5
    ];
    let quiet = vec![
        AuvAction {
            power_w: 0.01,
            thrust_mps: [0.0; 3]
        };
        5
    ];
    // Five AUVs at P_max are covert only beyond 200.7 m of Eve; somewhere in the box they are not.
    let info = e.step(&loud).unwrap().info.clone();
    let min_d = (0..5)
        .map(|n| (e.position_m(n) - nalgebra::Vector3::new(70.0, 70.0, -10.0)).norm())
        .fold(f64::INFINITY, f64::min);
    if min_d < 150.0 {
        assert!(!info.covert, "team SNR {} at {min_d} m", info.team_snr);
    }
    let info = e.step(&quiet).unwrap().info.clone();
    assert!(info.covert && info.team_snr < 0.156);
}

/// The rewards of the first slice of a slot in which AUV 0 transmits at P_max and the others at
/// P_min, with Eve 10 m from AUV 0's start (a breach), and whether the slice was covert.
fn breach_rewards(breach_by_snr: bool) -> (Vec<f64>, bool) {
    let mut s = Scenario::default();
    s.current.num_vortices = 0;
    let mut probe = Env::new(s.clone()).unwrap();
    probe.reset(3);
    let start = probe.position_m(0);
    s.geometry.eavesdropper_m = [start.x, start.y, start.z + 10.0];
    s.reward.breach_by_snr = breach_by_snr;
    let mut e = Env::new(s).unwrap();
    e.reset(3);
    e.begin_slot(&[true; 5]).unwrap();
    let actions: Vec<AuvAction> = (0..5)
        .map(|n| AuvAction {
            power_w: if n == 0 { 2.0 } else { 0.01 },
            thrust_mps: [0.0; 3],
        })
        .collect();
    let covert = e.step(&actions).unwrap().info.covert;
    (e.rewards().to_vec(), covert)
}

// Split by SNR, a breach costs the team what the shared term costs it, and the loud AUV pays
// most of it: more than under the shared term, its quiet teammates less.
#[test]
fn a_breach_split_by_snr_charges_the_loud_transmitter() {
    let (shared, covert) = breach_rewards(false);
    let (split, _) = breach_rewards(true);
    assert!(!covert, "Eve beside a 2 W transmitter: a breach");
    let total = |r: &[f64]| r.iter().sum::<f64>();
    assert!(
        (total(&shared) - total(&split)).abs() < 1e-9,
        "{shared:?} {split:?}"
    );
    assert!(split[0] < shared[0], "{split:?} against {shared:?}");
    for n in 1..5 {
        assert!(
            split[n] > shared[n],
            "AUV {n}: {split:?} against {shared:?}"
        );
    }
}

#[test]
fn episode_runs_all_slots_then_stops() {
    let mut e = env();
    e.reset(2);
    let mut slots = 0;
    while !e.episode_done() {
        e.begin_slot(&[true, true, false, false, false]).unwrap();
        while e.in_slot() {
            let a = straight_actions(&e, 3.0, 0.1);
            e.step(&a).unwrap();
        }
        assert_eq!(e.slot_outcome().unwrap().slot, slots);
        slots += 1;
    }
    assert_eq!(slots, 10);
    assert!(matches!(
        e.begin_slot(&[true; 5]),
        Err(UwsimError::WrongPhase(_))
    ));
}

#[test]
fn a_passed_slot_moves_nobody_and_scores_nothing() {
    let mut e = env();
    e.reset(4);
    let before: Vec<_> = (0..5).map(|n| (e.position_m(n), e.energy_j(n))).collect();
    assert!(matches!(
        e.step(&[AuvAction::default(); 5]),
        Err(UwsimError::WrongPhase(_))
    ));
    e.pass_slot().unwrap();
    let o = e.slot_outcome().unwrap().clone();
    assert_eq!((o.slot, o.selected, o.slices), (0, 0, 0));
    assert_eq!(
        (o.coverage, o.task_time_s, o.efficiency_per_s),
        (0.0, 0.0, 0.0)
    );
    assert_eq!((o.covert_fraction, o.high_reward), (1.0, 0.0));
    assert_eq!(e.slot(), 1);
    for (n, (p, j)) in before.iter().enumerate() {
        assert_eq!((e.position_m(n), e.energy_j(n)), (*p, *j));
    }
    // The next slot runs as usual; passing while it runs is refused.
    e.begin_slot(&[true; 5]).unwrap();
    assert!(matches!(e.pass_slot(), Err(UwsimError::WrongPhase(_))));
}

fn arb_action() -> impl Strategy<Value = AuvAction> {
    let big = prop_oneof![
        -1e300f64..1e300,
        -10.0f64..10.0,
        Just(0.0),
        Just(f64::MAX),
        Just(f64::MIN)
    ];
    (big.clone(), big.clone(), big.clone(), big).prop_map(|(p, x, y, z)| AuvAction {
        power_w: p,
        thrust_mps: [x, y, z],
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn any_finite_action_keeps_everything_finite_and_in_the_box(
        seed in any::<u64>(),
        sel in proptest::collection::vec(any::<bool>(), 5),
        actions in proptest::collection::vec(proptest::collection::vec(arb_action(), 5), 1..40),
    ) {
        let mut sel = sel;
        if !sel.iter().any(|&g| g) { sel[0] = true; }
        let mut e = env();
        e.reset(seed);
        e.begin_slot(&sel).unwrap();
        let g = e.scenario().geometry.clone();
        let mut energy: Vec<f64> = (0..5).map(|n| e.energy_j(n)).collect();
        for a in &actions {
            if !e.in_slot() { break; }
            let r = e.step(a).unwrap().clone();
            prop_assert!(r.info.team_snr.is_finite() && r.info.kl_divergence.is_finite());
            prop_assert!(e.low_observations().iter().all(|x| x.is_finite()));
            prop_assert!(e.high_observation().iter().all(|x| x.is_finite()));
            prop_assert!(e.rewards().iter().all(|x| x.is_finite()));
            for (n, last) in energy.iter_mut().enumerate() {
                let p = e.position_m(n);
                prop_assert!(g.contains([p.x, p.y, p.z]));
                prop_assert!(e.energy_j(n) <= *last);
                *last = e.energy_j(n);
            }
        }
        if let Some(out) = e.slot_outcome() {
            prop_assert!(out.high_reward.is_finite() && out.task_time_s.is_finite());
        }
    }

    /// Random valid scenarios (team size, ε, Eve's position, batteries, slot length) with
    /// random actions over whole episodes: every observation, reward and outcome stays finite.
    #[test]
    fn random_scenarios_emit_only_finite_numbers(
        seed in any::<u64>(),
        num_auvs in 1usize..8,
        epsilon in 0.001f64..0.5,
        eve in proptest::array::uniform3(-1.0f64..1.0),
        energy_units in 1.0f64..20_000.0,
        slices in 1usize..12,
        actions in proptest::collection::vec(arb_action(), 8),
        team_bits in any::<u8>(),
    ) {
        let mut s = Scenario::default();
        s.fleet.num_auvs = num_auvs;
        s.covert.epsilon = epsilon;
        let g = &s.geometry;
        s.geometry.eavesdropper_m = [
            0.5 * (g.box_min_m[0] + g.box_max_m[0]) + eve[0] * 0.5 * (g.box_max_m[0] - g.box_min_m[0]),
            0.5 * (g.box_min_m[1] + g.box_max_m[1]) + eve[1] * 0.5 * (g.box_max_m[1] - g.box_min_m[1]),
            0.5 * (g.box_min_m[2] + g.box_max_m[2]) + eve[2] * 0.5 * (g.box_max_m[2] - g.box_min_m[2]),
        ];
        s.fleet.initial_energy_min_units = energy_units;
        s.fleet.initial_energy_max_units = energy_units;
        s.episode.slices_per_slot = slices;
        s.episode.slots_per_episode = 3;
        let mut e = Env::new(s).unwrap();
        e.reset(seed);
        let finite = |xs: &[f32]| xs.iter().all(|x| x.is_finite());
        prop_assert!(finite(e.high_observation()));
        let mut k = 0;
        while !e.episode_done() {
            let mut team: Vec<bool> = (0..num_auvs).map(|i| team_bits >> (i % 8) & 1 == 1).collect();
            if !team.iter().any(|&b| b) { team[0] = true; }
            e.begin_slot(&team).unwrap();
            while e.in_slot() {
                let a: Vec<AuvAction> = (0..num_auvs).map(|i| actions[(k + i) % actions.len()]).collect();
                k += 1;
                let r = e.step(&a).unwrap().clone();
                prop_assert!(r.info.team_snr.is_finite() && r.info.kl_divergence.is_finite());
                prop_assert!(finite(e.low_observations()) && finite(e.high_observation()));
                prop_assert!(e.rewards().iter().all(|x| x.is_finite()));
            }
            let o = e.slot_outcome().unwrap();
            prop_assert!(o.high_reward.is_finite() && o.efficiency_per_s.is_finite());
            prop_assert!(o.energy_j.is_finite() && o.mean_low_reward.is_finite());
        }
    }
}
