//! What crosses the environment's boundary: an AUV's action (the vehicle's, re-exported), and
//! what a slice and a slot report.

pub use crate::vehicle::action::AuvAction;

/// What the environment reports after one slice.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SliceInfo {
    /// Eve's SNR summed over the team this slice, linear.
    pub team_snr: f64,
    /// D(P0‖P1) of that SNR, nats.
    pub kl_divergence: f64,
    /// Whether D ≤ 2ε² held.
    pub covert: bool,
    /// AUVs that reached their sub-target this slice.
    pub arrivals: usize,
    /// AUVs that finished their upload this slice.
    pub deliveries: usize,
    /// Slice index within the slot after this step (1-based: 1 after the first slice).
    pub slice: usize,
}

/// Per-AUV accounting of one slot.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AuvSlotRecord {
    /// Whether the AUV was selected.
    pub selected: bool,
    /// Whether it reached its sub-target area.
    pub arrived: bool,
    /// Whether all its data reached the central AUV within the slot.
    pub delivered: bool,
    /// Dispatch delay T^d, s.
    pub dispatch_s: f64,
    /// Move delay T^m, s: Δτ per slice until arrival (Δτ·T if it never arrived).
    pub move_s: f64,
    /// Time spent scanning, s: Δτ per scan slice (⌈T^e/Δτ⌉ slices for a whole scan).
    pub scan_s: f64,
    /// Upload delay T^up, s: the seconds spent transmitting data (the last slice counts only
    /// its fraction) plus, once delivered, the last bit's propagation to the central AUV.
    pub upload_s: f64,
    /// Energy spent in the slot, J.
    pub energy_j: f64,
    /// Sum of its low-level rewards over the slot.
    pub reward_sum: f64,
}

impl AuvSlotRecord {
    /// T_n = T^d + T^m + T^e + T^up, s. For an AUV that did not deliver, the phases fill the
    /// whole slot, so this is T^d + Δτ·T.
    pub fn total_s(&self) -> f64 {
        self.dispatch_s + self.move_s + self.scan_s + self.upload_s
    }
}

/// Eve's divergence over the slices in which at least one AUV transmits (the silent slices, whose
/// D is 0, are left out, so that the measure does not saturate where the share of covert slices
/// does). Added up slice by slice within a slot, and merged over slots and episodes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EveTally {
    /// Slices in which at least one AUV transmitted.
    pub transmit_slices: usize,
    /// Sum of the team's D(P0‖P1) over those slices, nats.
    pub kl_sum: f64,
    /// The largest D of those slices, nats (0 when there were none).
    pub kl_max: f64,
}

impl EveTally {
    /// Counts one transmitting slice of divergence `kl`.
    pub fn add(&mut self, kl: f64) {
        self.transmit_slices += 1;
        self.kl_sum += kl;
        self.kl_max = self.kl_max.max(kl);
    }

    /// Adds the slices of `other`.
    pub fn merge(&mut self, other: &EveTally) {
        self.transmit_slices += other.transmit_slices;
        self.kl_sum += other.kl_sum;
        self.kl_max = self.kl_max.max(other.kl_max);
    }

    /// Mean D over the transmitting slices, nats; 0 when nobody transmitted (silence is
    /// undetectable).
    pub fn kl_mean(&self) -> f64 {
        if self.transmit_slices == 0 {
            0.0
        } else {
            self.kl_sum / self.transmit_slices as f64
        }
    }

    /// The smallest detection-error lower bound 1 − √(D/2) over the transmitting slices
    /// ([`detection_error_lower_bound`](crate::acoustics::covert::detection_error_lower_bound)
    /// of the largest D); 1 when nobody transmitted.
    pub fn detection_error_lb_min(&self) -> f64 {
        crate::acoustics::covert::detection_error_lower_bound(self.kl_max)
    }
}

/// The outcome of one finished slot (one task).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SlotOutcome {
    /// Index of the slot in the episode (0-based).
    pub slot: usize,
    /// Coverage ς of the target area (by the AUVs that delivered).
    pub coverage: f64,
    /// T_task, s.
    pub task_time_s: f64,
    /// η = ς / T_task, 1/s.
    pub efficiency_per_s: f64,
    /// Share of the selected AUVs that delivered their data.
    pub completion_ratio: f64,
    /// Energy spent by the team in the slot, J.
    pub energy_j: f64,
    /// The fleet's charge at the slot's end as a share of its charge at the episode's start
    /// ([`Env::fleet_charge_share`](super::Env::fleet_charge_share)).
    pub fleet_charge_share: f64,
    /// Share of the slot's slices in which the team was covert.
    pub covert_fraction: f64,
    /// Slices the slot lasted.
    pub slices: usize,
    /// Number of selected AUVs.
    pub selected: usize,
    /// Mean low-level reward per agent-slice.
    pub mean_low_reward: f64,
    /// The central AUV's reward for this slot.
    pub high_reward: f64,
    /// Sum over the slot's slices of the team's D, nats (for the mean D).
    pub kl_sum: f64,
    /// Eve's divergence over the slot's transmitting slices.
    pub eve: EveTally,
    /// Per-AUV records, indexed by AUV.
    pub auvs: Vec<AuvSlotRecord>,
}

/// The result of one [`Env::step`](super::Env::step).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepResult {
    /// Whether the slot ended because every selected AUV delivered (terminal for the low level).
    pub terminated: bool,
    /// Whether the slot ended at its T-slice time limit (bootstrap from the last observation).
    pub truncated: bool,
    /// Per-slice information.
    pub info: SliceInfo,
}
