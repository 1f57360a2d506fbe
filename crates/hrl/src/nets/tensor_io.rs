//! Reading tensors back into Rust values. A read that fails is an error naming what was read,
//! never an empty vector that panics at an index far away.

use burn::tensor::Tensor;

use crate::error::{HrlError, Result};

/// The values of `t` as `f32`, row-major; `what` names the tensor in the error.
pub fn read_f32<const D: usize>(t: Tensor<D>, what: &'static str) -> Result<Vec<f32>> {
    t.into_data()
        .try_to_vec::<f32>()
        .map_err(|e| HrlError::TensorRead {
            what,
            reason: format!("{e:?}"),
        })
}
