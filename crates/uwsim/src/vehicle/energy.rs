//! AUV energy: the mobility model of Eq. 13 (corrected), exploration and upload energy, and a
//! cumulative battery.

use nalgebra::Vector3;

use crate::scenario::Energy as EnergyConfig;

/// Induced (lift) power at horizontal speed `horizontal_speed_mps` through the water, W:
/// P_ind = G² / (√2 ρ A √(V_h² + √(V_h⁴ + G²/(ρ²A²)))).
///
/// Deviation from Eq. 13: the paper uses positions p_x, p_y where velocities are meant and drops
/// the inner square root (which makes the expression dimensionally wrong). At hover this gives
/// G^{3/2}/√(2ρA), the momentum-theory value.
#[inline]
pub fn induced_power_w(horizontal_speed_mps: f64, cfg: &EnergyConfig) -> f64 {
    let g = cfg.net_weight_n;
    if g == 0.0 {
        return 0.0;
    }
    let rho_a = cfg.water_density_kg_per_m3 * cfg.area_m2;
    let v2 = horizontal_speed_mps * horizontal_speed_mps;
    let inner = (v2 * v2 + (g * g) / (rho_a * rho_a)).sqrt();
    g * g / (std::f64::consts::SQRT_2 * rho_a * (v2 + inner).sqrt())
}

/// Climb power G·V_z, W, clamped at 0 when `clamp_climb` (thrusters do not regenerate).
#[inline]
pub fn climb_power_w(vertical_speed_mps: f64, cfg: &EnergyConfig) -> f64 {
    let p = cfg.net_weight_n * vertical_speed_mps;
    if cfg.clamp_climb { p.max(0.0) } else { p }
}

/// Drag power ½ ρ C_d A ‖V′‖³, W, with V′ the velocity relative to the water.
#[inline]
pub fn drag_power_w(speed_through_water_mps: f64, cfg: &EnergyConfig) -> f64 {
    0.5 * cfg.water_density_kg_per_m3
        * cfg.drag_coefficient
        * cfg.area_m2
        * speed_through_water_mps.powi(3)
}

/// Mobility energy of one slice, J (Eq. 13 corrected):
/// E^m = Δτ·[P_ind(‖V′_h‖) + G·max(0, V′_z) + ½ ρ C_d A ‖V′‖³], with `relative_velocity_mps`
/// the velocity through the water.
#[inline]
pub fn mobility_energy_j(
    relative_velocity_mps: &Vector3<f64>,
    slice_s: f64,
    cfg: &EnergyConfig,
) -> f64 {
    let vh = relative_velocity_mps.xy().norm();
    let speed = relative_velocity_mps.norm();
    slice_s
        * (induced_power_w(vh, cfg)
            + climb_power_w(relative_velocity_mps.z, cfg)
            + drag_power_w(speed, cfg))
}

/// Exploration energy E^d = π r_n² κ, J, for a scan of radius `radius_m`.
pub fn exploration_energy_j(radius_m: f64, cfg: &EnergyConfig) -> f64 {
    std::f64::consts::PI * radius_m * radius_m * cfg.scan_energy_j_per_m2
}

/// Transmit energy (P/Υ)·t, J, for `duration_s` seconds at `power_w` radiated.
/// The upload energy is E^u = (P/Υ)·D′/R, i.e. this with t = T^up.
#[inline]
pub fn transmit_energy_j(power_w: f64, duration_s: f64, cfg: &EnergyConfig) -> f64 {
    power_w / cfg.transmit_efficiency * duration_s
}

/// A battery whose charge only ever decreases: E_n(t) = E_n(t−1) − Σ E^m − E^d − E^u,
/// cumulative over slots and slices (the paper restarts from E^i each slot).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Battery {
    initial_j: f64,
    remaining_j: f64,
}

impl Battery {
    /// A full battery of `initial_j` joules.
    pub fn new(initial_j: f64) -> Self {
        Self {
            initial_j,
            remaining_j: initial_j,
        }
    }

    /// Draws `energy_j` (negative or non-finite draws are ignored). The charge may go below
    /// zero: the deficit is what the ReLU(−E) penalty measures.
    #[inline]
    pub fn draw(&mut self, energy_j: f64) {
        if energy_j.is_finite() && energy_j > 0.0 {
            self.remaining_j -= energy_j;
        }
    }

    /// Remaining charge, J (negative when overdrawn).
    #[inline]
    pub fn remaining_j(&self) -> f64 {
        self.remaining_j
    }

    /// The charge at the start of the episode, J.
    pub fn initial_j(&self) -> f64 {
        self.initial_j
    }

    /// Whether any charge is left.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.remaining_j <= 0.0
    }

    /// How far the battery is overdrawn, J: ReLU(−E).
    #[inline]
    pub fn deficit_j(&self) -> f64 {
        (-self.remaining_j).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn cfg() -> EnergyConfig {
        EnergyConfig::default()
    }

    // Hand-worked hover: 10^{1.5}/√(2·1025·0.1) = 31.6228/14.3178 = 2.20863 W.
    #[test]
    fn hover_induced_power() {
        assert!((induced_power_w(0.0, &cfg()) - 2.208_63).abs() < 1e-5);
    }

    // Zeng–Xu–Zhang form: P_i (√(1 + V⁴/(4v₀⁴)) − V²/(2v₀²))^{1/2}, v₀ = √(G/(2ρA)).
    #[test]
    fn induced_power_matches_the_rotary_wing_form() {
        let c = cfg();
        let rho_a = c.water_density_kg_per_m3 * c.area_m2;
        let p_i = c.net_weight_n.powf(1.5) / (2.0 * rho_a).sqrt();
        let v0 = (c.net_weight_n / (2.0 * rho_a)).sqrt();
        for v in [0.3f64, 1.0, 2.5, 5.0] {
            let zeng = p_i
                * ((1.0 + v.powi(4) / (4.0 * v0.powi(4))).sqrt() - v * v / (2.0 * v0 * v0)).sqrt();
            assert!((induced_power_w(v, &c) - zeng).abs() < 1e-9 * zeng.max(1.0));
        }
    }

    // Drag ½·1025·0.8·0.1·v³: 41 W at 1 m/s, 5125 W at 5 m/s.
    #[test]
    fn drag_magnitudes() {
        assert!((drag_power_w(1.0, &cfg()) - 41.0).abs() < 1e-9);
        assert!((drag_power_w(5.0, &cfg()) - 5125.0).abs() < 1e-9);
    }

    #[test]
    fn descending_costs_no_negative_energy() {
        let c = cfg();
        assert_eq!(climb_power_w(-2.0, &c), 0.0);
        assert_eq!(climb_power_w(2.0, &c), 20.0);
        let unclamped = EnergyConfig {
            clamp_climb: false,
            ..c
        };
        assert_eq!(climb_power_w(-2.0, &unclamped), -20.0);
    }

    // One 2 s slice at 5 m/s horizontally: 2·(P_ind(5) + 5125) ≈ 10.25 kJ.
    #[test]
    fn full_speed_slice() {
        let e = mobility_energy_j(&Vector3::new(5.0, 0.0, 0.0), 2.0, &cfg());
        assert!((e - 10_250.0).abs() < 2.0, "{e}");
    }

    #[test]
    fn exploration_and_upload_energy() {
        // π·7.02733²·1 = 155.14 J; 2 W for 5 s at Υ = 0.5 → 20 J.
        assert!((exploration_energy_j(7.027_33, &cfg()) - 155.14).abs() < 0.01);
        assert_eq!(transmit_energy_j(2.0, 5.0, &cfg()), 20.0);
    }

    proptest! {
        #[test]
        fn battery_never_increases(draws in proptest::collection::vec(-1e6f64..1e6, 1..50)) {
            let mut b = Battery::new(1e5);
            let mut last = b.remaining_j();
            for d in draws {
                b.draw(d);
                prop_assert!(b.remaining_j() <= last);
                last = b.remaining_j();
            }
            b.draw(f64::NAN);
            prop_assert_eq!(b.remaining_j(), last);
        }

        #[test]
        fn mobility_energy_is_finite_and_non_negative(
            vx in -50.0f64..50.0, vy in -50.0f64..50.0, vz in -50.0f64..50.0) {
            let e = mobility_energy_j(&Vector3::new(vx, vy, vz), 2.0, &cfg());
            prop_assert!(e.is_finite() && e >= 0.0);
        }
    }
}
