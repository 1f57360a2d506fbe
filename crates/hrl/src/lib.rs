//! # hrl: dual-timescale hierarchical multi-agent reinforcement learning on burn
//!
//! The learners of H-MAPPO: the central AUV's PPO over a Bernoulli selector (one decision per
//! slot) and the AUVs' MAPPO with a shared Gaussian actor and a centralized critic (one decision
//! per slice), trained together as in Algorithm 1 of the paper; and the flat MADDPG baseline.
//! The crate prints nothing; it returns plain statistics.

pub mod action;
pub mod backend;
pub mod baseline;
pub mod buffer;
pub mod checkpoint;
pub mod config;
pub mod dist;
pub mod error;
pub mod evaluate;
pub mod gae;
pub mod grad;
pub mod hmappo;
pub mod learner;
pub mod lockstep;
pub mod maddpg;
pub mod mappo;
pub mod minibatch;
pub mod nets;
pub mod policy;
pub mod ppo;
pub mod seed;
pub mod stats;
pub mod tensor_io;
pub mod valuenorm;
pub mod workload;

pub use error::{HrlError, Result};
