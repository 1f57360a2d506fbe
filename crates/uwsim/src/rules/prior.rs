//! The flight prior: a learned low-level action as a residual on the heuristic's. An
//! [`Actuator`] turns a raw action (in [−1, 1]⁴, the units of [`ActionMap`]) into a physical one,
//! either through the map alone or added to the heuristic's action in raw units first. The Rust
//! learners (`train.low_prior`) and the Python binding (`prior="heuristic"`) share it.

use serde::{Deserialize, Serialize};

use super::heuristic::heuristic_actions;
use crate::vehicle::action::{ACTION_DIM, ActionMap};
use crate::{AuvAction, Env};

/// What a learned low-level action is added to before it is mapped to physical units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FlightPrior {
    /// Nothing: the raw action is the whole action (the paper's formulation).
    #[default]
    None,
    /// The heuristic's action ([`heuristic_actions`]: straight flight at the cruising speed, the
    /// covert budget water-filled among the uploaders), in raw units; the policy learns a
    /// residual on it.
    Heuristic,
}

/// Raw policy actions to physical actions, with the run's flight prior.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    /// Raw-to-physical map of the scenario's bounds.
    pub map: ActionMap,
    /// The prior the raw action is a residual on.
    pub prior: FlightPrior,
    /// Without a prior: the map reads tanh of each raw component (a tanh-squashed Gaussian
    /// policy) rather than the component clipped to [−1, 1].
    pub tanh: bool,
}

impl Actuator {
    /// The actuator of `map` with `prior`.
    pub fn new(map: ActionMap, prior: FlightPrior) -> Self {
        Self {
            map,
            prior,
            tanh: false,
        }
    }

    /// This actuator squashing each raw component by tanh when `tanh` (no prior only: a
    /// residual on the heuristic's raw action is added, not squashed).
    pub fn squashed(mut self, tanh: bool) -> Self {
        debug_assert!(!tanh || self.prior == FlightPrior::None);
        self.tanh = tanh;
        self
    }

    /// Every AUV's physical action in `env` from its raw action (`raw`, `N × 4`). With the
    /// heuristic prior, AUV n's action is `map.apply(map.raw(h_n) + raw_n)`, h_n the
    /// heuristic's action for it in the current state (the sum is clipped to [−1, 1] by the map).
    pub fn actions(&self, env: &Env, raw: &[f32], out: &mut [AuvAction]) {
        debug_assert_eq!(raw.len(), out.len() * ACTION_DIM);
        if self.prior == FlightPrior::Heuristic {
            heuristic_actions(env, out);
        }
        for (act, r) in out.iter_mut().zip(raw.chunks_exact(ACTION_DIM)) {
            *act = match self.prior {
                FlightPrior::None if self.tanh => {
                    let squashed: [f32; ACTION_DIM] = std::array::from_fn(|i| r[i].tanh());
                    self.map.apply(&squashed)
                }
                FlightPrior::None => self.map.apply(r),
                FlightPrior::Heuristic => {
                    let mut total = self.map.raw(act);
                    for (t, d) in total.iter_mut().zip(r) {
                        *t += d;
                    }
                    self.map.apply(&total)
                }
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;

    #[test]
    fn a_zero_residual_is_the_heuristic_and_none_is_the_map() {
        let mut env = Env::new(Scenario::default()).unwrap();
        env.reset(2);
        env.begin_slot(&[true; 5]).unwrap();
        let map = ActionMap::new(env.scenario());
        let mut expected = vec![AuvAction::default(); 5];
        heuristic_actions(&env, &mut expected);
        let mut got = vec![AuvAction::default(); 5];
        Actuator::new(map, FlightPrior::Heuristic).actions(&env, &[0.0; 20], &mut got);
        for (g, e) in got.iter().zip(&expected) {
            assert!((g.power_w - e.power_w).abs() < 1e-6 * e.power_w);
            for (a, b) in g.thrust_mps.iter().zip(e.thrust_mps) {
                assert!((a - b).abs() < 1e-5, "{g:?} vs {e:?}");
            }
        }
        let raw: Vec<f32> = (0..20).map(|i| (i as f32 / 10.0) - 1.0).collect();
        Actuator::new(map, FlightPrior::None).actions(&env, &raw, &mut got);
        for (g, r) in got.iter().zip(raw.chunks_exact(ACTION_DIM)) {
            assert_eq!(*g, map.apply(r));
        }
        // Squashed, the map reads tanh of each component: a raw 3 is nearly the bound, not it.
        let loud = [3.0f32, -0.2, 0.0, 0.5];
        let tanh = Actuator::new(map, FlightPrior::None).squashed(true);
        tanh.actions(&env, &loud.repeat(5), &mut got);
        assert_eq!(got[0], map.apply(&loud.map(f32::tanh)));
        assert!(got[0].power_w < map.apply(&loud).power_w);
    }
}
