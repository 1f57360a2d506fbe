//! `hmappo sweep`: trains and evaluates every (scenario, ε, seed, learner, budget) point in its
//! own run folder, writes each point's evaluation to `point.json` (`point.rs`), and merges the
//! finished points into `sweep.csv` and a figure (`collect.rs`). A rerun skips finished points
//! and resumes an interrupted one; `--shard I/N` runs a subset and `--collect DIR` merges
//! afterwards.

mod collect;
mod point;

use std::path::{Path, PathBuf};

use anyhow::Result;
use hrl::config::Algo;

use crate::args::{Overrides, SweepArgs};
use crate::best_policy::policy_checkpoint;
use crate::metrics;
use crate::report::{config_name, default_out_for};
use crate::run_lock::RunLock;
use crate::runs::{Run, evaluate_all, load_run};
use crate::settings::{EPSILON, InputError, Settings, SettingsDoc, create_out};
use crate::training::{Outcome, train_in};
use collect::collect;
use point::PointDoc;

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
    /// Training episodes, when `--episodes` gave them (else the config's).
    episodes: Option<usize>,
    /// Whether the baselines are evaluated here (the first learner's points).
    baselines: bool,
}

impl Point {
    /// The point's run folder, under the sweep's, for the scenario named `scenario`; it ends in
    /// `-ep<N>` on a budget axis (`--episodes` listing several budgets).
    fn folder(&self, scenario: &str, budget_axis: bool) -> String {
        let mut name = format!(
            "{scenario}-eps{}-seed{}-{}",
            self.epsilon,
            self.seed,
            self.algo.name()
        );
        if let (true, Some(n)) = (budget_axis, self.episodes) {
            name += &format!("-ep{n}");
        }
        name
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
        let budget = p
            .episodes
            .map(|n| format!(", {n} episodes"))
            .unwrap_or_default();
        eprintln!(
            "point {}/{} (#{i} of {}): {}, epsilon {}, seed {}, {}{budget}",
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
        let doc = SettingsDoc::load(Some(path), &args.overrides)?;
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
/// own), the seed (`--seeds`, or the scenario's own), the learner, the budget (`--episodes`, or
/// the scenario's own).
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
        let budgets: Vec<Option<usize>> = if args.episodes.is_empty() {
            vec![None]
        } else {
            args.episodes.iter().copied().map(Some).collect()
        };
        for &epsilon in &epsilons {
            for &seed in &seeds {
                for (j, &algo) in args.algos.iter().enumerate() {
                    for &episodes in &budgets {
                        out.push(Point {
                            scenario: index,
                            epsilon,
                            seed,
                            algo,
                            episodes,
                            baselines: j == 0,
                        });
                    }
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
    if let Some(e) = p.episodes {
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
    let dir = out.join(p.folder(&scenario.name, args.episodes.len() > 1));
    let _lock = RunLock::acquire(&dir)?;
    let doc_path = dir.join("point.json");
    if let Some(doc) = PointDoc::read(&doc_path)? {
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
    // Summed over the processes that trained the point, when it was stopped and resumed.
    let train_s = Some(metrics::trained_s(&dir.join("metrics.csv"))?);
    let (settings, agent) = load_run(&policy_checkpoint(&dir), &Overrides::default())?;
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
        train_s,
        share_slope_per_kep: PointDoc::slope_of(&dir, runs[0].settings.train.episodes)?,
    };
    doc.write(&doc_path)?;
    Ok(Outcome::Finished)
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
            episodes: Some(5000),
            baselines: false,
        };
        assert_eq!(p.folder("paper", false), "paper-eps0.05-seed2-maddpg");
        assert_eq!(p.folder("paper", true), "paper-eps0.05-seed2-maddpg-ep5000");
    }
}
