//! The section of `docs/RESULTS.md` on large fleets (`configs/scenarios/large/`): H-MAPPO with
//! the pooled critic at 20 and 30 AUVs against the heuristic and the bounded oracle, and the
//! pooled critic against the paper's concatenated one on the paper's scenario and the family.

use std::path::Path;

use anyhow::{Result, anyhow};
use hrl::stats::mean_ci95_t;

use super::studies::{SCENARIOS, scenarios_summary};
use crate::tables::comparison;
use crate::tables::documents::{SweepRow, read_sweep};
use crate::tables::long_horizon::by_fleet_size;
use crate::tables::table::{Table, sci};

/// `hmappo sweep` over the large-fleet scenarios.
const LARGE: &str = "sweep-large.csv";
/// `hmappo sweep` of the paper's scenario and the family with the pooled critic.
const POOLED: &str = "sweep-scenarios-pooled.csv";

const COMMANDS: &str = "\
hmappo sweep --config configs/scenarios/large/n20-eps0.02.toml configs/scenarios/large/n30-eps0.02.toml \\
             --seeds 1,2,3 --eval-episodes 100 --baselines random,heuristic,oracle-greedy --out runs/sweep-large
# runs/sweep-large/sweep.csv is docs/results/sweep-large.csv
hmappo sweep --config configs/paper.toml configs/scenarios/*.toml --seeds 1,2,3 --eval-episodes 100 \\
             --baselines heuristic --set 'train.critic=\"pooled\"' --out runs/sweep-pooled
# runs/sweep-pooled/sweep.csv is docs/results/sweep-scenarios-pooled.csv
";

/// The section.
pub fn large_fleets(results: &Path) -> Result<String> {
    let large = comparison::read(&results.join(LARGE))?;
    let mut s = String::from("## Large fleets\n\n```sh\n");
    s += COMMANDS;
    s += "```\n\n\
          Fleets of 20 and 30 AUVs in the paper's box at ε = 0.02, where sending everyone is \
          detectable (`configs/scenarios/large/`; the 50-AUV file is timed in \
          `docs/BENCHMARKS.md`). These files set the pooled critic (`train.critic = \
          \"pooled\"`: the AUV's own observation with the mean and max of its teammates', 84 \
          inputs at any N) and keep `configs/paper.toml`'s other settings. Three seeds each, \
          every run evaluated with the baselines on the same 100 episodes; the oracle is the \
          greedy search (the exhaustive one would fly 2^N − 1 teams a slot):\n\n";
    s += &comparison::markdown(&large);
    s += &scenarios_summary(&large);
    s += "\n**The pooled critic where the paper's fits.** The paper's scenario and the family \
          trained with the pooled critic, the rest unchanged, against the committed runs with \
          the concatenated one (\"Beyond the paper's scenario\": the same seeds and evaluation \
          episodes):\n\n";
    s += &pooled_against_concat(
        &read_sweep(&results.join(POOLED))?,
        &read_sweep(&results.join(SCENARIOS))?,
    )?;
    Ok(s)
}

/// H-MAPPO's η per seed of `rows` at `scenario`, by seed.
fn learner_by_seed(rows: &[SweepRow], scenario: &str) -> Vec<(u64, f64)> {
    let mut out: Vec<(u64, f64)> = rows
        .iter()
        .filter(|r| r.scenario == scenario && r.method == "hmappo")
        .filter_map(|r| Some((*r.values.get("seed")? as u64, *r.values.get("efficiency")?)))
        .collect();
    out.sort_by_key(|x| x.0);
    out
}

/// Per scenario of `pooled`: both critics' mean η, their ratio and the per-seed ratios, and on
/// how many scenarios the pooled one is within 2 % of the concatenated one.
fn pooled_against_concat(pooled: &[SweepRow], concat: &[SweepRow]) -> Result<String> {
    let names = by_fleet_size(pooled.iter().map(|r| r.scenario.as_str()));
    let mut t = Table::new(&[
        "scenario",
        "concat η (1/s)",
        "pooled η (1/s)",
        "pooled / concat",
        "per seed",
    ]);
    let mut within = 0;
    for name in &names {
        let (p, c) = (learner_by_seed(pooled, name), learner_by_seed(concat, name));
        if p.is_empty() || p.len() != c.len() || p.iter().zip(&c).any(|(a, b)| a.0 != b.0) {
            return Err(anyhow!(
                "{name}: the pooled and the concatenated sweeps have other seeds"
            ));
        }
        let mean = |xs: &[(u64, f64)]| mean_ci95_t(&xs.iter().map(|x| x.1).collect::<Vec<_>>()).0;
        let ratio = mean(&p) / mean(&c);
        within += usize::from((ratio - 1.0).abs() <= 0.02);
        let seeds: Vec<String> = p
            .iter()
            .zip(&c)
            .map(|(a, b)| format!("{:.3}", a.1 / b.1))
            .collect();
        t.row(vec![
            name.to_string(),
            sci(mean(&c), 3),
            sci(mean(&p), 3),
            format!("{ratio:.3}"),
            seeds.join(", "),
        ]);
    }
    Ok(format!(
        "{}\nThe pooled critic's η is within 2 % of the concatenated one's on {within} of the {} \
         scenarios.\n\n",
        t.markdown(),
        names.len()
    ))
}
