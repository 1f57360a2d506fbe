//! The parts every learner is built of, below the networks' and the update's rooms: the raw-action
//! map and the flight prior ([`action`]), the trajectory buffer ([`buffer`]) and GAE ([`gae`]),
//! value and observation normalization ([`valuenorm`], [`obs_norm`]) with their exact f64
//! records ([`exact_f64`]), the central AUV's team prior ([`team_prior`]) and selector shapes
//! ([`selector`]), what the AUVs' critic reads ([`critic_input`]), where the power's noise comes
//! from ([`power_std`]), the learning-rate schedule's one point of application
//! ([`learning_rates`]), the hot worker threads ([`hot_workers`]), the seeds derived from a run's
//! seed ([`seed`]) and a stable hash of bytes ([`stable_hash`]).
pub mod action;
pub mod buffer;
pub mod critic_input;
pub mod exact_f64;
pub mod gae;
pub mod hot_workers;
pub mod learning_rates;
pub mod obs_norm;
pub mod power_std;
pub mod seed;
pub mod selector;
pub mod stable_hash;
pub mod team_prior;
pub mod valuenorm;
