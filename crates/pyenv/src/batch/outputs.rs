//! What a step of a [`Batch`](super::Batch) writes, for all K environments at once: the
//! observations, rewards, flags and the ended slots' outcomes, in caller-owned arrays ([`Out`])
//! or owned ones ([`Outputs`]).

use uwsim::{LOW_OBS_DIM, SlotOutcome, high_obs_dim};

/// Columns of a slot-outcome row, in order (see [`SlotRow`]).
pub const SLOT_FIELDS: [&str; 12] = [
    "coverage",
    "task_time_s",
    "efficiency_per_s",
    "completion_ratio",
    "covert_fraction",
    "eve_kl_mean",
    "eve_kl_max",
    "detection_error_lb_min",
    "selected",
    "energy_j",
    "high_reward",
    "fleet_charge_share",
];

/// How the slot of a step ended (`slot_end` codes).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(i8)]
pub enum SlotEnd {
    /// No slot ended in this step.
    None = 0,
    /// Every selected AUV delivered (terminal for the low level).
    Delivered = 1,
    /// The slot reached its T slices (the low level bootstraps).
    TimeLimit = 2,
    /// The central AUV selected nobody; the slot passed.
    Passed = 3,
}

/// A slot outcome as the [`SLOT_FIELDS`] columns.
pub type SlotRow = [f32; SLOT_FIELDS.len()];

/// The [`SLOT_FIELDS`] of outcome `o`.
pub(super) fn slot_row(o: &SlotOutcome) -> SlotRow {
    [
        o.coverage as f32,
        o.task_time_s as f32,
        o.efficiency_per_s as f32,
        o.completion_ratio as f32,
        o.covert_fraction as f32,
        o.eve.kl_mean() as f32,
        o.eve.kl_max as f32,
        o.eve.detection_error_lb_min() as f32,
        o.selected as f32,
        o.energy_j as f32,
        o.high_reward as f32,
        o.fleet_charge_share as f32,
    ]
}

/// Where one step writes its results for all K environments (row-major, environment first):
/// slices of caller-owned arrays (numpy's, in the Python module), so nothing is copied twice.
#[derive(Debug)]
pub struct Out<'a> {
    /// Central AUV observations, K × (6N + 6).
    pub high_obs: &'a mut [f32],
    /// AUV observations, K × N × [`LOW_OBS_DIM`].
    pub low_obs: &'a mut [f32],
    /// Rewards, K × (1 + N): the central AUV's, then each AUV's.
    pub rewards: &'a mut [f32],
    /// Whether the environment's episode ended in this step, K.
    pub done: &'a mut [bool],
    /// Whose action the next step reads, K × (1 + N).
    pub active: &'a mut [bool],
    /// How a slot ended in this step ([`SlotEnd`] codes), K.
    pub slot_end: &'a mut [i8],
    /// The ended slot's outcome (NaN when none ended), K × [`SLOT_FIELDS`].
    pub slot: &'a mut [f32],
}

/// Owned arrays of the sizes an [`Out`] needs, for callers without arrays of their own.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Outputs {
    /// See [`Out::high_obs`].
    pub high_obs: Vec<f32>,
    /// See [`Out::low_obs`].
    pub low_obs: Vec<f32>,
    /// See [`Out::rewards`].
    pub rewards: Vec<f32>,
    /// See [`Out::done`].
    pub done: Vec<bool>,
    /// See [`Out::active`].
    pub active: Vec<bool>,
    /// See [`Out::slot_end`].
    pub slot_end: Vec<i8>,
    /// See [`Out::slot`].
    pub slot: Vec<f32>,
}

impl Outputs {
    /// Arrays for `num_envs` environments of `num_auvs` AUVs.
    pub fn new(num_envs: usize, num_auvs: usize) -> Self {
        let (k, n) = (num_envs, num_auvs);
        Self {
            high_obs: vec![0.0; k * high_obs_dim(n)],
            low_obs: vec![0.0; k * n * LOW_OBS_DIM],
            rewards: vec![0.0; k * (n + 1)],
            done: vec![false; k],
            active: vec![false; k * (n + 1)],
            slot_end: vec![0; k],
            slot: vec![f32::NAN; k * SLOT_FIELDS.len()],
        }
    }

    /// The arrays as an [`Out`].
    pub fn out(&mut self) -> Out<'_> {
        Out {
            high_obs: &mut self.high_obs,
            low_obs: &mut self.low_obs,
            rewards: &mut self.rewards,
            done: &mut self.done,
            active: &mut self.active,
            slot_end: &mut self.slot_end,
            slot: &mut self.slot,
        }
    }
}
