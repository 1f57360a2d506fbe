//! H-MAPPO (Algorithm 1): the central AUV's PPO selector and the AUVs' MAPPO, trained together
//! over K environments run in lockstep.
//!
//! One round runs K episodes side by side ([`round`]): in each slot the central AUV selects a
//! team in every environment (one batched call), then every slice the selected AUVs of all
//! environments act in one batched call. After each slot round the AUVs' MAPPO trains on that
//! round's slices (minibatches of `low.minibatch`); the central AUV's PPO trains after the
//! episodes end (minibatches of `high.minibatch`).

pub mod mappo;
pub mod round;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use uwsim::{Env, LOW_OBS_DIM, Scenario, high_obs_dim};

use crate::action::{ACTION_DIM, ActionMap, Actuator};
use crate::config::TrainConfig;
use crate::dist;
use crate::error::Result;
use crate::lockstep::Lockstep;
use crate::mappo::{Mappo, MappoShape};
use crate::nets::{BernoulliActor, Critic};
use crate::ppo::ActorCritic;
use crate::seed::{Stream, derive};
use crate::selector::SelectorNet;
use crate::stats::EpisodeStats;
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
    /// The selector network's shape.
    pub selector: SelectorNet,
    num_auvs: usize,
}

impl Hmappo {
    /// Fresh networks for `scenario`, initialized from `cfg.seed` (an error if their parameters
    /// cannot be read).
    pub fn new(scenario: &Scenario, cfg: &TrainConfig) -> Result<Self> {
        let n = scenario.fleet.num_auvs;
        let device = cfg.backend.device();
        let mut rng = ChaCha8Rng::seed_from_u64(derive(cfg.seed, Stream::Init, 0));
        let offset = cfg.high_prior.logit_offset(cfg.high_prior_logit);
        let selector = cfg.high_selector;
        let mut actor = BernoulliActor::new(
            selector.net_input_dim(cfg.high_prior, n),
            &cfg.actor_hidden,
            selector.net_outputs(n),
            offset,
            &mut rng,
            &device,
        );
        if selector.is_team_size() {
            actor = actor.one_of();
        }
        let critic = Critic::new(high_obs_dim(n), &cfg.critic_hidden, &mut rng, &device);
        let high = ActorCritic::new(actor, critic, &cfg.high, device.clone(), "high")?
            .with_actor_rows(selector.rows_per_slot(n));
        let shape = MappoShape {
            agents: n,
            obs_dim: LOW_OBS_DIM,
            action_dim: ACTION_DIM,
            actor_hidden: cfg.actor_hidden.clone(),
            critic_hidden: cfg.critic_hidden.clone(),
            critic_input: cfg.critic,
            log_std_init: cfg.log_std_per_action(),
            state_std: cfg.power_std.state_dims(),
            normalize_obs: cfg.low_obs_norm,
        };
        let low = Mappo::new(shape, &cfg.low, &mut rng, device, "low")?;
        Ok(Self {
            high,
            low,
            actuator: Actuator::new(ActionMap::new(scenario), cfg.low_prior).squashed(cfg.low_tanh),
            team_prior: cfg.high_prior,
            selector,
            num_auvs: n,
        })
    }

    /// Number of AUVs N.
    pub fn num_auvs(&self) -> usize {
        self.num_auvs
    }

    /// The selector's inputs in `envs`, concatenated (see [`SelectorNet::write`]).
    pub fn selector_obs<'e>(&self, envs: impl IntoIterator<Item = &'e Env>) -> Vec<f32> {
        let mut out = Vec::new();
        for env in envs {
            self.selector.write(self.team_prior, env, &mut out);
        }
        out
    }

    /// Width of one slot's selector input.
    pub fn selector_obs_dim(&self) -> usize {
        self.selector.slot_input_dim(self.team_prior, self.num_auvs)
    }

    /// Selections for `envs` selector inputs ([`selector_obs`](Self::selector_obs)): sampled
    /// from `rng`, or the most likely when `greedy`. An empty draw falls back to the single
    /// most likely AUV; the returned log-probabilities are those of each choice of the
    /// selection actually taken (their sum is the team's). The team-size selector's choice is
    /// one-hot, with one log-probability; [`SelectorNet::team`] turns a choice into the team.
    pub fn select(
        &self,
        selector_obs: &[f32],
        envs: usize,
        rng: &mut ChaCha8Rng,
        greedy: bool,
    ) -> Result<Vec<(Vec<bool>, Vec<f64>)>> {
        let n = self.num_auvs;
        let logits = self.high.logits(selector_obs, envs)?;
        if self.selector.is_team_size() {
            let pick = |l: &[f32]| dist::choose_one(l, rng, greedy);
            return Ok(logits.chunks_exact(n).map(pick).collect());
        }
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
                let lp = dist::bernoulli_choice_log_probs(l, &bits);
                (bits, lp)
            })
            .collect())
    }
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
        let agent = Hmappo::new(&run.scenario, &run.cfg)?;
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

    /// Runs one round: up to K episodes in lockstep, with the updates of both levels (see
    /// [`round`]). Returns one statistics row per episode, in episode order.
    pub fn train_round(&mut self) -> Result<Vec<EpisodeStats>> {
        self.run.play_round(&mut self.agent)
    }
}
