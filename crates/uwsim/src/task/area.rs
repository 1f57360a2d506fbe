//! Where a task's AUVs go and what they cover: the target area, the exploration radius, greedy
//! sub-target placement, the data collected and coverage (Eq. 9).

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
    let mut placement = Placement::new(area, &radii_m[..n]);
    let mut centres = vec![area.centre_m; n];
    for i in service_order(area, &auv_positions_m[..n]) {
        centres[i] = placement.place(radii_m[i], &auv_positions_m[i]);
    }
    centres
}

/// [`place_subtargets`] one AUV at a time: the sub-targets placed so far on the grid of a team
/// whose smallest radius gives the step. Serving a team's AUVs in their order of service gives
/// `place_subtargets`'s centres, and so does every first part of that order served on the same
/// grid (an AUV's centre depends only on those served before it).
#[derive(Debug, Clone)]
pub struct Placement<'a> {
    area: &'a TargetArea,
    step_m: f64,
    placed: Vec<(Vector3<f64>, f64)>,
}

impl<'a> Placement<'a> {
    /// An empty placement on the grid of a team of radii `radii_m`.
    pub fn new(area: &'a TargetArea, radii_m: &[f64]) -> Self {
        Self {
            area,
            step_m: grid_step_m(radii_m),
            placed: Vec::with_capacity(radii_m.len()),
        }
    }

    /// The grid's step, m.
    pub fn step_m(&self) -> f64 {
        self.step_m
    }

    /// Places the next AUV served (radius `radius_m`, at `auv_m`) and returns its centre.
    pub fn place(&mut self, radius_m: f64, auv_m: &Vector3<f64>) -> Vector3<f64> {
        let r = radius_m;
        let mut best: Option<(Vector3<f64>, f64, f64)> = None;
        // The squared distance of the best point while it is clear (+∞ until one is).
        let mut clear_best_sq_m2 = f64::INFINITY;
        for c in grid_points(self.area, r, self.step_m) {
            let sq_m2 = (c - auv_m).norm_squared();
            if sq_m2 >= clear_best_sq_m2 {
                // A clear point at least as near is held (√ is monotone, so the distances
                // compare as their squares do): this one cannot beat it, whatever its
                // clearance, so neither that nor its distance is worked out.
                continue;
            }
            let cand = (c, clearance(&c, r, &self.placed), sq_m2.sqrt());
            if best.is_none_or(|b| better(&cand, &b)) {
                best = Some(cand);
                clear_best_sq_m2 = if cand.1 >= 0.0 { sq_m2 } else { f64::INFINITY };
            }
        }
        let c = best.map_or(self.area.centre_m, |b| b.0);
        self.placed.push((c, r));
        c
    }
}

/// The placement grid's step, m: half the smallest radius (at least 0.25 m).
pub fn grid_step_m(radii_m: &[f64]) -> f64 {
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

/// Data collected D′_n = φ π r_n², bit, with φ a density in bit/m².
pub fn collected_bits(radius_m: f64, data_density_bit_per_m2: f64) -> f64 {
    data_density_bit_per_m2 * std::f64::consts::PI * radius_m * radius_m
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::phases::efficiency_per_s;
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
