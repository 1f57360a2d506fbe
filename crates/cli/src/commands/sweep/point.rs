//! One finished point of a sweep, `point.json`: what identifies it (scenario, ε, seed, learner,
//! budget), its evaluation per method, and what its training says of itself: the wall time and
//! the convergence line of its evaluation curve.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result};
use hrl::config::Algo;
use serde::{Deserialize, Serialize};

use crate::eval_curve;
use crate::report::Estimate;
use crate::settings::InputError;

/// One point of the sweep and its evaluation (`point.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointDoc {
    /// The scenario: the name of the point's config file (empty in points written before
    /// sweeps took several configs).
    #[serde(default)]
    pub scenario: String,
    /// ε of the point.
    pub epsilon: f64,
    /// Training seed.
    pub seed: u64,
    /// The learner trained.
    pub algo: Algo,
    /// Training episodes.
    pub episodes: usize,
    /// Evaluation episodes per method.
    pub eval_episodes: u64,
    /// Seed of the evaluation episodes.
    pub eval_seed: u64,
    /// Metrics per method: the learner and the baselines.
    pub methods: BTreeMap<String, BTreeMap<String, Estimate>>,
    /// The training's wall time, s, its evaluations during training included but the last
    /// (`metrics.csv`'s last `wall_s`, written before the last round's evaluation), summed over
    /// the processes that trained the point when it was stopped and resumed; `None` for points
    /// written before sweeps recorded it.
    #[serde(default)]
    pub train_s: Option<f64>,
    /// The convergence line of the run's evaluation curve ([`eval_curve::last_quarter_slope`]):
    /// the slope per 1000 episodes of the share of the heuristic's η over the last quarter of
    /// the budget, and its 95 % half-width; `None` with fewer than three points there.
    #[serde(default)]
    pub share_slope_per_kep: Option<Estimate>,
}

impl PointDoc {
    /// The convergence line of the run in `dir` (its `evals.csv`) over `budget` episodes.
    pub fn slope_of(dir: &Path, budget: usize) -> Result<Option<Estimate>> {
        let points = eval_curve::read(&dir.join(eval_curve::FILE))?;
        Ok(eval_curve::last_quarter_slope(&points, budget)
            .map(|(mean, ci95)| Estimate { mean, ci95 }))
    }

    /// Writes the document to `path` atomically (a temporary file, then a rename).
    pub fn write(&self, path: &Path) -> Result<()> {
        let tmp = path.with_extension("json.tmp");
        std::fs::write(&tmp, serde_json::to_string_pretty(self)?)
            .with_context(|| format!("cannot write {}", tmp.display()))?;
        std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
    }

    /// The document at `path`, or `None` when there is none.
    pub fn read(path: &Path) -> Result<Option<PointDoc>> {
        if !path.exists() {
            return Ok(None);
        }
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let doc = serde_json::from_str(&text)
            .map_err(|e| InputError(format!("{}: not a sweep point: {e}", path.display())))?;
        Ok(Some(doc))
    }
}

/// Reads every `*/point.json` under `dir`, sorted by scenario, ε, seed, learner and budget.
pub fn finished_points(dir: &Path) -> Result<Vec<PointDoc>> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| InputError(format!("--collect {}: {e}", dir.display())))?;
    let mut docs = Vec::new();
    for entry in entries.flatten() {
        if let Some(doc) = PointDoc::read(&entry.path().join("point.json"))? {
            docs.push(doc);
        }
    }
    docs.sort_by(|a, b| {
        (&a.scenario, a.epsilon, a.seed, a.algo.name(), a.episodes)
            .partial_cmp(&(&b.scenario, b.epsilon, b.seed, b.algo.name(), b.episodes))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    Ok(docs)
}
