//! One selected AUV during a slot: its state and what one slice does to it, phase by phase
//! (model notes §1.7b): move to the sub-target, scan it holding station, upload the collected
//! data slice by slice at the power chosen in each, then stay silent.

use nalgebra::Vector3;

use crate::acoustics::link::{shannon_rate_bps, snr};
use crate::acoustics::propagation::path_loss_with_alpha;
use crate::env::observation::PositionScale;
use crate::env::outcome::AuvSlotRecord;
use crate::env::reward::SliceEvents;
use crate::ocean::current::OceanCurrent;
use crate::scenario::Scenario;
use crate::task::{self, TaskPhase};
use crate::vehicle::action::AuvAction;
use crate::vehicle::energy::{self, Battery};
use crate::vehicle::kinematics::{advance, limit_speed};

/// Constants derived once from the scenario.
#[derive(Debug, Clone)]
pub(crate) struct Derived {
    pub alpha_db_per_km: f64,
    pub noise_power_w: f64,
    pub max_snr: f64,
    pub kl_limit: f64,
    pub scan_slices: usize,
    pub central_m: Vector3<f64>,
    pub eve_m: Vector3<f64>,
    pub energy_scale_j: f64,
    pub pos_scale: PositionScale,
}

impl Derived {
    /// The path loss between `a` and `b` (m), linear.
    pub fn path_loss(&self, a: &Vector3<f64>, b: &Vector3<f64>, spreading_k: f64) -> f64 {
        path_loss_with_alpha((a - b).norm(), self.alpha_db_per_km, spreading_k)
    }
}

/// What one slice needs besides the AUV itself.
pub(crate) struct SliceContext<'a> {
    pub scenario: &'a Scenario,
    pub derived: &'a Derived,
    pub current: &'a OceanCurrent,
    /// Bandwidth of each AUV's link to the central AUV, Hz.
    pub bandwidth_hz: f64,
    /// 1-based index of this slice in the slot.
    pub slice: usize,
}

/// What one slice of one AUV produced.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SliceOutput {
    /// The AUV's SNR at Eve this slice (0 once it has delivered), linear.
    pub eve_snr: f64,
    /// Whether the AUV was still at work this slice (it transmitted and shares the covertness
    /// term).
    pub active: bool,
    /// The terms of its own reward.
    pub events: SliceEvents,
}

/// One AUV's state.
#[derive(Debug, Clone)]
pub(crate) struct AuvState {
    pub position_m: Vector3<f64>,
    /// The current at `position_m`, updated after every move.
    pub current_mps: Vector3<f64>,
    pub thrust_mps: Vector3<f64>,
    pub battery: Battery,
    pub radius_m: f64,
    pub subtarget_m: Vector3<f64>,
    pub distance_to_sub_m: f64,
    pub phase: TaskPhase,
    /// D′_n of the current slot, bit.
    pub data_bits: f64,
    /// Bits still to deliver, bit.
    pub data_left_bits: f64,
    pub record: AuvSlotRecord,
}

impl AuvState {
    /// An AUV parked at the origin with an empty battery (before the first reset).
    pub fn idle(radius_m: f64) -> Self {
        Self {
            position_m: Vector3::zeros(),
            current_mps: Vector3::zeros(),
            thrust_mps: Vector3::zeros(),
            battery: Battery::new(0.0),
            radius_m,
            subtarget_m: Vector3::zeros(),
            distance_to_sub_m: 0.0,
            phase: TaskPhase::Moving,
            data_bits: 0.0,
            data_left_bits: 0.0,
            record: AuvSlotRecord::default(),
        }
    }

    /// Whether the AUV reached its sub-target in this slot.
    pub fn arrived(&self) -> bool {
        self.phase != TaskPhase::Moving
    }

    /// Starts a slot: selected (with its dispatch delay, s) or not.
    pub fn begin_slot(&mut self, selected: bool, dispatch_s: f64, data_density_bit_per_m2: f64) {
        self.thrust_mps = Vector3::zeros();
        self.phase = TaskPhase::Moving;
        self.data_bits = task::collected_bits(self.radius_m, data_density_bit_per_m2);
        self.data_left_bits = self.data_bits;
        self.distance_to_sub_m = (self.subtarget_m - self.position_m).norm();
        self.record = AuvSlotRecord {
            selected,
            dispatch_s,
            ..AuvSlotRecord::default()
        };
    }

    /// One slice of a selected AUV. `action` is already checked finite.
    #[inline]
    pub fn step(&mut self, action: &AuvAction, ctx: &SliceContext) -> SliceOutput {
        if self.phase == TaskPhase::Delivered {
            self.thrust_mps = Vector3::zeros();
            return SliceOutput::default();
        }
        let s = ctx.scenario;
        let power_w = action.power_w.clamp(s.fleet.p_min_w, s.fleet.p_max_w);
        let mut events = SliceEvents {
            working_s: s.episode.slice_s,
            ..SliceEvents::default()
        };
        let mut spent = 0.0;
        let mut transmit_s = if s.energy.count_slice_transmit_energy {
            s.episode.slice_s
        } else {
            0.0
        };
        match self.phase {
            TaskPhase::Moving => {
                spent += self.fly(Vector3::from(action.thrust_mps), ctx);
                spent += self.check_arrival(ctx, &mut events);
            }
            TaskPhase::Scanning { slices_left } => {
                spent += self.fly(-self.current_mps, ctx);
                self.record.scan_s += s.episode.slice_s;
                self.phase = match slices_left {
                    0 | 1 if self.data_left_bits > 0.0 => TaskPhase::Uploading,
                    0 | 1 => self.deliver(ctx),
                    k => TaskPhase::Scanning { slices_left: k - 1 },
                };
            }
            TaskPhase::Uploading => {
                spent += self.fly(Vector3::from(action.thrust_mps), ctx);
                let active_s = self.upload(power_w, ctx, &mut events);
                transmit_s = transmit_s.max(active_s);
            }
            TaskPhase::Delivered => unreachable!("handled above"),
        }
        spent += energy::transmit_energy_j(power_w, transmit_s, &s.energy);
        self.battery.draw(spent);
        self.record.energy_j += spent;
        events.deficit_j = self.battery.deficit_j();
        events.spent_j = spent;
        let d = ctx.derived;
        let loss_e = d.path_loss(&self.position_m, &d.eve_m, s.acoustics.spreading_k);
        SliceOutput {
            eve_snr: snr(power_w, loss_e, d.noise_power_w),
            active: true,
            events,
        }
    }

    /// Moves one slice with `thrust_mps` through the water (limited to V_max; none on an empty
    /// battery), updates the observed current and returns the mobility energy, J.
    #[inline]
    fn fly(&mut self, thrust_mps: Vector3<f64>, ctx: &SliceContext) -> f64 {
        let s = ctx.scenario;
        let thrust = if self.battery.is_empty() {
            Vector3::zeros()
        } else {
            limit_speed(thrust_mps, s.fleet.v_max_mps)
        };
        self.position_m = advance(
            self.position_m,
            thrust,
            self.current_mps,
            s.episode.slice_s,
            &s.geometry,
        );
        self.current_mps = ctx.current.velocity_mps(&self.position_m);
        self.thrust_mps = thrust;
        energy::mobility_energy_j(&thrust, s.episode.slice_s, &s.energy)
    }

    /// After a moving slice: the progress made and, on arrival within r_n, the start of the
    /// scan (T^m fixed, E^d charged). Returns the energy charged, J.
    #[inline]
    fn check_arrival(&mut self, ctx: &SliceContext, events: &mut SliceEvents) -> f64 {
        let s = ctx.scenario;
        let dist = (self.subtarget_m - self.position_m).norm();
        events.progress_m = self.distance_to_sub_m - dist;
        self.distance_to_sub_m = dist;
        if dist > self.radius_m {
            return 0.0;
        }
        events.first_arrival = true;
        self.record.arrived = true;
        self.record.move_s = task::move_delay_s(
            Some(ctx.slice),
            s.episode.slice_s,
            s.episode.slices_per_slot,
        );
        self.phase = TaskPhase::Scanning {
            slices_left: ctx.derived.scan_slices,
        };
        energy::exploration_energy_j(self.radius_m, &s.energy)
    }

    /// One upload slice at `power_w` from where the AUV is now; returns the seconds spent
    /// transmitting data.
    #[inline]
    fn upload(&mut self, power_w: f64, ctx: &SliceContext, events: &mut SliceEvents) -> f64 {
        let s = ctx.scenario;
        let d = ctx.derived;
        let loss_c = d.path_loss(&self.position_m, &d.central_m, s.acoustics.spreading_k);
        let rate = shannon_rate_bps(ctx.bandwidth_hz, snr(power_w, loss_c, d.noise_power_w));
        let u = task::upload_slice(self.data_left_bits, rate, s.episode.slice_s);
        self.data_left_bits -= u.bits;
        self.record.upload_s += u.active_s;
        events.delivered_share = if self.data_bits > 0.0 {
            u.bits / self.data_bits
        } else {
            0.0
        };
        if self.data_left_bits <= 0.0 {
            self.data_left_bits = 0.0;
            self.phase = self.deliver(ctx);
        }
        u.active_s
    }

    /// Marks the data delivered: the last bit's propagation to the central AUV ends T^up.
    fn deliver(&mut self, ctx: &SliceContext) -> TaskPhase {
        let d = ctx.derived;
        let dist_c = (self.position_m - d.central_m).norm();
        self.record.upload_s +=
            task::propagation_delay_s(dist_c, ctx.scenario.acoustics.sound_speed_mps);
        self.record.delivered = true;
        TaskPhase::Delivered
    }
}
