//! Each head on its own against burn: the loss values a head returns (surrogate, entropy,
//! regularizer, the KL and clip counts, the value loss) and the gradient it writes on the
//! network's output and its own parameters, against the same formula on burn's tensors
//! (`reference.rs`) differentiated by burn's autodiff. `autodiff_check.rs` checks them again
//! through whole networks.

use burn::tensor::{Tensor, TensorData};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::PpoConfig;
use super::autodiff_check::random;
use super::heads::{self, ActorTerms, HeadPass};
use super::minibatch::Minibatch;
use super::reference::{
    tensor_bernoulli_entropy, tensor_bernoulli_log_prob, tensor_categorical_entropy,
    tensor_categorical_log_prob, tensor_gaussian_entropy, tensor_gaussian_log_prob,
};
use crate::backend::Backend;
use crate::grad::assert_close;

const ROWS: usize = 12;

/// Every term on, the clip ranges narrow enough that rows fall on both sides.
fn config() -> PpoConfig {
    PpoConfig {
        entropy_coef: 0.05,
        mean_reg: 0.3,
        power_mean_reg: Some(2.0),
        clip: 0.1,
        value_clip: 0.05,
        ..PpoConfig::default()
    }
}

/// A minibatch of `ROWS` rows (the last two padding) with `actions` of width `width` and
/// `obs_width` actor inputs; the old log-probabilities are filled by the caller.
fn minibatch(actions: Vec<f32>, obs_width: usize, rng: &mut ChaCha8Rng) -> Minibatch {
    let mut mask = vec![1.0; ROWS];
    mask[ROWS - 2..].fill(0.0);
    Minibatch {
        rows: ROWS,
        actor_obs: random(ROWS * obs_width, 1.0, rng),
        critic_obs: Vec::new(),
        actions,
        old_log_prob: vec![0.0; ROWS],
        advantages: random(ROWS, 2.0, rng),
        returns: random(ROWS, 1.0, rng),
        old_values: random(ROWS, 1.0, rng),
        mask,
    }
}

fn t1(v: &[f32]) -> Tensor<1> {
    Tensor::from_data(
        TensorData::new(v.to_vec(), [v.len()]),
        &Backend::Flex.device(),
    )
}

fn t2(v: &[f32], cols: usize) -> Tensor<2> {
    let rows = v.len() / cols;
    Tensor::from_data(
        TensorData::new(v.to_vec(), [rows, cols]),
        &Backend::Flex.device(),
    )
}

fn value_of(t: Tensor<1>) -> f64 {
    t.into_data().try_to_vec::<f32>().unwrap()[0] as f64
}

fn values_of<const D: usize>(t: Tensor<D>) -> Vec<f32> {
    t.into_data().try_to_vec::<f32>().unwrap()
}

/// `got` within 1e-4 of `want` relative to the larger of 1 and |want|.
fn assert_near(what: &str, got: f64, want: f64) {
    assert!(
        (got - want).abs() <= 1e-4 * want.abs().max(1.0),
        "{what}: {got} vs burn's {want}"
    );
}

/// The surrogate's parts on burn's tensors from log-probabilities `log_prob` (`[ROWS]`): the
/// clipped surrogate, Σ ((r − 1) − ln r) and the clipped count over the masked rows.
fn burn_surrogate(log_prob: Tensor<1>, mb: &Minibatch, clip: f64) -> (Tensor<1>, f64, f64) {
    let active = mb.mask.iter().map(|&m| m as f64).sum::<f64>();
    let mask = t1(&mb.mask);
    let log_ratio = log_prob - t1(&mb.old_log_prob);
    let ratio = log_ratio.clone().exp();
    let adv = t1(&mb.advantages);
    let s1 = ratio.clone() * adv.clone();
    let s2 = ratio.clone().clamp(1.0 - clip, 1.0 + clip) * adv;
    let surrogate = (s1.min_pair(s2) * mask.clone()).sum().div_scalar(-active);
    let r = values_of(ratio);
    let lr = values_of(log_ratio);
    let kl: f64 = (0..ROWS)
        .map(|i| ((r[i] - 1.0 - lr[i]) * mb.mask[i]) as f64)
        .sum();
    let clipped: f64 = (0..ROWS)
        .filter(|&i| (r[i] - 1.0).abs() > clip as f32)
        .map(|i| mb.mask[i] as f64)
        .sum();
    (surrogate, kl, clipped)
}

/// The head's terms and gradients, and burn's: checks the surrogate, the KL and clip counts.
fn check_surrogate_parts(t: &ActorTerms, burn: (f64, f64, f64), clipped_some: bool) {
    assert_near("surrogate", t.surrogate, burn.0);
    assert_near("kl_sum", t.kl_sum, burn.1);
    assert_eq!(t.clipped_sum, burn.2, "clipped rows");
    assert!(!clipped_some || t.clipped_sum > 0.0, "some rows clipped");
}

/// Old log-probabilities near `log_prob` (ratios on both sides of the clip range).
fn jitter(log_prob: &[f32], rng: &mut ChaCha8Rng) -> Vec<f32> {
    log_prob
        .iter()
        .map(|l| l + rng.random_range(-0.3..0.3))
        .collect()
}

// The Gaussian head: log p from the mean and log σ, the clipped surrogate, the mean regularizer
// (the power's own weight on the first dimension); its gradients on the mean and on log σ; and
// the entropy bonus, its value and its gradient −c_H on each log σ.
#[test]
fn the_gaussian_heads_losses_and_gradients_are_burns() {
    let cfg = config();
    let mut rng = ChaCha8Rng::seed_from_u64(31);
    let dim = 3;
    let mean = random(ROWS * dim, 1.0, &mut rng);
    let log_std = vec![-0.3f32, 0.2, 0.0];
    let mut mb = minibatch(random(ROWS * dim, 1.5, &mut rng), 2, &mut rng);
    let lp = values_of(tensor_gaussian_log_prob(
        t2(&mean, dim),
        t1(&log_std),
        t2(&mb.actions, dim),
    ));
    mb.old_log_prob = jitter(&lp, &mut rng);
    let active = mb.mask.iter().map(|&m| m as f64).sum::<f64>();
    let (mut scratch, mut d_mean, mut d_log_std) =
        (Vec::new(), vec![0.0; mean.len()], vec![0.0; dim]);
    let t = heads::gaussian(
        &log_std,
        0,
        HeadPass {
            mb: &mb.all(),
            cfg: &cfg,
            active,
            output: &mean,
            scratch: &mut scratch,
            d_output: &mut d_mean,
            d_params: &mut d_log_std,
        },
    );
    let mean_t = t2(&mean, dim).require_grad();
    let log_std_t = t1(&log_std).require_grad();
    let log_prob =
        tensor_gaussian_log_prob(mean_t.clone(), log_std_t.clone(), t2(&mb.actions, dim));
    let (surrogate, kl, clipped) = burn_surrogate(log_prob, &mb, cfg.clip);
    let weights = t2(&[2.0f32, 0.3, 0.3], dim);
    let reg = ((mean_t.clone().square() * weights)
        .sum_dim(1)
        .squeeze_dim::<1>(1)
        * t1(&mb.mask))
    .sum()
    .div_scalar(active);
    check_surrogate_parts(&t, (value_of(surrogate.clone()), kl, clipped), true);
    assert_near("regularizer", t.regularizer, value_of(reg.clone()));
    let grads = (surrogate + reg).backward();
    assert_close("∂/∂mean", &d_mean, &values_of(mean_t.grad(&grads).unwrap()));
    assert_close(
        "∂/∂log σ",
        &d_log_std,
        &values_of(log_std_t.grad(&grads).unwrap()),
    );
    let mut d_entropy = vec![0.0; dim];
    let h = heads::entropy_bonus(&log_std, &cfg, &mut d_entropy);
    let log_std_t = t1(&log_std).require_grad();
    let h_t = tensor_gaussian_entropy(log_std_t.clone());
    assert_near("entropy", h, value_of(h_t.clone()));
    let grads = h_t.mul_scalar(-cfg.entropy_coef).backward();
    assert_close(
        "entropy's ∂/∂log σ",
        &d_entropy,
        &values_of(log_std_t.grad(&grads).unwrap()),
    );
}

/// A selector head (`head`, with its burn reference `log_prob` and `entropy`) with and without
/// the prior: `actions(rng)` draws a row's action, `prior(r)` is row r's prior choice; checks
/// the surrogate's parts, the entropy, the regularizer and the gradient on the residual.
fn check_selector_head(
    seed: u64,
    head: fn(f64, HeadPass<'_>) -> ActorTerms,
    log_prob: fn(Tensor<2>, Tensor<2>) -> Tensor<1>,
    entropy: fn(Tensor<2>) -> Tensor<1>,
    actions: impl Fn(&mut ChaCha8Rng) -> Vec<f32>,
    prior: impl Fn(usize) -> Vec<f32>,
) {
    let n = 4;
    for g in [0.0, 1.5] {
        let cfg = config();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let residual = random(ROWS * n, 1.5, &mut rng);
        let drawn: Vec<f32> = (0..ROWS).flat_map(|_| actions(&mut rng)).collect();
        let mut mb = minibatch(drawn, 3 + n, &mut rng);
        for r in 0..ROWS {
            mb.actor_obs[r * (3 + n) + 3..(r + 1) * (3 + n)].copy_from_slice(&prior(r));
        }
        let offset: Vec<f32> = (0..ROWS * n)
            .map(|k| mb.actor_obs[(k / n) * (3 + n) + 3 + k % n] * (2.0 * g as f32) - g as f32)
            .collect();
        let logits = |res: Tensor<2>| res + t2(&offset, n);
        let lp = values_of(log_prob(logits(t2(&residual, n)), t2(&mb.actions, n)));
        mb.old_log_prob = jitter(&lp, &mut rng);
        let active = mb.mask.iter().map(|&m| m as f64).sum::<f64>();
        let (mut scratch, mut d_residual) = (Vec::new(), vec![0.0; residual.len()]);
        let t = head(
            g,
            HeadPass {
                mb: &mb.all(),
                cfg: &cfg,
                active,
                output: &residual,
                scratch: &mut scratch,
                d_output: &mut d_residual,
                d_params: &mut [],
            },
        );
        let res_t = t2(&residual, n).require_grad();
        let lp_t = log_prob(logits(res_t.clone()), t2(&mb.actions, n));
        let (surrogate, kl, clipped) = burn_surrogate(lp_t, &mb, cfg.clip);
        let mask = t1(&mb.mask);
        let entropy = (entropy(logits(res_t.clone())) * mask.clone())
            .sum()
            .div_scalar(active);
        let reg = (res_t.clone().square().sum_dim(1).squeeze_dim::<1>(1) * mask)
            .sum()
            .div_scalar(active)
            .mul_scalar(cfg.mean_reg);
        check_surrogate_parts(&t, (value_of(surrogate.clone()), kl, clipped), true);
        assert_near("entropy", t.entropy, value_of(entropy.clone()));
        assert_near("regularizer", t.regularizer, value_of(reg.clone()));
        let total = surrogate - entropy.mul_scalar(cfg.entropy_coef) + reg;
        let grads = total.backward();
        assert_close(
            "∂/∂residual",
            &d_residual,
            &values_of(res_t.grad(&grads).unwrap()),
        );
    }
}

/// The one-hot code of choice `i` among 4.
fn one_hot(i: usize) -> Vec<f32> {
    (0..4).map(|j| f32::from(u8::from(i == j))).collect()
}

// The Bernoulli head with and without the team prior's offset: the logits are the residual
// offset by ±g towards the prior's choices (the last N inputs); the surrogate, the entropy, the
// residual's regularizer and the gradient on the residual.
#[test]
fn the_bernoulli_heads_losses_and_gradients_are_burns_with_and_without_the_prior() {
    check_selector_head(
        32,
        heads::bernoulli,
        tensor_bernoulli_log_prob,
        tensor_bernoulli_entropy,
        |rng| (0..4).map(|_| rng.random_range(0..2) as f32).collect(),
        |r| (0..4).map(|j| ((r + j) % 2) as f32).collect(),
    );
}

// The team-size selector's categorical head: log p = ln softmax(l)_a with the prior's offset on
// its one-hot choice, the surrogate, the entropy and the regularizer, and their gradient on the
// network's output.
#[test]
fn the_categorical_heads_losses_and_gradients_are_burns_with_and_without_the_prior() {
    check_selector_head(
        33,
        heads::categorical,
        tensor_categorical_log_prob,
        tensor_categorical_entropy,
        |rng| one_hot(rng.random_range(0..4)),
        |r| one_hot(r % 4),
    );
}

// The clipped value loss: its value over the masked rows and its gradient on the critic's
// outputs, with outputs inside and outside the clip range around the old values.
#[test]
fn the_value_loss_and_its_gradient_are_burns() {
    let cfg = config();
    let mut rng = ChaCha8Rng::seed_from_u64(33);
    let mb = minibatch(vec![0.0; ROWS], 1, &mut rng);
    let values: Vec<f32> = mb
        .old_values
        .iter()
        .map(|v| v + rng.random_range(-0.2..0.2))
        .collect();
    let active = mb.mask.iter().map(|&m| m as f64).sum::<f64>();
    let mut d_value = vec![0.0; ROWS];
    let loss = heads::value(&values, &mb.all(), cfg.value_clip, active, &mut d_value);
    let v = t1(&values).require_grad();
    let old = t1(&mb.old_values);
    let returns = t1(&mb.returns);
    let clipped = old.clone() + (v.clone() - old).clamp(-cfg.value_clip, cfg.value_clip);
    let raw = (v.clone() - returns.clone()).square();
    let cut = (clipped - returns).square();
    let burn = (raw.max_pair(cut) * t1(&mb.mask))
        .sum()
        .div_scalar(2.0 * active);
    assert_near("value loss", loss, value_of(burn.clone()));
    let grads = burn.backward();
    assert_close("∂/∂value", &d_value, &values_of(v.grad(&grads).unwrap()));
    assert!(d_value.contains(&0.0) && d_value.iter().any(|d| *d != 0.0));
}
