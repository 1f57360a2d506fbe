//! The environment's observation buffers: the low-level features of every selected AUV and the
//! central AUV's view of the fleet and the task (layouts in `crate::env::observation`).

use super::Env;
use crate::env::observation::{
    DISTANCE_SCALE_M, HIGH_OBS_PER_AUV, LOW_OBS_DIM, LowFeatures, write_low,
};
use crate::task::TaskPhase;

impl Env {
    /// Writes every AUV's low-level observation (zeros for AUVs not selected).
    pub(super) fn write_low_observations(&mut self) {
        let s = &self.scenario;
        let d = &self.derived;
        let team = self.selected.iter().filter(|&&g| g).count();
        let transmitting = self
            .auvs
            .iter()
            .zip(&self.selected)
            .filter(|(a, sel)| **sel && a.phase != TaskPhase::Delivered)
            .count();
        let fleet = self.auvs.len() as f64;
        for (n, auv) in self.auvs.iter().enumerate() {
            let out = &mut self.low_obs[n * LOW_OBS_DIM..(n + 1) * LOW_OBS_DIM];
            if !self.selected[n] {
                out.fill(0.0);
                continue;
            }
            let features = LowFeatures {
                position_m: auv.position_m,
                central_m: d.central_m,
                subtarget_m: auv.subtarget_m,
                eve_m: d.eve_m,
                thrust_mps: auv.thrust_mps,
                current_mps: auv.current_mps,
                energy_fraction: auv.battery.remaining_j() / d.energy_scale_j,
                phase: auv.phase,
                data_left_fraction: if auv.data_bits > 0.0 {
                    auv.data_left_bits / auv.data_bits
                } else {
                    0.0
                },
                slice_fraction: self.slice as f64 / s.episode.slices_per_slot as f64,
                team_fraction: team as f64 / fleet,
                transmitting_fraction: transmitting as f64 / fleet,
                covert_load: if self.slice == 0 {
                    0.0
                } else {
                    self.step_result.info.team_snr / d.max_snr
                },
            };
            write_low(&features, &d.pos_scale, s.fleet.v_max_mps, out);
        }
    }

    /// Writes the high-level observation: per AUV its position, energy and distances, then the
    /// target area and the slot clock.
    pub(super) fn write_high_observation(&mut self) {
        let d = &self.derived;
        let n = self.auvs.len();
        for (i, auv) in self.auvs.iter().enumerate() {
            let out = &mut self.high_obs[i * HIGH_OBS_PER_AUV..(i + 1) * HIGH_OBS_PER_AUV];
            d.pos_scale.write(&auv.position_m, &mut out[0..3]);
            out[3] = (auv.battery.remaining_j() / d.energy_scale_j) as f32;
            out[4] = ((auv.position_m - self.area.centre_m).norm() / DISTANCE_SCALE_M) as f32;
            out[5] = ((auv.position_m - d.eve_m).norm() / DISTANCE_SCALE_M) as f32;
        }
        let out = &mut self.high_obs[n * HIGH_OBS_PER_AUV..];
        d.pos_scale.write(&self.area.centre_m, &mut out[0..3]);
        out[3] = (self.area.length_m / DISTANCE_SCALE_M) as f32;
        out[4] = (self.area.width_m / DISTANCE_SCALE_M) as f32;
        out[5] = self.slot as f32 / self.scenario.episode.slots_per_episode as f32;
    }
}
