//! `charge.csv`, which `hmappo sweep` writes beside `sweep.csv`: what the fleet's batteries hold
//! after each slot, as a share of their charge at the episode's start, per point and method
//! (the mean over the point's evaluation episodes; `eval.json`'s `fleet_charge_after_slot_NN`).
//! One row per slot, so that scenarios of different lengths share the file.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result, anyhow};

use crate::report::{MethodMetrics, charge_after_slot};

/// The file's header.
pub const HEADER: &str = "scenario,epsilon,seed,algo,method,slot,fleet_charge_share";

/// One slot of one method at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct ChargeRow {
    /// The scenario: the name of the point's config file.
    pub scenario: String,
    /// ε of the point.
    pub epsilon: f64,
    /// The point's seed.
    pub seed: u64,
    /// The point's learner.
    pub algo: String,
    /// The method (`hmappo`, `rationed`, `oracle`, …).
    pub method: String,
    /// The slot, 1-based.
    pub slot: usize,
    /// The fleet's charge after it, a share of the episode's start.
    pub share: f64,
}

/// The rows of one method's metrics at a point (none when it has no per-slot charge).
pub fn rows_of(
    point: (&str, f64, u64, &str),
    method: &str,
    metrics: &MethodMetrics,
) -> Vec<ChargeRow> {
    let (scenario, epsilon, seed, algo) = point;
    (1..)
        .map_while(|slot| {
            metrics.get(&charge_after_slot(slot)).map(|e| ChargeRow {
                scenario: scenario.to_string(),
                epsilon,
                seed,
                algo: algo.to_string(),
                method: method.to_string(),
                slot,
                share: e.mean,
            })
        })
        .collect()
}

/// The file's text.
pub fn csv(rows: &[ChargeRow]) -> String {
    let mut out = format!("{HEADER}\n");
    for r in rows {
        out += &format!(
            "{},{},{},{},{},{},{}\n",
            r.scenario, r.epsilon, r.seed, r.algo, r.method, r.slot, r.share
        );
    }
    out
}

/// Reads `path`.
pub fn read(path: &Path) -> Result<Vec<ChargeRow>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = text.lines();
    if lines.next() != Some(HEADER) {
        return Err(anyhow!("{}: not a charge.csv ({HEADER})", path.display()));
    }
    lines
        .filter(|l| !l.trim().is_empty())
        .enumerate()
        .map(|(i, line)| {
            let bad = || anyhow!("{}: row {} is malformed", path.display(), i + 2);
            let c: Vec<&str> = line.split(',').collect();
            if c.len() != 7 {
                return Err(bad());
            }
            Ok(ChargeRow {
                scenario: c[0].to_string(),
                epsilon: c[1].parse().map_err(|_| bad())?,
                seed: c[2].parse().map_err(|_| bad())?,
                algo: c[3].to_string(),
                method: c[4].to_string(),
                slot: c[5].parse().map_err(|_| bad())?,
                share: c[6].parse().map_err(|_| bad())?,
            })
        })
        .collect()
}

/// The charge curve of `method` on `scenario`: per slot (0 is the episode's start, at 1) the
/// values of the points of the first learner that evaluated it (`hmappo` before `maddpg`, so
/// that a baseline evaluated at both learners' points counts once per seed), one per seed.
pub fn curve(rows: &[ChargeRow], scenario: &str, method: &str) -> Vec<(f64, Vec<f64>)> {
    let of = |r: &&ChargeRow| r.scenario == scenario && r.method == method;
    let Some(algo) = rows.iter().filter(of).map(|r| r.algo.as_str()).min() else {
        return Vec::new();
    };
    let mut by_slot: BTreeMap<usize, Vec<f64>> = BTreeMap::new();
    for r in rows.iter().filter(of).filter(|r| r.algo == algo) {
        by_slot.entry(r.slot).or_default().push(r.share);
    }
    let seeds = by_slot.values().map(Vec::len).max().unwrap_or(0);
    std::iter::once((0.0, vec![1.0; seeds]))
        .chain(by_slot.into_iter().map(|(s, ys)| (s as f64, ys)))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::Estimate;

    #[test]
    fn rows_round_trip_and_curves_start_full() {
        let metrics: MethodMetrics = (1..=3)
            .map(|s| {
                let e = Estimate {
                    mean: 1.0 - 0.25 * s as f64,
                    ci95: 0.0,
                };
                (charge_after_slot(s), e)
            })
            .collect();
        let mut rows = rows_of(("a", 0.05, 1, "hmappo"), "rationed", &metrics);
        rows.extend(rows_of(("a", 0.05, 2, "hmappo"), "rationed", &metrics));
        rows.extend(rows_of(("a", 0.05, 1, "maddpg"), "rationed", &metrics));
        assert_eq!(rows.len(), 9);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("charge.csv");
        std::fs::write(&path, csv(&rows)).unwrap();
        let back = read(&path).unwrap();
        assert_eq!(back, rows);
        let c = curve(&back, "a", "rationed");
        assert_eq!(c.len(), 4);
        assert_eq!(c[0], (0.0, vec![1.0, 1.0]));
        assert_eq!(
            c[3],
            (3.0, vec![0.25, 0.25]),
            "the maddpg points are not counted"
        );
        assert!(curve(&back, "a", "oracle").is_empty());
        std::fs::write(&path, "scenario,slot\n").unwrap();
        assert!(read(&path).is_err());
    }
}
