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

use crate::acoustics::covert::{kl_divergence, kl_limit, max_covert_snr};
use crate::acoustics::link::{shannon_rate_bps, snr};
use crate::acoustics::noise::receiver_noise_power_w;
use crate::acoustics::propagation::{path_loss_with_alpha, thorp_absorption_db_per_km};
use crate::env::observation::{LOW_OBS_DIM, PositionScale, high_obs_dim};
use crate::error::{Result, UwsimError};
use crate::ocean::current::OceanCurrent;
use crate::scenario::Scenario;
use crate::task::{self, TargetArea, TaskPhase};
use crate::vehicle::energy::Battery;
use auv::{AuvState, Derived, SliceContext};

mod auv;
pub mod feasible;
mod inspect;
pub mod observation;
mod observe;
pub(crate) mod outcome;
pub mod reward;

pub use outcome::{AuvAction, AuvSlotRecord, EveTally, SliceInfo, SlotOutcome, StepResult};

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
    slot_eve: EveTally,
    low_obs: Vec<f32>,
    high_obs: Vec<f32>,
    rewards: Vec<f64>,
    /// Each AUV's SNR at Eve in the last slice (0 for those not transmitting).
    eve_snr: Vec<f64>,
    step_result: StepResult,
    outcome: Option<SlotOutcome>,
}

impl Env {
    /// Builds an environment for `scenario` (validated first). Call [`Env::reset`] before use.
    pub fn new(scenario: Scenario) -> Result<Self> {
        feasible::check_scenario(&scenario)?;
        let a = &scenario.acoustics;
        let n = scenario.fleet.num_auvs;
        let derived = Derived {
            alpha_db_per_km: thorp_absorption_db_per_km(a.freq_khz),
            noise_power_w: receiver_noise_power_w(a),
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
            slot_eve: EveTally::default(),
            low_obs: vec![0.0; n * LOW_OBS_DIM],
            high_obs: vec![0.0; high_obs_dim(n)],
            rewards: vec![0.0; n],
            eve_snr: vec![0.0; n],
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

    /// Draws the episode's future from `seed` instead of its own: the target areas of the slots
    /// after the one drawn now (the present state, the current field and this slot's area stay).
    /// A planner that plays futures out on copies of the environment reseeds each copy, so that
    /// it samples futures rather than sees the episode's own.
    pub fn reseed_future(&mut self, seed: u64) {
        self.rng = ChaCha8Rng::seed_from_u64(seed);
    }

    /// Sets the breach terms of the AUVs' reward (`scenario.reward.breach_penalty` and
    /// `excess_penalty`) from the next slice on: a learner that treats covertness as a
    /// constraint scales them with its multiplier (`train.covert_dual_lr`). Both must be finite
    /// and ≥ 0.
    pub fn set_breach_penalties(&mut self, breach_penalty: f64, excess_penalty: f64) {
        debug_assert!(breach_penalty >= 0.0 && excess_penalty >= 0.0);
        self.scenario.reward.breach_penalty = breach_penalty;
        self.scenario.reward.excess_penalty = excess_penalty;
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
        self.slot_eve = EveTally::default();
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
        self.slot_eve = EveTally::default();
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
            self.eve_snr[n] = 0.0;
            if !self.selected[n] {
                continue;
            }
            let out = auv.step(&actions[n], &ctx);
            team_snr += out.eve_snr;
            self.eve_snr[n] = out.eve_snr;
            arrivals += usize::from(out.events.first_arrival);
            deliveries += usize::from(out.active && auv.phase == TaskPhase::Delivered);
            self.active[n] = out.active;
            // The shared covertness term is added once the team's SNR is known, below.
            self.rewards[n] = reward::individual(&out.events, &s.reward);
        }
        let auvs_snr = team_snr;
        if s.acoustics.include_central_in_eve_snr && self.slice == 1 {
            let loss = d.path_loss(&d.central_m, &d.eve_m, s.acoustics.spreading_k);
            team_snr += snr(s.acoustics.central_power_w, loss, d.noise_power_w);
        }
        let kl = kl_divergence(team_snr);
        let covert = kl <= d.kl_limit;
        let covert_term = reward::covertness(covert, team_snr / d.max_snr, &s.reward);
        self.add_covert_terms(covert, covert_term, auvs_snr);
        self.slot_covert_slices += usize::from(covert);
        self.slot_kl_sum += kl;
        if team_snr > 0.0 {
            self.slot_eve.add(kl);
        }
        let all_delivered = self
            .auvs
            .iter()
            .zip(&self.selected)
            .all(|(a, &sel)| !sel || a.phase == TaskPhase::Delivered);
        let time_up = self.slice >= self.scenario.episode.slices_per_slot;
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

    /// Adds the slice's covertness term to the reward of each AUV still at its task (shared, or
    /// a breach split by SNR: `reward::covert_factor`; `auvs_snr` the AUVs' summed SNR at Eve),
    /// then each AUV's reward to its episode's sum.
    fn add_covert_terms(&mut self, covert: bool, covert_term: f64, auvs_snr: f64) {
        let w = &self.scenario.reward;
        let at_task = self.active.iter().filter(|&&a| a).count();
        for (n, auv) in self.auvs.iter_mut().enumerate() {
            if self.active[n] {
                let factor = reward::covert_factor(covert, self.eve_snr[n], auvs_snr, at_task, w);
                self.rewards[n] += factor * covert_term;
            }
            auv.record.reward_sum += self.rewards[n];
        }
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
        for (auv, &sel) in self.auvs.iter_mut().zip(&self.selected) {
            if sel && !auv.arrived() {
                auv.record.move_s =
                    task::move_delay_s(None, s.episode.slice_s, s.episode.slices_per_slot);
            }
        }
        let chosen = || self.auvs.iter().filter(|a| a.record.selected);
        let team = chosen().count();
        let coverage = task::coverage(
            chosen().filter(|a| a.record.delivered).map(|a| a.radius_m),
            &self.area,
        );
        let task_time_s = task::task_time_s(chosen().map(|a| a.record.total_s()));
        let bonus = reward::team_efficiency(coverage, task_time_s, &s.reward);
        let mut agent_slices = 0usize;
        let mut reward_total = 0.0;
        for (n, auv) in self.auvs.iter_mut().enumerate() {
            if !self.selected[n] {
                continue;
            }
            // At w_η = 0 nothing is added, not even +0.0 (which would turn a −0.0 sum into +0.0).
            if bonus != 0.0 {
                self.rewards[n] += bonus;
                auv.record.reward_sum += bonus;
            }
            agent_slices += self.slice;
            reward_total += auv.record.reward_sum;
        }
        let chosen = || self.auvs.iter().filter(|a| a.record.selected);
        let delivered = chosen().filter(|a| a.record.delivered).count();
        let mean_low_reward = reward_total / agent_slices.max(1) as f64;
        let outcome = SlotOutcome {
            slot: self.slot,
            coverage,
            task_time_s,
            efficiency_per_s: task::efficiency_per_s(coverage, task_time_s),
            completion_ratio: delivered as f64 / team.max(1) as f64,
            energy_j: chosen()
                .map(|a| a.record.energy_j)
                .fold(0.0, |acc, e| acc + e),
            fleet_charge_share: self.fleet_charge_share(),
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
            eve: self.slot_eve,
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
}

/// Uniform draw in [lo, hi] (lo when the range is empty).
fn uniform(rng: &mut impl Rng, lo: f64, hi: f64) -> f64 {
    if hi > lo {
        lo + (hi - lo) * rng.random::<f64>()
    } else {
        lo
    }
}
