//! The section of `docs/RESULTS.md` on sample efficiency: `hmappo sweep --episodes` over
//! training budgets, per learner and config the share of the heuristic's η with its interval
//! over seeds, completion, covert share, wall time, the change each further budget brings, and
//! the convergence line of every run (the slope of its evaluation curve over the last quarter of
//! its budget).

use std::path::Path;

use anyhow::Result;
use hrl::stats::mean_ci95_t;

use crate::tables::budget::cells;

use crate::tables::documents::read_sweep;
use crate::tables::table::{Table, fixed_pm};

/// `hmappo sweep` over budgets (its `sweep.csv`).
pub const BUDGET: &str = "sweep-budget.csv";

/// The command that made [`BUDGET`].
const COMMAND: &str = "hmappo sweep --config configs/paper-scratch.toml --config configs/paper.toml \
     --episodes 2000,5000,10000,20000 --seeds 1,2,3 --baselines heuristic --eval-episodes 200 \
     --eval-seed 777 --out runs/sweep-budget   # its sweep.csv is docs/results/sweep-budget.csv";

/// The section.
pub fn budget(results: &Path) -> Result<String> {
    let rows = read_sweep(&results.join(BUDGET))?;
    let mut s = format!(
        "## Sample efficiency\n\n```sh\n{COMMAND}\n```\n\n\
         Each learner trained at each budget on each seed (its learning rates fall to zero over \
         its own budget), evaluated with the heuristic on the same 200 episodes; per budget the \
         mean over seeds with a Student-t 95 % interval. The wall time is the training's, \
         evaluations during training included, on this machine's two cores (one run at a \
         time). *Change* is the mean share's change from the budget before. A run's \
         convergence line is the slope of its evaluation curve (the share of the heuristic's η \
         on the 50 fixed episodes of `evals.csv`) over the last quarter of its budget; *flat* \
         counts the runs whose slope's 95 % interval includes zero or lies below it.\n\n"
    );
    let mut t = Table::new(&[
        "config",
        "learner",
        "episodes",
        "seeds",
        "η / heuristic's",
        "change",
        "completion",
        "covert share",
        "wall time (min)",
        "flat",
    ]);
    let pm = |xs: &[f64], digits: usize| {
        let (m, h) = mean_ci95_t(xs);
        fixed_pm(m, h, digits)
    };
    let budgets = cells(&rows)?;
    for ((config, learner), per_budget) in &budgets {
        let mut before: Option<f64> = None;
        for (budget, c) in per_budget {
            let share = mean_ci95_t(&c.share).0;
            let change = before.map_or("—".to_string(), |b| {
                format!("{:+.1} %", 100.0 * (share / b - 1.0))
            });
            before = Some(share);
            let minutes: Vec<f64> = c.train_s.iter().map(|t| t / 60.0).collect();
            t.row(vec![
                format!("`{config}`"),
                learner.clone(),
                budget.to_string(),
                c.share.len().to_string(),
                pm(&c.share, 3),
                change,
                pm(&c.completion, 3),
                pm(&c.covert, 4),
                if minutes.is_empty() {
                    "—".into()
                } else {
                    pm(&minutes, 1)
                },
                format!("{} of {}", c.flat, c.lines),
            ]);
        }
    }
    s += &t.markdown();
    s += &summary(&budgets);
    s += "\n![η as a share of the heuristic's, and the training's wall time, against the \
          budget](figures/budget.png)\n\n";
    Ok(s)
}

/// One sentence per (config, learner): its share at the smallest budget, its best budget, and
/// its share at the largest; then where the entries of `docs/EXPERIMENTS.md` explain the curves.
fn summary(budgets: &crate::tables::budget::Budgets) -> String {
    let mean = |c: &crate::tables::budget::Cell| mean_ci95_t(&c.share).0;
    let mut s = String::from("\n");
    for ((config, learner), cells) in budgets {
        let (Some((lo, first)), Some((hi, last))) = (cells.iter().next(), cells.iter().last())
        else {
            continue;
        };
        let (best, top) =
            cells
                .iter()
                .map(|(b, c)| (b, mean(c)))
                .fold(
                    (lo, f64::NEG_INFINITY),
                    |a, (b, m)| if m > a.1 { (b, m) } else { a },
                );
        let end = if best == hi {
            format!("its best at the largest budget, {top:.3} after {hi}")
        } else {
            format!(
                "{top:.3} at its best ({best} episodes), {:.3} after {hi}",
                mean(last)
            )
        };
        s += &format!(
            "- `{config}`, {learner}: {:.3} of the heuristic's η after {lo} episodes, {end}.\n",
            mean(first)
        );
    }
    s + "\nWhy the curves bend as they do is in `docs/EXPERIMENTS.md`: entries 46–48 for the \
         scratch learner (its budget, its learning rates falling to zero over it, its selector), entry 49 \
         for 20 000 episodes across the scenario family (longer pays on the small fleets and costs on \
         twelve AUVs), entry 33 \
         for the central AUV with the prior, which drifts towards sending a single AUV when \
         trained far beyond 2000 episodes.\n"
}

#[cfg(test)]
mod tests {
    use super::*;

    // Two seeds of one learner at two budgets and the heuristic: shares, the change, the count
    // of flat convergence lines.
    #[test]
    fn the_table_reads_shares_changes_and_flat_lines() {
        let dir = tempfile::tempdir().unwrap();
        let header = "scenario,epsilon,seed,algo,method,efficiency,completion_ratio,covertness,\
                      episodes,train_s,share_slope_per_kep,share_slope_per_kep_ci95";
        let rows = [
            "paper,0.05,1,hmappo,heuristic,2,1,1,2000,,,",
            "paper,0.05,1,hmappo,hmappo,1.4,0.9,0.99,2000,60,0.1,0.05",
            "paper,0.05,2,hmappo,hmappo,1.6,0.9,0.99,2000,60,0.0,0.05",
            "paper,0.05,1,hmappo,hmappo,1.6,0.95,1,4000,120,-0.1,0.05",
            "paper,0.05,2,hmappo,hmappo,1.8,0.95,1,4000,120,0.01,0.05",
        ];
        std::fs::write(
            dir.path().join(BUDGET),
            format!("{header}\n{}\n", rows.join("\n")),
        )
        .unwrap();
        let s = budget(dir.path()).unwrap();
        assert!(
            s.contains("| `paper` | hmappo | 2000 | 2 | 0.750 ± "),
            "{s}"
        );
        assert!(s.contains("| +13.3 % |"), "{s}");
        assert!(s.contains("| 1 of 2 |") && s.contains("| 2 of 2 |"), "{s}");
        assert!(s.contains("| 1.0 ± 0 | 1 of 2 |"), "{s}");
    }
}
