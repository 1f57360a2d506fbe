//! The task model: target areas, greedy sub-target placement, coverage (Eq. 9), the four delays
//! (Eqs. 8, 10–12), the phases of a selected AUV's slot with its slice-by-slice upload, and
//! cooperation efficiency η (Eq. 14).

use nalgebra::Vector3;
use rand::Rng;

use crate::scenario::{Geometry, Task as TaskConfig};

/// One task's target area: an l × w rectangle, axis-aligned, at one depth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TargetArea {
    /// Centre of the rectangle, m.
    pub centre_m: Vector3<f64>,
    /// Extent along x, m.
    pub length_m: f64,
    /// Extent along y, m.
    pub width_m: f64,
}

impl TargetArea {
    /// Draws an area whose rectangle lies inside the box, at a depth at least `depth_margin_m`
    /// from the box's top and bottom.
    pub fn sample(cfg: &TaskConfig, geometry: &Geometry, rng: &mut impl Rng) -> Self {
        let half = [
            cfg.area_length_m / 2.0,
            cfg.area_width_m / 2.0,
            cfg.depth_margin_m,
        ];
        let mut centre = [0.0; 3];
        for (i, c) in centre.iter_mut().enumerate() {
            let lo = geometry.box_min_m[i] + half[i];
            let hi = geometry.box_max_m[i] - half[i];
            *c = if hi > lo {
                lo + (hi - lo) * rng.random::<f64>()
            } else {
                0.5 * (lo + hi)
            };
        }
        Self {
            centre_m: Vector3::from(centre),
            length_m: cfg.area_length_m,
            width_m: cfg.area_width_m,
        }
    }

    /// Area l·w, m².
    pub fn area_m2(&self) -> f64 {
        self.length_m * self.width_m
    }
}

/// Exploration radius r_n = r_b + δ ln(C_n/C + 1), m.
pub fn exploration_radius_m(capability: f64, cfg: &TaskConfig, capability_ref: f64) -> f64 {
    cfg.base_radius_m + cfg.radius_growth_m * (capability / capability_ref).ln_1p()
}

/// Greedy non-overlapping placement of one circular sub-target per AUV inside `area`.
///
/// AUVs are served in order of their distance to the area's centre (nearest first). Each takes,
/// among the points of a grid (step: half the smallest radius) whose circle lies inside the
/// rectangle and overlaps no circle already placed, the one nearest to itself. When no such
/// point is left it takes the point of least overlap. Returns the centres in input order.
pub fn place_subtargets(
    area: &TargetArea,
    radii_m: &[f64],
    auv_positions_m: &[Vector3<f64>],
) -> Vec<Vector3<f64>> {
    let n = radii_m.len().min(auv_positions_m.len());
    let step = grid_step_m(&radii_m[..n]);
    let mut placed: Vec<(Vector3<f64>, f64)> = Vec::with_capacity(n);
    let mut centres = vec![area.centre_m; n];
    for i in service_order(area, &auv_positions_m[..n]) {
        let r = radii_m[i];
        let mut best: Option<(Vector3<f64>, f64, f64)> = None;
        // The squared distance of the best point while it is clear (+∞ until one is).
        let mut clear_best_sq_m2 = f64::INFINITY;
        for c in grid_points(area, r, step) {
            let sq_m2 = (c - auv_positions_m[i]).norm_squared();
            if sq_m2 >= clear_best_sq_m2 {
                // A clear point at least as near is held (√ is monotone, so the distances
                // compare as their squares do): this one cannot beat it, whatever its
                // clearance, so neither that nor its distance is worked out.
                continue;
            }
            let cand = (c, clearance(&c, r, &placed), sq_m2.sqrt());
            if best.is_none_or(|b| better(&cand, &b)) {
                best = Some(cand);
                clear_best_sq_m2 = if cand.1 >= 0.0 { sq_m2 } else { f64::INFINITY };
            }
        }
        let c = best.map_or(area.centre_m, |b| b.0);
        centres[i] = c;
        placed.push((c, r));
    }
    centres
}

/// The placement grid's step, m: half the smallest radius (at least 0.25 m).
fn grid_step_m(radii_m: &[f64]) -> f64 {
    radii_m
        .iter()
        .fold(f64::INFINITY, |a, &r| a.min(r))
        .max(0.5)
        * 0.5
}

/// The order in which the AUVs choose their sub-targets: nearest to the area's centre first,
/// ties by index.
fn service_order(area: &TargetArea, auv_positions_m: &[Vector3<f64>]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..auv_positions_m.len()).collect();
    let dist_to_centre = |i: usize| (auv_positions_m[i] - area.centre_m).norm();
    order.sort_by(|&a, &b| {
        dist_to_centre(a)
            .total_cmp(&dist_to_centre(b))
            .then(a.cmp(&b))
    });
    order
}

/// Whether candidate `a` (point, clearance, distance to the AUV) beats `b`: any non-overlapping
/// point beats an overlapping one; among non-overlapping ones the nearer wins; among
/// overlapping ones the larger clearance wins.
fn better(a: &(Vector3<f64>, f64, f64), b: &(Vector3<f64>, f64, f64)) -> bool {
    match (a.1 >= 0.0, b.1 >= 0.0) {
        (true, false) => true,
        (false, true) => false,
        (true, true) => a.2 < b.2,
        (false, false) => a.1 > b.1,
    }
}

/// The smallest gap between a circle (c, r) and those placed (negative: overlap), m.
fn clearance(c: &Vector3<f64>, r: f64, placed: &[(Vector3<f64>, f64)]) -> f64 {
    placed
        .iter()
        .map(|(p, rp)| (c - p).norm() - r - rp)
        .fold(f64::INFINITY, f64::min)
}

/// Grid points in `area` (at its depth) whose circle of radius `r` lies inside the rectangle;
/// the centre alone when the circle is wider than the rectangle.
fn grid_points(area: &TargetArea, r: f64, step: f64) -> impl Iterator<Item = Vector3<f64>> + '_ {
    let axis = move |half: f64| {
        let span = (half - r).max(0.0);
        let count = (2.0 * span / step).floor() as usize;
        let offset = span - count as f64 * step / 2.0;
        (0..=count).map(move |k| -span + offset + k as f64 * step)
    };
    let c = area.centre_m;
    axis(area.length_m / 2.0).flat_map(move |dx| {
        axis(area.width_m / 2.0).map(move |dy| Vector3::new(c.x + dx, c.y + dy, c.z))
    })
}

/// Coverage ς = min(1, Σ π r_n² / (l·w)) over the AUVs that delivered their data (Eq. 9).
///
/// Deviations: the paper divides by L² for an l × w rectangle, and counts every selected AUV;
/// here an AUV whose data did not reach the central AUV within the slot adds no area.
pub fn coverage(scanned_radii_m: impl IntoIterator<Item = f64>, area: &TargetArea) -> f64 {
    // A fold from +0.0: `sum` starts from −0.0, and nobody scanning must read as coverage 0.
    let covered = scanned_radii_m
        .into_iter()
        .map(|r| std::f64::consts::PI * r * r)
        .fold(0.0, |acc, a| acc + a);
    (covered / area.area_m2()).min(1.0)
}

/// Propagation delay d/v_u, s. Deviation: Eqs. 8 and 11 write v_u/d (units of 1/s).
pub fn propagation_delay_s(distance_m: f64, sound_speed_mps: f64) -> f64 {
    distance_m / sound_speed_mps
}

/// Dispatch delay T^d = d_{n,c}/v_u + d(t)/R_{c,n}, s (Eq. 8 corrected).
pub fn dispatch_delay_s(
    distance_m: f64,
    sound_speed_mps: f64,
    command_bits: f64,
    rate_bps: f64,
) -> f64 {
    propagation_delay_s(distance_m, sound_speed_mps) + command_bits / rate_bps
}

/// Move delay T^m = Δτ·min(τ*, T), s (Eq. 10 corrected): `arrival_slice` is τ*, the 1-based
/// slice at whose end the AUV was first within r_n of its sub-target; `None` if it never was.
pub fn move_delay_s(arrival_slice: Option<usize>, slice_s: f64, slices_per_slot: usize) -> f64 {
    slice_s
        * arrival_slice
            .unwrap_or(slices_per_slot)
            .min(slices_per_slot) as f64
}

/// Exploration delay T^e = 2π/ϖ, s, with ϖ the sonar's rotation rate in rad/s.
pub fn scan_delay_s(scan_rate_rad_per_s: f64) -> f64 {
    std::f64::consts::TAU / scan_rate_rad_per_s
}

/// Data collected D′_n = φ π r_n², bit, with φ a density in bit/m².
pub fn collected_bits(radius_m: f64, data_density_bit_per_m2: f64) -> f64 {
    data_density_bit_per_m2 * std::f64::consts::PI * radius_m * radius_m
}

/// Where one selected AUV stands in its slot (model notes §1.7b): it moves to its sub-target,
/// scans it holding station, uploads what it collected, and is then done.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TaskPhase {
    /// Flying to the sub-target (until within r_n of its centre).
    #[default]
    Moving,
    /// Scanning the sub-target, holding station.
    Scanning {
        /// Scan slices still to fly, the next one included (≥ 1).
        slices_left: usize,
    },
    /// Sending the collected data to the central AUV, one slice at a time.
    Uploading,
    /// Every bit delivered: the AUV neither transmits nor moves for the rest of the slot.
    Delivered,
}

impl TaskPhase {
    /// Index of the phase in the observation's one-hot block (moving, scanning, uploading,
    /// delivered).
    pub fn index(self) -> usize {
        match self {
            Self::Moving => 0,
            Self::Scanning { .. } => 1,
            Self::Uploading => 2,
            Self::Delivered => 3,
        }
    }
}

/// Whole slices a scan of `scan_s` seconds occupies, ⌈T^e/Δτ⌉ (at least 1).
pub fn scan_slices(scan_s: f64, slice_s: f64) -> usize {
    ((scan_s / slice_s).ceil() as usize).max(1)
}

/// What one upload slice delivers.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UploadSlice {
    /// Bits delivered in the slice.
    pub bits: f64,
    /// Seconds of the slice spent transmitting data: Δτ while data remains after it, less in
    /// the slice that finishes the upload.
    pub active_s: f64,
}

/// One slice of the upload (Eq. 11 spread over slices, model notes §1.7b): at the rate R_{n,c}
/// of this slice's power and distance the AUV delivers min(remaining, R·Δτ) bits; the slice that
/// finishes the upload counts only the fraction remaining/R of Δτ. Deviation: the paper
/// evaluates T^up = D′/R once, at one power; here the power may change every slice and Eve hears
/// every one of them.
pub fn upload_slice(remaining_bits: f64, rate_bps: f64, slice_s: f64) -> UploadSlice {
    if remaining_bits <= 0.0 {
        return UploadSlice::default();
    }
    let capacity = rate_bps * slice_s;
    if capacity >= remaining_bits {
        UploadSlice {
            bits: remaining_bits,
            active_s: remaining_bits / rate_bps,
        }
    } else {
        UploadSlice {
            bits: capacity.max(0.0),
            active_s: slice_s,
        }
    }
}

/// T_task = max over the selected AUVs of T_n, s (Eq. 12; the paper's T_m^d is read T_n^d and
/// the max runs over selected AUVs only). T_n = T^d + T^m + T^e + T^up for an AUV that
/// delivered, T^d + Δτ·T for one that did not (§1.7b). 0 for an empty team.
pub fn task_time_s(per_auv_total_s: impl IntoIterator<Item = f64>) -> f64 {
    per_auv_total_s.into_iter().fold(0.0, f64::max)
}

/// Cooperation efficiency η = ς / T_task, 1/s (Eq. 14). 0 when T_task is 0.
pub fn efficiency_per_s(coverage: f64, task_time_s: f64) -> f64 {
    if task_time_s > 0.0 {
        coverage / task_time_s
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn nobody_delivering_covers_a_positive_zero() {
        let area = TargetArea {
            centre_m: Vector3::zeros(),
            length_m: 40.0,
            width_m: 20.0,
        };
        let c = coverage(std::iter::empty(), &area);
        assert!(c == 0.0 && c.is_sign_positive(), "{c}");
        assert!(efficiency_per_s(c, 30.0).is_sign_positive());
    }

    fn area() -> TargetArea {
        TargetArea {
            centre_m: Vector3::new(10.0, -20.0, -50.0),
            length_m: 50.0,
            width_m: 50.0,
        }
    }

    // Hand-worked: r = 5 + 5 ln 1.5 = 7.02733 m; D′ = 5e4·π·7.02733² = 7.757e6 bit.
    #[test]
    fn radius_and_data() {
        let r = exploration_radius_m(5.0, &TaskConfig::default(), 10.0);
        assert!((r - 7.027_33).abs() < 1e-5);
        assert!((collected_bits(r, 5e4) - 7.757e6).abs() < 1e3);
    }

    #[test]
    fn five_subtargets_fit_without_overlap_inside_the_area() {
        let radii = [7.027; 5];
        let auvs: Vec<_> = (0..5)
            .map(|i| Vector3::new(-90.0 + 40.0 * i as f64, 80.0, -100.0))
            .collect();
        let c = place_subtargets(&area(), &radii, &auvs);
        for i in 0..5 {
            assert!((c[i].x - 10.0).abs() <= 25.0 - 7.027 + 1e-9);
            assert!((c[i].y + 20.0).abs() <= 25.0 - 7.027 + 1e-9);
            assert_eq!(c[i].z, -50.0);
            for j in 0..i {
                assert!(
                    (c[i] - c[j]).norm() >= 2.0 * 7.027 - 1e-9,
                    "{i} and {j} overlap"
                );
            }
        }
    }

    #[test]
    fn nearest_auv_gets_the_nearest_point() {
        let c = place_subtargets(&area(), &[7.0], &[Vector3::new(100.0, 100.0, -50.0)]);
        // Nearest grid point to (100, 100) is the (+x, +y) corner inset by r.
        assert!((c[0].x - (35.0 - 7.0)).abs() < 1.8 && (c[0].y - (5.0 - 7.0)).abs() < 1.8);
    }

    #[test]
    fn crowded_area_still_places_everyone() {
        let small = TargetArea {
            length_m: 10.0,
            width_m: 10.0,
            ..area()
        };
        let c = place_subtargets(&small, &[7.0; 3], &[Vector3::zeros(); 3]);
        assert_eq!(c.len(), 3);
        assert!(c.iter().all(|p| (p - small.centre_m).norm() < 1e-9));
    }

    /// Skipping the clearance of points that cannot win changes no choice: the placement equals
    /// the plain search over every grid point, on crowded and roomy areas alike.
    #[test]
    fn skipped_points_change_no_placement() {
        let plain = |area: &TargetArea, radii: &[f64], auvs: &[Vector3<f64>]| {
            let step = grid_step_m(radii);
            let mut placed = Vec::new();
            let mut centres = vec![area.centre_m; radii.len()];
            for i in service_order(area, auvs) {
                let best = grid_points(area, radii[i], step)
                    .map(|c| (c, clearance(&c, radii[i], &placed), (c - auvs[i]).norm()))
                    .reduce(|b, c| if better(&c, &b) { c } else { b });
                centres[i] = best.map_or(area.centre_m, |b| b.0);
                placed.push((centres[i], radii[i]));
            }
            centres
        };
        for (k, side_m) in [12.0, 30.0, 50.0, 80.0].into_iter().enumerate() {
            let a = TargetArea {
                length_m: side_m,
                width_m: 0.8 * side_m,
                ..area()
            };
            let radii: Vec<f64> = (0..6).map(|i| 5.0 + ((i * 7 + k) % 5) as f64).collect();
            let auvs: Vec<_> = (0..6)
                .map(|i| {
                    let t = 1.3 * (i + k) as f64;
                    Vector3::new(90.0 * t.cos(), 70.0 * t.sin(), -60.0)
                })
                .collect();
            assert_eq!(
                place_subtargets(&a, &radii, &auvs),
                plain(&a, &radii, &auvs)
            );
        }
    }

    // 5·π·7.02733²/2500 = 0.3103; a huge radius caps at 1.
    #[test]
    fn coverage_is_capped() {
        assert!((coverage([7.027_33; 5], &area()) - 0.310_3).abs() < 1e-4);
        assert_eq!(coverage([100.0], &area()), 1.0);
        assert_eq!(coverage([], &area()), 0.0);
    }

    // Model notes §3.4: T^d = 0.077 s at 100 m with 8 kbit at 1 W.
    #[test]
    fn delays() {
        let rate = crate::acoustics::link::shannon_rate_bps(
            1e7,
            crate::acoustics::link::snr(
                1.0,
                crate::acoustics::propagation::path_loss(100.0, 30.0, 1.5),
                0.015_397_5,
            ),
        );
        let td = dispatch_delay_s(100.0, 1500.0, 8000.0, rate);
        assert!((td - 0.077).abs() < 1e-3, "{td}");
        assert_eq!(move_delay_s(Some(17), 2.0, 100), 34.0);
        assert_eq!(move_delay_s(None, 2.0, 100), 200.0);
        assert!((scan_delay_s(0.2 * std::f64::consts::PI) - 10.0).abs() < 1e-12);
        assert_eq!(task_time_s([3.0, 9.0, 4.0]), 9.0);
        assert_eq!(efficiency_per_s(0.3, 60.0), 0.005);
        assert_eq!(efficiency_per_s(0.3, 0.0), 0.0);
    }

    // 7.757e6 bit at 1.4710 Mbit/s: slices 1 and 2 carry 2.942e6 each (the whole 2 s), slice 3
    // the last 1.873e6 in 1.2733 s: 5.2733 s in all, as D′/R.
    #[test]
    fn upload_runs_over_slices_and_the_last_is_partial() {
        let (bits, rate) = (7.757e6, 1.4710e6);
        let mut left = bits;
        let mut active = Vec::new();
        while left > 0.0 {
            let u = upload_slice(left, rate, 2.0);
            left -= u.bits;
            active.push(u.active_s);
        }
        assert_eq!(active.len(), 3);
        assert_eq!(&active[..2], &[2.0, 2.0]);
        assert!((active[2] - 1.273_283).abs() < 1e-5, "{}", active[2]);
        assert!((active.iter().sum::<f64>() - bits / rate).abs() < 1e-9);
        assert_eq!(upload_slice(0.0, rate, 2.0), UploadSlice::default());
        // No rate: the whole slice transmits and nothing arrives.
        assert_eq!(
            upload_slice(5.0, 0.0, 2.0),
            UploadSlice {
                bits: 0.0,
                active_s: 2.0
            }
        );
    }

    #[test]
    fn scan_takes_whole_slices() {
        assert_eq!(scan_slices(10.0, 2.0), 5);
        assert_eq!(scan_slices(9.0, 2.0), 5);
        assert_eq!(scan_slices(0.5, 2.0), 1);
    }

    #[test]
    fn sampled_areas_fit_the_box() {
        let g = Geometry::default();
        let cfg = TaskConfig::default();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for _ in 0..200 {
            let a = TargetArea::sample(&cfg, &g, &mut rng);
            assert!(a.centre_m.x.abs() <= 75.0 && a.centre_m.y.abs() <= 75.0);
            assert!(a.centre_m.z <= -10.0 && a.centre_m.z >= -190.0);
        }
    }
}
