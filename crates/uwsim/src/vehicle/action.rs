//! An AUV's physical action, and the map from a raw policy action in [−1, 1]⁴ to it: the scaling
//! every learner (the Rust ones and the Python binding's users) sends to the environment.

use crate::scenario::Scenario;

/// One AUV's action for one slice, in physical units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AuvAction {
    /// Transmit power, W; clamped into [P_min, P_max].
    pub power_w: f64,
    /// Thrust velocity through the water, m/s; its norm is limited to V_max.
    pub thrust_mps: [f64; 3],
}

/// Width of a raw low-level action: power, then the three thrust components.
pub const ACTION_DIM: usize = 4;

/// Maps raw actions into the scenario's bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActionMap {
    ln_p_min: f64,
    ln_p_range: f64,
    v_max_mps: f64,
}

impl ActionMap {
    /// The map of `scenario`'s power and speed bounds.
    pub fn new(scenario: &Scenario) -> Self {
        let f = &scenario.fleet;
        Self {
            ln_p_min: f.p_min_w.ln(),
            ln_p_range: (f.p_max_w / f.p_min_w).ln(),
            v_max_mps: f.v_max_mps,
        }
    }

    /// Power on a log scale (useful powers span 200×): u ∈ [−1, 1] ↦ P_min (P_max/P_min)^{(u+1)/2};
    /// thrust: each component clipped to [−1, 1] times V_max (the environment then limits the norm).
    pub fn apply(&self, raw: &[f32]) -> AuvAction {
        let c = |x: f32| (x as f64).clamp(-1.0, 1.0);
        AuvAction {
            power_w: (self.ln_p_min + 0.5 * (c(raw[0]) + 1.0) * self.ln_p_range).exp(),
            thrust_mps: [
                c(raw[1]) * self.v_max_mps,
                c(raw[2]) * self.v_max_mps,
                c(raw[3]) * self.v_max_mps,
            ],
        }
    }

    /// The raw power that maps to `power_w` (for scripted policies), in [−1, 1].
    pub fn raw_power(&self, power_w: f64) -> f32 {
        let u = 2.0 * (power_w.ln() - self.ln_p_min) / self.ln_p_range - 1.0;
        u.clamp(-1.0, 1.0) as f32
    }

    /// The raw action that maps to `action` (the inverse of [`ActionMap::apply`] inside the
    /// bounds; a thrust component beyond V_max maps to ±1).
    pub fn raw(&self, action: &AuvAction) -> [f32; ACTION_DIM] {
        let t = |v: f64| (v / self.v_max_mps).clamp(-1.0, 1.0) as f32;
        let [x, y, z] = action.thrust_mps;
        [self.raw_power(action.power_w), t(x), t(y), t(z)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_and_midpoint() {
        let m = ActionMap::new(&Scenario::default());
        assert!((m.apply(&[-1.0, 0.0, 0.0, 0.0]).power_w - 0.01).abs() < 1e-12);
        assert!((m.apply(&[5.0, 0.0, 0.0, 0.0]).power_w - 2.0).abs() < 1e-12);
        // The midpoint is the geometric mean √(0.01·2) = 0.141421 W.
        assert!((m.apply(&[0.0; 4]).power_w - 0.141_421).abs() < 1e-6);
        assert_eq!(m.apply(&[0.0, 0.5, -3.0, 1.0]).thrust_mps, [2.5, -5.0, 5.0]);
        assert!((m.raw_power(0.141_421_356) - 0.0).abs() < 1e-6);
        let act = AuvAction {
            power_w: 0.5,
            thrust_mps: [1.5, -4.0, 0.2],
        };
        let back = m.apply(&m.raw(&act));
        assert!((back.power_w - 0.5).abs() < 1e-6);
        for (b, a) in back.thrust_mps.iter().zip(act.thrust_mps) {
            assert!((b - a).abs() < 1e-6);
        }
    }
}
