//! The networks, in two forms: burn's modules ([`modules`]: the MLP, the Gaussian actor, the
//! Bernoulli selector and the critic), which build, initialize and record them, and their
//! plain-buffer twins ([`dense`], on the matrix products of [`matmul`]), on which the PPO update
//! and the policy call run, because at these sizes (64-wide layers, minibatches of 512 rows)
//! burn's cost per tensor operation outweighs the arithmetic. Beside them: Adam with global-norm
//! clipping on plain buffers ([`adam`]), the distributions ([`dist`]), gradient tools on burn's
//! modules ([`grad`], for MADDPG) and tensor reads ([`tensor_io`]).
//!
//! The losses on a network's output (the heads) are PPO's and live in [`crate::ppo`]; this room
//! uses nothing above it but the crate's error type.
//!
//! ## Adding a layer or a network
//!
//! 1. The burn module in [`modules`], with its initialization (orthogonal, by the gains here).
//! 2. Its plain-buffer twin in [`dense`]: a forward pass that keeps what the backward pass needs
//!    in [`Activations`], and the backward pass, with a test of both against burn's forward and
//!    autodiff on the same weights.
//! 3. The conversions both ways (`to_dense` / `with_dense`), so that checkpoints keep recording
//!    burn's module.
//! 4. If PPO trains it, its head in `ppo/heads.rs` (loss value and gradient on the output) and
//!    its [`DensePolicy`](crate::ppo::policy::DensePolicy) impl, tested in `ppo/autodiff_check.rs`.

pub mod adam;
pub mod dense;
pub mod dist;
pub mod grad;
pub mod matmul;
pub mod modules;
pub mod tensor_io;

pub use adam::Adam;
pub use dense::{Activations, CodedRows, DenseNet, push_one_hot};
pub use modules::{
    BernoulliActor, Critic, GaussianActor, HIDDEN_GAIN, MAX_HIDDEN_WIDTH, Mlp, POLICY_HEAD_GAIN,
    VALUE_HEAD_GAIN, offset_towards_prior, orthogonal,
};
