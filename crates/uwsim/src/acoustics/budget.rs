//! The link budget of one acoustic link as the environment computes it: what `hmappo link`
//! prints.

use serde::Serialize;

use crate::acoustics::covert::{
    covert_radius_m, is_covert, kl_divergence, kl_limit, max_covert_power_w, max_covert_snr,
};
use crate::acoustics::link::{shannon_rate_bps, snr};
use crate::acoustics::noise;
use crate::acoustics::propagation::{path_loss, path_loss_db, thorp_absorption_db_per_km, to_db};
use crate::error::{Result, UwsimError};
use crate::scenario::Scenario;

/// Every quantity of one link budget. Linear values unless the name says dB.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinkBudget {
    /// Distance between each AUV and the receiver (Eve, and the central AUV for the rate), m.
    pub distance_m: f64,
    /// Transmit power of each AUV, W.
    pub power_w: f64,
    /// Number of co-located AUVs transmitting at once.
    pub auvs: usize,
    /// Carrier frequency, kHz.
    pub freq_khz: f64,
    /// Covertness parameter ε.
    pub epsilon: f64,
    /// Thorp absorption α(f), dB/km.
    pub absorption_db_per_km: f64,
    /// Path loss 10 log A(d, f), dB.
    pub path_loss_db: f64,
    /// Total ambient noise PSD, dB re 1 µPa²/Hz.
    pub noise_psd_db: f64,
    /// Turbulence noise, dB re 1 µPa²/Hz.
    pub noise_turbulence_db: f64,
    /// Shipping noise, dB re 1 µPa²/Hz.
    pub noise_shipping_db: f64,
    /// Wind noise, dB re 1 µPa²/Hz.
    pub noise_wind_db: f64,
    /// Thermal noise, dB re 1 µPa²/Hz.
    pub noise_thermal_db: f64,
    /// Receiver noise power σ², W-equivalent.
    pub noise_power_w: f64,
    /// Eve's SNR from all `auvs` AUVs together, linear.
    pub snr: f64,
    /// The same in dB.
    pub snr_db: f64,
    /// D(P0‖P1) at that SNR, nats.
    pub kl_divergence: f64,
    /// The limit 2ε², nats.
    pub kl_limit: f64,
    /// γ*(ε), the largest covert SNR, linear.
    pub max_covert_snr: f64,
    /// Whether D ≤ 2ε².
    pub covert: bool,
    /// Largest covert power of each AUV when all `auvs` share the budget at this distance, W.
    pub max_covert_power_w: f64,
    /// Distance from Eve inside which the `auvs` AUVs at `power_w` break covertness, m.
    pub covert_radius_m: f64,
    /// Shannon rate of one AUV at `power_w` over `distance_m` to the central AUV, bit/s.
    pub rate_bps: f64,
}

/// Computes the budget of `auvs` identical AUVs at `distance_m`, each at `power_w`, under the
/// scenario's acoustics and ε (validated first).
pub fn link_budget(
    scenario: &Scenario,
    distance_m: f64,
    power_w: f64,
    auvs: usize,
) -> Result<LinkBudget> {
    scenario.validate()?;
    let mut issues = Vec::new();
    if !(distance_m.is_finite() && distance_m >= 0.0) {
        issues.push((
            "distance_m",
            format!("must be a finite number >= 0, got {distance_m}"),
        ));
    }
    if !(power_w.is_finite() && power_w >= 0.0) {
        issues.push((
            "power_w",
            format!("must be a finite number >= 0, got {power_w}"),
        ));
    }
    if auvs == 0 {
        issues.push(("auvs", "must be >= 1, got 0".to_string()));
    }
    if !issues.is_empty() {
        return Err(UwsimError::InvalidScenario(
            issues
                .into_iter()
                .map(|(field, reason)| crate::error::FieldIssue {
                    field: field.into(),
                    reason,
                })
                .collect(),
        ));
    }
    let a = &scenario.acoustics;
    let eps = scenario.covert.epsilon;
    let sigma2 = noise::receiver_noise_power_w(a);
    let n = noise::ambient(a.freq_khz, a.shipping, a.wind_mps);
    let loss = path_loss(distance_m, a.freq_khz, a.spreading_k);
    let team_snr = auvs as f64 * snr(power_w, loss, sigma2);
    let gamma_star = max_covert_snr(eps);
    Ok(LinkBudget {
        distance_m,
        power_w,
        auvs,
        freq_khz: a.freq_khz,
        epsilon: eps,
        absorption_db_per_km: thorp_absorption_db_per_km(a.freq_khz),
        path_loss_db: path_loss_db(distance_m, a.freq_khz, a.spreading_k),
        noise_psd_db: n.total_db(),
        noise_turbulence_db: n.turbulence_db,
        noise_shipping_db: n.shipping_db,
        noise_wind_db: n.wind_db,
        noise_thermal_db: n.thermal_db,
        noise_power_w: sigma2,
        snr: team_snr,
        snr_db: to_db(team_snr),
        kl_divergence: kl_divergence(team_snr),
        kl_limit: kl_limit(eps),
        max_covert_snr: gamma_star,
        covert: is_covert(team_snr, eps),
        max_covert_power_w: max_covert_power_w(gamma_star, 0.0, loss, sigma2) / auvs as f64,
        covert_radius_m: covert_radius_m(power_w, auvs, gamma_star, sigma2, |d| {
            path_loss(d, a.freq_khz, a.spreading_k)
        }),
        rate_bps: shannon_rate_bps(a.bandwidth_hz, snr(power_w, loss, sigma2)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    // The issue's reference values at the paper defaults, 100 m and 2 W.
    #[test]
    fn paper_defaults_at_100_m_and_2_w() {
        let b = link_budget(&Scenario::default(), 100.0, 2.0, 1).unwrap();
        assert!((b.path_loss_db - 30.828).abs() < 5e-4);
        assert!((b.noise_psd_db - 21.269).abs() < 5e-4);
        assert!((b.snr - 0.10734).abs() < 5e-6);
        assert!((b.rate_bps - 1.4710e6).abs() < 100.0);
        assert!(b.covert);
        assert!((b.covert_radius_m - 80.0).abs() < 0.05);
        assert!((b.max_covert_power_w - 2.90).abs() < 0.005);
    }

    // Model notes: each of 3 co-located AUVs may use 0.97 W at 100 m.
    #[test]
    fn shared_budget() {
        let b = link_budget(&Scenario::default(), 100.0, 1.0, 3).unwrap();
        assert!((b.max_covert_power_w - 0.97).abs() < 0.005);
        assert!((b.covert_radius_m - 101.9).abs() < 0.1);
    }

    #[test]
    fn bad_inputs_name_their_field() {
        let s = Scenario::default();
        for (d, p, n, field) in [
            (-1.0, 1.0, 1, "distance_m"),
            (f64::NAN, 1.0, 1, "distance_m"),
            (1.0, -2.0, 1, "power_w"),
            (1.0, 1.0, 0, "auvs"),
        ] {
            match link_budget(&s, d, p, n) {
                Err(UwsimError::InvalidScenario(v)) => assert_eq!(v[0].field, field),
                other => panic!("{other:?}"),
            }
        }
    }
}
