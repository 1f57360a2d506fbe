//! Training settings of H-MAPPO (Table II of the paper plus the choices it leaves open), one
//! `validate` naming each bad field.

pub mod maddpg;

use serde::{Deserialize, Serialize};

use crate::action::FlightPrior;
use crate::backend::Backend;
use crate::critic_input::CriticInput;
use crate::power_std::PowerStd;
use crate::selector::SelectorNet;
use crate::team_prior::TeamPrior;
use uwsim::validate::Checker;

use crate::error::{HrlError, Result};
use crate::nets::MAX_HIDDEN_WIDTH;
use crate::ppo::PpoConfig;
use maddpg::MaddpgConfig;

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
    /// Threads of the run (0: one per core of the machine). Results do not depend on it: the
    /// update's shards and the environments' steps are combined in a fixed order.
    pub threads: usize,
    /// Hidden widths of every actor.
    pub actor_hidden: Vec<usize>,
    /// Hidden widths of every critic.
    pub critic_hidden: Vec<usize>,
    /// What the AUVs' raw actions are added to: nothing (the paper's formulation) or the
    /// heuristic's action, of which the policy learns a residual (see `docs/ALGORITHMS.md`).
    /// Both learners use it.
    pub low_prior: FlightPrior,
    /// What the central AUV's selection starts from: nothing (the paper's formulation) or the
    /// heuristic's team, which the selector sees and its logits are offset towards (see
    /// `docs/ALGORITHMS.md`).
    pub high_prior: TeamPrior,
    /// The logit offset of the team prior (σ(2) ≈ 0.88: an untrained selector keeps each of the
    /// heuristic's choices with that probability).
    pub high_prior_logit: f64,
    /// H-MAPPO only: the shape of the central AUV's selector network, one network over the
    /// whole observation (`"joint"`, the default) or one shared by the AUVs, each AUV's logit
    /// from its own row (`"per_auv"`, or `"per_auv_ranked"` with the AUV's ranks in the fleet;
    /// see `crate::selector`), or the joint network choosing a
    /// team size (`"team_size"`, H-MAPPO only). MADDPG has no central AUV and ignores the
    /// joint and per-AUV shapes: its participation actors read one AUV's view each already. Left out of the
    /// written settings when joint, so that runs from before the setting keep their settings
    /// hash and resume.
    #[serde(skip_serializing_if = "SelectorNet::is_joint")]
    pub high_selector: SelectorNet,
    /// H-MAPPO only: what the AUVs' centralized critic reads, every AUV's observation
    /// concatenated with the agent's one-hot id (`"concat"`, the paper's and the default) or the
    /// agent's own observation with the mean and max of its teammates' (`"pooled"`, a width
    /// that does not grow with the fleet; see `crate::critic_input`). Left out of the
    /// written settings when concat.
    #[serde(skip_serializing_if = "CriticInput::is_concat")]
    pub critic: CriticInput,
    /// Initial log σ of the AUVs' Gaussian policy on the three thrust components.
    pub log_std_init: f64,
    /// Initial log σ of the AUVs' Gaussian policy on the (raw, log-scale) transmit power.
    pub power_log_std_init: f64,
    /// H-MAPPO only: the power's log σ a learned number (`"parameter"`, the default) or that
    /// number plus an output of the actor's network, state by state (`"state"`; `"all"`: every
    /// column's; see `crate::power_std`). Left out of the written settings when `"parameter"`.
    #[serde(skip_serializing_if = "PowerStd::is_parameter")]
    pub power_std: PowerStd,
    /// H-MAPPO without a flight prior only: the environment reads tanh of each raw action
    /// component (the policy a tanh-squashed Gaussian, as TorchRL's and BenchMARL's) rather than
    /// the component clipped to [−1, 1]. PPO's ratio is that of the stored raw sample, whose
    /// squashing Jacobian cancels. Left out of the written settings when false.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub low_tanh: bool,
    /// H-MAPPO only: the AUVs' actor and critic read each observation feature shifted by its
    /// running mean and divided by its running standard deviation, clipped to ±10, as
    /// Stable-Baselines3's `VecNormalize` (`crate::obs_norm`); the statistics are kept in the
    /// checkpoint. Left out of the written settings when false.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub low_obs_norm: bool,
    /// Write a checkpoint every this many episodes (and at the end).
    pub checkpoint_every: usize,
    /// Evaluate the greedy policy every this many episodes (and at the end) on the run's fixed
    /// evaluation episodes, a row of `evals.csv` each time; 0: never.
    pub eval_every: usize,
    /// Episodes of each evaluation during training (the same episodes every time, seeded apart
    /// from the training episodes).
    pub eval_episodes: usize,
    /// Keep, beside the last checkpoint, the checkpoint of the evaluation point of highest η
    /// (`best/` in the run folder, rewritten whenever an evaluation beats every earlier one):
    /// model selection on the run's evaluation episodes, which are seeded apart from those of
    /// `hmappo eval`. A run folder's policy is then that one (`hmappo eval`, sweeps); its
    /// `checkpoint/` stays the last, which `--resume` continues. Needs `eval_every` > 0. Left out
    /// of the written settings when false.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub keep_best: bool,
    /// The covert share an evaluation must reach to be kept as the best (read with
    /// `keep_best`): the best is the highest η among the evaluations at or above it, so that a
    /// louder policy that breaches more is not taken for a better one; while none reaches it,
    /// the run's policy is its last checkpoint. Left out of the written settings at its
    /// default, 0.99.
    #[serde(skip_serializing_if = "is_default_best_covert_floor")]
    pub best_covert_floor: f64,
    /// Where the learner's learning rates end (both PPO levels of H-MAPPO, or MADDPG's actors
    /// and critics): they fall linearly from their configured values at episode 0 to this
    /// fraction of them at the last of `episodes` (1: constant, as Table II gives them). A
    /// resumed run continues the same schedule.
    pub lr_end_fraction: f64,
    /// H-MAPPO only: whether an AUV's trajectory of a slot ends when it has delivered (false:
    /// it runs to the slot's end). Once delivered, an AUV's actions change nothing; with this on,
    /// its later slices are not trained on, and the rewards it still gets there (the team's η
    /// bonus of the last slice) are added to its last row, discounted by γ per slice, so every
    /// row's return is the same sum as before. MAPPO's "active masks" do the like for agents
    /// that have left the game. Left out of the written settings when false, so that runs from
    /// before the setting keep their settings hash and resume.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub end_at_delivery: bool,
    /// H-MAPPO only: how many of the `num_envs` environments fly the AUVs' mean action (as
    /// evaluation does) instead of a sampled one. Their slices train nothing at the low level;
    /// their slots train the central AUV as every environment's do, so that it learns the value
    /// of a team in the fleet its greedy policy will fly, not in one that exploration noise
    /// drains faster. 0: every environment samples (left out of the written settings then).
    #[serde(skip_serializing_if = "is_zero")]
    pub greedy_flight_envs: usize,
    /// The episodes at the start of a run in which the central AUV sends the heuristic's team
    /// (`uwsim::heuristic::heuristic_selection`) and does not learn, while the AUVs learn to fly
    /// those teams; from then on its own selector sends and learns, on a flight that works (a
    /// curriculum across the two timescales). H-MAPPO's selector and MADDPG's slot learner
    /// alike: MADDPG stores no slot transition in it. 0: none (left out of the written settings
    /// then).
    #[serde(skip_serializing_if = "is_zero")]
    pub high_warmup_episodes: usize,
    /// Covertness as a constraint (ours): the step of the multiplier λ on the AUVs' breach terms
    /// (`scenario.reward.breach_penalty` and `excess_penalty` are scaled by λ, which starts at
    /// 1). After each round λ ← max(0, λ + covert_dual_lr · (covert_target − the round's covert
    /// share of slices)): dual ascent on the Lagrangian of the paper's constraint D ≤ 2ε², as
    /// PPO-Lagrangian does, so that each scenario finds the penalty its flight needs. 0: off,
    /// the penalties as the scenario sets them (left out of the written settings then).
    #[serde(skip_serializing_if = "is_zero_f64")]
    pub covert_dual_lr: f64,
    /// The covert share of slices the multiplier aims at (read with `covert_dual_lr` > 0; left
    /// out of the written settings at its default, 0.995).
    #[serde(skip_serializing_if = "is_default_covert_target")]
    pub covert_target: f64,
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
            num_envs: 32,
            gamma: 0.99,
            gae_lambda: 0.95,
            backend: Backend::Flex,
            threads: 0,
            actor_hidden: vec![64, 64],
            critic_hidden: vec![64, 64],
            low_prior: FlightPrior::Heuristic,
            high_prior: TeamPrior::Heuristic,
            high_prior_logit: 2.0,
            high_selector: SelectorNet::Joint,
            critic: CriticInput::Concat,
            log_std_init: -2.5,
            power_log_std_init: -1.0,
            power_std: PowerStd::Parameter,
            low_tanh: false,
            low_obs_norm: false,
            checkpoint_every: 100,
            eval_every: 100,
            eval_episodes: 50,
            keep_best: false,
            best_covert_floor: DEFAULT_BEST_COVERT_FLOOR,
            lr_end_fraction: 0.0,
            end_at_delivery: false,
            greedy_flight_envs: 0,
            high_warmup_episodes: 0,
            covert_dual_lr: 0.0,
            covert_target: DEFAULT_COVERT_TARGET,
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
                mean_reg: 3.0,
                power_mean_reg: Some(10.0),
                ..PpoConfig::default()
            },
            maddpg: MaddpgConfig::default(),
        }
    }
}

/// Whether a count is zero (a setting left out of the written settings at its default).
fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// Whether a weight is zero (a setting left out of the written settings at its default).
fn is_zero_f64(x: &f64) -> bool {
    *x == 0.0
}

/// The covert share a kept best evaluation reaches unless `train.best_covert_floor` says
/// otherwise.
pub const DEFAULT_BEST_COVERT_FLOOR: f64 = 0.99;

/// Whether `train.best_covert_floor` is at its default.
fn is_default_best_covert_floor(x: &f64) -> bool {
    *x == DEFAULT_BEST_COVERT_FLOOR
}

/// The covert share the multiplier aims at unless `train.covert_target` says otherwise.
pub const DEFAULT_COVERT_TARGET: f64 = 0.995;

/// Whether `train.covert_target` is at its default.
fn is_default_covert_target(x: &f64) -> bool {
    *x == DEFAULT_COVERT_TARGET
}

/// Checks one PPO table (`prefix` is `high` or `low`).
fn check_ppo(c: &mut Checker, prefix: &str, p: &PpoConfig) {
    let f = |name: &str| format!("{prefix}.{name}");
    for (name, v) in [
        ("lr_actor", p.lr_actor),
        ("lr_critic", p.lr_critic),
        ("clip", p.clip),
        ("value_clip", p.value_clip),
        ("max_grad_norm", p.max_grad_norm),
        ("adam_eps", p.adam_eps),
    ] {
        c.positive(&f(name), v);
    }
    c.non_negative(&f("entropy_coef"), p.entropy_coef);
    c.non_negative(&f("value_coef"), p.value_coef);
    c.non_negative(&f("mean_reg"), p.mean_reg);
    c.count_at_least(&f("epochs"), p.epochs, 1);
    c.count_at_least(&f("minibatch"), p.minibatch, 1);
    if let Some(least) = p.min_minibatches {
        c.count_at_least(&f("min_minibatches"), least, 1);
    }
}

impl TrainConfig {
    /// The initial log σ of each raw action dimension: power first, then the three thrust
    /// components.
    pub fn log_std_per_action(&self) -> Vec<f64> {
        let mut per = vec![self.log_std_init; crate::action::ACTION_DIM];
        per[0] = self.power_log_std_init;
        per
    }

    /// Checks every field and reports every bad one at once, by its path inside the `train`
    /// table.
    pub fn validate(&self) -> Result<()> {
        let mut c = Checker::default();
        self.check(&mut c);
        self.maddpg.check(&mut c);
        let issues = c.into_issues();
        if issues.is_empty() {
            Ok(())
        } else {
            Err(HrlError::InvalidConfig(issues))
        }
    }

    /// The threads a run uses: `threads`, or one per core when it is 0.
    pub fn thread_count(&self) -> usize {
        match self.threads {
            0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
            n => n,
        }
    }

    /// The hidden widths of the learner's critics: MADDPG's own (`maddpg.critic_hidden`)
    /// when the learner is MADDPG and they are set, `critic_hidden` otherwise.
    pub fn learner_critic_hidden(&self) -> &[usize] {
        match (&self.algo, &self.maddpg.critic_hidden) {
            (Algo::Maddpg, Some(h)) => h,
            _ => &self.critic_hidden,
        }
    }

    /// The factor on the learner's learning rates for an update at `episode`: 1 at episode
    /// 0, falling linearly to `lr_end_fraction` at the last episode.
    pub fn lr_scale(&self, episode: usize) -> f64 {
        let last = self.episodes.saturating_sub(1).max(1) as f64;
        let progress = (episode as f64 / last).min(1.0);
        1.0 - (1.0 - self.lr_end_fraction) * progress
    }

    fn check(&self, c: &mut Checker) {
        c.count_at_least("episodes", self.episodes, 1);
        c.count_within("num_envs", self.num_envs, 1, 1024);
        c.count_within("threads", self.threads, 0, 1024);
        c.within("gamma", self.gamma, 0.0, 1.0);
        c.within("gae_lambda", self.gae_lambda, 0.0, 1.0);
        for (name, h) in [
            ("actor_hidden", &self.actor_hidden),
            ("critic_hidden", &self.critic_hidden),
        ] {
            c.counts_within(name, h, 1, MAX_HIDDEN_WIDTH);
        }
        c.within("log_std_init", self.log_std_init, -10.0, 2.0);
        c.within("power_log_std_init", self.power_log_std_init, -10.0, 2.0);
        c.within("high_prior_logit", self.high_prior_logit, 0.0, 20.0);
        c.count_at_least("checkpoint_every", self.checkpoint_every, 1);
        c.count_within("eval_episodes", self.eval_episodes, 1, 100_000);
        if self.keep_best && self.eval_every == 0 {
            c.fail(
                "keep_best",
                "selects by the evaluations during training, and train.eval_every = 0 makes none",
            );
        }
        c.within("lr_end_fraction", self.lr_end_fraction, 0.0, 1.0);
        c.within("covert_dual_lr", self.covert_dual_lr, 0.0, 1e4);
        c.within("covert_target", self.covert_target, 0.0, 1.0);
        c.within("best_covert_floor", self.best_covert_floor, 0.0, 1.0);
        check_ppo(c, "high", &self.high);
        check_ppo(c, "low", &self.low);
        if let Some(w) = self.low.power_mean_reg {
            c.non_negative("low.power_mean_reg", w);
        }
        if self.high.power_mean_reg.is_some() {
            c.fail(
                "high.power_mean_reg",
                "the central AUV's choices have no transmit power; set it in [train.low]",
            );
        }
        if self.high_selector.is_per_auv() && self.high_prior != TeamPrior::None {
            c.fail(
                "high_selector",
                "\"per_auv\" and \"per_auv_ranked\" take no team prior (set high_prior = \"none\")",
            );
        }
        c.count_within(
            "greedy_flight_envs",
            self.greedy_flight_envs,
            0,
            self.num_envs,
        );
        if self.high_warmup_episodes > 0 && self.high_warmup_episodes >= self.episodes {
            c.fail(
                "high_warmup_episodes",
                "must be below train.episodes, or the central AUV never learns",
            );
        }
        self.check_hmappo_only(c);
    }

    /// Refuses, naming each field, the settings only H-MAPPO reads when the learner is MADDPG
    /// (and the squash with a flight prior).
    fn check_hmappo_only(&self, c: &mut Checker) {
        if self.greedy_flight_envs > 0 && self.algo == Algo::Maddpg {
            c.fail(
                "greedy_flight_envs",
                "splits H-MAPPO's environments; MADDPG explores with its own noise (algo = \"hmappo\")",
            );
        }
        if !self.critic.is_concat() && self.algo == Algo::Maddpg {
            c.fail(
                "critic",
                "\"pooled\" is H-MAPPO's critic; MADDPG's critics read the joint observation and actions (algo = \"hmappo\")",
            );
        }
        if !self.power_std.is_parameter() && self.algo == Algo::Maddpg {
            c.fail(
                "power_std",
                "\"state\" shapes H-MAPPO's Gaussian policy; MADDPG's actors are deterministic (algo = \"hmappo\")",
            );
        }
        if self.low_tanh && (self.algo == Algo::Maddpg || self.low_prior != FlightPrior::None) {
            c.fail(
                "low_tanh",
                "squashes H-MAPPO's whole raw action: it needs algo = \"hmappo\" and low_prior = \"none\" (a residual on the heuristic's action is added, not squashed)",
            );
        }
        if self.low_obs_norm && self.algo == Algo::Maddpg {
            c.fail(
                "low_obs_norm",
                "normalizes the observations H-MAPPO's AUVs read; MADDPG's networks read them as they are (algo = \"hmappo\")",
            );
        }
        if self.high_selector.is_team_size() && self.algo == Algo::Maddpg {
            c.fail(
                "high_selector",
                "\"team_size\" is H-MAPPO's selector; MADDPG's central AUV chooses AUVs (algo = \"hmappo\")",
            );
        }
        if self.end_at_delivery && self.algo == Algo::Maddpg {
            c.fail(
                "end_at_delivery",
                "ends H-MAPPO's trajectories; MADDPG stores transitions, not trajectories (algo = \"hmappo\")",
            );
        }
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

    // MADDPG's own critic widths apply to MADDPG alone; unset, both learners use the shared ones.
    #[test]
    fn maddpg_critic_widths_apply_to_maddpg_alone() {
        let mut c = TrainConfig::default();
        c.maddpg.critic_hidden = Some(vec![128, 128]);
        assert_eq!(c.learner_critic_hidden(), &[64, 64]);
        c.algo = Algo::Maddpg;
        assert_eq!(c.learner_critic_hidden(), &[128, 128]);
        c.maddpg.critic_hidden = None;
        assert_eq!(c.learner_critic_hidden(), &[64, 64]);
    }

    #[test]
    fn the_learning_rates_fall_linearly_to_the_end_fraction() {
        let c = TrainConfig {
            episodes: 101,
            lr_end_fraction: 0.2,
            ..TrainConfig::default()
        };
        let scales = [0, 50, 100, 200].map(|e| c.lr_scale(e));
        for (got, want) in scales.iter().zip([1.0, 0.6, 0.2, 0.2]) {
            assert!((got - want).abs() < 1e-12, "{scales:?}");
        }
        let constant = TrainConfig {
            lr_end_fraction: 1.0,
            ..TrainConfig::default()
        };
        assert_eq!(constant.lr_scale(1999), 1.0);
    }

    /// Asserts that `c` is refused with an error naming every one of `needles`.
    fn assert_refused(c: &TrainConfig, needles: &[&str]) {
        let e = c.validate().unwrap_err().to_string();
        assert!(needles.iter().all(|n| e.contains(n)), "{needles:?}: {e}");
    }

    #[test]
    fn bad_fields_are_named() {
        let mut c = TrainConfig::default();
        c.low.lr_actor = f64::NAN;
        assert_refused(&c, &["low.lr_actor"]);
        let c = TrainConfig {
            num_envs: 0,
            episodes: 0,
            ..TrainConfig::default()
        };
        assert_refused(&c, &["num_envs", "episodes"]);
        let c = TrainConfig {
            lr_end_fraction: 1.5,
            ..TrainConfig::default()
        };
        assert_refused(&c, &["lr_end_fraction"]);
        let c = TrainConfig {
            keep_best: true,
            eval_every: 0,
            best_covert_floor: 1.5,
            ..TrainConfig::default()
        };
        assert_refused(&c, &["keep_best", "eval_every", "best_covert_floor"]);
        let mut c = TrainConfig::default();
        c.low.min_minibatches = Some(0);
        assert_refused(&c, &["low.min_minibatches"]);
        let mut c = TrainConfig::default();
        c.low.power_mean_reg = Some(-1.0);
        c.high.power_mean_reg = Some(1.0);
        assert_refused(&c, &["low.power_mean_reg", "high.power_mean_reg"]);
        let mut c = TrainConfig::default();
        c.maddpg.critic_hidden = Some(vec![]);
        assert_refused(&c, &["maddpg.critic_hidden"]);
        let c = TrainConfig {
            algo: Algo::Maddpg,
            end_at_delivery: true,
            low_obs_norm: true,
            ..TrainConfig::default()
        };
        assert_refused(&c, &["end_at_delivery", "low_obs_norm"]);
        let c = TrainConfig {
            algo: Algo::Maddpg,
            high_selector: SelectorNet::TeamSize,
            greedy_flight_envs: 2,
            ..TrainConfig::default()
        };
        assert_refused(&c, &["high_selector", "greedy_flight_envs"]);
        let c = TrainConfig {
            greedy_flight_envs: 33,
            ..TrainConfig::default()
        };
        assert_refused(&c, &["greedy_flight_envs"]);
        for algo in [Algo::Hmappo, Algo::Maddpg] {
            let c = TrainConfig {
                algo,
                high_warmup_episodes: 2000,
                ..TrainConfig::default()
            };
            assert_refused(&c, &["high_warmup_episodes", "below train.episodes"]);
        }
        for selector in [SelectorNet::PerAuv, SelectorNet::PerAuvRanked] {
            let c = TrainConfig {
                high_selector: selector,
                ..TrainConfig::default()
            };
            assert_refused(&c, &["high_selector", "high_prior"]);
            let c = TrainConfig {
                high_selector: selector,
                high_prior: TeamPrior::None,
                ..TrainConfig::default()
            };
            c.validate().unwrap();
        }
    }
}
