//! The round bookkeeping both trainers share: K environments run side by side, each round plays
//! the next K episodes (fewer at the end), each seeded from the run's seed and its index.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use uwsim::{Env, Scenario};

use crate::config::TrainConfig;
use crate::error::Result;
use crate::seed::{Stream, derive};
use crate::stats::UpdateStats;
use crate::stats::{EpisodeAccumulator, EpisodeStats};

/// One round's size and random source.
pub struct Round {
    /// Environments playing this round.
    pub envs: usize,
    /// Index of the round's first episode.
    pub first: usize,
    /// Sampling and shuffling of the round.
    pub rng: ChaCha8Rng,
}

/// A run's scenario, settings, environments and progress.
pub struct Lockstep {
    /// The scenario.
    pub scenario: Scenario,
    /// The training settings.
    pub cfg: TrainConfig,
    /// The K environments.
    pub envs: Vec<Env>,
    /// Episodes finished so far.
    pub episodes_done: usize,
}

impl Lockstep {
    /// K environments of `scenario` at episode 0 (validates `cfg`).
    pub fn new(scenario: Scenario, cfg: TrainConfig) -> Result<Self> {
        cfg.validate()?;
        let envs = (0..cfg.num_envs)
            .map(|_| Env::new(scenario.clone()))
            .collect::<uwsim::Result<Vec<_>>>()?;
        Ok(Self {
            scenario,
            cfg,
            envs,
            episodes_done: 0,
        })
    }

    /// Whether the configured number of episodes is done.
    pub fn finished(&self) -> bool {
        self.episodes_done >= self.cfg.episodes
    }

    /// Starts the next round: resets the environments it uses to their episodes' seeds.
    pub fn begin_round(&mut self) -> Round {
        let (cfg, done) = (&self.cfg, self.episodes_done);
        let k = cfg.num_envs.min(cfg.episodes - done);
        let round = (done / cfg.num_envs) as u64;
        for (i, env) in self.envs.iter_mut().take(k).enumerate() {
            let episode = (done + i) as u64;
            env.reset(derive(cfg.seed, Stream::TrainEpisode, episode));
        }
        Round {
            envs: k,
            first: done,
            rng: ChaCha8Rng::seed_from_u64(derive(cfg.seed, Stream::TrainRound, round)),
        }
    }
}

/// The round's episode statistics, in order, each with the round's mean update statistics of
/// the low (`low`) and high (`high`) decision levels.
pub fn episode_rows(
    acc: &[EpisodeAccumulator],
    first: usize,
    low: &[UpdateStats],
    high: &[UpdateStats],
) -> Vec<EpisodeStats> {
    let (low, high) = (UpdateStats::mean(low), UpdateStats::mean(high));
    acc.iter()
        .enumerate()
        .map(|(k, a)| EpisodeStats {
            low_update: low,
            high_update: high,
            ..a.finish(first + k)
        })
        .collect()
}
