//! The MADDPG trainer: K environments in lockstep, every slot each AUV decides whether to join,
//! every slice the joined AUVs act; transitions go to two replay buffers (slots and slices) and
//! both learners take a few gradient steps after each slot.

use rand_chacha::ChaCha8Rng;
use uwsim::{Env, Scenario, StepResult};

use crate::config::TrainConfig;
use crate::error::Result;
use crate::lockstep::{LevelUpdates, Lockstep, RoundCtx, RoundSteps};
use crate::slices::{SlicePolicy, run_slices};
use crate::stats::EpisodeStats;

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
        let mut steps = MaddpgSteps {
            agent: &mut self.agent,
            slot_replay: &mut self.slot_replay,
            slice_replay: &mut self.slice_replay,
        };
        self.run.play_round(&mut steps)
    }
}

/// MADDPG's steps in a round: the networks and both replay buffers, borrowed from the trainer.
struct MaddpgSteps<'a> {
    agent: &'a mut Maddpg,
    slot_replay: &'a mut ReplayBuffer,
    slice_replay: &'a mut ReplayBuffer,
}

/// What MADDPG keeps during a round.
struct MaddpgRound {
    /// The exploration noise of the round's slice outputs.
    noise: f64,
    /// Each environment's last slot, waiting for the next slot's views as its next state.
    pending: Vec<Option<PendingSlot>>,
    /// A reused minibatch.
    batch: Batch,
    updates: LevelUpdates,
}

impl RoundSteps for MaddpgSteps<'_> {
    type Round = MaddpgRound;

    fn begin(&mut self, ctx: &mut RoundCtx) -> Result<MaddpgRound> {
        Ok(MaddpgRound {
            noise: ctx.cfg.maddpg.noise_std(ctx.first),
            pending: (0..ctx.envs.len()).map(|_| None).collect(),
            batch: Batch::default(),
            updates: LevelUpdates::default(),
        })
    }

    fn slot(&mut self, round: &mut MaddpgRound, ctx: &mut RoundCtx, _slot: usize) -> Result<()> {
        let k_envs = ctx.envs.len();
        let views = self.slot_views(ctx.envs);
        self.close_slots(&mut round.pending, &views, false);
        // In the warm-up (`train.high_warmup_episodes`) the heuristic sends the teams and the
        // slot learner stores nothing, so it does not learn; the AUVs learn to fly those teams.
        let warmup = ctx.first < ctx.cfg.high_warmup_episodes;
        let teams = if warmup {
            let heuristic = |e: &Env| (uwsim::heuristic::heuristic_selection(e), Vec::new());
            ctx.envs.iter().map(heuristic).collect()
        } else {
            let slot_noise = round.noise * ctx.cfg.maddpg.slot_noise_scale;
            self.agent
                .teams(&views, k_envs, Some((slot_noise, &mut *ctx.rng)))?
        };
        for (k, (team, _)) in teams.iter().enumerate() {
            ctx.envs[k].begin_slot(team)?;
        }
        self.run_slot(ctx, round.noise)?;
        let width = self.agent.num_auvs() * self.agent.slot_obs_dim();
        let learned = teams.into_iter().enumerate().filter(|_| !warmup);
        for (k, (_, taken)) in learned {
            if let Some(o) = ctx.envs[k].slot_outcome() {
                round.pending[k] = Some(PendingSlot {
                    views: views[k * width..(k + 1) * width].to_vec(),
                    taken,
                    reward: o.high_reward as f32,
                });
            }
        }
        self.update(ctx, &mut round.batch, &mut round.updates)
    }

    fn end(&mut self, mut round: MaddpgRound, ctx: &mut RoundCtx) -> Result<LevelUpdates> {
        let views = self.slot_views(ctx.envs);
        self.close_slots(&mut round.pending, &views, true);
        let u = &mut round.updates;
        for s in u.low.iter_mut().chain(&mut u.high) {
            s.noise_std = Some(round.noise);
        }
        Ok(round.updates)
    }
}

impl MaddpgSteps<'_> {
    /// The slot views of `envs`, concatenated.
    fn slot_views(&self, envs: &[Env]) -> Vec<f32> {
        envs.iter().flat_map(|e| self.agent.slot_views(e)).collect()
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

    /// Gradient steps of both learners once their buffers hold enough transitions: the slice
    /// learner's statistics go to `updates.low`, the slot learner's to `updates.high`.
    fn update(
        &mut self,
        ctx: &mut RoundCtx,
        batch: &mut Batch,
        updates: &mut LevelUpdates,
    ) -> Result<()> {
        let m = &ctx.maddpg();
        let episode = ctx.first;
        if self.slice_replay.len() >= m.warmup_slices.max(m.batch) {
            for _ in 0..m.updates_per_slot {
                self.slice_replay.sample(m.batch, ctx.rng, batch);
                updates
                    .low
                    .push(self.agent.slice.update(batch, m, episode)?);
            }
        }
        if self.slot_replay.len() >= m.slot_batch {
            for _ in 0..m.slot_updates_per_slot {
                self.slot_replay.sample(m.slot_batch, ctx.rng, batch);
                updates
                    .high
                    .push(self.agent.slot.update(batch, m, episode)?);
            }
        }
        Ok(())
    }

    /// Runs the slices of one slot in every environment until all slots ended, storing every
    /// environment's joint transition of each slice.
    fn run_slot(&mut self, ctx: &mut RoundCtx, noise: f64) -> Result<()> {
        // The teams are fixed for the slot.
        let selected: Vec<bool> = ctx
            .envs
            .iter()
            .flat_map(|e| e.selection().iter().copied())
            .collect();
        let mask: Vec<f32> = selected
            .iter()
            .map(|&s| if s { 1.0 } else { 0.0 })
            .collect();
        let mut policy = SliceLevel {
            agent: &*self.agent,
            replay: &mut *self.slice_replay,
            selected,
            mask,
            rewards: vec![0.0f32; self.agent.num_auvs()],
            noise,
            rng: &mut *ctx.rng,
            raw: Vec::new(),
        };
        run_slices(ctx.envs, &self.agent.actuator, &mut policy)?;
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
    fn act(&mut self, obs: &[f32], envs: usize, _live: &[bool]) -> Result<&[f32]> {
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
