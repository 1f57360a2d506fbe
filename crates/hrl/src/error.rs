//! Error types of the learners.

/// Errors returned by the learners. Nothing reachable from user input panics.
#[derive(Debug, thiserror::Error)]
pub enum HrlError {
    /// Training settings out of range: every bad field, by its dotted path inside the `train`
    /// table, with the reason.
    #[error("invalid training config: {}", uwsim::validate::describe(.0, ""))]
    InvalidConfig(Vec<uwsim::FieldIssue>),
    /// An evaluation method cannot play the scenario; names the method and why.
    #[error("{method}: {reason}")]
    Unsupported {
        /// The method's name.
        method: &'static str,
        /// Why it cannot.
        reason: String,
    },
    /// The environment refused a call.
    #[error("environment: {0}")]
    Env(#[from] uwsim::UwsimError),
    /// A loss, gradient or parameter became NaN or infinite.
    #[error("non-finite {what} in the {level} level's {network} network at episode {episode}")]
    NonFinite {
        /// `high` or `low`.
        level: &'static str,
        /// `actor` or `critic`.
        network: &'static str,
        /// What was not finite (loss, gradient norm, parameters, action).
        what: &'static str,
        /// The episode being trained.
        episode: usize,
    },
    /// A tensor's values could not be read back from the backend.
    #[error("cannot read the {what} tensor: {reason}")]
    TensorRead {
        /// Which tensor.
        what: &'static str,
        /// The backend's reason.
        reason: String,
    },
    /// A checkpoint could not be written or read, or does not fit the run.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The checkpoint folder or file.
        path: String,
        /// What is wrong.
        reason: String,
    },
}

impl HrlError {
    /// The message with every field path of a config error prefixed by `prefix` (the TOML
    /// table the settings sit in, such as `train.`); other errors as they display.
    pub fn with_field_prefix(&self, prefix: &str) -> String {
        match self {
            HrlError::InvalidConfig(issues) => uwsim::validate::describe(issues, prefix),
            other => other.to_string(),
        }
    }
}

/// Result alias for the learners.
pub type Result<T> = std::result::Result<T, HrlError>;
