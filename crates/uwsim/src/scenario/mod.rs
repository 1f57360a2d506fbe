//! The scenario: every physical and task parameter of the simulator (Tables I and II of the paper
//! plus the calibration documented in `docs/MODEL.md`), with one [`Scenario::validate`].
//!
//! Every field carries its unit in its name or doc comment. Defaults are the paper scenario.

use serde::{Deserialize, Serialize};

mod check;

/// A point or vector in metres, `[x, y, z]`, z up (the surface is z = 0).
pub type Vec3 = [f64; 3];

/// The complete scenario.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// The box, the central AUV and the eavesdropper.
    pub geometry: Geometry,
    /// Carrier, propagation, noise and receiver parameters.
    pub acoustics: Acoustics,
    /// The covertness requirement.
    pub covert: Covert,
    /// The team of AUVs.
    pub fleet: Fleet,
    /// Target areas, sub-targets, scanning and data.
    pub task: Task,
    /// The Lamb–Oseen vortex ocean current.
    pub current: Current,
    /// The AUV energy model.
    pub energy: Energy,
    /// Time structure of an episode.
    pub episode: Episode,
    /// Reward weights of both levels.
    pub reward: Reward,
}

/// The simulation box and the two fixed nodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Geometry {
    /// Lower corner of the box, m. Default (−100, −100, −200).
    pub box_min_m: Vec3,
    /// Upper corner of the box, m. Default (100, 100, 0).
    pub box_max_m: Vec3,
    /// Position of the central AUV (the receiver of every uplink), m. Default (0, 0, −20).
    pub central_m: Vec3,
    /// Position of the stationary eavesdropper, m. Default (70, 70, −10).
    pub eavesdropper_m: Vec3,
}

impl Default for Geometry {
    fn default() -> Self {
        Self {
            box_min_m: [-100.0, -100.0, -200.0],
            box_max_m: [100.0, 100.0, 0.0],
            central_m: [0.0, 0.0, -20.0],
            eavesdropper_m: [70.0, 70.0, -10.0],
        }
    }
}

/// How the receiver noise power σ² of Eve and of the central AUV is obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum NoiseModel {
    /// σ² = `noise_power_w`, fixed (the recommended calibration; s and w are reported only).
    #[default]
    Calibrated,
    /// σ² = `noise_psd_scale` × N(f, s, w) with N the linear ambient-noise PSD (µPa²/Hz), so the
    /// sea state moves the covert radius.
    PsdScaled,
}

/// Acoustic link parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Acoustics {
    /// Carrier frequency f, kHz (Table I: 30).
    pub freq_khz: f64,
    /// Spreading exponent k (Table I: 1.5).
    pub spreading_k: f64,
    /// Bandwidth B of every link, Hz (Table I: 10 MHz).
    pub bandwidth_hz: f64,
    /// Speed of sound v_u, m/s (not in the paper; 1500).
    pub sound_speed_mps: f64,
    /// Shipping activity s in [0, 1] (not in the paper; 0.5).
    pub shipping: f64,
    /// Wind speed w, m/s (not in the paper; 0).
    pub wind_mps: f64,
    /// Which receiver noise model is used.
    pub noise_model: NoiseModel,
    /// Calibrated receiver noise power σ², W-equivalent (0.0153975: one AUV at P_max is exactly on
    /// the covert boundary at 80 m for ε = 0.05). Used when `noise_model = "calibrated"`.
    pub noise_power_w: f64,
    /// β: σ² = β·N(f,s,w), W per (µPa²/Hz) (1.1496e-4 reproduces `noise_power_w` at s = 0.5,
    /// w = 0). Used when `noise_model = "psd_scaled"`.
    pub noise_psd_scale: f64,
    /// Transmit power of the central AUV's command dispatch P_c, W (not in the paper; 1).
    pub central_power_w: f64,
    /// Count the central AUV's dispatch transmissions in Eve's SNR (paper: no).
    pub include_central_in_eve_snr: bool,
    /// Split B equally among the selected AUVs' uplinks instead of giving each the full B.
    pub split_bandwidth: bool,
}

impl Default for Acoustics {
    fn default() -> Self {
        Self {
            freq_khz: 30.0,
            spreading_k: 1.5,
            bandwidth_hz: 10.0e6,
            sound_speed_mps: 1500.0,
            shipping: 0.5,
            wind_mps: 0.0,
            noise_model: NoiseModel::Calibrated,
            noise_power_w: 0.015_397_5,
            noise_psd_scale: 1.1496e-4,
            central_power_w: 1.0,
            include_central_in_eve_snr: false,
            split_bandwidth: false,
        }
    }
}

/// The covertness requirement D(P0‖P1) ≤ 2ε² (constraint 15a).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Covert {
    /// ε, the tolerated loss of Eve's detection error (Table I: 0.05). 0 < ε < 1.
    pub epsilon: f64,
}

impl Default for Covert {
    fn default() -> Self {
        Self { epsilon: 0.05 }
    }
}

/// The team of AUVs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Fleet {
    /// Number of task AUVs N (Table I: 5).
    pub num_auvs: usize,
    /// Minimum transmit power P_min, W (Table I: 0.01).
    pub p_min_w: f64,
    /// Maximum transmit power P_max, W (Table I: 2).
    pub p_max_w: f64,
    /// Maximum thrust speed through the water V_max, m/s (Table I: 5).
    pub v_max_mps: f64,
    /// Lower bound of the initial energy E^i, in units of `energy_unit_j` (Table I: 10000).
    pub initial_energy_min_units: f64,
    /// Upper bound of the initial energy E^i, in units of `energy_unit_j` (Table I: 20000).
    pub initial_energy_max_units: f64,
    /// Joules per unit of Table I's E^i (10; see `docs/MODEL.md` for why not 1).
    pub energy_unit_j: f64,
    /// Lower bound of the sensing capability C_n (Table I: C_m = 5).
    pub capability_min: f64,
    /// Upper bound of the sensing capability C_n (5: a homogeneous team).
    pub capability_max: f64,
    /// Reference capability C (Table I: 10).
    pub capability_ref: f64,
}

impl Default for Fleet {
    fn default() -> Self {
        Self {
            num_auvs: 5,
            p_min_w: 0.01,
            p_max_w: 2.0,
            v_max_mps: 5.0,
            initial_energy_min_units: 10_000.0,
            initial_energy_max_units: 20_000.0,
            energy_unit_j: 10.0,
            capability_min: 5.0,
            capability_max: 5.0,
            capability_ref: 10.0,
        }
    }
}

/// Target areas, sub-targets, scanning and data.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Task {
    /// Length l of a target area along x, m (Table I's ambiguous L = 0.5 read as 0.5 hm: 50).
    pub area_length_m: f64,
    /// Width w of a target area along y, m (50).
    pub area_width_m: f64,
    /// Base exploration radius r_b, m (Table I: 5).
    pub base_radius_m: f64,
    /// Radius growth δ of r_n = r_b + δ ln(C_n/C + 1), m (not in the paper; 5).
    pub radius_growth_m: f64,
    /// Sonar rotation rate ϖ, rad/s; the scan takes 2π/ϖ (not in the paper; 0.2π → 10 s).
    pub scan_rate_rad_per_s: f64,
    /// Data density φ collected per scanned area, bit/m² (not in the paper; 2e5, the calibration
    /// of `docs/MODEL.md`).
    pub data_density_bit_per_m2: f64,
    /// Size of one dispatch command d, bit (not in the paper; 8000).
    pub command_bits: f64,
    /// Shortest distance kept between a target area's depth and the box's top or bottom, m (10).
    pub depth_margin_m: f64,
}

impl Default for Task {
    fn default() -> Self {
        Self {
            area_length_m: 50.0,
            area_width_m: 50.0,
            base_radius_m: 5.0,
            radius_growth_m: 5.0,
            scan_rate_rad_per_s: 0.2 * std::f64::consts::PI,
            data_density_bit_per_m2: 2.0e5,
            command_bits: 8000.0,
            depth_margin_m: 10.0,
        }
    }
}

/// The superposed Lamb–Oseen vortex field, drawn per episode from the seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Current {
    /// Number of vortices (0 disables the current; default 4).
    pub num_vortices: usize,
    /// Lower bound of |Γ|, the circulation, m²/s (100).
    pub circulation_min_m2_per_s: f64,
    /// Upper bound of |Γ|, m²/s (300).
    pub circulation_max_m2_per_s: f64,
    /// Lower bound of the core radius δ, m (15).
    pub core_radius_min_m: f64,
    /// Upper bound of the core radius δ, m (40).
    pub core_radius_max_m: f64,
    /// Depth e-folding scale H of the factor e^{z/H}, m; 0 means no decay with depth (default 0).
    pub depth_decay_m: f64,
}

impl Default for Current {
    fn default() -> Self {
        Self {
            num_vortices: 4,
            circulation_min_m2_per_s: 100.0,
            circulation_max_m2_per_s: 300.0,
            core_radius_min_m: 15.0,
            core_radius_max_m: 40.0,
            depth_decay_m: 0.0,
        }
    }
}

/// The AUV energy model (Eq. 13 corrected, plus exploration and upload energy).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Energy {
    /// Seawater density ρ, kg/m³ (1025).
    pub water_density_kg_per_m3: f64,
    /// AUV cross-section A, m² (Table I: 0.1).
    pub area_m2: f64,
    /// Drag coefficient C_d (Table I: 0.8).
    pub drag_coefficient: f64,
    /// Net (apparent) weight in water G, N (not in the paper; 10).
    pub net_weight_n: f64,
    /// Exploration energy per scanned area κ, J/m² (not in the paper; 1).
    pub scan_energy_j_per_m2: f64,
    /// Electro-acoustic efficiency Υ of the transmitter (not in the paper; 0.5).
    pub transmit_efficiency: f64,
    /// Clamp the climb power G·V_z at 0 (thrusters do not regenerate while descending).
    pub clamp_climb: bool,
    /// Also charge P·Δτ/Υ for the transmissions of every slice (the paper does not).
    pub count_slice_transmit_energy: bool,
}

impl Default for Energy {
    fn default() -> Self {
        Self {
            water_density_kg_per_m3: 1025.0,
            area_m2: 0.1,
            drag_coefficient: 0.8,
            net_weight_n: 10.0,
            scan_energy_j_per_m2: 1.0,
            transmit_efficiency: 0.5,
            clamp_climb: true,
            count_slice_transmit_energy: false,
        }
    }
}

/// Time structure: slots of T slices of Δτ seconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Episode {
    /// Slice length Δτ, s (Table I: 2).
    pub slice_s: f64,
    /// Slices per slot T (Table II: low-level steps 100).
    pub slices_per_slot: usize,
    /// Slots per episode (Table II: high-level steps 10).
    pub slots_per_episode: usize,
}

impl Default for Episode {
    fn default() -> Self {
        Self {
            slice_s: 2.0,
            slices_per_slot: 100,
            slots_per_episode: 10,
        }
    }
}

/// Reward weights. The paper names the terms but gives no weights; these are ours (see
/// `docs/ALGORITHMS.md`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Reward {
    /// w_c: reward for a slice in which the team is covert.
    pub covert_bonus: f64,
    /// Penalty for a slice in which the team's D exceeds 2ε² (the "penalty" side of w_c).
    pub breach_penalty: f64,
    /// w_x: penalty per unit of ln(γ_team/γ*) above 0 in a breached slice, γ_team Eve's summed
    /// SNR and γ* the covert bound (an addition: a flat penalty costs nothing more once the team
    /// has breached, so every AUV may as well transmit louder; this prices each decibel over).
    pub excess_penalty: f64,
    /// w_p: reward per metre of progress towards the sub-target, 1/m.
    pub progress_per_m: f64,
    /// w_b: one-off reward when the AUV first reaches its sub-target area.
    pub arrival_bonus: f64,
    /// w_u: reward for delivering the whole of D′_n, paid slice by slice in proportion to the
    /// bits delivered (an addition: the upload is where covertness binds).
    pub upload_bonus: f64,
    /// w_e: penalty per kJ of energy below zero, ReLU(−E).
    pub deficit_per_kj: f64,
    /// w_s: price per kJ spent, charged every slice (an addition; 0.3; 0 leaves energy
    /// unpriced until the battery is empty).
    pub energy_price_per_kj: f64,
    /// Δ1: weight of the coverage ς in the high-level reward (0 by default: η's term replaces
    /// the paper's linear pair Δ1 ς + Δ2 T_task; docs/ALGORITHMS.md).
    pub coverage_weight: f64,
    /// Δ2: weight of T_task in the high-level reward, per `task_time_scale_s` (negative; 0 by
    /// default, as Δ1).
    pub task_time_weight: f64,
    /// Time unit of the T_task term, s (100).
    pub task_time_scale_s: f64,
    /// Δ3: weight of the mean low-level reward per agent-slice in the high-level reward.
    pub low_reward_weight: f64,
    /// Δη: weight of the slot's efficiency η = ς/T_task, counted per `task_time_scale_s`
    /// (an addition, 10 by default: a term that ranks teams as η does; 0 with Δ1 = 10 and
    /// Δ2 = −4 gives the paper's linear R_global).
    pub efficiency_weight: f64,
    /// w_η: the slot's efficiency η = ς/T_task, counted per `task_time_scale_s`, paid to every
    /// selected AUV in the slot's last slice (an addition, 0 by default: it gives the AUVs the
    /// slot's outcome that R_global gives the central AUV; `configs/paper-scratch.toml` uses it).
    pub team_efficiency_bonus: f64,
    /// w_t: price per second an AUV of the team has not yet delivered, charged every slice of
    /// its task (an addition, 0 by default: the slice-level view of T_task, which otherwise
    /// reaches the AUVs only through w_η at the slot's end and the discount).
    pub time_price_per_s: f64,
    /// Who pays for a breached slice (an addition): false (the paper's shared covertness term),
    /// every AUV of the team that is still at its task pays the whole penalty; true, the team's
    /// total (the penalty times those AUVs) is split in proportion to each one's SNR at Eve, so
    /// the loud transmitter pays for the breach and a silent teammate does not. Left out of the
    /// written settings when false.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub breach_by_snr: bool,
}

impl Default for Reward {
    fn default() -> Self {
        Self {
            covert_bonus: 0.0,
            breach_penalty: 2.0,
            excess_penalty: 2.0,
            progress_per_m: 0.2,
            arrival_bonus: 5.0,
            upload_bonus: 5.0,
            deficit_per_kj: 1.0,
            energy_price_per_kj: 0.3,
            coverage_weight: 0.0,
            task_time_weight: 0.0,
            task_time_scale_s: 100.0,
            low_reward_weight: 1.0,
            efficiency_weight: 10.0,
            team_efficiency_bonus: 0.0,
            time_price_per_s: 0.0,
            breach_by_snr: false,
        }
    }
}

impl Geometry {
    /// Whether `p` lies inside the closed box.
    pub fn contains(&self, p: Vec3) -> bool {
        (0..3).all(|i| p[i] >= self.box_min_m[i] && p[i] <= self.box_max_m[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::UwsimError;

    #[test]
    fn default_is_valid() {
        Scenario::default().validate().unwrap();
    }

    fn issues_of(s: &Scenario) -> Vec<String> {
        match s.validate() {
            Err(UwsimError::InvalidScenario(v)) => v.into_iter().map(|i| i.field).collect(),
            other => panic!("expected invalid scenario, got {other:?}"),
        }
    }

    #[test]
    fn reports_each_bad_field_by_path() {
        let mut s = Scenario::default();
        s.covert.epsilon = 0.0;
        s.fleet.p_min_w = 3.0;
        s.fleet.num_auvs = 0;
        s.episode.slice_s = f64::NAN;
        s.geometry.eavesdropper_m = [500.0, 0.0, -10.0];
        let fields = issues_of(&s);
        for f in [
            "covert.epsilon",
            "fleet.p_min_w",
            "fleet.num_auvs",
            "episode.slice_s",
            "geometry.eavesdropper_m",
        ] {
            assert!(fields.iter().any(|x| x == f), "{f} missing from {fields:?}");
        }
    }

    #[test]
    fn area_larger_than_box_is_refused() {
        let mut s = Scenario::default();
        s.task.area_length_m = 250.0;
        assert_eq!(issues_of(&s), vec!["task.area_length_m".to_string()]);
    }
}
