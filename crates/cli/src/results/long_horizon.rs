//! The section of `docs/RESULTS.md` on the long-horizon scenarios (`configs/scenarios/long/`):
//! the learners against the strongest rule, the myopic oracle and the lookahead planners, and
//! the figure of the fleet's charge over an episode's slots.

use std::path::Path;

use anyhow::Result;

use crate::tables::documents::read_sweep;
use crate::tables::long_horizon::{self, LongAt};

/// `hmappo sweep` over the long-horizon scenarios.
pub const LONG: &str = "sweep-long.csv";
/// The same with the team-size selector from the rationing rule (EXPERIMENTS entry 30).
const TEAM_SIZE: &str = "sweep-long-team-size.csv";
/// Its learner's name in the section.
const TEAM_SIZE_METHOD: &str = "hmappo-team-size";
/// Its `charge.csv`.
pub const CHARGE: &str = "sweep-long-charge.csv";
/// The figure's stem in `docs/figures/`.
pub const FIGURE: &str = "long-horizon-charge";

/// The sweeps of the section: the exhaustive myopic oracle up to 8 AUVs, the greedy one at 10.
const COMMANDS: &str = "\
hmappo sweep --config configs/scenarios/long/n4-2j-20tasks-eps0.03.toml \\
             configs/scenarios/long/n5-3j-15tasks.toml configs/scenarios/long/n8-2j-12tasks.toml \\
             --seeds 1,2,3 --algos hmappo,maddpg --eval-episodes 100 \\
             --baselines random,heuristic,rationed,team-1,team-2,team-3,team-4,oracle,lookahead,oracle-lookahead \\
             --out runs/sweep-long
hmappo sweep --config configs/scenarios/long/n10-2j-16tasks-eps0.02.toml \\
             --seeds 1,2,3 --algos hmappo,maddpg --eval-episodes 100 \\
             --baselines random,heuristic,rationed,team-1,team-2,team-3,team-4,oracle-greedy,lookahead,oracle-lookahead \\
             --out runs/sweep-long
hmappo sweep --collect runs/sweep-long
# runs/sweep-long/sweep.csv is docs/results/sweep-long.csv, its charge.csv docs/results/sweep-long-charge.csv
hmappo sweep --config configs/scenarios/long/n4-2j-20tasks-eps0.03.toml configs/scenarios/long/n5-3j-15tasks.toml \
             configs/scenarios/long/n8-2j-12tasks.toml configs/scenarios/long/n10-2j-16tasks-eps0.02.toml \
             --seeds 1,2,3 --eval-episodes 100 --baselines rationed \
             --set 'train.high_selector=\"team_size\"' --set 'train.high_prior=\"rationed\"' --out runs/sweep-long-team-size
# runs/sweep-long-team-size/sweep.csv is docs/results/sweep-long-team-size.csv
";

/// The section.
pub fn long_horizon(results: &Path) -> Result<String> {
    let mut compared = long_horizon::read(&results.join(LONG))?;
    long_horizon::add_learner(
        &mut compared,
        &read_sweep(&results.join(TEAM_SIZE))?,
        TEAM_SIZE_METHOD,
        "H-MAPPO, team size from the rationing rule",
    );
    let mut s = String::from("## Long horizon\n\n```sh\n");
    s += COMMANDS;
    s += "```\n\n\
          The four long-horizon scenarios (`docs/ALGORITHMS.md`, \"The scenario family\"): \
          batteries that cover part of the episode's 12–20 tasks at the heuristic's pace, so \
          that the slot's best team drains the fleet for the tasks after it. H-MAPPO and MADDPG \
          are trained with `configs/paper.toml`'s learner settings unchanged, three seeds each, \
          and evaluated with the baselines on the same 100 episodes of each scenario; means over \
          seeds. The strongest rule is the best of the rationing rule (`rationed`: the \
          heuristic's team within the slot's share of the fleet's charge), the heuristic and the \
          fixed team sizes `team-1` … `team-4`; the myopic oracle sends each slot's best team; \
          the lookahead planners play each candidate team to the episode's end with the \
          rationing rule, on futures drawn afresh (`lookahead`) or on the episode's own \
          (`oracle-lookahead`, a bound that sees the future). Charge left: what the fleet's \
          batteries hold at the episode's end, a share of their start. \"H-MAPPO, team size from \
          the rationing rule\" is the best learner of the planning work (EXPERIMENTS entries \
          29–31): the central AUV chooses how many of the nearest AUVs to send, its logits \
          offset towards the rationing rule's choice (`train.high_selector = \"team_size\"`, \
          `train.high_prior = \"rationed\"`), the rest as above; it is not the default, \
          because from the rationing rule it falls below the heuristic on four of the seven \
          scenarios of the paper family.\n\n";
    s += &long_horizon::markdown(&compared);
    s += &summary(&compared);
    s += &format!(
        "\n![The fleet's charge over the slots of an episode: H-MAPPO, the rationing rule, the \
         heuristic and the myopic oracle, per scenario](figures/{FIGURE}.png)\n"
    );
    Ok(s)
}

/// H-MAPPO's share of the strongest rule, of the myopic oracle and of the lookahead planners
/// per scenario, and on how many the foresight bars (1.05× the rule, 1.3× the oracle, a covert
/// share of 0.99) hold.
fn summary(compared: &[LongAt]) -> String {
    let mut lines = Vec::new();
    let (mut rule, mut oracle, mut covert) = (0, 0, 0);
    for s in compared {
        let Some(h) = s.get("hmappo") else { continue };
        let eta = h.at.efficiency.mean;
        let of = |m: &str| s.get(m).map(|e| eta / e.at.efficiency.mean);
        let to_rule = eta / s.best_rule.1;
        let to_oracle = s.oracle().map(|o| eta / o.at.efficiency.mean);
        rule += usize::from(to_rule >= 1.05);
        oracle += usize::from(to_oracle.is_some_and(|x| x >= 1.3));
        covert += usize::from(h.at.covertness >= 0.99);
        let share = |x: Option<f64>| x.map_or_else(|| "–".into(), |x| format!("{x:.2}"));
        let rule_charge = s.get(&s.best_rule.0).map(|e| e.at.charge_left);
        lines.push(format!(
            "- `{}`: {:.2}× the strongest rule (`{}`), {}× the myopic oracle, {}× `lookahead`, \
             {}× `oracle-lookahead`; team {:.2}, charge left {} (the rule's {})",
            s.scenario,
            to_rule,
            s.best_rule.0,
            share(to_oracle),
            share(of("lookahead")),
            share(of("oracle-lookahead")),
            h.at.team,
            share(Some(h.at.charge_left)),
            share(rule_charge),
        ));
    }
    let variant: Vec<String> = compared
        .iter()
        .filter_map(|s| s.rule_share(TEAM_SIZE_METHOD).map(|x| format!("{x:.3}")))
        .collect();
    format!(
        "\nH-MAPPO, per scenario:\n\n{}\n\nOf the {} scenarios, H-MAPPO reaches 1.05× the \
         strongest rule's η on {rule}, 1.3× the myopic oracle's on {oracle} and a covert share \
         of 0.99 on {covert}. With the team size from the rationing rule it is at {}× the \
         strongest rule.\n",
        lines.join("\n"),
        compared.len(),
        variant.join(", ")
    )
}
