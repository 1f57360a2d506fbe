//! Error types of the simulator.

use std::fmt;

/// One problem found in a scenario: the dotted path of the field and why it is wrong.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldIssue {
    /// Dotted path of the offending field, e.g. `fleet.p_min_w`.
    pub field: String,
    /// Human-readable reason, e.g. `must be below fleet.p_max_w (2)`.
    pub reason: String,
}

impl fmt::Display for FieldIssue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.reason)
    }
}

/// Errors returned by the simulator. User input never reaches a panic.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum UwsimError {
    /// The scenario failed validation; every issue names its field.
    #[error("invalid scenario: {}", describe(.0, ""))]
    InvalidScenario(Vec<FieldIssue>),
    /// An action carried a NaN or infinite component.
    #[error("action of AUV {auv}: {what} is not finite ({value})")]
    NonFiniteAction {
        /// Index of the AUV whose action was refused.
        auv: usize,
        /// Which component of the action was not finite.
        what: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A vector passed to the environment has the wrong length.
    #[error("{what}: expected {expected} entries, got {got}")]
    WrongLength {
        /// What was passed.
        what: &'static str,
        /// The length the environment expected.
        expected: usize,
        /// The length it received.
        got: usize,
    },
    /// The central AUV selected nobody.
    #[error("selection: at least one AUV must be selected")]
    EmptySelection,
    /// A call arrived in the wrong phase of the episode (e.g. `step` before `begin_slot`).
    #[error("{0}")]
    WrongPhase(&'static str),
}

impl UwsimError {
    /// The message with every field path of a scenario error prefixed by `prefix` (the TOML
    /// table the scenario sits in, such as `scenario.`); other errors as they display.
    pub fn with_field_prefix(&self, prefix: &str) -> String {
        match self {
            UwsimError::InvalidScenario(issues) => describe(issues, prefix),
            other => other.to_string(),
        }
    }
}

/// Result alias for the simulator.
pub type Result<T> = std::result::Result<T, UwsimError>;

/// Every issue as `prefix` + `field: reason`, joined by `; ` (`prefix` is the TOML table the
/// checked value sits in, such as `scenario.`).
pub fn describe(issues: &[FieldIssue], prefix: &str) -> String {
    issues
        .iter()
        .map(|i| format!("{prefix}{i}"))
        .collect::<Vec<_>>()
        .join("; ")
}
