//! H-MAPPO's steps in a round (Algorithm 1), which [`Lockstep::play_round`] drives: in each slot
//! the central AUV selects a team in every environment (one batched call), the selected AUVs of
//! all environments act every slice (one batched call), and the AUVs' MAPPO trains on the slot's
//! slices; after the last slot the central AUV's PPO trains on the round's slots.
//!
//! [`Lockstep::play_round`]: crate::lockstep::Lockstep::play_round

use rand_chacha::ChaCha8Rng;
use uwsim::{Env, StepResult, TaskPhase, high_obs_dim};

use super::Hmappo;
use crate::buffer::{Row, TrajectoryBuffer, Widths};
use crate::error::Result;
use crate::lockstep::{LevelUpdates, RoundCtx, RoundSteps};
use crate::mappo::{ActOutput, Mappo};
use crate::slices::{SlicePolicy, run_slices};

/// What H-MAPPO keeps during a round.
pub struct HmappoRound {
    /// The central AUV's slots: one trajectory per environment.
    high: TrajectoryBuffer,
    /// The AUVs' slices of the current slot: one trajectory per environment and AUV.
    low: TrajectoryBuffer,
    /// The AUVs' update statistics, one per slot.
    low_updates: Vec<crate::stats::UpdateStats>,
}

impl RoundSteps for Hmappo {
    type Round = HmappoRound;

    fn begin(&mut self, ctx: &mut RoundCtx) -> Result<HmappoRound> {
        let (k, n) = (ctx.envs.len(), self.num_auvs());
        let widths = Widths {
            actor: self.selector_obs_dim(),
            critic: high_obs_dim(n),
            action: n,
        };
        Ok(HmappoRound {
            high: TrajectoryBuffer::new(k, widths),
            low: self.low.buffer(k),
            low_updates: Vec::new(),
        })
    }

    fn slot(&mut self, round: &mut HmappoRound, ctx: &mut RoundCtx, _slot: usize) -> Result<()> {
        self.select_teams(ctx, &mut round.high)?;
        self.run_slot(ctx, &mut round.low)?;
        for (k, env) in ctx.envs.iter().enumerate() {
            if let Some(o) = env.slot_outcome() {
                round.high.reward(k, o.high_reward);
            }
        }
        let low_cfg = ctx.low();
        let stats = self
            .low
            .ac
            .train(&round.low.samples, &low_cfg, ctx.rng, ctx.first)?;
        round.low_updates.push(stats);
        round.low.clear();
        Ok(())
    }

    fn end(&mut self, mut round: HmappoRound, ctx: &mut RoundCtx) -> Result<LevelUpdates> {
        for k in 0..ctx.envs.len() {
            round
                .high
                .finish(k, true, 0.0, ctx.cfg.gamma, ctx.cfg.gae_lambda);
        }
        let high_cfg = ctx.high();
        let high = self
            .high
            .train(&round.high.samples, &high_cfg, ctx.rng, ctx.first)?;
        Ok(LevelUpdates {
            low: round.low_updates,
            high: vec![high],
        })
    }
}

impl Hmappo {
    /// The central AUV picks a team in every environment, records its choice into `high`, and
    /// the slots begin. In the warm-up (`train.high_warmup_episodes`) every environment gets the
    /// heuristic's team instead and `high` stays empty, so the central AUV does not learn.
    fn select_teams(&self, ctx: &mut RoundCtx, high: &mut TrajectoryBuffer) -> Result<()> {
        if ctx.first < ctx.cfg.high_warmup_episodes {
            for env in ctx.envs.iter_mut() {
                let team = uwsim::heuristic::heuristic_selection(env);
                env.begin_slot(&team)?;
            }
            return Ok(());
        }
        let k_envs = ctx.envs.len();
        let obs: Vec<f32> = ctx
            .envs
            .iter()
            .flat_map(|e| e.high_observation().iter().copied())
            .collect();
        let actor_obs = self.selector_obs(ctx.envs.iter());
        let (ad, cd) = (actor_obs.len() / k_envs, obs.len() / k_envs);
        let picks = self.select(&actor_obs, k_envs, ctx.rng, false)?;
        let values = self.high.values(&obs, k_envs)?;
        for (k, (bits, lp)) in picks.iter().enumerate() {
            let action: Vec<f32> = bits.iter().map(|&b| if b { 1.0 } else { 0.0 }).collect();
            high.record(
                k,
                Row {
                    actor_obs: &actor_obs[k * ad..(k + 1) * ad],
                    critic_obs: &obs[k * cd..(k + 1) * cd],
                    critic_one_hot: None,
                    action: &action,
                    log_prob: lp.iter().sum::<f64>(),
                    value: values[k],
                },
            );
            let team = self.selector.team(&ctx.envs[k], bits);
            ctx.envs[k].begin_slot(&team)?;
        }
        Ok(())
    }

    /// Runs the slices of one slot in every environment until all slots ended, recording the
    /// selected AUVs' transitions into `buf` and closing their trajectories.
    fn run_slot(&mut self, ctx: &mut RoundCtx, buf: &mut TrajectoryBuffer) -> Result<()> {
        let n = self.num_auvs();
        let mut policy = LowLevel {
            low: &mut self.low,
            buf: &mut *buf,
            rng: &mut *ctx.rng,
            out: ActOutput::default(),
            ended: ctx.cfg.end_at_delivery.then(|| EndedTrajectories {
                gamma: ctx.cfg.gamma,
                discount: vec![None; ctx.envs.len() * n],
            }),
            greedy_envs: ctx.cfg.greedy_flight_envs.min(ctx.envs.len()),
        };
        let ends = run_slices(ctx.envs, &self.actuator, &mut policy)?;
        let ended = policy.ended;
        let bootstrap = self.low.values(&ends.final_obs, ctx.envs.len())?;
        for (k, &terminated) in ends.terminated.iter().enumerate() {
            for a in 0..n {
                let key = k * n + a;
                if buf.is_open(key) {
                    // An AUV whose trajectory ended at its delivery has nothing to bootstrap.
                    let terminated = terminated || ended.as_ref().is_some_and(|e| e.has_ended(key));
                    let v = if terminated { 0.0 } else { bootstrap[key] };
                    buf.finish(key, terminated, v, ctx.cfg.gamma, ctx.cfg.gae_lambda);
                }
            }
        }
        Ok(())
    }
}

/// The AUVs' MAPPO in the shared slice loop: one batched sample per slice, then each selected
/// AUV's transition and reward into its trajectory.
struct LowLevel<'a> {
    low: &'a mut Mappo,
    buf: &'a mut TrajectoryBuffer,
    rng: &'a mut ChaCha8Rng,
    out: ActOutput,
    /// With `train.end_at_delivery`: which trajectories ended at their AUV's delivery.
    ended: Option<EndedTrajectories>,
    /// `train.greedy_flight_envs`: the first this many environments fly the mean action and
    /// record nothing.
    greedy_envs: usize,
}

/// The trajectories of a slot that ended when their AUV delivered (`train.end_at_delivery`).
struct EndedTrajectories {
    gamma: f64,
    /// Per trajectory key: `None` while its AUV is at work; once it delivered, γ^j for the
    /// reward of the j-th slice after its last recorded one (that slice's reward is added to the
    /// last row, so the row's return is the same discounted sum).
    discount: Vec<Option<f64>>,
}

impl EndedTrajectories {
    /// Whether `key`'s trajectory ended; if so, `reward` goes to its last row, discounted.
    fn fold(&mut self, buf: &mut TrajectoryBuffer, key: usize, reward: f64) -> bool {
        let Some(d) = &mut self.discount[key] else {
            return false;
        };
        *d *= self.gamma;
        buf.add_reward(key, *d * reward);
        true
    }

    /// Ends `key`'s trajectory after the row about to be recorded (its AUV delivered in it).
    fn end(&mut self, key: usize) {
        self.discount[key] = Some(1.0);
    }

    /// Whether `key`'s trajectory ended at its AUV's delivery.
    fn has_ended(&self, key: usize) -> bool {
        self.discount[key].is_some()
    }
}

impl SlicePolicy for LowLevel<'_> {
    fn act(&mut self, obs: &[f32], envs: usize, live: &[bool]) -> Result<&[f32]> {
        let g = self.greedy_envs;
        let means = if g > 0 {
            self.low.act_mean(&obs[..obs.len() / envs * g], g)?
        } else {
            Vec::new()
        };
        // Sampled for every row, so that the draws of the sampling environments do not depend
        // on how many fly greedy; then the greedy environments' rows take the means.
        self.low.act(obs, live, self.rng, &mut self.out)?;
        self.out.actions[..means.len()].copy_from_slice(&means);
        Ok(&self.out.actions)
    }

    fn record(&mut self, k: usize, _obs: &[f32], _raw: &[f32], env: &Env, _step: &StepResult) {
        if k < self.greedy_envs {
            return;
        }
        let n = env.num_auvs();
        for a in (0..n).filter(|&a| env.selection()[a]) {
            let key = k * n + a;
            let reward = env.rewards()[a];
            if let Some(ended) = &mut self.ended {
                if ended.fold(self.buf, key, reward) {
                    continue;
                }
                if env.task_phase(a) == TaskPhase::Delivered {
                    ended.end(key);
                }
            }
            self.low.record(self.buf, key, key, &self.out);
            self.buf.reward(key, reward);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::buffer::tests::{one_wide, row};
    use crate::config::TrainConfig;
    use crate::hmappo::Trainer;
    use rand::SeedableRng;
    use uwsim::{LOW_OBS_DIM, Scenario};

    /// What each level's networks give on fixed inputs: the AUVs' mean actions and the central
    /// AUV's log-probabilities of its greedy teams.
    fn outputs(agent: &Hmappo, env: &Env) -> (Vec<f32>, Vec<f64>) {
        let n = agent.num_auvs();
        let obs: Vec<f32> = (0..n * LOW_OBS_DIM).map(|i| (i % 7) as f32 * 0.1).collect();
        let mean = agent.low.clone().act_mean(&obs, 1).unwrap();
        let picks = agent
            .select(
                &agent.selector_obs([env]),
                1,
                &mut ChaCha8Rng::seed_from_u64(0),
                true,
            )
            .unwrap();
        (mean, picks[0].1.clone())
    }

    /// Whether a round of training with `greedy` of 4 environments flying the mean action moves
    /// (the AUVs' networks, the central AUV's).
    fn moved_after_a_round(greedy: usize) -> (bool, bool) {
        let mut scenario = Scenario::default();
        scenario.episode.slots_per_episode = 2;
        scenario.episode.slices_per_slot = 20;
        let cfg = TrainConfig {
            episodes: 4,
            num_envs: 4,
            threads: 1,
            eval_every: 0,
            greedy_flight_envs: greedy,
            ..TrainConfig::default()
        };
        let mut env = Env::new(scenario.clone()).unwrap();
        env.reset(5);
        let mut trainer = Trainer::new(scenario, cfg).unwrap();
        let before = outputs(&trainer.agent, &env);
        trainer.train_round().unwrap();
        let after = outputs(&trainer.agent, &env);
        (before.0 != after.0, before.1 != after.1)
    }

    // Environments that fly the mean action train the central AUV only: with all of them
    // greedy the AUVs' networks stay as they were; with some sampling, both levels learn.
    #[test]
    fn greedy_flight_environments_train_only_the_central_auv() {
        assert_eq!(moved_after_a_round(4), (false, true));
        assert_eq!(moved_after_a_round(2), (true, true));
    }

    // A trajectory that ends at delivery (the second slice) and folds the two later slices'
    // rewards into its last row gives its rows the returns of the whole trajectory.
    #[test]
    fn an_ended_trajectory_keeps_its_returns() {
        let (gamma, lambda) = (0.9, 1.0);
        let rewards = [1.0, 2.0, 3.0, 4.0];
        let mut full = one_wide(1);
        for r in rewards {
            full.record(0, row(0.0));
            full.reward(0, r);
        }
        full.finish(0, true, 0.0, gamma, lambda);

        let mut ended = EndedTrajectories {
            gamma,
            discount: vec![None],
        };
        let mut short = one_wide(1);
        for (t, r) in rewards.into_iter().enumerate() {
            if ended.fold(&mut short, 0, r) {
                continue;
            }
            if t == 1 {
                ended.end(0);
            }
            short.record(0, row(0.0));
            short.reward(0, r);
        }
        short.finish(0, true, 0.0, gamma, lambda);

        assert_eq!(short.samples.len(), 2);
        for t in 0..2 {
            let (a, b) = (short.samples.returns[t], full.samples.returns[t]);
            assert!((a - b).abs() < 1e-12, "row {t}: {a} vs {b}");
        }
    }
}
