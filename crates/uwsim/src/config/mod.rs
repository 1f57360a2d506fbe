//! Config files as documents, before they become typed settings: the one loader that the
//! command line and the Python binding share.
//!
//! A config file is TOML with the tables `[scenario.*]` and `[train.*]`. It may start with
//! `extends = "FILE"` (a path relative to the file's own folder): it then holds only what differs
//! from that file, whose tables it overrides key by key (`configs/smoke.toml` extends
//! `configs/paper.toml`, the one full configuration). Overlays ([`ConfigDoc::overlay`],
//! `--overlay FILE`) then apply the fields another file sets itself, and overrides (`--set
//! KEY=VALUE` on the command line, keyword arguments in Python) single fields by their dotted
//! TOML path, `scenario.covert.epsilon`. Typing and validation come last, by the caller's types:
//! [`ConfigDoc::typed`] names the TOML path of a value of the wrong type or an unknown key, and
//! the override that put it there.

pub mod validate;

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use toml::{Table, Value};

/// The paper's configuration, built in (`configs/paper.toml`): what a missing config means.
pub const PAPER_TOML: &str = include_str!("../../../../configs/paper.toml");

/// The tables a config file may hold at its top level, besides `extends`.
pub const TOP_LEVEL: [&str; 2] = ["scenario", "train"];

/// The key that names the file a config overrides.
const EXTENDS: &str = "extends";

/// Files one config may extend in a chain (a longer chain is taken for a cycle).
const MAX_CHAIN: usize = 8;

/// A config document: its tables, where it came from, and the overrides applied to it.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigDoc {
    table: Table,
    origin: String,
    overrides: Vec<String>,
}

impl ConfigDoc {
    /// Loads the file `path` with the files it extends, or the built-in paper config for `None`.
    /// The error names the file and the reason.
    pub fn load(path: Option<&Path>) -> Result<Self, String> {
        match path {
            None => Self::from_text(PAPER_TOML, "built-in paper config", None),
            Some(p) => {
                let table = load_chain(p, 0)?;
                Ok(Self {
                    table,
                    origin: p.display().to_string(),
                    overrides: Vec::new(),
                })
            }
        }
    }

    /// Parses `text` (named `origin` in messages); an `extends` in it is resolved against
    /// `folder`, or refused when there is none (text that is not a file).
    pub fn from_text(text: &str, origin: &str, folder: Option<&Path>) -> Result<Self, String> {
        let table = with_base(text, origin, folder, 0)?;
        Ok(Self {
            table,
            origin: origin.to_owned(),
            overrides: Vec::new(),
        })
    }

    /// Where the document came from, for messages.
    pub fn origin(&self) -> &str {
        &self.origin
    }

    /// Whether any override was applied.
    pub fn has_overrides(&self) -> bool {
        !self.overrides.is_empty()
    }

    /// How many overrides were applied.
    pub fn overrides(&self) -> usize {
        self.overrides.len()
    }

    /// The document's tables.
    pub fn table(&self) -> &Table {
        &self.table
    }

    /// Sets the field at the dotted TOML path `key` (`scenario.covert.epsilon`) to `value`,
    /// creating the tables on the way. The path must lie inside one of [`TOP_LEVEL`]'s tables and
    /// name a field, not a whole table; whether the field exists and takes the value is checked
    /// by [`typed`](Self::typed).
    pub fn set(&mut self, key: &str, value: Value) -> Result<(), String> {
        let parts: Vec<&str> = key.split('.').collect();
        if parts.iter().any(|p| p.is_empty()) {
            return Err(format!("override {key}: not a dotted TOML path"));
        }
        if !TOP_LEVEL.contains(&parts[0]) || parts.len() < 2 {
            return Err(format!(
                "override {key}: not a field of {} (write table.field, e.g. scenario.covert.epsilon)",
                TOP_LEVEL.join(" or ")
            ));
        }
        let (leaf, tables) = parts.split_last().expect("two parts at least");
        let mut at = &mut self.table;
        for (depth, name) in tables.iter().enumerate() {
            let entry = at
                .entry(name.to_string())
                .or_insert_with(|| Value::Table(Table::new()));
            at = entry.as_table_mut().ok_or_else(|| {
                format!(
                    "override {key}: {} is a value, not a table",
                    parts[..=depth].join(".")
                )
            })?;
        }
        if at.get(*leaf).is_some_and(Value::is_table) {
            return Err(format!("override {key}: is a table; set one of its fields"));
        }
        at.insert(leaf.to_string(), value);
        self.overrides.push(key.to_owned());
        Ok(())
    }

    /// Applies the fields that the file `path` sets itself, not those of the files it extends,
    /// as overrides ([`set`](Self::set) for each): a learner's recipe such as
    /// `configs/paper-scratch.toml` on another scenario's file. The error names the file.
    pub fn overlay(&mut self, path: &Path) -> Result<(), String> {
        let origin = path.display();
        let at = |e: String| format!("--overlay {origin}: {e}");
        let text =
            std::fs::read_to_string(path).map_err(|e| at(format!("cannot read config: {e}")))?;
        let mut table = parse_table(&text).map_err(at)?;
        take_extends(&mut table).map_err(at)?;
        let mut fields = Vec::new();
        leaves(&table, "", &mut fields);
        for (key, value) in fields {
            self.set(&key, value).map_err(at)?;
        }
        Ok(())
    }

    /// Applies `KEY=VALUE` ([`parse_assignment`]).
    pub fn set_assignment(&mut self, assignment: &str) -> Result<(), String> {
        let (key, value) = parse_assignment(assignment)?;
        self.set(&key, value)
    }

    /// The table at the dotted path `at` (empty for the whole document) as `T`. A value of the
    /// wrong type or an unknown key is reported with its TOML path, after the override that set
    /// it when one did, else after the document's origin.
    pub fn typed<T: DeserializeOwned>(&self, at: &str) -> Result<T, String> {
        let mut value = Value::Table(self.table.clone());
        for name in at.split('.').filter(|n| !n.is_empty()) {
            value = match value {
                Value::Table(mut t) => t.remove(name).unwrap_or(Value::Table(Table::new())),
                _ => return Err(format!("{}: {at}: must be a table", self.origin)),
            };
        }
        serde_path_to_error::deserialize(value).map_err(|e| {
            let inner = e.path().to_string();
            let path = match (at, inner.as_str()) {
                (_, "" | ".") => at.to_owned(),
                ("", p) => p.to_owned(),
                (a, p) => format!("{a}.{p}"),
            };
            let reason = one_line(&e.inner().to_string());
            match self.override_at(&path, &reason) {
                Some(key) if key == path => format!("override {key}: {reason}"),
                Some(key) => format!("override {key}: {path}: {reason}"),
                None if path.is_empty() => format!("{}: {reason}", self.origin),
                None => format!("{}: {path}: {reason}", self.origin),
            }
        })
    }

    /// The override whose key is `path`, or that added an unknown field to the table `path`.
    fn override_at(&self, path: &str, reason: &str) -> Option<&str> {
        self.overrides.iter().rev().map(String::as_str).find(|k| {
            *k == path
                || k.strip_prefix(path)
                    .and_then(|rest| rest.strip_prefix('.'))
                    .is_some_and(|leaf| {
                        let first = leaf.split('.').next().unwrap_or(leaf);
                        reason.contains(&format!("`{first}`"))
                    })
        })
    }
}

/// Splits `KEY=VALUE` and reads VALUE as a TOML value (`0.02`, `true`, `[64, 64]`,
/// `"heuristic"`); a VALUE that is not TOML is taken as a bare string (`heuristic`).
pub fn parse_assignment(assignment: &str) -> Result<(String, Value), String> {
    let Some((key, raw)) = assignment.split_once('=') else {
        return Err(format!("--set {assignment}: expected KEY=VALUE"));
    };
    let (key, raw) = (key.trim(), raw.trim());
    if key.is_empty() || raw.is_empty() {
        return Err(format!("--set {assignment}: expected KEY=VALUE"));
    }
    let value = format!("v = {raw}")
        .parse::<Table>()
        .ok()
        .and_then(|mut t| t.remove("v"))
        .unwrap_or_else(|| Value::String(raw.to_owned()));
    Ok((key.to_owned(), value))
}

/// Reads `path` and the chain of files it extends (`depth` files deep already), merged.
fn load_chain(path: &Path, depth: usize) -> Result<Table, String> {
    if depth > MAX_CHAIN {
        return Err(format!(
            "{}: {EXTENDS}: more than {MAX_CHAIN} files in the chain (a cycle?)",
            path.display()
        ));
    }
    let origin = path.display().to_string();
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("{origin}: cannot read config: {e}"))?;
    let folder = path.parent().unwrap_or(Path::new("."));
    with_base(&text, &origin, Some(folder), depth)
}

/// Parses `text` (named `origin`, `depth` files deep in a chain) and merges it over the file it
/// extends, looked up in `folder`; text that is not a file (no `folder`) cannot extend one.
fn with_base(
    text: &str,
    origin: &str,
    folder: Option<&Path>,
    depth: usize,
) -> Result<Table, String> {
    let mut table = parse_table(text).map_err(|e| format!("{origin}: {e}"))?;
    let Some(parent) = take_extends(&mut table).map_err(|e| format!("{origin}: {e}"))? else {
        return Ok(table);
    };
    let Some(folder) = folder else {
        return Err(format!(
            "{origin}: {EXTENDS}: only a config file can extend another"
        ));
    };
    let mut base = load_chain(&folder.join(parent), depth + 1)?;
    merge(&mut base, table);
    Ok(base)
}

/// Parses TOML text into a table with only known top-level tables.
fn parse_table(text: &str) -> Result<Table, String> {
    if text.trim().is_empty() {
        return Err("the config is empty".to_owned());
    }
    let table: Table = text
        .parse()
        .map_err(|e: toml::de::Error| one_line(&e.to_string()))?;
    if let Some(other) = table
        .keys()
        .find(|k| !TOP_LEVEL.contains(&k.as_str()) && k.as_str() != EXTENDS)
    {
        return Err(format!(
            "{other}: unknown key (expected {EXTENDS} or the tables {})",
            TOP_LEVEL.join(" and ")
        ));
    }
    Ok(table)
}

/// Removes `extends` from `table` and returns the path it names.
fn take_extends(table: &mut Table) -> Result<Option<PathBuf>, String> {
    match table.remove(EXTENDS) {
        None => Ok(None),
        Some(Value::String(s)) if !s.trim().is_empty() => Ok(Some(PathBuf::from(s))),
        Some(_) => Err(format!("{EXTENDS}: must be the path of a config file")),
    }
}

/// Every field of `table` below `prefix` as (dotted path, value), tables walked into.
fn leaves(table: &Table, prefix: &str, out: &mut Vec<(String, Value)>) {
    for (name, value) in table {
        let key = if prefix.is_empty() {
            name.clone()
        } else {
            format!("{prefix}.{name}")
        };
        match value {
            Value::Table(t) => leaves(t, &key, out),
            v => out.push((key, v.clone())),
        }
    }
}

/// Writes `over` into `base`, table by table: a key of `over` replaces `base`'s, except that two
/// tables merge.
fn merge(base: &mut Table, over: Table) {
    for (key, value) in over {
        match (base.get_mut(&key), value) {
            (Some(Value::Table(b)), Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(key, v);
            }
        }
    }
}

/// Folds a multi-line parser message (with its source excerpt) into one line.
pub fn one_line(s: &str) -> String {
    s.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.chars().all(|c| c == '|' || c == '^' || c == ' '))
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scenario;

    fn doc(text: &str) -> ConfigDoc {
        ConfigDoc::from_text(text, "t", None).unwrap()
    }

    #[test]
    fn assignments_read_toml_values_and_bare_strings() {
        let (k, v) = parse_assignment("scenario.covert.epsilon=0.02").unwrap();
        assert_eq!(
            (k.as_str(), v),
            ("scenario.covert.epsilon", Value::Float(0.02))
        );
        assert_eq!(
            parse_assignment("a.b=[1, 2]")
                .unwrap()
                .1
                .as_array()
                .unwrap()
                .len(),
            2
        );
        assert_eq!(
            parse_assignment("train.low_prior=none").unwrap().1,
            Value::String("none".into())
        );
        assert!(
            parse_assignment("no_equals")
                .unwrap_err()
                .contains("KEY=VALUE")
        );
        assert!(parse_assignment("k=").is_err());
    }

    #[test]
    fn a_set_field_reaches_the_typed_settings() {
        let mut d = doc("[scenario.fleet]\nnum_auvs = 5\n");
        d.set_assignment("scenario.covert.epsilon=0.02").unwrap();
        d.set_assignment("scenario.fleet.num_auvs=7").unwrap();
        let s: Scenario = d.typed("scenario").unwrap();
        assert_eq!((s.covert.epsilon, s.fleet.num_auvs), (0.02, 7));
        // An integer for a float field.
        d.set_assignment("scenario.covert.epsilon=1").unwrap();
        assert_eq!(d.typed::<Scenario>("scenario").unwrap().covert.epsilon, 1.0);
    }

    #[test]
    fn a_bad_override_is_named_with_its_key() {
        let mut d = doc("[scenario.fleet]\nnum_auvs = 5\n");
        d.set_assignment("scenario.covert.epsilonn=1").unwrap();
        let e = d.typed::<Scenario>("scenario").unwrap_err();
        assert!(e.contains("override scenario.covert.epsilonn"), "{e}");
        let mut d = doc("[scenario.fleet]\nnum_auvs = 5\n");
        d.set_assignment("scenario.fleet.num_auvs=-1").unwrap();
        let e = d.typed::<Scenario>("scenario").unwrap_err();
        assert!(e.contains("override scenario.fleet.num_auvs"), "{e}");
        for bad in ["bogus.x=1", "scenario=1", "scenario..x=1"] {
            assert!(doc("[train]\n").set_assignment(bad).is_err(), "{bad}");
        }
        let e = doc("[scenario.fleet]\nnum_auvs = 5\n")
            .set_assignment("scenario.fleet.num_auvs.x=1")
            .unwrap_err();
        assert!(e.contains("scenario.fleet.num_auvs is a value"), "{e}");
        let e = doc("[scenario.fleet]\nnum_auvs = 5\n")
            .set_assignment("scenario.fleet=1")
            .unwrap_err();
        assert!(e.contains("is a table"), "{e}");
        // A whole table set to a value where the file has none: refused when typed.
        let mut d = doc("[train]\n");
        d.set_assignment("scenario.fleet=1").unwrap();
        let e = d.typed::<Scenario>("scenario").unwrap_err();
        assert!(e.contains("override scenario.fleet"), "{e}");
    }

    #[test]
    fn a_file_error_names_the_file_not_an_override() {
        let d = doc("[scenario.fleet]\nnum_auvs = \"five\"\n");
        let e = d.typed::<Scenario>("scenario").unwrap_err();
        assert!(e.starts_with("t: scenario.fleet.num_auvs"), "{e}");
    }

    #[test]
    fn an_overlay_sets_only_the_fields_of_its_own_file() {
        let dir = std::env::temp_dir().join(format!("uwsim-overlay-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("base.toml"), "[scenario.fleet]\nnum_auvs = 4\n").unwrap();
        std::fs::write(
            dir.join("recipe.toml"),
            "extends = \"base.toml\"\n[scenario.covert]\nepsilon = 0.02\n[train.low]\nentropy_coef = 0.001\n",
        )
        .unwrap();
        let mut doc = ConfigDoc::load(None).unwrap();
        doc.overlay(&dir.join("recipe.toml")).unwrap();
        let t = doc.table();
        let get = |a: &str, b: &str, c: &str| t[a][b][c].clone();
        assert_eq!(get("scenario", "covert", "epsilon"), Value::Float(0.02));
        assert_eq!(get("train", "low", "entropy_coef"), Value::Float(0.001));
        // The file it extends is not applied: the paper's five AUVs stay.
        assert_eq!(get("scenario", "fleet", "num_auvs"), Value::Integer(5));
        assert_eq!(doc.overrides(), 2);
        let e = doc.overlay(&dir.join("missing.toml")).unwrap_err();
        assert!(
            e.starts_with("--overlay ") && e.contains("missing.toml"),
            "{e}"
        );
        std::fs::write(dir.join("bad.toml"), "[other]\nx = 1\n").unwrap();
        let e = doc.overlay(&dir.join("bad.toml")).unwrap_err();
        assert!(e.contains("bad.toml") && e.contains("other"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn extends_merges_table_by_table_and_refuses_cycles() {
        let dir = std::env::temp_dir().join(format!("uwsim-config-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            dir.join("base.toml"),
            "[scenario.fleet]\nnum_auvs = 3\nv_max_mps = 2.0\n",
        )
        .unwrap();
        std::fs::write(
            dir.join("child.toml"),
            "extends = \"base.toml\"\n[scenario.fleet]\nnum_auvs = 4\n",
        )
        .unwrap();
        std::fs::write(dir.join("loop.toml"), "extends = \"loop.toml\"\n").unwrap();
        let d = ConfigDoc::load(Some(&dir.join("child.toml"))).unwrap();
        let fleet = &d.table()["scenario"]["fleet"];
        assert_eq!(fleet["num_auvs"].as_integer(), Some(4));
        assert_eq!(fleet["v_max_mps"].as_float(), Some(2.0));
        let e = ConfigDoc::load(Some(&dir.join("loop.toml"))).unwrap_err();
        assert!(e.contains("cycle"), "{e}");
        let e = ConfigDoc::from_text("extends = \"base.toml\"\n", "t", None).unwrap_err();
        assert!(e.contains("only a config file"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn unknown_top_level_keys_and_empty_text_are_refused() {
        assert!(
            ConfigDoc::from_text("[bogus]\n", "t", None)
                .unwrap_err()
                .contains("bogus")
        );
        assert!(
            ConfigDoc::from_text("  \n", "t", None)
                .unwrap_err()
                .contains("empty")
        );
    }

    #[test]
    fn the_built_in_config_is_the_default_scenario() {
        let d = ConfigDoc::load(None).unwrap();
        assert_eq!(
            d.typed::<Scenario>("scenario").unwrap(),
            Scenario::default()
        );
    }
}
