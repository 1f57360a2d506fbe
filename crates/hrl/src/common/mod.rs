//! The parts every learner is built of: networks and distributions, the PPO loss and update (on
//! the plain-buffer networks of `dense`)
//! with its minibatches, GAE, value normalization, the trajectory buffer, gradient tools, tensor
//! reads, the raw-action map, and the team prior of the central AUV's choices.

pub mod action;
pub mod buffer;
pub mod dense;
pub mod dist;
pub mod gae;
pub mod grad;
pub mod hot_workers;
pub mod minibatch;
pub mod nets;
pub mod policy;
pub mod ppo;
pub mod ppo_config;
pub mod team_prior;
pub mod tensor_io;
pub mod valuenorm;
