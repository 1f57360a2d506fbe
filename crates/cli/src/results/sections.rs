//! The sections of `docs/RESULTS.md` on the learners' runs: the headline, each configuration's
//! evaluation table and convergence, the evaluation curves and the levels swapped one at a time,
//! each a table made from one kind of document with the commands that made it, and the sentences
//! whose numbers the documents give. The sections over ε and over scenarios are `studies.rs`'s.

use std::path::{Path, PathBuf};

use anyhow::{Result, anyhow};

use crate::tables::documents::EvalDoc;
use crate::tables::table::{Table, fixed_pm, percent, sci, sci_pm};
use uwsim::acoustics::covert::kl_limit;

use crate::eval_curve::{self, EvalPoint};
use crate::plot::{CurvePanel, RunCurve};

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
                needs, among them a selector network shared by the AUVs and covertness as a \
                constraint; entries 16, 24–27, 40 and 46–48 of `docs/EXPERIMENTS.md` have what \
                was tried and what each measured). MADDPG has no central AUV and does not read \
                the selector setting (`train.high_selector`): its runs are the same under any \
                value of it (entry 48).",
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

    /// The training budget of the block's runs, episodes: where its first H-MAPPO seed's
    /// evaluation curve ends (every run of a block trains its config's `train.episodes`).
    fn budget(&self, results: &Path) -> Result<u64> {
        let name = format!("{}-seed1-evals.csv", self.stem);
        let points = eval_curve::read(&results.join(&name))?;
        let last = points
            .last()
            .ok_or_else(|| anyhow!("{name}: no evaluation points"))?;
        Ok(last.episode as u64)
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
    let mut budgets = Vec::new();
    for b in &BLOCKS {
        let doc = EvalDoc::read(&results.join(b.eval_file()))?;
        for method in ["hmappo", "maddpg", "random"] {
            let name = format!("{}, {}", label(&doc, method), b.short);
            t.row(headline_row(&doc, method, name)?);
        }
        budgets.push(format!("{} episodes {}", b.budget(results)?, b.short));
        last = Some(doc);
    }
    let doc = last.ok_or_else(|| anyhow!("no result blocks"))?;
    for method in ["heuristic", "oracle"] {
        t.row(headline_row(&doc, method, method.to_string())?);
    }
    Ok(format!(
        "{}\n(ε = {}; each run trained {}; every method on the same {} episodes; intervals over \
         seeds for the learners, over episodes for the baselines; Eve's D is the divergence her \
         detector faces where some AUV transmits, against the bound 2ε² = {}; `docs/RESULTS.md` \
         has the commands and the rest.)\n",
        t.markdown(),
        doc.epsilon,
        budgets.join(", "),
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
        "\nEach run trained {} episodes. Every run and baseline on the same {} episodes \
         (evaluation seed {}, ε = {}); random delegation draws random teams and flies the AUV \
         policy of H-MAPPO's first seed:\n\n",
        b.budget(results)?,
        doc.episodes,
        doc.seed,
        doc.epsilon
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
