//! A batch as plain data and back, for pickling: the scenario (as TOML, so that the copy needs no
//! config file), the options, and each environment's seed and trail ([`Batch::replay`] rebuilds
//! the rest). A copy is therefore the same batch to the bit, mid-episode included.

use uwsim::Scenario;

use crate::batch::{Batch, Options, Trail};

/// Everything a batch is rebuilt from.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// The scenario, serialized.
    pub scenario_toml: String,
    /// Environments K.
    pub num_envs: usize,
    /// The batch's options.
    pub options: Options,
    /// Whether the batch was reset (before that, seeds and trails are empty).
    pub started: bool,
    /// The seeds of the running episodes.
    pub seeds: Vec<u64>,
    /// Each environment's inputs since its episode began.
    pub trails: Vec<Trail>,
}

impl Snapshot {
    /// The snapshot of `batch`.
    pub fn of(batch: &Batch) -> Result<Self, String> {
        let scenario_toml = toml::to_string(batch.scenario())
            .map_err(|e| format!("serializing the scenario: {e}"))?;
        let started = batch.started();
        Ok(Self {
            scenario_toml,
            num_envs: batch.num_envs(),
            options: batch.options(),
            started,
            seeds: if started {
                batch.seeds().to_vec()
            } else {
                Vec::new()
            },
            trails: if started {
                batch.trails().to_vec()
            } else {
                Vec::new()
            },
        })
    }

    /// The batch this snapshot was taken of.
    pub fn restore(self) -> Result<Batch, String> {
        let scenario: Scenario = toml::from_str(&self.scenario_toml)
            .map_err(|e| format!("the snapshot's scenario: {e}"))?;
        scenario.validate().map_err(|e| e.to_string())?;
        let mut batch = Batch::new(scenario, self.num_envs, self.options)?;
        if self.started {
            batch.replay(&self.seeds, self.trails)?;
        }
        Ok(batch)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::batch::Outputs;
    use crate::central::Central;
    use uwsim::prior::FlightPrior;

    /// Steps `b` with pseudo-random teams and raw actions from `state` (a linear congruential
    /// generator: the test needs only a fixed, varied input).
    fn drive(b: &mut Batch, o: &mut Outputs, steps: usize, state: &mut u64) {
        let (k, n) = (b.num_envs(), b.num_auvs());
        let mut next = || {
            *state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1);
            (*state >> 40) as f32 / (1u64 << 24) as f32
        };
        for _ in 0..steps {
            let team: Vec<bool> = (0..k * n).map(|_| next() < 0.5).collect();
            let raw: Vec<f32> = (0..k * n * 4).map(|_| 2.0 * next() - 1.0).collect();
            b.step(&team, &raw, &mut o.out()).unwrap();
        }
    }

    #[test]
    fn a_restored_batch_continues_as_the_original_to_the_bit() {
        let cases = [
            (Central::Learned, FlightPrior::None),
            (Central::Random, FlightPrior::Heuristic),
            (Central::Heuristic, FlightPrior::None),
        ];
        for (central, prior) in cases {
            let options = Options {
                autoreset: true,
                central,
                prior,
            };
            let mut b = Batch::new(Scenario::default(), 3, options).unwrap();
            let mut o = Outputs::new(3, 5);
            b.reset(&[7, 8, 9], &mut o.out()).unwrap();
            let mut state = 1;
            drive(&mut b, &mut o, 300, &mut state);
            let mut copy = Snapshot::of(&b).unwrap().restore().unwrap();
            let (mut o2, mut state2) = (o.clone(), state);
            drive(&mut b, &mut o, 250, &mut state);
            drive(&mut copy, &mut o2, 250, &mut state2);
            // Debug prints each float's shortest round-trip form, so equal text is equal bits
            // (and NaN equals NaN, which `==` would refuse).
            assert_eq!(
                format!("{o:?}"),
                format!("{o2:?}"),
                "{central:?}, {prior:?}"
            );
            assert_eq!(b.seeds(), copy.seeds());
        }
    }

    #[test]
    fn an_unstarted_batch_restores_unstarted() {
        let b = Batch::new(Scenario::default(), 2, Options::default()).unwrap();
        let copy = Snapshot::of(&b).unwrap().restore().unwrap();
        assert!(!copy.started());
    }
}
