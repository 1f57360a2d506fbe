//! Rewards of both levels (section III of the paper; the weights are ours, see
//! `docs/ALGORITHMS.md`).

use crate::scenario::Reward as RewardConfig;

/// What happened to one AUV in one slice, as far as its reward is concerned.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SliceEvents {
    /// Whether the team's D(P0‖P1) stayed within 2ε² this slice (shared by the team).
    pub team_covert: bool,
    /// Eve's summed SNR over the covert bound, γ_team/γ* (shared by the team).
    pub snr_over_bound: f64,
    /// Reduction of the distance to the sub-target this slice, m (negative when moving away).
    pub progress_m: f64,
    /// Whether the AUV reached its sub-target area for the first time this slice.
    pub first_arrival: bool,
    /// Share of its collected data D′_n that the AUV delivered this slice, in [0, 1].
    pub delivered_share: f64,
    /// Battery deficit ReLU(−E) after the slice, J.
    pub deficit_j: f64,
    /// Energy the AUV spent in the slice, J.
    pub spent_j: f64,
    /// Seconds of the slice the AUV spent at its task (the slice's length until it delivered).
    pub working_s: f64,
}

/// Low-level reward R_n(t,τ) = w_c 1\[D ≤ 2ε²\] − (w_breach + w_x ln(γ/γ*)) 1\[D > 2ε²\] + w_p Δd
/// + w_b 1\[arrival\]
/// + w_u ΔD′/D′ − w_e ReLU(−E)/1 kJ − w_s E_spent/1 kJ − w_t Δτ 1\[not delivered\].
///
/// The paper's reward has the covertness, progress, arrival and energy terms. The breach penalty
/// spells out its "rewards or penalties"; the upload term w_u (the share of the data delivered in
/// the slice) is an addition: without it the upload, where covertness binds, would reach no
/// low-level reward. So is the energy price w_s (0 by default): the battery lasts the episode while
/// the low level's horizon ends with the slot, and without a price nothing charges for energy
/// until the battery is empty. So is the time price w_t (0 by default): per second the AUV has
/// not yet delivered, it charges at the slice what η's T_task charges the slot, so that a faster
/// flight or upload pays within a few slices rather than only through the discount.
pub fn low_level(events: &SliceEvents, w: &RewardConfig) -> f64 {
    covertness(events.team_covert, events.snr_over_bound, w) + individual(events, w)
}

/// The shared covertness term: +w_c when the team is covert this slice, otherwise −w_breach −
/// w_x ln(γ_team/γ*), with `snr_over_bound` = γ_team/γ* (Eve's summed SNR over the covert
/// bound; > 1 exactly when the team breaches, as D grows with γ).
pub fn covertness(team_covert: bool, snr_over_bound: f64, w: &RewardConfig) -> f64 {
    if team_covert {
        w.covert_bonus
    } else {
        -w.breach_penalty - w.excess_penalty * snr_over_bound.ln().max(0.0)
    }
}

/// The factor of the covertness term an AUV of the team receives: 1 (the term shared), or in a
/// breached slice with `breach_by_snr`, the `active` AUVs of the team times the AUV's share of
/// the AUVs' summed SNR at Eve (`own_snr / auvs_snr`), so that the team's total is the shared
/// one's. A breach with no AUV transmitting (the central AUV's dispatch alone) stays shared.
pub fn covert_factor(
    covert: bool,
    own_snr: f64,
    auvs_snr: f64,
    active: usize,
    w: &RewardConfig,
) -> f64 {
    if covert || !w.breach_by_snr || auvs_snr <= 0.0 {
        1.0
    } else {
        active as f64 * own_snr / auvs_snr
    }
}

/// The AUV's own terms: progress, arrival, upload progress, energy deficit and price, time.
pub fn individual(events: &SliceEvents, w: &RewardConfig) -> f64 {
    let arrival = if events.first_arrival {
        w.arrival_bonus
    } else {
        0.0
    };
    w.progress_per_m * events.progress_m + arrival + w.upload_bonus * events.delivered_share
        - w.deficit_per_kj * events.deficit_j / 1000.0
        - w.energy_price_per_kj * events.spent_j / 1000.0
        - w.time_price_per_s * events.working_s
}

/// The AUVs' share of the slot's outcome, w_η ς·scale/T_task, paid to every selected AUV in the
/// slot's last slice (an addition; 0 when nobody was selected).
pub fn team_efficiency(coverage: f64, task_time_s: f64, w: &RewardConfig) -> f64 {
    let efficiency = crate::task::efficiency_per_s(coverage, task_time_s) * w.task_time_scale_s;
    w.team_efficiency_bonus * efficiency
}

/// High-level reward R_global = Δ1 ς + Δ2 T_task/scale + Δ3 avg(R) + Δη ς·scale/T_task, with
/// avg(R) the mean low-level reward per agent-slice of the slot.
///
/// The first three terms are the paper's. The last (Δη) is an addition: the slot's efficiency
/// η = ς/T_task counted per `scale`, so that the reward ranks teams as η does; a slot whose task
/// took no time (nobody selected) adds nothing. The default (`configs/paper.toml`'s) uses it in
/// place of the first two (Δη = 10, Δ1 = Δ2 = 0).
pub fn high_level(coverage: f64, task_time_s: f64, mean_low_reward: f64, w: &RewardConfig) -> f64 {
    let efficiency = crate::task::efficiency_per_s(coverage, task_time_s) * w.task_time_scale_s;
    w.coverage_weight * coverage
        + w.task_time_weight * task_time_s / w.task_time_scale_s
        + w.low_reward_weight * mean_low_reward
        + w.efficiency_weight * efficiency
}

#[cfg(test)]
mod tests {
    use super::*;

    // Shared, every AUV takes the whole term; split, each its active-count-weighted SNR share.
    #[test]
    fn the_covert_factor_splits_only_a_breach_and_only_when_asked() {
        let shared = RewardConfig::default();
        let split = RewardConfig {
            breach_by_snr: true,
            ..RewardConfig::default()
        };
        assert_eq!(covert_factor(false, 0.3, 1.0, 4, &shared), 1.0);
        assert_eq!(covert_factor(true, 0.3, 1.0, 4, &split), 1.0);
        assert!((covert_factor(false, 0.3, 1.5, 4, &split) - 0.8).abs() < 1e-12);
        assert_eq!(covert_factor(false, 0.0, 0.0, 4, &split), 1.0);
    }

    #[test]
    fn low_level_terms_add_up() {
        let w = RewardConfig::default();
        let e = SliceEvents {
            team_covert: true,
            snr_over_bound: 0.5,
            progress_m: 4.0,
            first_arrival: true,
            delivered_share: 0.25,
            deficit_j: 0.0,
            spent_j: 3000.0,
            working_s: 2.0,
        };
        // 0 + 0.2·4 + 5 + 5·0.25 − 0.3·3 = 6.15 (the time is not priced by default)
        assert!((low_level(&e, &w) - 6.15).abs() < 1e-12);
        let timed = RewardConfig {
            time_price_per_s: 0.1,
            ..RewardConfig::default()
        };
        // 6.15 − 0.1·2
        assert!((low_level(&e, &timed) - 5.95).abs() < 1e-12);
        let with_bonus = RewardConfig {
            covert_bonus: 0.05,
            energy_price_per_kj: 0.0,
            ..RewardConfig::default()
        };
        // 0.05 + 0.2·4 + 5 + 5·0.25 = 7.1
        assert!((low_level(&e, &with_bonus) - 7.1).abs() < 1e-12);
        let breach = SliceEvents {
            team_covert: false,
            deficit_j: 2000.0,
            ..SliceEvents::default()
        };
        // −2 (the breach) − 2 (2 kJ of deficit)
        assert!((low_level(&breach, &w) + 4.0).abs() < 1e-12);
        let priced = RewardConfig {
            excess_penalty: 3.0,
            ..RewardConfig::default()
        };
        // The excess is priced only in a breach: −2 − 3·ln(e²) − 2 = −10.
        let over = SliceEvents {
            snr_over_bound: std::f64::consts::E.powi(2),
            ..breach
        };
        assert!((low_level(&over, &priced) + 10.0).abs() < 1e-12);
        let covert = SliceEvents {
            team_covert: true,
            ..over
        };
        assert!((low_level(&covert, &priced) + 2.0).abs() < 1e-12);
    }

    #[test]
    fn high_level_terms_add_up() {
        let linear = RewardConfig {
            coverage_weight: 10.0,
            task_time_weight: -4.0,
            efficiency_weight: 0.0,
            ..RewardConfig::default()
        };
        // The paper's linear form: 10·0.3 − 4·60/100 + 1·0.2 = 0.8.
        assert!((high_level(0.3, 60.0, 0.2, &linear) - 0.8).abs() < 1e-12);
        let with_efficiency = RewardConfig {
            efficiency_weight: 4.0,
            ..linear
        };
        // 0.8 + 4·0.3·100/60 = 2.8; an empty slot (no time) adds no efficiency.
        assert!((high_level(0.3, 60.0, 0.2, &with_efficiency) - 2.8).abs() < 1e-12);
        assert!((high_level(0.0, 0.0, 0.0, &with_efficiency)).abs() < 1e-12);
        // The default: η's term alone with the mean low-level reward, 10·0.3·100/60 + 0.2 = 5.2.
        let w = RewardConfig::default();
        assert!((high_level(0.3, 60.0, 0.2, &w) - 5.2).abs() < 1e-12);
    }
}
