//! `hmappo eval`: every checkpoint and baseline on the same seeded episodes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use hrl::checkpoint;
use hrl::evaluate::{Controller, Selector, evaluate, mean_ci95};
use hrl::hmappo::Hmappo;
use hrl::stats::EpisodeStats;
use serde::Serialize;

use crate::args::EvalArgs;
use crate::settings::{InputError, Settings};

/// A mean with the half-width of its 95 % confidence interval.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Estimate {
    /// Mean over episodes.
    pub mean: f64,
    /// Half-width of the 95 % interval.
    pub ci95: f64,
}

/// The metrics of one method.
pub type MethodMetrics = BTreeMap<&'static str, Estimate>;

/// `eval.json`.
#[derive(Debug, Serialize)]
pub struct EvalDoc {
    /// Episodes per method.
    pub episodes: u64,
    /// Seed of the episodes.
    pub seed: u64,
    /// The scenario's ε.
    pub epsilon: f64,
    /// Metrics per method.
    pub methods: BTreeMap<String, MethodMetrics>,
}

/// A metric's name in `eval.json` and how to read it off an episode.
type Metric = (&'static str, fn(&EpisodeStats) -> f64);

const METRICS: [Metric; 8] = [
    ("efficiency", |s| s.efficiency),
    ("completion_ratio", |s| s.completion_ratio),
    ("covertness", |s| s.covertness),
    ("task_efficiency", |s| s.task_efficiency),
    ("coverage", |s| s.coverage),
    ("task_time_s", |s| s.task_time_s),
    ("energy_j", |s| s.energy_j),
    ("selected_mean", |s| s.selected_mean),
];

fn summarize(stats: &[EpisodeStats]) -> MethodMetrics {
    METRICS
        .iter()
        .map(|(name, f)| {
            let xs: Vec<f64> = stats.iter().map(f).collect();
            let (mean, ci95) = mean_ci95(&xs);
            (*name, Estimate { mean, ci95 })
        })
        .collect()
}

/// Loads a checkpoint with the settings of the run it belongs to.
fn load_run(ckpt: &Path) -> Result<(Settings, Hmappo)> {
    let run = ckpt.parent().unwrap_or(Path::new("."));
    let cfg = run.join("config.toml");
    let settings = Settings::load(Some(&cfg))
        .with_context(|| format!("--checkpoint {}: the run's config", ckpt.display()))?;
    let (agent, _) = checkpoint::load(ckpt, &settings.scenario, &settings.train)
        .map_err(|e| InputError(format!("--checkpoint {}: {e}", ckpt.display())))?;
    Ok((settings, agent))
}

/// Runs `hmappo eval`.
pub fn run(args: &EvalArgs) -> Result<()> {
    let runs: Vec<(Settings, Hmappo)> = args
        .checkpoint
        .iter()
        .map(|c| load_run(c))
        .collect::<Result<_>>()?;
    let scenario = runs[0].0.scenario.clone();
    let out = args.out.clone().unwrap_or_else(|| {
        args.checkpoint[0]
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."))
    });
    std::fs::create_dir_all(&out).with_context(|| format!("cannot create {}", out.display()))?;
    let episodes = args.episodes as usize;
    let mut methods = BTreeMap::new();
    for (i, (settings, agent)) in runs.iter().enumerate() {
        if settings.scenario != scenario {
            return Err(InputError(format!(
                "--checkpoint {}: trained on another scenario than {}",
                args.checkpoint[i].display(),
                args.checkpoint[0].display()
            ))
            .into());
        }
        let name = if runs.len() == 1 {
            "hmappo".to_string()
        } else {
            format!("hmappo_{}", i + 1)
        };
        let stats = evaluate(
            &scenario,
            Some(agent),
            Selector::Learned,
            Controller::Learned,
            episodes,
            args.seed,
            None,
        )?;
        methods.insert(name, summarize(&stats));
    }
    let first = &runs[0].1;
    for b in &args.baselines {
        let (sel, ctl) = match b.as_str() {
            "random" => (Selector::Random, Controller::Learned),
            _ => (Selector::Heuristic, Controller::Heuristic),
        };
        let stats = evaluate(&scenario, Some(first), sel, ctl, episodes, args.seed, None)?;
        methods.insert(b.clone(), summarize(&stats));
    }
    let doc = EvalDoc {
        episodes: args.episodes,
        seed: args.seed,
        epsilon: scenario.covert.epsilon,
        methods,
    };
    let text = serde_json::to_string_pretty(&doc)?;
    std::fs::write(out.join("eval.json"), &text)
        .with_context(|| format!("cannot write {}", out.join("eval.json").display()))?;
    if args.json {
        println!("{}", serde_json::to_string(&doc)?);
    } else {
        print!("{}", table(&doc));
        eprintln!("wrote {}", out.join("eval.json").display());
    }
    Ok(())
}

fn table(doc: &EvalDoc) -> String {
    let mut s = format!(
        "{} episodes, seed {}, epsilon {} (mean ± 95% CI)\n",
        doc.episodes, doc.seed, doc.epsilon
    );
    s += &format!("{:<12}", "method");
    for (name, _) in METRICS {
        s += &format!("{name:>22}");
    }
    s += "\n";
    for (method, m) in &doc.methods {
        s += &format!("{method:<12}");
        for (name, _) in METRICS {
            let e = m[name];
            s += &format!("{:>22}", format!("{:.4e} ± {:.1e}", e.mean, e.ci95));
        }
        s += "\n";
    }
    s
}
