//! The tiny scenario and budget the cross-crate tests train on, and the bits they compare.

use hrl::config::{Algo, TrainConfig};
use hrl::learner::new_learner;
use hrl::stats::EpisodeStats;
use uwsim::Scenario;

/// A tiny scenario and budget: 2 slots of at most 15 slices, 2 environments.
pub fn tiny(algo: Algo) -> (Scenario, TrainConfig) {
    let mut s = Scenario::default();
    s.episode.slots_per_episode = 2;
    s.episode.slices_per_slot = 15;
    let mut c = TrainConfig {
        algo,
        episodes: 4,
        num_envs: 2,
        ..TrainConfig::default()
    };
    c.low.minibatch = 64;
    c.low.epochs = 2;
    c.high.minibatch = 2;
    c.high.epochs = 2;
    c.actor_hidden = vec![16, 16];
    c.critic_hidden = vec![16, 16];
    // MADDPG: update from the first slot on, with small batches.
    c.maddpg.warmup_slices = 16;
    c.maddpg.batch = 16;
    c.maddpg.slot_batch = 2;
    c.maddpg.updates_per_slot = 2;
    (s, c)
}

pub fn bits(stats: &[EpisodeStats]) -> Vec<u64> {
    stats
        .iter()
        .flat_map(|s| {
            [
                s.high_reward,
                s.low_reward,
                s.energy_j,
                s.kl_mean,
                s.low_update.actor_loss,
                s.low_update.critic_loss,
                s.high_update.actor_loss,
            ]
            .map(f64::to_bits)
        })
        .collect()
}

/// A fresh run of `algo`'s tiny setting with `seed`, every round.
pub fn run(algo: Algo, seed: u64) -> Vec<EpisodeStats> {
    let (s, mut c) = tiny(algo);
    c.seed = seed;
    train_all(&s, &c)
}

/// Every round of a fresh run of `c`.
pub fn train_all(s: &Scenario, c: &TrainConfig) -> Vec<EpisodeStats> {
    let mut t = new_learner(s, c).unwrap();
    let mut all = Vec::new();
    while !t.finished() {
        all.extend(t.train_round().unwrap());
    }
    all
}
