//! The sections of `docs/RESULTS.md`, each a table made from one kind of document with the
//! commands that made it, and the sentences whose numbers the documents give.

use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow};

use super::documents::{EvalDoc, TradeoffDoc, read_sweep, sweep_over_seeds};
use super::table::{Table, fixed_pm, percent, sci, sci_pm};
use uwsim::acoustics::covert::kl_limit;

use crate::eval_curve::{self, EvalPoint};
use crate::plot::{CurvePanel, RunCurve};

/// `hmappo tradeoff` on the paper configuration.
const TRADEOFF: &str = "tradeoff-paper.json";
/// `hmappo sweep` of the paper configuration over ε.
const SWEEP: &str = "sweep-paper.csv";
/// `hmappo sweep` over the paper configuration and the scenario family.
pub const SCENARIOS: &str = "sweep-scenarios.csv";
/// The per-seed evaluations with one level swapped for the heuristic's.
const MIXED_PREFIX: &str = "paper-mixed-seed";

/// One configuration's results: its runs (H-MAPPO seeds 1–5 and MADDPG seeds 1–3 under
/// `runs/<stem>-seedS` and `runs/<stem>-maddpg-seedS`) evaluated with the baselines on the same
/// episodes into `docs/results/<stem>-seeds-eval.json`, and each run's evaluation curve as
/// `docs/results/<stem>[-maddpg]-seedS-evals.csv`.
pub struct Block {
    /// The block's heading.
    pub title: &'static str,
    /// Its name in the README's one table.
    pub short: &'static str,
    /// The config file's stem, `configs/<stem>.toml`.
    pub stem: &'static str,
    /// What sets the block apart, a sentence.
    pub about: &'static str,
}

/// The two blocks, the paper's formulation first.
pub const BLOCKS: [Block; 2] = [
    Block {
        title: "As the paper formulates it",
        short: "from scratch (the paper's)",
        stem: "paper-scratch",
        about: "Both levels learn from nothing, as in the paper: the AUVs their whole action, the \
                central AUV its teams from random ones (`configs/paper-scratch.toml`: the paper \
                configuration with the priors off and the settings that learning from scratch \
                needs, among them a selector network shared by the AUVs; entries 16 and 24–27 \
                of `docs/EXPERIMENTS.md` have what was tried and what each measured).",
    },
    Block {
        title: "With the heuristic as prior",
        short: "with the prior (ours)",
        stem: "paper",
        about: "Both levels of H-MAPPO (and MADDPG) learn residuals on the heuristic: the AUVs on \
                its action, the central AUV on its team (`configs/paper.toml`, our improvement on \
                the paper's formulation).",
    },
];

impl Block {
    fn eval_file(&self) -> String {
        format!("{}-seeds-eval.json", self.stem)
    }

    fn commands(&self) -> String {
        let c = self.stem;
        [
            "```sh".to_string(),
            format!("hmappo train --config configs/{c}.toml --seed S                # S = 1..5: runs/{c}-seedS"),
            format!("hmappo train --config configs/{c}.toml --algo maddpg --seed S  # S = 1..3: runs/{c}-maddpg-seedS"),
            format!("hmappo eval --checkpoint runs/{c}-seed1 … --checkpoint runs/{c}-seed5 \\"),
            format!("            --checkpoint runs/{c}-maddpg-seed1 … --checkpoint runs/{c}-maddpg-seed3 \\"),
            format!("            --episodes 200 --out runs/{c}-seeds     # docs/results/{c}-seeds-eval.json"),
            format!("cp runs/{c}-seedS/evals.csv docs/results/{c}-seedS-evals.csv   # and runs/{c}-maddpg-seedS"),
            "```\n".to_string(),
        ]
        .join("\n")
    }
}

/// The page's opening.
pub const INTRO: &str = "# Results

Every table on this page is made by `hmappo results` from the documents in `docs/results/`, and
each document by the commands written above its table; `cargo test --workspace` fails when this
page or the README's headline table differs from what `hmappo results` makes of the committed
documents. Below, `hmappo` stands for `target/release/hmappo` (or `cargo run --release --`).
Intervals are 95 %: over episodes for a single run or a baseline, and Student-t over seeds for a
learner trained on several seeds (the mean of its per-seed means). The metrics are defined in
`docs/ALGORITHMS.md` (\"Evaluation and the metrics\").

";

/// A learner's label with its seeds, or a baseline's name.
fn label(doc: &EvalDoc, method: &str) -> String {
    let seeds = doc.runs_of(method).len();
    match method {
        "hmappo" => format!("H-MAPPO, {seeds} seeds"),
        "maddpg" => format!("MADDPG, {seeds} seeds"),
        "random" => "random delegation".into(),
        other => other.into(),
    }
}

/// The columns of the headline tables: the four metrics of the paper's radar, Eve's mean
/// divergence and the team size.
const HEADLINE_COLUMNS: [&str; 7] = [
    "method",
    "cooperation efficiency η (1/s)",
    "completion ratio",
    "covert share of slices",
    "Eve's mean D (nats)",
    "task efficiency (ς per kJ)",
    "team size",
];

/// One method's row of a headline table, named `name`: a learner over its runs, a baseline over
/// the episodes.
fn headline_row(doc: &EvalDoc, method: &str, name: String) -> Result<Vec<String>> {
    let learner = method == "hmappo" || method == "maddpg";
    let get = |metric: &str| {
        if learner {
            doc.over_runs(method, metric)
        } else {
            doc.get(method, metric)
        }
    };
    let (eta, done, covert, kl, task, team) = (
        get("efficiency")?,
        get("completion_ratio")?,
        get("covertness")?,
        get("eve_kl_mean")?,
        get("task_efficiency")?,
        get("selected_mean")?,
    );
    Ok(vec![
        name,
        sci_pm(eta.mean, eta.ci95, 2),
        fixed_pm(done.mean, done.ci95, 3),
        fixed_pm(covert.mean, covert.ci95, 4),
        sci_pm(kl.mean, kl.ci95, 2),
        sci_pm(task.mean, task.ci95, 2),
        format!("{:.2}", team.mean),
    ])
}

/// The headline table of one block: every method of its evaluation.
fn headline_table(doc: &EvalDoc) -> Result<String> {
    let mut t = Table::new(&HEADLINE_COLUMNS);
    for method in ["hmappo", "maddpg", "random", "heuristic", "oracle"] {
        t.row(headline_row(doc, method, label(doc, method))?);
    }
    Ok(t.markdown())
}

/// The README's headline: one table of both blocks' learners and random delegation (each block's
/// flying its own H-MAPPO's AUV policy), then the heuristic and the oracle, which do not learn
/// and play the same episodes in both.
pub fn headline(results: &Path) -> Result<String> {
    let mut t = Table::new(&HEADLINE_COLUMNS);
    let mut last = None;
    for b in &BLOCKS {
        let doc = EvalDoc::read(&results.join(b.eval_file()))?;
        for method in ["hmappo", "maddpg", "random"] {
            let name = format!("{}, {}", label(&doc, method), b.short);
            t.row(headline_row(&doc, method, name)?);
        }
        last = Some(doc);
    }
    let doc = last.ok_or_else(|| anyhow!("no result blocks"))?;
    for method in ["heuristic", "oracle"] {
        t.row(headline_row(&doc, method, method.to_string())?);
    }
    Ok(format!(
        "{}\n(ε = {}, 2000 episodes per run, every method on the same {} episodes; intervals over \
         seeds for the learners, over episodes for the baselines; Eve's D is the divergence her \
         detector faces where some AUV transmits, against the bound 2ε² = {}; `docs/RESULTS.md` \
         has the commands and the rest.)\n",
        t.markdown(),
        doc.epsilon,
        doc.episodes,
        sci(kl_limit(doc.epsilon), 1)
    ))
}

/// One configuration's block: its table, each seed's η, and where H-MAPPO stands against the
/// references.
pub fn block(results: &Path, b: &Block) -> Result<String> {
    let doc = EvalDoc::read(&results.join(b.eval_file()))?;
    let mut s = format!("## {}\n\n{}\n\n", b.title, b.about);
    s += &b.commands();
    s += &format!(
        "\nEvery run and baseline on the same {} episodes (evaluation seed {}, ε = {}); random \
         delegation draws random teams and flies the AUV policy of H-MAPPO's first seed:\n\n",
        doc.episodes, doc.seed, doc.epsilon
    );
    s += &headline_table(&doc)?;
    s += "\nη of each seed:\n\n";
    let (h, m) = (doc.runs_of("hmappo"), doc.runs_of("maddpg"));
    let mut t = Table::new(&["seed", "H-MAPPO η (1/s)", "MADDPG η (1/s)"]);
    for i in 0..h.len().max(m.len()) {
        let cell = |runs: &[&str]| -> Result<String> {
            runs.get(i)
                .map(|r| doc.get(r, "efficiency").map(|e| sci(e.mean, 3)))
                .unwrap_or(Ok("".into()))
        };
        t.row(vec![(i + 1).to_string(), cell(&h)?, cell(&m)?]);
    }
    s += &t.markdown();
    let heuristic = doc.get("heuristic", "efficiency")?.mean;
    let oracle = doc.get("oracle", "efficiency")?.mean;
    let mean = doc.over_runs("hmappo", "efficiency")?.mean;
    let beating = h
        .iter()
        .filter(|r| doc.get(r, "efficiency").is_ok_and(|e| e.mean > heuristic))
        .count();
    s += &format!(
        "\nH-MAPPO's mean η is {} of the heuristic's and {} of the oracle's; {beating} of its {} \
         seeds beat the heuristic on these episodes. The oracle flies every team of each slot \
         with the heuristic's flight and keeps the slot's best: it bounds what a better choice of \
         team alone can gain, not what a learned flight can.\n\n",
        percent(mean / heuristic),
        percent(mean / oracle),
        h.len()
    );
    s += &convergence(results, b)?;
    Ok(s)
}

/// The runs of a block that have an evaluation curve in `results`: (name, learner, points).
fn curves(results: &Path, b: &Block) -> Result<Vec<(String, &'static str, Vec<EvalPoint>)>> {
    let mut out = Vec::new();
    for (algo, learner, seeds) in [("", "hmappo", 1..=5), ("-maddpg", "maddpg", 1..=3)] {
        for seed in seeds {
            let name = format!("{}{algo}-seed{seed}", b.stem);
            let points = eval_curve::read(&results.join(format!("{name}-evals.csv")))?;
            if !points.is_empty() {
                out.push((name, learner, points));
            }
        }
    }
    Ok(out)
}

/// The panels of `figures/eval-curves`: one per block, every run's curve in it.
pub fn curve_panels(results: &Path) -> Result<Vec<CurvePanel>> {
    BLOCKS
        .iter()
        .map(|b| {
            let runs = curves(results, b)?
                .into_iter()
                .map(|(_, learner, points)| RunCurve {
                    learner: learner.to_string(),
                    points,
                })
                .collect();
            Ok(CurvePanel {
                title: format!("{} (configs/{}.toml)", b.title, b.stem),
                runs,
            })
        })
        .collect()
}

/// The section that shows every run's evaluation curve.
pub fn curves_figure() -> String {
    "## The evaluation curves\n\n\
     Every run of both blocks, its greedy policy's η at each evaluation over the heuristic's η \
     on the same episodes (each run evaluates on episodes of its own; `hmappo results` draws the \
     figure from the `evals.csv` files in `docs/results/`):\n\n\
     ![Every run's evaluation curve, as a share of the heuristic's η](figures/eval-curves.png)\n\n"
        .to_string()
}

/// The runs' evaluation curves: for each run, the greedy policy's η at its first and last
/// evaluation and how far the last three points before the end lie from the final one.
fn convergence(results: &Path, b: &Block) -> Result<String> {
    let mut t = Table::new(&[
        "run",
        "evaluations",
        "first η (1/s)",
        "final η (1/s)",
        "rise from the first",
        "largest gap of the last three to the final",
        "heuristic η on these episodes",
    ]);
    let mut rows = 0;
    let mut tail_at = String::new();
    for (name, _, points) in curves(results, b)? {
        let (Some(first), Some(last)) = (points.first(), points.last()) else {
            continue;
        };
        let final_eta = last.efficiency.mean;
        let tail = &points[points.len().saturating_sub(4)..points.len() - 1];
        tail_at = tail
            .iter()
            .map(|p| p.episode.to_string())
            .collect::<Vec<_>>()
            .join(", ");
        let gap = tail
            .iter()
            .map(|p| (p.efficiency.mean / final_eta - 1.0).abs())
            .fold(0.0, f64::max);
        t.row(vec![
            name,
            points.len().to_string(),
            sci(first.efficiency.mean, 3),
            sci(final_eta, 3),
            if first.efficiency.mean > 0.0 {
                format!("{:.2}×", final_eta / first.efficiency.mean)
            } else {
                "from 0".to_string()
            },
            percent(gap),
            sci(last.heuristic.mean, 3),
        ]);
        rows += 1;
    }
    if rows == 0 {
        return Ok(String::new());
    }
    Ok(format!(
        "While it trained, each run evaluated its greedy policy at intervals and at the end, \
         always on the same episodes of its own, seeded apart from its training episodes \
         (`train.eval_every` and `train.eval_episodes` of the config; the run's `evals.csv` and \
         the right panel of its `figures/convergence.png`). The last three points before the \
         final one are those at episodes {tail_at}:\n\n{}\n",
        t.markdown()
    ))
}

/// The per-seed documents of one level swapped for the heuristic's, in seed order.
fn mixed_documents(results: &Path) -> Result<Vec<(u64, PathBuf)>> {
    let mut found = Vec::new();
    for entry in std::fs::read_dir(results)? {
        let p = entry?.path();
        let name = p.file_name().and_then(|n| n.to_str()).unwrap_or("");
        let seed = name
            .strip_prefix(MIXED_PREFIX)
            .and_then(|r| r.strip_suffix("-eval.json"))
            .and_then(|n| n.parse::<u64>().ok());
        if let Some(seed) = seed {
            found.push((seed, p));
        }
    }
    found.sort();
    Ok(found)
}

/// Which level of H-MAPPO adds what: each seed's H-MAPPO with one level swapped for the
/// heuristic's.
pub fn levels(results: &Path) -> Result<String> {
    let docs = mixed_documents(results)?;
    if docs.is_empty() {
        return Err(anyhow!(
            "{}: no {MIXED_PREFIX}S-eval.json",
            results.display()
        ));
    }
    let mut s = String::from(
        "## What each level of H-MAPPO adds\n\n```sh\n\
         hmappo eval --checkpoint runs/paper-seedS --baselines heuristic,heuristic-teams,heuristic-flight \\\n\
         \x20           --episodes 200 --out runs/paper-mixed-seedS   # docs/results/paper-mixed-seedS-eval.json\n```\n\n\
         `heuristic-teams` sends the heuristic's teams and flies them with the learned AUV policy; \
         `heuristic-flight` sends the learned teams and flies them as the heuristic does. η (1/s) \
         on the same episodes:\n\n",
    );
    let mut t = Table::new(&[
        "seed",
        "H-MAPPO (both levels learned)",
        "heuristic's teams, learned flight",
        "learned teams, heuristic's flight",
        "heuristic",
    ]);
    for (seed, path) in &docs {
        let doc = EvalDoc::read(path)?;
        let eta = |m: &str| doc.get(m, "efficiency").map(|e| sci(e.mean, 3));
        t.row(vec![
            seed.to_string(),
            eta("hmappo")?,
            eta("heuristic-teams")?,
            eta("heuristic-flight")?,
            eta("heuristic")?,
        ]);
    }
    s += &t.markdown();
    s += "\nWhere a column equals H-MAPPO's, the level it swaps made the same choices as the \
          heuristic in every slot of the evaluation; where it equals the heuristic's, the other \
          level did.\n\n";
    Ok(s)
}

/// The model's trade-off with no learner: fixed team sizes, the heuristic and the oracle at
/// each ε.
pub fn tradeoff(results: &Path) -> Result<String> {
    let doc = TradeoffDoc::read(&results.join(TRADEOFF))?;
    let mut s = format!(
        "## The model's trade-off, before any learning\n\n```sh\n\
         hmappo tradeoff --config configs/paper.toml --epsilon 0.01,0.02,0.05,0.1 --episodes {} \
         --out runs/tradeoff-paper   # docs/results/tradeoff-paper.json\n```\n\n\
         Each policy on the same {} episodes (seed {}) at each ε: `team-k` sends the k nearest AUVs that can \
         afford the trip and flies them as the heuristic does (`team-5` sends every AUV that can; the \
         heuristic picks its k by its estimate of the slot's η), and the oracle flies every team \
         of each slot and keeps the best.\n\n",
        doc.episodes, doc.episodes, doc.seed
    );
    let mut t = Table::new(&[
        "ε",
        "team-1 η (1/s)",
        "heuristic η",
        "best fixed team",
        "oracle η",
        "oracle / heuristic",
        "slots whose best team is not the whole fleet",
        "lowest covert share",
        "heuristic's Eve mean D (nats)",
        "oracle's Eve mean D",
    ]);
    for eps in doc.epsilons() {
        let fixed: Vec<_> = doc
            .points
            .iter()
            .filter(|p| p.epsilon == eps && p.policy.starts_with("team-"))
            .collect();
        let best = fixed
            .iter()
            .max_by(|a, b| a.efficiency.mean.total_cmp(&b.efficiency.mean))
            .ok_or_else(|| anyhow!("tradeoff document: no team-k at ε = {eps}"))?;
        let (one, heur, oracle) = (
            doc.point(eps, "team-1")?,
            doc.point(eps, "heuristic")?,
            doc.point(eps, "oracle")?,
        );
        let lowest = doc
            .points
            .iter()
            .filter(|p| p.epsilon == eps)
            .map(|p| p.covertness.mean)
            .fold(f64::INFINITY, f64::min);
        t.row(vec![
            eps.to_string(),
            sci_pm(one.efficiency.mean, one.efficiency.ci95, 2),
            sci_pm(heur.efficiency.mean, heur.efficiency.ci95, 2),
            format!(
                "{}: {}",
                best.policy,
                sci_pm(best.efficiency.mean, best.efficiency.ci95, 2)
            ),
            sci_pm(oracle.efficiency.mean, oracle.efficiency.ci95, 2),
            format!("{:.2}", oracle.efficiency.mean / heur.efficiency.mean),
            oracle
                .not_everyone_share
                .map_or("".into(), |x| format!("{x:.2}")),
            format!("{lowest:.4}"),
            sci(heur.eve_kl_mean.mean, 2),
            sci(oracle.eve_kl_mean.mean, 2),
        ]);
    }
    s += &t.markdown();
    s += "\nAs ε tightens, the power the team may use at Eve falls and uploads take longer. The \
          returns to team size shrink and then reverse, because concurrent uploads share one \
          covert budget: where covertness binds, whom to send matters most. Sending everyone who \
          can afford the trip then falls far behind the oracle; the heuristic, which sizes its \
          team by the shared budget, stays near it.\n\n";
    Ok(s)
}

/// The learner across ε: H-MAPPO trained at each ε on several seeds, with the baselines on the
/// same episodes.
pub fn sweep(results: &Path) -> Result<String> {
    let rows = read_sweep(&results.join(SWEEP))?;
    let mut eps: Vec<f64> = Vec::new();
    for r in &rows {
        if !eps.contains(&r.epsilon) {
            eps.push(r.epsilon);
        }
    }
    eps.sort_by(f64::total_cmp);
    let mut s = String::from(
        "## The learner across ε\n\n```sh\n\
         hmappo sweep --config configs/paper.toml --epsilon 0.01,0.02,0.05,0.1 --seeds 1,2,3 \
         --eval-episodes 100   # its sweep.csv is docs/results/sweep-paper.csv\n```\n\n\
         H-MAPPO trained at each ε on each seed, each run evaluated with the baselines on the same \
         100 episodes; per ε, the mean over seeds with a Student-t 95 % interval over seeds (the \
         heuristic and the oracle do not learn, so their rows do not vary with the seed; random \
         delegation flies each seed's AUV policy):\n\n",
    );
    let mut t = Table::new(&[
        "ε",
        "H-MAPPO η (1/s)",
        "H-MAPPO covert share",
        "H-MAPPO Eve's mean D (nats)",
        "H-MAPPO Eve's largest D",
        "bound 2ε²",
        "H-MAPPO team",
        "random η",
        "heuristic η",
        "heuristic covert share",
        "oracle η",
    ]);
    let get = |e: f64, method: &str, metric: &str| {
        sweep_over_seeds(&rows, e, method, metric)
            .map(|(est, _)| est)
            .ok_or_else(|| anyhow!("sweep.csv: no {method} {metric} at ε = {e}"))
    };
    for &e in &eps {
        let get = |method: &str, metric: &str| get(e, method, metric);
        let (h, hc, ht) = (
            get("hmappo", "efficiency")?,
            get("hmappo", "covertness")?,
            get("hmappo", "selected_mean")?,
        );
        let (kl, kl_max) = (get("hmappo", "eve_kl_mean")?, get("hmappo", "eve_kl_max")?);
        let (r, heur, heur_c, o) = (
            get("random", "efficiency")?,
            get("heuristic", "efficiency")?,
            get("heuristic", "covertness")?,
            get("oracle", "efficiency")?,
        );
        t.row(vec![
            e.to_string(),
            sci_pm(h.mean, h.ci95, 2),
            fixed_pm(hc.mean, hc.ci95, 4),
            sci_pm(kl.mean, kl.ci95, 2),
            sci(kl_max.mean, 2),
            sci(kl_limit(e), 1),
            format!("{:.2}", ht.mean),
            sci_pm(r.mean, r.ci95, 2),
            sci(heur.mean, 2),
            format!("{:.4}", heur_c.mean),
            sci(o.mean, 2),
        ]);
    }
    s += &t.markdown();
    s += &sweep_summary(&eps, &get)?;
    s += "\n![η, Eve's divergence and the covert share against ε](figures/sweep.png)\n";
    Ok(s)
}

/// What the sweep's table says of the trade-off, in numbers: how η falls as ε tightens, the
/// lowest covert share, and where H-MAPPO stands against the heuristic.
fn sweep_summary(
    eps: &[f64],
    get: &dyn Fn(f64, &str, &str) -> Result<crate::report::Estimate>,
) -> Result<String> {
    // H-MAPPO's mean of `metric` at each ε.
    let over_eps = |metric: &str| {
        eps.iter()
            .map(|&e| get(e, "hmappo", metric).map(|x| x.mean))
            .collect::<Result<Vec<f64>>>()
    };
    let (eta, covert, kl) = (
        over_eps("efficiency")?,
        over_eps("covertness")?,
        over_eps("eve_kl_mean")?,
    );
    let above = eps
        .iter()
        .zip(&eta)
        .filter(|(e, h)| get(**e, "heuristic", "efficiency").is_ok_and(|x| **h > x.mean))
        .count();
    let (Some(first), Some(last)) = (eta.first(), eta.last()) else {
        return Ok(String::new());
    };
    let monotone = |xs: &[f64]| {
        if xs.windows(2).all(|w| w[0] < w[1]) {
            "monotonically"
        } else {
            "not monotonically"
        }
    };
    let (Some(kl_first), Some(kl_last)) = (kl.first(), kl.last()) else {
        return Ok(String::new());
    };
    Ok(format!(
        "\nFrom ε = {} to ε = {}, H-MAPPO's η falls by {} ({}) and Eve's mean divergence by {} \
         ({}), its covert share is at least {:.5} at every ε, and it is above the heuristic's η \
         at {above} of the {} values of ε. Eve's divergence is the continuous covertness measure \
         of the paper's Fig. 3 (right): it moves with ε at every value, where the share of \
         covert slices sits at 1.\n",
        eps[eps.len() - 1],
        eps[0],
        percent(1.0 - first / last),
        monotone(&eta),
        percent(1.0 - kl_first / kl_last),
        monotone(&kl),
        covert.iter().copied().fold(f64::INFINITY, f64::min),
        eps.len()
    ))
}

/// The two sweeps of the scenario comparison: up to 8 AUVs with the exhaustive oracle and the
/// greedy one beside it, the 10- and 12-AUV scenarios with the greedy one alone.
const SCENARIO_COMMANDS: &str = "\
hmappo sweep --config configs/paper.toml configs/scenarios/n3-eve-central.toml \\
             configs/scenarios/n5-eps0.02-20khz.toml configs/scenarios/n7-eve-corner-eps0.02.toml \\
             configs/scenarios/n8-eve-deep-40khz.toml --seeds 1,2,3 --eval-episodes 100 \\
             --baselines random,heuristic,oracle,oracle-greedy --out runs/sweep-scenarios
hmappo sweep --config configs/scenarios/n10-large-areas-eps0.1.toml \\
             configs/scenarios/n12-eve-far-small-areas.toml --seeds 1,2,3 --eval-episodes 100 \\
             --baselines random,heuristic,oracle-greedy --out runs/sweep-scenarios
hmappo sweep --collect runs/sweep-scenarios
";

/// The learner beyond the paper's scenario: H-MAPPO with the paper configuration's settings on
/// every scenario of `configs/scenarios/`, against the baselines and the oracle.
pub fn scenarios(results: &Path) -> Result<String> {
    let compared = super::scenarios::read(&results.join(SCENARIOS))?;
    let mut s = String::from("## Beyond the paper's scenario\n\n```sh\n");
    s += SCENARIO_COMMANDS;
    s += "# runs/sweep-scenarios/sweep.csv is docs/results/sweep-scenarios.csv\n```\n\n\
          H-MAPPO trained with `configs/paper.toml`'s learner settings unchanged on the paper's \
          scenario and on every scenario of the family (`docs/ALGORITHMS.md`, \"The scenario \
          family\"), three seeds each, every run evaluated with the baselines on the same 100 \
          episodes of its scenario; means over seeds. The oracle is the exhaustive one up to 8 \
          AUVs and the greedy search at 10 and 12 (the label says so; `docs/BENCHMARKS.md`, \
          \"The oracle at larger N\", has their costs and how close the greedy one comes):\n\n";
    s += &super::scenarios::markdown(&compared);
    s += &scenarios_summary(&compared);
    s += "\n![Every method's η as a share of the oracle's, completion, covert share and team size, per scenario](figures/scenarios.png)\n";
    Ok(s)
}

/// On how many scenarios H-MAPPO reaches 0.95 of the oracle's η, the heuristic's η, a
/// completion ratio of 0.9 and a covert share of 0.99.
fn scenarios_summary(compared: &[super::scenarios::ScenarioAt]) -> String {
    let count = |test: &dyn Fn(&super::scenarios::ScenarioAt) -> bool| {
        compared.iter().filter(|s| test(s)).count()
    };
    let learner = |s: &super::scenarios::ScenarioAt| s.get("hmappo").copied();
    let oracle = count(&|s| learner(s).is_some_and(|h| h.oracle_share >= 0.95));
    let heuristic = count(&|s| {
        learner(s)
            .zip(s.get("heuristic"))
            .is_some_and(|(h, b)| h.efficiency.mean >= b.efficiency.mean)
    });
    let completion = count(&|s| learner(s).is_some_and(|h| h.completion >= 0.9));
    let covert = count(&|s| learner(s).is_some_and(|h| h.covertness >= 0.99));
    format!(
        "\nOf the {} scenarios, H-MAPPO reaches 0.95 of the oracle's η on {oracle}, the \
         heuristic's η on {heuristic}, a completion ratio of 0.9 on {completion} and a covert \
         share of 0.99 on {covert}.\n",
        compared.len()
    )
}
