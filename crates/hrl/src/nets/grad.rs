//! Gradient and finiteness tools shared by the learners: clipping by the global norm, the
//! parameter check, and the errors that name where a NaN or infinity appeared.

use burn::module::{Module, ModuleVisitor, Param};
use burn::optim::GradientsParams;
use burn::tensor::Tensor;

use crate::error::{HrlError, Result};

/// Where a learner's numbers are checked: its level (`high` or `low`), for the error messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Faults {
    /// `high` or `low`.
    pub level: &'static str,
}

impl Faults {
    /// The error of a non-finite `what` (loss, gradient, parameters) in `network`.
    pub fn error(self, network: &'static str, what: &'static str, episode: usize) -> HrlError {
        HrlError::NonFinite {
            level: self.level,
            network,
            what,
            episode,
        }
    }

    /// `value` if it is a finite loss of `network`, else the error.
    pub fn loss(self, value: f64, network: &'static str, episode: usize) -> Result<f64> {
        if value.is_finite() {
            Ok(value)
        } else {
            Err(self.error(network, "loss", episode))
        }
    }

    /// Refuses a non-finite gradient norm of `network`.
    pub fn gradient(self, norm: f64, network: &'static str, episode: usize) -> Result<()> {
        if norm.is_finite() {
            Ok(())
        } else {
            Err(self.error(network, "gradient", episode))
        }
    }

    /// Refuses a network whose parameters are not all finite (`ok` false).
    pub fn finite(self, ok: bool, network: &'static str, episode: usize) -> Result<()> {
        if ok {
            Ok(())
        } else {
            Err(self.error(network, "parameters", episode))
        }
    }

    /// Refuses a network with a non-finite parameter.
    pub fn parameters<M: Module>(self, m: &M, network: &'static str, episode: usize) -> Result<()> {
        if module_finite(m) {
            Ok(())
        } else {
            Err(self.error(network, "parameters", episode))
        }
    }
}

/// Sums the squared entries of every parameter's gradient (on the device, read once).
struct SquaredNorms<'a> {
    grads: &'a GradientsParams,
    total: Option<Tensor<1>>,
}

impl SquaredNorms<'_> {
    fn norm(self) -> f64 {
        self.total
            .map_or(0.0, |t| (t.into_scalar::<f32>() as f64).sqrt())
    }
}

impl ModuleVisitor for SquaredNorms<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.get::<D>(param.id) {
            let sq = g.square().sum();
            self.total = Some(match self.total.take() {
                Some(t) => t + sq,
                None => sq,
            });
        }
    }
}

/// Scales every gradient of a module by one factor.
struct ScaleGrads<'a> {
    grads: &'a mut GradientsParams,
    factor: f64,
}

impl ModuleVisitor for ScaleGrads<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if let Some(g) = self.grads.remove::<D>(param.id) {
            self.grads.register(param.id, g.mul_scalar(self.factor));
        }
    }
}

/// Clips the gradients of `module` by their **global** norm (all tensors together, as in the
/// official MAPPO code; burn's built-in clipping works per tensor). Returns the clipped
/// gradients and the norm before clipping.
pub fn clip_module_global_norm<M: Module>(
    mut grads: GradientsParams,
    module: &M,
    max_norm: f64,
) -> (GradientsParams, f64) {
    let mut sq = SquaredNorms {
        grads: &grads,
        total: None,
    };
    module.visit(&mut sq);
    let norm = sq.norm();
    if norm.is_finite() && norm > max_norm {
        let mut scale = ScaleGrads {
            grads: &mut grads,
            factor: max_norm / (norm + 1e-6),
        };
        module.visit(&mut scale);
    }
    (grads, norm)
}

/// Checks every parameter of a module for NaN or infinity.
struct FiniteCheck {
    ok: bool,
}

impl ModuleVisitor for FiniteCheck {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        if self.ok {
            let bad: f32 = param
                .val()
                .is_finite()
                .bool_not()
                .float()
                .sum()
                .into_scalar();
            self.ok = bad == 0.0;
        }
    }
}

/// Whether every parameter of `module` is finite.
pub fn module_finite<M: Module>(module: &M) -> bool {
    let mut c = FiniteCheck { ok: true };
    module.visit(&mut c);
    c.ok
}

/// Collects the gradient of every parameter of a module, in the order of its parameters.
#[cfg(test)]
struct Collect<'a> {
    grads: &'a GradientsParams,
    out: Vec<f32>,
}

#[cfg(test)]
impl ModuleVisitor for Collect<'_> {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        let g = self
            .grads
            .get::<D>(param.id)
            .expect("every parameter has a gradient");
        self.out.extend(
            g.into_data()
                .convert::<f32>()
                .try_into_vec::<f32>()
                .unwrap(),
        );
    }
}

/// Every parameter's gradient of `module` in `grads`, in the order of its parameters: what the
/// tests compare the hand-written gradients with.
#[cfg(test)]
pub(crate) fn gradients_of<M: Module>(module: &M, grads: &mut burn::tensor::Gradients) -> Vec<f32> {
    let g = GradientsParams::from_module(grads, module);
    let mut c = Collect {
        grads: &g,
        out: Vec::new(),
    };
    module.visit(&mut c);
    c.out
}

/// Each value of `got` within 1e-4 of the largest of `want` (plus 1e-6) of its own: how the
/// tests hold a hand-written value or gradient to burn's.
#[cfg(test)]
pub(crate) fn assert_close(what: &str, got: &[f32], want: &[f32]) {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    let scale = want.iter().fold(0.0f32, |m, x| m.max(x.abs()));
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        assert!(
            (g - w).abs() <= 1e-4 * scale + 1e-6,
            "{what}[{i}]: {g} vs burn's {w}"
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::Backend;
    use crate::nets::Critic;
    use burn::tensor::TensorData;
    use rand::SeedableRng;

    #[test]
    fn global_norm_clipping() {
        let device = Backend::Flex.device();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
        let critic = Critic::new(3, &[8], &mut rng, &device);
        let x = Tensor::<2>::from_data(
            TensorData::new(vec![1.0f32, 2.0, -3.0, 0.5, 0.1, 0.2], [2, 3]),
            &device,
        );
        let loss = critic.value(x).sum().mul_scalar(100.0);
        let mut grads = loss.backward();
        let g = GradientsParams::from_module(&mut grads, &critic);
        let mut sq = SquaredNorms {
            grads: &g,
            total: None,
        };
        critic.visit(&mut sq);
        let norm = sq.norm();
        assert!(norm > 1.0);
        let (clipped, reported) = clip_module_global_norm(g, &critic, norm / 4.0);
        assert!((reported - norm).abs() < 1e-9 * norm);
        let mut sq = SquaredNorms {
            grads: &clipped,
            total: None,
        };
        critic.visit(&mut sq);
        assert!((sq.norm() - norm / 4.0).abs() < 1e-4 * norm);
        // Below the limit nothing changes.
        let (same, _) = clip_module_global_norm(clipped, &critic, norm);
        let mut sq = SquaredNorms {
            grads: &same,
            total: None,
        };
        critic.visit(&mut sq);
        assert!((sq.norm() - norm / 4.0).abs() < 1e-4 * norm);
    }
}
