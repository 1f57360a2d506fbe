//! Adam on a flat parameter vector, the formula of burn's `Adam` (β₁ = 0.9, β₂ = 0.999,
//! bias-corrected, ε added to √v̂ as burn adds it), and clipping by the global norm.

/// β₁, the first moment's decay.
pub const BETA_1: f32 = 0.9;
/// β₂, the second moment's decay.
pub const BETA_2: f32 = 0.999;

/// The moments of every parameter and the number of steps taken.
#[derive(Debug, Clone, PartialEq)]
pub struct Adam {
    /// ε of the denominator.
    pub epsilon: f32,
    /// Steps taken.
    pub steps: u32,
    /// First moments, one per parameter.
    pub first: Vec<f32>,
    /// Second moments, one per parameter.
    pub second: Vec<f32>,
}

impl Adam {
    /// Fresh moments for `len` parameters.
    pub fn new(len: usize, epsilon: f32) -> Self {
        Self {
            epsilon,
            steps: 0,
            first: vec![0.0; len],
            second: vec![0.0; len],
        }
    }

    /// One step of rate `lr` on `params` with gradients `grads` (same length):
    /// m ← β₁m + (1 − β₁)g, v ← β₂v + (1 − β₂)g², p ← p − lr·m·c / (√v + ε·√(1 − β₂ᵗ)) with
    /// c = √(1 − β₂ᵗ) / (1 − β₁ᵗ), which is p − lr·m̂ / (√v̂ + ε).
    pub fn step(&mut self, lr: f64, params: &mut [f32], grads: &[f32]) {
        self.steps += 1;
        let t = self.steps as i32;
        let correction_2 = (1.0 - BETA_2.powi(t)).sqrt();
        let factor = correction_2 / (1.0 - BETA_1.powi(t));
        let eps = self.epsilon * correction_2;
        let lr = lr as f32;
        let moments = self.first.iter_mut().zip(self.second.iter_mut());
        for ((p, g), (m, v)) in params.iter_mut().zip(grads).zip(moments) {
            *m = *m * BETA_1 + g * (1.0 - BETA_1);
            *v = *v * BETA_2 + g * g * (1.0 - BETA_2);
            *p -= lr * (*m * factor / (v.sqrt() + eps));
        }
    }
}

/// The global norm of several gradient vectors together, √Σg².
pub fn global_norm(parts: &[&[f32]]) -> f64 {
    parts
        .iter()
        .flat_map(|p| p.iter())
        .map(|&g| g as f64 * g as f64)
        .sum::<f64>()
        .sqrt()
}

/// Scales the gradients so that their global norm is at most `max_norm` (by
/// `max_norm / (norm + 1e-6)`, as the official MAPPO code), and returns the norm before.
pub fn clip_global_norm(parts: &mut [&mut [f32]], max_norm: f64) -> f64 {
    let norm = global_norm(&parts.iter().map(|p| &**p).collect::<Vec<_>>());
    if norm.is_finite() && norm > max_norm {
        let factor = (max_norm / (norm + 1e-6)) as f32;
        for g in parts.iter_mut().flat_map(|p| p.iter_mut()) {
            *g *= factor;
        }
    }
    norm
}

#[cfg(test)]
mod tests {
    use super::*;

    // Adam's first step moves each parameter by lr·sign(g) (up to ε): m̂ = g, v̂ = g².
    #[test]
    fn the_first_step_moves_by_the_learning_rate() {
        let mut adam = Adam::new(3, 1e-8);
        let mut p = vec![1.0f32, 2.0, 3.0];
        adam.step(0.1, &mut p, &[0.5, -4.0, 0.0]);
        assert!((p[0] - 0.9).abs() < 1e-6 && (p[1] - 2.1).abs() < 1e-6 && p[2] == 3.0);
    }

    #[test]
    fn clipping_brings_the_norm_down_to_the_limit() {
        let (mut a, mut b) = (vec![3.0f32], vec![4.0f32, 0.0]);
        let norm = clip_global_norm(&mut [&mut a, &mut b], 1.0);
        assert!((norm - 5.0).abs() < 1e-12);
        assert!((global_norm(&[&a, &b]) - 1.0).abs() < 1e-5);
        let again = clip_global_norm(&mut [&mut a, &mut b], 2.0);
        assert!((again - 1.0).abs() < 1e-5 && (a[0] - 0.6).abs() < 1e-5);
    }
}
