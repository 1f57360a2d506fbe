//! `hmappo tradeoff`: the covertness trade-off of the model itself, before any learning. At each
//! ε, on the same seeded episodes, it plays the heuristic with every fixed team size k = 1..N,
//! the plain heuristic and the myopic oracle, then prints a table and writes `tradeoff.json` and
//! `figures/tradeoff.{png,svg}`.

use std::path::Path;

use anyhow::Result;
use hrl::evaluate::{FixedTeam, Heuristic, Method, Oracle, evaluate};
use uwsim::Scenario;

use crate::args::TradeoffArgs;
use crate::plot::{self, TradeoffSeries};
use crate::report::{Estimate, announce, default_out_for, summarize, write_json};
use crate::settings::{EPSILON, InputError, SettingsDoc, create_out};
use crate::tables::documents::{TradeoffDoc, TradeoffPoint};

/// Runs `hmappo tradeoff`.
pub fn run(args: &TradeoffArgs) -> Result<()> {
    let doc = SettingsDoc::load(Some(&args.config), &args.overrides)?;
    let settings = doc.settings()?;
    let scenarios = args
        .epsilon
        .iter()
        .map(|&e| {
            Ok(doc
                .clone()
                .with("--epsilon", EPSILON, e)?
                .settings()?
                .scenario)
        })
        .collect::<Result<Vec<_>>>()?;
    let n = settings.scenario.fleet.num_auvs;
    if n > hrl::baseline::ORACLE_MAX_AUVS {
        return Err(InputError(format!(
            "{}: scenario.fleet.num_auvs: {}",
            args.config.display(),
            hrl::baseline::too_many_for_oracle(n)
        ))
        .into());
    }
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out_for(&args.config, "tradeoff"));
    create_out(&out)?;
    let mut points = Vec::new();
    for scenario in &scenarios {
        points.extend(points_at(scenario, args)?);
        if !args.play.json {
            eprintln!("epsilon {}: done", scenario.covert.epsilon);
        }
    }
    let doc = TradeoffDoc {
        episodes: args.episodes,
        seed: args.play.seed,
        points,
    };
    let path = out.join("tradeoff.json");
    write_json(&path, &doc)?;
    draw(&out, &doc, n)?;
    announce(
        &doc,
        args.play.json,
        &table(&doc),
        &path,
        &out.join("figures"),
    )
}

/// Every policy at one ε.
fn points_at(scenario: &Scenario, args: &TradeoffArgs) -> Result<Vec<TradeoffPoint>> {
    let n = scenario.fleet.num_auvs;
    let mut policies: Vec<(String, Box<dyn Method>)> = (1..=n)
        .map(|k| {
            (
                format!("team-{k}"),
                Box::new(FixedTeam(k)) as Box<dyn Method>,
            )
        })
        .collect();
    policies.push(("heuristic".into(), Box::new(Heuristic)));
    let mut points = Vec::new();
    for (name, mut method) in policies {
        let stats = evaluate(
            scenario,
            method.as_mut(),
            args.episodes as usize,
            args.play.seed,
            None,
        )?;
        points.push(point(scenario.covert.epsilon, name, &stats, None));
    }
    let mut oracle = Oracle::new(n)?;
    let stats = evaluate(
        scenario,
        &mut oracle,
        args.episodes as usize,
        args.play.seed,
        None,
    )?;
    let share = Some(oracle.not_everyone_share());
    points.push(point(
        scenario.covert.epsilon,
        "oracle".into(),
        &stats,
        share,
    ));
    Ok(points)
}

fn point(
    epsilon: f64,
    policy: String,
    stats: &[hrl::stats::EpisodeStats],
    not_everyone_share: Option<f64>,
) -> TradeoffPoint {
    let m = summarize(stats);
    TradeoffPoint {
        epsilon,
        policy,
        efficiency: m["efficiency"],
        covertness: m["covertness"],
        eve_kl_mean: m["eve_kl_mean"],
        eve_kl_max: m["eve_kl_max"],
        detection_error_lb_min: m["detection_error_lb_min"],
        completion_ratio: m["completion_ratio"],
        task_time_s: m["task_time_s"],
        selected_mean: m["selected_mean"],
        not_everyone_share,
    }
}

/// `figures/tradeoff`: η and covertness against the team size, one line per ε, with the
/// heuristic and the oracle placed at their mean team size.
fn draw(out: &Path, doc: &TradeoffDoc, num_auvs: usize) -> Result<()> {
    let mut series: Vec<TradeoffSeries> = Vec::new();
    for p in &doc.points {
        let i = match series.iter().position(|s| s.epsilon == p.epsilon) {
            Some(i) => i,
            None => {
                series.push(TradeoffSeries {
                    epsilon: p.epsilon,
                    ..TradeoffSeries::default()
                });
                series.len() - 1
            }
        };
        let s = &mut series[i];
        let at = (
            p.selected_mean.mean,
            p.efficiency.mean,
            p.efficiency.ci95,
            p.covertness.mean,
        );
        match p.policy.as_str() {
            "oracle" => s.oracle = Some(at),
            "heuristic" => s.heuristic = Some(at),
            _ => s.teams.push(at),
        }
    }
    let title = format!(
        "{} episodes per point, seed {}, N = {num_auvs}",
        doc.episodes, doc.seed
    );
    plot::tradeoff(&out.join("figures").join("tradeoff"), &title, &series)
}

fn table(doc: &TradeoffDoc) -> String {
    let mut s = format!(
        "{} episodes per point, seed {} (mean ± 95% CI)\n{:<8}{:<11}{:>22}{:>18}{:>18}{:>18}{:>10}{:>14}\n",
        doc.episodes,
        doc.seed,
        "epsilon",
        "policy",
        "efficiency (1/s)",
        "covertness",
        "completion",
        "task time (s)",
        "team",
        "not everyone"
    );
    for p in &doc.points {
        let e = |x: &Estimate, prec: usize| format!("{:.prec$} ± {:.prec$}", x.mean, x.ci95);
        s += &format!(
            "{:<8}{:<11}{:>22}{:>18}{:>18}{:>18}{:>10.2}{:>14}\n",
            p.epsilon,
            p.policy,
            format!("{:.3e} ± {:.1e}", p.efficiency.mean, p.efficiency.ci95),
            e(&p.covertness, 4),
            e(&p.completion_ratio, 3),
            e(&p.task_time_s, 1),
            p.selected_mean.mean,
            p.not_everyone_share
                .map_or(String::new(), |x| format!("{x:.3}")),
        );
    }
    s
}
