//! The scenario of a Python environment: a config file (the built-in paper config when no file
//! is given, and the files it extends), then keyword overrides, then the scenario's own
//! validation, all through the loader `hmappo train --config … --set …` uses
//! ([`uwsim::config::ConfigDoc`]), so that a Python environment runs exactly what the command
//! line would.
//!
//! A keyword names a field by its key (`num_auvs`, `epsilon`) when exactly one scenario table
//! holds that key, or by `table__key` (`fleet__num_auvs`) always; either becomes the dotted
//! override `scenario.fleet.num_auvs`. Every problem is reported with the field's TOML path
//! (`scenario.fleet.num_auvs: …`).

use std::path::Path;

use toml::{Table, Value};
use uwsim::Scenario;
use uwsim::config::ConfigDoc;

/// Loads the scenario of `path` (the built-in paper config when `None`) with `overrides` applied
/// and validated. The error names the field and the reason.
pub fn load(path: Option<&str>, overrides: &[(String, Value)]) -> Result<Scenario, String> {
    let mut doc = ConfigDoc::load(path.map(Path::new))?;
    let defaults = default_tables()?;
    for (key, value) in overrides {
        let (table, field) = resolve(&defaults, key)?;
        doc.set(&format!("scenario.{table}.{field}"), value.clone())?;
    }
    let scenario: Scenario = doc.typed("scenario")?;
    scenario
        .validate()
        .map_err(|e| e.with_field_prefix("scenario."))?;
    Ok(scenario)
}

/// The scenario's tables and their keys, from the defaults (every field is serialized).
fn default_tables() -> Result<Table, String> {
    Table::try_from(Scenario::default()).map_err(|e| format!("the default scenario: {e}"))
}

/// The (table, field) that a keyword names.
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
            "override {key}: not a scenario field (name a field of scenario.<table>, or use table__field){}",
            suggestions(defaults, key)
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

/// "; did you mean …" with the fields whose names contain `key` (`energy_price` →
/// `energy_price_per_kj`), or nothing when none does.
fn suggestions(defaults: &Table, key: &str) -> String {
    let near: Vec<String> = defaults
        .iter()
        .filter_map(|(table, v)| Some((table, v.as_table()?)))
        .flat_map(|(table, t)| {
            t.keys()
                .filter(|field| field.contains(key))
                .map(move |field| format!("{field} (scenario.{table}.{field})"))
        })
        .collect();
    if near.is_empty() {
        String::new()
    } else {
        format!("; did you mean {}?", near.join(" or "))
    }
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
    fn a_config_that_extends_the_paper_loads_through_the_shared_loader() {
        let smoke = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/smoke.toml");
        assert_eq!(load(Some(smoke), &[]).unwrap(), Scenario::default());
    }

    #[test]
    fn bad_overrides_name_the_field() {
        let e = load(None, &o("num_auvs", Value::Integer(0))).unwrap_err();
        assert!(e.contains("scenario.fleet.num_auvs"), "{e}");
        let e = load(None, &o("num_auvs", Value::String("x".into()))).unwrap_err();
        assert!(e.contains("scenario.fleet.num_auvs"), "{e}");
        let e = load(None, &o("no_such_field", Value::Integer(1))).unwrap_err();
        assert!(
            e.contains("no_such_field") && !e.contains("did you mean"),
            "{e}"
        );
        // A field named without its unit is found by the part it names.
        let e = load(None, &o("energy_price", Value::Float(0.45))).unwrap_err();
        assert!(
            e.contains("did you mean energy_price_per_kj (scenario.reward.energy_price_per_kj)?"),
            "{e}"
        );
        let e = load(Some("/no/such/file.toml"), &[]).unwrap_err();
        assert!(e.contains("/no/such/file.toml"), "{e}");
    }
}
