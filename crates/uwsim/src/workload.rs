//! The environment workload that benchmarks measure (the criterion bench and `hmappo bench`):
//! every AUV selected, slot after slot and episode after episode, driven by a fixed varied action
//! table so that no action generator is measured.

use crate::env::{AuvAction, Env};
use crate::error::Result;
use crate::scenario::Scenario;

/// A fixed table of 64 varied joint actions for `num_auvs` AUVs.
pub fn action_table(num_auvs: usize) -> Vec<Vec<AuvAction>> {
    (0..64)
        .map(|k| {
            (0..num_auvs)
                .map(|n| {
                    let a = 0.37 * k as f64 + 1.3 * n as f64;
                    AuvAction {
                        power_w: 0.01 + 0.3 * (1.0 + a.sin()),
                        thrust_mps: [3.0 * a.cos(), 3.0 * (1.7 * a).sin(), 0.5 * (0.3 * a).cos()],
                    }
                })
                .collect()
        })
        .collect()
}

/// One environment stepped slice after slice with the whole team selected.
pub struct SliceLoop {
    env: Env,
    actions: Vec<Vec<AuvAction>>,
    team: Vec<bool>,
    seed: u64,
    k: usize,
}

impl SliceLoop {
    /// A loop over `scenario`, its first episode seeded with `seed`.
    pub fn new(scenario: Scenario, seed: u64) -> Result<Self> {
        let n = scenario.fleet.num_auvs;
        let mut env = Env::new(scenario)?;
        env.reset(seed);
        Ok(Self {
            env,
            actions: action_table(n),
            team: vec![true; n],
            seed,
            k: 0,
        })
    }

    /// AUVs per slice.
    pub fn num_auvs(&self) -> usize {
        self.team.len()
    }

    /// Steps one slice (beginning a slot or a new episode first when needed); returns the team's
    /// SNR at Eve so that the work cannot be optimized away.
    pub fn step(&mut self) -> Result<f64> {
        if !self.env.in_slot() {
            if self.env.episode_done() {
                self.seed += 1;
                self.env.reset(self.seed);
            }
            self.env.begin_slot(&self.team)?;
        }
        self.k = (self.k + 1) & 63;
        Ok(self.env.step(&self.actions[self.k])?.info.team_snr)
    }
}
