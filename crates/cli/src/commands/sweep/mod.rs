//! `hmappo sweep`: trains and evaluates every (scenario, ε, seed, learner) point in its own run
//! folder, writes each point's evaluation to `point.json`, and merges the finished points into
//! `sweep.csv` and a figure: `figures/sweep.{png,svg}` against ε for one scenario, or, for
//! several, `figures/scenarios.{png,svg}` and the table `scenarios.md` comparing the methods per
//! scenario. A rerun skips finished points and resumes an interrupted one; `--shard I/N` runs a
//! subset and `--collect DIR` merges afterwards.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use hrl::config::Algo;
use hrl::stats::mean_ci95_t;
use serde::{Deserialize, Serialize};

use crate::args::SweepArgs;
use crate::plot::{self, SweepSeries};
use crate::report::{Estimate, METRICS, config_name, default_out_for};
use crate::run_lock::RunLock;
use crate::runs::{Run, evaluate_all, load_run};
use crate::settings::{EPSILON, InputError, Settings, SettingsDoc, create_out};
use crate::tables::comparison as scenarios;
use crate::training::{Outcome, train_in};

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
}

/// One scenario of the sweep: its config's name and settings.
#[derive(Debug, Clone)]
struct ScenarioConfig {
    name: String,
    /// The config with the overrides, to which each point adds its ε.
    doc: SettingsDoc,
    /// The config's own settings.
    settings: Settings,
}

/// What identifies a point.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Point {
    /// Index into the sweep's scenarios.
    scenario: usize,
    epsilon: f64,
    seed: u64,
    algo: Algo,
    /// Whether the baselines are evaluated here (the first learner's points).
    baselines: bool,
}

impl Point {
    /// The point's run folder, under the sweep's, for the scenario named `scenario`.
    fn folder(&self, scenario: &str) -> String {
        format!(
            "{scenario}-eps{}-seed{}-{}",
            self.epsilon,
            self.seed,
            self.algo.name()
        )
    }
}

/// Runs `hmappo sweep`.
pub fn run(args: &SweepArgs) -> Result<()> {
    if let Some(dir) = &args.collect {
        return collect(dir);
    }
    let scenarios = scenario_configs(args)?;
    let points = points(args, &scenarios)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(&args.config));
    if out.exists() && !out.is_dir() {
        return Err(InputError(format!(
            "--out {}: exists and is not a folder",
            out.display()
        ))
        .into());
    }
    create_out(&out)?;
    let (index, count) = args.shard.map_or((0, 1), |s| (s.index, s.count));
    let mine: Vec<(usize, Point)> = points
        .iter()
        .copied()
        .enumerate()
        .filter(|(i, _)| i % count == index)
        .collect();
    for (k, (i, p)) in mine.iter().enumerate() {
        let scenario = &scenarios[p.scenario];
        eprintln!(
            "point {}/{} (#{i} of {}): {}, epsilon {}, seed {}, {}",
            k + 1,
            mine.len(),
            points.len(),
            scenario.name,
            p.epsilon,
            p.seed,
            p.algo.name()
        );
        if run_point(&out, scenario, args, p)? == Outcome::Interrupted {
            eprintln!("sweep interrupted; rerun the same command to continue");
            return Ok(());
        }
    }
    if args.shard.is_none() {
        collect(&out)?;
    } else {
        eprintln!(
            "shard done; merge all shards with: hmappo sweep --collect {}",
            out.display()
        );
    }
    Ok(())
}

/// The default output folder: `runs/sweep-<config name>` for one config, `runs/sweep-scenarios`
/// for several.
fn default_out(configs: &[PathBuf]) -> PathBuf {
    match configs {
        [one] => default_out_for(one, "sweep"),
        _ => PathBuf::from("runs").join("sweep-scenarios"),
    }
}

/// Every `--config`, loaded with the overrides; two configs may not share a name.
fn scenario_configs(args: &SweepArgs) -> Result<Vec<ScenarioConfig>> {
    if args.config.is_empty() {
        return Err(InputError("--config: required".into()).into());
    }
    let mut out: Vec<ScenarioConfig> = Vec::new();
    for path in &args.config {
        let name = config_name(path);
        if out.iter().any(|s| s.name == name) {
            return Err(InputError(format!(
                "--config {}: another config is also named {name}; a sweep names its scenarios by their file names",
                path.display()
            ))
            .into());
        }
        let doc = SettingsDoc::load(Some(path), &args.overrides.set)?;
        let settings = doc.settings()?;
        out.push(ScenarioConfig {
            name,
            doc,
            settings,
        });
    }
    Ok(out)
}

/// Every point of the sweep: the scenario outermost, then ε (`--epsilon`, or the scenario's
/// own), the seed (`--seeds`, or the scenario's own), the learner.
fn points(args: &SweepArgs, scenarios: &[ScenarioConfig]) -> Result<Vec<Point>> {
    let mut out = Vec::new();
    for (index, s) in scenarios.iter().enumerate() {
        let own = |list: &[f64], own: f64| {
            if list.is_empty() {
                vec![own]
            } else {
                list.to_vec()
            }
        };
        let epsilons = own(&args.epsilon, s.settings.scenario.covert.epsilon);
        for &epsilon in &args.epsilon {
            s.doc
                .clone()
                .with("--epsilon", EPSILON, epsilon)?
                .settings()?;
        }
        let seeds = if args.seeds.is_empty() {
            vec![s.settings.train.seed]
        } else {
            args.seeds.clone()
        };
        for &epsilon in &epsilons {
            for &seed in &seeds {
                for (j, &algo) in args.algos.iter().enumerate() {
                    out.push(Point {
                        scenario: index,
                        epsilon,
                        seed,
                        algo,
                        baselines: j == 0,
                    });
                }
            }
        }
    }
    Ok(out)
}

/// The settings of one point: its ε through the config document (when `--epsilon` gave it),
/// then its seed, learner and budget.
fn point_settings(scenario: &ScenarioConfig, args: &SweepArgs, p: &Point) -> Result<Settings> {
    let swept = (!args.epsilon.is_empty()).then_some(p.epsilon);
    let mut s = scenario
        .doc
        .clone()
        .with_some("--epsilon", EPSILON, swept)?
        .settings()?;
    s.train.seed = p.seed;
    s.train.algo = p.algo;
    if let Some(e) = args.episodes {
        s.train.episodes = e;
    }
    s.validate("sweep point")?;
    Ok(s)
}

/// Trains (or resumes) and evaluates one point unless its `point.json` says it is done.
fn run_point(
    out: &Path,
    scenario: &ScenarioConfig,
    args: &SweepArgs,
    p: &Point,
) -> Result<Outcome> {
    let settings = point_settings(scenario, args, p)?;
    let dir = out.join(p.folder(&scenario.name));
    let _lock = RunLock::acquire(&dir)?;
    let doc_path = dir.join("point.json");
    if let Some(doc) = read_point(&doc_path)? {
        let same = doc.episodes == settings.train.episodes
            && doc.eval_episodes == args.eval_episodes
            && doc.eval_seed == args.eval_seed;
        if same {
            eprintln!("  finished earlier: {}", doc_path.display());
            return Ok(Outcome::Finished);
        }
        return Err(InputError(format!(
            "{}: this point was run with other episodes or evaluation settings; use another --out",
            doc_path.display()
        ))
        .into());
    }
    let resume = hrl::checkpoint::exists(&dir.join("checkpoint"));
    if train_in(&dir, &settings, resume)? == Outcome::Interrupted {
        return Ok(Outcome::Interrupted);
    }
    let (settings, agent) = load_run(&dir.join("checkpoint"), &[])?;
    let runs = [Run {
        name: p.algo.name().to_string(),
        settings,
        agent,
    }];
    let baselines = if p.baselines {
        args.baselines.clone()
    } else {
        Vec::new()
    };
    let methods = evaluate_all(
        &runs[0].settings.scenario,
        &runs,
        &baselines,
        args.eval_episodes as usize,
        args.eval_seed,
        None,
    )?;
    let doc = PointDoc {
        scenario: scenario.name.clone(),
        epsilon: p.epsilon,
        seed: p.seed,
        algo: p.algo,
        episodes: runs[0].settings.train.episodes,
        eval_episodes: args.eval_episodes,
        eval_seed: args.eval_seed,
        methods,
    };
    let tmp = dir.join("point.json.tmp");
    std::fs::write(&tmp, serde_json::to_string_pretty(&doc)?)
        .with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, &doc_path)
        .with_context(|| format!("cannot write {}", doc_path.display()))?;
    Ok(Outcome::Finished)
}

fn read_point(path: &Path) -> Result<Option<PointDoc>> {
    if !path.exists() {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let doc = serde_json::from_str(&text)
        .map_err(|e| InputError(format!("{}: not a sweep point: {e}", path.display())))?;
    Ok(Some(doc))
}

/// Reads every `*/point.json` under `dir` (sorted by scenario, ε, seed, learner).
fn finished_points(dir: &Path) -> Result<Vec<PointDoc>> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| InputError(format!("--collect {}: {e}", dir.display())))?;
    let mut docs = Vec::new();
    for entry in entries.flatten() {
        if let Some(doc) = read_point(&entry.path().join("point.json"))? {
            docs.push(doc);
        }
    }
    docs.sort_by(|a, b| {
        (&a.scenario, a.epsilon, a.seed, a.algo.name())
            .partial_cmp(&(&b.scenario, b.epsilon, b.seed, b.algo.name()))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    Ok(docs)
}

/// Writes `dir/sweep.csv` from the finished points, then the figure: against ε for one
/// scenario, across the scenarios (with `dir/scenarios.md`) for several.
fn collect(dir: &Path) -> Result<()> {
    let docs = finished_points(dir)?;
    if docs.is_empty() {
        return Err(InputError(format!("{}: no finished sweep points", dir.display())).into());
    }
    let path = dir.join("sweep.csv");
    std::fs::write(&path, sweep_csv(&docs))
        .with_context(|| format!("cannot write {}", path.display()))?;
    let figures = dir.join("figures");
    if docs.iter().all(|d| d.scenario == docs[0].scenario) {
        draw_over_epsilon(&figures, &docs)?;
    } else {
        let compared = scenarios::read(&path)?;
        let table = dir.join("scenarios.md");
        std::fs::write(&table, scenarios::markdown(&compared))
            .with_context(|| format!("cannot write {}", table.display()))?;
        plot::scenarios(&figures.join("scenarios"), &compared)?;
        print!("{}", scenarios::markdown(&compared));
    }
    eprintln!(
        "{} points: wrote {} and {}",
        docs.len(),
        path.display(),
        figures.display()
    );
    Ok(())
}

/// `sweep.csv`: after the scenario, ε, seed, learner and method, each metric's mean and 95 %
/// half-width.
fn sweep_csv(docs: &[PointDoc]) -> String {
    let mut csv = String::from("scenario,epsilon,seed,algo,method");
    for (m, _) in METRICS {
        csv += &format!(",{m},{m}_ci95");
    }
    csv += "\n";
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
            csv += "\n";
        }
    }
    csv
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
            let mut pts: Vec<(f64, f64, f64)> = points
                .into_values()
                .map(|(eps, xs)| {
                    let (m, h) = mean_ci95_t(&xs);
                    (eps, m, h)
                })
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            SweepSeries {
                name: name.to_string(),
                points: pts,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folders_name_the_point() {
        let p = Point {
            scenario: 0,
            epsilon: 0.05,
            seed: 2,
            algo: Algo::Maddpg,
            baselines: false,
        };
        assert_eq!(p.folder("paper"), "paper-eps0.05-seed2-maddpg");
    }
}
