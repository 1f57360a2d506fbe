//! Distributions: the diagonal Gaussian and the independent Bernoulli, on tensors (for the loss)
//! and on plain numbers (for sampling, done on the CPU from the learner's own seeded RNG so that
//! results do not depend on threads or backend).

use burn::tensor::Tensor;
use burn::tensor::activation::{log_sigmoid, sigmoid};
use rand::Rng;
use rand_distr::StandardNormal;

/// ½ ln(2π).
const HALF_LN_2PI: f64 = 0.918_938_533_204_672_7;

/// Log-density of `actions` under N(mean, diag(exp(log_std))²), summed over dimensions:
/// Σ_i [−½((a_i − μ_i)/σ_i)² − ln σ_i − ½ ln 2π]. Shapes `[B, A]`, `[B, A]`, `[A]` → `[B]`.
pub fn gaussian_log_prob(mean: Tensor<2>, log_std: Tensor<1>, actions: Tensor<2>) -> Tensor<1> {
    let batch = mean.dims()[0];
    gaussian_dim_log_probs(mean, log_std, actions)
        .sum_dim(1)
        .reshape([batch])
}

/// Log-density of each dimension of `actions`, −½((a_i − μ_i)/σ_i)² − ln σ_i − ½ ln 2π, not
/// summed: `[B, A]`.
pub fn gaussian_dim_log_probs(
    mean: Tensor<2>,
    log_std: Tensor<1>,
    actions: Tensor<2>,
) -> Tensor<2> {
    let dim = mean.dims()[1];
    let log_std = log_std.reshape([1, dim]);
    let z = (actions - mean) * log_std.clone().neg().exp();
    z.square().mul_scalar(-0.5) - log_std - HALF_LN_2PI
}

/// Entropy of the diagonal Gaussian, Σ_i (ln σ_i + ½ ln 2πe), the same for every row: `[1]`.
pub fn gaussian_entropy(log_std: Tensor<1>) -> Tensor<1> {
    let dim = log_std.dims()[0];
    log_std.sum().add_scalar(dim as f64 * (HALF_LN_2PI + 0.5))
}

/// Log-probability of binary `actions` (0/1) under independent Bernoullis with `logits`,
/// summed over choices: Σ a ln σ(l) + (1 − a) ln σ(−l). `[B, N]` → `[B]`.
pub fn bernoulli_log_prob(logits: Tensor<2>, actions: Tensor<2>) -> Tensor<1> {
    let batch = logits.dims()[0];
    bernoulli_choice_log_probs(logits, actions)
        .sum_dim(1)
        .reshape([batch])
}

/// Log-probability of each binary choice, a ln σ(l) + (1 − a) ln σ(−l), not summed: `[B, N]`.
pub fn bernoulli_choice_log_probs(logits: Tensor<2>, actions: Tensor<2>) -> Tensor<2> {
    let on = log_sigmoid(logits.clone());
    let off = log_sigmoid(logits.neg());
    actions.clone() * on + (actions.neg().add_scalar(1.0)) * off
}

/// Entropy of independent Bernoullis, summed over choices. `[B, N]` → `[B]`.
pub fn bernoulli_entropy(logits: Tensor<2>) -> Tensor<1> {
    let batch = logits.dims()[0];
    let p = sigmoid(logits.clone());
    let on = log_sigmoid(logits.clone());
    let off = log_sigmoid(logits.neg());
    let h = (p.clone() * on + p.neg().add_scalar(1.0) * off).neg();
    h.sum_dim(1).reshape([batch])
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

/// Log-density of a given `action` (f64, summed): the CPU twin of [`gaussian_log_prob`].
pub fn gaussian_log_prob_cpu(mean: &[f32], log_std: &[f32], action: &[f32]) -> f64 {
    (0..mean.len())
        .map(|i| {
            let ls = log_std[i] as f64;
            let z = (action[i] as f64 - mean[i] as f64) / ls.exp();
            -0.5 * z * z - ls - HALF_LN_2PI
        })
        .sum()
}

/// ln σ(x), stable for large |x|.
pub fn log_sigmoid_cpu(x: f64) -> f64 {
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
pub fn bernoulli_log_prob_cpu(logits: &[f32], bits: &[bool]) -> f64 {
    bernoulli_choice_log_probs_cpu(logits, bits).iter().sum()
}

/// Log-probability of each of `bits` under its Bernoulli with `logits`: ln σ(±l), not summed.
pub fn bernoulli_choice_log_probs_cpu(logits: &[f32], bits: &[bool]) -> Vec<f64> {
    logits
        .iter()
        .zip(bits)
        .map(|(&l, &b)| {
            if b {
                log_sigmoid_cpu(l as f64)
            } else {
                log_sigmoid_cpu(-(l as f64))
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::{Device, TensorData};
    use rand::SeedableRng;

    fn t2(v: Vec<f32>, r: usize, c: usize) -> Tensor<2> {
        Tensor::from_data(TensorData::new(v, [r, c]), &Device::flex())
    }
    fn t1(v: Vec<f32>) -> Tensor<1> {
        let n = v.len();
        Tensor::from_data(TensorData::new(v, [n]), &Device::flex())
    }
    fn vec1(t: Tensor<1>) -> Vec<f32> {
        t.into_data().try_to_vec::<f32>().unwrap()
    }

    // Closed form: a = 1.5, μ = 0.5, σ = e^{0.2}: z = 1/e^{0.2} = 0.818731;
    // ln p = −½·0.670320 − 0.2 − 0.918939 = −1.454099. Second dim a = μ = 0, σ = 1: −0.918939.
    #[test]
    fn gaussian_log_prob_matches_closed_form() {
        let lp = vec1(gaussian_log_prob(
            t2(vec![0.5, 0.0], 1, 2),
            t1(vec![0.2, 0.0]),
            t2(vec![1.5, 0.0], 1, 2),
        ));
        assert!(
            (lp[0] as f64 - (-1.454_099 - 0.918_939)).abs() < 1e-5,
            "{lp:?}"
        );
        let cpu = gaussian_log_prob_cpu(&[0.5, 0.0], &[0.2, 0.0], &[1.5, 0.0]);
        assert!((cpu - lp[0] as f64).abs() < 1e-5);
        // Entropy of two dims with log σ = 0.2, 0: 0.2 + 2·1.418939 = 3.037877.
        let h = vec1(gaussian_entropy(t1(vec![0.2, 0.0])));
        assert!((h[0] - 3.037_877).abs() < 1e-5);
    }

    #[test]
    fn sampled_log_prob_agrees_with_the_density() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut a = [0.0f32; 3];
        let mean = [0.1, -0.3, 2.0];
        let ls = [-0.5, 0.0, 0.3];
        let lp = sample_gaussian(&mean, &ls, &mut rng, &mut a);
        assert!((lp - gaussian_log_prob_cpu(&mean, &ls, &a)).abs() < 1e-5);
    }

    // logit 0: ln ½ each; logit 2 on: ln σ(2) = −0.126928; off: ln σ(−2) = −2.126928.
    #[test]
    fn bernoulli_log_prob_and_entropy() {
        let lp = vec1(bernoulli_log_prob(
            t2(vec![0.0, 2.0, 2.0], 1, 3),
            t2(vec![1.0, 1.0, 0.0], 1, 3),
        ));
        let want = (0.5f64).ln() - 0.126_928 - 2.126_928;
        assert!((lp[0] as f64 - want).abs() < 1e-5, "{lp:?}");
        assert!(
            (bernoulli_log_prob_cpu(&[0.0, 2.0, 2.0], &[true, true, false]) - want).abs() < 1e-5
        );
        // H at logit 0 is ln 2.
        let h = vec1(bernoulli_entropy(t2(vec![0.0], 1, 1)));
        assert!((h[0] as f64 - 2f64.ln()).abs() < 1e-6);
        assert!((log_sigmoid_cpu(-800.0) + 800.0).abs() < 1e-9);
    }
}
