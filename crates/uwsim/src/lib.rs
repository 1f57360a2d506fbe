//! # uwsim: the underwater world of covert cooperative target detection
//!
//! A simulator of N autonomous underwater vehicles (AUVs) that a central AUV dispatches to scan
//! target areas while a stationary eavesdropper listens to their acoustic uplinks. It implements
//! the system model of *Cooperative Target Detection with AUVs: A Dual-Timescale Hierarchical
//! MARDL Approach*, with the paper's typos corrected and its missing constants calibrated (see
//! `docs/MODEL.md`).
//!
//! By domain: [`acoustics`] (propagation, noise, rates, covertness, the link budget), [`ocean`]
//! (currents), [`vehicle`] (actions, kinematics, energy), [`task`] (sub-targets, coverage, the
//! phases of a slot and the upload), [`env`](mod@env) (the dual-timescale environment, its
//! observations and rewards, each AUV's state in a slot), [`rules`] (the hand-written
//! [`heuristic`], the [`prior`] that learned actions are residuals on, and the random baseline's
//! [`delegation`]), and the settings: [`scenario`] (every parameter) and [`config`] (config
//! files, overrides and the [`validate`] checker that reports every bad field at once). The
//! folders layer: a folder uses only folders below it (`scenario` and `config` at the bottom,
//! `env` and `rules` at the top). The types most callers need are re-exported here.

pub mod acoustics;
pub mod config;
pub mod env;
pub mod error;
pub mod ocean;
pub mod rules;
pub mod scenario;
pub mod task;
pub mod vehicle;
pub mod workload;

pub use config::validate;
pub use rules::{delegation, heuristic, lookahead, prior, rationing};

pub use env::feasible::check_scenario;
pub use env::observation::{HIGH_OBS_PER_AUV, HIGH_OBS_TASK, LOW_OBS_DIM, high_obs_dim};
pub use env::{AuvAction, AuvSlotRecord, Env, EveTally, SliceInfo, SlotOutcome, StepResult};
pub use error::{FieldIssue, Result, UwsimError};
pub use scenario::Scenario;
pub use task::TaskPhase;
