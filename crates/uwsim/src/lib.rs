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
//! observations and rewards), [`heuristic`] (the hand-written baseline), [`prior`] (learned actions as residuals on
//! it), [`delegation`] (the random baseline's teams), and the settings:
//! [`scenario`] (every parameter), [`config`] (config files and overrides) and [`validate`]
//! (every bad field reported at once). The types most callers need are re-exported here.

pub mod acoustics;
pub mod config;
pub mod delegation;
pub mod env;
pub mod error;
pub mod heuristic;
pub mod ocean;
pub mod prior;
pub mod scenario;
pub mod task;
pub mod validate;
pub mod vehicle;
pub mod workload;

pub use env::observation::{HIGH_OBS_PER_AUV, HIGH_OBS_TASK, LOW_OBS_DIM, high_obs_dim};
pub use env::{AuvAction, AuvSlotRecord, Env, EveTally, SliceInfo, SlotOutcome, StepResult};
pub use error::{FieldIssue, Result, UwsimError};
pub use scenario::Scenario;
pub use task::TaskPhase;
