//! Generalized advantage estimation that tells a terminal state from a time limit.

/// One step of a trajectory for GAE.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaeStep {
    /// Reward received after the step.
    pub reward: f64,
    /// V(s_t), de-normalized.
    pub value: f64,
    /// Whether s_{t+1} is terminal (no bootstrap).
    pub terminated: bool,
    /// Whether the trajectory was cut by a time limit after this step (bootstrap from
    /// `next_value`, but do not carry advantages across the cut).
    pub truncated: bool,
    /// V(s_{t+1}), de-normalized; used when the step is not terminal.
    pub next_value: f64,
}

/// Advantages and returns (advantage + value) of one trajectory, in order.
///
/// δ_t = r_t + γ (1 − term_t) V(s_{t+1}) − V(s_t);
/// A_t = δ_t + γ λ (1 − term_t)(1 − trunc_t) A_{t+1}.
pub fn gae(steps: &[GaeStep], gamma: f64, lambda: f64) -> (Vec<f64>, Vec<f64>) {
    let mut adv = vec![0.0; steps.len()];
    let mut next_adv = 0.0;
    for (t, s) in steps.iter().enumerate().rev() {
        let bootstrap = if s.terminated { 0.0 } else { s.next_value };
        let delta = s.reward + gamma * bootstrap - s.value;
        let carry = if s.terminated || s.truncated {
            0.0
        } else {
            next_adv
        };
        next_adv = delta + gamma * lambda * carry;
        adv[t] = next_adv;
    }
    let returns = adv.iter().zip(steps).map(|(a, s)| a + s.value).collect();
    (adv, returns)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn step(reward: f64, value: f64, next_value: f64) -> GaeStep {
        GaeStep {
            reward,
            value,
            terminated: false,
            truncated: false,
            next_value,
        }
    }

    // Hand-worked, γ = 0.9, λ = 0.5, three steps, the last truncated with V(s₃) = 4:
    // δ₂ = 3 + 0.9·4 − 2.5 = 4.1                  → A₂ = 4.1
    // δ₁ = 2 + 0.9·2.5 − 1.5 = 2.75               → A₁ = 2.75 + 0.45·4.1 = 4.595
    // δ₀ = 1 + 0.9·1.5 − 1.0 = 1.35               → A₀ = 1.35 + 0.45·4.595 = 3.41775
    #[test]
    fn three_steps_with_truncation() {
        let mut s = vec![
            step(1.0, 1.0, 1.5),
            step(2.0, 1.5, 2.5),
            step(3.0, 2.5, 4.0),
        ];
        s[2].truncated = true;
        let (adv, ret) = gae(&s, 0.9, 0.5);
        let want = [3.41775, 4.595, 4.1];
        for (a, w) in adv.iter().zip(want) {
            assert!((a - w).abs() < 1e-12, "{adv:?}");
        }
        assert!((ret[0] - 4.41775).abs() < 1e-12);
    }

    // Same, but the last step terminal: δ₂ = 3 − 2.5 = 0.5, A₁ = 2.75 + 0.45·0.5 = 2.975,
    // A₀ = 1.35 + 0.45·2.975 = 2.68875.
    #[test]
    fn terminal_does_not_bootstrap() {
        let mut s = vec![
            step(1.0, 1.0, 1.5),
            step(2.0, 1.5, 2.5),
            step(3.0, 2.5, 4.0),
        ];
        s[2].terminated = true;
        let (adv, _) = gae(&s, 0.9, 0.5);
        assert!((adv[2] - 0.5).abs() < 1e-12);
        assert!((adv[1] - 2.975).abs() < 1e-12);
        assert!((adv[0] - 2.68875).abs() < 1e-12);
    }

    // A truncation in the middle stops the advantage from flowing back across it.
    #[test]
    fn truncation_cuts_the_trace() {
        let mut s = vec![step(1.0, 0.0, 0.0), step(5.0, 0.0, 0.0)];
        s[0].truncated = true;
        let (adv, _) = gae(&s, 0.9, 1.0);
        assert_eq!(adv, vec![1.0, 5.0]);
    }
}
