//! Settings of the MADDPG baseline (the `[train.maddpg]` table), one `validate` naming each bad
//! field. The reference defaults (openai/maddpg: lr 1e-2, γ 0.95, batch 1024, buffer 1e6,
//! clip 0.5) are tuned for tiny particle worlds; the values here are ours, chosen for networks
//! of 64-64, a budget of 2000 episodes and actions that are residuals on the heuristic's (the
//! flight prior), and explained in `docs/ALGORITHMS.md`.

use serde::{Deserialize, Serialize};

use uwsim::validate::Checker;

use crate::learning_rates::LearningRates;
use crate::nets::MAX_HIDDEN_WIDTH;

/// MADDPG's hyperparameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MaddpgConfig {
    /// Adam step size of every actor.
    pub lr_actor: f64,
    /// Adam step size of every critic.
    pub lr_critic: f64,
    /// Discount γ of both decision levels (the reference value 0.95).
    pub gamma: f64,
    /// Soft-update rate τ of the target networks: θ' ← τ θ + (1 − τ) θ'.
    pub tau: f64,
    /// Transitions per gradient step of the slice-level (motion and power) learner.
    pub batch: usize,
    /// Transitions per gradient step of the slot-level (participation) learner.
    pub slot_batch: usize,
    /// Capacity of the slice-level replay buffer, transitions (one per environment and slice).
    pub buffer_slices: usize,
    /// Capacity of the slot-level replay buffer, transitions (one per environment and slot).
    pub buffer_slots: usize,
    /// Slice transitions collected before the first gradient step.
    pub warmup_slices: usize,
    /// Gradient steps of the slice-level learner after each slot (of all environments): per
    /// transition, the steps scale as this over `num_envs`.
    pub updates_per_slot: usize,
    /// Gradient steps of the slot-level learner after each slot.
    pub slot_updates_per_slot: usize,
    /// Standard deviation of the Gaussian exploration noise on the tanh outputs at episode 0.
    pub noise_start: f64,
    /// Standard deviation of the noise once annealed.
    pub noise_end: f64,
    /// Episodes over which the noise anneals linearly from `noise_start` to `noise_end`.
    pub noise_anneal_episodes: usize,
    /// The participation outputs' noise as a multiple of the slice outputs' (1: the same): with
    /// the flight prior the slice noise must stay small, while a team decision needs noise of
    /// the order of its tanh output to be explored.
    pub slot_noise_scale: f64,
    /// Global-norm clip of each network's gradient (the reference value 0.5).
    pub max_grad_norm: f64,
    /// Weight of the squared pre-tanh outputs in each actor's loss (keeps tanh unsaturated,
    /// as the reference code does).
    pub action_reg: f64,
    /// The regularizer's weight on the slice actors' first output, the transmit power, when set
    /// (`action_reg` otherwise): as H-MAPPO's `power_mean_reg`, a raw power of 0 is the
    /// geometric mean of the power range, at which an upload takes minutes. Left out of the
    /// written settings when unset.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub power_action_reg: Option<f64>,
    /// One actor and one critic per decision level, shared by all AUVs (each AUV's critic
    /// input put in its own order: its block first), instead of one of each per AUV. Left out
    /// of the written settings when false, so older runs keep their settings hash.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub share_parameters: bool,
    /// Hidden widths of MADDPG's critics when set (`train.critic_hidden` otherwise): each
    /// critic reads every AUV's observation and action, and with `share_parameters` one
    /// critic serves all AUVs. Left out of the written settings when unset.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub critic_hidden: Option<Vec<usize>>,
}

impl Default for MaddpgConfig {
    fn default() -> Self {
        Self {
            lr_actor: 1e-4,
            lr_critic: 1e-3,
            gamma: 0.95,
            tau: 0.01,
            batch: 256,
            slot_batch: 64,
            buffer_slices: 50_000,
            buffer_slots: 5_000,
            warmup_slices: 20_000,
            updates_per_slot: 8,
            slot_updates_per_slot: 8,
            noise_start: 0.1,
            noise_end: 0.02,
            noise_anneal_episodes: 1_500,
            slot_noise_scale: 3.0,
            max_grad_norm: 0.5,
            action_reg: 100.0,
            power_action_reg: None,
            share_parameters: false,
            critic_hidden: None,
        }
    }
}

impl LearningRates for MaddpgConfig {
    fn rates_mut(&mut self) -> [&mut f64; 2] {
        [&mut self.lr_actor, &mut self.lr_critic]
    }
}

impl MaddpgConfig {
    /// The exploration noise's standard deviation during `episode`.
    pub fn noise_std(&self, episode: usize) -> f64 {
        let progress = if self.noise_anneal_episodes == 0 {
            1.0
        } else {
            (episode as f64 / self.noise_anneal_episodes as f64).min(1.0)
        };
        self.noise_start + (self.noise_end - self.noise_start) * progress
    }

    /// Adds every bad field of the `maddpg` table to `c`, by its path inside `train`.
    pub fn check(&self, c: &mut Checker) {
        let f = |name: &str| format!("maddpg.{name}");
        for (name, v) in [
            ("lr_actor", self.lr_actor),
            ("lr_critic", self.lr_critic),
            ("max_grad_norm", self.max_grad_norm),
        ] {
            c.positive(&f(name), v);
        }
        if let Some(h) = &self.critic_hidden {
            c.counts_within(&f("critic_hidden"), h, 1, MAX_HIDDEN_WIDTH);
        }
        c.within(&f("gamma"), self.gamma, 0.0, 1.0);
        c.within(&f("tau"), self.tau, 0.0, 1.0);
        for (name, v) in [
            ("noise_start", self.noise_start),
            ("noise_end", self.noise_end),
            ("action_reg", self.action_reg),
            ("slot_noise_scale", self.slot_noise_scale),
            ("power_action_reg", self.power_action_reg.unwrap_or(0.0)),
        ] {
            c.non_negative(&f(name), v);
        }
        let sizes = [
            ("batch", self.batch),
            ("slot_batch", self.slot_batch),
            ("buffer_slices", self.buffer_slices),
            ("buffer_slots", self.buffer_slots),
        ];
        for (name, v) in sizes {
            c.count_within(&f(name), v, 1, 10_000_000);
        }
        if self.batch > self.buffer_slices {
            let limit = self.buffer_slices;
            c.fail(
                &f("batch"),
                format!("must not exceed buffer_slices ({limit})"),
            );
        }
        if self.slot_batch > self.buffer_slots {
            let limit = self.buffer_slots;
            c.fail(
                &f("slot_batch"),
                format!("must not exceed buffer_slots ({limit})"),
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_anneals_linearly_then_holds() {
        let c = MaddpgConfig::default();
        assert_eq!(c.noise_std(0), 0.1);
        assert!((c.noise_std(750) - 0.06).abs() < 1e-12);
        assert!((c.noise_std(5000) - 0.02).abs() < 1e-12);
    }

    fn issues(c: &MaddpgConfig) -> String {
        let mut k = Checker::default();
        c.check(&mut k);
        uwsim::validate::describe(&k.into_issues(), "")
    }

    #[test]
    fn bad_fields_are_named() {
        assert_eq!(issues(&MaddpgConfig::default()), "");
        let c = MaddpgConfig {
            tau: 1.5,
            batch: 100_000,
            power_action_reg: Some(-1.0),
            ..MaddpgConfig::default()
        };
        let e = issues(&c);
        assert!(
            e.contains("maddpg.tau")
                && e.contains("maddpg.batch")
                && e.contains("maddpg.power_action_reg"),
            "{e}"
        );
    }
}
