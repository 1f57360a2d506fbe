//! The checkpoint writes that `hmappo bench` times: both learners at the default (paper)
//! sizes, MADDPG's replay buffers full, so that a save writes what a long run writes.

use std::path::Path;

use uwsim::Scenario;

use super::checksum::{self, Checksums};
use super::{hmappo, maddpg, meta_for};
use crate::config::{Algo, TrainConfig};
use crate::error::Result;
use crate::hmappo::Hmappo;
use crate::maddpg::Maddpg;
use crate::maddpg::replay::{ReplayBuffer, Transition, TransitionShape};

/// Both learners and MADDPG's full buffers, ready to be saved again and again.
pub struct CheckpointWorkload {
    scenario: Scenario,
    cfg: TrainConfig,
    hmappo: Hmappo,
    maddpg: Maddpg,
    replay: (ReplayBuffer, ReplayBuffer),
}

/// A buffer of `capacity` transitions of `shape`, every one stored (values varied by row).
fn full_buffer(shape: TransitionShape, capacity: usize) -> ReplayBuffer {
    let n = shape.agents;
    let mut buf = ReplayBuffer::new(shape, capacity);
    for row in 0..capacity {
        let x = row as f32 * 1e-3;
        let obs = vec![x; n * shape.obs_dim];
        let actions = vec![-x; n * shape.action_dim];
        let per_agent = vec![x; n];
        buf.push(&Transition {
            obs: &obs,
            actions: &actions,
            rewards: &per_agent,
            next_obs: &obs,
            mask: &per_agent,
            terminal: row % 2 == 0,
        });
    }
    buf
}

impl CheckpointWorkload {
    /// The default scenario and training settings (those of `configs/paper.toml`); an error if
    /// the networks' parameters cannot be read.
    pub fn new() -> Result<Self> {
        let scenario = Scenario::default();
        let cfg = TrainConfig::default();
        let maddpg = Maddpg::new(&scenario, &cfg);
        let replay = (
            full_buffer(maddpg.slot.shape().transition, cfg.maddpg.buffer_slots),
            full_buffer(maddpg.slice.shape().transition, cfg.maddpg.buffer_slices),
        );
        Ok(Self {
            hmappo: Hmappo::new(&scenario, &cfg)?,
            maddpg,
            replay,
            scenario,
            cfg,
        })
    }

    /// Writes `algo`'s checkpoint to `dir` as training does (atomically, with checksums).
    pub fn save(&self, algo: Algo, dir: &Path) -> Result<()> {
        let mut cfg = self.cfg.clone();
        cfg.algo = algo;
        let meta = meta_for(&self.scenario, &cfg, 0);
        match algo {
            Algo::Hmappo => hmappo::save(dir, &self.hmappo, &meta),
            Algo::Maddpg => {
                maddpg::save(dir, &self.maddpg, (&self.replay.0, &self.replay.1), &meta)
            }
        }
    }
}

impl CheckpointWorkload {
    /// What the checksums cost in a save of `algo` whose files are in `dir`: hashing the replay
    /// buffers' bytes, which the save hashes as it writes them, and reading back and hashing
    /// every other file. Returns the number of files hashed.
    pub fn checksum_work(&self, algo: Algo, dir: &Path, buffer_bytes: &[Vec<u8>]) -> Result<usize> {
        let mut known = Checksums::new();
        if algo == Algo::Maddpg {
            for (level, bytes) in ["slot", "slice"].iter().zip(buffer_bytes) {
                known.insert(maddpg::replay_file(level), checksum::hash_hex(bytes));
            }
        }
        Ok(checksum::digest_files(dir, &known)?.len())
    }

    /// The bytes of MADDPG's two replay buffers (slot, slice), as a save writes them.
    pub fn buffer_bytes(&self) -> Vec<Vec<u8>> {
        vec![self.replay.0.to_bytes(), self.replay.1.to_bytes()]
    }
}
