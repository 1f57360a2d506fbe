//! The low-level action as the learners see it: the raw Gaussian sample is what the buffer
//! stores (the ratio needs it); [`ActionMap`] (in `uwsim`, shared with the Python binding) maps
//! it to a physical action only when sending to the environment.

pub use uwsim::action::{ACTION_DIM, ActionMap};

/// The initial log σ of each raw action dimension: power first, then the three thrust components.
pub fn log_std_init(cfg: &crate::config::TrainConfig) -> Vec<f64> {
    vec![
        cfg.power_log_std_init,
        cfg.log_std_init,
        cfg.log_std_init,
        cfg.log_std_init,
    ]
}
