//! The slice loop both trainers share: one slot's slices in K environments at once, until every
//! environment's slot has ended. Each slice, the learner acts once for all environments (one
//! batched call); each environment still in its slot is stepped with the physical actions, and
//! the learner records the transition its own way (H-MAPPO into trajectories, MADDPG into its
//! replay buffer).

use uwsim::{AuvAction, Env, LOW_OBS_DIM, StepResult};

use crate::action::{ACTION_DIM, Actuator};
use crate::error::Result;

/// What a learner does in the slice loop.
pub trait SlicePolicy {
    /// Raw actions in [−1, 1] for every AUV of `envs` environments (`envs × N × 4`), from their
    /// stacked low-level observations (`envs × N × LOW_OBS_DIM`).
    fn act(&mut self, obs: &[f32], envs: usize) -> Result<&[f32]>;

    /// Records environment `k`'s slice: its observations before the step (`obs`, `N ×
    /// LOW_OBS_DIM`), the raw actions taken (`raw`, `N × 4`), the environment after the step and
    /// what the step reported.
    fn record(&mut self, k: usize, obs: &[f32], raw: &[f32], env: &Env, step: &StepResult);
}

/// How each environment's slot ended, and what its AUVs observed at the end.
pub struct SlotEnds {
    /// Per environment: whether every selected AUV delivered (terminal) rather than the slot
    /// running out of slices.
    pub terminated: Vec<bool>,
    /// The low-level observations after each environment's last slice, `K × N × LOW_OBS_DIM`.
    pub final_obs: Vec<f32>,
}

/// Runs the slices of the slot that every environment of `envs` has begun, with `policy`.
pub fn run_slices(
    envs: &mut [Env],
    actuator: &Actuator,
    policy: &mut impl SlicePolicy,
) -> Result<SlotEnds> {
    let k_envs = envs.len();
    let n = envs.first().map_or(0, Env::num_auvs);
    let width = n * LOW_OBS_DIM;
    let mut obs = vec![0.0f32; k_envs * width];
    let mut actions = vec![AuvAction::default(); n];
    // Per environment: None while its slot runs, Some(terminated) once it ended.
    let mut ended: Vec<Option<bool>> = vec![None; k_envs];
    let mut final_obs = vec![0.0f32; k_envs * width];
    while ended.iter().any(Option::is_none) {
        for (k, env) in envs.iter().enumerate() {
            obs[k * width..(k + 1) * width].copy_from_slice(env.low_observations());
        }
        let raw = policy.act(&obs, k_envs)?.to_vec();
        for (k, env) in envs.iter_mut().enumerate() {
            if ended[k].is_some() {
                continue;
            }
            let raw_k = &raw[k * n * ACTION_DIM..(k + 1) * n * ACTION_DIM];
            actuator.actions(env, raw_k, &mut actions);
            let step = env.step(&actions)?.clone();
            policy.record(k, &obs[k * width..(k + 1) * width], raw_k, env, &step);
            if step.terminated || step.truncated {
                ended[k] = Some(step.terminated);
                final_obs[k * width..(k + 1) * width].copy_from_slice(env.low_observations());
            }
        }
    }
    Ok(SlotEnds {
        terminated: ended.into_iter().map(|e| e.unwrap_or(true)).collect(),
        final_obs,
    })
}
