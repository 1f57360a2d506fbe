//! Settings: the TOML config file (with the files it extends, see [`uwsim::config`]) and the
//! `--set KEY=VALUE` overrides, parsed strictly and validated, every error naming its field.

use std::path::Path;

use anyhow::{Context, Result};
use hrl::config::TrainConfig;
use serde::{Deserialize, Serialize};
use uwsim::Scenario;
use uwsim::config::ConfigDoc;

use crate::args::Overrides;
pub use uwsim::config::PAPER_TOML;

/// An error in what the user gave us (a flag or a config); the binary exits with code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct InputError(pub String);

/// Everything a config file holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Settings {
    /// The simulated world.
    #[serde(default)]
    pub scenario: Scenario,
    /// The learners' settings.
    #[serde(default)]
    pub train: TrainConfig,
}

/// The TOML path of ε, which `--epsilon` sets.
pub const EPSILON: &str = "scenario.covert.epsilon";

/// A config file with its `--set` overrides and the command's own flags that set a field of it
/// (`--epsilon`, `hmappo link`'s `--freq-khz`, …), before typing. Every such flag goes through
/// [`ConfigDoc::set`] and the one validation of [`Settings::validate`], so that a value is
/// checked in one place whichever way it came, and an error names the flag that set it.
#[derive(Debug, Clone)]
pub struct SettingsDoc {
    doc: ConfigDoc,
    flags: Vec<String>,
}

impl SettingsDoc {
    /// Loads `path` (the built-in paper config when `None`), then applies the `--overlay` files
    /// and the `--set KEY=VALUE` overrides of `overrides`, each in order.
    pub fn load(path: Option<&Path>, overrides: &Overrides) -> Result<Self> {
        let mut doc = ConfigDoc::load(path).map_err(InputError)?;
        for file in &overrides.overlay {
            doc.overlay(file).map_err(InputError)?;
        }
        for assignment in &overrides.set {
            doc.set_assignment(assignment).map_err(InputError)?;
        }
        Ok(Self {
            doc,
            flags: Vec::new(),
        })
    }

    /// This document with the field `key` (a dotted TOML path) set to `value` by the
    /// command-line flag `flag`.
    pub fn with(mut self, flag: &str, key: &str, value: f64) -> Result<Self> {
        self.doc
            .set(key, toml::Value::Float(value))
            .map_err(InputError)?;
        self.flags.push(format!("{flag} {value}"));
        Ok(self)
    }

    /// [`with`](Self::with) when the flag was given.
    pub fn with_some(self, flag: &str, key: &str, value: Option<f64>) -> Result<Self> {
        match value {
            Some(v) => self.with(flag, key, v),
            None => Ok(self),
        }
    }

    /// The typed, validated settings.
    pub fn settings(&self) -> Result<Settings> {
        Settings::from_doc(&self.doc, &self.origin())
    }

    /// The document's origin for messages: the file, then what changed it.
    fn origin(&self) -> String {
        let mut by: Vec<String> = Vec::new();
        if self.doc.has_overrides() && self.doc.overrides() > self.flags.len() {
            by.push("--set".to_owned());
        }
        by.extend(self.flags.iter().cloned());
        if by.is_empty() {
            self.doc.origin().to_owned()
        } else {
            format!("{} with {}", self.doc.origin(), by.join(", "))
        }
    }
}

/// Creates the output folder `out` (and its parents); failing that is an input error naming
/// `--out`.
pub fn create_out(out: &Path) -> Result<()> {
    std::fs::create_dir_all(out)
        .map_err(|e| InputError(format!("--out {}: cannot create: {e}", out.display())).into())
}

impl Settings {
    /// Parses and validates TOML text (which cannot extend a file); `origin` names the source
    /// in messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self> {
        let doc = ConfigDoc::from_text(text, origin, None).map_err(InputError)?;
        Self::from_doc(&doc, origin)
    }

    /// Loads `path` (the built-in paper config when `None`), applies the `--set KEY=VALUE`
    /// overrides `sets` in order, and validates the result.
    pub fn load(path: Option<&Path>, overrides: &Overrides) -> Result<Self> {
        SettingsDoc::load(path, overrides)?.settings()
    }

    /// The typed, validated settings of a document; `origin` names it in messages.
    fn from_doc(doc: &ConfigDoc, origin: &str) -> Result<Self> {
        let settings: Settings = doc.typed("").map_err(InputError)?;
        settings.validate(origin)?;
        Ok(settings)
    }

    /// Validates every section and reports every bad field at once, each by its TOML path.
    pub fn validate(&self, origin: &str) -> Result<()> {
        let mut problems = Vec::new();
        if let Err(e) = uwsim::check_scenario(&self.scenario) {
            problems.push(e.with_field_prefix("scenario."));
        }
        if let Err(e) = self.train.validate() {
            problems.push(e.with_field_prefix("train."));
        }
        if problems.is_empty() {
            return Ok(());
        }
        Err(InputError(format!("{origin}: {}", problems.join("; ")))).context("invalid config")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_config_is_the_default_scenario_and_table_ii() {
        let s = Settings::load(None, &Overrides::default()).unwrap();
        assert_eq!(s.scenario, Scenario::default());
        assert_eq!(s.train, TrainConfig::default());
    }

    /// The defaults live in `configs/paper.toml` (the test above holds the Rust defaults to
    /// it); every other config, the scenario family in `configs/scenarios/` included, names only
    /// what it changes and loads.
    #[test]
    fn every_other_config_extends_the_paper_config() {
        let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs"));
        let mut others = 0;
        for (folder, parent) in [
            (dir.to_path_buf(), "paper.toml"),
            (dir.join("scenarios"), "../paper.toml"),
            (dir.join("scenarios/long"), "../../paper.toml"),
        ] {
            for entry in std::fs::read_dir(&folder).unwrap() {
                let p = entry.unwrap().path();
                if p.extension().is_none_or(|e| e != "toml") || p.ends_with("paper.toml") {
                    continue;
                }
                let text = std::fs::read_to_string(&p).unwrap();
                let table: toml::Table = text.parse().unwrap();
                assert!(
                    table.get("extends").and_then(|v| v.as_str()) == Some(parent),
                    "{} does not extend {parent}",
                    p.display()
                );
                Settings::load(Some(&p), &Overrides::default()).unwrap();
                others += 1;
            }
        }
        assert!(
            others >= 12,
            "the smoke and scratch configs, six scenarios and four long horizons: {others}"
        );
    }

    #[test]
    fn smoke_config_parses() {
        let smoke = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/smoke.toml");
        Settings::load(Some(Path::new(smoke)), &Overrides::default()).unwrap();
    }

    #[test]
    fn errors_name_the_field() {
        let e = Settings::from_toml("[scenario.covert]\nepsilon = -1.0\n", "t").unwrap_err();
        assert!(
            format!("{e:#}").contains("scenario.covert.epsilon"),
            "{e:#}"
        );
        let e = Settings::from_toml("[scenario.fleet]\nbogus = 1\n", "t").unwrap_err();
        assert!(format!("{e:#}").contains("bogus"), "{e:#}");
        let e = Settings::from_toml("", "t").unwrap_err();
        assert!(format!("{e:#}").contains("empty"), "{e:#}");
    }

    #[test]
    fn every_bad_field_of_both_tables_is_reported_at_once() {
        let text = "[scenario.covert]\nepsilon = 0.0\n[scenario.fleet]\nnum_auvs = 0\n\
                    [train]\nepisodes = 0\n[train.maddpg]\ntau = 2.0\n";
        let e = format!("{:#}", Settings::from_toml(text, "t").unwrap_err());
        for field in [
            "scenario.covert.epsilon",
            "scenario.fleet.num_auvs",
            "train.episodes",
            "train.maddpg.tau",
        ] {
            assert!(e.contains(field), "{field} missing from: {e}");
        }
    }

    /// One config per way a config can be wrong, and what its error must name.
    const BAD: &[(&str, &str, &str)] = &[
        ("empty file", "  \n", "empty"),
        ("not TOML", "[scenario\nx = ", "TOML parse error"),
        ("unknown key", "[train]\nepisodez = 3\n", "train.episodez"),
        (
            "wrong type",
            "[scenario.fleet]\nnum_auvs = \"five\"\n",
            "scenario.fleet.num_auvs",
        ),
        (
            "wrong type in a list",
            "[train]\nactor_hidden = [64, \"x\"]\n",
            "train.actor_hidden",
        ),
        (
            "NaN",
            "[scenario.covert]\nepsilon = nan\n",
            "scenario.covert.epsilon",
        ),
        (
            "infinity",
            "[scenario.episode]\nslice_s = inf\n",
            "scenario.episode.slice_s",
        ),
        (
            "NaN in train",
            "[train.low]\nlr_actor = nan\n",
            "train.low.lr_actor",
        ),
        (
            "epsilon <= 0",
            "[scenario.covert]\nepsilon = 0.0\n",
            "scenario.covert.epsilon",
        ),
        (
            "P_min >= P_max",
            "[scenario.fleet]\np_min_w = 3.0\n",
            "scenario.fleet.p_min_w",
        ),
        (
            "N = 0",
            "[scenario.fleet]\nnum_auvs = 0\n",
            "scenario.fleet.num_auvs",
        ),
        (
            "negative energy",
            "[scenario.fleet]\nenergy_unit_j = -1.0\n",
            "scenario.fleet.energy_unit_j",
        ),
        (
            "slice <= 0",
            "[scenario.episode]\nslice_s = 0.0\n",
            "scenario.episode.slice_s",
        ),
        (
            "area outside the box",
            "[scenario.task]\narea_length_m = 500.0\n",
            "scenario.task.area_length_m",
        ),
        (
            "central AUV outside the box",
            "[scenario.geometry]\ncentral_m = [0.0, 0.0, 20.0]\n",
            "scenario.geometry.central_m",
        ),
        (
            "eavesdropper outside the box",
            "[scenario.geometry]\neavesdropper_m = [500.0, 0.0, -10.0]\n",
            "scenario.geometry.eavesdropper_m",
        ),
        (
            "negative count",
            "[train]\nnum_envs = -2\n",
            "train.num_envs",
        ),
    ];

    #[test]
    fn every_class_of_bad_config_names_its_field() {
        for (class, text, needle) in BAD {
            let e = Settings::from_toml(text, "t").expect_err(class);
            let msg = format!("{e:#}");
            assert!(msg.contains(needle), "{class}: {msg}");
            assert!(
                e.chain().any(|c| c.downcast_ref::<InputError>().is_some()),
                "{class}: not an input error (exit code 2)"
            );
        }
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(256))]

        /// Any text at all: parsed or refused, never a panic.
        #[test]
        fn arbitrary_text_never_panics(text in ".{0,200}") {
            let _ = Settings::from_toml(&text, "fuzz");
        }

        /// The paper config with one number replaced by any float (NaN and infinities included):
        /// either valid, or refused with an error that names the key.
        #[test]
        fn one_changed_number_is_accepted_or_named(line in 0usize..200, x in proptest::num::f64::ANY) {
            let lines: Vec<&str> = PAPER_TOML.lines().collect();
            let idx = line % lines.len();
            let Some((key, rest)) = lines[idx].split_once(" = ") else { return Ok(()); };
            let value = rest.split('#').next().unwrap_or("").trim();
            if value.parse::<f64>().is_err() || value.contains('"') {
                return Ok(());
            }
            let number = if x.is_nan() { "nan".to_string() } else if x.is_infinite() {
                if x > 0.0 { "inf".into() } else { "-inf".into() }
            } else { format!("{x:?}") };
            let mut changed = lines.clone();
            let replaced = format!("{} = {number}", key.trim());
            changed[idx] = &replaced;
            if let Err(e) = Settings::from_toml(&changed.join("\n"), "fuzz") {
                let msg = format!("{e:#}");
                proptest::prop_assert!(msg.contains(key.trim()), "{replaced}: {msg}");
            }
        }
    }
}
