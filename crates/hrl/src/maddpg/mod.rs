//! MADDPG, the paper's flat baseline: no central AUV. At the start of each slot every AUV
//! decides on its own whether to join (a participation actor over its own slot view, trained
//! straight-through); then every slice each joined AUV sets its transmit power and thrust with
//! its own deterministic actor. Both decisions are learned by MADDPG ([`group`]) with
//! centralized critics, on the same environment and rewards as H-MAPPO: the slot decision on
//! the slot's high-level reward, the slice decisions on each AUV's low-level reward.

pub mod group;
pub mod replay;
mod step;
pub mod trainer;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use uwsim::{Env, HIGH_OBS_PER_AUV, HIGH_OBS_TASK, LOW_OBS_DIM, Scenario};

use crate::action::{ACTION_DIM, ActionMap, Actuator};
use crate::config::TrainConfig;
use crate::error::Result;
use crate::seed::{Stream, derive};
use crate::team_prior::TeamPrior;
use group::{AgentGroup, GroupShape};
use replay::TransitionShape;

/// Features of one AUV's slot view: its own block of the high-level observation (position,
/// energy, distances to the area and to Eve) and the task's block (area and slot clock).
pub const SLOT_OBS_DIM: usize = HIGH_OBS_PER_AUV + HIGH_OBS_TASK;

/// Both decision levels' networks.
#[derive(Clone)]
pub struct Maddpg {
    /// Participation: one ±1 decision per AUV and slot.
    pub slot: AgentGroup,
    /// Power and thrust: one 4-vector per joined AUV and slice.
    pub slice: AgentGroup,
    /// Raw-to-physical actions, with the run's flight prior.
    pub actuator: Actuator,
    /// What the participation outputs are offset towards.
    pub team_prior: TeamPrior,
    num_auvs: usize,
}

impl Maddpg {
    /// Fresh networks for `scenario`, initialized from `cfg.seed`.
    pub fn new(scenario: &Scenario, cfg: &TrainConfig) -> Self {
        let n = scenario.fleet.num_auvs;
        let mut rng = ChaCha8Rng::seed_from_u64(derive(cfg.seed, Stream::Init, 0));
        let shape = |obs_dim, action_dim, hard, prior_logit, power_first| GroupShape {
            transition: TransitionShape {
                agents: n,
                obs_dim,
                action_dim,
            },
            actor_hidden: cfg.actor_hidden.clone(),
            critic_hidden: cfg.learner_critic_hidden().to_vec(),
            hard,
            prior_logit,
            shared: cfg.maddpg.share_parameters,
            power_first,
        };
        let device = cfg.backend.device();
        let offset = cfg.high_prior.logit_offset(cfg.high_prior_logit);
        let slot_dim = slot_obs_dim(cfg.high_prior);
        Self {
            slot: AgentGroup::new(
                shape(slot_dim, 1, true, offset, false),
                &mut rng,
                device.clone(),
                "slot",
            ),
            slice: AgentGroup::new(
                shape(LOW_OBS_DIM, ACTION_DIM, false, 0.0, true),
                &mut rng,
                device,
                "slice",
            ),
            actuator: Actuator::new(ActionMap::new(scenario), cfg.low_prior),
            team_prior: cfg.high_prior,
            num_auvs: n,
        }
    }

    /// Number of AUVs N.
    pub fn num_auvs(&self) -> usize {
        self.num_auvs
    }

    /// Width of one AUV's slot view.
    pub fn slot_obs_dim(&self) -> usize {
        slot_obs_dim(self.team_prior)
    }

    /// Every AUV's slot view in `env`, `N × slot_obs_dim`: its own block of the high-level
    /// observation and the task's block, then (with the heuristic team prior) 1 when the
    /// heuristic's team holds the AUV, else 0.
    pub fn slot_views(&self, env: &Env) -> Vec<f32> {
        let n = self.num_auvs;
        let high_obs = env.high_observation();
        let task = &high_obs[n * HIGH_OBS_PER_AUV..];
        let prior = self.team_prior.team(env);
        let mut out = Vec::with_capacity(n * self.slot_obs_dim());
        for i in 0..n {
            out.extend_from_slice(&high_obs[i * HIGH_OBS_PER_AUV..(i + 1) * HIGH_OBS_PER_AUV]);
            out.extend_from_slice(task);
            if let Some(team) = &prior {
                out.push(f32::from(u8::from(team[i])));
            }
        }
        out
    }

    /// Each AUV's participation for the slot views of `envs` environments (`envs × N ×
    /// slot_obs_dim`), with `noise` (a standard deviation and its random source) added to the
    /// tanh outputs, or greedy when `None`. An AUV
    /// joins when its output is positive; when none does, the one with the largest output
    /// joins. Returns per environment the team and the ±1 actions taken.
    pub fn teams(
        &self,
        views: &[f32],
        envs: usize,
        mut noise: Option<(f64, &mut ChaCha8Rng)>,
    ) -> Result<Vec<(Vec<bool>, Vec<f32>)>> {
        let n = self.num_auvs;
        let out = batched(&self.slot, views, envs, self.slot_obs_dim(), 1)?;
        Ok((0..envs)
            .map(|k| {
                let mut a: Vec<f32> = out[k * n..(k + 1) * n].to_vec();
                add_noise(&mut a, &mut noise);
                if !a.iter().any(|&x| x > 0.0) {
                    let best = (0..n).max_by(|&i, &j| a[i].total_cmp(&a[j])).unwrap_or(0);
                    a[best] = 1.0;
                }
                let team: Vec<bool> = a.iter().map(|&x| x > 0.0).collect();
                let taken = team.iter().map(|&j| if j { 1.0 } else { -1.0 }).collect();
                (team, taken)
            })
            .collect())
    }

    /// Raw actions in [−1, 1] of every AUV of `envs` environments from their low-level
    /// observations (`envs × N × LOW_OBS_DIM`), `noise` added as for [`teams`](Self::teams);
    /// AUVs outside their
    /// environment's team (`selected`, `envs × N`) get zeros.
    pub fn motions(
        &self,
        obs: &[f32],
        selected: &[bool],
        envs: usize,
        mut noise: Option<(f64, &mut ChaCha8Rng)>,
    ) -> Result<Vec<f32>> {
        let mut out = batched(&self.slice, obs, envs, LOW_OBS_DIM, ACTION_DIM)?;
        for (row, &sel) in out.chunks_mut(ACTION_DIM).zip(selected) {
            if sel {
                add_noise(row, &mut noise);
            } else {
                row.fill(0.0);
            }
        }
        Ok(out)
    }
}

/// Every agent's actor on its rows of `obs` (`envs × N × obs_dim`), one call per agent;
/// returns `envs × N × action_dim` outputs in the same order.
fn batched(
    g: &AgentGroup,
    obs: &[f32],
    envs: usize,
    obs_dim: usize,
    action_dim: usize,
) -> Result<Vec<f32>> {
    let n = g.shape().transition.agents;
    let mut out = vec![0.0f32; envs * n * action_dim];
    let mut rows = Vec::with_capacity(envs * obs_dim);
    for agent in 0..n {
        rows.clear();
        for k in 0..envs {
            let r = (k * n + agent) * obs_dim;
            rows.extend_from_slice(&obs[r..r + obs_dim]);
        }
        let a = g.act(agent, &rows, envs)?;
        for k in 0..envs {
            let dst = (k * n + agent) * action_dim;
            out[dst..dst + action_dim].copy_from_slice(&a[k * action_dim..(k + 1) * action_dim]);
        }
    }
    Ok(out)
}

/// Width of one AUV's slot view under `prior`: [`SLOT_OBS_DIM`], plus the prior's choice.
fn slot_obs_dim(prior: TeamPrior) -> usize {
    match prior {
        TeamPrior::None => SLOT_OBS_DIM,
        TeamPrior::Heuristic | TeamPrior::Rationed | TeamPrior::Lookahead => SLOT_OBS_DIM + 1,
    }
}

/// Adds N(0, std²) noise to each entry and clamps to [−1, 1] (nothing without `noise`).
fn add_noise(xs: &mut [f32], noise: &mut Option<(f64, &mut ChaCha8Rng)>) {
    let Some((std, rng)) = noise else {
        return;
    };
    let std = *std;
    for x in xs {
        let e: f64 = rng.sample(StandardNormal);
        *x = (*x as f64 + std * e).clamp(-1.0, 1.0) as f32;
    }
}
