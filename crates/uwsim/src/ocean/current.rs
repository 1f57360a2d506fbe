//! Ocean current: superposed Lamb–Oseen vortices with vertical axes (section II of the paper,
//! parameters ours: the paper gives none).

use nalgebra::Vector3;
use rand::Rng;

use crate::scenario::{Current as CurrentConfig, Geometry};

/// One Lamb–Oseen vortex with a vertical axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vortex {
    /// Centre x, m.
    pub x_m: f64,
    /// Centre y, m.
    pub y_m: f64,
    /// Circulation Γ, m²/s; positive turns counter-clockwise seen from above.
    pub circulation_m2_per_s: f64,
    /// Core radius δ, m.
    pub core_radius_m: f64,
}

impl Vortex {
    /// Horizontal velocity (u, v) in m/s at (x, y):
    /// u = −Γ (y − y₀)/(2π r²)·(1 − e^{−r²/δ²}), v = +Γ (x − x₀)/(2π r²)·(1 − e^{−r²/δ²}).
    /// At the centre the velocity is 0 (the limit of the formula).
    #[inline]
    pub fn velocity_mps(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        let dx = x_m - self.x_m;
        let dy = y_m - self.y_m;
        let r2 = dx * dx + dy * dy;
        let d2 = self.core_radius_m * self.core_radius_m;
        let factor = if r2 < 1e-12 * d2 {
            // (1 − e^{−r²/δ²})/r² → 1/δ² as r → 0.
            self.circulation_m2_per_s / (std::f64::consts::TAU * d2)
        } else {
            self.circulation_m2_per_s / (std::f64::consts::TAU * r2) * (-(-r2 / d2).exp_m1())
        };
        (-factor * dy, factor * dx)
    }
}

/// The current field of one episode: steady, horizontal, optionally decaying with depth.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OceanCurrent {
    /// The superposed vortices.
    pub vortices: Vec<Vortex>,
    /// Depth e-folding scale H, m, of the factor e^{z/H} (z ≤ 0); 0 means no decay.
    pub depth_decay_m: f64,
}

impl OceanCurrent {
    /// Draws a field: centres uniform over the box's horizontal extent, |Γ| uniform in the
    /// configured range with a random sign, δ uniform in its range.
    pub fn sample(cfg: &CurrentConfig, geometry: &Geometry, rng: &mut impl Rng) -> Self {
        let uniform = |rng: &mut dyn rand::RngCore, lo: f64, hi: f64| {
            if hi > lo {
                lo + (hi - lo) * rng.random::<f64>()
            } else {
                lo
            }
        };
        let vortices = (0..cfg.num_vortices)
            .map(|_| {
                let x_m = uniform(rng, geometry.box_min_m[0], geometry.box_max_m[0]);
                let y_m = uniform(rng, geometry.box_min_m[1], geometry.box_max_m[1]);
                let magnitude = uniform(
                    rng,
                    cfg.circulation_min_m2_per_s,
                    cfg.circulation_max_m2_per_s,
                );
                let sign = if rng.random::<bool>() { 1.0 } else { -1.0 };
                let core_radius_m = uniform(rng, cfg.core_radius_min_m, cfg.core_radius_max_m);
                Vortex {
                    x_m,
                    y_m,
                    circulation_m2_per_s: sign * magnitude,
                    core_radius_m,
                }
            })
            .collect();
        Self {
            vortices,
            depth_decay_m: cfg.depth_decay_m,
        }
    }

    /// Current velocity V_T at `p` (m), m/s. The vertical component is 0.
    #[inline]
    pub fn velocity_mps(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let (mut u, mut v) = (0.0, 0.0);
        for vortex in &self.vortices {
            let (du, dv) = vortex.velocity_mps(p.x, p.y);
            u += du;
            v += dv;
        }
        let decay = if self.depth_decay_m > 0.0 {
            (p.z.min(0.0) / self.depth_decay_m).exp()
        } else {
            1.0
        };
        Vector3::new(u * decay, v * decay, 0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    const V: Vortex = Vortex {
        x_m: 0.0,
        y_m: 0.0,
        circulation_m2_per_s: 200.0,
        core_radius_m: 20.0,
    };

    // Hand-worked (Γ = 200, δ = 20) at (5, 0): r² = 25, 1 − e^{−0.0625} = 0.060587,
    // factor = 200/(2π·25)·0.060587 = 0.077142, v = 5·factor = 0.38571 m/s, u = 0.
    #[test]
    fn lamb_vortex_at_5_m() {
        let (u, v) = V.velocity_mps(5.0, 0.0);
        assert!(u.abs() < 1e-15);
        assert!((v - 0.385_71).abs() < 1e-5, "{v}");
    }

    // Peak tangential speed 0.63817·Γ/(2πδ) = 1.01568 m/s at r = 1.12091 δ.
    #[test]
    fn lamb_vortex_peak() {
        let (_, v) = V.velocity_mps(1.120_91 * 20.0, 0.0);
        assert!((v - 1.015_68).abs() < 1e-4, "{v}");
        let (_, v_in) = V.velocity_mps(1.0 * 20.0, 0.0);
        let (_, v_out) = V.velocity_mps(1.3 * 20.0, 0.0);
        assert!(v_in < v && v_out < v);
    }

    #[test]
    fn centre_is_calm_and_counter_clockwise_elsewhere() {
        assert_eq!(V.velocity_mps(0.0, 0.0), (0.0, 0.0));
        // Counter-clockwise: on the +y axis the flow points towards −x.
        let (u, v) = V.velocity_mps(0.0, 10.0);
        assert!(u < 0.0 && v.abs() < 1e-15);
    }

    #[test]
    fn depth_decay_weakens_the_flow() {
        let field = OceanCurrent {
            vortices: vec![V],
            depth_decay_m: 50.0,
        };
        let surface = field.velocity_mps(&Vector3::new(5.0, 0.0, 0.0)).norm();
        let deep = field.velocity_mps(&Vector3::new(5.0, 0.0, -50.0)).norm();
        assert!((deep / surface - (-1.0f64).exp()).abs() < 1e-12);
    }

    #[test]
    fn sampling_respects_ranges_and_seed() {
        let cfg = CurrentConfig::default();
        let g = Geometry::default();
        let a = OceanCurrent::sample(&cfg, &g, &mut rand_chacha::ChaCha8Rng::seed_from_u64(7));
        let b = OceanCurrent::sample(&cfg, &g, &mut rand_chacha::ChaCha8Rng::seed_from_u64(7));
        let c = OceanCurrent::sample(&cfg, &g, &mut rand_chacha::ChaCha8Rng::seed_from_u64(8));
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert_eq!(a.vortices.len(), 4);
        for v in &a.vortices {
            assert!((100.0..=300.0).contains(&v.circulation_m2_per_s.abs()));
            assert!((15.0..=40.0).contains(&v.core_radius_m));
            assert!((-100.0..=100.0).contains(&v.x_m) && (-100.0..=100.0).contains(&v.y_m));
        }
    }
}
