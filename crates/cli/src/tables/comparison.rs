//! The comparison across scenarios of a sweep over several configs: per scenario (and ε, where
//! a scenario was swept over several), each method's η, its η as a share of the oracle's, its
//! completion ratio, covert share and team size, each the mean over the sweep's seeds.
//! `hmappo sweep` writes it as `scenarios.md` beside its `sweep.csv` and draws it as
//! `figures/scenarios.{png,svg}`.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::Result;
use hrl::stats::mean_ci95_t;

use super::documents::{SweepRow, read_sweep};
use super::table::{Table, sci, sci_pm};
use crate::report::Estimate;

/// The methods of the comparison, in the order of its columns and bars; a sweep without one of
/// them (its `--algos` or `--baselines`) leaves its cells empty. The oracle of a scenario is the
/// exhaustive one where the sweep has it, otherwise the bounded `oracle-greedy`, under the name
/// `oracle` either way (the scenario's label says which).
pub const METHODS: [&str; 5] = ["hmappo", "maddpg", "heuristic", "random", "oracle"];

/// The bounded oracle's name in `sweep.csv`.
const GREEDY_ORACLE: &str = "oracle-greedy";

/// One method at one scenario, over the sweep's seeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MethodAt {
    /// η, 1/s: the mean over seeds of the points' means, with its Student-t interval.
    pub efficiency: Estimate,
    /// η over the oracle's η at the same points (NaN without the oracle).
    pub oracle_share: f64,
    /// Completion ratio.
    pub completion: f64,
    /// Share of covert slices.
    pub covertness: f64,
    /// AUVs selected per slot.
    pub team: f64,
    /// What the fleet's batteries hold at the episode's end, a share of their start (NaN in a
    /// sweep written before the column).
    pub charge_left: f64,
    /// Seeds the means are over.
    pub seeds: usize,
}

/// One scenario (at one ε) of the comparison.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioAt {
    /// The config's name, with its ε when the sweep ran the scenario at several.
    pub label: String,
    /// Method name → its figures, for the methods of [`METHODS`] the sweep has.
    pub methods: BTreeMap<&'static str, MethodAt>,
}

impl ScenarioAt {
    /// `method`'s figures, if the sweep has them.
    pub fn get(&self, method: &str) -> Option<&MethodAt> {
        self.methods.get(method)
    }
}

/// Reads `sweep.csv` and compares its scenarios.
pub fn read(path: &Path) -> Result<Vec<ScenarioAt>> {
    Ok(compare(&read_sweep(path)?))
}

/// The comparison of `rows`, scenarios in the order they first appear, then by ε.
pub fn compare(rows: &[SweepRow]) -> Vec<ScenarioAt> {
    let mut keys: Vec<(&str, f64)> = Vec::new();
    for r in rows {
        if !keys.contains(&(r.scenario.as_str(), r.epsilon)) {
            keys.push((r.scenario.as_str(), r.epsilon));
        }
    }
    let several_eps = |name: &str| keys.iter().filter(|k| k.0 == name).count() > 1;
    keys.iter()
        .map(|&(name, eps)| {
            let at: Vec<&SweepRow> = rows
                .iter()
                .filter(|r| r.scenario == name && r.epsilon == eps)
                .collect();
            let greedy = !at.iter().any(|r| r.method == "oracle");
            let oracle_name = |m: &'static str| match m {
                "oracle" if greedy => GREEDY_ORACLE,
                _ => m,
            };
            let oracle = method_mean(&at, oracle_name("oracle"), "efficiency");
            let methods = METHODS
                .iter()
                .filter_map(|&m| method_at(&at, oracle_name(m), oracle).map(|v| (m, v)))
                .collect();
            let mut label = name.to_string();
            if several_eps(name) {
                label += &format!(" (ε = {eps})");
            }
            if greedy && at.iter().any(|r| r.method == GREEDY_ORACLE) {
                label += " (oracle: greedy search)";
            }
            ScenarioAt { label, methods }
        })
        .collect()
}

/// The values of `metric` of `method`'s rows, one per seed.
fn values(rows: &[&SweepRow], method: &str, metric: &str) -> Vec<f64> {
    rows.iter()
        .filter(|r| r.method == method)
        .filter_map(|r| r.values.get(metric).copied())
        .collect()
}

/// The mean over seeds of `metric` of `method` (NaN without rows).
pub(super) fn method_mean(rows: &[&SweepRow], method: &str, metric: &str) -> f64 {
    let xs = values(rows, method, metric);
    if xs.is_empty() {
        f64::NAN
    } else {
        mean_ci95_t(&xs).0
    }
}

/// `method`'s figures over `rows` (one scenario at one ε), with `oracle` the oracle's mean η.
pub(super) fn method_at(rows: &[&SweepRow], method: &str, oracle: f64) -> Option<MethodAt> {
    let eta = values(rows, method, "efficiency");
    if eta.is_empty() {
        return None;
    }
    let (mean, ci95) = mean_ci95_t(&eta);
    Some(MethodAt {
        efficiency: Estimate { mean, ci95 },
        oracle_share: mean / oracle,
        completion: method_mean(rows, method, "completion_ratio"),
        covertness: method_mean(rows, method, "covertness"),
        team: method_mean(rows, method, "selected_mean"),
        charge_left: method_mean(rows, method, "fleet_charge_left"),
        seeds: eta.len(),
    })
}

/// The comparison as a markdown table: per scenario H-MAPPO's η, every method's η as a share of
/// the oracle's, and the completion ratio, covert share and team size of H-MAPPO and the oracle.
pub fn markdown(scenarios: &[ScenarioAt]) -> String {
    let mut t = Table::new(&[
        "scenario",
        "H-MAPPO η (1/s)",
        "H-MAPPO / oracle",
        "MADDPG / oracle",
        "heuristic / oracle",
        "random / oracle",
        "oracle η (1/s)",
        "H-MAPPO completion",
        "oracle completion",
        "H-MAPPO covert share",
        "H-MAPPO team",
        "oracle team",
    ]);
    for s in scenarios {
        let share = |m: &str| cell(s.get(m), |v| format!("{:.3}", v.oracle_share));
        let of = |m: &str, f: fn(&MethodAt) -> String| cell(s.get(m), f);
        t.row(vec![
            s.label.clone(),
            of("hmappo", |v| {
                sci_pm(v.efficiency.mean, v.efficiency.ci95, 2)
            }),
            share("hmappo"),
            share("maddpg"),
            share("heuristic"),
            share("random"),
            of("oracle", |v| sci(v.efficiency.mean, 2)),
            of("hmappo", |v| format!("{:.3}", v.completion)),
            of("oracle", |v| format!("{:.3}", v.completion)),
            of("hmappo", |v| format!("{:.4}", v.covertness)),
            of("hmappo", |v| format!("{:.2}", v.team)),
            of("oracle", |v| format!("{:.2}", v.team)),
        ]);
    }
    t.markdown()
}

/// `f` of a method's figures, or "–" when the sweep does not have the method.
pub(super) fn cell(v: Option<&MethodAt>, f: impl Fn(&MethodAt) -> String) -> String {
    v.map_or_else(|| "–".to_string(), f)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(scenario: &str, eps: f64, method: &str, eta: f64) -> SweepRow {
        let values = [
            ("efficiency", eta),
            ("completion_ratio", 0.9),
            ("covertness", 1.0),
            ("selected_mean", 3.0),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        SweepRow {
            scenario: scenario.into(),
            epsilon: eps,
            method: method.into(),
            values,
        }
    }

    #[test]
    fn shares_are_of_the_oracle_at_the_same_scenario() {
        let rows = vec![
            row("a", 0.05, "hmappo", 2.0),
            row("a", 0.05, "hmappo", 4.0),
            row("a", 0.05, "oracle", 4.0),
            row("a", 0.05, "oracle", 4.0),
            row("b", 0.02, "hmappo", 1.0),
            row("b", 0.02, "oracle", 2.0),
        ];
        let c = compare(&rows);
        assert_eq!(c.len(), 2);
        assert_eq!(c[0].label, "a");
        let h = c[0].get("hmappo").unwrap();
        assert_eq!((h.efficiency.mean, h.oracle_share, h.seeds), (3.0, 0.75, 2));
        assert_eq!(c[1].get("hmappo").unwrap().oracle_share, 0.5);
        assert!(c[1].get("random").is_none());
        let md = markdown(&c);
        assert!(md.contains("| a |") && md.contains("0.750") && md.contains("–"));
    }

    #[test]
    fn a_scenario_at_several_eps_is_labelled_with_each() {
        let rows = vec![
            row("a", 0.05, "hmappo", 1.0),
            row("a", 0.1, "hmappo", 1.0),
            row("a", 0.1, "oracle-greedy", 2.0),
        ];
        let labels: Vec<String> = compare(&rows).into_iter().map(|s| s.label).collect();
        assert_eq!(
            labels,
            ["a (ε = 0.05)", "a (ε = 0.1) (oracle: greedy search)"]
        );
        assert_eq!(compare(&rows)[1].get("hmappo").unwrap().oracle_share, 0.5);
        assert!(
            compare(&rows)[0]
                .get("hmappo")
                .unwrap()
                .oracle_share
                .is_nan()
        );
    }
}
