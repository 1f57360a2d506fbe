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
//! | 12–14 | direction to the sub-target | unit vector (the vector / max(its length, 1 m)) |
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

/// Name and scaling of each low-level feature, by index (the table above): the names the Python
/// binding ships (`hmappo_env.AUV_FEATURES`).
pub const LOW_FEATURES: [(&str, &str); LOW_OBS_DIM] = [
    ("dist_to_central", "/ 100 m"),
    ("dist_to_subtarget", "/ 100 m"),
    ("position_x", "(p - box centre) / box half-extent"),
    ("position_y", "(p - box centre) / box half-extent"),
    ("position_z", "(p - box centre) / box half-extent"),
    ("thrust_x", "/ V_max"),
    ("thrust_y", "/ V_max"),
    ("thrust_z", "/ V_max"),
    ("energy", "/ largest initial energy"),
    ("current_x", "/ 1 m/s"),
    ("current_y", "/ 1 m/s"),
    ("current_z", "/ 1 m/s"),
    ("dir_to_subtarget_x", "unit vector: / max(length, 1 m)"),
    ("dir_to_subtarget_y", "unit vector: / max(length, 1 m)"),
    ("dir_to_subtarget_z", "unit vector: / max(length, 1 m)"),
    ("to_eve_x", "/ 100 m"),
    ("to_eve_y", "/ 100 m"),
    ("to_eve_z", "/ 100 m"),
    ("dist_to_eve", "/ 100 m"),
    ("phase_moving", "one-hot"),
    ("phase_scanning", "one-hot"),
    ("phase_uploading", "one-hot"),
    ("phase_delivered", "one-hot"),
    ("data_left", "share of D'_n, [0, 1]"),
    ("slice_clock", "tau / T, [0, 1]"),
    ("team_share", "|G(t)| / N"),
    ("transmitting_share", "team members still transmitting / N"),
    ("covert_load", "team SNR at Eve / gamma*, clipped to [0, 4]"),
];

/// Name and scaling of each of an AUV's features at the high level, by index.
pub const HIGH_FEATURES_PER_AUV: [(&str, &str); HIGH_OBS_PER_AUV] = [
    ("position_x", "(p - box centre) / box half-extent"),
    ("position_y", "(p - box centre) / box half-extent"),
    ("position_z", "(p - box centre) / box half-extent"),
    ("energy", "/ largest initial energy"),
    ("dist_to_area", "/ 100 m"),
    ("dist_to_eve", "/ 100 m"),
];

/// Name and scaling of each task feature at the high level (after the N AUVs' blocks).
pub const HIGH_FEATURES_TASK: [(&str, &str); HIGH_OBS_TASK] = [
    ("area_x", "(c - box centre) / box half-extent"),
    ("area_y", "(c - box centre) / box half-extent"),
    ("area_z", "(c - box centre) / box half-extent"),
    ("area_length", "/ 100 m"),
    ("area_width", "/ 100 m"),
    ("slot_clock", "t / slots per episode"),
];

/// Length of the high-level observation for `num_auvs` AUVs.
pub const fn high_obs_dim(num_auvs: usize) -> usize {
    HIGH_OBS_PER_AUV * num_auvs + HIGH_OBS_TASK
}

/// Distance unit of every distance feature, m.
pub const DISTANCE_SCALE_M: f64 = 100.0;

/// Length below which the direction to the sub-target shrinks with the distance, m: the unit
/// vector is the vector over max(its length, this), so it goes smoothly to 0 on arrival.
pub const DIRECTION_FLOOR_M: f64 = 1.0;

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
    #[inline]
    pub fn write(&self, p: &Vector3<f64>, out: &mut [f32]) {
        for i in 0..3 {
            out[i] = ((p[i] - self.centre[i]) / self.half[i]) as f32;
        }
    }
}

/// Writes `v / scale` into `out[0..3]`.
#[inline]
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
#[inline]
pub fn write_low(f: &LowFeatures, pos_scale: &PositionScale, v_max_mps: f64, out: &mut [f32]) {
    let to_sub = f.subtarget_m - f.position_m;
    let to_eve = f.eve_m - f.position_m;
    out[0] = ((f.central_m - f.position_m).norm() / DISTANCE_SCALE_M) as f32;
    out[1] = (to_sub.norm() / DISTANCE_SCALE_M) as f32;
    pos_scale.write(&f.position_m, &mut out[2..5]);
    write_scaled(&f.thrust_mps, v_max_mps, &mut out[5..8]);
    out[8] = f.energy_fraction as f32;
    write_scaled(&f.current_mps, CURRENT_SCALE_MPS, &mut out[9..12]);
    write_scaled(
        &to_sub,
        to_sub.norm().max(DIRECTION_FLOOR_M),
        &mut out[12..15],
    );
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The names sit where `write_low` writes their features: a one-hot phase lands on its name,
    /// and a feature set alone in `LowFeatures` lands on the column its name says.
    #[test]
    fn feature_names_match_the_writer() {
        let scale = PositionScale::new([-1.0; 3], [1.0; 3]);
        let zero = Vector3::zeros();
        let base = LowFeatures {
            position_m: zero,
            central_m: zero,
            subtarget_m: zero,
            eve_m: zero,
            thrust_mps: zero,
            current_mps: zero,
            energy_fraction: 0.0,
            phase: TaskPhase::Uploading,
            data_left_fraction: 0.0,
            slice_fraction: 0.0,
            team_fraction: 0.0,
            transmitting_fraction: 0.0,
            covert_load: 0.5,
        };
        let mut out = [0.0f32; LOW_OBS_DIM];
        write_low(&base, &scale, 1.0, &mut out);
        let col = |name: &str| LOW_FEATURES.iter().position(|f| f.0 == name).unwrap();
        assert_eq!(out[col("phase_uploading")], 1.0);
        assert_eq!(out[col("covert_load")], 0.5);
        let moved = LowFeatures {
            current_mps: Vector3::new(0.0, 0.25, 0.0),
            energy_fraction: 0.75,
            ..base
        };
        write_low(&moved, &scale, 1.0, &mut out);
        assert_eq!(out[col("current_y")], 0.25);
        assert_eq!(out[col("energy")], 0.75);
        let far = LowFeatures {
            subtarget_m: Vector3::new(0.0, 300.0, -400.0),
            ..base
        };
        write_low(&far, &scale, 1.0, &mut out);
        assert_eq!(out[col("dir_to_subtarget_y")], 0.6);
        assert_eq!(out[col("dir_to_subtarget_z")], -0.8);
        assert_eq!(out[col("dist_to_subtarget")], 5.0);
        let near = LowFeatures {
            subtarget_m: Vector3::new(0.5, 0.0, 0.0),
            ..base
        };
        write_low(&near, &scale, 1.0, &mut out);
        assert_eq!(out[col("dir_to_subtarget_x")], 0.5);
        let mut names: Vec<&str> = LOW_FEATURES.iter().map(|f| f.0).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), LOW_OBS_DIM);
    }
}
