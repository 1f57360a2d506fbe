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

impl Settings {
    /// Parses and validates TOML text; `origin` names the source in messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self> {
        if text.trim().is_empty() {
            return Err(InputError(format!("{origin}: the config is empty")).into());
        }
        let settings: Settings = toml::from_str(text)
            .map_err(|e| InputError(format!("{origin}: {}", one_line(&e.to_string()))))?;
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

    /// Validates every section, naming fields by their TOML path.
    pub fn validate(&self, origin: &str) -> Result<()> {
        self.scenario
            .validate()
            .map_err(|e| prefix_fields(e, "scenario."))
            .map_err(|e| InputError(format!("{origin}: {e}")))
            .context("invalid config")?;
        self.train
            .validate()
            .map_err(|e| {
                InputError(format!(
                    "{origin}: {}",
                    e.to_string().replace(
                        "invalid training config: ",
                        "invalid training config: train."
                    )
                ))
            })
            .context("invalid config")?;
        Ok(())
    }
}

/// Prefixes every field path of a scenario error with `prefix` (its TOML table).
fn prefix_fields(e: uwsim::UwsimError, prefix: &str) -> String {
    match e {
        uwsim::UwsimError::InvalidScenario(issues) => issues
            .iter()
            .map(|i| format!("{prefix}{}: {}", i.field, i.reason))
            .collect::<Vec<_>>()
            .join("; "),
        other => other.to_string(),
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
}
