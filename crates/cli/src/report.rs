//! What several commands report alike: a mean with its 95 % interval, the metrics read off
//! evaluation episodes, and the checks of flags they share.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use hrl::stats::{EpisodeStats, mean_ci95};
use serde::{Deserialize, Serialize};

/// A mean with the half-width of its 95 % confidence interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Estimate {
    /// Mean over episodes.
    pub mean: f64,
    /// Half-width of the 95 % interval.
    pub ci95: f64,
}

/// The metrics of one method.
pub type MethodMetrics = BTreeMap<String, Estimate>;

/// A metric's name in `eval.json` and how to read it off an episode.
pub type Metric = (&'static str, fn(&EpisodeStats) -> f64);

/// The metrics of `eval.json` (and the columns of `sweep.csv`), in order.
pub const METRICS: [Metric; 15] = [
    ("efficiency", |s| s.efficiency),
    ("completion_ratio", |s| s.completion_ratio),
    ("arrival_ratio", |s| s.arrival_ratio),
    ("covertness", |s| s.covertness),
    ("eve_kl_mean", |s| s.eve_kl_mean),
    ("eve_kl_max", |s| s.eve_kl_max),
    ("detection_error_lb_min", |s| s.detection_error_lb_min),
    ("task_efficiency", |s| s.task_efficiency),
    ("coverage", |s| s.coverage),
    ("task_time_s", |s| s.task_time_s),
    ("move_s", |s| s.move_s),
    ("upload_s", |s| s.upload_s),
    ("energy_j", |s| s.energy_j),
    ("selected_mean", |s| s.selected_mean),
    ("fleet_charge_left", |s| s.charge_left()),
];

/// The name in `eval.json` of the fleet's charge after slot `slot` (1-based), a share of its
/// charge at the episode's start: `fleet_charge_after_slot_01`, … (zero-padded, so that the
/// names sort in slot order).
pub fn charge_after_slot(slot: usize) -> String {
    format!("fleet_charge_after_slot_{slot:02}")
}

/// Every metric of [`METRICS`] over `stats`, and the fleet's charge after each slot
/// ([`charge_after_slot`]): mean and 95 % half-width over episodes.
pub fn summarize(stats: &[EpisodeStats]) -> MethodMetrics {
    let estimate = |xs: &[f64]| {
        let (mean, ci95) = mean_ci95(xs);
        Estimate { mean, ci95 }
    };
    let mut metrics: MethodMetrics = METRICS
        .iter()
        .map(|(name, f)| {
            (
                name.to_string(),
                estimate(&stats.iter().map(f).collect::<Vec<_>>()),
            )
        })
        .collect();
    let slots = stats
        .iter()
        .map(|s| s.charge_by_slot.len())
        .max()
        .unwrap_or(0);
    for k in 0..slots {
        let xs: Vec<f64> = stats
            .iter()
            .filter_map(|s| s.charge_by_slot.get(k).copied())
            .collect();
        metrics.insert(charge_after_slot(k + 1), estimate(&xs));
    }
    metrics
}

/// `runs/<prefix>-<config file name>`, the default output folder of `sweep` and `tradeoff`.
pub fn default_out_for(config: &Path, prefix: &str) -> PathBuf {
    PathBuf::from("runs").join(format!("{prefix}-{}", config_name(config)))
}

/// The name of a config: its file name without the extension (`paper` for configs/paper.toml).
pub fn config_name(config: &Path) -> String {
    config
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("config")
        .to_string()
}

/// Writes `doc` as pretty JSON to `path`.
pub fn write_json<T: Serialize>(path: &Path, doc: &T) -> Result<()> {
    std::fs::write(path, serde_json::to_string_pretty(doc)?)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Reports a finished command: with `json`, `doc` on one line of stdout and nothing else there;
/// otherwise `table` on stdout and, on stderr, where `path` and the `figures` folder went.
pub fn announce<T: Serialize>(
    doc: &T,
    json: bool,
    table: &str,
    path: &Path,
    figures: &Path,
) -> Result<()> {
    if json {
        println!("{}", serde_json::to_string(doc)?);
    } else {
        print!("{table}");
        eprintln!("wrote {} and {}", path.display(), figures.display());
    }
    Ok(())
}
