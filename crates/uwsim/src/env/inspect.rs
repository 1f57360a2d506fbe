//! Read-only views of the environment's state: the buffers of the last step, the slot's
//! bookkeeping, each AUV's state and the link budget at its position, for learners, baselines,
//! tests and figures.

use nalgebra::Vector3;

use super::{Env, Phase};
use crate::env::SlotOutcome;
use crate::ocean::current::OceanCurrent;
use crate::task::{TargetArea, TaskPhase};

impl Env {
    /// The low-level rewards of the last slice, one per AUV (0 for AUVs not selected).
    pub fn rewards(&self) -> &[f64] {
        &self.rewards
    }

    /// The low-level observations after the last `begin_slot` or `step`, `N × LOW_OBS_DIM`
    /// values, zeros for AUVs not selected. Concatenated, they are also the centralized critic's
    /// state 𝒪_global (the critic appends the agent id itself).
    pub fn low_observations(&self) -> &[f32] {
        &self.low_obs
    }

    /// The high-level observation for the next slot (`6N + 6` values).
    pub fn high_observation(&self) -> &[f32] {
        &self.high_obs
    }

    /// The outcome of the slot that the last `step` finished, if it finished one.
    pub fn slot_outcome(&self) -> Option<&SlotOutcome> {
        self.outcome.as_ref()
    }

    /// Whether every slot of the episode is done.
    pub fn episode_done(&self) -> bool {
        self.phase == Phase::Finished
    }

    /// Whether a slot is running.
    pub fn in_slot(&self) -> bool {
        self.phase == Phase::InSlot
    }

    /// Index of the current (or next) slot, 0-based.
    pub fn slot(&self) -> usize {
        self.slot
    }

    /// Slices of the current slot run so far (0 right after `begin_slot`).
    pub fn slice(&self) -> usize {
        self.slice
    }

    /// Which AUVs the current slot selected.
    pub fn selection(&self) -> &[bool] {
        &self.selected
    }

    /// The target area of the current (or next) slot.
    pub fn target_area(&self) -> &TargetArea {
        &self.area
    }

    /// Position of AUV `n`, m.
    pub fn position_m(&self, n: usize) -> Vector3<f64> {
        self.auvs[n].position_m
    }

    /// Sub-target centre of AUV `n` in the current slot, m.
    pub fn subtarget_m(&self, n: usize) -> Vector3<f64> {
        self.auvs[n].subtarget_m
    }

    /// Exploration radius r_n of AUV `n`, m.
    pub fn radius_m(&self, n: usize) -> f64 {
        self.auvs[n].radius_m
    }

    /// Whether AUV `n` has reached its sub-target in the current slot.
    pub fn arrived(&self, n: usize) -> bool {
        self.auvs[n].arrived()
    }

    /// The phase of AUV `n` in the current slot (meaningful for selected AUVs).
    pub fn task_phase(&self, n: usize) -> TaskPhase {
        self.auvs[n].phase
    }

    /// Bits AUV `n` still has to deliver in the current slot.
    pub fn data_left_bits(&self, n: usize) -> f64 {
        self.auvs[n].data_left_bits
    }

    /// Whether AUV `n` transmitted in the last slice (selected and not yet delivered before it).
    pub fn transmitted(&self, n: usize) -> bool {
        self.active[n]
    }

    /// Remaining energy of AUV `n`, J.
    pub fn energy_j(&self, n: usize) -> f64 {
        self.auvs[n].battery.remaining_j()
    }

    /// What the fleet's batteries hold, J (a battery in deficit counts 0).
    pub fn fleet_charge_j(&self) -> f64 {
        self.auvs
            .iter()
            .map(|a| a.battery.remaining_j().max(0.0))
            .sum()
    }

    /// [`Env::fleet_charge_j`] as a share of the fleet's charge at the episode's start (0 for a
    /// fleet that started empty).
    pub fn fleet_charge_share(&self) -> f64 {
        let start_j: f64 = self.auvs.iter().map(|a| a.battery.initial_j()).sum();
        if start_j > 0.0 {
            self.fleet_charge_j() / start_j
        } else {
            0.0
        }
    }

    /// The current field of this episode.
    pub fn current(&self) -> &OceanCurrent {
        &self.current
    }

    /// The path loss between `a` and `b` (m), linear, as the environment computes it.
    pub fn path_loss_between(&self, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
        self.derived
            .path_loss(a, b, self.scenario.acoustics.spreading_k)
    }

    /// The receiver noise power σ², W-equivalent.
    pub fn noise_power_w(&self) -> f64 {
        self.derived.noise_power_w
    }

    /// The largest covert team SNR γ*(ε).
    pub fn max_covert_snr(&self) -> f64 {
        self.derived.max_snr
    }
}
