//! The actor–critic pair of one level: its plain-buffer networks, optimizers and value
//! normalizer, their checkpoint records, and the policy calls (sampling, mean actions, logits).
//! The update is `update.rs`'s.

use burn::tensor::Device;
use rand::Rng;

use super::PpoConfig;
use super::heads::Head;
use super::minibatch::Minibatch;
use super::policy::DensePolicy;
use super::shard::{SHARDS, Shard};
use crate::dist;
use crate::error::Result;
use crate::grad::Faults;
use crate::nets::{Activations, Adam, BernoulliActor, CodedRows, Critic, DenseNet, GaussianActor};
use crate::valuenorm::ValueNorm;

/// An actor–critic pair with its optimizers and value normalizer. The networks live on plain
/// buffers ([`crate::dense`]); `P` is the burn module they are built from and recorded as.
#[derive(Clone)]
pub struct ActorCritic<P: DensePolicy> {
    /// The policy's network.
    pub actor: DenseNet,
    /// The policy's head on it (the Gaussian's log σ, the selector's prior offset).
    pub head: P::Head,
    /// The value network.
    pub critic: DenseNet,
    /// Adam for the actor's network.
    pub actor_adam: Adam,
    /// Adam for the head's parameters (stepped with the actor).
    pub head_adam: Adam,
    /// Adam for the critic.
    pub critic_adam: Adam,
    /// Normalizer of the critic's targets.
    pub value_norm: ValueNorm,
    pub(super) modules: (P, Critic),
    /// Network rows per sample (1; N for the per-AUV selector, whose sample of a slot is N
    /// rows laid end to end).
    pub(super) actor_rows: usize,
    pub(super) shards: Vec<Shard>,
    pub(super) gathered: Vec<Minibatch>,
    pub(super) level: &'static str,
}

/// The burn modules of an [`ActorCritic`] for a checkpoint record: the networks, and each
/// network's Adam moments in the network's own shape.
pub struct Records<P> {
    /// The policy.
    pub actor: P,
    /// The value network.
    pub critic: Critic,
    /// The policy's first and second moments.
    pub actor_moments: [P; 2],
    /// The value network's first and second moments.
    pub critic_moments: [Critic; 2],
    /// Adam steps taken (the same for every network of the pair).
    pub steps: u32,
}

/// Debiasing weight of the value normalizer's moving averages.
pub const VALUE_NORM_BETA: f64 = 0.99999;

impl<P: DensePolicy> ActorCritic<P> {
    /// Takes over freshly built networks (an error if their parameters cannot be read).
    /// `device` is kept for the API (the networks run on plain buffers); `level` names the
    /// level in errors.
    pub fn new(
        actor: P,
        critic: Critic,
        cfg: &PpoConfig,
        _device: Device,
        level: &'static str,
    ) -> Result<Self> {
        let (net, head) = actor.to_dense()?;
        let critic_net = critic.to_dense()?;
        let eps = cfg.adam_eps as f32;
        Ok(Self {
            actor_adam: Adam::new(net.params.len(), eps),
            head_adam: Adam::new(head.params().len(), eps),
            critic_adam: Adam::new(critic_net.params.len(), eps),
            actor: net,
            head,
            critic: critic_net,
            value_norm: ValueNorm::new(VALUE_NORM_BETA),
            modules: (actor, critic),
            actor_rows: 1,
            shards: vec![Shard::default(); SHARDS],
            gathered: vec![Minibatch::default(); SHARDS],
            level,
        })
    }

    /// This pair with `rows` network rows per sample: each sample's actor input is `rows`
    /// rows of the network's input laid end to end, and its output the `rows` rows' outputs
    /// (the per-AUV selector, `crate::selector`).
    pub fn with_actor_rows(mut self, rows: usize) -> Self {
        self.actor_rows = rows.max(1);
        self
    }

    /// Values of critic inputs `states` (`rows × dim`), de-normalized.
    pub fn values(&self, states: &[f32], rows: usize) -> Result<Vec<f64>> {
        let mut acts = Activations::default();
        self.critic.forward(states, rows, &mut acts);
        Ok(self.denormalized(&acts))
    }

    /// [`values`](Self::values) of rows that share prefixes (`DenseNet::forward_coded`, the same
    /// bits).
    pub fn values_coded(&self, rows: &CodedRows<'_>) -> Result<Vec<f64>> {
        let mut acts = Activations::default();
        self.critic.forward_coded(rows, &mut acts);
        Ok(self.denormalized(&acts))
    }

    /// The critic's outputs in `acts`, de-normalized.
    fn denormalized(&self, acts: &Activations) -> Vec<f64> {
        acts.output()
            .iter()
            .map(|&x| self.value_norm.denormalize(x as f64))
            .collect()
    }

    /// The networks and their Adam moments as burn modules, for a checkpoint.
    pub fn records(&self) -> Records<P> {
        let (actor, critic) = &self.modules;
        let moment = |net: &DenseNet, values: &[f32]| {
            let mut m = net.clone();
            m.params.copy_from_slice(values);
            m
        };
        let head_moment = |values: &[f32]| {
            let mut h = self.head.clone();
            h.params_mut().copy_from_slice(values);
            h
        };
        let actor_moment = |net_values: &[f32], head_values: &[f32]| {
            actor.with_dense(&moment(&self.actor, net_values), &head_moment(head_values))
        };
        let critic_moment = |values: &[f32]| critic.with_dense(&moment(&self.critic, values));
        let (a, h, c) = (&self.actor_adam, &self.head_adam, &self.critic_adam);
        Records {
            actor: actor.with_dense(&self.actor, &self.head),
            critic: critic.with_dense(&self.critic),
            actor_moments: [
                actor_moment(&a.first, &h.first),
                actor_moment(&a.second, &h.second),
            ],
            critic_moments: [critic_moment(&c.first), critic_moment(&c.second)],
            steps: self.actor_adam.steps,
        }
    }

    /// Takes the networks and Adam states of a checkpoint's records.
    pub fn load_records(&mut self, r: &Records<P>) -> Result<()> {
        let (net, head) = r.actor.to_dense()?;
        let [(m1, h1), (m2, h2)] = [
            r.actor_moments[0].to_dense()?,
            r.actor_moments[1].to_dense()?,
        ];
        let (c1, c2) = (
            r.critic_moments[0].to_dense()?,
            r.critic_moments[1].to_dense()?,
        );
        let set = |adam: &mut Adam, first: &[f32], second: &[f32]| {
            adam.first = first.to_vec();
            adam.second = second.to_vec();
            adam.steps = r.steps;
        };
        set(&mut self.actor_adam, &m1.params, &m2.params);
        set(&mut self.head_adam, h1.params(), h2.params());
        set(&mut self.critic_adam, &c1.params, &c2.params);
        self.actor = net;
        self.head = head;
        self.critic = r.critic.to_dense()?;
        Ok(())
    }

    /// The policy network's output for `rows` samples of `obs`, each [`actor_rows`] network
    /// rows.
    ///
    /// [`actor_rows`]: Self::with_actor_rows
    pub(super) fn actor_output(&self, obs: &[f32], rows: usize) -> Vec<f32> {
        let mut acts = Activations::default();
        self.actor.forward(obs, rows * self.actor_rows, &mut acts);
        acts.output().to_vec()
    }

    /// This learner's error reporter.
    pub(super) fn faults(&self) -> Faults {
        Faults { level: self.level }
    }
}

impl ActorCritic<GaussianActor> {
    /// Samples one action per row of a batch whose rows `input_of` maps to rows of `obs` (`None`:
    /// not in `obs`). Rows in `obs` are sampled as [`sample`](Self::sample) does; for the others
    /// `rng` draws the same numbers and throws them away, and their action and log-probability
    /// are zeros.
    pub fn sample_rows(
        &self,
        obs: &[f32],
        input_of: &[Option<usize>],
        rng: &mut impl Rng,
        actions: &mut Vec<f32>,
        log_probs: &mut Vec<f64>,
    ) -> Result<()> {
        let built = input_of.iter().flatten().count();
        let (mean, log_std) = self.mean_action(obs, built)?;
        let dim = self.head.log_std.len();
        // One noise for every row when σ does not depend on the state.
        let shared =
            (self.head.state_std == 0).then(|| dist::GaussianNoise::new(&self.head.log_std));
        actions.clear();
        actions.resize(input_of.len() * dim, 0.0);
        log_probs.clear();
        for (r, input) in input_of.iter().enumerate() {
            let out = &mut actions[r * dim..(r + 1) * dim];
            log_probs.push(match input {
                Some(i) => {
                    let row = i * dim..(i + 1) * dim;
                    match &shared {
                        Some(noise) => noise.sample(&mean[row], rng, out),
                        None => dist::sample_gaussian(&mean[row.clone()], &log_std[row], rng, out),
                    }
                }
                None => {
                    dist::skip_gaussian(dim, rng);
                    0.0
                }
            });
        }
        Ok(())
    }

    /// Samples one action per row of `obs` (`rows × obs_dim`) into `actions` (`rows ×
    /// action_dim`), writing each row's log-probability into `log_probs`.
    pub fn sample(
        &self,
        obs: &[f32],
        rows: usize,
        rng: &mut impl Rng,
        actions: &mut Vec<f32>,
        log_probs: &mut Vec<f64>,
    ) -> Result<()> {
        let every: Vec<Option<usize>> = (0..rows).map(Some).collect();
        self.sample_rows(obs, &every, rng, actions, log_probs)
    }

    /// The policy's mean action per row and each row's log-std, both `rows × action_dim` (the
    /// mean for deterministic evaluation).
    pub fn mean_action(&self, obs: &[f32], rows: usize) -> Result<(Vec<f32>, Vec<f32>)> {
        Ok(self.head.split(&self.actor_output(obs, rows), rows))
    }
}

impl ActorCritic<BernoulliActor> {
    /// Logits per sample of `obs` (`rows` samples of the actor's input), `rows × choices`: the
    /// network's output (of each sample's network rows, in order) offset towards the prior's
    /// choices in the last `choices` inputs.
    pub fn logits(&self, obs: &[f32], rows: usize) -> Result<Vec<f32>> {
        let mut logits = self.actor_output(obs, rows);
        let g = self.head.prior_logit as f32;
        if g != 0.0 {
            let choices = self.actor.output_dim() * self.actor_rows;
            let dim = obs.len() / rows.max(1);
            for (r, row) in logits.chunks_exact_mut(choices).enumerate() {
                let prior = &obs[r * dim + dim - choices..(r + 1) * dim];
                for (l, p) in row.iter_mut().zip(prior) {
                    *l += p * (2.0 * g) - g;
                }
            }
        }
        Ok(logits)
    }
}
