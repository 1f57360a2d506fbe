//! The slot's phases (model notes §1.7b): the observed current, the scan, the upload slice by
//! slice, concurrent uploads summed at Eve, failed AUVs and delivered-only coverage.

use nalgebra::Vector3;
use uwsim::acoustics::link::{shannon_rate_bps, snr};
use uwsim::task::collected_bits;
use uwsim::{AuvAction, Env, LOW_OBS_DIM, Scenario, TaskPhase};

/// The paper scenario without a current, so that an AUV holding still stays put.
fn still_water() -> Scenario {
    let mut s = Scenario::default();
    s.current.num_vortices = 0;
    s
}

/// Every selected AUV that is still moving flies straight at its sub-target at `speed`; the
/// others stay still; all transmit at `power_w`.
fn straight(env: &Env, speed: f64, power_w: f64) -> Vec<AuvAction> {
    (0..env.num_auvs())
        .map(|n| {
            let d = env.subtarget_m(n) - env.position_m(n);
            let v = if env.task_phase(n) == TaskPhase::Moving && d.norm() > 1e-9 {
                d / d.norm() * speed.min(d.norm() / 2.0)
            } else {
                Vector3::zeros()
            };
            AuvAction {
                power_w,
                thrust_mps: [v.x, v.y, v.z],
            }
        })
        .collect()
}

/// The rate of AUV `n`'s link to the central AUV at `power_w` from where it is, bit/s.
fn rate_to_central(env: &Env, n: usize, power_w: f64) -> f64 {
    let s = env.scenario();
    let central = Vector3::from(s.geometry.central_m);
    let loss = env.path_loss_between(&env.position_m(n), &central);
    shannon_rate_bps(
        s.acoustics.bandwidth_hz,
        snr(power_w, loss, env.noise_power_w()),
    )
}

/// An AUV flown across the vortex field must observe the current where it is, not where the
/// episode started (features 9–11, in m/s).
#[test]
fn the_observed_current_follows_the_auv() {
    let mut env = Env::new(Scenario::default()).unwrap();
    env.reset(7);
    env.begin_slot(&[true, false, false, false, false]).unwrap();
    let start = env.low_observations()[9..12].to_vec();
    let mut changed = false;
    let mut acts = vec![AuvAction::default(); 5];
    for _ in 0..20 {
        acts[0] = AuvAction {
            power_w: 0.01,
            thrust_mps: [3.0, 0.5, 0.0],
        };
        env.step(&acts).unwrap();
        if !env.in_slot() {
            break;
        }
        let here = env.current().velocity_mps(&env.position_m(0));
        let seen = &env.low_observations()[9..12];
        for i in 0..3 {
            assert!(
                (seen[i] as f64 - here[i]).abs() < 1e-6,
                "{seen:?} vs {here:?}"
            );
        }
        changed |= seen != start.as_slice();
    }
    assert!(changed, "the current feature never changed: {start:?}");
}

/// One AUV: move, five scan slices holding station, then an upload whose last slice is partial;
/// T^up = D′/R + d_c/v_u, and the slot's task time is T^d + T^m + T^e + T^up.
#[test]
fn upload_runs_over_slices_with_a_partial_last_one() {
    let mut s = still_water();
    s.fleet.num_auvs = 1;
    let mut env = Env::new(s).unwrap();
    env.reset(3);
    env.begin_slot(&[true]).unwrap();
    let power_w = 0.5;
    let mut scan_slices = 0;
    let mut upload = Vec::new();
    while env.in_slot() {
        let before = env.task_phase(0);
        let rate = rate_to_central(&env, 0, power_w);
        let left = env.data_left_bits(0);
        env.step(&straight(&env, 3.0, power_w)).unwrap();
        match before {
            TaskPhase::Scanning { .. } => scan_slices += 1,
            TaskPhase::Uploading => upload.push((rate, left - env.data_left_bits(0))),
            _ => {}
        }
    }
    let out = env.slot_outcome().unwrap();
    let rec = out.auvs[0];
    assert!(rec.delivered && out.completion_ratio == 1.0);
    assert_eq!(scan_slices, 5);
    assert_eq!(rec.scan_s, 10.0);
    let rate = upload[0].0;
    let bits = collected_bits(env.radius_m(0), env.scenario().task.data_density_bit_per_m2);
    assert!(
        upload.iter().all(|u| u.0 == rate),
        "holding still keeps the rate"
    );
    assert_eq!(upload.len(), (bits / (rate * 2.0)).ceil() as usize);
    let (full, last) = upload.split_at(upload.len() - 1);
    assert!(full.iter().all(|u| (u.1 - rate * 2.0).abs() < 1e-6));
    assert!(last[0].1 < rate * 2.0 && last[0].1 > 0.0);
    let dist_c = (env.position_m(0) - Vector3::new(0.0, 0.0, -20.0)).norm();
    let expected = bits / rate + dist_c / 1500.0;
    assert!(
        (rec.upload_s - expected).abs() < 1e-9,
        "{} vs {expected}",
        rec.upload_s
    );
    assert_eq!(out.task_time_s, rec.total_s());
    assert!((out.coverage - std::f64::consts::PI * 7.027_33f64.powi(2) / 2500.0).abs() < 1e-5);
}

/// Eve hears every AUV that has not delivered, summed (Eq. 5): uploads at the same time share
/// the budget, an AUV that has delivered falls silent, and the team observes how loud it was.
#[test]
fn concurrent_transmissions_are_summed_at_eve() {
    let mut env = Env::new(still_water()).unwrap();
    env.reset(11);
    env.begin_slot(&[true; 5]).unwrap();
    let eve = Vector3::new(70.0, 70.0, -10.0);
    let mut saw_two_uploads = false;
    let mut saw_silence = false;
    while env.in_slot() {
        let acts = straight(&env, 3.0, 0.3);
        let uploading = (0..5)
            .filter(|&n| env.task_phase(n) == TaskPhase::Uploading)
            .count();
        let info = env.step(&acts).unwrap().info.clone();
        let expected: f64 = (0..5)
            .filter(|&n| env.transmitted(n))
            .map(|n| {
                let loss = env.path_loss_between(&env.position_m(n), &eve);
                snr(0.3, loss, env.noise_power_w())
            })
            .sum();
        assert!((info.team_snr - expected).abs() <= 1e-12 * expected.max(1.0));
        // Every team member observes the covert load: the summed SNR over γ*, clipped at 4.
        if env.in_slot() {
            let load = (info.team_snr / env.max_covert_snr()).min(4.0) as f32;
            for n in 0..5 {
                assert_eq!(env.low_observations()[n * LOW_OBS_DIM + 27], load);
            }
        }
        saw_two_uploads |= uploading >= 2;
        saw_silence |= (0..5).any(|n| !env.transmitted(n));
    }
    assert!(saw_two_uploads && saw_silence);
}

/// An AUV that never delivers gets T_n = T^d + Δτ·T and adds nothing to ς, even when a teammate
/// delivers; the slot runs its T slices.
#[test]
fn a_failed_auv_costs_the_whole_slot_and_covers_nothing() {
    let mut env = Env::new(still_water()).unwrap();
    env.reset(5);
    env.begin_slot(&[true, true, false, false, false]).unwrap();
    while env.in_slot() {
        let mut acts = straight(&env, 3.0, 1.0);
        acts[1].thrust_mps = [0.0; 3];
        env.step(&acts).unwrap();
    }
    let out = env.slot_outcome().unwrap();
    let (good, failed) = (out.auvs[0], out.auvs[1]);
    assert!(good.delivered && !failed.delivered && !failed.arrived);
    assert_eq!(out.slices, 100);
    assert!((failed.total_s() - (failed.dispatch_s + 200.0)).abs() < 1e-9);
    assert_eq!(out.task_time_s, failed.total_s());
    assert_eq!(out.completion_ratio, 0.5);
    let one = std::f64::consts::PI * env.radius_m(0).powi(2) / 2500.0;
    assert!((out.coverage - one).abs() < 1e-12, "{}", out.coverage);
    assert!((out.efficiency_per_s - one / out.task_time_s).abs() < 1e-15);
}

/// An AUV that arrived but whose upload did not finish by the end of the slot covers nothing;
/// its phases fill the slot, so its T_n is T^d + Δτ·T too. While it uploads, its observation
/// shows the phase and the share of data left.
#[test]
fn an_unfinished_upload_covers_nothing() {
    let mut env = Env::new(still_water()).unwrap();
    env.reset(5);
    env.begin_slot(&[true, false, false, false, false]).unwrap();
    let mut uploading_slices = 0;
    let mut least_left = 1.0f32;
    while env.in_slot() {
        // P_min: at most ~100 kbit/s anywhere in the box, so 31 Mbit cannot go up in 200 s.
        env.step(&straight(&env, 3.0, 0.01)).unwrap();
        if env.in_slot() && env.task_phase(0) == TaskPhase::Uploading {
            uploading_slices += 1;
            let obs = &env.low_observations()[..LOW_OBS_DIM];
            assert_eq!(&obs[19..23], &[0.0, 0.0, 1.0, 0.0]);
            assert!(obs[23] > 0.0 && obs[23] <= 1.0, "data left {}", obs[23]);
            least_left = least_left.min(obs[23]);
        }
    }
    let out = env.slot_outcome().unwrap();
    let rec = out.auvs[0];
    assert!(uploading_slices > 0 && least_left < 1.0 && rec.arrived && !rec.delivered);
    assert_eq!(out.coverage, 0.0);
    assert_eq!(out.completion_ratio, 0.0);
    assert!((rec.total_s() - (rec.dispatch_s + 200.0)).abs() < 1e-9);
}

/// The team-efficiency bonus pays every selected AUV w_η·η·(100 s) in the slot's last slice and
/// nothing before; the same slot without it differs by exactly that.
#[test]
fn the_team_efficiency_bonus_is_paid_in_the_last_slice() {
    let play = |bonus: f64| {
        let mut s = still_water();
        s.reward.team_efficiency_bonus = bonus;
        let mut env = Env::new(s).unwrap();
        env.reset(5);
        env.begin_slot(&[true, true, false, false, false]).unwrap();
        let mut rewards = Vec::new();
        while env.in_slot() {
            env.step(&straight(&env, 3.0, 1.0)).unwrap();
            rewards.push(env.rewards()[..2].to_vec());
        }
        (rewards, env.slot_outcome().unwrap().clone())
    };
    let (plain, outcome) = play(0.0);
    let (paid, _) = play(4.0);
    let eta_per_100_s = outcome.efficiency_per_s * 100.0;
    assert!(eta_per_100_s > 0.0, "the slot delivered something");
    let last = plain.len() - 1;
    assert_eq!(plain[..last], paid[..last], "nothing before the last slice");
    for a in 0..2 {
        assert!((paid[last][a] - plain[last][a] - 4.0 * eta_per_100_s).abs() < 1e-12);
    }
}
