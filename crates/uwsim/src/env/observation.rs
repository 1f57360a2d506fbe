//! Observation vectors of both levels. Every feature is scaled to order 1; the layout is part of
//! the environment's contract (hrl sizes its networks from these constants).
//!
//! Low level, per AUV ([`LOW_OBS_DIM`] features):
//!
//! | index | feature | scaling |
//! |---|---|---|
//! | 0 | distance to the central AUV d_{n,c} | / 100 m |
//! | 1 | distance to the sub-target d_{n,sub} | / 100 m |
//! | 2–4 | position p_n | (p − box centre) / box half-extent, in [−1, 1] |
//! | 5–7 | last thrust velocity V_n (through the water) | / V_max |
//! | 8 | remaining energy E_n | / largest initial energy |
//! | 9–11 | ocean current V_T at p_n | / 1 m/s |
//! | 12–14 | vector to the sub-target | / 100 m |
//! | 15–17 | vector to the eavesdropper | / 100 m |
//! | 18 | distance to the eavesdropper d_{n,e} | / 100 m |
//! | 19–22 | task phase: moving, scanning, uploading, delivered | one-hot |
//! | 23 | share of the collected data D′_n still to deliver | [0, 1] |
//! | 24 | slice index τ / T | [0, 1] |
//! | 25 | team size \|G(t)\| / N | (0, 1] |
//! | 26 | AUVs of the team still transmitting / N | [0, 1] |
//! | 27 | the team's SNR at Eve in the last slice / γ*(ε) (0 before the first) | [0, 4], clipped |
//!
//! The paper's observation is {d_{n,c}, d_{n,sub}, p_n, V_n, E_n}; its text adds the current.
//! The vectors to the sub-target and to Eve, the phase, the data left, the slice clock and the
//! team counts and the covert load are additions: a distance alone cannot steer in 3-D, and covertness depends on
//! where Eve is and how many teammates transmit at once. AUVs not selected in a slot observe all
//! zeros.
//!
//! High level ([`high_obs_dim`] = 6 N + 6 features): per AUV its position (scaled as above),
//! energy (as above), distance to the target area's centre and to Eve (/ 100 m); then the target
//! area's centre (scaled as a position), l and w (/ 100 m) and the slot index t / slots. The
//! paper's state is {p(t), E(t)}; the task's area is an addition the selection cannot do without.

use nalgebra::Vector3;

use crate::task::TaskPhase;

/// Features per AUV at the low level.
pub const LOW_OBS_DIM: usize = 28;

/// Features per AUV at the high level.
pub const HIGH_OBS_PER_AUV: usize = 6;

/// Features of the task at the high level.
pub const HIGH_OBS_TASK: usize = 6;

/// Length of the high-level observation for `num_auvs` AUVs.
pub const fn high_obs_dim(num_auvs: usize) -> usize {
    HIGH_OBS_PER_AUV * num_auvs + HIGH_OBS_TASK
}

/// Distance unit of every distance feature, m.
pub const DISTANCE_SCALE_M: f64 = 100.0;

/// Velocity unit of the current feature, m/s.
pub const CURRENT_SCALE_MPS: f64 = 1.0;

/// Maps positions into [−1, 1]³ by the box.
#[derive(Debug, Clone, Copy)]
pub struct PositionScale {
    centre: Vector3<f64>,
    half: Vector3<f64>,
}

impl PositionScale {
    /// The scale of a box with corners `min` and `max` (m).
    pub fn new(min: [f64; 3], max: [f64; 3]) -> Self {
        let min = Vector3::from(min);
        let max = Vector3::from(max);
        Self {
            centre: 0.5 * (min + max),
            half: 0.5 * (max - min),
        }
    }

    /// Writes the scaled position into `out[0..3]`.
    pub fn write(&self, p: &Vector3<f64>, out: &mut [f32]) {
        for i in 0..3 {
            out[i] = ((p[i] - self.centre[i]) / self.half[i]) as f32;
        }
    }
}

/// Writes `v / scale` into `out[0..3]`.
pub fn write_scaled(v: &Vector3<f64>, scale: f64, out: &mut [f32]) {
    for i in 0..3 {
        out[i] = (v[i] / scale) as f32;
    }
}

/// What one low-level observation is made of, in physical units.
#[derive(Debug, Clone, Copy)]
pub struct LowFeatures {
    /// AUV position, m.
    pub position_m: Vector3<f64>,
    /// Central AUV position, m.
    pub central_m: Vector3<f64>,
    /// Sub-target centre, m.
    pub subtarget_m: Vector3<f64>,
    /// Eavesdropper position, m.
    pub eve_m: Vector3<f64>,
    /// Last thrust velocity, m/s.
    pub thrust_mps: Vector3<f64>,
    /// Current at the position, m/s.
    pub current_mps: Vector3<f64>,
    /// Remaining energy over the energy scale.
    pub energy_fraction: f64,
    /// Where the AUV stands in its slot.
    pub phase: TaskPhase,
    /// Bits still to deliver over D′_n.
    pub data_left_fraction: f64,
    /// τ/T.
    pub slice_fraction: f64,
    /// |G|/N.
    pub team_fraction: f64,
    /// Team members not yet delivered, over N.
    pub transmitting_fraction: f64,
    /// The team's SNR at Eve in the last slice over the covert bound γ*.
    pub covert_load: f64,
}

/// Writes one low-level observation into `out` (length [`LOW_OBS_DIM`]).
pub fn write_low(f: &LowFeatures, pos_scale: &PositionScale, v_max_mps: f64, out: &mut [f32]) {
    let to_sub = f.subtarget_m - f.position_m;
    let to_eve = f.eve_m - f.position_m;
    out[0] = ((f.central_m - f.position_m).norm() / DISTANCE_SCALE_M) as f32;
    out[1] = (to_sub.norm() / DISTANCE_SCALE_M) as f32;
    pos_scale.write(&f.position_m, &mut out[2..5]);
    write_scaled(&f.thrust_mps, v_max_mps, &mut out[5..8]);
    out[8] = f.energy_fraction as f32;
    write_scaled(&f.current_mps, CURRENT_SCALE_MPS, &mut out[9..12]);
    write_scaled(&to_sub, DISTANCE_SCALE_M, &mut out[12..15]);
    write_scaled(&to_eve, DISTANCE_SCALE_M, &mut out[15..18]);
    out[18] = (to_eve.norm() / DISTANCE_SCALE_M) as f32;
    out[19..23].fill(0.0);
    out[19 + f.phase.index()] = 1.0;
    out[23] = f.data_left_fraction as f32;
    out[24] = f.slice_fraction as f32;
    out[25] = f.team_fraction as f32;
    out[26] = f.transmitting_fraction as f32;
    out[27] = f.covert_load.clamp(0.0, 4.0) as f32;
}
