//! Running normalization of the AUVs' observations (`train.low_obs_norm`), as Stable-Baselines3's
//! `VecNormalize`: each feature is shifted by its running mean and divided by its running
//! standard deviation over every observation the training has acted on, then clipped.
//!
//! The environment scales every feature to order 1 (`uwsim::env::observation`), but a feature
//! that varies little about a large value (the distance to Eve of AUVs that work far from it)
//! reaches the first layer as an almost constant input, and the power at the covert bound, which
//! depends on that distance, is a fine function of it. Normalized, its variation spans the
//! unit range.
//!
//! An AUV that is not in the slot's team observes all zeros; its row stays zeros (and is not
//! counted), so that the critic still tells an absent teammate from a present one.

use serde::{Deserialize, Serialize};

/// Added to the variance before its square root, as `VecNormalize`.
const VAR_EPSILON: f64 = 1e-8;

/// A normalized feature is clipped to ±this, as `VecNormalize`'s `clip_obs`.
pub const CLIP: f64 = 10.0;

/// The count the statistics start from (`VecNormalize`'s `epsilon`), so that the first
/// batch's weight is finite.
const INITIAL_COUNT: f64 = 1e-4;

/// One f64 written exactly in a checkpoint (`crate::exact_f64`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct Exact(#[serde(with = "crate::exact_f64")] f64);

/// Running mean and variance of each feature, merged batch by batch (Chan et al.'s parallel
/// update, as `VecNormalize`'s `RunningMeanStd`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObsNorm {
    count: Exact,
    mean: Vec<Exact>,
    var: Vec<Exact>,
}

impl ObsNorm {
    /// Statistics of `features` features, mean 0 and variance 1 before any update.
    pub fn new(features: usize) -> Self {
        Self {
            count: Exact(INITIAL_COUNT),
            mean: vec![Exact(0.0); features],
            var: vec![Exact(1.0); features],
        }
    }

    /// Features per row.
    pub fn features(&self) -> usize {
        self.mean.len()
    }

    /// Whether these are statistics of `features` features: one mean and one variance each,
    /// finite, the variances and the count not negative (what a checkpoint's file must hold).
    pub fn fits(&self, features: usize) -> bool {
        let finite = |xs: &[Exact]| xs.iter().all(|x| x.0.is_finite());
        self.mean.len() == features
            && self.var.len() == features
            && finite(&self.mean)
            && finite(&self.var)
            && self.var.iter().all(|v| v.0 >= 0.0)
            && self.count.0.is_finite()
            && self.count.0 > 0.0
    }

    /// Folds the rows of `rows` (`features` values each) that `counted` marks, and that are not
    /// all zeros, into the statistics.
    pub fn update(&mut self, rows: &[f32], counted: &[bool]) {
        let d = self.features();
        let batch: Vec<&[f32]> = rows
            .chunks_exact(d)
            .zip(counted)
            .filter(|(row, c)| **c && !is_absent(row))
            .map(|(row, _)| row)
            .collect();
        if batch.is_empty() {
            return;
        }
        let n = batch.len() as f64;
        for j in 0..d {
            let m = batch.iter().map(|r| r[j] as f64).sum::<f64>() / n;
            let v = batch.iter().map(|r| (r[j] as f64 - m).powi(2)).sum::<f64>() / n;
            self.merge(j, m, v, n);
        }
        self.count.0 += n;
    }

    /// Merges feature `j`'s batch mean `m` and variance `v` over `n` rows (the count is moved by
    /// the caller once every feature is merged).
    fn merge(&mut self, j: usize, m: f64, v: f64, n: f64) {
        let total = self.count.0 + n;
        let delta = m - self.mean[j].0;
        let m2 = self.var[j].0 * self.count.0 + v * n + delta * delta * self.count.0 * n / total;
        self.mean[j].0 += delta * n / total;
        self.var[j].0 = m2 / total;
    }

    /// Writes the normalized rows of `rows` into `out` (cleared first): (x − mean)/√(var + 1e-8),
    /// clipped to ±[`CLIP`]; a row of zeros stays zeros.
    pub fn normalize_into(&self, rows: &[f32], out: &mut Vec<f32>) {
        out.clear();
        for row in rows.chunks_exact(self.features()) {
            if is_absent(row) {
                out.extend_from_slice(row);
                continue;
            }
            out.extend(
                row.iter()
                    .zip(self.mean.iter().zip(&self.var))
                    .map(|(&x, (m, v))| {
                        ((x as f64 - m.0) / (v.0 + VAR_EPSILON).sqrt()).clamp(-CLIP, CLIP) as f32
                    }),
            );
        }
    }
}

/// Whether `row` is an absent AUV's observation (all zeros).
fn is_absent(row: &[f32]) -> bool {
    row.iter().all(|&x| x == 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two batches merged give the mean and variance of all their rows at once; rows not
    /// counted and absent rows leave them alone.
    #[test]
    fn batches_merge_to_the_statistics_of_all_rows() {
        let rows = [1.0f32, 10.0, 3.0, 14.0, 0.0, 0.0, 5.0, 30.0, 7.0, -2.0];
        let mut norm = ObsNorm::new(2);
        norm.update(&rows[..6], &[true, true, true]);
        norm.update(&rows[6..], &[true, true]);
        norm.update(&[100.0, 100.0], &[false]);
        let (xs, ys) = ([1.0, 3.0, 5.0, 7.0], [10.0, 14.0, 30.0, -2.0]);
        for (j, col) in [xs, ys].iter().enumerate() {
            let m = col.iter().sum::<f64>() / 4.0;
            let v = col.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / 4.0;
            // The initial count's weight (1e-4 of a row at mean 0, variance 1) is all that
            // separates the running statistics from the batch's.
            assert!((norm.mean[j].0 - m).abs() < 1e-3 * m.abs().max(1.0), "{j}");
            assert!((norm.var[j].0 - v).abs() < 1e-3 * v, "{j}");
        }
        assert!((norm.count.0 - 4.0).abs() < 1e-3);
    }

    /// Normalized rows have mean 0 and variance 1 over the rows the statistics came from;
    /// absent rows stay zeros and outliers are clipped.
    #[test]
    fn normalized_rows_are_centred_clipped_and_absent_rows_stay_zero() {
        let rows = [2.0f32, 4.0, 6.0, 8.0];
        let mut norm = ObsNorm::new(1);
        norm.update(&rows, &[true; 4]);
        let mut out = Vec::new();
        norm.normalize_into(&rows, &mut out);
        let mean = out.iter().sum::<f32>() / 4.0;
        let var = out.iter().map(|x| (x - mean) * (x - mean)).sum::<f32>() / 4.0;
        assert!(
            mean.abs() < 1e-3 && (var - 1.0).abs() < 1e-3,
            "{mean} {var}"
        );
        norm.normalize_into(&[0.0, 1e6], &mut out);
        assert_eq!(out, [0.0, CLIP as f32]);
    }

    /// The statistics come back from a checkpoint's JSON bit for bit.
    #[test]
    fn statistics_round_trip_exactly() {
        let mut norm = ObsNorm::new(3);
        norm.update(&[0.1, 0.7, 1.3, 0.2, 0.9, 1.1], &[true, true]);
        let text = serde_json::to_string(&norm).unwrap();
        assert_eq!(serde_json::from_str::<ObsNorm>(&text).unwrap(), norm);
        assert!(norm.fits(3) && !norm.fits(2));
        norm.var.pop();
        assert!(!norm.fits(3));
    }
}
