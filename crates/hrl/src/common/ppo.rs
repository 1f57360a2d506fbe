//! Clipped PPO for one actor–critic pair: the clipped surrogate, the clipped value loss, the
//! entropy bonus, global-norm gradient clipping, separate Adam optimizers for actor and critic,
//! and advantage normalization over active rows only, on the plain-buffer networks of
//! [`crate::dense`]. Both levels of H-MAPPO use it: the
//! central AUV with a Bernoulli actor, the AUVs (MAPPO) with a shared Gaussian actor and a
//! centralized critic.

use burn::tensor::Device;

use rand::Rng;
use rand::seq::SliceRandom;

use crate::buffer::Samples;
use crate::dense::adam::clip_global_norm;
use crate::dense::heads::{self, ActorTerms, HeadPass};
use crate::dense::{Activations, Adam, CodedRows, DenseNet, Head};
use crate::dist;
use crate::error::Result;
use crate::grad::Faults;
use crate::minibatch::{Minibatch, Rows, fill_minibatch, normalize_advantages};
use crate::nets::{BernoulliActor, Critic, GaussianActor};
use crate::policy::DensePolicy;
pub use crate::ppo_config::PpoConfig;
use crate::stats::{UpdateStats, explained_variance};
use crate::valuenorm::ValueNorm;

/// A minibatch's rows are split into this many shards of consecutive rows, whose gradients are
/// computed apart, on as many threads as the run has (up to this many), and summed in shard
/// order: the result does not depend on the number of threads.
pub const SHARDS: usize = 2;

/// One shard's working buffers and results, kept from minibatch to minibatch so that the
/// update does not allocate.
#[derive(Debug, Clone, Default)]
struct Shard {
    actor: Activations,
    critic: Activations,
    d_output: Vec<f32>,
    d_value: Vec<f32>,
    scratch: Vec<f32>,
    actor_share: ActorShare,
    critic_share: CriticShare,
}

/// A shard's part of the actor's step: the gradients of its loss (network and head) and its
/// terms.
#[derive(Debug, Clone, Default)]
struct ActorShare {
    grads: Vec<f32>,
    d_head: Vec<f32>,
    terms: ActorTerms,
}

impl ActorShare {
    /// Adds the second shard's part (`other`) to this, the first's, then the head's terms that
    /// do not depend on the rows.
    fn add<H: Head>(&mut self, other: &ActorShare, head: &H, cfg: &PpoConfig) {
        add_into(&mut self.grads, &other.grads);
        add_into(&mut self.d_head, &other.d_head);
        self.terms = self.terms.plus(other.terms);
        head.shared_terms(cfg, &mut self.terms, &mut self.d_head);
    }
}

/// A shard's part of the critic's step: the gradients of its weighted value loss, and the loss.
#[derive(Debug, Clone, Default)]
struct CriticShare {
    grads: Vec<f32>,
    loss: f64,
}

impl CriticShare {
    /// Adds the second shard's part (`other`) to this, the first's.
    fn add(&mut self, other: &CriticShare) {
        add_into(&mut self.grads, &other.grads);
        self.loss += other.loss;
    }
}

impl Shard {
    /// Forward passes, losses and backward passes on rows `mb` (of a minibatch of `active` real
    /// rows): this shard's part of the actor's terms, of the value loss and of every gradient.
    fn run<H: Head>(
        &mut self,
        nets: (&DenseNet, &H, &DenseNet, usize),
        mb: &Rows<'_>,
        cfg: &PpoConfig,
        active: f64,
    ) {
        let (actor, head, critic, actor_rows) = nets;
        let (a, c) = (&mut self.actor_share, &mut self.critic_share);
        a.grads.resize(actor.params.len(), 0.0);
        c.grads.resize(critic.params.len(), 0.0);
        a.d_head.resize(head.params().len(), 0.0);
        if mb.rows == 0 {
            a.grads.fill(0.0);
            c.grads.fill(0.0);
            a.d_head.fill(0.0);
            a.terms = ActorTerms::default();
            c.loss = 0.0;
            return;
        }
        actor.forward(mb.actor_obs, mb.rows * actor_rows, &mut self.actor);
        self.d_output
            .resize(mb.rows * actor_rows * actor.output_dim(), 0.0);
        self.actor_share.terms = head.terms(HeadPass {
            mb,
            cfg,
            active,
            output: self.actor.output(),
            scratch: &mut self.scratch,
            d_output: &mut self.d_output,
            d_params: &mut self.actor_share.d_head,
        });
        critic.forward(mb.critic_obs, mb.rows, &mut self.critic);
        self.d_value.resize(mb.rows, 0.0);
        self.critic_share.loss = heads::value(
            self.critic.output(),
            mb,
            cfg.value_clip,
            active,
            &mut self.d_value,
        );
        let value_coef = cfg.value_coef as f32;
        self.d_value.iter_mut().for_each(|d| *d *= value_coef);
        actor.backward(
            mb.actor_obs,
            &mut self.actor,
            &self.d_output,
            &mut self.actor_share.grads,
        );
        critic.backward(
            mb.critic_obs,
            &mut self.critic,
            &self.d_value,
            &mut self.critic_share.grads,
        );
    }
}

/// Adds `from` to `to`, element by element.
fn add_into(to: &mut [f32], from: &[f32]) {
    to.iter_mut().zip(from).for_each(|(t, f)| *t += f);
}

/// One network's loss and gradient norm (before clipping) in a minibatch step.
#[derive(Debug, Clone, Copy)]
struct Applied {
    loss: f64,
    norm: f64,
}

impl Applied {
    /// Whether the step was taken: loss and norm both finite.
    fn finite(&self) -> bool {
        self.loss.is_finite() && self.norm.is_finite()
    }
}

/// The shards' row ranges of a minibatch of `rows` rows: consecutive, the first ones one row
/// longer when `rows` does not divide.
fn shard_ranges(rows: usize) -> [std::ops::Range<usize>; SHARDS] {
    let mut start = 0;
    std::array::from_fn(|i| {
        let len = rows / SHARDS + usize::from(i < rows % SHARDS);
        let r = start..start + len;
        start += len;
        r
    })
}

/// Where a minibatch's rows come from.
enum Source<'a> {
    /// Already gathered into one minibatch (padding rows allowed).
    Filled(&'a Minibatch),
    /// Rows of the samples, which each shard gathers for itself, in parallel like its passes.
    Gather(Gather<'a>),
}

/// The rows `idx` of `samples`, with the advantages, normalized returns and old values of
/// every sample: what [`fill_minibatch`] copies.
struct Gather<'a> {
    samples: &'a Samples,
    idx: &'a [usize],
    adv: &'a [f64],
    returns: &'a [f32],
    old_values: &'a [f32],
}

impl Source<'_> {
    /// Rows in the minibatch, padding included.
    fn rows(&self) -> usize {
        match self {
            Source::Filled(mb) => mb.rows,
            Source::Gather(g) => g.idx.len(),
        }
    }

    /// Real rows (at least 1): the losses' divisor.
    fn active(&self) -> f64 {
        match self {
            Source::Filled(mb) => mb.mask.iter().map(|&m| m as f64).sum::<f64>().max(1.0),
            Source::Gather(g) => (g.idx.len() as f64).max(1.0),
        }
    }

    /// Rows `range` of the minibatch, gathered into `buffer` if they still have to be.
    fn rows_of<'s>(&'s self, range: std::ops::Range<usize>, buffer: &'s mut Minibatch) -> Rows<'s> {
        match self {
            Source::Filled(mb) => mb.slice(range),
            Source::Gather(g) => {
                let idx = &g.idx[range];
                fill_minibatch(buffer, g.samples, idx, g.adv, g.returns, g.old_values);
                buffer.all()
            }
        }
    }
}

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
    modules: (P, Critic),
    /// Network rows per sample (1; N for the per-AUV selector, whose sample of a slot is N
    /// rows laid end to end).
    actor_rows: usize,
    shards: Vec<Shard>,
    gathered: Vec<Minibatch>,
    level: &'static str,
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
    /// Takes over freshly built networks. `device` is kept for the API (the networks run on
    /// plain buffers); `level` names the level in errors.
    pub fn new(
        actor: P,
        critic: Critic,
        cfg: &PpoConfig,
        _device: Device,
        level: &'static str,
    ) -> Self {
        let (net, head) = actor.to_dense();
        let critic_net = critic.to_dense();
        let eps = cfg.adam_eps as f32;
        Self {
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
        }
    }

    /// This pair with `rows` network rows per sample: each sample's actor input is `rows`
    /// rows of the network's input laid end to end, and its output the `rows` rows' outputs
    /// (the per-AUV selector, `hmappo::selector`).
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
    pub fn load_records(&mut self, r: &Records<P>) {
        let (net, head) = r.actor.to_dense();
        let [(m1, h1), (m2, h2)] = r.actor_moments.each_ref().map(|m| m.to_dense());
        let (c1, c2) = (
            r.critic_moments[0].to_dense(),
            r.critic_moments[1].to_dense(),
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
        self.critic = r.critic.to_dense();
    }

    /// One gradient step on `mb` for both networks. `episode` goes into error messages.
    pub fn update_minibatch(
        &mut self,
        mb: &Minibatch,
        cfg: &PpoConfig,
        episode: usize,
    ) -> Result<UpdateStats> {
        self.step(Source::Filled(mb), cfg, episode)
    }

    /// One gradient step on the rows of `source` for both networks.
    fn step(&mut self, source: Source<'_>, cfg: &PpoConfig, episode: usize) -> Result<UpdateStats> {
        let active = source.active();
        let faults = self.faults();
        self.backpropagate(source, cfg, active);
        let (actor, critic) = self.apply_gradients(cfg);
        faults.loss(actor.loss, "actor", episode)?;
        faults.loss(critic.loss, "critic", episode)?;
        faults.gradient(actor.norm, "actor", episode)?;
        faults.gradient(critic.norm, "critic", episode)?;
        let terms = self.shards[0].actor_share.terms;
        Ok(UpdateStats {
            actor_loss: terms.surrogate,
            critic_loss: critic.loss,
            entropy: Some(terms.entropy),
            approx_kl: Some(terms.kl_sum / active),
            clip_frac: Some(terms.clipped_sum / active),
            actor_grad_norm: actor.norm,
            critic_grad_norm: critic.norm,
            // A property of the whole batch: `train` sets it.
            explained_var: None,
            ..UpdateStats::default()
        })
    }

    /// After [`backpropagate`](Self::backpropagate): sums the second shard's results into the
    /// first's, clips each network's gradients to `cfg.max_grad_norm` and takes its Adam step
    /// (the actor with its head on one thread, the critic on another when the pool has two).
    /// A network whose loss or gradient norm is not finite is left as it was.
    fn apply_gradients(&mut self, cfg: &PpoConfig) -> (Applied, Applied) {
        let (first, rest) = self.shards.split_at_mut(1);
        let (s0, s1) = (&mut first[0], &rest[0]);
        let (actor_share, critic_share) = (&mut s0.actor_share, &mut s0.critic_share);
        let (head, actor, critic) = (&mut self.head, &mut self.actor, &mut self.critic);
        let (actor_adam, head_adam) = (&mut self.actor_adam, &mut self.head_adam);
        let critic_adam = &mut self.critic_adam;
        rayon::join(
            || {
                actor_share.add(&s1.actor_share, &*head, cfg);
                let norm = clip_global_norm(
                    &mut [&mut actor_share.grads, &mut actor_share.d_head],
                    cfg.max_grad_norm,
                );
                let applied = Applied {
                    loss: actor_share.terms.surrogate,
                    norm,
                };
                if applied.finite() {
                    actor_adam.step(cfg.lr_actor, &mut actor.params, &actor_share.grads);
                    head_adam.step(cfg.lr_actor, head.params_mut(), &actor_share.d_head);
                }
                applied
            },
            || {
                critic_share.add(&s1.critic_share);
                let norm = clip_global_norm(&mut [&mut critic_share.grads], cfg.max_grad_norm);
                let applied = Applied {
                    loss: critic_share.loss,
                    norm,
                };
                if applied.finite() {
                    critic_adam.step(cfg.lr_critic, &mut critic.params, &critic_share.grads);
                }
                applied
            },
        )
    }

    /// Forward passes, losses and backward passes on the rows of `source` (`active` real
    /// rows), shard by shard (two at once when the thread pool has two threads; each shard
    /// gathers its own rows when `source` asks for a gather): leaves in each shard its part of
    /// the actor's terms, of the value loss, and of the gradients of the actor's loss (network
    /// and head) and of the critic's weighted value loss.
    fn backpropagate(&mut self, source: Source<'_>, cfg: &PpoConfig, active: f64) {
        let nets = (&self.actor, &self.head, &self.critic, self.actor_rows);
        let [r0, r1] = shard_ranges(source.rows());
        let (first, rest) = self.shards.split_at_mut(1);
        let (s0, s1) = (&mut first[0], &mut rest[0]);
        let (g0, g1) = match &mut self.gathered[..] {
            [g0, g1] => (g0, g1),
            _ => unreachable!("one gather buffer per shard"),
        };
        let source = &source;
        rayon::join(
            || s0.run(nets, &source.rows_of(r0, g0), cfg, active),
            || s1.run(nets, &source.rows_of(r1, g1), cfg, active),
        );
    }

    /// The gradients of `mb`'s losses before clipping: the actor's network and head, then the
    /// critic's (for the tests against burn's autodiff).
    #[cfg(test)]
    pub(crate) fn gradients(&mut self, mb: &Minibatch, cfg: &PpoConfig) -> [Vec<f32>; 3] {
        let source = Source::Filled(mb);
        let active = source.active();
        self.backpropagate(source, cfg, active);
        let [s0, s1] = &mut self.shards[..] else {
            unreachable!("two shards")
        };
        s0.actor_share.add(&s1.actor_share, &self.head, cfg);
        s0.critic_share.add(&s1.critic_share);
        [
            s0.actor_share.grads.clone(),
            s0.actor_share.d_head.clone(),
            s0.critic_share.grads.clone(),
        ]
    }

    /// A full PPO update on `samples` (advantages and returns filled): folds the returns into
    /// the value normalizer, normalizes the advantages, then runs `cfg.epochs` passes of
    /// shuffled minibatches of `cfg.minibatch` rows (fewer when `cfg.target_kl` stops it).
    /// Returns the mean statistics.
    pub fn train(
        &mut self,
        samples: &Samples,
        cfg: &PpoConfig,
        rng: &mut impl Rng,
        episode: usize,
    ) -> Result<UpdateStats> {
        let n = samples.len();
        if n == 0 {
            return Ok(UpdateStats::default());
        }
        self.value_norm.update(&samples.returns);
        let mut adv = samples.advantage.clone();
        let all = vec![true; adv.len()];
        normalize_advantages(&mut adv, &all);
        let returns: Vec<f32> = samples
            .returns
            .iter()
            .map(|&r| self.value_norm.normalize(r) as f32)
            .collect();
        let old_values: Vec<f32> = samples
            .value
            .iter()
            .map(|&v| self.value_norm.normalize(v) as f32)
            .collect();
        let mut order: Vec<usize> = (0..n).collect();
        let mut stats = Vec::new();
        'epochs: for _ in 0..cfg.epochs {
            order.shuffle(rng);
            for chunk in order.chunks(cfg.minibatch.max(1)) {
                let gather = Gather {
                    samples,
                    idx: chunk,
                    adv: &adv,
                    returns: &returns,
                    old_values: &old_values,
                };
                let step = self.step(Source::Gather(gather), cfg, episode)?;
                let stop = cfg.stops_at(step.approx_kl);
                stats.push(step);
                if stop {
                    break 'epochs;
                }
            }
        }
        let mut mean = UpdateStats::mean(&stats);
        mean.explained_var = Some(explained_variance(&samples.value, &samples.returns));
        let faults = self.faults();
        let actor_ok = all_finite(&self.actor.params) && all_finite(self.head.params());
        faults.finite(actor_ok, "actor", episode)?;
        faults.finite(all_finite(&self.critic.params), "critic", episode)?;
        Ok(mean)
    }

    /// The policy network's output for `rows` samples of `obs`, each [`actor_rows`] network
    /// rows.
    ///
    /// [`actor_rows`]: Self::with_actor_rows
    fn actor_output(&self, obs: &[f32], rows: usize) -> Vec<f32> {
        let mut acts = Activations::default();
        self.actor.forward(obs, rows * self.actor_rows, &mut acts);
        acts.output().to_vec()
    }

    /// This learner's error reporter.
    fn faults(&self) -> Faults {
        Faults { level: self.level }
    }
}

/// Whether every value is finite.
fn all_finite(values: &[f32]) -> bool {
    values.iter().all(|v| v.is_finite())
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
        let dim = log_std.len();
        let noise = dist::GaussianNoise::new(&log_std);
        actions.clear();
        actions.resize(input_of.len() * dim, 0.0);
        log_probs.clear();
        for (r, input) in input_of.iter().enumerate() {
            let out = &mut actions[r * dim..(r + 1) * dim];
            log_probs.push(match input {
                Some(i) => noise.sample(&mean[i * dim..(i + 1) * dim], rng, out),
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

    /// The policy's mean action per row and its log-std (for deterministic evaluation).
    pub fn mean_action(&self, obs: &[f32], rows: usize) -> Result<(Vec<f32>, Vec<f32>)> {
        Ok((self.actor_output(obs, rows), self.head.log_std.clone()))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::Backend;
    use rand::SeedableRng;

    /// Every parameter of a network.
    fn params(net: &DenseNet) -> Vec<f32> {
        net.params.clone()
    }

    fn learner() -> ActorCritic<GaussianActor> {
        let device = Backend::Flex.device();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let actor = GaussianActor::new(3, &[8], &[0.0; 2], &mut rng, &device);
        let critic = Critic::new(3, &[8], &mut rng, &device);
        ActorCritic::new(actor, critic, &PpoConfig::default(), device, "test")
    }

    /// One row whose log-probability under the current policy is shifted by `log_ratio`
    /// relative to `old_log_prob`.
    fn one_row(ac: &ActorCritic<GaussianActor>, log_ratio: f64, advantage: f32) -> Minibatch {
        let obs = vec![0.3, -0.2, 0.5];
        let action = vec![0.4, -0.1];
        let (mean, log_std) = ac.mean_action(&obs, 1).unwrap();
        let lp = dist::gaussian_log_prob_cpu(&mean, &log_std, &action);
        Minibatch {
            rows: 1,
            actor_obs: obs.clone(),
            critic_obs: obs,
            actions: action,
            old_log_prob: vec![(lp - log_ratio) as f32],
            advantages: vec![advantage],
            returns: vec![0.0],
            old_values: vec![0.0],
            mask: vec![1.0],
        }
    }

    fn actor_only() -> PpoConfig {
        PpoConfig {
            entropy_coef: 0.0,
            value_coef: 0.0,
            lr_actor: 1e-2,
            ..PpoConfig::default()
        }
    }

    // Ratio e^{0.5} = 1.65 > 1.2 with A > 0: the clipped term wins and carries no gradient, so
    // Adam leaves the actor exactly where it was. With A < 0 the unclipped term wins and moves it.
    #[test]
    fn clipped_ratio_gives_no_gradient_in_the_clipped_direction() {
        let cfg = actor_only();
        let mut ac = learner();
        let before = params(&ac.actor);
        let mb = one_row(&ac, 0.5, 1.0);
        let s = ac.update_minibatch(&mb, &cfg, 0).unwrap();
        assert_eq!(params(&ac.actor), before);
        assert_eq!(s.clip_frac, Some(1.0));
        let mb = one_row(&ac, 0.5, -1.0);
        ac.update_minibatch(&mb, &cfg, 0).unwrap();
        assert_ne!(params(&ac.actor), before);
        // Inside the range (ratio 1.05) the gradient flows for either sign.
        let mut ac = learner();
        let mb = one_row(&ac, 0.05, 1.0);
        ac.update_minibatch(&mb, &cfg, 0).unwrap();
        assert_ne!(params(&ac.actor), before);
    }

    // Rows with mask 0 (here with wild values) leave the update unchanged.
    #[test]
    fn masked_rows_change_nothing() {
        let cfg = PpoConfig {
            lr_actor: 1e-2,
            lr_critic: 1e-2,
            ..PpoConfig::default()
        };
        let mut a = learner();
        let mut b = learner();
        let mut mb = one_row(&a, 0.1, 0.7);
        mb.returns = vec![0.9];
        a.update_minibatch(&mb, &cfg, 0).unwrap();
        let mut padded = mb.clone();
        padded.rows = 3;
        padded.actor_obs.extend([50.0, -3.0, 9.0, 1.0, 1.0, 1.0]);
        padded.critic_obs.extend([7.0, 7.0, -7.0, 0.0, 2.0, 0.0]);
        padded.actions.extend([30.0, -30.0, 0.5, 0.5]);
        padded.old_log_prob.extend([-100.0, 3.0]);
        padded.advantages.extend([1e3, -1e3]);
        padded.returns.extend([1e3, -1e3]);
        padded.old_values.extend([5.0, -5.0]);
        padded.mask.extend([0.0, 0.0]);
        b.update_minibatch(&padded, &cfg, 0).unwrap();
        for (x, y) in params(&a.actor).iter().zip(params(&b.actor)) {
            assert!((x - y).abs() < 1e-6);
        }
        for (x, y) in params(&a.critic).iter().zip(params(&b.critic)) {
            assert!((x - y).abs() < 1e-6);
        }
    }

    /// Four rows sampled from `ac`'s current policy (ratio 1 at the first step), with advantages
    /// of both signs and their returns filled.
    fn four_rows(ac: &ActorCritic<GaussianActor>) -> Samples {
        let actor_obs = vec![
            0.3, -0.2, 0.5, -0.4, 0.1, 0.9, 0.7, 0.7, -0.6, 0.0, -0.3, 0.2,
        ];
        let actions = vec![0.4, -0.1, -0.5, 0.3, 0.2, 0.2, -0.3, -0.6];
        let (mean, log_std) = ac.mean_action(&actor_obs, 4).unwrap();
        let log_prob = (0..4)
            .map(|r| {
                let at = r * 2..r * 2 + 2;
                dist::gaussian_log_prob_cpu(&mean[at.clone()], &log_std, &actions[at]) as f32
            })
            .collect();
        Samples {
            actor_dim: 3,
            critic_dim: 3,
            action_dim: 2,
            critic_obs: actor_obs.clone(),
            actor_obs,
            actions,
            log_prob,
            value: vec![0.0; 4],
            advantage: vec![1.0, -0.5, 0.8, -1.2],
            returns: vec![1.0, -0.5, 0.8, -1.2],
        }
    }

    // The first step starts at ratio 1 (KL 0); the second, after a step at rate 1e-2, is far
    // past 1.5 × 1e-6. So a five-epoch update with that target stops after two steps: the same
    // parameters as two epochs without it, not those of five.
    #[test]
    fn target_kl_stops_the_update_after_the_step_that_crosses_it() {
        let with = |epochs, target_kl| PpoConfig {
            lr_actor: 1e-2,
            lr_critic: 1e-2,
            epochs,
            minibatch: 4,
            target_kl,
            ..PpoConfig::default()
        };
        let trained = |cfg: &PpoConfig| {
            let mut ac = learner();
            let samples = four_rows(&ac);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
            ac.train(&samples, cfg, &mut rng, 0).unwrap();
            params(&ac.actor)
        };
        let stopped = trained(&with(5, Some(1e-6)));
        assert_eq!(stopped, trained(&with(2, None)));
        assert_ne!(stopped, trained(&with(5, None)));
        assert_eq!(trained(&with(5, Some(1e9))), trained(&with(5, None)));
    }

    // With zero advantages the surrogate has no gradient: the mean regularizer alone moves the
    // Gaussian's mean, and only towards zero; without it the actor does not move.
    #[test]
    fn the_mean_regularizer_pulls_the_mean_towards_zero() {
        let obs = [0.3, -0.2, 0.5];
        let norm = |ac: &mut ActorCritic<GaussianActor>| {
            let (mean, _) = ac.mean_action(&obs, 1).unwrap();
            mean.iter().map(|m| m * m).sum::<f32>()
        };
        let mut ac = learner();
        let before = params(&ac.actor);
        let still = one_row(&ac, 0.0, 0.0);
        ac.update_minibatch(&still, &actor_only(), 0).unwrap();
        assert_eq!(
            params(&ac.actor),
            before,
            "mean_reg 0 and A = 0 change nothing"
        );
        // Move the mean away from zero, towards the row's action (0.4, −0.1).
        for _ in 0..30 {
            let towards = one_row(&ac, 0.0, 1.0);
            ac.update_minibatch(&towards, &actor_only(), 0).unwrap();
        }
        let start = norm(&mut ac);
        assert!(start > 0.01, "the mean moved: {start}");
        let cfg = PpoConfig {
            mean_reg: 1.0,
            lr_actor: 1e-3,
            ..actor_only()
        };
        for _ in 0..50 {
            ac.update_minibatch(&one_row(&ac, 0.0, 0.0), &cfg, 0)
                .unwrap();
        }
        let end = norm(&mut ac);
        assert!(end < 0.5 * start, "{start} -> {end}");
    }

    // `power_mean_reg` weighs the first dimension alone: with `mean_reg` 0 it pulls the first
    // mean towards zero from where the advantage moved it; set equal to `mean_reg` it changes
    // no bit of the update.
    #[test]
    fn the_power_regularizer_weighs_the_first_dimension() {
        let obs = [0.3, -0.2, 0.5];
        let mut ac = learner();
        for _ in 0..30 {
            let towards = one_row(&ac, 0.0, 1.0);
            ac.update_minibatch(&towards, &actor_only(), 0).unwrap();
        }
        let first =
            |ac: &mut ActorCritic<GaussianActor>| ac.mean_action(&obs, 1).unwrap().0[0].powi(2);
        let start = first(&mut ac);
        assert!(start > 0.01, "the mean moved: {start}");
        let (mut same, mut plain) = (ac.clone(), ac.clone());
        let cfg = PpoConfig {
            power_mean_reg: Some(1.0),
            lr_actor: 1e-3,
            ..actor_only()
        };
        for _ in 0..50 {
            ac.update_minibatch(&one_row(&ac, 0.0, 0.0), &cfg, 0)
                .unwrap();
        }
        let end = first(&mut ac);
        assert!(end < 0.5 * start, "{start} -> {end}");
        let with = |power_mean_reg| PpoConfig {
            mean_reg: 1.0,
            power_mean_reg,
            ..cfg.clone()
        };
        same.update_minibatch(&one_row(&same, 0.0, 0.0), &with(Some(1.0)), 0)
            .unwrap();
        plain
            .update_minibatch(&one_row(&plain, 0.0, 0.0), &with(None), 0)
            .unwrap();
        assert_eq!(params(&same.actor), params(&plain.actor));
    }

    // The norm over all tensors is brought down to the limit, every tensor scaled alike.
    #[test]
    fn non_finite_loss_is_reported_with_level_and_network() {
        let mut ac = learner();
        let mut mb = one_row(&ac, 0.0, 1.0);
        mb.returns = vec![f32::NAN];
        let e = ac
            .update_minibatch(&mb, &PpoConfig::default(), 7)
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "non-finite loss in the test level's critic network at episode 7"
        );
    }
}
