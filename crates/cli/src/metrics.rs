//! `metrics.csv`: one row per finished episode.

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::Path;

use anyhow::{Context, Result};
use hrl::stats::EpisodeStats;

use crate::settings::InputError;

/// The columns, in order. A learner leaves the columns of statistics it does not compute empty
/// (PPO's `entropy` … `explained_var` for MADDPG, MADDPG's `q_mean` and `noise_std` for H-MAPPO).
pub const COLUMNS: [&str; 21] = [
    "episode",
    "high_reward",
    "low_reward",
    "efficiency",
    "coverage",
    "task_time_s",
    "completion_ratio",
    "covertness",
    "task_efficiency",
    "energy_j",
    "selected_mean",
    "kl_mean",
    "actor_loss",
    "critic_loss",
    "entropy",
    "approx_kl",
    "clip_frac",
    "explained_var",
    "q_mean",
    "noise_std",
    "wall_s",
];

/// One CSV line for `s` (low-level update statistics; `wall_s` the run's training time so far,
/// summed over the processes that trained it: see [`trained_s`]).
pub fn row(s: &EpisodeStats, wall_s: f64) -> String {
    let u = &s.low_update;
    let measured = [
        s.high_reward,
        s.low_reward,
        s.efficiency,
        s.coverage,
        s.task_time_s,
        s.completion_ratio,
        s.covertness,
        s.task_efficiency,
        s.energy_j,
        s.selected_mean,
        s.kl_mean,
        u.actor_loss,
        u.critic_loss,
    ];
    let learner_specific = [
        u.entropy,
        u.approx_kl,
        u.clip_frac,
        u.explained_var,
        u.q_mean,
        u.noise_std,
    ];
    let mut line = s.episode.to_string();
    for x in measured {
        line.push_str(&format!(",{x}"));
    }
    for x in learner_specific {
        line.push(',');
        if let Some(x) = x {
            line.push_str(&format!("{x}"));
        }
    }
    line.push_str(&format!(",{wall_s:.3}"));
    line
}

/// Appends rows to `metrics.csv`, creating it with its header.
pub struct MetricsWriter {
    file: File,
}

impl MetricsWriter {
    /// Opens `path` for appending; writes the header if the file is new or empty, and refuses
    /// a file whose header has other columns (a run written by another version of hmappo).
    pub fn open(path: &Path) -> Result<Self> {
        let fresh = std::fs::metadata(path)
            .map(|m| m.len() == 0)
            .unwrap_or(true);
        if !fresh {
            check_header(path)?;
        }
        let mut file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .with_context(|| format!("cannot open {}", path.display()))?;
        if fresh {
            writeln!(file, "{}", COLUMNS.join(","))?;
        }
        Ok(Self { file })
    }

    /// Appends the rows and flushes them to disk.
    pub fn append(&mut self, rows: &[String]) -> Result<()> {
        for r in rows {
            writeln!(self.file, "{r}")?;
        }
        self.file.flush()?;
        Ok(())
    }
}

/// Refuses a `metrics.csv` whose header is not [`COLUMNS`].
fn check_header(path: &Path) -> Result<()> {
    let mut header = String::new();
    BufReader::new(File::open(path).with_context(|| format!("cannot read {}", path.display()))?)
        .read_line(&mut header)?;
    if header.trim_end() == COLUMNS.join(",") {
        return Ok(());
    }
    Err(InputError(format!(
        "{}: its columns are not this version's ({}); train into a new folder",
        path.display(),
        COLUMNS.join(",")
    ))
    .into())
}

/// Keeps only the header and the rows of episodes below `episodes_done` (rows written after
/// the last checkpoint are dropped on resume). Rewrites the file atomically.
pub fn truncate_to(path: &Path, episodes_done: usize) -> Result<()> {
    if !path.exists() {
        return Ok(());
    }
    let reader = BufReader::new(
        File::open(path).with_context(|| format!("cannot read {}", path.display()))?,
    );
    let mut kept = Vec::new();
    for (i, line) in reader.lines().enumerate() {
        let line = line?;
        if i == 0 {
            kept.push(line);
            continue;
        }
        let episode: Option<usize> = line.split(',').next().and_then(|x| x.parse().ok());
        if matches!(episode, Some(e) if e < episodes_done) {
            kept.push(line);
        }
    }
    let tmp = path.with_extension("csv.tmp");
    std::fs::write(&tmp, kept.join("\n") + "\n")?;
    std::fs::rename(&tmp, path)?;
    Ok(())
}

/// The training time a run's `metrics.csv` ends at, s: its last row's `wall_s`, 0 for a file
/// that is missing or has no rows. A resumed run counts on from it, so that a run stopped and
/// resumed, in one process or several, reports the time its kept episodes took, once (the
/// episodes after the last checkpoint, which a resume drops and trains again, are not counted
/// twice).
pub fn trained_s(path: &Path) -> Result<f64> {
    if !path.exists() {
        return Ok(0.0);
    }
    let rows = read(path)?;
    Ok(rows
        .last()
        .and_then(|r| r.last().copied())
        .filter(|t| t.is_finite())
        .unwrap_or(0.0))
}

/// Reads `metrics.csv` back as rows of numbers, in the order of [`COLUMNS`] (an empty cell, a
/// statistic the learner does not compute, as NaN).
pub fn read(path: &Path) -> Result<Vec<Vec<f64>>> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut rows = Vec::new();
    for line in text.lines().skip(1).filter(|l| !l.is_empty()) {
        let cell = |x: &str| {
            if x.is_empty() {
                Ok(f64::NAN)
            } else {
                x.parse::<f64>()
            }
        };
        let row: Result<Vec<f64>, _> = line.split(',').map(cell).collect();
        rows.push(row.with_context(|| format!("bad row in {}: {line}", path.display()))?);
    }
    Ok(rows)
}
