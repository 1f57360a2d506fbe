//! # hrl: dual-timescale hierarchical multi-agent reinforcement learning on burn
//!
//! The learners of H-MAPPO: the central AUV's PPO over a Bernoulli selector (one decision per
//! slot) and the AUVs' MAPPO with a shared Gaussian actor and a centralized critic (one decision
//! per slice), trained together as in Algorithm 1 of the paper; and the flat MADDPG baseline.
//! The crate prints nothing; it returns plain statistics.
//!
//! By concept: `common` (networks, distributions, PPO and the plain-buffer networks it runs on,
//! GAE, buffers, gradient tools), [`hmappo`]
//! (how the central AUV picks a team, MAPPO, the trainer), [`maddpg`] (the flat baseline), `run`
//! (lockstep, the learner interface, seeds), `eval` (baselines and evaluation), [`checkpoint`]
//! and [`stats`]. The modules of `common`, `run` and `eval` are re-exported at the crate's root
//! (`hrl::ppo`, `hrl::lockstep`, `hrl::evaluate`, …).

mod common;
mod eval;
mod run;

pub mod backend;
pub mod checkpoint;
pub mod config;
pub mod error;
pub mod hmappo;
pub mod learner;
pub mod maddpg;
pub mod nets;
pub mod ppo;
pub mod stats;
pub mod workload;

pub use common::{
    action, buffer, critic_input, exact_f64, gae, hot_workers, learning_rates, obs_norm, power_std,
    seed, selector, stable_hash, team_prior, valuenorm,
};
pub use eval::{baseline, evaluate, lookahead};
pub use hmappo::mappo;
pub use nets::{dense, dist, grad, tensor_io};
pub use ppo::{minibatch, policy};
pub use run::{lockstep, slices};

pub use error::{HrlError, Result};
