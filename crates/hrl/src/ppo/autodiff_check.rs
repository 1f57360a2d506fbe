//! The hand-written gradients against burn's autodiff: the same PPO losses written on burn's
//! tensors (as the learner computed them before it ran on plain buffers), differentiated by
//! burn, compared parameter by parameter with [`ActorCritic`]'s own gradients.

use burn::tensor::{Tensor, TensorData};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::policy::DensePolicy;
use super::reference::{PolicyNet, ScoreBatch};
use crate::backend::Backend;
use crate::grad::{assert_close, gradients_of};
use crate::minibatch::Minibatch;
use crate::nets::{BernoulliActor, Critic, GaussianActor};
use crate::ppo::{ActorCritic, PpoConfig};

/// Every settings term switched on, the clip ranges narrow enough that some rows are clipped.
fn config() -> PpoConfig {
    PpoConfig {
        entropy_coef: 0.05,
        value_coef: 0.7,
        mean_reg: 0.3,
        power_mean_reg: Some(2.0),
        clip: 0.1,
        value_clip: 0.05,
        ..PpoConfig::default()
    }
}

/// The total loss of `mb` on burn's tensors: clipped surrogate − c_H·entropy + c_V·value loss +
/// the regularizers.
fn burn_loss<P: PolicyNet>(
    actor: &P,
    critic: &Critic,
    mb: &Minibatch,
    cfg: &PpoConfig,
) -> Tensor<1> {
    let d = Backend::Flex.device();
    let rows = mb.rows;
    let t2 =
        |v: &[f32]| Tensor::<2>::from_data(TensorData::new(v.to_vec(), [rows, v.len() / rows]), &d);
    let t1 = |v: &[f32]| Tensor::<1>::from_data(TensorData::new(v.to_vec(), [rows]), &d);
    let active = mb.mask.iter().map(|&m| m as f64).sum::<f64>();
    let mask = t1(&mb.mask);
    let s = actor.score(ScoreBatch {
        obs: t2(&mb.actor_obs),
        actions: t2(&mb.actions),
        mask: mask.clone(),
        active,
    });
    let adv = t1(&mb.advantages);
    let ratio = (s.log_prob - t1(&mb.old_log_prob)).exp();
    let surr1 = ratio.clone() * adv.clone();
    let surr2 = ratio.clamp(1.0 - cfg.clip, 1.0 + cfg.clip) * adv;
    let surrogate = (surr1.min_pair(surr2) * mask.clone())
        .sum()
        .div_scalar(-active);
    let values = critic.value(t2(&mb.critic_obs));
    let (old, returns) = (t1(&mb.old_values), t1(&mb.returns));
    let clipped = old.clone() + (values.clone() - old).clamp(-cfg.value_clip, cfg.value_clip);
    let raw = (values - returns.clone()).square();
    let cut = (clipped - returns).square();
    let value = (raw.max_pair(cut) * mask).sum().div_scalar(2.0 * active);
    let mut total =
        surrogate - s.entropy.mul_scalar(cfg.entropy_coef) + value.mul_scalar(cfg.value_coef);
    if let Some(m) = s.mean_square.filter(|_| cfg.mean_reg > 0.0) {
        total = total + m.mul_scalar(cfg.mean_reg);
    }
    if let (Some(w), Some(m)) = (cfg.power_mean_reg, s.first_square) {
        total = total + m.mul_scalar(w - cfg.mean_reg);
    }
    total
}

/// Uniform values in [−`scale`, `scale`).
pub(super) fn random(n: usize, scale: f32, rng: &mut ChaCha8Rng) -> Vec<f32> {
    (0..n).map(|_| rng.random_range(-scale..scale)).collect()
}

/// A minibatch of `rows` rows (the last two padding) whose old log-probabilities sit near the
/// current ones, so that ratios fall on both sides of the clip range.
fn minibatch<P: DensePolicy>(
    ac: &ActorCritic<P>,
    rows: usize,
    log_prob: impl Fn(&ActorCritic<P>, &[f32], &[f32]) -> Vec<f64>,
    actions: Vec<f32>,
    rng: &mut ChaCha8Rng,
) -> Minibatch {
    let actor_obs = random(rows * ac.actor.input_dim(), 1.5, rng);
    let lp = log_prob(ac, &actor_obs, &actions);
    let mut mask = vec![1.0; rows];
    mask[rows - 2..].fill(0.0);
    Minibatch {
        rows,
        critic_obs: random(rows * ac.critic.input_dim(), 1.5, rng),
        actions,
        old_log_prob: lp
            .iter()
            .map(|l| (l + rng.random_range(-0.3..0.3)) as f32)
            .collect(),
        advantages: random(rows, 2.0, rng),
        returns: random(rows, 1.0, rng),
        old_values: random(rows, 1.0, rng),
        mask,
        actor_obs,
    }
}

/// The three gradients of the dense learner against burn's, for an actor built like `make`.
fn check<P: DensePolicy + PolicyNet>(
    ac: &mut ActorCritic<P>,
    actor: &P,
    critic: &Critic,
    mb: &Minibatch,
) {
    let cfg = config();
    let [actor_grads, head_grads, critic_grads] = ac.gradients(mb, &cfg);
    let mut burn_grads = burn_loss(actor, critic, mb, &cfg).backward();
    let want_actor = gradients_of(actor, &mut burn_grads);
    let want_critic = gradients_of(critic, &mut burn_grads);
    let (net, head) = want_actor.split_at(actor_grads.len());
    assert_close("actor network", &actor_grads, net);
    assert_close("actor head", &head_grads, head);
    assert_close("critic", &critic_grads, &want_critic);
    assert!(actor_grads.iter().any(|g| *g != 0.0) && critic_grads.iter().any(|g| *g != 0.0));
}

#[test]
fn the_gaussian_learners_gradients_are_burns_with_and_without_the_state_dependent_power_std() {
    // The last two start each offset row's log σ at the ceiling, so that some rows are clamped
    // (the floor takes the same path).
    let cases = [
        (0, -0.3),
        (1, -0.3),
        (3, -0.3),
        (1, crate::dist::ROW_LOG_STD_MAX),
        (3, crate::dist::ROW_LOG_STD_MAX),
    ];
    for (state_std, first_log_std) in cases {
        let device = Backend::Flex.device();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let log_std_init = [first_log_std as f64, 0.2, 0.0];
        let actor = GaussianActor::with_state_std(
            7,
            &[16, 12],
            &log_std_init,
            state_std,
            &mut rng,
            &device,
        );
        let critic = Critic::new(9, &[16, 8], &mut rng, &device);
        let mut ac =
            ActorCritic::new(actor.clone(), critic.clone(), &config(), device, "test").unwrap();
        let rows = 40;
        let actions = random(rows * 3, 1.0, &mut rng);
        let log_prob = |ac: &ActorCritic<GaussianActor>, obs: &[f32], acts: &[f32]| {
            let (mean, ls) = ac.mean_action(obs, rows).unwrap();
            (0..rows)
                .map(|r| {
                    let row = r * 3..r * 3 + 3;
                    crate::dist::gaussian_log_prob(&mean[row.clone()], &ls[row.clone()], &acts[row])
                })
                .collect()
        };
        let mb = minibatch(&ac, rows, log_prob, actions, &mut rng);
        if state_std > 0 && first_log_std != -0.3 {
            let (_, ls) = ac.mean_action(&mb.actor_obs, rows).unwrap();
            let clamped = ls
                .iter()
                .step_by(3)
                .filter(|&&l| l == first_log_std)
                .count();
            assert!(
                clamped > 0 && clamped < rows,
                "{clamped} of {rows} rows clamped"
            );
        }
        check(&mut ac, &actor, &critic, &mb);
    }
}

#[test]
fn the_selectors_gradients_are_burns_with_and_without_the_prior() {
    for prior_logit in [0.0, 1.5] {
        let device = Backend::Flex.device();
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let actor = BernoulliActor::new(8, &[16], 4, prior_logit, &mut rng, &device);
        let critic = Critic::new(8, &[12], &mut rng, &device);
        let mut ac =
            ActorCritic::new(actor.clone(), critic.clone(), &config(), device, "test").unwrap();
        let rows = 30;
        let actions: Vec<f32> = (0..rows * 4)
            .map(|_| rng.random_range(0..2) as f32)
            .collect();
        let log_prob = |ac: &ActorCritic<BernoulliActor>, obs: &[f32], acts: &[f32]| {
            let logits = ac.logits(obs, rows).unwrap();
            let bits: Vec<bool> = acts.iter().map(|a| *a > 0.5).collect();
            (0..rows)
                .map(|r| {
                    crate::dist::bernoulli_log_prob(
                        &logits[r * 4..r * 4 + 4],
                        &bits[r * 4..r * 4 + 4],
                    )
                })
                .collect()
        };
        let mut mb = minibatch(&ac, rows, log_prob, actions, &mut rng);
        // The prior's choices are the last four inputs, 0 or 1.
        for r in 0..rows {
            for j in 0..4 {
                mb.actor_obs[r * 8 + 4 + j] = ((r + j) % 2) as f32;
            }
        }
        check(&mut ac, &actor, &critic, &mb);
    }
}
