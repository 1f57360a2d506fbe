//! A sweep over training budgets (`hmappo sweep --episodes 2000,5000,…`) as read back from its
//! `sweep.csv`: per learner and config, per budget, the seeds' shares of the heuristic's η,
//! completion, covert share, wall time and convergence lines. The sample-efficiency figure
//! (`crate::plot::budget`) and the results section draw on it.

use std::collections::BTreeMap;

use anyhow::{Result, anyhow};

use super::documents::SweepRow;

/// One learner and config at one budget, over seeds.
#[derive(Debug, Default)]
pub struct Cell {
    /// η as a share of the heuristic's on the same episodes, per seed.
    pub share: Vec<f64>,
    /// Completion ratio, per seed.
    pub completion: Vec<f64>,
    /// Share of covert slices, per seed.
    pub covert: Vec<f64>,
    /// The training's wall time, s, per seed that recorded it.
    pub train_s: Vec<f64>,
    /// Runs whose convergence line's 95 % interval includes zero or lies below it.
    pub flat: usize,
    /// Runs with a convergence line.
    pub lines: usize,
}

/// Per (config, learner), per budget, its [`Cell`].
pub type Budgets = BTreeMap<(String, String), BTreeMap<u64, Cell>>;

/// The learners' rows of `rows` (a sweep over budgets) grouped by (config, learner) and budget,
/// each η as a share of the heuristic's row of the same scenario and ε.
pub fn cells(rows: &[SweepRow]) -> Result<Budgets> {
    let value = |r: &SweepRow, c: &str| r.values.get(c).copied();
    let mut out = Budgets::new();
    for r in rows
        .iter()
        .filter(|r| r.method == "hmappo" || r.method == "maddpg")
    {
        let budget = value(r, "episodes").ok_or_else(|| {
            anyhow!(
                "sweep.csv: a {} row without its budget (episodes)",
                r.method
            )
        })?;
        let heuristic = rows
            .iter()
            .find(|h| h.method == "heuristic" && h.scenario == r.scenario && h.epsilon == r.epsilon)
            .and_then(|h| value(h, "efficiency"))
            .ok_or_else(|| {
                anyhow!(
                    "sweep.csv: no heuristic row for {} at ε = {}",
                    r.scenario,
                    r.epsilon
                )
            })?;
        let cell = out
            .entry((r.scenario.clone(), r.method.clone()))
            .or_default()
            .entry(budget as u64)
            .or_default();
        let get = |c: &str| {
            value(r, c).ok_or_else(|| anyhow!("sweep.csv: a {} row without {c}", r.method))
        };
        cell.share.push(get("efficiency")? / heuristic);
        cell.completion.push(get("completion_ratio")?);
        cell.covert.push(get("covertness")?);
        cell.train_s.extend(value(r, "train_s"));
        if let (Some(b), Some(h)) = (
            value(r, "share_slope_per_kep"),
            value(r, "share_slope_per_kep_ci95"),
        ) {
            cell.lines += 1;
            cell.flat += usize::from(b - h <= 0.0);
        }
    }
    Ok(out)
}
