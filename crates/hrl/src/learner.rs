//! What a training command drives, whichever learner it trains: rounds of episodes, progress,
//! and checkpoints that a later run resumes from exactly.

use std::path::Path;

use uwsim::Scenario;

use crate::checkpoint::{self, Meta, Opened};
use crate::config::{Algo, TrainConfig};
use crate::error::Result;
use crate::evaluate::{HmappoMethod, MaddpgMethod, evaluate_parallel};
use crate::hmappo::Trainer;
use crate::lockstep::Lockstep;
use crate::maddpg::trainer::MaddpgTrainer;
use crate::stats::EpisodeStats;

/// A learner in training.
pub trait Learner {
    /// Runs one round of episodes with its updates; one statistics row per episode, in order.
    fn train_round(&mut self) -> Result<Vec<EpisodeStats>>;
    /// The run's scenario, settings, environments and progress.
    fn run(&self) -> &Lockstep;
    /// The same, to restore a checkpoint's progress.
    fn run_mut(&mut self) -> &mut Lockstep;
    /// Writes a checkpoint of everything needed to continue exactly to `dir`, atomically.
    fn save_checkpoint(&self, dir: &Path) -> Result<()>;
    /// Plays the current policy, greedy (no exploration), on `episodes` evaluation episodes
    /// seeded from `seed`, shared out over the current thread pool (the same bits for any
    /// number of threads); the learner is left untouched.
    fn evaluate_greedy(
        &self,
        scenario: &Scenario,
        episodes: usize,
        seed: u64,
    ) -> Result<Vec<EpisodeStats>>;

    /// Episodes finished so far.
    fn episodes_done(&self) -> usize {
        self.run().episodes_done
    }
    /// Whether the configured number of episodes is done.
    fn finished(&self) -> bool {
        self.run().finished()
    }
    /// The metadata a checkpoint written now carries.
    fn meta(&self) -> Meta {
        let r = self.run();
        Meta {
            covert_multiplier: r.active_covert_multiplier(),
            ..checkpoint::meta_for(&r.scenario, &r.cfg, r.episodes_done)
        }
    }
}

impl Learner for Trainer {
    fn train_round(&mut self) -> Result<Vec<EpisodeStats>> {
        Trainer::train_round(self)
    }
    fn run(&self) -> &Lockstep {
        &self.run
    }
    fn run_mut(&mut self) -> &mut Lockstep {
        &mut self.run
    }
    fn save_checkpoint(&self, dir: &Path) -> Result<()> {
        checkpoint::hmappo::save(dir, &self.agent, &self.meta())
    }
    fn evaluate_greedy(
        &self,
        s: &Scenario,
        episodes: usize,
        seed: u64,
    ) -> Result<Vec<EpisodeStats>> {
        evaluate_parallel(s, || HmappoMethod::new(&self.agent), episodes, seed)
    }
}

impl Learner for MaddpgTrainer {
    fn train_round(&mut self) -> Result<Vec<EpisodeStats>> {
        MaddpgTrainer::train_round(self)
    }
    fn run(&self) -> &Lockstep {
        &self.run
    }
    fn run_mut(&mut self) -> &mut Lockstep {
        &mut self.run
    }
    fn save_checkpoint(&self, dir: &Path) -> Result<()> {
        let buffers = (&self.slot_replay, &self.slice_replay);
        checkpoint::maddpg::save(dir, &self.agent, buffers, &self.meta())
    }
    fn evaluate_greedy(
        &self,
        s: &Scenario,
        episodes: usize,
        seed: u64,
    ) -> Result<Vec<EpisodeStats>> {
        evaluate_parallel(s, || MaddpgMethod(&self.agent), episodes, seed)
    }
}

/// A fresh learner of the kind `cfg.algo` names, at episode 0.
pub fn new_learner(scenario: &Scenario, cfg: &TrainConfig) -> Result<Box<dyn Learner>> {
    Ok(match cfg.algo {
        Algo::Hmappo => Box::new(Trainer::new(scenario.clone(), cfg.clone())?),
        Algo::Maddpg => Box::new(MaddpgTrainer::new(scenario.clone(), cfg.clone())?),
    })
}

/// The learner saved in the checkpoint `dir` (or its verified `.old` twin), ready to continue;
/// fails when no verified checkpoint is there or it does not fit `scenario` and `cfg`.
pub fn resume_learner(
    dir: &Path,
    scenario: &Scenario,
    cfg: &TrainConfig,
) -> Result<(Box<dyn Learner>, Opened)> {
    let (s, c) = (scenario.clone(), cfg.clone());
    let (mut learner, opened): (Box<dyn Learner>, Opened) = match cfg.algo {
        Algo::Hmappo => {
            let (agent, opened) = checkpoint::hmappo::load(dir, scenario, cfg)?;
            let done = opened.meta.episodes_done;
            (Box::new(Trainer::resume(s, c, agent, done)?), opened)
        }
        Algo::Maddpg => {
            let (agent, buffers, opened) =
                checkpoint::maddpg::load_for_training(dir, scenario, cfg)?;
            let done = opened.meta.episodes_done;
            let t = MaddpgTrainer::resume(s, c, agent, buffers, done)?;
            (Box::new(t), opened)
        }
    };
    if let Some(lambda) = opened.meta.covert_multiplier {
        learner.run_mut().covert_multiplier = lambda;
    }
    Ok((learner, opened))
}
