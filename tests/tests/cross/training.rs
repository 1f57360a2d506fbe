//! Both learners across crates: determinism per seed, and checkpoints that resume bit for bit.

use hrl::checkpoint;
use hrl::config::{Algo, TrainConfig};
use hrl::critic_input::CriticInput;
use hrl::learner::{new_learner, resume_learner};
use hrl::power_std::PowerStd;
use hrl::selector::SelectorNet;
use hrl::team_prior::TeamPrior;
use uwsim::Scenario;

use crate::tiny::{bits, run, tiny, train_all};

/// Both learners follow `train.lr_end_fraction`: the first round trains at the configured
/// rates whatever the schedule, the second (from episode 2 of 4) at a third of them when they
/// fall to 0.
fn the_schedule_changes_only_the_later_rounds(algo: Algo) {
    let (s, mut c) = tiny(algo);
    c.lr_end_fraction = 1.0;
    let constant = train_all(&s, &c);
    c.lr_end_fraction = 0.0;
    let falling = train_all(&s, &c);
    assert_eq!(bits(&constant[..2]), bits(&falling[..2]));
    assert_ne!(bits(&constant[2..]), bits(&falling[2..]));
}

#[test]
fn hmappo_learning_rates_follow_the_schedule() {
    the_schedule_changes_only_the_later_rounds(Algo::Hmappo);
}

#[test]
fn maddpg_learning_rates_follow_the_schedule() {
    the_schedule_changes_only_the_later_rounds(Algo::Maddpg);
}

fn same_seed_same_bits(algo: Algo) {
    let a = run(algo, 5);
    assert_eq!(a.len(), 4);
    assert!(
        a.iter().all(|s| s.low_update.critic_loss != 0.0),
        "no update ran"
    );
    assert_eq!(bits(&a), bits(&run(algo, 5)));
    assert_ne!(bits(&a), bits(&run(algo, 6)));
}

#[test]
fn hmappo_same_seed_same_bits_other_seed_other_run() {
    same_seed_same_bits(Algo::Hmappo);
}

#[test]
fn maddpg_same_seed_same_bits_other_seed_other_run() {
    same_seed_same_bits(Algo::Maddpg);
}

/// `work` on a pool of `threads` threads.
fn on_pool<T: Send>(threads: usize, work: impl FnOnce() -> T + Send) -> T {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(work)
}

/// The run of [`run`] on a pool of `threads` threads.
fn on_threads(algo: Algo, threads: usize) -> Vec<hrl::stats::EpisodeStats> {
    on_pool(threads, || run(algo, 5))
}

/// The bits of a whole tiny run of `c`, on one thread and on two (asserted equal), and after
/// a resume (asserted equal to the uninterrupted run's).
fn bits_on_any_thread_count(s: &Scenario, c: &TrainConfig) -> Vec<u64> {
    let one = bits(&on_pool(1, || train_all(s, c)));
    assert_eq!(one, bits(&on_pool(2, || train_all(s, c))));
    resumed_run_equals_uninterrupted(s, c);
    one
}

// The update's shards and the environments are combined in a fixed order, so 1, 2 and 4
// threads give the same bits.
#[test]
fn hmappo_bits_do_not_depend_on_the_thread_count() {
    let one = bits(&on_threads(Algo::Hmappo, 1));
    assert_eq!(one, bits(&on_threads(Algo::Hmappo, 2)));
    assert_eq!(one, bits(&on_threads(Algo::Hmappo, 4)));
}

#[test]
fn maddpg_bits_do_not_depend_on_the_thread_count() {
    let one = bits(&on_threads(Algo::Maddpg, 1));
    assert_eq!(one, bits(&on_threads(Algo::Maddpg, 2)));
}

fn resumed_equals_uninterrupted(algo: Algo) {
    let (s, c) = tiny(algo);
    resumed_run_equals_uninterrupted(&s, &c);
}

/// A run of `c` checkpointed after its first round and resumed ends with the same bits as
/// the run of `c` uninterrupted.
fn resumed_run_equals_uninterrupted(s: &Scenario, c: &TrainConfig) {
    let (s, c, algo) = (s.clone(), c.clone(), c.algo);
    let whole = train_all(&s, &c);
    let dir = tempfile::tempdir().unwrap();
    let ckpt = dir.path().join("checkpoint");
    let mut t = new_learner(&s, &c).unwrap();
    let mut first = t.train_round().unwrap();
    t.save_checkpoint(&ckpt).unwrap();
    drop(t);
    let (mut t, opened) = resume_learner(&ckpt, &s, &c).unwrap();
    assert!(opened.warnings.is_empty(), "{:?}", opened.warnings);
    let meta = opened.meta;
    assert_eq!(meta.episodes_done, 2);
    assert_eq!(meta.algo, algo.name());
    assert_eq!(meta.config_hash, checkpoint::config_hash(&s, &c));
    while !t.finished() {
        first.extend(t.train_round().unwrap());
    }
    assert_eq!(bits(&first), bits(&whole));
}

#[test]
fn hmappo_resumed_run_ends_where_an_uninterrupted_one_does() {
    resumed_equals_uninterrupted(Algo::Hmappo);
}

#[test]
fn maddpg_resumed_run_ends_where_an_uninterrupted_one_does() {
    resumed_equals_uninterrupted(Algo::Maddpg);
}

// The per-AUV selector (the scratch configuration's) has its own network shape; it resumes
// bit for bit too, and learns otherwise than the joint one.
#[test]
fn the_per_auv_selector_resumes_bit_for_bit() {
    let (s, mut c) = tiny(Algo::Hmappo);
    c.high_prior = TeamPrior::None;
    let joint = train_all(&s, &c);
    c.high_selector = SelectorNet::PerAuv;
    assert_ne!(bits(&train_all(&s, &c)), bits(&joint));
    resumed_run_equals_uninterrupted(&s, &c);
}

/// A tiny H-MAPPO run with `change` made to the default settings: the same bits on one thread
/// as on two, resumed bit for bit, and other bits than the default's.
fn a_variant_resumes_bit_for_bit_and_learns_otherwise(change: impl FnOnce(&mut TrainConfig)) {
    let (s, mut c) = tiny(Algo::Hmappo);
    let default = train_all(&s, &c);
    change(&mut c);
    assert_ne!(bits_on_any_thread_count(&s, &c), bits(&default));
}

// The pooled critic (large fleets') has its own input width.
#[test]
fn the_pooled_critic_resumes_bit_for_bit_on_any_thread_count() {
    a_variant_resumes_bit_for_bit_and_learns_otherwise(|c| c.critic = CriticInput::Pooled);
}

// The state-dependent power noise adds an output to the AUVs' actor.
#[test]
fn the_state_dependent_power_std_resumes_bit_for_bit_on_any_thread_count() {
    a_variant_resumes_bit_for_bit_and_learns_otherwise(|c| c.power_std = PowerStd::State);
}

// The AUVs' observation statistics move with every round and are kept in the checkpoint.
#[test]
fn the_observation_normalization_resumes_bit_for_bit_on_any_thread_count() {
    a_variant_resumes_bit_for_bit_and_learns_otherwise(|c| c.low_obs_norm = true);
}

// The central AUV's warm-up (the heuristic's teams for the first round, its own after).
#[test]
fn the_central_auvs_warm_up_resumes_bit_for_bit_on_any_thread_count() {
    a_variant_resumes_bit_for_bit_and_learns_otherwise(|c| c.high_warmup_episodes = 2);
}

// MADDPG's warm-up: in the first round the heuristic sends the teams and the slot learner stores
// no transition, so it takes no step (no Q statistic) until the warm-up ends; the run still
// resumes bit for bit and learns otherwise than without it.
#[test]
fn maddpgs_warm_up_keeps_its_slot_learner_idle_and_resumes_bit_for_bit() {
    let (s, mut c) = tiny(Algo::Maddpg);
    let default = train_all(&s, &c);
    c.high_warmup_episodes = 2;
    let warm = train_all(&s, &c);
    let stepped = |e: &hrl::stats::EpisodeStats| e.high_update.q_mean.is_some();
    assert!(
        default[..2].iter().all(stepped),
        "the test needs slot steps in round 1"
    );
    assert!(!warm[..2].iter().any(stepped));
    assert!(warm[2..].iter().all(stepped));
    assert_ne!(bits_on_any_thread_count(&s, &c), bits(&default));
}

// Covertness as a constraint: the multiplier on the breach terms moves after each round of a
// flight that breaches (no flight prior, a tight bound), the checkpoint keeps it (a resumed run
// ends as the uninterrupted one), and the later rounds learn otherwise than at fixed penalties.
#[test]
fn the_covertness_multiplier_moves_and_resumes_bit_for_bit_on_any_thread_count() {
    let (mut s, mut c) = tiny(Algo::Hmappo);
    s.covert.epsilon = 0.005;
    c.low_prior = hrl::action::FlightPrior::None;
    let fixed = train_all(&s, &c);
    assert!(
        fixed[2..].iter().any(|e| e.covertness < 1.0),
        "the later rounds must breach for the test to tell"
    );
    c.covert_dual_lr = 50.0;
    let mut t = new_learner(&s, &c).unwrap();
    let first = t.train_round().unwrap();
    let share = first.iter().map(|e| e.covertness).sum::<f64>() / first.len() as f64;
    let lambda = 1.0 + 50.0 * (c.covert_target - share);
    assert_eq!(t.meta().covert_multiplier, Some(lambda.max(0.0)));
    let moved = bits_on_any_thread_count(&s, &c);
    assert_eq!(
        moved[..14],
        bits(&fixed)[..14],
        "the first round is at the scenario's penalties"
    );
    assert_ne!(moved, bits(&fixed));
}

// MADDPG with one actor and one critic per level for all AUVs (the scratch configuration's)
// resumes bit for bit too, and learns otherwise than with networks of its own for each AUV.
#[test]
fn maddpg_with_shared_networks_resumes_bit_for_bit() {
    let (s, mut c) = tiny(Algo::Maddpg);
    let own = train_all(&s, &c);
    c.maddpg.share_parameters = true;
    assert_ne!(bits(&train_all(&s, &c)), bits(&own));
    resumed_run_equals_uninterrupted(&s, &c);
}

#[test]
fn a_checkpoint_for_another_team_or_learner_is_refused() {
    let (s, c) = tiny(Algo::Hmappo);
    let dir = tempfile::tempdir().unwrap();
    let ckpt = dir.path().join("checkpoint");
    new_learner(&s, &c).unwrap().save_checkpoint(&ckpt).unwrap();
    let mut other = s.clone();
    other.fleet.num_auvs = 3;
    let err = resume_learner(&ckpt, &other, &c)
        .err()
        .expect("must refuse");
    assert!(err.to_string().contains("num_auvs"), "{err}");
    let (_, maddpg) = tiny(Algo::Maddpg);
    let err = checkpoint::load_agent(&ckpt, &s, &maddpg)
        .err()
        .expect("must refuse");
    assert!(err.to_string().contains("algo"), "{err}");
    // A truncated network file is an error, not a panic.
    let p = ckpt.join("low_actor.bpk");
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() / 2]).unwrap();
    let err = resume_learner(&ckpt, &s, &c).err().expect("must refuse");
    assert!(err.to_string().contains("low_actor.bpk"), "{err}");
}

#[test]
fn a_truncated_replay_buffer_is_refused() {
    let (s, c) = tiny(Algo::Maddpg);
    let dir = tempfile::tempdir().unwrap();
    let ckpt = dir.path().join("checkpoint");
    let mut t = new_learner(&s, &c).unwrap();
    t.train_round().unwrap();
    t.save_checkpoint(&ckpt).unwrap();
    let p = ckpt.join("slice_replay.bin");
    let bytes = std::fs::read(&p).unwrap();
    std::fs::write(&p, &bytes[..bytes.len() - 10]).unwrap();
    let err = resume_learner(&ckpt, &s, &c).err().expect("must refuse");
    assert!(err.to_string().contains("slice_replay.bin"), "{err}");
}

#[test]
fn a_missing_or_corrupted_checkpoint_is_refused_by_name() {
    let (s, c) = tiny(Algo::Hmappo);
    let dir = tempfile::tempdir().unwrap();
    let ckpt = dir.path().join("checkpoint");
    let err = resume_learner(&ckpt, &s, &c)
        .err()
        .expect("nothing to load");
    assert!(err.to_string().contains("no checkpoint here"), "{err}");
    new_learner(&s, &c).unwrap().save_checkpoint(&ckpt).unwrap();
    std::fs::write(ckpt.join("meta.json"), "{ not json").unwrap();
    let err = resume_learner(&ckpt, &s, &c).err().expect("corrupted");
    assert!(err.to_string().contains("meta.json"), "{err}");
}

/// A save cut short by a kill leaves the last complete checkpoint loadable, whichever step of
/// the save (write `DIR.tmp`, move `DIR` to `DIR.old`, rename `DIR.tmp`) it stopped at.
#[test]
fn a_save_cut_short_at_any_step_leaves_the_last_checkpoint_loadable() {
    for algo in [Algo::Hmappo, Algo::Maddpg] {
        let (s, c) = tiny(algo);
        let dir = tempfile::tempdir().unwrap();
        let ckpt = dir.path().join("checkpoint");
        let (tmp, old) = (
            dir.path().join("checkpoint.tmp"),
            dir.path().join("checkpoint.old"),
        );
        let mut t = new_learner(&s, &c).unwrap();
        t.train_round().unwrap();
        t.save_checkpoint(&ckpt).unwrap();
        // Killed while writing DIR.tmp: a partial folder beside the complete DIR.
        std::fs::create_dir_all(&tmp).unwrap();
        std::fs::write(tmp.join("meta.json"), "{ half").unwrap();
        let (_, opened) = resume_learner(&ckpt, &s, &c).unwrap();
        assert_eq!(opened.meta.episodes_done, 2);
        // Killed between moving DIR aside and renaming DIR.tmp: only DIR.old is complete.
        std::fs::rename(&ckpt, &old).unwrap();
        let (mut resumed, opened) = resume_learner(&ckpt, &s, &c).unwrap();
        assert_eq!(
            opened.meta.episodes_done, 2,
            "{algo:?} must fall back to checkpoint.old"
        );
        // The next save completes and cleans up after the cut-short one; the checkpoint it
        // replaced stays as DIR.old.
        resumed.train_round().unwrap();
        resumed.save_checkpoint(&ckpt).unwrap();
        assert!(!tmp.exists());
        assert_eq!(
            resume_learner(&ckpt, &s, &c).unwrap().1.meta.episodes_done,
            4
        );
        let (_, previous) = resume_learner(&old, &s, &c).unwrap();
        assert_eq!(previous.meta.episodes_done, 2);
    }
}

// The team-size selector (a categorical head, its own inputs) resumes bit for bit too, with the
// rationing prior, and learns otherwise than the joint one; so do environments that fly greedy.
#[test]
fn the_team_size_selector_and_greedy_flight_resume_bit_for_bit() {
    let (s, mut c) = tiny(Algo::Hmappo);
    c.high_prior = TeamPrior::Rationed;
    let joint = train_all(&s, &c);
    c.high_selector = SelectorNet::TeamSize;
    assert_ne!(bits(&train_all(&s, &c)), bits(&joint));
    c.greedy_flight_envs = 1;
    resumed_run_equals_uninterrupted(&s, &c);
}
