//! The MADDPG trainer: K environments in lockstep, every slot each AUV decides whether to join,
//! every slice the joined AUVs act; transitions go to two replay buffers (slots and slices) and
//! both learners take a few gradient steps after each slot.

use rand_chacha::ChaCha8Rng;
use uwsim::{Env, Scenario, StepResult};

use crate::config::TrainConfig;
use crate::error::Result;
use crate::lockstep::{Lockstep, Round, episode_rows};
use crate::slices::{SlicePolicy, run_slices};
use crate::stats::UpdateStats;
use crate::stats::{EpisodeAccumulator, EpisodeStats};

use super::Maddpg;
use super::replay::{Batch, ReplayBuffer, Transition};

/// A slot transition waiting for the next slot's views.
struct PendingSlot {
    views: Vec<f32>,
    taken: Vec<f32>,
    reward: f32,
}

/// The MADDPG trainer: networks, replay buffers, environments and progress.
pub struct MaddpgTrainer {
    /// The networks being trained.
    pub agent: Maddpg,
    /// Slot-level (participation) transitions.
    pub slot_replay: ReplayBuffer,
    /// Slice-level (power and thrust) transitions.
    pub slice_replay: ReplayBuffer,
    /// Scenario, settings, environments and progress.
    pub run: Lockstep,
}

impl MaddpgTrainer {
    /// A trainer at episode 0 (validates both configs).
    pub fn new(scenario: Scenario, cfg: TrainConfig) -> Result<Self> {
        let run = Lockstep::new(scenario, cfg)?;
        let agent = Maddpg::new(&run.scenario, &run.cfg);
        let m = &run.cfg.maddpg;
        Ok(Self {
            slot_replay: ReplayBuffer::new(agent.slot.shape().transition, m.buffer_slots),
            slice_replay: ReplayBuffer::new(agent.slice.shape().transition, m.buffer_slices),
            agent,
            run,
        })
    }

    /// A trainer that continues from `agent` and its buffers after `episodes_done` episodes.
    pub fn resume(
        scenario: Scenario,
        cfg: TrainConfig,
        agent: Maddpg,
        buffers: (ReplayBuffer, ReplayBuffer),
        episodes_done: usize,
    ) -> Result<Self> {
        let mut t = Self::new(scenario, cfg)?;
        t.agent = agent;
        (t.slot_replay, t.slice_replay) = buffers;
        t.run.episodes_done = episodes_done;
        Ok(t)
    }

    /// Runs one round: up to K episodes in lockstep with their updates. Returns one statistics
    /// row per episode, in episode order.
    pub fn train_round(&mut self) -> Result<Vec<EpisodeStats>> {
        let Round {
            envs: k_envs,
            first,
            mut rng,
        } = self.run.begin_round();
        let noise = self.run.cfg.maddpg.noise_std(first);
        let mut acc = vec![EpisodeAccumulator::default(); k_envs];
        let mut pending: Vec<Option<PendingSlot>> = (0..k_envs).map(|_| None).collect();
        let (mut slot_stats, mut slice_stats) = (Vec::new(), Vec::new());
        let mut batch = Batch::default();
        for _ in 0..self.run.scenario.episode.slots_per_episode {
            let views = self.slot_views(k_envs);
            self.close_slots(&mut pending, &views, false);
            let slot_noise = noise * self.run.cfg.maddpg.slot_noise_scale;
            let teams = self
                .agent
                .teams(&views, k_envs, Some((slot_noise, &mut rng)))?;
            for (k, (team, _)) in teams.iter().enumerate() {
                self.run.envs[k].begin_slot(team)?;
            }
            self.run_slot(k_envs, noise, &mut rng)?;
            let width = self.agent.num_auvs() * self.agent.slot_obs_dim();
            for (k, (_, taken)) in teams.into_iter().enumerate() {
                if let Some(o) = self.run.envs[k].slot_outcome() {
                    acc[k].add(o);
                    pending[k] = Some(PendingSlot {
                        views: views[k * width..(k + 1) * width].to_vec(),
                        taken,
                        reward: o.high_reward as f32,
                    });
                }
            }
            self.update(
                &mut rng,
                &mut batch,
                first,
                &mut slot_stats,
                &mut slice_stats,
            )?;
        }
        let views = self.slot_views(k_envs);
        self.close_slots(&mut pending, &views, true);
        self.run.episodes_done += k_envs;
        for s in slice_stats.iter_mut().chain(&mut slot_stats) {
            s.noise_std = Some(noise);
        }
        Ok(episode_rows(&acc, first, &slice_stats, &slot_stats))
    }

    /// The slot views of the first `k_envs` environments, concatenated.
    fn slot_views(&self, k_envs: usize) -> Vec<f32> {
        self.run
            .envs
            .iter()
            .take(k_envs)
            .flat_map(|e| self.agent.slot_views(e))
            .collect()
    }

    /// Stores each environment's pending slot transition with `next_views` as its next state.
    fn close_slots(&mut self, pending: &mut [Option<PendingSlot>], next_views: &[f32], last: bool) {
        let n = self.agent.num_auvs();
        let width = n * self.agent.slot_obs_dim();
        for (k, p) in pending.iter_mut().enumerate() {
            if let Some(p) = p.take() {
                self.slot_replay.push(&Transition {
                    obs: &p.views,
                    actions: &p.taken,
                    rewards: &vec![p.reward; n],
                    next_obs: &next_views[k * width..(k + 1) * width],
                    mask: &vec![1.0; n],
                    terminal: last,
                });
            }
        }
    }

    /// Gradient steps of both learners once their buffers hold enough transitions.
    fn update(
        &mut self,
        rng: &mut ChaCha8Rng,
        batch: &mut Batch,
        episode: usize,
        slot_stats: &mut Vec<UpdateStats>,
        slice_stats: &mut Vec<UpdateStats>,
    ) -> Result<()> {
        let m = &self
            .run
            .cfg
            .maddpg
            .with_lr_scale(self.run.cfg.lr_scale(episode));
        if self.slice_replay.len() >= m.warmup_slices.max(m.batch) {
            for _ in 0..m.updates_per_slot {
                self.slice_replay.sample(m.batch, rng, batch);
                slice_stats.push(self.agent.slice.update(batch, m, episode)?);
            }
        }
        if self.slot_replay.len() >= m.slot_batch {
            for _ in 0..m.slot_updates_per_slot {
                self.slot_replay.sample(m.slot_batch, rng, batch);
                slot_stats.push(self.agent.slot.update(batch, m, episode)?);
            }
        }
        Ok(())
    }

    /// Runs the slices of one slot in every environment until all slots ended, storing every
    /// environment's joint transition of each slice.
    fn run_slot(&mut self, k_envs: usize, noise: f64, rng: &mut ChaCha8Rng) -> Result<()> {
        // The teams are fixed for the slot.
        let selected: Vec<bool> = self.run.envs[..k_envs]
            .iter()
            .flat_map(|e| e.selection().iter().copied())
            .collect();
        let mask: Vec<f32> = selected
            .iter()
            .map(|&s| if s { 1.0 } else { 0.0 })
            .collect();
        let mut policy = SliceLevel {
            agent: &self.agent,
            replay: &mut self.slice_replay,
            selected,
            mask,
            rewards: vec![0.0f32; self.agent.num_auvs()],
            noise,
            rng,
            raw: Vec::new(),
        };
        run_slices(
            &mut self.run.envs,
            k_envs,
            &self.agent.actuator,
            &mut policy,
        )?;
        Ok(())
    }
}

/// MADDPG's slice level in the shared slice loop: one batched noisy call per slice, then each
/// environment's joint transition into the slice replay buffer.
struct SliceLevel<'a> {
    agent: &'a Maddpg,
    replay: &'a mut ReplayBuffer,
    selected: Vec<bool>,
    mask: Vec<f32>,
    rewards: Vec<f32>,
    noise: f64,
    rng: &'a mut ChaCha8Rng,
    raw: Vec<f32>,
}

impl SlicePolicy for SliceLevel<'_> {
    fn act(&mut self, obs: &[f32], envs: usize) -> Result<&[f32]> {
        self.raw = self.agent.motions(
            obs,
            &self.selected,
            envs,
            Some((self.noise, &mut *self.rng)),
        )?;
        Ok(&self.raw)
    }

    fn record(&mut self, k: usize, obs: &[f32], raw: &[f32], env: &Env, step: &StepResult) {
        let n = self.rewards.len();
        for (r, &x) in self.rewards.iter_mut().zip(env.rewards()) {
            *r = x as f32;
        }
        self.replay.push(&Transition {
            obs,
            actions: raw,
            rewards: &self.rewards,
            next_obs: env.low_observations(),
            mask: &self.mask[k * n..(k + 1) * n],
            terminal: step.terminated,
        });
    }
}
