//! Distributions on plain numbers: the diagonal Gaussian and the independent Bernoulli, their
//! sampling (on the CPU, from the learner's own seeded RNG, so that results do not depend on
//! threads or backend) and log-probabilities. Their forms on burn's tensors, the reference the
//! hand-written gradients are tested against, are the tests' (`ppo/reference.rs`).

use rand::Rng;
use rand_distr::StandardNormal;

/// ½ ln(2π).
const HALF_LN_2PI: f64 = 0.918_938_533_204_672_7;

/// The lowest log σ a row may have where the network offsets it (`train.power_std`,
/// `crate::power_std`), σ = 4.5e-5 of the raw action: below it an f32 difference of action and
/// mean is too coarse for the log-density.
pub const ROW_LOG_STD_MIN: f32 = -10.0;

/// The highest (σ = 7.4 of the raw action, whose range is [−1, 1]: every draw is already at
/// one of its ends). Where the power has no effect (moving, scanning) only the entropy bonus
/// moves a row's log σ, and Adam's steps do not shrink with that gradient: unbounded, the
/// offset climbs until σ overflows f32 (log σ 88 after 7800 episodes with ten AUVs,
/// `docs/EXPERIMENTS.md` entry 42).
pub const ROW_LOG_STD_MAX: f32 = 2.0;

/// A row's log σ from the learned one and the network's offset, within
/// [[`ROW_LOG_STD_MIN`], [`ROW_LOG_STD_MAX`]] (where it is clamped, neither moves it).
pub fn row_log_std(learned: f32, offset: f32) -> f32 {
    (learned + offset).clamp(ROW_LOG_STD_MIN, ROW_LOG_STD_MAX)
}

/// Whether a row's log σ lies inside the bounds, where its gradient flows.
pub fn within_bounds(learned: f32, offset: f32) -> bool {
    (ROW_LOG_STD_MIN..=ROW_LOG_STD_MAX).contains(&(learned + offset))
}

/// Draws a ~ N(mean, σ²) per dimension into `out`, returning its log-density (f64, summed).
pub fn sample_gaussian(mean: &[f32], log_std: &[f32], rng: &mut impl Rng, out: &mut [f32]) -> f64 {
    GaussianNoise::new(log_std).sample(mean, rng, out)
}

/// A Gaussian's log σ per dimension with its σ worked out once, for sampling many rows.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianNoise {
    log_std: Vec<f64>,
    std: Vec<f64>,
}

impl GaussianNoise {
    /// The noise of log σ `log_std`.
    pub fn new(log_std: &[f32]) -> Self {
        let log_std: Vec<f64> = log_std.iter().map(|&l| l as f64).collect();
        let std = log_std.iter().map(|l| l.exp()).collect();
        Self { log_std, std }
    }

    /// Draws a ~ N(mean, σ²) per dimension into `out`, returning its log-density (f64, summed).
    pub fn sample(&self, mean: &[f32], rng: &mut impl Rng, out: &mut [f32]) -> f64 {
        let mut logp = 0.0;
        for i in 0..mean.len() {
            let eps: f64 = rng.sample(StandardNormal);
            out[i] = (mean[i] as f64 + self.std[i] * eps) as f32;
            logp += -0.5 * eps * eps - self.log_std[i] - HALF_LN_2PI;
        }
        logp
    }
}

/// Moves `rng` past the draws of one [`sample_gaussian`] of `dim` dimensions.
pub fn skip_gaussian(dim: usize, rng: &mut impl Rng) {
    for _ in 0..dim {
        let _: f64 = rng.sample(StandardNormal);
    }
}

/// Log-density of a given `action` under N(mean, diag(exp(log_std))²), summed over dimensions
/// (f64): Σ_i [−½((a_i − μ_i)/σ_i)² − ln σ_i − ½ ln 2π].
pub fn gaussian_log_prob(mean: &[f32], log_std: &[f32], action: &[f32]) -> f64 {
    (0..mean.len())
        .map(|i| {
            let ls = log_std[i] as f64;
            let z = (action[i] as f64 - mean[i] as f64) / ls.exp();
            -0.5 * z * z - ls - HALF_LN_2PI
        })
        .sum()
}

/// ln σ(x), stable for large |x|.
pub fn log_sigmoid(x: f64) -> f64 {
    if x >= 0.0 {
        -(-x).exp().ln_1p()
    } else {
        x - x.exp().ln_1p()
    }
}

/// Draws independent bits with P(1) = σ(logit) into `out`.
pub fn sample_bernoulli(logits: &[f32], rng: &mut impl Rng, out: &mut [bool]) {
    for (o, &l) in out.iter_mut().zip(logits) {
        let p = 1.0 / (1.0 + (-(l as f64)).exp());
        *o = rng.random::<f64>() < p;
    }
}

/// Log-probability of `bits` under independent Bernoullis with `logits`.
pub fn bernoulli_log_prob(logits: &[f32], bits: &[bool]) -> f64 {
    bernoulli_choice_log_probs(logits, bits).iter().sum()
}

/// Log-probability of each of `bits` under its Bernoulli with `logits`: ln σ(±l), not summed.
pub fn bernoulli_choice_log_probs(logits: &[f32], bits: &[bool]) -> Vec<f64> {
    logits
        .iter()
        .zip(bits)
        .map(|(&l, &b)| {
            if b {
                log_sigmoid(l as f64)
            } else {
                log_sigmoid(-(l as f64))
            }
        })
        .collect()
}

/// One categorical choice among `logits` (p = softmax): drawn from `rng` (one uniform draw) or,
/// when `greedy`, the most likely (the first of equals). Returns the choice one-hot and its
/// log-probability (a one-element vector, as [`bernoulli_choice_log_probs`]' sum is a team's).
pub fn choose_one(logits: &[f32], rng: &mut impl Rng, greedy: bool) -> (Vec<bool>, Vec<f64>) {
    let max = logits
        .iter()
        .map(|&l| l as f64)
        .fold(f64::NEG_INFINITY, f64::max);
    let weights: Vec<f64> = logits.iter().map(|&l| (l as f64 - max).exp()).collect();
    let total: f64 = weights.iter().sum();
    let index = if greedy {
        let best = weights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        weights.iter().position(|&w| w == best).unwrap_or(0)
    } else {
        let mut left = rng.random::<f64>() * total;
        let last = weights.len().saturating_sub(1);
        weights
            .iter()
            .position(|&w| {
                left -= w;
                left < 0.0
            })
            .unwrap_or(last)
    };
    let mut choice = vec![false; logits.len()];
    choice[index] = true;
    (choice, vec![(weights[index] / total).ln()])
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    // The greedy choice is the largest logit; draws follow softmax (20 000 of them within 0.01
    // of each probability), each with its log-probability.
    #[test]
    fn one_choice_follows_the_softmax() {
        let logits = [0.5f32, 2.0, -1.0, 1.0];
        let total: f64 = logits.iter().map(|&l| (l as f64).exp()).sum();
        let p: Vec<f64> = logits.iter().map(|&l| (l as f64).exp() / total).collect();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        let (greedy, lp) = choose_one(&logits, &mut rng, true);
        assert_eq!(greedy, [false, true, false, false]);
        assert!((lp[0] - p[1].ln()).abs() < 1e-12);
        let mut counts = [0usize; 4];
        for _ in 0..20_000 {
            let (c, lp) = choose_one(&logits, &mut rng, false);
            let i = c.iter().position(|&b| b).unwrap();
            assert_eq!(c.iter().filter(|&&b| b).count(), 1);
            assert!((lp[0] - p[i].ln()).abs() < 1e-12);
            counts[i] += 1;
        }
        for i in 0..4 {
            let share = counts[i] as f64 / 20_000.0;
            assert!(
                (share - p[i]).abs() < 0.01,
                "choice {i}: {share} vs {}",
                p[i]
            );
        }
    }

    // Closed form: a = 1.5, μ = 0.5, σ = e^{0.2}: z = 1/e^{0.2} = 0.818731;
    // ln p = −½·0.670320 − 0.2 − 0.918939 = −1.454099. Second dim a = μ = 0, σ = 1: −0.918939.
    #[test]
    fn gaussian_log_prob_matches_closed_form() {
        let lp = gaussian_log_prob(&[0.5, 0.0], &[0.2, 0.0], &[1.5, 0.0]);
        assert!((lp - (-1.454_099 - 0.918_939)).abs() < 1e-5, "{lp}");
    }

    #[test]
    fn sampled_log_prob_agrees_with_the_density() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut a = [0.0f32; 3];
        let mean = [0.1, -0.3, 2.0];
        let ls = [-0.5, 0.0, 0.3];
        let lp = sample_gaussian(&mean, &ls, &mut rng, &mut a);
        assert!((lp - gaussian_log_prob(&mean, &ls, &a)).abs() < 1e-5);
    }

    // logit 0: ln ½ each; logit 2 on: ln σ(2) = −0.126928; off: ln σ(−2) = −2.126928.
    #[test]
    fn bernoulli_log_prob_matches_closed_form() {
        let want = (0.5f64).ln() - 0.126_928 - 2.126_928;
        let lp = bernoulli_log_prob(&[0.0, 2.0, 2.0], &[true, true, false]);
        assert!((lp - want).abs() < 1e-5, "{lp}");
        assert!((log_sigmoid(-800.0) + 800.0).abs() < 1e-9);
    }
}
