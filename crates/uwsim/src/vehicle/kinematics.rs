//! AUV kinematics: p ← clip_box(p + Δτ (V + V_T)), ‖V‖ ≤ V_max.

use nalgebra::Vector3;

use crate::scenario::Geometry;

/// Scales `thrust_mps` down so that its norm is at most `v_max_mps` (direction kept).
///
/// Huge finite components whose norm overflows are pre-scaled, so the direction survives.
#[inline]
pub fn limit_speed(thrust_mps: Vector3<f64>, v_max_mps: f64) -> Vector3<f64> {
    let largest = thrust_mps.amax();
    if largest > 1e150 {
        return (thrust_mps / largest).normalize() * v_max_mps;
    }
    let speed = thrust_mps.norm();
    if speed > v_max_mps {
        thrust_mps * (v_max_mps / speed)
    } else {
        thrust_mps
    }
}

/// Clamps `p` into the box of `geometry`, component by component.
#[inline]
pub fn clip_to_box(p: Vector3<f64>, geometry: &Geometry) -> Vector3<f64> {
    Vector3::new(
        p.x.clamp(geometry.box_min_m[0], geometry.box_max_m[0]),
        p.y.clamp(geometry.box_min_m[1], geometry.box_max_m[1]),
        p.z.clamp(geometry.box_min_m[2], geometry.box_max_m[2]),
    )
}

/// One forward-Euler step of `slice_s` seconds.
///
/// The thrust velocity `thrust_mps` is relative to the water; the ground velocity adds the
/// current `current_mps` taken at the start of the slice. Deviation from the paper: its update
/// p + τ v multiplies by the slice *index* τ and leaves the current out; we use Δτ and add V_T.
#[inline]
pub fn advance(
    position_m: Vector3<f64>,
    thrust_mps: Vector3<f64>,
    current_mps: Vector3<f64>,
    slice_s: f64,
    geometry: &Geometry,
) -> Vector3<f64> {
    clip_to_box(position_m + slice_s * (thrust_mps + current_mps), geometry)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn speed_limit_keeps_direction() {
        let v = limit_speed(Vector3::new(6.0, 8.0, 0.0), 5.0);
        assert!((v - Vector3::new(3.0, 4.0, 0.0)).norm() < 1e-12);
        let huge = limit_speed(Vector3::new(f64::MAX, 0.0, f64::MAX), 5.0);
        assert!((huge.norm() - 5.0).abs() < 1e-9 && (huge.x - huge.z).abs() < 1e-12);
        let slow = Vector3::new(1.0, 0.0, 0.0);
        assert_eq!(limit_speed(slow, 5.0), slow);
    }

    // 2 s at 3 m/s through the water plus 1 m/s of current along x: 8 m.
    #[test]
    fn advance_adds_current() {
        let g = Geometry::default();
        let p = advance(
            Vector3::new(0.0, 0.0, -50.0),
            Vector3::new(3.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            2.0,
            &g,
        );
        assert_eq!(p, Vector3::new(8.0, 0.0, -50.0));
    }

    #[test]
    fn advance_stays_in_the_box() {
        let g = Geometry::default();
        let p = advance(
            Vector3::new(99.0, -99.0, -1.0),
            Vector3::new(5.0, -5.0, 5.0),
            Vector3::zeros(),
            2.0,
            &g,
        );
        assert_eq!(p, Vector3::new(100.0, -100.0, 0.0));
    }
}
