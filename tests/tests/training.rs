//! The trainer across crates: determinism per seed, and checkpoints that resume bit for bit.

use hrl::checkpoint;
use hrl::config::TrainConfig;
use hrl::hmappo::Trainer;
use hrl::stats::EpisodeStats;
use uwsim::Scenario;

/// A tiny scenario and budget: 2 slots of at most 15 slices, 2 environments.
fn tiny() -> (Scenario, TrainConfig) {
    let mut s = Scenario::default();
    s.episode.slots_per_episode = 2;
    s.episode.slices_per_slot = 15;
    let mut c = TrainConfig {
        episodes: 4,
        num_envs: 2,
        ..TrainConfig::default()
    };
    c.low.minibatch = 64;
    c.low.epochs = 2;
    c.high.minibatch = 2;
    // Train the central AUV mid-episode too, so the cut-and-bootstrap path is exercised.
    c.high_update_slots = 2;
    c.high.epochs = 2;
    c.actor_hidden = vec![16, 16];
    c.critic_hidden = vec![16, 16];
    (s, c)
}

fn bits(stats: &[EpisodeStats]) -> Vec<u64> {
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

fn run(seed: u64) -> Vec<EpisodeStats> {
    let (s, mut c) = tiny();
    c.seed = seed;
    let mut t = Trainer::new(s, c).unwrap();
    let mut all = Vec::new();
    while !t.finished() {
        all.extend(t.train_round().unwrap());
    }
    all
}

#[test]
fn same_seed_same_bits_other_seed_other_run() {
    let a = run(5);
    assert_eq!(a.len(), 4);
    assert_eq!(bits(&a), bits(&run(5)));
    assert_ne!(bits(&a), bits(&run(6)));
}

#[test]
fn a_resumed_run_ends_where_an_uninterrupted_one_does() {
    let (s, c) = tiny();
    let whole = run(c.seed);
    let dir = tempfile::tempdir().unwrap();
    let ckpt = dir.path().join("checkpoint");
    let mut t = Trainer::new(s.clone(), c.clone()).unwrap();
    let mut first = t.train_round().unwrap();
    checkpoint::save(
        &ckpt,
        &t.agent,
        &checkpoint::meta_for(&s, &c, t.episodes_done()),
    )
    .unwrap();
    drop(t);
    let (agent, meta) = checkpoint::load(&ckpt, &s, &c).unwrap();
    assert_eq!(meta.episodes_done, 2);
    assert_eq!(meta.config_hash, checkpoint::config_hash(&s, &c));
    let mut t = Trainer::resume(s, c, agent, meta.episodes_done).unwrap();
    while !t.finished() {
        first.extend(t.train_round().unwrap());
    }
    assert_eq!(bits(&first), bits(&whole));
}

#[test]
fn a_checkpoint_for_another_team_is_refused() {
    let (s, c) = tiny();
    let dir = tempfile::tempdir().unwrap();
    let ckpt = dir.path().join("checkpoint");
    let t = Trainer::new(s.clone(), c.clone()).unwrap();
    checkpoint::save(&ckpt, &t.agent, &checkpoint::meta_for(&s, &c, 0)).unwrap();
    let mut other = s.clone();
    other.fleet.num_auvs = 3;
    let err = checkpoint::load(&ckpt, &other, &c)
        .err()
        .expect("must refuse");
    assert!(err.to_string().contains("num_auvs"), "{err}");
    // A truncated network file is an error, not a panic.
    let p = ckpt.join("low_actor.bpk");
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
    let err = checkpoint::load(&ckpt, &s, &c).err().expect("must refuse");
    assert!(err.to_string().contains("low_actor.bpk"), "{err}");
}
