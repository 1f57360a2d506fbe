//! `hmappo eval`: every checkpoint and baseline on the same seeded episodes; `eval.json`, a
//! table, and the radar and trajectories figures.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use hrl::checkpoint::{self, Agent};
use hrl::evaluate::{
    Heuristic, HmappoMethod, MaddpgMethod, Method, Oracle, RandomTeams, SlotTrace, evaluate,
};
use serde::Serialize;
use uwsim::Scenario;

use crate::args::EvalArgs;
use crate::plot::{self, RadarMethod, World};
use crate::report::{METRICS, MethodMetrics, announce, summarize, write_json};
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

/// A trained learner with the settings of its run and its name in the tables.
pub struct Run {
    /// `hmappo`, `maddpg`, or with a suffix when several of one kind are compared.
    pub name: String,
    /// The run's settings (its `config.toml`).
    pub settings: Settings,
    /// The networks.
    pub agent: Agent,
}

/// Loads a checkpoint with the settings of the run it belongs to (`config.toml` beside it);
/// `dir` is the run folder or its `checkpoint/`.
pub fn load_run(dir: &Path) -> Result<(Settings, Agent)> {
    let (run, ckpt) = run_and_checkpoint(dir);
    let cfg = run.join("config.toml");
    let settings = Settings::load(Some(&cfg))
        .with_context(|| format!("--checkpoint {}: the run's config", dir.display()))?;
    let (agent, _) = checkpoint::load_agent(&ckpt, &settings.scenario, &settings.train)
        .map_err(|e| InputError(format!("--checkpoint {}: {e}", dir.display())))?;
    Ok((settings, agent))
}

/// The run folder and the checkpoint folder that `--checkpoint DIR` names: DIR may be a run
/// folder (holding `config.toml` and `checkpoint/`) or that run's `checkpoint/`.
pub fn run_and_checkpoint(dir: &Path) -> (PathBuf, PathBuf) {
    if dir.join("checkpoint").is_dir() && dir.join("config.toml").is_file() {
        (dir.to_path_buf(), dir.join("checkpoint"))
    } else {
        let run = dir.parent().unwrap_or(Path::new("."));
        (run.to_path_buf(), dir.to_path_buf())
    }
}

/// The evaluation method of a trained agent.
fn learned(agent: &Agent) -> Box<dyn Method + '_> {
    match agent {
        Agent::Hmappo(a) => Box::new(HmappoMethod::new(a)),
        Agent::Maddpg(a) => Box::new(MaddpgMethod(a)),
    }
}

/// Random teams acting with the first H-MAPPO run's AUV policy (the first run's, if none).
fn random_teams(runs: &[Run]) -> Box<dyn Method + '_> {
    let run = runs
        .iter()
        .find(|r| matches!(r.agent, Agent::Hmappo(_)))
        .unwrap_or(&runs[0]);
    match &run.agent {
        Agent::Hmappo(a) => Box::new(RandomTeams(HmappoMethod::new(a))),
        Agent::Maddpg(a) => Box::new(RandomTeams(MaddpgMethod(a))),
    }
}

/// Every run and baseline on the same `episodes` seeded from `seed`; the first run's first
/// episode is recorded into `trace`.
pub fn evaluate_all(
    scenario: &Scenario,
    runs: &[Run],
    baselines: &[String],
    episodes: usize,
    seed: u64,
    mut trace: Option<&mut Vec<SlotTrace>>,
) -> Result<BTreeMap<String, MethodMetrics>> {
    let mut methods = BTreeMap::new();
    for (i, run) in runs.iter().enumerate() {
        let t = if i == 0 { trace.as_deref_mut() } else { None };
        let stats = evaluate(scenario, learned(&run.agent).as_mut(), episodes, seed, t)?;
        methods.insert(run.name.clone(), summarize(&stats));
    }
    for b in baselines {
        let mut method: Box<dyn Method> = match b.as_str() {
            "random" => random_teams(runs),
            "oracle" => Box::new(
                Oracle::new(scenario.fleet.num_auvs)
                    .map_err(|e| InputError(format!("--baselines oracle: {e}")))?,
            ),
            _ => Box::new(Heuristic),
        };
        let stats = evaluate(scenario, method.as_mut(), episodes, seed, None)?;
        methods.insert(b.clone(), summarize(&stats));
    }
    Ok(methods)
}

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
        .map(|c| load_run(c))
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
        "{} episodes, ε = {} (each axis scaled by its best method)",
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
