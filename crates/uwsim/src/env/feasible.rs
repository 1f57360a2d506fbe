//! Whether a scenario can be played at all, beyond its fields' ranges: the checks that need the
//! vehicle's energy model, which the scenario's own validation ([`Scenario::validate`]) sits
//! below. [`check_scenario`] runs both; [`Env::new`](super::Env::new) and the command line use it.

use nalgebra::Vector3;

use crate::config::validate::Checker;
use crate::error::Result;
use crate::scenario::Scenario;
use crate::task::{scan_delay_s, scan_slices};
use crate::vehicle::energy::{exploration_energy_j, mobility_energy_j};

/// Validates every field of `scenario` ([`Scenario::validate`]), then that its batteries can fly
/// a task ([`smallest_task_energy_j`]); every problem is reported as `field: reason`.
pub fn check_scenario(scenario: &Scenario) -> Result<()> {
    scenario.validate()?;
    let mut c = Checker::default();
    check_batteries(scenario, &mut c);
    c.finish()
}

/// The least energy any task can cost one AUV, J: a scan of a sub-target at the base radius
/// r_b (the exploration energy π r_b² κ) while holding station for the scan's slices (the hover
/// power of Eq. 13 at zero speed through the water), with no flight and no upload. Every real
/// trip costs more, so a battery below this cannot fly a single one.
pub fn smallest_task_energy_j(scenario: &Scenario) -> f64 {
    let slice_s = scenario.episode.slice_s;
    let scan_s =
        scan_slices(scan_delay_s(scenario.task.scan_rate_rad_per_s), slice_s) as f64 * slice_s;
    let hover_j_per_s = mobility_energy_j(&Vector3::zeros(), 1.0, &scenario.energy);
    exploration_energy_j(scenario.task.base_radius_m, &scenario.energy) + scan_s * hover_j_per_s
}

/// Refuses a fleet whose largest battery is below [`smallest_task_energy_j`].
fn check_batteries(scenario: &Scenario, c: &mut Checker) {
    let f = &scenario.fleet;
    let largest_j = f.initial_energy_max_units * f.energy_unit_j;
    let needed_j = smallest_task_energy_j(scenario);
    if largest_j < needed_j {
        c.fail(
            "fleet.initial_energy_max_units",
            format!(
                "the largest battery ({} units x fleet.energy_unit_j {} J = {largest_j:.4} J) \
                 cannot fly a single trip: the smallest task needs {needed_j:.4} J (a scan of \
                 task.base_radius_m at energy.scan_energy_j_per_m2, holding station for the \
                 task.scan_rate_rad_per_s scan's episode.slice_s slices at the hover power of \
                 energy.net_weight_n, energy.water_density_kg_per_m3 and energy.area_m2)",
                f.initial_energy_max_units, f.energy_unit_j
            ),
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_batteries_fly_and_a_tiny_one_is_refused() {
        let paper = Scenario::default();
        check_scenario(&paper).unwrap();
        let needed_j = smallest_task_energy_j(&paper);
        // π·5²·1 J of scan plus 10 s holding station at the hover power (≈ 2.2 W).
        assert!(needed_j > 78.0 && needed_j < 120.0, "{needed_j}");
        let mut tiny = paper.clone();
        tiny.fleet.initial_energy_min_units = 1.0;
        tiny.fleet.initial_energy_max_units = 2.0;
        let e = check_scenario(&tiny).unwrap_err().to_string();
        assert!(e.contains("fleet.initial_energy_max_units"), "{e}");
        assert!(e.contains("cannot fly a single trip"), "{e}");
    }

    #[test]
    fn field_problems_are_reported_before_the_batteries() {
        let mut bad = Scenario::default();
        bad.episode.slots_per_episode = 0;
        let e = check_scenario(&bad).unwrap_err().to_string();
        assert!(e.contains("episode.slots_per_episode"), "{e}");
    }
}
