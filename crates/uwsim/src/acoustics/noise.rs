//! Ambient noise: the four-source model of Eq. 2 (Coates), in dB re 1 µPa²/Hz, and the receiver
//! noise power σ² it gives.

use crate::scenario::{Acoustics, NoiseModel};

/// The four ambient-noise components at one frequency, each in dB re 1 µPa²/Hz.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseComponents {
    /// Turbulence: 17 − 30 log f.
    pub turbulence_db: f64,
    /// Shipping: 40 + 20(s − 0.5) + 26 log f − 60 log(f + 0.03).
    pub shipping_db: f64,
    /// Wind: 50 + 7.5 √w + 20 log f − 40 log(f + 0.4).
    pub wind_db: f64,
    /// Thermal: −15 + 20 log f.
    pub thermal_db: f64,
}

impl NoiseComponents {
    /// Total PSD N(f) = Σ 10^{N_i/10} in µPa²/Hz: the components add in linear units, never in dB.
    pub fn total_linear(&self) -> f64 {
        [
            self.turbulence_db,
            self.shipping_db,
            self.wind_db,
            self.thermal_db,
        ]
        .iter()
        .map(|db| 10f64.powf(db / 10.0))
        .sum()
    }

    /// Total PSD in dB re 1 µPa²/Hz.
    pub fn total_db(&self) -> f64 {
        10.0 * self.total_linear().log10()
    }
}

/// The ambient-noise components (Eq. 2) at `freq_khz` kHz with shipping activity `shipping`
/// (s ∈ [0, 1]) and wind speed `wind_mps` (m/s).
///
/// The paper writes the shipping term as 30 + 20 s, which equals Coates' 40 + 20(s − 0.5).
pub fn ambient(freq_khz: f64, shipping: f64, wind_mps: f64) -> NoiseComponents {
    let lf = freq_khz.log10();
    NoiseComponents {
        turbulence_db: 17.0 - 30.0 * lf,
        shipping_db: 40.0 + 20.0 * (shipping - 0.5) + 26.0 * lf - 60.0 * (freq_khz + 0.03).log10(),
        wind_db: 50.0 + 7.5 * wind_mps.sqrt() + 20.0 * lf - 40.0 * (freq_khz + 0.4).log10(),
        thermal_db: -15.0 + 20.0 * lf,
    }
}

/// The receiver noise power σ² in W-equivalent, by the scenario's noise model: the calibrated
/// constant, or the four-source PSD of Eq. 2 at the carrier, scaled.
pub fn receiver_noise_power_w(a: &Acoustics) -> f64 {
    match a.noise_model {
        NoiseModel::Calibrated => a.noise_power_w,
        NoiseModel::PsdScaled => {
            a.noise_psd_scale * ambient(a.freq_khz, a.shipping, a.wind_mps).total_linear()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    // Hand-worked with log10 30 = 1.477121: N_t = −27.3136, N_s = −10.2482, N_w = 20.2275,
    // N_th = 14.5424; linear 0.00186 + 0.09445 + 105.378 + 28.460 = 133.934 → 21.2689 dB.
    #[test]
    fn components_at_paper_defaults() {
        let n = ambient(30.0, 0.5, 0.0);
        assert!((n.turbulence_db + 27.3136).abs() < 1e-4);
        assert!((n.shipping_db + 10.2482).abs() < 1e-4);
        assert!((n.wind_db - 20.2275).abs() < 1e-4);
        assert!((n.thermal_db - 14.5424).abs() < 1e-4);
        assert!((n.total_linear() - 133.934).abs() < 2e-3);
        assert!((n.total_db() - 21.2689).abs() < 1e-4);
    }

    // Model-notes table: s = 0 → 21.266 dB; s = 1 → 21.296; w = 5 → 37.023; w = 10 → 43.950.
    #[test]
    fn sea_state_table() {
        assert!((ambient(30.0, 0.0, 0.0).total_db() - 21.266).abs() < 1e-3);
        assert!((ambient(30.0, 1.0, 0.0).total_db() - 21.296).abs() < 1e-3);
        assert!((ambient(30.0, 0.5, 5.0).total_db() - 37.023).abs() < 1e-3);
        assert!((ambient(30.0, 0.5, 10.0).total_db() - 43.950).abs() < 1e-3);
    }

    proptest! {
        #[test]
        fn total_is_above_each_component(f in 0.05f64..200.0, s in 0.0f64..1.0, w in 0.0f64..30.0) {
            let n = ambient(f, s, w);
            let total = n.total_db();
            for c in [n.turbulence_db, n.shipping_db, n.wind_db, n.thermal_db] {
                prop_assert!(total > c);
            }
        }
    }

    #[test]
    fn psd_scaled_noise_matches_calibration_at_defaults() {
        let mut a = Acoustics::default();
        let calibrated = receiver_noise_power_w(&a);
        a.noise_model = NoiseModel::PsdScaled;
        let scaled = receiver_noise_power_w(&a);
        assert!(
            (scaled / calibrated - 1.0).abs() < 1e-3,
            "{scaled} vs {calibrated}"
        );
    }
}
