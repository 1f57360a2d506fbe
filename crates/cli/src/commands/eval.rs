//! `hmappo eval`: every checkpoint and baseline on the same seeded episodes; `eval.json`, a
//! table, and the radar and trajectories figures.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;
use hrl::checkpoint::Agent;
use hrl::evaluate::SlotTrace;
use serde::Serialize;
use uwsim::Scenario;

use crate::args::EvalArgs;
use crate::plot::{self, RadarMethod, World};
use crate::report::{METRICS, MethodMetrics, announce, write_json};
use crate::runs::{Run, evaluate_all, load_run, run_and_checkpoint};
use crate::settings::{InputError, Settings, create_out};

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

/// The four metrics of the paper's radar figure, with their axis labels.
const RADAR_AXES: [(&str, &str); 4] = [
    ("efficiency", "cooperation efficiency η"),
    ("completion_ratio", "task completion ratio"),
    ("covertness", "covertness"),
    ("task_efficiency", "task efficiency (ς/kJ)"),
];

/// Names runs by their learner, numbered when one learner appears more than once.
fn name_runs(loaded: Vec<(Settings, Agent)>) -> Vec<Run> {
    let algo = |s: &Settings| s.train.algo.name();
    let count = |name: &str| loaded.iter().filter(|(s, _)| algo(s) == name).count();
    let counts: Vec<usize> = loaded.iter().map(|(s, _)| count(algo(s))).collect();
    let mut seen = BTreeMap::<&str, usize>::new();
    let mut runs = Vec::new();
    for ((settings, agent), total) in loaded.iter().cloned().zip(counts) {
        let base = algo(&settings);
        let k = seen.entry(base).or_default();
        *k += 1;
        let name = if total > 1 {
            format!("{base}_{k}")
        } else {
            base.to_string()
        };
        runs.push(Run {
            name,
            settings,
            agent,
        });
    }
    runs
}

/// Runs `hmappo eval`.
pub fn run(args: &EvalArgs) -> Result<()> {
    let loaded: Vec<(Settings, Agent)> = args
        .checkpoint
        .iter()
        .map(|c| load_run(c, &args.overrides.set))
        .collect::<Result<_>>()?;
    let runs = name_runs(loaded);
    let scenario = runs[0].settings.scenario.clone();
    if let Some(i) = runs.iter().position(|r| r.settings.scenario != scenario) {
        return Err(InputError(format!(
            "--checkpoint {}: trained on another scenario than {}",
            args.checkpoint[i].display(),
            args.checkpoint[0].display()
        ))
        .into());
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| run_and_checkpoint(&args.checkpoint[0]).0);
    create_out(&out)?;
    let mut trace = Vec::new();
    let methods = evaluate_all(
        &scenario,
        &runs,
        &args.baselines,
        args.episodes as usize,
        args.seed,
        Some(&mut trace),
    )?;
    let doc = EvalDoc {
        episodes: args.episodes,
        seed: args.seed,
        epsilon: scenario.covert.epsilon,
        methods,
    };
    let path = out.join("eval.json");
    write_json(&path, &doc)?;
    draw_figures(&out, &doc, &scenario, &trace)?;
    announce(&doc, args.json, &table(&doc), &path, &out.join("figures"))
}

/// `figures/radar` (the four metrics of every method) and `figures/trajectories` (the first
/// run's first episode).
fn draw_figures(out: &Path, doc: &EvalDoc, scenario: &Scenario, trace: &[SlotTrace]) -> Result<()> {
    let methods: Vec<RadarMethod> = doc
        .methods
        .iter()
        .map(|(name, m)| RadarMethod {
            name: name.clone(),
            values: RADAR_AXES
                .iter()
                .map(|(k, _)| (m[k].mean, m[k].ci95))
                .collect(),
        })
        .collect();
    let labels: Vec<&str> = RADAR_AXES.iter().map(|(_, l)| *l).collect();
    let title = format!(
        "{} episodes, ε = {} (each axis from below the worst method to the best)",
        doc.episodes, doc.epsilon
    );
    let figures = out.join("figures");
    plot::radar(&figures.join("radar"), &title, &labels, &methods)?;
    let g = &scenario.geometry;
    let world = World {
        box_min_m: g.box_min_m,
        box_max_m: g.box_max_m,
        eve_m: g.eavesdropper_m,
        slice_s: scenario.episode.slice_s,
    };
    plot::trajectories(&figures.join("trajectories"), trace, &world)
}

fn table(doc: &EvalDoc) -> String {
    let mut s = format!(
        "{} episodes, seed {}, epsilon {} (mean ± 95% CI)\n",
        doc.episodes, doc.seed, doc.epsilon
    );
    s += &format!("{:<12}", "method");
    for (name, _) in METRICS {
        s += &format!("{name:>24}");
    }
    s += "\n";
    for (method, m) in &doc.methods {
        s += &format!("{method:<12}");
        for (name, _) in METRICS {
            let e = m[name];
            s += &format!("{:>24}", format!("{:.4e} ± {:.1e}", e.mean, e.ci95));
        }
        s += "\n";
    }
    s
}
