//! The round bookkeeping both trainers share: K environments run side by side, each round plays
//! the next K episodes (fewer at the end), each seeded from the run's seed and its index.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use uwsim::Env;

use crate::config::TrainConfig;
use crate::ppo::UpdateStats;
use crate::seed::{Stream, derive};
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

/// Starts the round after `episodes_done` episodes: resets the environments it uses to their
/// episodes' seeds.
pub fn begin_round(cfg: &TrainConfig, episodes_done: usize, envs: &mut [Env]) -> Round {
    let k = cfg.num_envs.min(cfg.episodes - episodes_done);
    let round = (episodes_done / cfg.num_envs) as u64;
    for (i, env) in envs.iter_mut().take(k).enumerate() {
        let episode = (episodes_done + i) as u64;
        env.reset(derive(cfg.seed, Stream::TrainEpisode, episode));
    }
    Round {
        envs: k,
        first: episodes_done,
        rng: ChaCha8Rng::seed_from_u64(derive(cfg.seed, Stream::TrainRound, round)),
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
