//! The best policy of a run (`train.keep_best`): beside `checkpoint/`, the last state that
//! `--resume` continues, a run keeps `best/`, the checkpoint written at the evaluation point of
//! highest η on the run's evaluation episodes (`evals.csv`) among those whose covert share
//! reaches `train.best_covert_floor`. It is model selection on held-out
//! episodes: those episodes are seeded apart from the training episodes and from those of
//! `hmappo eval`, so a report on `best/` is not a report on the episodes that chose it.
//!
//! A run folder's policy ([`policy_checkpoint`]) is `best/` when the run kept one, else
//! `checkpoint/`. A resumed run finds the best η so far in the rows of `evals.csv` it kept: the
//! same seed plays the same rounds, so a point whose row a resume dropped comes back with the
//! same η and rewrites `best/` with the same networks.

use std::path::{Path, PathBuf};

use anyhow::Result;
use hrl::checkpoint;
use hrl::config::TrainConfig;
use hrl::learner::Learner;

use crate::eval_curve;

/// The folder of a run's best policy.
pub const DIR: &str = "best";

/// The checkpoint a run folder's policy is in: `run/best` when the run kept one
/// (`train.keep_best`), else `run/checkpoint`.
pub fn policy_checkpoint(run: &Path) -> PathBuf {
    let best = run.join(DIR);
    if checkpoint::exists(&best) {
        best
    } else {
        run.join("checkpoint")
    }
}

/// Removes the best policy an earlier run left in the run folder `out`, as a fresh run starts
/// (with `keep_best` or not: a stale `best/` would be taken for the new run's policy).
pub fn clear(out: &Path) -> Result<()> {
    Ok(checkpoint::remove(&out.join(DIR))?)
}

/// The best evaluation so far of a run that keeps its best policy.
pub struct BestPolicy {
    dir: PathBuf,
    /// The covert share an evaluation must reach to count (`train.best_covert_floor`).
    floor: f64,
    /// The highest mean η of the evaluations so far at or above the floor, 1/s (−∞ before
    /// the first).
    best_eta: f64,
    /// The episode count of that evaluation (0 before the first).
    episode: usize,
}

impl BestPolicy {
    /// The keeper of the run in `out`, or `None` when `keep_best` is off. A resumed run
    /// (`resumed`) reads its best so far from `evals.csv`, which the caller has cut back to the
    /// checkpoint's episode; a fresh one starts with none (see [`clear`]).
    pub fn open(out: &Path, train: &TrainConfig, resumed: bool) -> Result<Option<Self>> {
        if !train.keep_best {
            return Ok(None);
        }
        let mut keeper = Self {
            dir: out.join(DIR),
            floor: train.best_covert_floor,
            best_eta: f64::NEG_INFINITY,
            episode: 0,
        };
        if resumed {
            for p in eval_curve::read(&out.join(eval_curve::FILE))? {
                keeper.improves(p.efficiency.mean, p.covertness, p.episode as usize);
            }
        }
        Ok(Some(keeper))
    }

    /// Records an evaluation of mean η `eta` (1/s) and covert share `covert` at `episode`;
    /// true when it reaches the floor and beats every earlier one that did (a tie keeps the
    /// earlier).
    fn improves(&mut self, eta: f64, covert: f64, episode: usize) -> bool {
        if covert >= self.floor && eta > self.best_eta {
            self.best_eta = eta;
            self.episode = episode;
            true
        } else {
            false
        }
    }

    /// Takes the evaluation `learner` just had (mean η `eta`, 1/s, and covert share
    /// `covert`): writes its checkpoint to `best/` when it is the best so far.
    pub fn offer(&mut self, (eta, covert): (f64, f64), learner: &dyn Learner) -> Result<()> {
        if self.improves(eta, covert, learner.episodes_done()) {
            learner.save_checkpoint(&self.dir)?;
        }
        Ok(())
    }

    /// The best mean η so far (1/s) and its episode count, `None` while no evaluation reached
    /// the floor.
    pub fn best(&self) -> Option<(f64, usize)> {
        self.best_eta
            .is_finite()
            .then_some((self.best_eta, self.episode))
    }

    /// The covert share an evaluation must reach to count.
    pub fn floor(&self) -> f64 {
        self.floor
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // The first of equal evaluations at or above the covert floor stays the best; one below
    // the floor never is, however high its η, nor is NaN.
    #[test]
    fn the_best_is_the_first_highest_above_the_floor() {
        let mut b = BestPolicy {
            dir: PathBuf::from("unused"),
            floor: 0.99,
            best_eta: f64::NEG_INFINITY,
            episode: 0,
        };
        assert!(!b.improves(5e-3, 0.98, 10));
        assert_eq!(b.best(), None);
        assert!(!b.improves(f64::NAN, 1.0, 50));
        assert!(b.improves(1e-3, 0.99, 100));
        assert!(!b.improves(1e-3, 1.0, 200));
        assert!(b.improves(2e-3, 0.995, 300));
        assert!(!b.improves(1.5e-3, 1.0, 400));
        assert!(!b.improves(3e-3, 0.989, 500));
        assert_eq!(b.best(), Some((2e-3, 300)));
    }

    // A run folder's policy is its best when it kept one, its last checkpoint otherwise.
    #[test]
    fn a_run_folders_policy_is_its_best_when_kept() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(policy_checkpoint(dir.path()), dir.path().join("checkpoint"));
        std::fs::create_dir(dir.path().join(DIR)).unwrap();
        assert_eq!(policy_checkpoint(dir.path()), dir.path().join(DIR));
    }
}
