//! The sections of `docs/RESULTS.md` over ε and over scenarios: the model's trade-off before
//! any learning (`hmappo tradeoff`), the sweep of the paper configuration over ε and the
//! comparison across the scenario family (`hmappo sweep`), each with the commands that made its
//! document and the sentences whose numbers the documents give.

use std::path::Path;

use anyhow::{Result, anyhow};

use crate::tables::comparison::{self, ScenarioAt};
use crate::tables::documents::{TradeoffDoc, read_sweep, sweep_over_seeds};
use crate::tables::table::{Table, fixed_pm, percent, sci, sci_pm};
use uwsim::acoustics::covert::kl_limit;

/// `hmappo tradeoff` on the paper configuration.
const TRADEOFF: &str = "tradeoff-paper.json";
/// `hmappo sweep` of the paper configuration over ε.
const SWEEP: &str = "sweep-paper.csv";
/// `hmappo sweep` over the paper configuration and the scenario family.
pub const SCENARIOS: &str = "sweep-scenarios.csv";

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
    let compared = comparison::read(&results.join(SCENARIOS))?;
    let mut s = String::from("## Beyond the paper's scenario\n\n```sh\n");
    s += SCENARIO_COMMANDS;
    s += "# runs/sweep-scenarios/sweep.csv is docs/results/sweep-scenarios.csv\n```\n\n\
          H-MAPPO trained with `configs/paper.toml`'s learner settings unchanged on the paper's \
          scenario and on every scenario of the family (`docs/ALGORITHMS.md`, \"The scenario \
          family\"), three seeds each, every run evaluated with the baselines on the same 100 \
          episodes of its scenario; means over seeds. The oracle is the exhaustive one up to 8 \
          AUVs and the greedy search at 10 and 12 (the label says so; `docs/BENCHMARKS.md`, \
          \"The oracle at larger N\", has their costs and how close the greedy one comes):\n\n";
    s += &comparison::markdown(&compared);
    s += &scenarios_summary(&compared);
    s += "\n![Every method's η as a share of the oracle's, completion, covert share and team size, per scenario](figures/scenarios.png)\n";
    Ok(s)
}

/// On how many scenarios H-MAPPO reaches 0.95 of the oracle's η, the heuristic's η, a
/// completion ratio of 0.9 and a covert share of 0.99.
pub(super) fn scenarios_summary(compared: &[ScenarioAt]) -> String {
    let count = |test: &dyn Fn(&ScenarioAt) -> bool| compared.iter().filter(|s| test(s)).count();
    let learner = |s: &ScenarioAt| s.get("hmappo").copied();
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
