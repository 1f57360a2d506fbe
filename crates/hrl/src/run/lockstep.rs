//! The round both trainers share: K environments run side by side, each round plays the next K
//! episodes (fewer at the end), each seeded from the run's seed and its index. The lockstep owns
//! the round ([`Lockstep::play_round`]): its environments, its random stream, the learning-rate
//! scale of its first episode and the episode statistics; a learner plugs in what it does in
//! each slot and at the end of the round ([`RoundSteps`]).

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use uwsim::{Env, Scenario};

use crate::config::TrainConfig;
use crate::config::maddpg::MaddpgConfig;
use crate::error::Result;
use crate::hot_workers::with_hot_workers;
use crate::learning_rates::scaled;
use crate::ppo::PpoConfig;
use crate::seed::{Stream, derive};
use crate::stats::UpdateStats;
use crate::stats::{EpisodeAccumulator, EpisodeStats};

/// One round's size and random source.
struct Round {
    /// Environments playing this round.
    envs: usize,
    /// Index of the round's first episode.
    first: usize,
    /// Sampling and shuffling of the round.
    rng: ChaCha8Rng,
}

/// A round in progress, as a learner's steps see it.
pub struct RoundCtx<'a> {
    /// The round's environments (the first K of the lockstep, fewer in the last round).
    pub envs: &'a mut [Env],
    /// The run's settings.
    pub cfg: &'a TrainConfig,
    /// The round's random stream: every draw of the round comes from it, in order.
    pub rng: &'a mut ChaCha8Rng,
    /// Index of the round's first episode.
    pub first: usize,
    /// The factor on every learning rate this round (`TrainConfig::lr_scale` of `first`); the
    /// learners take their scaled settings from [`low`](Self::low), [`high`](Self::high) and
    /// [`maddpg`](Self::maddpg).
    lr_scale: f64,
}

impl RoundCtx<'_> {
    /// The AUVs' PPO settings this round, learning rates scaled.
    pub fn low(&self) -> PpoConfig {
        scaled(&self.cfg.low, self.lr_scale)
    }

    /// The central AUV's PPO settings this round, learning rates scaled.
    pub fn high(&self) -> PpoConfig {
        scaled(&self.cfg.high, self.lr_scale)
    }

    /// MADDPG's settings this round, learning rates scaled.
    pub fn maddpg(&self) -> MaddpgConfig {
        scaled(&self.cfg.maddpg, self.lr_scale)
    }
}

/// The round's update statistics, per decision level.
#[derive(Debug, Clone, Default)]
pub struct LevelUpdates {
    /// The low level's (the AUVs' slices), one per update.
    pub low: Vec<UpdateStats>,
    /// The high level's (the slots), one per update.
    pub high: Vec<UpdateStats>,
}

/// What a learner does in a round that [`Lockstep::play_round`] drives.
pub trait RoundSteps {
    /// What the learner keeps during one round (its buffers).
    type Round;
    /// Starts a round whose environments have been reset to their episodes.
    fn begin(&mut self, ctx: &mut RoundCtx) -> Result<Self::Round>;
    /// Slot `slot` in every environment: chooses the teams, begins the slots, plays them to
    /// their end, and learns what the learner learns per slot.
    fn slot(&mut self, round: &mut Self::Round, ctx: &mut RoundCtx, slot: usize) -> Result<()>;
    /// After the last slot: what the learner learns per round; returns every update's
    /// statistics.
    fn end(&mut self, round: Self::Round, ctx: &mut RoundCtx) -> Result<LevelUpdates>;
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
    /// The multiplier λ on the AUVs' breach terms (`train.covert_dual_lr`; 1 while it is off).
    pub covert_multiplier: f64,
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
            covert_multiplier: 1.0,
        })
    }

    /// Whether the configured number of episodes is done.
    pub fn finished(&self) -> bool {
        self.episodes_done >= self.cfg.episodes
    }

    /// Plays the next round with `steps`: resets its environments, runs its slots, and returns
    /// one statistics row per episode, in episode order. The pool's other threads are kept
    /// awake for the round ([`with_hot_workers`]).
    pub fn play_round<S: RoundSteps + Send>(&mut self, steps: &mut S) -> Result<Vec<EpisodeStats>> {
        let Round {
            envs: k,
            first,
            mut rng,
        } = self.begin_round();
        let slots = self.scenario.episode.slots_per_episode;
        let mut ctx = RoundCtx {
            envs: &mut self.envs[..k],
            cfg: &self.cfg,
            rng: &mut rng,
            first,
            lr_scale: self.cfg.lr_scale(first),
        };
        let mut acc = vec![EpisodeAccumulator::default(); k];
        let updates = with_hot_workers(|| {
            let mut round = steps.begin(&mut ctx)?;
            for slot in 0..slots {
                steps.slot(&mut round, &mut ctx, slot)?;
                for (a, env) in acc.iter_mut().zip(ctx.envs.iter()) {
                    if let Some(o) = env.slot_outcome() {
                        a.add(o);
                    }
                }
            }
            steps.end(round, &mut ctx)
        })?;
        self.episodes_done += k;
        let rows = episode_rows(&acc, first, &updates.low, &updates.high);
        self.covert_multiplier = self.next_covert_multiplier(&rows);
        Ok(rows)
    }

    /// The multiplier λ on the breach terms while covertness is a constraint
    /// (`train.covert_dual_lr` > 0); `None` while it is off.
    pub fn active_covert_multiplier(&self) -> Option<f64> {
        (self.cfg.covert_dual_lr > 0.0).then_some(self.covert_multiplier)
    }

    /// λ after a round whose episodes are `rows`: one step of dual ascent towards
    /// `train.covert_target` (see `TrainConfig::covert_dual_lr`), never below 0; unchanged
    /// while the multiplier is off.
    fn next_covert_multiplier(&self, rows: &[EpisodeStats]) -> f64 {
        let lr = self.cfg.covert_dual_lr;
        if lr == 0.0 || rows.is_empty() {
            return self.covert_multiplier;
        }
        let share = rows.iter().map(|r| r.covertness).sum::<f64>() / rows.len() as f64;
        (self.covert_multiplier + lr * (self.cfg.covert_target - share)).max(0.0)
    }

    /// Starts the next round: resets the environments it uses to their episodes' seeds and,
    /// with the covertness multiplier on, sets their breach terms to λ times the scenario's.
    fn begin_round(&mut self) -> Round {
        let (cfg, done) = (&self.cfg, self.episodes_done);
        let k = cfg.num_envs.min(cfg.episodes - done);
        let round = (done / cfg.num_envs) as u64;
        let w = &self.scenario.reward;
        let lambda = self.covert_multiplier;
        for (i, env) in self.envs.iter_mut().take(k).enumerate() {
            let episode = (done + i) as u64;
            env.reset(derive(cfg.seed, Stream::TrainEpisode, episode));
            if cfg.covert_dual_lr > 0.0 {
                env.set_breach_penalties(lambda * w.breach_penalty, lambda * w.excess_penalty);
            }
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
fn episode_rows(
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
