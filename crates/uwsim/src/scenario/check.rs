//! The scenario's validation: every field's range and every relation between fields, all bad
//! fields reported at once (`crate::config::validate::Checker`).

use super::{Geometry, Scenario};
use crate::config::validate::Checker;
use crate::error::Result;

impl Geometry {
    fn check(&self, c: &mut Checker) {
        let lo_ok = c.finite_vec("geometry.box_min_m", self.box_min_m);
        let hi_ok = c.finite_vec("geometry.box_max_m", self.box_max_m);
        if lo_ok && hi_ok {
            for (i, axis) in ["x", "y", "z"].iter().enumerate() {
                if self.box_min_m[i] >= self.box_max_m[i] {
                    c.fail(
                        &format!("geometry.box_min_m[{i}]"),
                        format!(
                            "box {axis} range is empty: min {} must be < max {}",
                            self.box_min_m[i], self.box_max_m[i]
                        ),
                    );
                }
            }
        }
        for (name, p) in [
            ("geometry.central_m", self.central_m),
            ("geometry.eavesdropper_m", self.eavesdropper_m),
        ] {
            if c.finite_vec(name, p) && lo_ok && hi_ok && !self.contains(p) {
                c.fail(name, format!("{p:?} lies outside the box"));
            }
        }
    }
}

impl Scenario {
    /// Checks every field's range and every relation between fields, and reports all problems at
    /// once as `field: reason`.
    pub fn validate(&self) -> Result<()> {
        let mut c = Checker::default();
        self.geometry.check(&mut c);
        self.check_acoustics(&mut c);
        if c.finite("covert.epsilon", self.covert.epsilon)
            && !(self.covert.epsilon > 0.0 && self.covert.epsilon < 1.0)
        {
            c.fail(
                "covert.epsilon",
                format!("must be in (0, 1), got {}", self.covert.epsilon),
            );
        }
        self.check_fleet(&mut c);
        self.check_task(&mut c);
        self.check_current(&mut c);
        self.check_energy(&mut c);
        self.check_episode(&mut c);
        self.check_reward(&mut c);
        c.finish()
    }

    fn check_acoustics(&self, c: &mut Checker) {
        let a = &self.acoustics;
        c.positive("acoustics.freq_khz", a.freq_khz);
        c.positive("acoustics.spreading_k", a.spreading_k);
        c.positive("acoustics.bandwidth_hz", a.bandwidth_hz);
        c.positive("acoustics.sound_speed_mps", a.sound_speed_mps);
        c.within("acoustics.shipping", a.shipping, 0.0, 1.0);
        c.non_negative("acoustics.wind_mps", a.wind_mps);
        c.positive("acoustics.noise_power_w", a.noise_power_w);
        c.positive("acoustics.noise_psd_scale", a.noise_psd_scale);
        c.positive("acoustics.central_power_w", a.central_power_w);
    }

    fn check_fleet(&self, c: &mut Checker) {
        let f = &self.fleet;
        c.count_at_least("fleet.num_auvs", f.num_auvs, 1);
        if f.num_auvs > 64 {
            c.fail(
                "fleet.num_auvs",
                format!("must be <= 64, got {}", f.num_auvs),
            );
        }
        if c.positive("fleet.p_min_w", f.p_min_w) & c.positive("fleet.p_max_w", f.p_max_w) {
            c.ordered(
                ("fleet.p_min_w", f.p_min_w),
                ("fleet.p_max_w", f.p_max_w),
                false,
            );
        }
        c.positive("fleet.v_max_mps", f.v_max_mps);
        let lo = ("fleet.initial_energy_min_units", f.initial_energy_min_units);
        let hi = ("fleet.initial_energy_max_units", f.initial_energy_max_units);
        if c.positive(lo.0, lo.1) & c.positive(hi.0, hi.1) {
            c.ordered(lo, hi, true);
        }
        c.positive("fleet.energy_unit_j", f.energy_unit_j);
        let lo = ("fleet.capability_min", f.capability_min);
        let hi = ("fleet.capability_max", f.capability_max);
        if c.non_negative(lo.0, lo.1) & c.non_negative(hi.0, hi.1) {
            c.ordered(lo, hi, true);
        }
        c.positive("fleet.capability_ref", f.capability_ref);
    }

    fn check_task(&self, c: &mut Checker) {
        let t = &self.task;
        let g = &self.geometry;
        let len_ok = c.positive("task.area_length_m", t.area_length_m);
        let wid_ok = c.positive("task.area_width_m", t.area_width_m);
        let span = |i: usize| g.box_max_m[i] - g.box_min_m[i];
        if len_ok && t.area_length_m > span(0) {
            c.fail(
                "task.area_length_m",
                format!(
                    "{} m does not fit in the box's x span {} m",
                    t.area_length_m,
                    span(0)
                ),
            );
        }
        if wid_ok && t.area_width_m > span(1) {
            c.fail(
                "task.area_width_m",
                format!(
                    "{} m does not fit in the box's y span {} m",
                    t.area_width_m,
                    span(1)
                ),
            );
        }
        c.positive("task.base_radius_m", t.base_radius_m);
        c.non_negative("task.radius_growth_m", t.radius_growth_m);
        c.positive("task.scan_rate_rad_per_s", t.scan_rate_rad_per_s);
        c.non_negative("task.data_density_bit_per_m2", t.data_density_bit_per_m2);
        c.non_negative("task.command_bits", t.command_bits);
        if c.non_negative("task.depth_margin_m", t.depth_margin_m)
            && 2.0 * t.depth_margin_m >= span(2)
        {
            c.fail(
                "task.depth_margin_m",
                format!(
                    "twice {} m leaves no depth in the box's z span {} m",
                    t.depth_margin_m,
                    span(2)
                ),
            );
        }
    }

    fn check_current(&self, c: &mut Checker) {
        let v = &self.current;
        let lo = (
            "current.circulation_min_m2_per_s",
            v.circulation_min_m2_per_s,
        );
        let hi = (
            "current.circulation_max_m2_per_s",
            v.circulation_max_m2_per_s,
        );
        if c.non_negative(lo.0, lo.1) & c.non_negative(hi.0, hi.1) {
            c.ordered(lo, hi, true);
        }
        let lo = ("current.core_radius_min_m", v.core_radius_min_m);
        let hi = ("current.core_radius_max_m", v.core_radius_max_m);
        if c.positive(lo.0, lo.1) & c.positive(hi.0, hi.1) {
            c.ordered(lo, hi, true);
        }
        c.non_negative("current.depth_decay_m", v.depth_decay_m);
    }

    fn check_energy(&self, c: &mut Checker) {
        let e = &self.energy;
        c.positive("energy.water_density_kg_per_m3", e.water_density_kg_per_m3);
        c.positive("energy.area_m2", e.area_m2);
        c.non_negative("energy.drag_coefficient", e.drag_coefficient);
        c.non_negative("energy.net_weight_n", e.net_weight_n);
        c.non_negative("energy.scan_energy_j_per_m2", e.scan_energy_j_per_m2);
        if c.positive("energy.transmit_efficiency", e.transmit_efficiency)
            && e.transmit_efficiency > 1.0
        {
            c.fail(
                "energy.transmit_efficiency",
                format!("must be <= 1, got {}", e.transmit_efficiency),
            );
        }
    }

    fn check_episode(&self, c: &mut Checker) {
        let e = &self.episode;
        c.positive("episode.slice_s", e.slice_s);
        c.count_at_least("episode.slices_per_slot", e.slices_per_slot, 1);
        c.count_at_least("episode.slots_per_episode", e.slots_per_episode, 1);
    }

    fn check_reward(&self, c: &mut Checker) {
        let r = &self.reward;
        for (name, v) in [
            ("reward.covert_bonus", r.covert_bonus),
            ("reward.breach_penalty", r.breach_penalty),
            ("reward.excess_penalty", r.excess_penalty),
            ("reward.progress_per_m", r.progress_per_m),
            ("reward.arrival_bonus", r.arrival_bonus),
            ("reward.upload_bonus", r.upload_bonus),
            ("reward.deficit_per_kj", r.deficit_per_kj),
            ("reward.energy_price_per_kj", r.energy_price_per_kj),
            ("reward.coverage_weight", r.coverage_weight),
            ("reward.task_time_weight", r.task_time_weight),
            ("reward.low_reward_weight", r.low_reward_weight),
            ("reward.efficiency_weight", r.efficiency_weight),
            ("reward.team_efficiency_bonus", r.team_efficiency_bonus),
            ("reward.time_price_per_s", r.time_price_per_s),
        ] {
            c.finite(name, v);
        }
        c.positive("reward.task_time_scale_s", r.task_time_scale_s);
    }
}
