//! Propagation: Thorp absorption and spreading path loss (Eq. 1 of the paper).

/// Below this frequency (kHz) the low-frequency absorption form is used.
pub const LOW_FREQ_LIMIT_KHZ: f64 = 0.4;

/// Distances shorter than this (m) are clamped, so path loss never becomes a gain.
pub const REFERENCE_DISTANCE_M: f64 = 1.0;

/// Thorp's absorption coefficient α(f) in dB/km for a carrier of `freq_khz` kHz.
///
/// Above 0.4 kHz: α = 0.11 f²/(1+f²) + 44 f²/(4100+f²) + 2.75·10⁻⁴ f² + 0.003.
/// Below: the low-frequency form α = 0.002 + 0.11 f²/(1+f²) + 0.011 f².
/// The paper cites Thorp without the formula; this is the standard one.
pub fn thorp_absorption_db_per_km(freq_khz: f64) -> f64 {
    let f2 = freq_khz * freq_khz;
    if freq_khz >= LOW_FREQ_LIMIT_KHZ {
        0.11 * f2 / (1.0 + f2) + 44.0 * f2 / (4100.0 + f2) + 2.75e-4 * f2 + 0.003
    } else {
        0.002 + 0.11 * f2 / (1.0 + f2) + 0.011 * f2
    }
}

/// Path loss 10·log10 A(d, f) in dB (Eq. 1).
///
/// A(d, f) = (d / 1 m)^k · 10^{α(f)·(d/1000)/10}: the distance is in metres, referenced to 1 m,
/// and converted to km for the absorption term. Deviation from the paper: the paper writes
/// d^k·10^{αd/10} with no unit; read literally in metres it gives 828 dB of absorption at 100 m.
/// `distance_m` is clamped at 1 m.
pub fn path_loss_db(distance_m: f64, freq_khz: f64, spreading_k: f64) -> f64 {
    path_loss_db_with_alpha(
        distance_m,
        thorp_absorption_db_per_km(freq_khz),
        spreading_k,
    )
}

/// [`path_loss_db`] with the absorption coefficient `alpha_db_per_km` already computed (the
/// environment computes it once per scenario).
pub fn path_loss_db_with_alpha(distance_m: f64, alpha_db_per_km: f64, spreading_k: f64) -> f64 {
    let d = distance_m.max(REFERENCE_DISTANCE_M);
    spreading_k * 10.0 * d.log10() + alpha_db_per_km * d / 1000.0
}

/// Path-loss factor A(d, f), linear and ≥ 1 (Eq. 1). See [`path_loss_db`].
pub fn path_loss(distance_m: f64, freq_khz: f64, spreading_k: f64) -> f64 {
    path_loss_with_alpha(
        distance_m,
        thorp_absorption_db_per_km(freq_khz),
        spreading_k,
    )
}

/// Linear path-loss factor from a precomputed absorption coefficient.
///
/// Computed as exp(k ln d + α d ln10 / 10⁴) = d^k · 10^{α d /10⁴}: one `ln` and one `exp`, on
/// the hot path of the environment.
#[inline]
pub fn path_loss_with_alpha(distance_m: f64, alpha_db_per_km: f64, spreading_k: f64) -> f64 {
    let d = distance_m.max(REFERENCE_DISTANCE_M);
    (spreading_k * d.ln() + alpha_db_per_km * d * (std::f64::consts::LN_10 / 10_000.0)).exp()
}

/// Channel power gain g = 1/A(d, f) (Eq. 1).
pub fn channel_gain(distance_m: f64, freq_khz: f64, spreading_k: f64) -> f64 {
    1.0 / path_loss(distance_m, freq_khz, spreading_k)
}

/// Converts a linear power ratio to dB.
pub fn to_db(linear: f64) -> f64 {
    10.0 * linear.log10()
}

/// Converts dB to a linear power ratio.
pub fn from_db(db: f64) -> f64 {
    10f64.powf(db / 10.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    // Hand-worked: f² = 900; 0.11·900/901 = 0.109878; 44·900/5000 = 7.92;
    // 2.75e-4·900 = 0.2475; + 0.003 → 8.280378 dB/km.
    #[test]
    fn thorp_at_30_khz() {
        assert!((thorp_absorption_db_per_km(30.0) - 8.280_378).abs() < 1e-6);
    }

    // Low-frequency branch at 0.1 kHz: f² = 0.01; 0.002 + 0.11·0.01/1.01 + 0.011·0.01
    // = 0.002 + 0.001089109 + 0.00011 = 0.003199109 dB/km.
    #[test]
    fn thorp_low_frequency_branch() {
        assert!((thorp_absorption_db_per_km(0.1) - 0.003_199_109).abs() < 1e-9);
    }

    // Hand-worked: 15·log10(100) = 30 dB plus 8.2804·0.1 = 0.82804 dB → 30.82804 dB → 1210.05.
    #[test]
    fn path_loss_at_100_m() {
        assert!((path_loss_db(100.0, 30.0, 1.5) - 30.828_04).abs() < 1e-5);
        assert!((path_loss(100.0, 30.0, 1.5) - 1210.05).abs() < 0.01);
        assert!((to_db(path_loss(100.0, 30.0, 1.5)) - path_loss_db(100.0, 30.0, 1.5)).abs() < 1e-9);
    }

    // Model notes: A(1 m) = 1.0019, A(10 m) = 32.23, A(200 m) = 4141.5.
    #[test]
    fn path_loss_table_values() {
        assert!((path_loss(1.0, 30.0, 1.5) - 1.0019).abs() < 1e-4);
        assert!((path_loss(10.0, 30.0, 1.5) - 32.23).abs() < 0.01);
        assert!((path_loss(200.0, 30.0, 1.5) - 4141.5).abs() < 0.1);
    }

    #[test]
    fn short_distances_are_clamped() {
        assert_eq!(path_loss(0.0, 30.0, 1.5), path_loss(1.0, 30.0, 1.5));
        assert_eq!(path_loss(0.3, 30.0, 1.5), path_loss(1.0, 30.0, 1.5));
        assert!(path_loss(0.0, 30.0, 1.5) >= 1.0);
    }

    #[test]
    fn db_round_trip() {
        assert!((from_db(to_db(123.4)) - 123.4).abs() < 1e-9);
    }

    proptest! {
        #[test]
        fn path_loss_increases_with_distance(d in 1.0f64..5000.0, step in 0.01f64..100.0,
                                              f in 0.01f64..100.0, k in 1.0f64..2.0) {
            prop_assert!(path_loss(d + step, f, k) > path_loss(d, f, k));
            prop_assert!(path_loss_db(d + step, f, k) > path_loss_db(d, f, k));
        }

        #[test]
        fn gain_is_at_most_one(d in 0.0f64..5000.0, f in 0.01f64..100.0) {
            let g = channel_gain(d, f, 1.5);
            prop_assert!(g > 0.0 && g <= 1.0);
        }
    }
}
