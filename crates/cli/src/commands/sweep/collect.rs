//! Merging a sweep's finished points: `sweep.csv` and the figure that fits the sweep's axes —
//! against the budget (`figures/budget`) when the points have several budgets, against ε
//! (`figures/sweep`) for one scenario, across the scenarios (`figures/scenarios` and
//! `scenarios.md`, and the fleet's charge over the slots, `charge.csv` and `figures/charge`)
//! for several.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, Result};

use super::point::{PointDoc, finished_points};
use crate::plot::{self, SweepSeries, method_colour};
use crate::report::{Estimate, METRICS};
use crate::settings::InputError;
use crate::tables::comparison as scenarios;
use crate::tables::{budget, charge, documents::read_sweep};

/// Writes `dir/sweep.csv` from the finished points, then the figure.
pub fn collect(dir: &Path) -> Result<()> {
    let docs = finished_points(dir)?;
    if docs.is_empty() {
        return Err(InputError(format!("{}: no finished sweep points", dir.display())).into());
    }
    let path = dir.join("sweep.csv");
    std::fs::write(&path, sweep_csv(&docs))
        .with_context(|| format!("cannot write {}", path.display()))?;
    let figures = dir.join("figures");
    if docs.iter().any(|d| d.episodes != docs[0].episodes) {
        let budgets = budget::cells(&read_sweep(&path)?)?;
        plot::budget(&figures.join("budget"), &budgets)?;
    } else if docs.iter().all(|d| d.scenario == docs[0].scenario) {
        draw_over_epsilon(&figures, &docs)?;
    } else {
        let compared = scenarios::read(&path)?;
        let table = dir.join("scenarios.md");
        std::fs::write(&table, scenarios::markdown(&compared))
            .with_context(|| format!("cannot write {}", table.display()))?;
        plot::scenarios(&figures.join("scenarios"), &compared)?;
        print!("{}", scenarios::markdown(&compared));
        let rows = charge_rows(&docs);
        if !rows.is_empty() {
            let path = dir.join("charge.csv");
            std::fs::write(&path, charge::csv(&rows))
                .with_context(|| format!("cannot write {}", path.display()))?;
            plot::charge(&figures.join("charge"), &plot::charge_panels(&rows))?;
        }
    }
    eprintln!(
        "{} points: wrote {} and {}",
        docs.len(),
        path.display(),
        figures.display()
    );
    Ok(())
}

/// The columns after the metrics: the budget, and the learner's own row's training time and
/// convergence line (empty in the baselines' rows).
const RUN_COLUMNS: &str = "episodes,train_s,share_slope_per_kep,share_slope_per_kep_ci95";

/// `sweep.csv`: after the scenario, ε, seed, learner and method, each metric's mean and 95 %
/// half-width, then [`RUN_COLUMNS`].
fn sweep_csv(docs: &[PointDoc]) -> String {
    let mut csv = String::from("scenario,epsilon,seed,algo,method");
    for (m, _) in METRICS {
        csv += &format!(",{m},{m}_ci95");
    }
    csv += &format!(",{RUN_COLUMNS}\n");
    let cell = |x: Option<f64>| x.map(|x| x.to_string()).unwrap_or_default();
    for d in docs {
        for (method, metrics) in &d.methods {
            csv += &format!(
                "{},{},{},{},{method}",
                d.scenario,
                d.epsilon,
                d.seed,
                d.algo.name()
            );
            for (m, _) in METRICS {
                let e = metrics.get(m).copied().unwrap_or(Estimate {
                    mean: f64::NAN,
                    ci95: f64::NAN,
                });
                csv += &format!(",{},{}", e.mean, e.ci95);
            }
            let own = method == d.algo.name();
            let slope = d.share_slope_per_kep.filter(|_| own);
            csv += &format!(
                ",{},{},{},{}\n",
                d.episodes,
                cell(d.train_s.filter(|_| own)),
                cell(slope.map(|s| s.mean)),
                cell(slope.map(|s| s.ci95))
            );
        }
    }
    csv
}

/// Every method's fleet charge after each slot at every point (`charge.csv`'s rows).
fn charge_rows(docs: &[PointDoc]) -> Vec<charge::ChargeRow> {
    docs.iter()
        .flat_map(|d| {
            let point = (d.scenario.as_str(), d.epsilon, d.seed, d.algo.name());
            d.methods
                .iter()
                .flat_map(move |(method, metrics)| charge::rows_of(point, method, metrics))
        })
        .collect()
}

/// `figures/sweep.{png,svg}`: η, Eve's divergence and the covert share against ε.
fn draw_over_epsilon(figures: &Path, docs: &[PointDoc]) -> Result<()> {
    let series = |metric: &str| over_seeds(docs, metric);
    let (efficiency, kl_mean) = (series("efficiency"), series("eve_kl_mean"));
    let (kl_max, covertness) = (series("eve_kl_max"), series("covertness"));
    let panels = plot::SweepPanels {
        efficiency: &efficiency,
        kl_mean: &kl_mean,
        kl_max: &kl_max,
        covertness: &covertness,
    };
    plot::sweep(&figures.join("sweep"), panels)
}

/// Per method and ε, the mean of the points' means over seeds with a Student-t 95 % interval.
fn over_seeds(docs: &[PointDoc], metric: &str) -> Vec<SweepSeries> {
    let mut by_method: BTreeMap<&str, BTreeMap<u64, (f64, Vec<f64>)>> = BTreeMap::new();
    for d in docs {
        for (method, metrics) in &d.methods {
            if let Some(e) = metrics.get(metric) {
                let entry = by_method
                    .entry(method)
                    .or_default()
                    .entry(d.epsilon.to_bits())
                    .or_insert((d.epsilon, Vec::new()));
                entry.1.push(e.mean);
            }
        }
    }
    by_method
        .into_iter()
        .map(|(name, points)| {
            SweepSeries::over_seeds(name.to_string(), method_colour(name), points.into_values())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use hrl::config::Algo;

    fn doc(algo: Algo, seed: u64, episodes: usize, eta: f64) -> PointDoc {
        let metric = |m: f64| {
            let e = Estimate { mean: m, ci95: 0.0 };
            METRICS
                .iter()
                .map(|(name, _)| (name.to_string(), e))
                .collect()
        };
        let mut methods = BTreeMap::from([(algo.name().to_string(), metric(eta))]);
        if algo == Algo::Hmappo {
            methods.insert("heuristic".into(), metric(4.0));
        }
        PointDoc {
            scenario: "paper".into(),
            epsilon: 0.05,
            seed,
            algo,
            episodes,
            eval_episodes: 10,
            eval_seed: 7,
            methods,
            train_s: Some(30.0),
            share_slope_per_kep: Some(Estimate {
                mean: 0.01,
                ci95: 0.02,
            }),
        }
    }

    // The run columns fill only the learner's own row; points over several budgets make the
    // budget figure.
    #[test]
    fn run_columns_and_the_budget_figure() {
        let dir = tempfile::tempdir().unwrap();
        let docs = [
            doc(Algo::Hmappo, 1, 2000, 2.0),
            doc(Algo::Hmappo, 1, 5000, 3.0),
            doc(Algo::Maddpg, 1, 5000, 1.0),
        ];
        let csv = sweep_csv(&docs);
        let lines: Vec<&str> = csv.lines().collect();
        assert!(lines[0].ends_with(RUN_COLUMNS));
        let row = |start: &str, end: &str| {
            lines
                .iter()
                .any(|l| l.starts_with(start) && l.ends_with(end))
        };
        assert!(row("paper,0.05,1,hmappo,heuristic,", ",2000,,,"), "{csv}");
        assert!(
            row("paper,0.05,1,hmappo,hmappo,", ",2000,30,0.01,0.02"),
            "{csv}"
        );
        assert!(
            row("paper,0.05,1,maddpg,maddpg,", ",5000,30,0.01,0.02"),
            "{csv}"
        );
        for (i, d) in docs.iter().enumerate() {
            let folder = dir.path().join(format!("p{i}"));
            std::fs::create_dir_all(&folder).unwrap();
            d.write(&folder.join("point.json")).unwrap();
        }
        collect(dir.path()).unwrap();
        assert!(dir.path().join("figures/budget.svg").exists());
        let budgets = budget::cells(&read_sweep(&dir.path().join("sweep.csv")).unwrap()).unwrap();
        let hmappo = &budgets[&("paper".to_string(), "hmappo".to_string())];
        assert_eq!(hmappo[&2000].share, [0.5]);
        assert_eq!(
            budgets[&("paper".to_string(), "maddpg".to_string())][&5000].share,
            [0.25]
        );
    }
}
