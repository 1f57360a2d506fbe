//! Per-episode statistics, as plain numbers. The metric definitions are in `docs/ALGORITHMS.md`.

use uwsim::{EveTally, SlotOutcome};

/// What one update of a learner measured. The losses and gradient norms are every learner's;
/// the optional fields are one learner's (PPO: entropy, KL, clip share, explained variance;
/// MADDPG: Q values and exploration noise) and `None` for the other, so that nothing reports a
/// statistic it does not compute.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UpdateStats {
    /// PPO: the clipped surrogate loss; MADDPG: −Q of the actors' own actions plus the action
    /// regularizer (to minimize).
    pub actor_loss: f64,
    /// PPO: the clipped value loss, normalized units; MADDPG: the critics' mean squared TD error.
    pub critic_loss: f64,
    /// Actor gradient norm before clipping.
    pub actor_grad_norm: f64,
    /// Critic gradient norm before clipping.
    pub critic_grad_norm: f64,
    /// PPO: mean policy entropy.
    pub entropy: Option<f64>,
    /// PPO: approximate KL(old‖new), the (r − 1) − ln r estimator.
    pub approx_kl: Option<f64>,
    /// PPO: share of rows whose ratio left [1 − ε, 1 + ε].
    pub clip_frac: Option<f64>,
    /// PPO: explained variance of the critic on the update's data (before the update).
    pub explained_var: Option<f64>,
    /// MADDPG: the critics' mean Q of the batch's actions.
    pub q_mean: Option<f64>,
    /// MADDPG: the standard deviation of the exploration noise.
    pub noise_std: Option<f64>,
}

impl UpdateStats {
    /// Mean of several updates' statistics (an optional field: over the updates that have it).
    pub fn mean(all: &[UpdateStats]) -> UpdateStats {
        // Term by term, each divided first (the order the figures were always computed in).
        let mean_of = |xs: &[f64]| {
            let n = xs.len().max(1) as f64;
            xs.iter().fold(0.0, |m, x| m + x / n)
        };
        let plain = |f: fn(&UpdateStats) -> f64| mean_of(&all.iter().map(f).collect::<Vec<_>>());
        let optional = |f: fn(&UpdateStats) -> Option<f64>| {
            let some: Vec<f64> = all.iter().filter_map(f).collect();
            (!some.is_empty()).then(|| mean_of(&some))
        };
        UpdateStats {
            actor_loss: plain(|s| s.actor_loss),
            critic_loss: plain(|s| s.critic_loss),
            actor_grad_norm: plain(|s| s.actor_grad_norm),
            critic_grad_norm: plain(|s| s.critic_grad_norm),
            entropy: optional(|s| s.entropy),
            approx_kl: optional(|s| s.approx_kl),
            clip_frac: optional(|s| s.clip_frac),
            explained_var: optional(|s| s.explained_var),
            q_mean: optional(|s| s.q_mean),
            noise_std: optional(|s| s.noise_std),
        }
    }
}

/// What one episode measured (the columns of `metrics.csv`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EpisodeStats {
    /// Index of the episode in the run (0-based).
    pub episode: usize,
    /// Mean high-level reward per slot.
    pub high_reward: f64,
    /// Mean low-level reward per agent-slice.
    pub low_reward: f64,
    /// Cooperation efficiency η = ς / T_task, mean over slots, 1/s.
    pub efficiency: f64,
    /// Coverage ς, mean over slots.
    pub coverage: f64,
    /// T_task, mean over slots, s.
    pub task_time_s: f64,
    /// Share of selected AUVs that delivered all their data within the slot, mean over slots.
    pub completion_ratio: f64,
    /// Share of selected AUVs that reached their sub-target (delivered or not), mean over slots:
    /// with the completion ratio, it tells a failed flight from a failed upload.
    pub arrival_ratio: f64,
    /// Move delay T^m of the selected AUVs, s, mean over them and over slots (Δτ·T for an AUV
    /// that never arrived).
    pub move_s: f64,
    /// Upload delay T^up of the selected AUVs that arrived, s, mean over them and over the
    /// slots that had any (0 for an episode without arrivals).
    pub upload_s: f64,
    /// Share of slices in which the team was covert.
    pub covertness: f64,
    /// Coverage per kJ spent, mean over slots.
    pub task_efficiency: f64,
    /// Energy spent by the team in the episode, J.
    pub energy_j: f64,
    /// AUVs selected per slot, mean.
    pub selected_mean: f64,
    /// What the fleet's batteries hold after each slot, as a share of their charge at the
    /// episode's start, one value per slot.
    pub charge_by_slot: Vec<f64>,
    /// The team's D(P0‖P1) per slice, mean, nats.
    pub kl_mean: f64,
    /// Eve's D(P0‖P1) over the slices in which at least one AUV transmits, mean, nats.
    pub eve_kl_mean: f64,
    /// The largest D of those slices, nats.
    pub eve_kl_max: f64,
    /// The smallest detection-error lower bound 1 − √(D/2) of those slices (≥ 1 − ε: covert).
    pub detection_error_lb_min: f64,
    /// The low level's update statistics for the round this episode belonged to.
    pub low_update: UpdateStats,
    /// The high level's update statistics for that round.
    pub high_update: UpdateStats,
}

/// Sums slot outcomes into an episode's statistics.
#[derive(Debug, Clone, Default)]
pub struct EpisodeAccumulator {
    slots: usize,
    slices: usize,
    agent_slices: usize,
    covert_slices: f64,
    kl_sum: f64,
    eve: EveTally,
    high_reward: f64,
    low_reward: f64,
    efficiency: f64,
    coverage: f64,
    task_time_s: f64,
    completion: f64,
    arrival: f64,
    move_s: f64,
    upload_s: f64,
    upload_slots: usize,
    task_efficiency: f64,
    energy_j: f64,
    selected: f64,
    charge_by_slot: Vec<f64>,
}

impl EpisodeAccumulator {
    /// Adds one finished slot.
    pub fn add(&mut self, o: &SlotOutcome) {
        self.slots += 1;
        self.slices += o.slices;
        self.agent_slices += o.slices * o.selected;
        self.covert_slices += o.covert_fraction * o.slices as f64;
        self.kl_sum += o.kl_sum;
        self.eve.merge(&o.eve);
        self.high_reward += o.high_reward;
        self.low_reward += o.mean_low_reward * (o.slices * o.selected) as f64;
        self.efficiency += o.efficiency_per_s;
        self.coverage += o.coverage;
        self.task_time_s += o.task_time_s;
        self.completion += o.completion_ratio;
        let team = || o.auvs.iter().filter(|a| a.selected);
        let arrived: Vec<_> = team().filter(|a| a.arrived).collect();
        self.arrival += arrived.len() as f64 / o.selected.max(1) as f64;
        self.move_s += team().map(|a| a.move_s).sum::<f64>() / o.selected.max(1) as f64;
        if !arrived.is_empty() {
            self.upload_s += arrived.iter().map(|a| a.upload_s).sum::<f64>() / arrived.len() as f64;
            self.upload_slots += 1;
        }
        self.task_efficiency += if o.energy_j > 0.0 {
            o.coverage / (o.energy_j / 1000.0)
        } else {
            0.0
        };
        self.energy_j += o.energy_j;
        self.selected += o.selected as f64;
        self.charge_by_slot.push(o.fleet_charge_share);
    }

    /// The episode's statistics (update statistics left at zero for the caller to fill).
    pub fn finish(&self, episode: usize) -> EpisodeStats {
        let s = self.slots.max(1) as f64;
        EpisodeStats {
            episode,
            high_reward: self.high_reward / s,
            low_reward: self.low_reward / self.agent_slices.max(1) as f64,
            efficiency: self.efficiency / s,
            coverage: self.coverage / s,
            task_time_s: self.task_time_s / s,
            completion_ratio: self.completion / s,
            arrival_ratio: self.arrival / s,
            move_s: self.move_s / s,
            upload_s: self.upload_s / self.upload_slots.max(1) as f64,
            covertness: self.covert_slices / self.slices.max(1) as f64,
            task_efficiency: self.task_efficiency / s,
            energy_j: self.energy_j,
            selected_mean: self.selected / s,
            charge_by_slot: self.charge_by_slot.clone(),
            kl_mean: self.kl_sum / self.slices.max(1) as f64,
            eve_kl_mean: self.eve.kl_mean(),
            eve_kl_max: self.eve.kl_max,
            detection_error_lb_min: self.eve.detection_error_lb_min(),
            ..EpisodeStats::default()
        }
    }
}

impl EpisodeStats {
    /// What the fleet's batteries hold at the episode's end, as a share of their charge at its
    /// start (1 before any slot).
    pub fn charge_left(&self) -> f64 {
        self.charge_by_slot.last().copied().unwrap_or(1.0)
    }
}

/// Explained variance 1 − Var(returns − values)/Var(returns); 0 when the returns do not vary.
pub fn explained_variance(values: &[f64], returns: &[f64]) -> f64 {
    let n = returns.len();
    if n < 2 {
        return 0.0;
    }
    let var = |x: &dyn Fn(usize) -> f64| {
        let m = (0..n).map(x).sum::<f64>() / n as f64;
        (0..n).map(|i| (x(i) - m).powi(2)).sum::<f64>() / n as f64
    };
    let var_r = var(&|i| returns[i]);
    if var_r <= 1e-12 {
        return 0.0;
    }
    1.0 - var(&|i| returns[i] - values[i]) / var_r
}

/// Mean and standard error of the mean (NaN for no samples, 0 error for one).
fn mean_sem(xs: &[f64]) -> (f64, f64) {
    let n = xs.len();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = xs.iter().sum::<f64>() / n as f64;
    if n < 2 {
        return (mean, 0.0);
    }
    let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    (mean, (var / n as f64).sqrt())
}

/// Mean and half-width of the 95 % confidence interval, normal approximation (1.96 standard
/// errors): for many samples, such as evaluation episodes.
pub fn mean_ci95(xs: &[f64]) -> (f64, f64) {
    let (mean, sem) = mean_sem(xs);
    (mean, 1.96 * sem)
}

/// Student's t quantile t₀.₉₇₅(df): tabled to 10 degrees of freedom, linear to 2.042 at 30,
/// 1.96 beyond; 0 for no degree of freedom (no interval can be given).
fn t975(df: usize) -> f64 {
    const T: [f64; 10] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
    ];
    match df {
        0 => 0.0,
        1..=10 => T[df - 1],
        11..=30 => 2.228 - (df - 10) as f64 * (2.228 - 2.042) / 20.0,
        _ => 1.96,
    }
}

/// Mean and half-width of the 95 % confidence interval with Student's t quantile t₀.₉₇₅(n − 1):
/// for a handful of samples, such as seeds, where 1.96 would understate the interval.
pub fn mean_ci95_t(xs: &[f64]) -> (f64, f64) {
    let (mean, sem) = mean_sem(xs);
    (mean, t975(xs.len().saturating_sub(1)) * sem)
}

/// The least-squares line through the points `(xs[i], ys[i])`: its slope and the half-width of
/// the slope's 95 % confidence interval, t₀.₉₇₅(n − 2) · s / √Σ(x − x̄)², with s² the residuals'
/// sum of squares over n − 2. `None` for fewer than three points or when every x is the same.
pub fn slope_ci95(xs: &[f64], ys: &[f64]) -> Option<(f64, f64)> {
    let n = xs.len().min(ys.len());
    if n < 3 {
        return None;
    }
    let (xs, ys) = (&xs[..n], &ys[..n]);
    let x_mean = xs.iter().sum::<f64>() / n as f64;
    let y_mean = ys.iter().sum::<f64>() / n as f64;
    let sxx: f64 = xs.iter().map(|x| (x - x_mean).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let sxy: f64 = xs
        .iter()
        .zip(ys)
        .map(|(x, y)| (x - x_mean) * (y - y_mean))
        .sum();
    let slope = sxy / sxx;
    let residuals: f64 = xs
        .iter()
        .zip(ys)
        .map(|(x, y)| (y - y_mean - slope * (x - x_mean)).powi(2))
        .sum();
    let s = (residuals / (n - 2) as f64).sqrt();
    Some((slope, t975(n - 2) * s / sxx.sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ci_of_known_samples() {
        let (m, h) = mean_ci95(&[1.0, 2.0, 3.0, 4.0]);
        // s = 1.290994, h = 1.96·s/2 = 1.265174
        assert!((m - 2.5).abs() < 1e-12 && (h - 1.265_174).abs() < 1e-6);
        // s = 1, n = 3: 4.303 / √3 = 2.484339
        let (m, h) = mean_ci95_t(&[1.0, 2.0, 3.0]);
        assert!((m - 2.0).abs() < 1e-12 && (h - 2.484_339).abs() < 1e-6);
        assert_eq!(mean_ci95_t(&[5.0]), (5.0, 0.0));
    }

    #[test]
    fn slope_of_known_points() {
        // y = 2x + (1, −1, −1, 1): slope 2; residuals after the fit (the offsets have no
        // slope of their own) sum to 4, s = √(4/2), Σ(x − x̄)² = 5, t(2) = 4.303.
        let (b, h) = slope_ci95(&[0.0, 1.0, 2.0, 3.0], &[1.0, 1.0, 3.0, 7.0]).unwrap();
        assert!((b - 2.0).abs() < 1e-12);
        assert!((h - 4.303 * (2.0f64).sqrt() / 5.0f64.sqrt()).abs() < 1e-9);
        // A line exactly: no width.
        let (b, h) = slope_ci95(&[1.0, 2.0, 3.0], &[5.0, 4.0, 3.0]).unwrap();
        assert!((b + 1.0).abs() < 1e-12 && h.abs() < 1e-12);
        assert!(slope_ci95(&[1.0, 2.0], &[1.0, 2.0]).is_none());
        assert!(slope_ci95(&[1.0; 4], &[1.0, 2.0, 3.0, 4.0]).is_none());
    }

    #[test]
    fn explained_variance_cases() {
        let r = [1.0, 2.0, 3.0, 4.0];
        assert!((explained_variance(&r, &r) - 1.0).abs() < 1e-12);
        assert!(explained_variance(&[2.5; 4], &r).abs() < 1e-12);
        assert_eq!(explained_variance(&[0.0; 4], &[1.0; 4]), 0.0);
    }

    #[test]
    fn accumulator_weights_low_reward_by_agent_slices() {
        let mut acc = EpisodeAccumulator::default();
        acc.add(&SlotOutcome {
            slices: 10,
            selected: 1,
            mean_low_reward: 1.0,
            covert_fraction: 1.0,
            ..Default::default()
        });
        acc.add(&SlotOutcome {
            slices: 10,
            selected: 3,
            mean_low_reward: 3.0,
            covert_fraction: 0.5,
            ..Default::default()
        });
        let e = acc.finish(0);
        assert!((e.low_reward - 2.5).abs() < 1e-12);
        assert!((e.covertness - 0.75).abs() < 1e-12);
        assert!((e.selected_mean - 2.0).abs() < 1e-12);
    }

    // Eve's measures pool the transmitting slices of every slot: the mean weighs each slice, the
    // maximum and the detection-error bound follow the worst one.
    #[test]
    fn eve_measures_pool_the_transmitting_slices() {
        let tally = |kls: &[f64]| {
            let mut t = EveTally::default();
            kls.iter().for_each(|&k| t.add(k));
            t
        };
        let mut acc = EpisodeAccumulator::default();
        for kls in [&[0.001, 0.003][..], &[0.002][..], &[][..]] {
            acc.add(&SlotOutcome {
                eve: tally(kls),
                ..Default::default()
            });
        }
        let e = acc.finish(0);
        assert!((e.eve_kl_mean - 0.002).abs() < 1e-15);
        assert_eq!(e.eve_kl_max, 0.003);
        assert!((e.detection_error_lb_min - (1.0 - (0.0015f64).sqrt())).abs() < 1e-15);
        let silent = EpisodeAccumulator::default().finish(0);
        assert_eq!(
            (silent.eve_kl_mean, silent.detection_error_lb_min),
            (0.0, 1.0)
        );
    }
}
