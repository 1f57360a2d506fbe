//! The networks of PPO on plain buffers, with their forward and backward passes written out:
//! the matrix products ([`matmul`]), the MLP ([`net`]), the losses' gradients on its output
//! ([`heads`]) and Adam with global-norm clipping ([`adam`]).
//!
//! burn builds these networks, initializes them and records them in checkpoints; the PPO update
//! and the policy call run here, because at these sizes (64-wide layers, minibatches of 512
//! rows) burn's cost per tensor operation outweighs the arithmetic. The tests of [`heads`] and
//! of the update check every gradient against burn's autodiff of the same loss.

pub mod adam;
pub mod heads;
pub mod matmul;
pub mod net;

#[cfg(test)]
mod autodiff_check;

pub use adam::Adam;
pub use heads::{BernoulliHead, GaussianHead, Head};
pub use net::{Activations, CodedRows, DenseNet, push_one_hot};
