//! Settings: the TOML config file, parsed strictly and validated, every error naming its field.

use std::path::Path;

use anyhow::{Context, Result};
use hrl::config::TrainConfig;
use serde::{Deserialize, Serialize};
use uwsim::Scenario;

/// The paper's configuration, built into the binary (`configs/paper.toml`).
pub const PAPER_TOML: &str = include_str!("../../../configs/paper.toml");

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

/// Creates the output folder `out` (and its parents); failing that is an input error naming
/// `--out`.
pub fn create_out(out: &Path) -> Result<()> {
    std::fs::create_dir_all(out)
        .map_err(|e| InputError(format!("--out {}: cannot create: {e}", out.display())).into())
}

/// Parses TOML into settings; a value of the wrong type is reported with its TOML path.
fn parse(text: &str) -> std::result::Result<Settings, String> {
    let de = toml::Deserializer::parse(text).map_err(|e| one_line(&e.to_string()))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        let reason = one_line(&e.inner().to_string());
        if path.is_empty() || path == "." {
            reason
        } else {
            format!("{path}: {reason}")
        }
    })
}

impl Settings {
    /// Parses and validates TOML text; `origin` names the source in messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self> {
        if text.trim().is_empty() {
            return Err(InputError(format!("{origin}: the config is empty")).into());
        }
        let settings = parse(text).map_err(|e| InputError(format!("{origin}: {e}")))?;
        settings.validate(origin)?;
        Ok(settings)
    }

    /// Loads `path`, or the built-in paper config when `None`.
    pub fn load(path: Option<&Path>) -> Result<Self> {
        match path {
            None => Self::from_toml(PAPER_TOML, "built-in paper config"),
            Some(p) => {
                let text = std::fs::read_to_string(p)
                    .map_err(|e| InputError(format!("{}: cannot read config: {e}", p.display())))?;
                Self::from_toml(&text, &p.display().to_string())
            }
        }
    }

    /// Validates every section and reports every bad field at once, each by its TOML path.
    pub fn validate(&self, origin: &str) -> Result<()> {
        let mut problems = Vec::new();
        if let Err(e) = self.scenario.validate() {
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

/// Folds a multi-line parser message (with its source excerpt) into one line.
fn one_line(s: &str) -> String {
    s.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.chars().all(|c| c == '|' || c == '^' || c == ' '))
        .collect::<Vec<_>>()
        .join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_config_is_the_default_scenario_and_table_ii() {
        let s = Settings::load(None).unwrap();
        assert_eq!(s.scenario, Scenario::default());
        assert_eq!(s.train, TrainConfig::default());
    }

    #[test]
    fn smoke_config_parses() {
        let text = include_str!("../../../configs/smoke.toml");
        Settings::from_toml(text, "smoke").unwrap();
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
