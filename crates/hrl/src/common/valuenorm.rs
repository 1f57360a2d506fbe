//! Running normalization of value targets (the debiased EMA of the official MAPPO code).

use serde::{Deserialize, Serialize};

/// Running mean and variance of returns, debiased exponential moving averages.
///
/// The critic predicts normalized returns; GAE uses de-normalized values.
///
/// In a checkpoint each field is written as exact text (`crate::exact_f64`), so that a
/// resumed run continues from the same bits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValueNorm {
    #[serde(with = "crate::exact_f64")]
    beta: f64,
    #[serde(with = "crate::exact_f64")]
    mean: f64,
    #[serde(with = "crate::exact_f64")]
    mean_sq: f64,
    #[serde(with = "crate::exact_f64")]
    debias: f64,
}

/// Smallest variance used, for numerical safety.
const MIN_VAR: f64 = 1e-2;

impl ValueNorm {
    /// A normalizer whose averages forget with weight `beta` per update (e.g. 0.99999).
    pub fn new(beta: f64) -> Self {
        Self {
            beta,
            mean: 0.0,
            mean_sq: 0.0,
            debias: 0.0,
        }
    }

    /// Folds a batch of returns into the running statistics.
    pub fn update(&mut self, values: &[f64]) {
        if values.is_empty() {
            return;
        }
        let n = values.len() as f64;
        let m = values.iter().sum::<f64>() / n;
        let m2 = values.iter().map(|v| v * v).sum::<f64>() / n;
        self.mean = self.beta * self.mean + (1.0 - self.beta) * m;
        self.mean_sq = self.beta * self.mean_sq + (1.0 - self.beta) * m2;
        self.debias = self.beta * self.debias + (1.0 - self.beta);
    }

    /// The debiased mean and variance (0 and 1 before any update).
    pub fn stats(&self) -> (f64, f64) {
        if self.debias <= 0.0 {
            return (0.0, 1.0);
        }
        let mean = self.mean / self.debias;
        let var = (self.mean_sq / self.debias - mean * mean).max(MIN_VAR);
        (mean, var)
    }

    /// (x − mean)/std.
    pub fn normalize(&self, x: f64) -> f64 {
        let (m, v) = self.stats();
        (x - m) / v.sqrt()
    }

    /// x·std + mean.
    pub fn denormalize(&self, x: f64) -> f64 {
        let (m, v) = self.stats();
        x * v.sqrt() + m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_before_any_update() {
        let n = ValueNorm::new(0.99);
        assert_eq!(n.normalize(3.0), 3.0);
        assert_eq!(n.denormalize(3.0), 3.0);
    }

    // One update of [2, 4, 6] with any β: debiased mean 4, mean of squares 56/3, var 8/3.
    #[test]
    fn first_update_is_debiased() {
        let mut n = ValueNorm::new(0.99999);
        n.update(&[2.0, 4.0, 6.0]);
        let (m, v) = n.stats();
        assert!(
            (m - 4.0).abs() < 1e-9 && (v - 8.0 / 3.0).abs() < 1e-6,
            "{m} {v}"
        );
        assert!((n.normalize(4.0 + (8.0f64 / 3.0).sqrt()) - 1.0).abs() < 1e-6);
        assert!((n.denormalize(n.normalize(17.0)) - 17.0).abs() < 1e-9);
    }

    #[test]
    fn tracks_a_shifted_distribution() {
        let mut n = ValueNorm::new(0.9);
        for _ in 0..200 {
            n.update(&[99.0, 101.0]);
        }
        let (m, v) = n.stats();
        assert!((m - 100.0).abs() < 1e-6 && (v - 1.0).abs() < 1e-3);
    }
}
