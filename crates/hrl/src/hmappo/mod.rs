//! H-MAPPO (Algorithm 1): the central AUV's PPO selector and the AUVs' MAPPO, trained together
//! over K environments run in lockstep.
//!
//! One round runs K episodes side by side. In each slot the central AUV selects a team in every
//! environment (one batched call), then every slice the selected AUVs of all environments act in
//! one batched call. After each slot round the AUVs' MAPPO trains on that round's slices
//! (minibatches of `low.minibatch`); the central AUV's PPO trains after the episodes end
//! (minibatches of `high.minibatch`), or every `high_update_slots` slots when that is set.

pub mod mappo;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use uwsim::{Env, LOW_OBS_DIM, Scenario, StepResult};

use crate::action::{ACTION_DIM, ActionMap, Actuator};
use crate::buffer::{Row, TrajectoryBuffer, Widths};
use crate::config::TrainConfig;
use crate::credit::{self, HighCredit};
use crate::dist;
use crate::error::Result;
use crate::lockstep::{Lockstep, Round, episode_rows};
use crate::mappo::{ActOutput, Mappo, MappoShape};
use crate::nets::{BernoulliActor, Critic};
use crate::ppo::ActorCritic;
use crate::seed::{Stream, derive};
use crate::slices::{SlicePolicy, run_slices};
use crate::stats::UpdateStats;
use crate::stats::{EpisodeAccumulator, EpisodeStats};
use crate::team_prior::TeamPrior;

/// Both levels' networks.
#[derive(Clone)]
pub struct Hmappo {
    /// The central AUV: Bernoulli selector over the N AUVs and its critic.
    pub high: ActorCritic<BernoulliActor>,
    /// The AUVs: shared Gaussian actor and centralized critic.
    pub low: Mappo,
    /// Raw-to-physical actions, with the run's flight prior.
    pub actuator: Actuator,
    /// What the selector's logits are offset towards.
    pub team_prior: TeamPrior,
    /// How the selector's PPO credits its choices (what its critic sees).
    pub credit: HighCredit,
    num_auvs: usize,
}

impl Hmappo {
    /// Fresh networks for `scenario`, initialized from `cfg.seed`.
    pub fn new(scenario: &Scenario, cfg: &TrainConfig) -> Self {
        let n = scenario.fleet.num_auvs;
        let device = cfg.backend.device();
        let mut rng = ChaCha8Rng::seed_from_u64(derive(cfg.seed, Stream::Init, 0));
        let offset = cfg.high_prior.logit_offset(cfg.high_prior_logit);
        let actor_dim = cfg.high_prior.actor_obs_dim(n);
        let actor = BernoulliActor::new(actor_dim, &cfg.actor_hidden, n, offset, &mut rng, &device);
        let critic_dim = cfg.high_credit.critic_dim(n);
        let critic = Critic::new(critic_dim, &cfg.critic_hidden, &mut rng, &device);
        let high = ActorCritic::new(actor, critic, &cfg.high, device.clone(), "high");
        let shape = MappoShape {
            agents: n,
            obs_dim: LOW_OBS_DIM,
            action_dim: ACTION_DIM,
            actor_hidden: cfg.actor_hidden.clone(),
            critic_hidden: cfg.critic_hidden.clone(),
            log_std_init: crate::action::log_std_init(cfg),
        };
        let low = Mappo::new(shape, &cfg.low, &mut rng, device, "low");
        Self {
            high,
            low,
            actuator: Actuator::new(ActionMap::new(scenario), cfg.low_prior),
            team_prior: cfg.high_prior,
            credit: cfg.high_credit,
            num_auvs: n,
        }
    }

    /// Number of AUVs N.
    pub fn num_auvs(&self) -> usize {
        self.num_auvs
    }

    /// The selector's inputs in `envs`, concatenated (see [`TeamPrior::actor_obs`]).
    pub fn selector_obs<'e>(&self, envs: impl IntoIterator<Item = &'e Env>) -> Vec<f32> {
        let mut out = Vec::new();
        for env in envs {
            self.team_prior.actor_obs(env, &mut out);
        }
        out
    }

    /// Selections for `envs` selector inputs ([`selector_obs`](Self::selector_obs)): sampled from `rng`, or the most likely
    /// subset when `greedy`. An empty draw falls back to the single most likely AUV; the
    /// returned log-probabilities are those of each choice of the selection actually taken
    /// (their sum is the team's).
    pub fn select(
        &self,
        selector_obs: &[f32],
        envs: usize,
        rng: &mut ChaCha8Rng,
        greedy: bool,
    ) -> Result<Vec<(Vec<bool>, Vec<f64>)>> {
        let n = self.num_auvs;
        let logits = self.high.logits(selector_obs, envs)?;
        Ok((0..envs)
            .map(|k| {
                let l = &logits[k * n..(k + 1) * n];
                let mut bits = vec![false; n];
                if greedy {
                    bits.iter_mut().zip(l).for_each(|(b, &x)| *b = x > 0.0);
                } else {
                    dist::sample_bernoulli(l, rng, &mut bits);
                }
                if !bits.iter().any(|&b| b) {
                    let best = (0..n).max_by(|&a, &b| l[a].total_cmp(&l[b])).unwrap_or(0);
                    bits[best] = true;
                }
                let lp = dist::bernoulli_choice_log_probs_cpu(l, &bits);
                (bits, lp)
            })
            .collect())
    }
}

/// The central AUV's rows of a round: its trajectory buffer and, with per-AUV credit, the
/// critic's values with each choice flipped (N per recorded slot, in the buffer's row order).
struct HighRows {
    buf: TrajectoryBuffer,
    flipped: Vec<f64>,
}

/// The central AUV's critic inputs and values for one slot per environment.
#[derive(Default)]
struct CriticRows {
    inputs: Vec<f32>,
    values: Vec<f64>,
}

/// What one round's updates measured.
#[derive(Debug, Clone, Default)]
struct RoundUpdates {
    low: Vec<UpdateStats>,
    high: Vec<UpdateStats>,
}

/// The H-MAPPO trainer: networks, environments and progress.
pub struct Trainer {
    /// The networks being trained.
    pub agent: Hmappo,
    /// Scenario, settings, environments and progress.
    pub run: Lockstep,
}

impl Trainer {
    /// A trainer at episode 0 (validates both configs).
    pub fn new(scenario: Scenario, cfg: TrainConfig) -> Result<Self> {
        let run = Lockstep::new(scenario, cfg)?;
        let agent = Hmappo::new(&run.scenario, &run.cfg);
        Ok(Self { agent, run })
    }

    /// A trainer that continues from `agent` after `episodes_done` episodes.
    pub fn resume(
        scenario: Scenario,
        cfg: TrainConfig,
        agent: Hmappo,
        episodes_done: usize,
    ) -> Result<Self> {
        let mut run = Lockstep::new(scenario, cfg)?;
        run.episodes_done = episodes_done;
        Ok(Self { agent, run })
    }

    /// Runs one round: up to K episodes in lockstep, with the updates of both levels. Returns
    /// one statistics row per episode, in episode order.
    pub fn train_round(&mut self) -> Result<Vec<EpisodeStats>> {
        let Round {
            envs: k_envs,
            first,
            mut rng,
        } = self.run.begin_round();
        let n = self.agent.num_auvs;
        let credit = self.agent.credit;
        let widths = Widths {
            actor: self.agent.team_prior.actor_obs_dim(n),
            critic: credit.critic_dim(n),
            action: n,
            credit: credit.credit_dim(n),
        };
        let mut high = HighRows {
            buf: TrajectoryBuffer::new(k_envs, widths),
            flipped: Vec::new(),
        };
        let mut low_buf = self.agent.low.buffer(k_envs);
        let mut acc = vec![EpisodeAccumulator::default(); k_envs];
        let mut updates = RoundUpdates::default();
        let slots = self.run.scenario.episode.slots_per_episode;
        for slot in 0..slots {
            self.select_teams(k_envs, &mut rng, &mut high)?;
            self.run_slot(k_envs, &mut rng, &mut low_buf)?;
            for (k, env) in self.run.envs.iter().take(k_envs).enumerate() {
                if let Some(o) = env.slot_outcome() {
                    high.buf.reward(k, o.high_reward);
                    acc[k].add(o);
                }
            }
            let s = &low_buf.samples;
            let low_cfg = self.run.cfg.low.with_lr_scale(self.run.cfg.lr_scale(first));
            updates
                .low
                .push(self.agent.low.ac.train(s, &low_cfg, &mut rng, first)?);
            low_buf.clear();
            let last = slot + 1 == slots;
            let period = self.run.cfg.high_update_slots;
            if last || (period > 0 && high.buf.samples.len() >= period) {
                self.update_high(k_envs, last, &mut high, &mut rng, first, &mut updates)?;
            }
        }
        self.run.episodes_done += k_envs;
        Ok(episode_rows(&acc, first, &updates.low, &updates.high))
    }

    /// Trains the central AUV on the slots collected since its last update (every
    /// `high_update_slots` slots when set, and at the end of the episodes). Mid-episode, each
    /// environment's trajectory is cut and bootstraps from the value of its next slot's state;
    /// after the last slot it is terminal. With per-AUV credit the GAE advantages are replaced
    /// by the counterfactual ones (`crate::credit`) before the update.
    fn update_high(
        &mut self,
        k_envs: usize,
        episode_over: bool,
        high: &mut HighRows,
        rng: &mut ChaCha8Rng,
        episode: usize,
        updates: &mut RoundUpdates,
    ) -> Result<()> {
        let buf = &mut high.buf;
        let next = if episode_over {
            vec![0.0; k_envs]
        } else {
            let obs = self.high_observations(k_envs);
            self.agent.high.values(&obs, k_envs)?
        };
        for (k, v) in next.into_iter().enumerate() {
            buf.finish(
                k,
                episode_over,
                v,
                self.run.cfg.gamma,
                self.run.cfg.gae_lambda,
            );
        }
        if self.agent.credit == HighCredit::PerAuv {
            let s = &mut buf.samples;
            let n = s.credit_dim;
            for r in 0..s.len() {
                let span = r * n..(r + 1) * n;
                credit::counterfactual_advantages(
                    s.value[r],
                    &high.flipped[span.clone()],
                    &s.log_prob[span.clone()],
                    &mut s.advantage[span],
                );
            }
        }
        let s = &buf.samples;
        let high_cfg = self
            .run
            .cfg
            .high
            .with_lr_scale(self.run.cfg.lr_scale(episode));
        updates
            .high
            .push(self.agent.high.train(s, &high_cfg, rng, episode)?);
        buf.clear();
        high.flipped.clear();
        Ok(())
    }

    /// The high-level observations of the first `k_envs` environments, concatenated.
    fn high_observations(&self, k_envs: usize) -> Vec<f32> {
        self.run
            .envs
            .iter()
            .take(k_envs)
            .flat_map(|e| e.high_observation().iter().copied())
            .collect()
    }

    /// The central AUV picks a team in every environment and the slots begin.
    fn select_teams(
        &mut self,
        k_envs: usize,
        rng: &mut ChaCha8Rng,
        high: &mut HighRows,
    ) -> Result<()> {
        let obs = self.high_observations(k_envs);
        let actor_obs = self.agent.selector_obs(self.run.envs.iter().take(k_envs));
        let ad = actor_obs.len() / k_envs;
        let picks = self.agent.select(&actor_obs, k_envs, rng, false)?;
        let teams: Vec<&[bool]> = picks.iter().map(|p| p.0.as_slice()).collect();
        let critic = self.high_critic(&obs, &teams, &mut high.flipped)?;
        let cd = critic.inputs.len() / k_envs;
        for (k, (bits, lp)) in picks.iter().enumerate() {
            let action: Vec<f32> = bits.iter().map(|&b| if b { 1.0 } else { 0.0 }).collect();
            let joint = [lp.iter().sum::<f64>()];
            let log_prob = match self.agent.credit {
                HighCredit::Team => &joint[..],
                HighCredit::PerAuv => &lp[..],
            };
            high.buf.record(
                k,
                Row {
                    actor_obs: &actor_obs[k * ad..(k + 1) * ad],
                    critic_obs: &critic.inputs[k * cd..(k + 1) * cd],
                    action: &action,
                    log_prob,
                    value: critic.values[k],
                },
            );
            self.run.envs[k].begin_slot(bits)?;
        }
        Ok(())
    }

    /// The central AUV's critic on the slots about to begin, whose high-level observations are
    /// `obs` and teams `teams`: its inputs and values per slot. With per-AUV credit the inputs
    /// carry the team and the values are Q(s, G); the values with each choice flipped are
    /// appended to `flipped` (N per slot).
    fn high_critic(
        &self,
        obs: &[f32],
        teams: &[&[bool]],
        flipped: &mut Vec<f64>,
    ) -> Result<CriticRows> {
        let k_envs = teams.len();
        if self.agent.credit == HighCredit::Team {
            let values = self.agent.high.values(obs, k_envs)?;
            return Ok(CriticRows {
                inputs: obs.to_vec(),
                values,
            });
        }
        let n = self.agent.num_auvs;
        let hd = obs.len() / k_envs;
        let mut all = Vec::new();
        for (k, team) in teams.iter().enumerate() {
            credit::counterfactual_inputs(&obs[k * hd..(k + 1) * hd], team, &mut all);
        }
        let q = self.agent.high.values(&all, k_envs * (n + 1))?;
        let cd = hd + n;
        let mut rows = CriticRows::default();
        for k in 0..k_envs {
            let first = k * (n + 1);
            rows.inputs
                .extend_from_slice(&all[first * cd..(first + 1) * cd]);
            rows.values.push(q[first]);
            flipped.extend_from_slice(&q[first + 1..first + n + 1]);
        }
        Ok(rows)
    }

    /// Runs the slices of one slot in every environment until all slots ended, recording the
    /// selected AUVs' transitions and closing their trajectories.
    fn run_slot(
        &mut self,
        k_envs: usize,
        rng: &mut ChaCha8Rng,
        buf: &mut TrajectoryBuffer,
    ) -> Result<()> {
        let n = self.agent.num_auvs;
        let mut policy = LowLevel {
            low: &mut self.agent.low,
            buf: &mut *buf,
            rng: &mut *rng,
            out: ActOutput::default(),
        };
        let ends = run_slices(
            &mut self.run.envs,
            k_envs,
            &self.agent.actuator,
            &mut policy,
        )?;
        let bootstrap = self.agent.low.values(&ends.final_obs, k_envs)?;
        for (k, &terminated) in ends.terminated.iter().enumerate() {
            for a in 0..n {
                let key = k * n + a;
                if buf.is_open(key) {
                    let v = if terminated { 0.0 } else { bootstrap[key] };
                    buf.finish(
                        key,
                        terminated,
                        v,
                        self.run.cfg.gamma,
                        self.run.cfg.gae_lambda,
                    );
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
}

impl SlicePolicy for LowLevel<'_> {
    fn act(&mut self, obs: &[f32], envs: usize) -> Result<&[f32]> {
        self.low.act(obs, envs, self.rng, &mut self.out)?;
        Ok(&self.out.actions)
    }

    fn record(&mut self, k: usize, _obs: &[f32], _raw: &[f32], env: &Env, _step: &StepResult) {
        let n = env.num_auvs();
        for a in (0..n).filter(|&a| env.selection()[a]) {
            self.low.record(self.buf, k * n + a, k * n + a, &self.out);
            self.buf.reward(k * n + a, env.rewards()[a]);
        }
    }
}
