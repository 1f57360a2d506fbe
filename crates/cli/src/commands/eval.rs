//! `hmappo eval`: every checkpoint and baseline on the same seeded episodes; `eval.json`, a
//! table, and the radar and trajectories figures.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;
use hrl::checkpoint::Agent;
use hrl::evaluate::SlotTrace;
use uwsim::Scenario;

use crate::args::EvalArgs;
use crate::plot::{self, RadarMethod, World};
use crate::report::{METRICS, announce, write_json};
use crate::runs::{Run, evaluate_all, load_run, run_and_checkpoint};
use crate::settings::{InputError, Settings, create_out};
use crate::tables::documents::EvalDoc;
use crate::tables::table::{Table, fixed_pm};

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
        .map(|c| load_run(c, &args.overrides))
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
        args.play.seed,
        Some(&mut trace),
    )?;
    let doc = EvalDoc {
        episodes: args.episodes,
        seed: args.play.seed,
        epsilon: scenario.covert.epsilon,
        methods,
    };
    let path = out.join("eval.json");
    write_json(&path, &doc)?;
    draw_figures(&out, &doc, &scenario, &trace)?;
    let text = table(&doc, args.all_metrics);
    announce(&doc, args.play.json, &text, &path, &out.join("figures"))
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
                .map(|(k, _)| (m[*k].mean, m[*k].ci95))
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

/// The terminal table's columns by default: the four metrics of the paper's radar, the team
/// size and the share of the fleet's charge left at the episode's end, in the units of the docs
/// (metric, title, factor from eval.json's unit, decimals).
const HEADLINE: [(&str, &str, f64, usize); 6] = [
    ("efficiency", "η (1e-3/s)", 1e3, 2),
    ("completion_ratio", "completion", 1.0, 3),
    ("covertness", "covert share", 1.0, 3),
    ("task_efficiency", "ς/kJ (1e-3)", 1e3, 2),
    ("selected_mean", "team", 1.0, 2),
    ("fleet_charge_left", "charge left", 1.0, 2),
];

/// The terminal table: every method's headline metrics (mean ± 95 % half-width), or with `all`
/// every metric of eval.json in its own unit.
fn table(doc: &EvalDoc, all: bool) -> String {
    let head = format!(
        "{} episodes, seed {}, epsilon {} (mean ± 95% CI)\n",
        doc.episodes, doc.seed, doc.epsilon
    );
    let columns: Vec<(&str, &str, f64, usize)> = if all {
        METRICS.iter().map(|(m, _)| (*m, *m, 1.0, 4)).collect()
    } else {
        HEADLINE.to_vec()
    };
    let mut header = vec!["method"];
    header.extend(columns.iter().map(|c| c.1));
    let mut t = Table::new(&header);
    for (method, m) in &doc.methods {
        let mut row = vec![method.clone()];
        for &(metric, _, factor, decimals) in &columns {
            let e = m[metric];
            row.push(if all {
                format!("{:.4e} ± {:.1e}", e.mean, e.ci95)
            } else {
                fixed_pm(e.mean * factor, e.ci95 * factor, decimals)
            });
        }
        t.row(row);
    }
    let more = if all {
        ""
    } else {
        "(--all-metrics, or eval.json, for the other metrics)\n"
    };
    head + &t.text() + more
}
