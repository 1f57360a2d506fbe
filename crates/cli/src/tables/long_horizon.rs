//! The comparison on long-horizon scenarios (batteries that cover part of the episode's tasks):
//! per scenario, each learner and rule's η, its share of the strongest rule's and of the myopic
//! oracle's, completion, covert share, team size and the fleet's charge left at the episode's
//! end, each the mean over the sweep's seeds. The strongest rule is the best of the rationing
//! rule, the heuristic and the fixed team sizes (`team-K`) on that scenario.

use std::path::Path;

use anyhow::Result;

use super::comparison::{MethodAt, cell, method_at, method_mean};
use super::documents::{SweepRow, read_sweep};
use super::table::{Table, fixed_pm};

/// The methods of the table, in its order (`team-K` and the oracle are placed among them by
/// [`compare`]), each with the name the table gives it.
const ORDER: [(&str, &str); 6] = [
    ("hmappo", "H-MAPPO"),
    ("maddpg", "MADDPG"),
    ("rationed", "rationing rule"),
    ("heuristic", "heuristic"),
    ("lookahead", "lookahead (sampled futures)"),
    ("oracle-lookahead", "lookahead oracle (sees the future)"),
];

/// The rules among which the strongest is sought: these and every `team-K`.
const RULES: [&str; 2] = ["rationed", "heuristic"];

/// One method on one scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// The method's name in `sweep.csv` (`hmappo`, `team-2`, `oracle-greedy`, …).
    pub method: String,
    /// The name the table gives it.
    pub label: String,
    /// Its figures over seeds; `oracle_share` is of the myopic oracle.
    pub at: MethodAt,
}

/// One long-horizon scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct LongAt {
    /// The config's name.
    pub scenario: String,
    /// Its methods, in the table's order.
    pub entries: Vec<Entry>,
    /// The strongest rule's `sweep.csv` name and mean η, 1/s.
    pub best_rule: (String, f64),
}

impl LongAt {
    /// The entry of `method` (its `sweep.csv` name), if the sweep has it.
    pub fn get(&self, method: &str) -> Option<&Entry> {
        self.entries.iter().find(|e| e.method == method)
    }

    /// The myopic oracle's entry: the exhaustive one, else the greedy search.
    pub fn oracle(&self) -> Option<&Entry> {
        self.get("oracle").or_else(|| self.get("oracle-greedy"))
    }

    /// `method`'s η over the strongest rule's.
    pub fn rule_share(&self, method: &str) -> Option<f64> {
        self.get(method)
            .map(|e| e.at.efficiency.mean / self.best_rule.1)
    }
}

/// Reads `sweep.csv` and compares its scenarios.
pub fn read(path: &Path) -> Result<Vec<LongAt>> {
    Ok(compare(&read_sweep(path)?))
}

/// The scenarios of `rows` (one ε each), by fleet size ([`by_fleet_size`]).
pub fn compare(rows: &[SweepRow]) -> Vec<LongAt> {
    by_fleet_size(rows.iter().map(|r| r.scenario.as_str()))
        .into_iter()
        .map(|n| scenario(rows, n))
        .collect()
}

/// The distinct scenario names of `names`, by fleet size: the number after the name's leading
/// `n` (`n4-…` before `n10-…`, a name without one last), then by name.
pub fn by_fleet_size<'a>(names: impl IntoIterator<Item = &'a str>) -> Vec<&'a str> {
    let mut out: Vec<&str> = Vec::new();
    for n in names {
        if !out.contains(&n) {
            out.push(n);
        }
    }
    out.sort_by_key(|n| (fleet_size(n), n.to_string()));
    out
}

/// The number after a scenario name's leading `n` (`usize::MAX` without one).
fn fleet_size(name: &str) -> usize {
    let digits: String = name
        .strip_prefix('n')
        .unwrap_or("")
        .chars()
        .take_while(char::is_ascii_digit)
        .collect();
    digits.parse().unwrap_or(usize::MAX)
}

/// The `team-K` methods of `rows`, by K.
fn fixed_teams(rows: &[&SweepRow]) -> Vec<String> {
    let mut teams: Vec<(usize, String)> = Vec::new();
    for r in rows {
        if let Some(k) = r.method.strip_prefix("team-").and_then(|k| k.parse().ok())
            && !teams.iter().any(|t| t.0 == k)
        {
            teams.push((k, r.method.clone()));
        }
    }
    teams.sort();
    teams.into_iter().map(|t| t.1).collect()
}

/// One scenario's entries: the learners, the rules, the best fixed team, the myopic oracle,
/// the planners and random delegation.
fn scenario(all: &[SweepRow], name: &str) -> LongAt {
    let rows: Vec<&SweepRow> = all.iter().filter(|r| r.scenario == name).collect();
    let oracle_name = if rows.iter().any(|r| r.method == "oracle") {
        "oracle"
    } else {
        "oracle-greedy"
    };
    let oracle = method_mean(&rows, oracle_name, "efficiency");
    let teams = fixed_teams(&rows);
    let best_team = teams.iter().max_by(|a, b| {
        method_mean(&rows, a, "efficiency").total_cmp(&method_mean(&rows, b, "efficiency"))
    });
    let best_rule = RULES
        .iter()
        .map(|r| r.to_string())
        .chain(teams.iter().cloned())
        .map(|m| {
            let eta = method_mean(&rows, &m, "efficiency");
            (m, eta)
        })
        .filter(|(_, eta)| eta.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or_else(|| (String::new(), f64::NAN));
    let oracle_label = match oracle_name {
        "oracle" => "myopic oracle".to_string(),
        _ => "myopic oracle (greedy search)".to_string(),
    };
    let mut listed: Vec<(String, String)> = ORDER[..4]
        .iter()
        .map(|(m, l)| (m.to_string(), l.to_string()))
        .collect();
    if let Some(t) = best_team {
        listed.push((t.clone(), format!("best fixed team ({t})")));
    }
    listed.push((oracle_name.to_string(), oracle_label));
    listed.extend(
        ORDER[4..]
            .iter()
            .map(|(m, l)| (m.to_string(), l.to_string())),
    );
    listed.push(("random".into(), "random delegation".into()));
    let entries = listed
        .into_iter()
        .filter_map(|(method, label)| {
            method_at(&rows, &method, oracle).map(|at| Entry { method, label, at })
        })
        .collect();
    LongAt {
        scenario: name.to_string(),
        entries,
        best_rule,
    }
}

/// Adds the learner of another sweep of the same scenarios (`rows`, its `hmappo` rows) to each
/// scenario of `compared`, after the first entry, as `method` labelled `label`; its shares are
/// of the strongest rule and the myopic oracle of `compared`.
pub fn add_learner(compared: &mut [LongAt], rows: &[SweepRow], method: &str, label: &str) {
    for s in compared.iter_mut() {
        let at_scenario: Vec<&SweepRow> =
            rows.iter().filter(|r| r.scenario == s.scenario).collect();
        let oracle = s.oracle().map_or(f64::NAN, |o| o.at.efficiency.mean);
        if let Some(at) = method_at(&at_scenario, "hmappo", oracle) {
            let entry = Entry {
                method: method.to_string(),
                label: label.to_string(),
                at,
            };
            s.entries.insert(1.min(s.entries.len()), entry);
        }
    }
}

/// The comparison as one markdown table, a row per scenario and method.
pub fn markdown(scenarios: &[LongAt]) -> String {
    let mut t = Table::new(&[
        "scenario",
        "method",
        "η (1e-3 /s)",
        "× strongest rule",
        "× myopic oracle",
        "completion",
        "covert share",
        "team",
        "charge left",
    ]);
    for s in scenarios {
        for e in &s.entries {
            let v = Some(&e.at);
            t.row(vec![
                s.scenario.clone(),
                e.label.clone(),
                eta_cell(&e.at),
                s.rule_share(&e.method)
                    .map_or_else(|| "–".into(), |x| format!("{x:.3}")),
                cell(v, |v| format!("{:.3}", v.oracle_share)),
                cell(v, |v| format!("{:.3}", v.completion)),
                cell(v, |v| format!("{:.4}", v.covertness)),
                cell(v, |v| format!("{:.2}", v.team)),
                cell(v, |v| format!("{:.3}", v.charge_left)),
            ]);
        }
    }
    t.markdown()
}

/// η in 1e-3 /s with its interval over seeds; a rule plays the same episodes the same way at
/// every seed, so its figure has no interval over seeds and shows none.
fn eta_cell(at: &MethodAt) -> String {
    let (mean, ci) = (at.efficiency.mean * 1e3, at.efficiency.ci95 * 1e3);
    if ci >= 5e-4 {
        fixed_pm(mean, ci, 3)
    } else {
        format!("{mean:.3}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(scenario: &str, method: &str, seed: f64, eta: f64) -> SweepRow {
        let values = [
            ("efficiency", eta),
            ("completion_ratio", 0.9),
            ("covertness", 1.0),
            ("selected_mean", 2.0),
            ("fleet_charge_left", 0.1 * seed),
        ]
        .into_iter()
        .map(|(k, v)| (k.to_string(), v))
        .collect();
        SweepRow {
            scenario: scenario.into(),
            epsilon: 0.05,
            method: method.into(),
            values,
        }
    }

    #[test]
    fn the_strongest_rule_is_the_best_of_the_rules_and_fixed_teams() {
        let rows = vec![
            row("a", "hmappo", 1.0, 1.2),
            row("a", "hmappo", 2.0, 1.4),
            row("a", "rationed", 1.0, 1.1),
            row("a", "heuristic", 1.0, 0.9),
            row("a", "team-1", 1.0, 1.0),
            row("a", "team-2", 1.0, 1.25),
            row("a", "oracle", 1.0, 0.65),
            row("a", "random", 1.0, 0.5),
            row("n10-b", "hmappo", 1.0, 2.0),
            row("n10-b", "heuristic", 1.0, 2.0),
            row("n10-b", "oracle-greedy", 1.0, 1.0),
        ];
        let mut rows = rows;
        for r in rows.iter_mut().take(8) {
            r.scenario = "n4-a".into();
        }
        rows.rotate_left(8);
        let c = compare(&rows);
        assert_eq!(c[0].scenario, "n4-a", "by fleet size, not as they come");
        assert_eq!(c.len(), 2);
        let a = &c[0];
        assert_eq!(a.best_rule, ("team-2".to_string(), 1.25));
        assert!((a.rule_share("hmappo").unwrap() - 1.3 / 1.25).abs() < 1e-12);
        let h = &a.get("hmappo").unwrap().at;
        assert!((h.oracle_share - 2.0).abs() < 1e-12 && (h.charge_left - 0.15).abs() < 1e-12);
        let labels: Vec<&str> = a.entries.iter().map(|e| e.label.as_str()).collect();
        assert_eq!(
            labels,
            [
                "H-MAPPO",
                "rationing rule",
                "heuristic",
                "best fixed team (team-2)",
                "myopic oracle",
                "random delegation"
            ]
        );
        assert_eq!(
            c[1].oracle().unwrap().label,
            "myopic oracle (greedy search)"
        );
        let md = markdown(&c);
        assert!(md.contains("| n4-a | H-MAPPO | ") && md.contains(" | 1.040 | 2.000 | "));
        assert!(md.contains("| n10-b | myopic oracle (greedy search) | "));
        assert!(md.contains("| n4-a | rationing rule | 1100.000 | "), "{md}");
        let mut c = c;
        let other = [
            row("n4-a", "hmappo", 1.0, 1.375),
            row("n4-a", "rationed", 1.0, 9.0),
        ];
        add_learner(&mut c, &other, "hmappo-other", "H-MAPPO, other");
        assert_eq!(c[0].entries[1].label, "H-MAPPO, other");
        assert_eq!(
            c[0].rule_share("hmappo-other"),
            Some(1.1),
            "of this sweep's rule"
        );
        assert!(
            c[1].get("hmappo-other").is_none(),
            "a scenario the other sweep lacks"
        );
    }
}
