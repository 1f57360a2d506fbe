//! The dual-timescale environment: one slot per task (the central AUV picks who joins), T slices
//! per slot (each selected AUV picks its transmit power and thrust velocity).
//!
//! The shape follows PettingZoo's parallel API, split in two levels:
//! [`Env::reset`] starts an episode, [`Env::begin_slot`] takes the central AUV's selection G(t)
//! and returns the selected AUVs' observations, [`Env::step`] advances one slice for every
//! selected AUV at once. All outputs live in buffers owned by the environment, so a step
//! allocates nothing.

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::acoustics::{path_loss_with_alpha, thorp_absorption_db_per_km};
use crate::auv::{AuvState, Derived, SliceContext};
use crate::covert::{is_covert, kl_divergence, kl_limit, max_covert_snr};
use crate::current::OceanCurrent;
use crate::energy::Battery;
use crate::error::{Result, UwsimError};
use crate::link::{shannon_rate_bps, snr};
use crate::observation::{
    DISTANCE_SCALE_M, HIGH_OBS_PER_AUV, LOW_OBS_DIM, LowFeatures, PositionScale, high_obs_dim,
    write_low,
};
use crate::reward;
use crate::scenario::Scenario;
use crate::task::{self, TargetArea, TaskPhase};

/// One AUV's action for one slice, in physical units.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AuvAction {
    /// Transmit power, W; clamped into [P_min, P_max].
    pub power_w: f64,
    /// Thrust velocity through the water, m/s; its norm is limited to V_max.
    pub thrust_mps: [f64; 3],
}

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
    /// Per-AUV records, indexed by AUV.
    pub auvs: Vec<AuvSlotRecord>,
}

/// The result of one [`Env::step`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StepResult {
    /// Whether the slot ended because every selected AUV delivered (terminal for the low level).
    pub terminated: bool,
    /// Whether the slot ended at its T-slice time limit (bootstrap from the last observation).
    pub truncated: bool,
    /// Per-slice information.
    pub info: SliceInfo,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Waiting for `begin_slot`.
    AwaitSlot,
    /// In a slot, accepting `step`.
    InSlot,
    /// All slots done; only `reset` is accepted.
    Finished,
}

/// The dual-timescale environment. See the module documentation.
#[derive(Debug, Clone)]
pub struct Env {
    scenario: Scenario,
    derived: Derived,
    rng: ChaCha8Rng,
    current: OceanCurrent,
    auvs: Vec<AuvState>,
    selected: Vec<bool>,
    /// Which AUVs transmitted in the last slice.
    active: Vec<bool>,
    area: TargetArea,
    phase: Phase,
    slot: usize,
    slice: usize,
    slot_covert_slices: usize,
    slot_kl_sum: f64,
    low_obs: Vec<f32>,
    high_obs: Vec<f32>,
    rewards: Vec<f64>,
    step_result: StepResult,
    outcome: Option<SlotOutcome>,
}

impl Env {
    /// Builds an environment for `scenario` (validated first). Call [`Env::reset`] before use.
    pub fn new(scenario: Scenario) -> Result<Self> {
        scenario.validate()?;
        let a = &scenario.acoustics;
        let n = scenario.fleet.num_auvs;
        let derived = Derived {
            alpha_db_per_km: thorp_absorption_db_per_km(a.freq_khz),
            noise_power_w: a.receiver_noise_power_w(),
            max_snr: max_covert_snr(scenario.covert.epsilon),
            kl_limit: kl_limit(scenario.covert.epsilon),
            scan_slices: task::scan_slices(
                task::scan_delay_s(scenario.task.scan_rate_rad_per_s),
                scenario.episode.slice_s,
            ),
            central_m: Vector3::from(scenario.geometry.central_m),
            eve_m: Vector3::from(scenario.geometry.eavesdropper_m),
            energy_scale_j: scenario.fleet.initial_energy_max_units * scenario.fleet.energy_unit_j,
            pos_scale: PositionScale::new(scenario.geometry.box_min_m, scenario.geometry.box_max_m),
        };
        let idle = AuvState::idle(scenario.task.base_radius_m);
        Ok(Self {
            derived,
            rng: ChaCha8Rng::seed_from_u64(0),
            current: OceanCurrent::default(),
            auvs: vec![idle; n],
            selected: vec![false; n],
            active: vec![false; n],
            area: TargetArea {
                centre_m: Vector3::zeros(),
                length_m: scenario.task.area_length_m,
                width_m: scenario.task.area_width_m,
            },
            phase: Phase::Finished,
            slot: 0,
            slice: 0,
            slot_covert_slices: 0,
            slot_kl_sum: 0.0,
            low_obs: vec![0.0; n * LOW_OBS_DIM],
            high_obs: vec![0.0; high_obs_dim(n)],
            rewards: vec![0.0; n],
            step_result: StepResult::default(),
            outcome: None,
            scenario,
        })
    }

    /// The scenario this environment runs.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// Number of AUVs N.
    pub fn num_auvs(&self) -> usize {
        self.auvs.len()
    }

    /// Starts an episode from `seed`: random starts in the box, initial energies, capabilities,
    /// the current field and the first slot's target area. Returns the high-level observation.
    pub fn reset(&mut self, seed: u64) -> &[f32] {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
        let s = &self.scenario;
        self.current = OceanCurrent::sample(&s.current, &s.geometry, &mut self.rng);
        for auv in &mut self.auvs {
            let mut p = [0.0; 3];
            for (i, c) in p.iter_mut().enumerate() {
                *c = uniform(
                    &mut self.rng,
                    s.geometry.box_min_m[i],
                    s.geometry.box_max_m[i],
                );
            }
            let units = uniform(
                &mut self.rng,
                s.fleet.initial_energy_min_units,
                s.fleet.initial_energy_max_units,
            );
            let capability = uniform(
                &mut self.rng,
                s.fleet.capability_min,
                s.fleet.capability_max,
            );
            auv.position_m = Vector3::from(p);
            auv.current_mps = self.current.velocity_mps(&auv.position_m);
            auv.thrust_mps = Vector3::zeros();
            auv.battery = Battery::new(units * s.fleet.energy_unit_j);
            auv.radius_m = task::exploration_radius_m(capability, &s.task, s.fleet.capability_ref);
            auv.phase = TaskPhase::Moving;
            auv.record = AuvSlotRecord::default();
        }
        self.slot = 0;
        self.outcome = None;
        self.next_area();
        &self.high_obs
    }

    /// Starts slot t with the central AUV's selection G(t) (one flag per AUV, at least one set):
    /// places the sub-targets, dispatches the commands and returns the low-level observations of
    /// all N AUVs (zeros for those not selected), `N × LOW_OBS_DIM` values.
    pub fn begin_slot(&mut self, selection: &[bool]) -> Result<&[f32]> {
        if self.phase != Phase::AwaitSlot {
            return Err(UwsimError::WrongPhase(
                "begin_slot: the previous slot is still running or the episode is over (reset first)",
            ));
        }
        if selection.len() != self.auvs.len() {
            return Err(UwsimError::WrongLength {
                what: "selection",
                expected: self.auvs.len(),
                got: selection.len(),
            });
        }
        if !selection.iter().any(|&g| g) {
            return Err(UwsimError::EmptySelection);
        }
        self.selected.copy_from_slice(selection);
        self.place_subtargets();
        let d = &self.derived;
        let a = &self.scenario.acoustics;
        let team = self.selected.iter().filter(|&&g| g).count();
        let bandwidth = self.link_bandwidth_hz(team);
        for (auv, &sel) in self.auvs.iter_mut().zip(&self.selected) {
            let dispatch_s = if sel {
                let dist = (auv.position_m - d.central_m).norm();
                let loss = path_loss_with_alpha(dist, d.alpha_db_per_km, a.spreading_k);
                let rate =
                    shannon_rate_bps(bandwidth, snr(a.central_power_w, loss, d.noise_power_w));
                task::dispatch_delay_s(
                    dist,
                    a.sound_speed_mps,
                    self.scenario.task.command_bits,
                    rate,
                )
            } else {
                0.0
            };
            auv.begin_slot(sel, dispatch_s, self.scenario.task.data_density_bit_per_m2);
        }
        self.slice = 0;
        self.slot_covert_slices = 0;
        self.slot_kl_sum = 0.0;
        self.outcome = None;
        self.rewards.iter_mut().for_each(|r| *r = 0.0);
        self.active.fill(false);
        self.phase = Phase::InSlot;
        self.write_low_observations();
        Ok(&self.low_obs)
    }

    /// Lets slot t pass with nobody dispatched (the empty selection that [`Env::begin_slot`]
    /// refuses, for callers such as the Python binding whose central AUV may choose it): no AUV
    /// moves or transmits, and the slot's outcome has ς = 0, T_task = 0, η = 0, completion 0,
    /// covert fraction 1 (nobody transmitted), 0 slices and R_global(0, 0, 0) = 0. The next
    /// slot's area is drawn as after any slot; [`Env::slot_outcome`] holds the outcome.
    pub fn pass_slot(&mut self) -> Result<()> {
        if self.phase != Phase::AwaitSlot {
            return Err(UwsimError::WrongPhase(
                "pass_slot: the previous slot is still running or the episode is over (reset first)",
            ));
        }
        self.selected.fill(false);
        for auv in &mut self.auvs {
            auv.begin_slot(false, 0.0, self.scenario.task.data_density_bit_per_m2);
        }
        self.slice = 0;
        self.slot_covert_slices = 0;
        self.slot_kl_sum = 0.0;
        self.rewards.fill(0.0);
        self.active.fill(false);
        self.write_low_observations();
        self.finish_slot();
        Ok(())
    }

    /// Advances one slice. `actions` has one entry per AUV (entries of AUVs not selected are
    /// ignored). A NaN or infinite component of a selected AUV's action is refused with an
    /// error before anything changes; finite values of any size are clamped.
    pub fn step(&mut self, actions: &[AuvAction]) -> Result<&StepResult> {
        if self.phase != Phase::InSlot {
            return Err(UwsimError::WrongPhase(
                "step: no slot is running (call begin_slot)",
            ));
        }
        self.check_actions(actions)?;
        self.slice += 1;
        let s = &self.scenario;
        let d = &self.derived;
        let team = self.selected.iter().filter(|&&g| g).count();
        let ctx = SliceContext {
            scenario: s,
            derived: d,
            current: &self.current,
            bandwidth_hz: self.link_bandwidth_hz(team),
            slice: self.slice,
        };
        let mut team_snr = 0.0;
        let (mut arrivals, mut deliveries) = (0, 0);
        for (n, auv) in self.auvs.iter_mut().enumerate() {
            self.active[n] = false;
            if !self.selected[n] {
                continue;
            }
            let out = auv.step(&actions[n], &ctx);
            team_snr += out.eve_snr;
            arrivals += usize::from(out.events.first_arrival);
            deliveries += usize::from(out.active && auv.phase == TaskPhase::Delivered);
            self.active[n] = out.active;
            // The shared covertness term is added once the team's SNR is known, below.
            self.rewards[n] = reward::individual(&out.events, &s.reward);
        }
        if s.acoustics.include_central_in_eve_snr && self.slice == 1 {
            let loss = d.path_loss(&d.central_m, &d.eve_m, s.acoustics.spreading_k);
            team_snr += snr(s.acoustics.central_power_w, loss, d.noise_power_w);
        }
        let kl = kl_divergence(team_snr);
        let covert = kl <= d.kl_limit;
        let covert_term = reward::covertness(covert, &s.reward);
        for (n, auv) in self.auvs.iter_mut().enumerate() {
            if self.active[n] {
                self.rewards[n] += covert_term;
            }
            auv.record.reward_sum += self.rewards[n];
        }
        self.slot_covert_slices += usize::from(covert);
        self.slot_kl_sum += kl;
        let all_delivered = self
            .auvs
            .iter()
            .zip(&self.selected)
            .all(|(a, &sel)| !sel || a.phase == TaskPhase::Delivered);
        let time_up = self.slice >= s.episode.slices_per_slot;
        self.step_result = StepResult {
            terminated: all_delivered,
            truncated: time_up && !all_delivered,
            info: SliceInfo {
                team_snr,
                kl_divergence: kl,
                covert,
                arrivals,
                deliveries,
                slice: self.slice,
            },
        };
        self.write_low_observations();
        if all_delivered || time_up {
            self.finish_slot();
        }
        Ok(&self.step_result)
    }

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

    /// Whether a team SNR is covert under this scenario's ε.
    pub fn is_covert_snr(&self, team_snr: f64) -> bool {
        is_covert(team_snr, self.scenario.covert.epsilon)
    }

    fn link_bandwidth_hz(&self, team: usize) -> f64 {
        let b = self.scenario.acoustics.bandwidth_hz;
        if self.scenario.acoustics.split_bandwidth {
            b / team.max(1) as f64
        } else {
            b
        }
    }

    fn check_actions(&self, actions: &[AuvAction]) -> Result<()> {
        if actions.len() != self.auvs.len() {
            return Err(UwsimError::WrongLength {
                what: "actions",
                expected: self.auvs.len(),
                got: actions.len(),
            });
        }
        for (n, act) in actions.iter().enumerate() {
            if !self.selected[n] {
                continue;
            }
            let parts = [
                ("power_w", act.power_w),
                ("thrust_mps[0]", act.thrust_mps[0]),
                ("thrust_mps[1]", act.thrust_mps[1]),
                ("thrust_mps[2]", act.thrust_mps[2]),
            ];
            if let Some(&(what, value)) = parts.iter().find(|(_, v)| !v.is_finite()) {
                return Err(UwsimError::NonFiniteAction {
                    auv: n,
                    what,
                    value,
                });
            }
        }
        Ok(())
    }

    fn place_subtargets(&mut self) {
        let idx: Vec<usize> = (0..self.auvs.len()).filter(|&n| self.selected[n]).collect();
        let radii: Vec<f64> = idx.iter().map(|&n| self.auvs[n].radius_m).collect();
        let pos: Vec<Vector3<f64>> = idx.iter().map(|&n| self.auvs[n].position_m).collect();
        let centres = task::place_subtargets(&self.area, &radii, &pos);
        for (&n, c) in idx.iter().zip(centres) {
            self.auvs[n].subtarget_m = c;
        }
    }

    fn finish_slot(&mut self) {
        let s = &self.scenario;
        let mut agent_slices = 0usize;
        let mut reward_total = 0.0;
        for (auv, &sel) in self.auvs.iter_mut().zip(&self.selected) {
            if !sel {
                continue;
            }
            if !auv.arrived() {
                auv.record.move_s =
                    task::move_delay_s(None, s.episode.slice_s, s.episode.slices_per_slot);
            }
            agent_slices += self.slice;
            reward_total += auv.record.reward_sum;
        }
        let chosen = || self.auvs.iter().filter(|a| a.record.selected);
        let team = chosen().count();
        let coverage = task::coverage(
            chosen().filter(|a| a.record.delivered).map(|a| a.radius_m),
            &self.area,
        );
        let task_time_s = task::task_time_s(chosen().map(|a| a.record.total_s()));
        let delivered = chosen().filter(|a| a.record.delivered).count();
        let mean_low_reward = reward_total / agent_slices.max(1) as f64;
        let outcome = SlotOutcome {
            slot: self.slot,
            coverage,
            task_time_s,
            efficiency_per_s: task::efficiency_per_s(coverage, task_time_s),
            completion_ratio: delivered as f64 / team.max(1) as f64,
            energy_j: chosen().map(|a| a.record.energy_j).sum(),
            covert_fraction: if self.slice == 0 {
                1.0 // a passed slot: nobody transmitted
            } else {
                self.slot_covert_slices as f64 / self.slice as f64
            },
            slices: self.slice,
            selected: team,
            mean_low_reward,
            high_reward: reward::high_level(coverage, task_time_s, mean_low_reward, &s.reward),
            kl_sum: self.slot_kl_sum,
            auvs: self.auvs.iter().map(|a| a.record).collect(),
        };
        self.outcome = Some(outcome);
        self.slot += 1;
        if self.slot >= s.episode.slots_per_episode {
            self.phase = Phase::Finished;
            self.write_high_observation();
        } else {
            self.next_area();
        }
    }

    /// Draws the next slot's target area and prepares its high-level observation.
    fn next_area(&mut self) {
        self.area = TargetArea::sample(&self.scenario.task, &self.scenario.geometry, &mut self.rng);
        self.phase = Phase::AwaitSlot;
        self.write_high_observation();
    }

    fn write_low_observations(&mut self) {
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

    fn write_high_observation(&mut self) {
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

/// Uniform draw in [lo, hi] (lo when the range is empty).
fn uniform(rng: &mut impl Rng, lo: f64, hi: f64) -> f64 {
    if hi > lo {
        lo + (hi - lo) * rng.random::<f64>()
    } else {
        lo
    }
}
