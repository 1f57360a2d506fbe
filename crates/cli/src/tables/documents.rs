//! The documents that `hmappo eval` (`eval.json`), `hmappo tradeoff` (`tradeoff.json`) and
//! `hmappo sweep` (`sweep.csv`) write, one schema each: the commands write these types and the
//! results pages read them back.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result, anyhow};
use hrl::stats::mean_ci95_t;
use serde::{Deserialize, Serialize};

use crate::report::{Estimate, MethodMetrics};

/// Reads and parses a JSON document.
fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    serde_json::from_str(&text)
        .with_context(|| format!("{}: not the expected document", path.display()))
}

/// `eval.json`: every method's metrics on the same seeded episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalDoc {
    /// Evaluation episodes per method.
    pub episodes: u64,
    /// Seed of the evaluation episodes.
    pub seed: u64,
    /// ε of the evaluated scenario.
    pub epsilon: f64,
    /// Method name (`hmappo_1`, `heuristic`, …) → metric → estimate over episodes.
    pub methods: BTreeMap<String, MethodMetrics>,
}

impl EvalDoc {
    /// Reads `path`.
    pub fn read(path: &Path) -> Result<Self> {
        read_json(path)
    }

    /// `metric` of `method`, failing with the names when it is missing.
    pub fn get(&self, method: &str, metric: &str) -> Result<Estimate> {
        self.methods
            .get(method)
            .and_then(|m| m.get(metric))
            .copied()
            .ok_or_else(|| anyhow!("eval document: no {metric} for {method}"))
    }

    /// The runs of a learner (`hmappo` → `hmappo_1`, `hmappo_2`, …, or `hmappo` alone), in
    /// seed order.
    pub fn runs_of(&self, learner: &str) -> Vec<&str> {
        let mut runs: Vec<(u64, &str)> = self
            .methods
            .keys()
            .filter_map(|k| {
                if k == learner {
                    return Some((0, k.as_str()));
                }
                let n = k.strip_prefix(learner)?.strip_prefix('_')?.parse().ok()?;
                Some((n, k.as_str()))
            })
            .collect();
        runs.sort();
        runs.into_iter().map(|(_, k)| k).collect()
    }

    /// A learner's `metric` over its runs: the mean of the per-run means with a Student-t
    /// 95 % interval over runs (NaN for a single run).
    pub fn over_runs(&self, learner: &str, metric: &str) -> Result<Estimate> {
        let xs = self
            .runs_of(learner)
            .iter()
            .map(|r| self.get(r, metric).map(|e| e.mean))
            .collect::<Result<Vec<f64>>>()?;
        if xs.is_empty() {
            return Err(anyhow!("eval document: no run of {learner}"));
        }
        let (mean, ci95) = mean_ci95_t(&xs);
        let ci95 = if xs.len() < 2 { f64::NAN } else { ci95 };
        Ok(Estimate { mean, ci95 })
    }
}

/// One row of `sweep.csv`: a method evaluated at one (scenario, ε, seed) point.
#[derive(Debug, Clone)]
pub struct SweepRow {
    /// The scenario: the name of the point's config file.
    pub scenario: String,
    /// ε of the point.
    pub epsilon: f64,
    /// `hmappo`, `maddpg`, `random`, `heuristic`, `oracle`, ….
    pub method: String,
    /// Column → value (metrics and their `_ci95` columns).
    pub values: BTreeMap<String, f64>,
}

/// Reads `sweep.csv`.
pub fn read_sweep(path: &Path) -> Result<Vec<SweepRow>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .ok_or_else(|| anyhow!("{}: no column {name}", path.display()))
    };
    let (scenario, eps, method) = (col("scenario")?, col("epsilon")?, col("method")?);
    lines
        .filter(|l| !l.trim().is_empty())
        .enumerate()
        .map(|(i, line)| {
            let cells: Vec<&str> = line.split(',').collect();
            let bad = || anyhow!("{}: row {} is malformed", path.display(), i + 2);
            if cells.len() != header.len() {
                return Err(bad());
            }
            let values = header
                .iter()
                .zip(&cells)
                .filter_map(|(h, c)| c.parse::<f64>().ok().map(|x| (h.to_string(), x)))
                .collect();
            Ok(SweepRow {
                scenario: cells[scenario].to_string(),
                epsilon: cells[eps].parse().map_err(|_| bad())?,
                method: cells[method].to_string(),
                values,
            })
        })
        .collect()
}

/// `metric` of `method` at `epsilon` over the sweep's seeds: the mean of the points' means
/// with a Student-t 95 % interval over seeds, and the number of seeds.
pub fn sweep_over_seeds(
    rows: &[SweepRow],
    epsilon: f64,
    method: &str,
    metric: &str,
) -> Option<(Estimate, usize)> {
    let xs: Vec<f64> = rows
        .iter()
        .filter(|r| r.epsilon == epsilon && r.method == method)
        .filter_map(|r| r.values.get(metric).copied())
        .collect();
    if xs.is_empty() {
        return None;
    }
    let (mean, ci95) = mean_ci95_t(&xs);
    Some((Estimate { mean, ci95 }, xs.len()))
}

/// One (ε, policy) point of `tradeoff.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TradeoffPoint {
    /// ε of the point.
    pub epsilon: f64,
    /// `team-1` … `team-N`, `heuristic` or `oracle`.
    pub policy: String,
    /// Cooperation efficiency η, 1/s.
    pub efficiency: Estimate,
    /// Share of covert slices.
    pub covertness: Estimate,
    /// Eve's mean D over the transmitting slices, nats.
    pub eve_kl_mean: Estimate,
    /// Eve's largest D over them, nats (per episode).
    pub eve_kl_max: Estimate,
    /// Eve's smallest detection-error lower bound 1 − √(D/2) (per episode).
    pub detection_error_lb_min: Estimate,
    /// Share of selected AUVs that delivered.
    pub completion_ratio: Estimate,
    /// T_task, s.
    pub task_time_s: Estimate,
    /// AUVs selected per slot.
    pub selected_mean: Estimate,
    /// The oracle's share of slots whose best team is not all N AUVs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub not_everyone_share: Option<f64>,
}

/// `tradeoff.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TradeoffDoc {
    /// Episodes per point.
    pub episodes: u64,
    /// Seed of the episodes.
    pub seed: u64,
    /// Every point, ε in the order given, then team-1 … team-N, heuristic, oracle.
    pub points: Vec<TradeoffPoint>,
}

impl TradeoffDoc {
    /// Reads `path`.
    pub fn read(path: &Path) -> Result<Self> {
        read_json(path)
    }

    /// The ε values, in the order of the document.
    pub fn epsilons(&self) -> Vec<f64> {
        let mut out: Vec<f64> = Vec::new();
        for p in &self.points {
            if !out.contains(&p.epsilon) {
                out.push(p.epsilon);
            }
        }
        out
    }

    /// The point of `policy` at `epsilon`.
    pub fn point(&self, epsilon: f64, policy: &str) -> Result<&TradeoffPoint> {
        self.points
            .iter()
            .find(|p| p.epsilon == epsilon && p.policy == policy)
            .ok_or_else(|| anyhow!("tradeoff document: no {policy} at ε = {epsilon}"))
    }
}
