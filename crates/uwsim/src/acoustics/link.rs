//! Signal-to-noise ratios and Shannon rates of the acoustic links (Eqs. 3–6).

/// SNR of one transmitter: P / (A · σ²), dimensionless.
///
/// `power_w` in W, `path_loss` linear (≥ 1), `noise_power_w` the receiver noise power σ² in
/// W-equivalent. Deviation from Eq. 5: the paper divides by the noise PSD 𝒩_e (µPa²/Hz), which
/// leaves a unit; the calibrated σ² replaces it (see `docs/MODEL.md`).
#[inline]
pub fn snr(power_w: f64, path_loss: f64, noise_power_w: f64) -> f64 {
    power_w / (path_loss * noise_power_w)
}

/// Eavesdropper SNR summed over the team (Eq. 5): γ_e = Σ_n G_n P_n / (A(d_{n,e}) σ²).
///
/// Each item is `(power_w, path_loss_to_eve)`; AUVs not selected are left out by the caller
/// (G_n = 0 means no transmission). Independent unit-power symbols add in power at Eve.
pub fn team_snr(links: impl IntoIterator<Item = (f64, f64)>, noise_power_w: f64) -> f64 {
    links
        .into_iter()
        .map(|(p, a)| snr(p, a, noise_power_w))
        .sum()
}

/// Shannon rate of one orthogonal link, bit/s (Eq. 6 corrected): R = B log₂(1 + γ).
///
/// Deviation: the paper sums every AUV's power inside the log, which contradicts its own
/// interference-free orthogonal access; each link carries only its own transmitter.
#[inline]
pub fn shannon_rate_bps(bandwidth_hz: f64, snr: f64) -> f64 {
    bandwidth_hz * snr.ln_1p() / std::f64::consts::LN_2
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::acoustics::propagation::path_loss;

    // Hand-worked: γ = 2/(1210.05·0.0153975) = 0.107344; log₂(1.107344) = 0.147103;
    // ×10⁷ → 1.4710 Mbit/s.
    #[test]
    fn rate_at_100_m_and_2_w() {
        let g = snr(2.0, path_loss(100.0, 30.0, 1.5), 0.015_397_5);
        assert!((g - 0.107_344).abs() < 1e-6);
        let r = shannon_rate_bps(10.0e6, g);
        assert!((r - 1.4710e6).abs() < 100.0, "{r}");
    }

    // Two AUVs at the central AUV's distance from Eve (99.50 m) at P_max give γ = 0.217.
    #[test]
    fn team_snr_adds_powers() {
        let a = path_loss(9900f64.sqrt(), 30.0, 1.5);
        let one = team_snr([(2.0, a)], 0.015_397_5);
        let two = team_snr([(2.0, a), (2.0, a)], 0.015_397_5);
        assert!((one - 0.1085).abs() < 1e-3, "{one}");
        assert!((two - 2.0 * one).abs() < 1e-12);
    }

    #[test]
    fn zero_snr_gives_zero_rate() {
        assert_eq!(shannon_rate_bps(1e7, 0.0), 0.0);
    }
}
