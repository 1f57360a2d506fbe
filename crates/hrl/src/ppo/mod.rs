//! Clipped PPO for one actor–critic pair, on the plain-buffer networks of [`crate::nets`]: the
//! clipped surrogate, the clipped value loss, the entropy bonus, global-norm gradient clipping,
//! separate Adam optimizers for actor and critic, and advantage normalization over active rows
//! only. Both levels of H-MAPPO use it: the central AUV with a Bernoulli actor, the AUVs (MAPPO)
//! with a shared Gaussian actor and a centralized critic.
//!
//! The room: the settings ([`config`]), the minibatch and its rows ([`minibatch`]), the losses on
//! the networks' outputs with their gradients ([`heads`]), what PPO needs of a policy network
//! ([`policy`]), the pair itself (`actor_critic.rs`), the minibatch's shards (`shard.rs`) and the
//! update (`update.rs`). The tests check each head's loss values and gradients on its own
//! (`heads_check.rs`) and every gradient through whole networks (`autodiff_check.rs`) against
//! burn's autodiff of the same losses, written on burn's tensors in `reference.rs`.

mod actor_critic;
pub mod config;
pub mod heads;
pub mod minibatch;
pub mod policy;
mod shard;
mod update;

#[cfg(test)]
mod autodiff_check;
#[cfg(test)]
mod heads_check;
#[cfg(test)]
mod reference;

pub use actor_critic::{ActorCritic, Records, VALUE_NORM_BETA};
pub use config::PpoConfig;
pub use shard::SHARDS;
