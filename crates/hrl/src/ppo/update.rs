//! PPO's update of an [`ActorCritic`]: one minibatch step (its shards' passes, the summed
//! gradients clipped to a global norm, an Adam step per network) and the full update over
//! shuffled minibatches of a level's samples.

use rand::Rng;
use rand::seq::SliceRandom;

use super::heads::Head;
use super::minibatch::{Minibatch, normalize_advantages};
use super::policy::DensePolicy;
use super::shard::{Applied, Gather, Source, shard_ranges};
use super::{ActorCritic, PpoConfig};
use crate::buffer::Samples;
use crate::error::Result;
use crate::nets::adam::clip_global_norm;
use crate::stats::{UpdateStats, explained_variance};

impl<P: DensePolicy> ActorCritic<P> {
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
    /// the value normalizer and normalizes the advantages (each unless `cfg` turns it off; a
    /// normalizer never fed stays the identity), then runs `cfg.epochs` passes of
    /// shuffled minibatches ([`PpoConfig::minibatch_ranges`]).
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
        if cfg.normalize_values {
            self.value_norm.update(&samples.returns);
        }
        let mut adv = samples.advantage.clone();
        if cfg.normalize_advantages {
            let all = vec![true; adv.len()];
            normalize_advantages(&mut adv, &all);
        }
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
        let ranges = cfg.minibatch_ranges(n);
        for _ in 0..cfg.epochs {
            order.shuffle(rng);
            for chunk in ranges.iter().map(|r| &order[r.clone()]) {
                let gather = Gather {
                    samples,
                    idx: chunk,
                    adv: &adv,
                    returns: &returns,
                    old_values: &old_values,
                };
                stats.push(self.step(Source::Gather(gather), cfg, episode)?);
            }
        }
        let mut mean = UpdateStats::mean(&stats);
        mean.explained_var = Some(explained_variance(&samples.value, &samples.returns));
        let faults = self.faults();
        let actor_ok =
            all_finite_values(&self.actor.params) && all_finite_values(self.head.params());
        faults.finite(actor_ok, "actor", episode)?;
        faults.finite(all_finite_values(&self.critic.params), "critic", episode)?;
        Ok(mean)
    }
}

/// Whether every value is finite.
fn all_finite_values(values: &[f32]) -> bool {
    values.iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::Backend;
    use crate::dist;
    use crate::nets::{Critic, DenseNet, GaussianActor};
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
        ActorCritic::new(actor, critic, &PpoConfig::default(), device, "test").unwrap()
    }

    /// One row whose log-probability under the current policy is shifted by `log_ratio`
    /// relative to `old_log_prob`.
    fn one_row(ac: &ActorCritic<GaussianActor>, log_ratio: f64, advantage: f32) -> Minibatch {
        let obs = vec![0.3, -0.2, 0.5];
        let action = vec![0.4, -0.1];
        let (mean, log_std) = ac.mean_action(&obs, 1).unwrap();
        let lp = dist::gaussian_log_prob(&mean, &log_std, &action);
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

    /// Eight rows whose log-probabilities are the current policy's, with advantages
    /// `scale × (−1.75, −1.25, …, 1.75)` and returns of 3 ± 1.
    fn eight_rows(ac: &ActorCritic<GaussianActor>, scale: f64) -> Samples {
        let mut s = Samples {
            actor_dim: 3,
            critic_dim: 3,
            action_dim: 2,
            ..Samples::default()
        };
        for i in 0..8 {
            let x = i as f32 / 8.0;
            let obs = [x, 0.5 - x, 0.2];
            let action = [0.3 - x, x];
            let (mean, log_std) = ac.mean_action(&obs, 1).unwrap();
            s.actor_obs.extend(obs);
            s.critic_obs.extend(obs);
            s.actions.extend(action);
            s.log_prob
                .push(dist::gaussian_log_prob(&mean, &log_std, &action) as f32);
            s.value.push(0.0);
            s.advantage.push(scale * (i as f64 - 3.5) / 2.0);
            s.returns.push(3.0 + if i % 2 == 0 { 1.0 } else { -1.0 });
        }
        s
    }

    /// The actor's parameters after one full update on `eight_rows(scale)`.
    fn actor_after_update(cfg: &PpoConfig, scale: f64) -> Vec<f32> {
        let mut ac = learner();
        let samples = eight_rows(&ac, scale);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        ac.train(&samples, cfg, &mut rng, 0).unwrap();
        params(&ac.actor)
    }

    /// The largest absolute difference between two parameter vectors.
    fn largest_gap(a: &[f32], b: &[f32]) -> f32 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f32::max)
    }

    // Normalized advantages make the actor's update blind to their scale; with
    // `normalize_advantages` off, ten times the advantages move the actor elsewhere.
    #[test]
    fn advantage_normalization_can_be_turned_off() {
        let on = PpoConfig {
            minibatch: 4,
            epochs: 2,
            ..actor_only()
        };
        let gap = largest_gap(
            &actor_after_update(&on, 1.0),
            &actor_after_update(&on, 10.0),
        );
        assert!(gap < 1e-6, "normalized: {gap}");
        let off = PpoConfig {
            normalize_advantages: false,
            ..on
        };
        let gap = largest_gap(
            &actor_after_update(&off, 1.0),
            &actor_after_update(&off, 10.0),
        );
        assert!(gap > 1e-4, "unnormalized: {gap}");
    }

    // With `normalize_values` off the value normalizer is never fed: the critic's outputs are
    // the values themselves; on, an update moves its statistics towards the returns.
    #[test]
    fn value_normalization_can_be_turned_off() {
        let obs = [0.1, 0.2, 0.3];
        for (normalize_values, moved) in [(true, true), (false, false)] {
            let cfg = PpoConfig {
                normalize_values,
                ..PpoConfig::default()
            };
            let mut ac = learner();
            let samples = eight_rows(&ac, 1.0);
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
            ac.train(&samples, &cfg, &mut rng, 0).unwrap();
            assert_eq!(ac.value_norm.stats() != (0.0, 1.0), moved);
            let mut acts = crate::nets::dense::Activations::default();
            ac.critic.forward(&obs, 1, &mut acts);
            let raw = acts.output()[0] as f64;
            let value = ac.values(&obs, 1).unwrap()[0];
            assert_eq!(value == raw, !moved, "{value} against the raw {raw}");
        }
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
