//! The scenario of a Python environment: a config file's `[scenario]` tables (the built-in paper
//! config when no file is given), then keyword overrides, then the scenario's own validation, so
//! that a Python environment runs exactly what `hmappo train --config` would.
//!
//! An override names a field by its key (`num_auvs`, `epsilon`) when exactly one scenario table
//! holds that key, or by `table__key` (`fleet__num_auvs`) always. Every problem is reported with
//! the field's TOML path (`scenario.fleet.num_auvs: …`).

use serde::de::DeserializeOwned;
use toml::{Table, Value};
use uwsim::Scenario;

/// The paper's configuration, built in (`configs/paper.toml`).
pub const PAPER_TOML: &str = include_str!("../../../configs/paper.toml");

/// Tables a config file may hold: the scenario (read here) and the learners' settings (ignored).
const TOP_LEVEL: [&str; 2] = ["scenario", "train"];

/// Loads the scenario of `path` (the built-in paper config when `None`) with `overrides` applied
/// and validated. The error names the field and the reason.
pub fn load(path: Option<&str>, overrides: &[(String, Value)]) -> Result<Scenario, String> {
    let (text, origin) = match path {
        None => (PAPER_TOML.to_owned(), "built-in paper config".to_owned()),
        Some(p) => (
            std::fs::read_to_string(p).map_err(|e| format!("config {p}: cannot read: {e}"))?,
            p.to_owned(),
        ),
    };
    let mut scenario_table = scenario_table(&text).map_err(|e| format!("{origin}: {e}"))?;
    for (key, value) in overrides {
        apply_override(&mut scenario_table, key, value.clone())?;
    }
    let scenario: Scenario = typed(scenario_table).map_err(|e| format!("{origin}: {e}"))?;
    scenario
        .validate()
        .map_err(|e| e.with_field_prefix("scenario."))?;
    Ok(scenario)
}

/// The `[scenario]` table of a config text (empty when the file has none).
fn scenario_table(text: &str) -> Result<Table, String> {
    let mut top: Table = text
        .parse()
        .map_err(|e: toml::de::Error| one_line(&e.to_string()))?;
    if let Some(other) = top.keys().find(|k| !TOP_LEVEL.contains(&k.as_str())) {
        return Err(format!(
            "{other}: unknown table (expected scenario or train)"
        ));
    }
    match top.remove("scenario") {
        None => Ok(Table::new()),
        Some(Value::Table(t)) => Ok(t),
        Some(_) => Err("scenario: must be a table".to_owned()),
    }
}

/// The scenario's tables and their keys, from the defaults (every field is serialized).
fn default_tables() -> Result<Table, String> {
    Table::try_from(Scenario::default()).map_err(|e| format!("the default scenario: {e}"))
}

/// Sets the field that `key` names in `scenario` to `value`.
fn apply_override(scenario: &mut Table, key: &str, value: Value) -> Result<(), String> {
    let defaults = default_tables()?;
    let (table, field) = resolve(&defaults, key)?;
    let value = match (&defaults[&table][&field], value) {
        // A Python int given for a float field, such as `epsilon=1`.
        (Value::Float(_), Value::Integer(i)) => Value::Float(i as f64),
        (_, v) => v,
    };
    let entry = scenario
        .entry(table.clone())
        .or_insert_with(|| Value::Table(Table::new()));
    match entry {
        Value::Table(t) => {
            t.insert(field, value);
            Ok(())
        }
        _ => Err(format!("scenario.{table}: must be a table")),
    }
}

/// The (table, field) that an override key names.
fn resolve(defaults: &Table, key: &str) -> Result<(String, String), String> {
    if let Some((table, field)) = key.split_once("__") {
        let known = defaults
            .get(table)
            .and_then(Value::as_table)
            .is_some_and(|t| t.contains_key(field));
        return if known {
            Ok((table.to_owned(), field.to_owned()))
        } else {
            Err(format!(
                "override {key}: scenario.{table}.{field} is not a scenario field"
            ))
        };
    }
    let holders: Vec<&String> = defaults
        .iter()
        .filter(|(_, v)| v.as_table().is_some_and(|t| t.contains_key(key)))
        .map(|(name, _)| name)
        .collect();
    match holders.as_slice() {
        [one] => Ok(((*one).clone(), key.to_owned())),
        [] => Err(format!(
            "override {key}: not a scenario field (name a field of scenario.<table>, or use table__field)"
        )),
        many => Err(format!(
            "override {key}: ambiguous, held by {}; write table__{key}",
            many.iter()
                .map(|t| format!("scenario.{t}"))
                .collect::<Vec<_>>()
                .join(" and ")
        )),
    }
}

/// Deserializes a table into `T`, a value of the wrong type reported with its TOML path.
fn typed<T: DeserializeOwned>(table: Table) -> Result<T, String> {
    serde_path_to_error::deserialize(Value::Table(table)).map_err(|e| {
        let reason = one_line(&e.inner().to_string());
        match e.path().to_string().as_str() {
            "" | "." => format!("scenario: {reason}"),
            path => format!("scenario.{path}: {reason}"),
        }
    })
}

/// Folds a multi-line parser message into one line.
fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn o(k: &str, v: Value) -> Vec<(String, Value)> {
        vec![(k.to_owned(), v)]
    }

    #[test]
    fn the_built_in_config_is_the_papers() {
        let s = load(None, &[]).unwrap();
        assert_eq!(s.fleet.num_auvs, 5);
        assert_eq!(s.covert.epsilon, 0.05);
    }

    #[test]
    fn overrides_by_key_and_by_table() {
        let s = load(None, &o("num_auvs", Value::Integer(10))).unwrap();
        assert_eq!(s.fleet.num_auvs, 10);
        let s = load(None, &o("fleet__v_max_mps", Value::Integer(4))).unwrap();
        assert_eq!(s.fleet.v_max_mps, 4.0);
        let e = load(None, &o("covert__epsilon", Value::Integer(1))).unwrap_err();
        assert!(e.contains("scenario.covert.epsilon"), "{e}");
    }

    #[test]
    fn bad_overrides_name_the_field() {
        let e = load(None, &o("num_auvs", Value::Integer(0))).unwrap_err();
        assert!(e.contains("scenario.fleet.num_auvs"), "{e}");
        let e = load(None, &o("num_auvs", Value::String("x".into()))).unwrap_err();
        assert!(e.contains("scenario.fleet.num_auvs"), "{e}");
        let e = load(None, &o("no_such_field", Value::Integer(1))).unwrap_err();
        assert!(e.contains("no_such_field"), "{e}");
        let e = load(Some("/no/such/file.toml"), &[]).unwrap_err();
        assert!(e.contains("/no/such/file.toml"), "{e}");
    }
}
