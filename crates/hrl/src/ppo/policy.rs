//! What PPO needs of a policy network, for the AUVs' Gaussian actor and the central AUV's
//! Bernoulli selector: its plain-buffer twin and head, which the update and the policy call run
//! on ([`DensePolicy`]). Its scores on burn's tensors, the reference the hand-written gradients
//! are tested against, are the tests' (`reference.rs`).

use burn::module::Module;
use burn::tensor::Tensor;

use super::heads::{BernoulliHead, GaussianHead, Head};
use crate::dense::DenseNet;
use crate::error::Result;
use crate::nets::{BernoulliActor, GaussianActor};
use crate::tensor_io::read_f32;

/// A burn policy module and its plain-buffer twin: the network and the head.
pub trait DensePolicy: Module + burn::module::ModuleDisplay + Clone {
    /// The head on the network's output.
    type Head: Head;
    /// The twin of this module.
    fn to_dense(&self) -> Result<(DenseNet, Self::Head)>;
    /// This module holding the values of `net` and `head` (for a checkpoint record).
    fn with_dense(&self, net: &DenseNet, head: &Self::Head) -> Self;
}

impl DensePolicy for GaussianActor {
    type Head = GaussianHead;
    fn to_dense(&self) -> Result<(DenseNet, GaussianHead)> {
        let log_std = read_f32(self.log_std.val(), "actor log-std")?;
        let head = GaussianHead {
            log_std,
            state_std: self.state_std,
        };
        Ok((self.mlp.to_dense()?, head))
    }
    fn with_dense(&self, net: &DenseNet, head: &GaussianHead) -> Self {
        let device = self.log_std.val().device();
        let dim = head.log_std.len();
        Self {
            mlp: self.mlp.with_dense(net),
            log_std: burn::module::Param::from_tensor(Tensor::from_data(
                burn::tensor::TensorData::new(head.log_std.clone(), [dim]),
                &device,
            )),
            state_std: head.state_std,
        }
    }
}

impl DensePolicy for BernoulliActor {
    type Head = BernoulliHead;
    fn to_dense(&self) -> Result<(DenseNet, BernoulliHead)> {
        let head = BernoulliHead {
            prior_logit: self.prior_logit,
            one_of: self.one_of,
        };
        Ok((self.mlp.to_dense()?, head))
    }
    fn with_dense(&self, net: &DenseNet, head: &BernoulliHead) -> Self {
        Self {
            mlp: self.mlp.with_dense(net),
            prior_logit: head.prior_logit,
            one_of: head.one_of,
        }
    }
}
