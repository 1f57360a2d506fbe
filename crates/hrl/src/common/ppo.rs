//! Clipped PPO for one actor–critic pair: the clipped surrogate, the clipped value loss, the
//! entropy bonus, global-norm gradient clipping, separate Adam optimizers for actor and critic,
//! and advantage normalization over active rows only. Both levels of H-MAPPO use it: the
//! central AUV with a Bernoulli actor, the AUVs (MAPPO) with a shared Gaussian actor and a
//! centralized critic.

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::tensor::{Device, Tensor, TensorData};
use serde::{Deserialize, Serialize};

use rand::Rng;
use rand::seq::SliceRandom;

use crate::buffer::Samples;
use crate::dist;
use crate::error::Result;
use crate::grad::{Faults, clip_global_norm};
use crate::minibatch::{Minibatch, fill_minibatch, normalize_advantages};
use crate::nets::{BernoulliActor, Critic, GaussianActor};
use crate::policy::{PolicyNet, ScoreBatch};
use crate::stats::{UpdateStats, explained_variance};
use crate::tensor_io::read_f32;
use crate::valuenorm::ValueNorm;

/// PPO hyperparameters of one level.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Actor learning rate (Table II: 3e-5; 3e-4 here, see `docs/ALGORITHMS.md`).
    pub lr_actor: f64,
    /// Critic learning rate (Table II: 5e-5; 5e-4 here).
    pub lr_critic: f64,
    /// Clip range ε of the ratio (Table II: 0.2).
    pub clip: f64,
    /// Clip range of the value update, in normalized units (0.2).
    pub value_clip: f64,
    /// Weight of the entropy bonus.
    pub entropy_coef: f64,
    /// Weight of the value loss.
    pub value_coef: f64,
    /// Weight of the residual's squared norm in the actor loss (0: none): the Gaussian's mean
    /// (with the flight prior, a residual on the heuristic's action) or the selector network's
    /// logits (with the team prior, a residual on the heuristic's team). It pulls the policy back
    /// towards the prior where the reward does not push it away (see `docs/ALGORITHMS.md`).
    pub mean_reg: f64,
    /// The AUVs' level only: the regularizer's weight on the raw power (the Gaussian's first
    /// dimension) in place of `mean_reg`, which then weighs the thrust alone; absent:
    /// `mean_reg` on every dimension. Measured: a free power residual uploads slower than the
    /// heuristic and costs η; held at 10, it does not (see `docs/ALGORITHMS.md`, "The power's
    /// residual").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub power_mean_reg: Option<f64>,
    /// Largest global gradient norm of each network (10, as the official MAPPO code).
    pub max_grad_norm: f64,
    /// Passes over the batch per update.
    pub epochs: usize,
    /// Rows per minibatch.
    pub minibatch: usize,
    /// Adam ε (1e-5).
    pub adam_eps: f64,
}

impl Default for PpoConfig {
    fn default() -> Self {
        Self {
            lr_actor: 3e-4,
            lr_critic: 5e-4,
            clip: 0.2,
            value_clip: 0.2,
            entropy_coef: 0.01,
            value_coef: 1.0,
            mean_reg: 0.0,
            power_mean_reg: None,
            max_grad_norm: 10.0,
            epochs: 5,
            minibatch: 512,
            adam_eps: 1e-5,
        }
    }
}

impl PpoConfig {
    /// This configuration with both learning rates multiplied by `scale` (the schedule of
    /// `TrainConfig::lr_scale`).
    pub fn with_lr_scale(&self, scale: f64) -> Self {
        Self {
            lr_actor: self.lr_actor * scale,
            lr_critic: self.lr_critic * scale,
            ..self.clone()
        }
    }
}

/// The tensors of one minibatch's losses: those to minimize and the detached diagnostics.
struct Losses {
    actor: Tensor<1>,
    critic: Tensor<1>,
    entropy: Tensor<1>,
    kl_sum: Tensor<1>,
    clipped_sum: Tensor<1>,
    total: Tensor<1>,
}

/// An actor–critic pair with its optimizers and value normalizer.
#[derive(Clone)]
pub struct ActorCritic<P: PolicyNet> {
    /// The policy (on the autodiff device).
    pub actor: P,
    /// The value network (on the autodiff device).
    pub critic: Critic,
    /// Adam for the actor.
    pub actor_opt: ModuleOptimizer,
    /// Adam for the critic.
    pub critic_opt: ModuleOptimizer,
    /// Normalizer of the critic's targets.
    pub value_norm: ValueNorm,
    infer_actor: P,
    infer_critic: Critic,
    device: Device,
    level: &'static str,
}

/// Debiasing weight of the value normalizer's moving averages.
pub const VALUE_NORM_BETA: f64 = 0.99999;

impl<P: PolicyNet> ActorCritic<P> {
    /// Wraps freshly built networks on the autodiff `device`. `level` names the level in errors.
    pub fn new(
        actor: P,
        critic: Critic,
        cfg: &PpoConfig,
        device: Device,
        level: &'static str,
    ) -> Self {
        let adam = AdamConfig::new().with_epsilon(cfg.adam_eps as f32);
        Self {
            infer_actor: actor.valid(),
            infer_critic: critic.valid(),
            actor,
            critic,
            actor_opt: adam.init(),
            critic_opt: adam.init(),
            value_norm: ValueNorm::new(VALUE_NORM_BETA),
            device,
            level,
        }
    }

    /// The inference copy of the actor (no autodiff), refreshed after every update.
    pub fn policy(&self) -> &P {
        &self.infer_actor
    }

    /// Values of critic inputs `states` (`rows × dim`), de-normalized.
    pub fn values(&self, states: &[f32], rows: usize) -> Result<Vec<f64>> {
        let dim = states.len() / rows.max(1);
        let device = self.device.clone().inner();
        let x = Tensor::<2>::from_data(TensorData::new(states.to_vec(), [rows, dim]), &device);
        let v = read_f32(self.infer_critic.value(x), "critic value")?;
        Ok(v.into_iter()
            .map(|x| self.value_norm.denormalize(x as f64))
            .collect())
    }

    /// The non-autodiff device for inference inputs.
    pub fn inference_device(&self) -> Device {
        self.device.clone().inner()
    }

    /// Refreshes the inference copies after the networks changed (an update or a load).
    pub fn sync_inference(&mut self) {
        self.infer_actor = self.actor.valid();
        self.infer_critic = self.critic.valid();
    }

    /// One gradient step on `mb` for both networks. `episode` goes into error messages.
    pub fn update_minibatch(
        &mut self,
        mb: &Minibatch,
        cfg: &PpoConfig,
        episode: usize,
    ) -> Result<UpdateStats> {
        let active: f64 = mb.mask.iter().map(|&m| m as f64).sum::<f64>().max(1.0);
        let l = self.losses(mb, cfg, active);
        // Diagnostics, detached and read back in one transfer.
        let diag = Tensor::cat(
            vec![
                l.actor.clone().detach(),
                l.critic.clone().detach(),
                l.entropy,
                l.kl_sum,
                l.clipped_sum,
            ],
            0,
        );
        let d = read_f32(diag, "update diagnostics")?;
        let [actor_loss_v, critic_loss_v, entropy_v, kl_sum, clipped_sum] =
            [0, 1, 2, 3, 4].map(|i| d.get(i).copied().unwrap_or(f32::NAN) as f64);
        let faults = self.faults();
        faults.loss(actor_loss_v, "actor", episode)?;
        faults.loss(critic_loss_v, "critic", episode)?;
        let (actor_norm, critic_norm) = self.step(l.total, cfg, episode)?;
        Ok(UpdateStats {
            actor_loss: actor_loss_v,
            critic_loss: critic_loss_v,
            entropy: Some(entropy_v),
            approx_kl: Some(kl_sum / active),
            clip_frac: Some(clipped_sum / active),
            actor_grad_norm: actor_norm,
            critic_grad_norm: critic_norm,
            // A property of the whole batch: `train` sets it.
            explained_var: None,
            ..UpdateStats::default()
        })
    }

    /// The clipped surrogate, the clipped value loss, the entropy and the diagnostics of `mb`
    /// (`active` real rows).
    fn losses(&self, mb: &Minibatch, cfg: &PpoConfig, active: f64) -> Losses {
        let rows = mb.rows;
        let d = &self.device;
        let t2 = |v: &[f32]| {
            let cols = v.len() / rows;
            Tensor::<2>::from_data(TensorData::new(v.to_vec(), [rows, cols]), d)
        };
        let t1 = |v: &[f32]| Tensor::<1>::from_data(TensorData::new(v.to_vec(), [rows]), d);
        let mask = t1(&mb.mask);
        let scores = self.actor.score(ScoreBatch {
            obs: t2(&mb.actor_obs),
            actions: t2(&mb.actions),
            mask: mask.clone(),
            active,
        });
        let (log_prob, entropy) = (scores.log_prob, scores.entropy);
        let adv = t1(&mb.advantages);
        let log_ratio = log_prob - t1(&mb.old_log_prob);
        let ratio = log_ratio.clone().exp();
        let surr1 = ratio.clone() * adv.clone();
        let surr2 = ratio.clone().clamp(1.0 - cfg.clip, 1.0 + cfg.clip) * adv;
        let actor = (surr1.min_pair(surr2) * mask.clone())
            .sum()
            .div_scalar(-active);
        let values = self.critic.value(t2(&mb.critic_obs));
        let old_values = t1(&mb.old_values);
        let returns = t1(&mb.returns);
        let clipped = old_values.clone()
            + (values.clone() - old_values).clamp(-cfg.value_clip, cfg.value_clip);
        let loss_raw = (values - returns.clone()).square();
        let loss_clip = (clipped - returns).square();
        let critic = (loss_raw.max_pair(loss_clip) * mask.clone())
            .sum()
            .div_scalar(2.0 * active);
        let mut total = actor.clone() - entropy.clone().mul_scalar(cfg.entropy_coef)
            + critic.clone().mul_scalar(cfg.value_coef);
        if let Some(m) = scores.mean_square.filter(|_| cfg.mean_reg > 0.0) {
            total = total + m.mul_scalar(cfg.mean_reg);
        }
        if let (Some(w), Some(m)) = (cfg.power_mean_reg, scores.first_square) {
            total = total + m.mul_scalar(w - cfg.mean_reg);
        }
        let ratio_d = ratio.detach();
        let kl = ((ratio_d.clone() - 1.0) - log_ratio.detach()) * mask.clone();
        let clipped_rows = (ratio_d.sub_scalar(1.0).abs().greater_elem(cfg.clip).float()) * mask;
        Losses {
            actor,
            critic,
            entropy: entropy.detach(),
            kl_sum: kl.sum(),
            clipped_sum: clipped_rows.sum(),
            total,
        }
    }

    /// Backpropagates `total`, clips each network's gradients by their global norm and steps
    /// both optimizers; returns the norms before clipping.
    fn step(&mut self, total: Tensor<1>, cfg: &PpoConfig, episode: usize) -> Result<(f64, f64)> {
        let faults = self.faults();
        let mut grads = total.backward();
        let actor_grads = GradientsParams::from_module(&mut grads, &self.actor);
        let critic_grads = GradientsParams::from_module(&mut grads, &self.critic);
        let (actor_grads, actor_norm) =
            clip_global_norm(actor_grads, &self.actor, cfg.max_grad_norm);
        let (critic_grads, critic_norm) =
            clip_global_norm(critic_grads, &self.critic, cfg.max_grad_norm);
        faults.gradient(actor_norm, "actor", episode)?;
        faults.gradient(critic_norm, "critic", episode)?;
        self.actor = self
            .actor_opt
            .step(cfg.lr_actor, self.actor.clone(), actor_grads);
        self.critic = self
            .critic_opt
            .step(cfg.lr_critic, self.critic.clone(), critic_grads);
        Ok((actor_norm, critic_norm))
    }

    /// A full PPO update on `samples` (advantages and returns filled): folds the returns into
    /// the value normalizer, normalizes the advantages, then runs `cfg.epochs` passes of
    /// shuffled minibatches of `cfg.minibatch` rows. Returns the mean statistics.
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
        let mut mb = Minibatch::default();
        for _ in 0..cfg.epochs {
            order.shuffle(rng);
            for chunk in order.chunks(cfg.minibatch.max(1)) {
                fill_minibatch(&mut mb, samples, chunk, &adv, &returns, &old_values);
                stats.push(self.update_minibatch(&mb, cfg, episode)?);
            }
        }
        let mut mean = UpdateStats::mean(&stats);
        mean.explained_var = Some(explained_variance(&samples.value, &samples.returns));
        let faults = self.faults();
        faults.parameters(&self.actor, "actor", episode)?;
        faults.parameters(&self.critic, "critic", episode)?;
        self.sync_inference();
        Ok(mean)
    }

    /// This learner's error reporter.
    fn faults(&self) -> Faults {
        Faults { level: self.level }
    }
}

impl ActorCritic<GaussianActor> {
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
        let (mean, log_std) = self.mean_action(obs, rows)?;
        let dim = log_std.len();
        actions.resize(rows * dim, 0.0);
        log_probs.clear();
        for r in 0..rows {
            let out = &mut actions[r * dim..(r + 1) * dim];
            log_probs.push(dist::sample_gaussian(
                &mean[r * dim..(r + 1) * dim],
                &log_std,
                rng,
                out,
            ));
        }
        Ok(())
    }

    /// The policy's mean action per row and its log-std (for deterministic evaluation).
    pub fn mean_action(&self, obs: &[f32], rows: usize) -> Result<(Vec<f32>, Vec<f32>)> {
        let dim = obs.len() / rows.max(1);
        let x = Tensor::<2>::from_data(
            TensorData::new(obs.to_vec(), [rows, dim]),
            &self.inference_device(),
        );
        let mean = read_f32(self.infer_actor.mean(x), "actor mean")?;
        let log_std = read_f32(self.infer_actor.log_std.val(), "actor log-std")?;
        Ok((mean, log_std))
    }
}

impl ActorCritic<BernoulliActor> {
    /// Logits per row of `obs` (`rows × obs_dim`), `rows × choices`.
    pub fn logits(&self, obs: &[f32], rows: usize) -> Result<Vec<f32>> {
        let dim = obs.len() / rows.max(1);
        let x = Tensor::<2>::from_data(
            TensorData::new(obs.to_vec(), [rows, dim]),
            &self.inference_device(),
        );
        read_f32(self.infer_actor.logits(x), "selector logits")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::Backend;
    use burn::module::{ModuleVisitor, Param};
    use rand::SeedableRng;

    struct Flatten(Vec<f32>);

    impl ModuleVisitor for Flatten {
        fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
            self.0
                .extend(param.val().into_data().try_to_vec::<f32>().unwrap());
        }
    }

    fn params<M: Module>(m: &M) -> Vec<f32> {
        let mut f = Flatten(Vec::new());
        m.visit(&mut f);
        f.0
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

    // With zero advantages the surrogate has no gradient: the mean regularizer alone moves the
    // Gaussian's mean, and only towards zero; without it the actor does not move.
    #[test]
    fn the_mean_regularizer_pulls_the_mean_towards_zero() {
        let obs = [0.3, -0.2, 0.5];
        let norm = |ac: &mut ActorCritic<GaussianActor>| {
            ac.sync_inference();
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
        let first = |ac: &mut ActorCritic<GaussianActor>| {
            ac.sync_inference();
            ac.mean_action(&obs, 1).unwrap().0[0].powi(2)
        };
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
