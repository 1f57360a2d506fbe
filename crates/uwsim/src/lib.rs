//! # uwsim: the underwater world of covert cooperative target detection
//!
//! A simulator of N autonomous underwater vehicles (AUVs) that a central AUV dispatches to scan
//! target areas while a stationary eavesdropper listens to their acoustic uplinks. It implements
//! the system model of *Cooperative Target Detection with AUVs: A Dual-Timescale Hierarchical
//! MARDL Approach*, with the paper's typos corrected and its missing constants calibrated (see
//! `docs/MODEL.md`).
//!
//! One topic per module: [`action`] (raw policy actions to physical ones), [`acoustics`] (Thorp absorption, path loss), [`budget`] (one link's budget), [`noise`] (ambient noise),
//! [`link`] (SNR, rates), [`covert`] (KL divergence and the covert bounds), [`current`]
//! (Lamb–Oseen vortices), [`kinematics`], [`energy`], [`task`] (sub-targets, coverage, delays, the phases of a slot and the upload),
//! [`reward`], [`observation`], [`env`](mod@env) (the dual-timescale environment), [`scenario`]
//! (every parameter) and [`validate`] (every bad field reported at once).

pub mod acoustics;
pub mod action;
mod auv;
pub mod budget;
pub mod covert;
pub mod current;
pub mod energy;
pub mod env;
pub mod error;
pub mod heuristic;
pub mod kinematics;
pub mod link;
pub mod noise;
pub mod observation;
pub mod reward;
pub mod scenario;
pub mod task;
pub mod validate;
pub mod workload;

pub use env::{AuvAction, AuvSlotRecord, Env, SliceInfo, SlotOutcome, StepResult};
pub use error::{FieldIssue, Result, UwsimError};
pub use observation::{HIGH_OBS_PER_AUV, HIGH_OBS_TASK, LOW_OBS_DIM, high_obs_dim};
pub use scenario::Scenario;
pub use task::TaskPhase;
