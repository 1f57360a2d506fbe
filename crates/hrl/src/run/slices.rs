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
    /// stacked low-level observations (`envs × N × LOW_OBS_DIM`). `live` marks, per AUV (env
    /// by env), the actions the step will use: the selected AUVs of environments whose slot still
    /// runs. The others may be left at any value.
    fn act(&mut self, obs: &[f32], envs: usize, live: &[bool]) -> Result<&[f32]>;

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
    policy: &mut (impl SlicePolicy + Send),
) -> Result<SlotEnds> {
    let k_envs = envs.len();
    let n = envs.first().map_or(0, Env::num_auvs);
    let width = n * LOW_OBS_DIM;
    let mut obs = vec![0.0f32; k_envs * width];
    // Per environment: None while its slot runs, Some(terminated) once it ended.
    let mut ended: Vec<Option<bool>> = vec![None; k_envs];
    let mut final_obs = vec![0.0f32; k_envs * width];
    let mut live = vec![false; k_envs * n];
    while ended.iter().any(Option::is_none) {
        for (k, env) in envs.iter().enumerate() {
            obs[k * width..(k + 1) * width].copy_from_slice(env.low_observations());
            for (l, &selected) in live[k * n..(k + 1) * n].iter_mut().zip(env.selection()) {
                *l = selected && ended[k].is_none();
            }
        }
        let raw = policy.act(&obs, k_envs, &live)?.to_vec();
        let steps = step_all(envs, actuator, &raw, &ended);
        for (k, (env, step)) in envs.iter().zip(steps).enumerate() {
            let Some(step) = step.transpose()? else {
                continue;
            };
            let raw_k = &raw[k * n * ACTION_DIM..(k + 1) * n * ACTION_DIM];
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

/// Steps every environment whose slot still runs (`ended[k]` is `None`) with its AUVs' physical
/// actions from the raw ones (`raw`, `K × N × 4`); `None` for the others. The two halves of the
/// environments are stepped side by side when the pool has two threads (each environment's step
/// depends on nothing but itself).
fn step_all(
    envs: &mut [Env],
    actuator: &Actuator,
    raw: &[f32],
    ended: &[Option<bool>],
) -> Vec<Option<Result<StepResult>>> {
    let n = envs.first().map_or(0, Env::num_auvs);
    let step_each = |envs: &mut [Env], raw: &[f32], ended: &[Option<bool>]| {
        let mut actions = vec![AuvAction::default(); n];
        envs.iter_mut()
            .zip(ended)
            .zip(raw.chunks_exact((n * ACTION_DIM).max(1)))
            .map(|((env, end), raw_k)| {
                end.is_none().then(|| {
                    actuator.actions(env, raw_k, &mut actions);
                    Ok(env.step(&actions)?.clone())
                })
            })
            .collect::<Vec<_>>()
    };
    let half = envs.len() / 2;
    let (first, second) = envs.split_at_mut(half);
    let (raw_first, raw_second) = raw.split_at(half * n * ACTION_DIM);
    let (ended_first, ended_second) = ended.split_at(half);
    let (mut steps, rest) = rayon::join(
        || step_each(first, raw_first, ended_first),
        || step_each(second, raw_second, ended_second),
    );
    steps.extend(rest);
    steps
}
