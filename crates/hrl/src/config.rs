//! Training settings of H-MAPPO (Table II of the paper plus the choices it leaves open), one
//! `validate` naming each bad field.

use serde::{Deserialize, Serialize};

use crate::backend::Backend;
use crate::error::{HrlError, Result};
use crate::maddpg::config::MaddpgConfig;
use crate::ppo::PpoConfig;

/// The learner a run trains.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algo {
    /// The paper's dual-timescale H-MAPPO (central AUV's PPO + AUVs' MAPPO).
    #[default]
    Hmappo,
    /// The flat MADDPG baseline.
    Maddpg,
}

impl Algo {
    /// The name used in configs, checkpoints and evaluation tables.
    pub fn name(self) -> &'static str {
        match self {
            Algo::Hmappo => "hmappo",
            Algo::Maddpg => "maddpg",
        }
    }
}

impl std::str::FromStr for Algo {
    type Err = String;

    fn from_str(s: &str) -> std::result::Result<Self, Self::Err> {
        match s {
            "hmappo" => Ok(Algo::Hmappo),
            "maddpg" => Ok(Algo::Maddpg),
            other => Err(format!(
                "unknown algo `{other}` (expected hmappo or maddpg)"
            )),
        }
    }
}

/// Everything the trainer needs besides the scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// The learner.
    pub algo: Algo,
    /// Episodes to train (Table II: 2000).
    pub episodes: usize,
    /// Seed of the run: networks, environments and sampling all derive from it.
    pub seed: u64,
    /// Environments run in lockstep (one batched policy call per slice for all of them).
    pub num_envs: usize,
    /// Discount γ (Table II: 0.99), both levels.
    pub gamma: f64,
    /// GAE λ (Table II: 0.95), both levels.
    pub gae_lambda: f64,
    /// Burn backend.
    pub backend: Backend,
    /// Hidden widths of every actor.
    pub actor_hidden: Vec<usize>,
    /// Hidden widths of every critic.
    pub critic_hidden: Vec<usize>,
    /// Initial log σ of the AUVs' Gaussian policy on the three thrust components.
    pub log_std_init: f64,
    /// Initial log σ of the AUVs' Gaussian policy on the (raw, log-scale) transmit power.
    pub power_log_std_init: f64,
    /// Write a checkpoint every this many episodes (and at the end).
    pub checkpoint_every: usize,
    /// Train the central AUV every this many collected slots (Table II's batch size (c) read
    /// as an update period: 16); 0 trains it once, after the episodes of each round. Measured
    /// on the paper scenario, 0 learns better (see `docs/ALGORITHMS.md`).
    pub high_update_slots: usize,
    /// PPO of the central AUV; its minibatch is Table II's batch size (c), 16 slots.
    pub high: PpoConfig,
    /// MAPPO of the AUVs; its minibatch is Table II's batch size (AUV), 512 slices.
    pub low: PpoConfig,
    /// The MADDPG baseline (used when `algo = "maddpg"`).
    pub maddpg: MaddpgConfig,
}

impl Default for TrainConfig {
    fn default() -> Self {
        Self {
            algo: Algo::Hmappo,
            episodes: 2000,
            seed: 1,
            num_envs: 8,
            gamma: 0.99,
            gae_lambda: 0.95,
            backend: Backend::Flex,
            actor_hidden: vec![64, 64],
            critic_hidden: vec![64, 64],
            log_std_init: -2.5,
            power_log_std_init: -1.0,
            checkpoint_every: 100,
            high_update_slots: 0,
            high: PpoConfig {
                minibatch: 16,
                epochs: 5,
                entropy_coef: 0.01,
                ..PpoConfig::default()
            },
            low: PpoConfig {
                minibatch: 512,
                epochs: 5,
                entropy_coef: 0.0,
                ..PpoConfig::default()
            },
            maddpg: MaddpgConfig::default(),
        }
    }
}

fn bad(field: &str, reason: String) -> HrlError {
    HrlError::InvalidConfig {
        field: field.to_string(),
        reason,
    }
}

fn check_ppo(prefix: &str, p: &PpoConfig) -> Result<()> {
    let f = |name: &str| format!("{prefix}.{name}");
    for (name, v) in [
        ("lr_actor", p.lr_actor),
        ("lr_critic", p.lr_critic),
        ("clip", p.clip),
        ("value_clip", p.value_clip),
        ("max_grad_norm", p.max_grad_norm),
        ("adam_eps", p.adam_eps),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(
                &f(name),
                format!("must be a finite number > 0, got {v}"),
            ));
        }
    }
    for (name, v) in [
        ("entropy_coef", p.entropy_coef),
        ("value_coef", p.value_coef),
    ] {
        if !(v.is_finite() && v >= 0.0) {
            return Err(bad(
                &f(name),
                format!("must be a finite number >= 0, got {v}"),
            ));
        }
    }
    if p.epochs == 0 {
        return Err(bad(&f("epochs"), "must be >= 1".into()));
    }
    if p.minibatch == 0 {
        return Err(bad(&f("minibatch"), "must be >= 1".into()));
    }
    Ok(())
}

impl TrainConfig {
    /// Checks every field; the error names the first bad one (relative to the `train` table).
    pub fn validate(&self) -> Result<()> {
        if self.episodes == 0 {
            return Err(bad("episodes", "must be >= 1".into()));
        }
        if self.num_envs == 0 || self.num_envs > 1024 {
            return Err(bad(
                "num_envs",
                format!("must be in [1, 1024], got {}", self.num_envs),
            ));
        }
        for (name, v) in [("gamma", self.gamma), ("gae_lambda", self.gae_lambda)] {
            if !(0.0..=1.0).contains(&v) {
                return Err(bad(name, format!("must be in [0, 1], got {v}")));
            }
        }
        for (name, h) in [
            ("actor_hidden", &self.actor_hidden),
            ("critic_hidden", &self.critic_hidden),
        ] {
            if h.is_empty() || h.iter().any(|&w| w == 0 || w > 4096) {
                return Err(bad(
                    name,
                    format!("must list 1 or more widths in [1, 4096], got {h:?}"),
                ));
            }
        }
        for (name, v) in [
            ("log_std_init", self.log_std_init),
            ("power_log_std_init", self.power_log_std_init),
        ] {
            if !(v.is_finite() && (-10.0..=2.0).contains(&v)) {
                return Err(bad(name, format!("must be in [-10, 2], got {v}")));
            }
        }
        if self.checkpoint_every == 0 {
            return Err(bad("checkpoint_every", "must be >= 1".into()));
        }
        check_ppo("high", &self.high)?;
        check_ppo("low", &self.low)?;
        self.maddpg.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    // Table II, except the learning rates: 10× Table II's (see docs/ALGORITHMS.md).
    fn defaults_are_valid_and_follow_table_ii() {
        let c = TrainConfig::default();
        c.validate().unwrap();
        assert_eq!(
            (c.episodes, c.low.minibatch, c.high.minibatch),
            (2000, 512, 16)
        );
        assert_eq!(
            (c.low.lr_actor, c.low.lr_critic, c.gamma, c.gae_lambda),
            (3e-4, 5e-4, 0.99, 0.95)
        );
    }

    #[test]
    fn bad_fields_are_named() {
        let mut c = TrainConfig::default();
        c.low.lr_actor = f64::NAN;
        assert!(
            c.validate()
                .unwrap_err()
                .to_string()
                .contains("low.lr_actor")
        );
        let c = TrainConfig {
            num_envs: 0,
            ..TrainConfig::default()
        };
        assert!(c.validate().unwrap_err().to_string().contains("num_envs"));
    }
}
