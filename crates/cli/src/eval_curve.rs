//! Evaluation during training: every `train.eval_every` episodes and at the end, the run plays
//! its greedy policy on a fixed set of evaluation episodes and appends a row to `evals.csv`
//! (the episode count, each metric's mean and 95 % half-width, and the heuristic's η on the
//! same episodes as a reference). The curve is what judges convergence: a greedy policy on
//! fixed episodes, not the noisy training reward.

use std::fs::OpenOptions;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use hrl::evaluate::{Heuristic, evaluate_parallel};
use hrl::learner::Learner;
use hrl::seed::{Stream, derive};
use hrl::stats::mean_ci95;
use uwsim::Scenario;

use crate::report::{Estimate, METRICS, summarize};
use crate::settings::{InputError, Settings};

/// The file name of the curve in a run folder.
pub const FILE: &str = "evals.csv";

/// The header of `evals.csv`: `episode`, each metric of [`METRICS`] and its `_ci95`, the
/// heuristic's η and its `_ci95` on the same episodes, and `eval_s` (the evaluation's wall
/// time, the one column that is not the same bits from run to run).
pub fn header() -> String {
    let mut cols = vec!["episode".to_string()];
    for (name, _) in METRICS {
        cols.push(name.to_string());
        cols.push(format!("{name}_ci95"));
    }
    cols.extend(
        [
            "heuristic_efficiency",
            "heuristic_efficiency_ci95",
            "eval_s",
        ]
        .map(String::from),
    );
    cols.join(",")
}

/// The evaluations of one run in training.
pub struct EvalCurve {
    path: PathBuf,
    scenario: Scenario,
    every: usize,
    episodes: usize,
    seed: u64,
    reference: Estimate,
    /// Wall time spent evaluating in this process, s (the heuristic's reference included).
    pub spent_s: f64,
}

impl EvalCurve {
    /// The curve of the run in `out` with `settings`, or `None` when `train.eval_every` is 0.
    /// A fresh run starts the file; a resumed one (`resumed_at`: the checkpoint's episode count)
    /// keeps the rows up to that episode, which the run will not evaluate again.
    pub fn open(
        out: &Path,
        settings: &Settings,
        resumed_at: Option<usize>,
    ) -> Result<Option<Self>> {
        let t = &settings.train;
        if t.eval_every == 0 {
            return Ok(None);
        }
        let path = out.join(FILE);
        match resumed_at {
            Some(done) => keep_rows_up_to(&path, done)?,
            None => std::fs::write(&path, header() + "\n")
                .with_context(|| format!("cannot write {}", path.display()))?,
        }
        let started = Instant::now();
        let seed = derive(t.seed, Stream::TrainingEval, 0);
        let stats = evaluate_parallel(&settings.scenario, || Heuristic, t.eval_episodes, seed)?;
        let (mean, ci95) = mean_ci95(&stats.iter().map(|s| s.efficiency).collect::<Vec<_>>());
        Ok(Some(Self {
            path,
            scenario: settings.scenario.clone(),
            every: t.eval_every,
            episodes: t.eval_episodes,
            seed,
            reference: Estimate { mean, ci95 },
            spent_s: started.elapsed().as_secs_f64(),
        }))
    }

    /// Whether the round that took the run from `before` to `done` episodes ends at an
    /// evaluation point: it crossed a multiple of `eval_every`, or the run is `finished`.
    pub fn due(&self, before: usize, done: usize, finished: bool) -> bool {
        done / self.every > before / self.every || finished
    }

    /// Plays `learner`'s greedy policy on the evaluation episodes, appends its row and returns
    /// its mean η (1/s) and covert share.
    pub fn record(&mut self, learner: &dyn Learner) -> Result<(f64, f64)> {
        let started = Instant::now();
        let stats = learner.evaluate_greedy(&self.scenario, self.episodes, self.seed)?;
        let seconds = started.elapsed().as_secs_f64();
        self.spent_s += seconds;
        let metrics = summarize(&stats);
        let mut line = learner.episodes_done().to_string();
        for (name, _) in METRICS {
            let e = metrics[name];
            line.push_str(&format!(",{},{}", e.mean, e.ci95));
        }
        let r = self.reference;
        line.push_str(&format!(",{},{},{seconds:.3}", r.mean, r.ci95));
        let mut file = OpenOptions::new()
            .append(true)
            .open(&self.path)
            .with_context(|| format!("cannot open {}", self.path.display()))?;
        writeln!(file, "{line}")?;
        file.flush()?;
        Ok((metrics["efficiency"].mean, metrics["covertness"].mean))
    }
}

/// Keeps the header and the rows of evaluations at or before episode `done`, atomically; a
/// missing file (a run that evaluated nothing yet) starts afresh, and a file of another
/// version's columns is refused.
fn keep_rows_up_to(path: &Path, done: usize) -> Result<()> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let mut lines = text.lines();
    let want = header();
    match lines.next() {
        None => {}
        Some(h) if h == want => {}
        Some(_) => {
            return Err(InputError(format!(
                "{}: its columns are not this version's; train into a new folder",
                path.display()
            ))
            .into());
        }
    }
    let mut kept = vec![want];
    for line in lines {
        let episode: Option<usize> = line.split(',').next().and_then(|x| x.parse().ok());
        if matches!(episode, Some(e) if e <= done) {
            kept.push(line.to_string());
        }
    }
    let tmp = path.with_extension("csv.tmp");
    std::fs::write(&tmp, kept.join("\n") + "\n")?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(())
}

/// One point of a curve read back from `evals.csv`: the episode count, the greedy policy's η
/// and the heuristic's, each a mean with its 95 % half-width, and the policy's covert share.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EvalPoint {
    /// Training episodes done when the evaluation ran.
    pub episode: f64,
    /// The learner's η, 1/s.
    pub efficiency: Estimate,
    /// The learner's mean covert share of slices.
    pub covertness: f64,
    /// The heuristic's η on the same episodes, 1/s.
    pub heuristic: Estimate,
}

/// Reads `evals.csv` back (an empty list when the file does not exist).
pub fn read(path: &Path) -> Result<Vec<EvalPoint>> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(Vec::new());
    };
    let mut lines = text.lines();
    let cols: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let at = |name: &str| {
        cols.iter()
            .position(|c| *c == name)
            .with_context(|| format!("{}: no column {name}", path.display()))
    };
    let idx = [
        at("episode")?,
        at("efficiency")?,
        at("efficiency_ci95")?,
        at("heuristic_efficiency")?,
        at("heuristic_efficiency_ci95")?,
        at("covertness")?,
    ];
    let mut points = Vec::new();
    for line in lines.filter(|l| !l.is_empty()) {
        let cells: Vec<&str> = line.split(',').collect();
        let num = |i: usize| -> Result<f64> {
            cells
                .get(i)
                .and_then(|c| c.parse().ok())
                .with_context(|| format!("bad row in {}: {line}", path.display()))
        };
        points.push(EvalPoint {
            episode: num(idx[0])?,
            efficiency: Estimate {
                mean: num(idx[1])?,
                ci95: num(idx[2])?,
            },
            heuristic: Estimate {
                mean: num(idx[3])?,
                ci95: num(idx[4])?,
            },
            covertness: num(idx[5])?,
        });
    }
    Ok(points)
}

/// The convergence line of a run: the least-squares slope, per 1000 training episodes, of the
/// learner's η as a share of the heuristic's over the evaluation points of the last quarter of
/// the `budget` (episode ≥ 0.75 · budget), with its 95 % half-width. A slope whose interval
/// includes zero or lies below it says the curve has stopped rising. `None` with fewer than
/// three such points.
pub fn last_quarter_slope(points: &[EvalPoint], budget: usize) -> Option<(f64, f64)> {
    let from = 0.75 * budget as f64;
    let (xs, ys): (Vec<f64>, Vec<f64>) = points
        .iter()
        .filter(|p| p.episode >= from && p.heuristic.mean > 0.0)
        .map(|p| (p.episode / 1000.0, p.efficiency.mean / p.heuristic.mean))
        .unzip();
    hrl::stats::slope_ci95(&xs, &ys)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(episode: usize) -> String {
        let mut cells = vec![episode.to_string()];
        cells.extend((0..2 * METRICS.len() + 3).map(|i| format!("{}", i as f64 * 0.5)));
        cells.join(",")
    }

    // A resumed run keeps the evaluations up to its checkpoint, reads them back by name, and
    // refuses a file of other columns.
    #[test]
    fn resuming_keeps_the_rows_up_to_the_checkpoint() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(FILE);
        let text = [header(), row(100), row(200), row(300)].join("\n") + "\n";
        std::fs::write(&path, text).unwrap();
        keep_rows_up_to(&path, 200).unwrap();
        let points = read(&path).unwrap();
        assert_eq!(
            points.iter().map(|p| p.episode).collect::<Vec<_>>(),
            [100.0, 200.0]
        );
        // Columns 1 and 2 hold 0 and 0.5; the heuristic's pair sits after every metric's.
        assert_eq!(
            points[0].efficiency,
            Estimate {
                mean: 0.0,
                ci95: 0.5
            }
        );
        let h = (2 * METRICS.len()) as f64 * 0.5;
        assert_eq!(
            points[0].heuristic,
            Estimate {
                mean: h,
                ci95: h + 0.5
            }
        );
        std::fs::write(&path, "episode,other\n1,2\n").unwrap();
        assert!(keep_rows_up_to(&path, 200).is_err());
        assert!(read(&dir.path().join("none.csv")).unwrap().is_empty());
    }

    // The slope is of the share of the heuristic's η, per 1000 episodes, over the last quarter.
    #[test]
    fn the_convergence_line_reads_the_last_quarter_of_the_budget() {
        let point = |episode: f64, share: f64| EvalPoint {
            episode,
            efficiency: Estimate {
                mean: 2.0 * share,
                ci95: 0.0,
            },
            heuristic: Estimate {
                mean: 2.0,
                ci95: 0.0,
            },
            covertness: 1.0,
        };
        // Rising steeply, then a share rising by 0.01 per 1000 episodes from episode 3000 on.
        let points: Vec<EvalPoint> = (0..=8)
            .map(|i| {
                let e = 500.0 * i as f64;
                point(
                    e,
                    if e < 3000.0 {
                        e / 4000.0
                    } else {
                        0.75 + 1e-5 * (e - 3000.0)
                    },
                )
            })
            .collect();
        let (slope, half) = last_quarter_slope(&points, 4000).unwrap();
        assert!(
            (slope - 0.01).abs() < 1e-12 && half.abs() < 1e-9,
            "{slope} ± {half}"
        );
        assert!(last_quarter_slope(&points[..7], 4000).is_none());
    }
}
