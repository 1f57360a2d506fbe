//! PPO's losses on the networks' outputs, with their gradients written out: the clipped
//! surrogate (shared), the Gaussian head of the AUVs' actor, the Bernoulli head of the central
//! AUV's selector and the clipped value loss. Each returns the loss's value and writes the
//! gradient with respect to the network's output (and to the head's own parameters), which
//! [`DenseNet::backward`](crate::nets::DenseNet::backward) carries back through the layers. The
//! formulas are those of `docs/ALGORITHMS.md`; the tests check them against burn's autodiff.

use super::config::PpoConfig;
use super::minibatch::Rows;
use crate::dist;

/// ½ ln(2π).
const HALF_LN_2PI: f32 = 0.918_938_5;

/// The actor loss's parts on one minibatch (means over its `active` rows).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ActorTerms {
    /// The clipped surrogate, −mean(min(rA, clip(r)A)).
    pub surrogate: f64,
    /// The policy's mean entropy.
    pub entropy: f64,
    /// The regularizers' weighted sum (the residual's squared size).
    pub regularizer: f64,
    /// Σ (r − 1) − ln r over the active rows.
    pub kl_sum: f64,
    /// Rows whose ratio left [1 − ε, 1 + ε].
    pub clipped_sum: f64,
}

impl ActorTerms {
    /// These terms plus another shard's (of the same minibatch).
    pub fn plus(self, o: ActorTerms) -> ActorTerms {
        ActorTerms {
            surrogate: self.surrogate + o.surrogate,
            entropy: self.entropy + o.entropy,
            regularizer: self.regularizer + o.regularizer,
            kl_sum: self.kl_sum + o.kl_sum,
            clipped_sum: self.clipped_sum + o.clipped_sum,
        }
    }
}

/// The clipped surrogate of log-probabilities `log_prob` (one per row); writes ∂loss/∂log_prob
/// per row into `d_log_prob`. The gradient flows through rA when that is the smaller term or
/// the ratio is inside the clip range, and is zero otherwise (the clipped term is constant).
pub fn surrogate(
    log_prob: &[f32],
    mb: &Rows<'_>,
    clip: f64,
    active: f64,
    d_log_prob: &mut Vec<f32>,
) -> ActorTerms {
    d_log_prob.clear();
    let mut t = ActorTerms::default();
    let (lo, hi) = ((1.0 - clip) as f32, (1.0 + clip) as f32);
    let scale = (1.0 / active) as f32;
    for (r, &lp) in log_prob.iter().enumerate().take(mb.rows) {
        let m = mb.mask[r];
        let log_ratio = lp - mb.old_log_prob[r];
        let ratio = log_ratio.exp();
        let a = mb.advantages[r];
        let (s1, s2) = (ratio * a, ratio.clamp(lo, hi) * a);
        t.surrogate -= (s1.min(s2) * m) as f64;
        let flows = s1 <= s2 || (lo..=hi).contains(&ratio);
        d_log_prob.push(if flows { -a * ratio * m * scale } else { 0.0 });
        t.kl_sum += (((ratio - 1.0) - log_ratio) * m) as f64;
        if (ratio - 1.0).abs() > clip as f32 {
            t.clipped_sum += m as f64;
        }
    }
    t.surrogate /= active;
    t
}

/// The Gaussian head of the AUVs' actor on the pass's rows: the network's output is the mean
/// (`rows × A`), then, with `state_std` > 0, an offset of the first `state_std` dimensions' log σ
/// (each row `A + state_std` outputs); `log_std` the learned log σ (A). Returns the actor terms
/// of the rows (the entropy's part that does not depend on them is [`entropy_bonus`]'s);
/// writes ∂loss/∂output into `d_output` and ∂loss/∂log σ into `d_params` (overwritten).
///
/// log p = Σᵢ −½zᵢ² − ln σᵢ − ½ ln 2π with zᵢ = (aᵢ − μᵢ)/σᵢ, so ∂log p/∂μᵢ = zᵢ/σᵢ and
/// ∂log p/∂ln σᵢ = zᵢ² − 1 (for the parameter and for a row's offset alike); the entropy's
/// row part, mean(Σᵢ offsetᵢ), has ∂/∂offsetᵢ = 1/active; the regularizer
/// w·mean(Σᵢ μᵢ²) has ∂/∂μᵢ = 2wμᵢ/active (w = `power_mean_reg` on the first dimension when
/// set, else `mean_reg`). A row's offset log σ is clamped into the bounds of
/// [`dist::row_log_std`]; where it is, nothing flows to the offset or the learned log σ.
pub fn gaussian(log_std: &[f32], state_std: usize, pass: HeadPass<'_>) -> ActorTerms {
    let HeadPass {
        mb,
        cfg,
        active,
        output,
        scratch,
        d_output,
        d_params: d_log_std,
    } = pass;
    let dim = log_std.len();
    let width = dim + state_std;
    let fixed_inv_std: Vec<f32> = log_std.iter().map(|l| (-l).exp()).collect();
    // Row r's log σᵢ and 1/σᵢ.
    let row_log_std = |r: usize, i: usize| {
        if i < state_std {
            dist::row_log_std(log_std[i], output[r * width + dim + i])
        } else {
            log_std[i]
        }
    };
    let row_inv_std = |r: usize, i: usize| {
        if i < state_std {
            (-row_log_std(r, i)).exp()
        } else {
            fixed_inv_std[i]
        }
    };
    let log_prob: Vec<f32> = (0..mb.rows)
        .map(|r| {
            (0..dim)
                .map(|i| {
                    let z = (mb.actions[r * dim + i] - output[r * width + i]) * row_inv_std(r, i);
                    -0.5 * z * z - row_log_std(r, i) - HALF_LN_2PI
                })
                .sum()
        })
        .collect();
    let mut t = surrogate(&log_prob, mb, cfg.clip, active, scratch);
    let weights = regularizer_weights(cfg, dim);
    d_log_std.fill(0.0);
    let (mut reg, mut row_entropy) = (0.0, 0.0);
    for (r, &g) in scratch.iter().enumerate() {
        let m = mb.mask[r];
        for i in 0..dim {
            let k = r * width + i;
            let inv_std = row_inv_std(r, i);
            let z = (mb.actions[r * dim + i] - output[k]) * inv_std;
            let w = weights[i];
            reg += (w * output[k] * output[k] * m) as f64;
            d_output[k] = g * z * inv_std + 2.0 * w * output[k] * m / active as f32;
            let d_ln_std = g * (z * z - 1.0);
            if i >= state_std {
                d_log_std[i] += d_ln_std;
                continue;
            }
            let entropy_step = cfg.entropy_coef as f32 * m / active as f32;
            let offset = r * width + dim + i;
            if dist::within_bounds(log_std[i], output[offset]) {
                d_log_std[i] += d_ln_std;
                row_entropy += (output[offset] * m) as f64;
                d_output[offset] = d_ln_std - entropy_step;
            } else {
                // Clamped: neither the offset nor the learned log σ moves this row's σ, so the
                // row takes back its share of the learned log σ's entropy gradient.
                row_entropy += ((row_log_std(r, i) - log_std[i]) * m) as f64;
                d_output[offset] = 0.0;
                d_log_std[i] += entropy_step;
            }
        }
    }
    t.regularizer = reg / active;
    t.entropy = row_entropy / active;
    t
}

/// The Gaussian's entropy Σᵢ ln σᵢ + A(½ ln 2π + ½) of the learned log σ, the same for every
/// row (the rows' offsets add theirs in [`gaussian`]); adds its part of the loss's gradient, −c_H
/// per ln σᵢ, to `d_log_std`.
pub fn entropy_bonus(log_std: &[f32], cfg: &PpoConfig, d_log_std: &mut [f32]) -> f64 {
    for d in d_log_std.iter_mut() {
        *d -= cfg.entropy_coef as f32;
    }
    log_std.iter().map(|&l| l as f64).sum::<f64>()
        + log_std.len() as f64 * (HALF_LN_2PI as f64 + 0.5)
}

/// The regularizer's weight on each of `dim` dimensions: `mean_reg` (when positive), the first
/// dimension `power_mean_reg` when that is set.
fn regularizer_weights(cfg: &PpoConfig, dim: usize) -> Vec<f32> {
    let all = if cfg.mean_reg > 0.0 {
        cfg.mean_reg
    } else {
        0.0
    };
    let mut w = vec![all as f32; dim];
    if let (Some(power), Some(first)) = (cfg.power_mean_reg, w.first_mut()) {
        *first = (all + power - cfg.mean_reg) as f32;
    }
    w
}

/// ln σ(x) in f32 (the heads compute in f32), stable for large |x|.
fn log_sigmoid_f32(x: f32) -> f32 {
    if x >= 0.0 {
        -(-x).exp().ln_1p()
    } else {
        x - x.exp().ln_1p()
    }
}

/// The Bernoulli head of the central AUV's selector: the network's output (the residual,
/// `rows × N`) offset by ±`prior_logit` towards the prior's choices (the last N columns of each
/// row of `mb.actor_obs`) gives the logits l. Returns the actor terms; writes ∂loss/∂residual
/// into `d_output`.
///
/// log p = Σⱼ aⱼ ln σ(lⱼ) + (1 − aⱼ) ln σ(−lⱼ), so ∂log p/∂lⱼ = aⱼ − σ(lⱼ); the entropy
/// H(l) = −p ln p − (1 − p) ln(1 − p) has ∂H/∂l = −l·p(1 − p); the regularizer
/// w·mean(Σⱼ residualⱼ²) (the network's own logits, not the offset) has ∂/∂residualⱼ =
/// 2w·residualⱼ/active.
pub fn bernoulli(prior_logit: f64, pass: HeadPass<'_>) -> ActorTerms {
    let HeadPass {
        mb,
        cfg,
        active,
        output: residual,
        scratch,
        d_output: d_residual,
        ..
    } = pass;
    let n = residual.len() / mb.rows.max(1);
    let logits = prior_offset_logits(prior_logit, mb, residual);
    let logit = |r: usize, j: usize| logits[r * n + j];
    let log_prob: Vec<f32> = (0..mb.rows)
        .map(|r| {
            (0..n)
                .map(|j| {
                    let (l, a) = (logit(r, j), mb.actions[r * n + j]);
                    a * log_sigmoid_f32(l) + (1.0 - a) * log_sigmoid_f32(-l)
                })
                .sum()
        })
        .collect();
    let mut t = surrogate(&log_prob, mb, cfg.clip, active, scratch);
    let reg_w = if cfg.mean_reg > 0.0 {
        cfg.mean_reg as f32
    } else {
        0.0
    };
    let (mut entropy, mut reg) = (0.0, 0.0);
    let per_row = (1.0 / active) as f32;
    for (r, &d_log_prob) in scratch.iter().enumerate() {
        let m = mb.mask[r];
        for j in 0..n {
            let k = r * n + j;
            let l = logit(r, j);
            let p = 1.0 / (1.0 + (-l).exp());
            let h = -(p * log_sigmoid_f32(l) + (1.0 - p) * log_sigmoid_f32(-l));
            entropy += (h * m) as f64;
            reg += (residual[k] * residual[k] * m) as f64;
            let d_entropy = -l * p * (1.0 - p) * m * per_row;
            d_residual[k] = d_log_prob * (mb.actions[k] - p) - cfg.entropy_coef as f32 * d_entropy
                + 2.0 * reg_w * residual[k] * m * per_row;
        }
    }
    t.entropy = entropy / active;
    t.regularizer = reg_w as f64 * reg / active;
    t
}

/// The categorical head of the team-size selector: the logits l as [`bernoulli`]'s (the
/// network's output offset by ±`prior_logit` towards the prior's one-hot choice, the last N
/// columns of each row of `mb.actor_obs`), the action a one-hot choice among N. Returns the
/// actor terms; writes ∂loss/∂residual into `d_output`.
///
/// log p = l_a − ln Σⱼ e^{lⱼ}, so ∂log p/∂lⱼ = aⱼ − pⱼ with p = softmax(l); the entropy
/// H = −Σⱼ pⱼ ln pⱼ has ∂H/∂lⱼ = −pⱼ (ln pⱼ + H); the regularizer as [`bernoulli`]'s.
pub fn categorical(prior_logit: f64, pass: HeadPass<'_>) -> ActorTerms {
    let HeadPass {
        mb,
        cfg,
        active,
        output: residual,
        scratch,
        d_output: d_residual,
        ..
    } = pass;
    let n = residual.len() / mb.rows.max(1);
    let logits = prior_offset_logits(prior_logit, mb, residual);
    let log_p: Vec<f32> = logits
        .chunks_exact(n.max(1))
        .flat_map(log_softmax)
        .collect();
    let log_prob: Vec<f32> = (0..mb.rows)
        .map(|r| {
            (0..n)
                .map(|j| mb.actions[r * n + j] * log_p[r * n + j])
                .sum()
        })
        .collect();
    let mut t = surrogate(&log_prob, mb, cfg.clip, active, scratch);
    let reg_w = cfg.mean_reg.max(0.0) as f32;
    let (mut entropy, mut reg) = (0.0, 0.0);
    let per_row = (1.0 / active) as f32;
    for (r, &d_log_prob) in scratch.iter().enumerate() {
        let m = mb.mask[r];
        let row = &log_p[r * n..(r + 1) * n];
        let h: f32 = -row.iter().map(|&lp| lp.exp() * lp).sum::<f32>();
        entropy += (h * m) as f64;
        for (j, &lp) in row.iter().enumerate() {
            let k = r * n + j;
            let p = lp.exp();
            reg += (residual[k] * residual[k] * m) as f64;
            let d_entropy = -p * (lp + h) * m * per_row;
            d_residual[k] = d_log_prob * (mb.actions[k] - p) - cfg.entropy_coef as f32 * d_entropy
                + 2.0 * reg_w * residual[k] * m * per_row;
        }
    }
    t.entropy = entropy / active;
    t.regularizer = reg_w as f64 * reg / active;
    t
}

/// The selector's logits on the rows of `mb`: the network's output `residual` (`rows × N`)
/// offset by ±`prior_logit` towards the prior's choices, the last N columns of each row of
/// `mb.actor_obs` (the output itself without a prior).
fn prior_offset_logits(prior_logit: f64, mb: &Rows<'_>, residual: &[f32]) -> Vec<f32> {
    if prior_logit == 0.0 {
        return residual.to_vec();
    }
    let n = residual.len() / mb.rows.max(1);
    let obs_dim = mb.actor_obs.len() / mb.rows.max(1);
    let g = prior_logit as f32;
    residual
        .iter()
        .enumerate()
        .map(|(k, &z)| {
            let prior = mb.actor_obs[(k / n) * obs_dim + obs_dim - n + k % n];
            z + (prior * (2.0 * g) - g)
        })
        .collect()
}

/// ln softmax of one row of logits.
pub fn log_softmax(l: &[f32]) -> Vec<f32> {
    let max = l.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    let log_sum = max + l.iter().map(|&x| (x - max).exp()).sum::<f32>().ln();
    l.iter().map(|&x| x - log_sum).collect()
}

/// The clipped value loss of `values` (one per row, normalized units), rows `mb`'s part of
/// mean(max((v − R)², (v_old + clip(v − v_old, ±c) − R)²)) / 2 over `active` rows. Writes ∂loss/∂v into `d_value`
/// (the gradient flows through the unclipped term when it is the larger or v is inside the
/// clip range, and is zero otherwise).
pub fn value(values: &[f32], mb: &Rows<'_>, clip: f64, active: f64, d_value: &mut [f32]) -> f64 {
    let c = clip as f32;
    let mut loss = 0.0;
    for r in 0..mb.rows {
        let (v, old, ret, m) = (values[r], mb.old_values[r], mb.returns[r], mb.mask[r]);
        let delta = v - old;
        let clipped = old + delta.clamp(-c, c);
        let (raw, cut) = ((v - ret) * (v - ret), (clipped - ret) * (clipped - ret));
        loss += (raw.max(cut) * m) as f64;
        let flows = raw >= cut || (-c..=c).contains(&delta);
        d_value[r] = if flows {
            (v - ret) * m / active as f32
        } else {
            0.0
        };
    }
    loss / (2.0 * active)
}

/// One head's work on rows of a minibatch: what it reads and the buffers it writes.
pub struct HeadPass<'a> {
    /// The rows.
    pub mb: &'a Rows<'a>,
    /// The level's PPO settings.
    pub cfg: &'a PpoConfig,
    /// Real rows in the whole minibatch (every mean divides by it).
    pub active: f64,
    /// The network's output on the rows.
    pub output: &'a [f32],
    /// Per-row ∂loss/∂log p (working space).
    pub scratch: &'a mut Vec<f32>,
    /// ∂loss/∂output, written.
    pub d_output: &'a mut [f32],
    /// ∂loss/∂(the head's own parameters), written.
    pub d_params: &'a mut [f32],
}

/// A policy's head on the network's output: its own parameters and its PPO terms.
pub trait Head: Clone + std::fmt::Debug + Send + Sync {
    /// Trainable parameters beyond the network (the Gaussian's log σ; none for the selector).
    fn params(&self) -> &[f32];
    /// The same, writable.
    fn params_mut(&mut self) -> &mut [f32];
    /// The actor terms of the pass's rows, and their gradients (see [`HeadPass`]).
    fn terms(&self, pass: HeadPass<'_>) -> ActorTerms;
    /// The terms that do not depend on the rows (the Gaussian's entropy): their value into
    /// `terms`, their gradient added to `d_params`. Called once per minibatch.
    fn shared_terms(&self, cfg: &PpoConfig, terms: &mut ActorTerms, d_params: &mut [f32]);
}

/// The AUVs' Gaussian head: a learned log σ per action dimension, offset row by row by the
/// network's last `state_std` outputs on the first `state_std` dimensions.
#[derive(Debug, Clone, PartialEq)]
pub struct GaussianHead {
    /// log σ per action dimension.
    pub log_std: Vec<f32>,
    /// Dimensions, from the first, whose log σ the network offsets (0: none).
    pub state_std: usize,
}

impl GaussianHead {
    /// The means (`rows × A`) and each row's log σ (`rows × A`) in a network output of `rows`
    /// rows of `A + state_std` values.
    pub fn split(&self, output: &[f32], rows: usize) -> (Vec<f32>, Vec<f32>) {
        let dim = self.log_std.len();
        let width = dim + self.state_std;
        let mut mean = Vec::with_capacity(rows * dim);
        let mut log_std = Vec::with_capacity(rows * dim);
        for row in output.chunks_exact(width).take(rows) {
            mean.extend_from_slice(&row[..dim]);
            let start = log_std.len();
            log_std.extend_from_slice(&self.log_std);
            for (l, offset) in log_std[start..].iter_mut().zip(&row[dim..]) {
                *l = dist::row_log_std(*l, *offset);
            }
        }
        (mean, log_std)
    }
}

impl Head for GaussianHead {
    fn params(&self) -> &[f32] {
        &self.log_std
    }
    fn params_mut(&mut self) -> &mut [f32] {
        &mut self.log_std
    }
    fn terms(&self, pass: HeadPass<'_>) -> ActorTerms {
        gaussian(&self.log_std, self.state_std, pass)
    }
    fn shared_terms(&self, cfg: &PpoConfig, terms: &mut ActorTerms, d_params: &mut [f32]) {
        terms.entropy += entropy_bonus(&self.log_std, cfg, d_params);
    }
}

/// The central AUV's head: the logits' offset towards the team prior (0: none), read as N
/// independent Bernoulli choices or, with `one_of`, as one categorical choice among N.
#[derive(Debug, Clone, PartialEq)]
pub struct BernoulliHead {
    /// The offset ±`prior_logit` of each logit towards the prior's choice.
    pub prior_logit: f64,
    /// One categorical choice among the logits ([`categorical`]), not independent ones.
    pub one_of: bool,
}

impl Head for BernoulliHead {
    fn params(&self) -> &[f32] {
        &[]
    }
    fn params_mut(&mut self) -> &mut [f32] {
        &mut []
    }
    fn terms(&self, pass: HeadPass<'_>) -> ActorTerms {
        if self.one_of {
            categorical(self.prior_logit, pass)
        } else {
            bernoulli(self.prior_logit, pass)
        }
    }
    fn shared_terms(&self, _cfg: &PpoConfig, _terms: &mut ActorTerms, _d_params: &mut [f32]) {}
}
