//! Covertness: the KL divergence between Eve's two hypotheses (Eq. 7) and the constraint
//! D(P0‖P1) ≤ 2ε² (15a), with the largest covert SNR, power and radius that follow from it.

/// Below this SNR the KL divergence is evaluated from its series, avoiding cancellation.
const SERIES_LIMIT: f64 = 1e-3;

/// D(P0‖P1) = ½ (ln(1+γ) − γ/(1+γ)) in nats, for Eve's SNR `snr` ≥ 0 (Eq. 7).
///
/// Exact for real Gaussian signalling (N(0,σ²) against N(0,σ²(1+γ))). For γ < 10⁻³ it uses the
/// series ½(γ²/2 − 2γ³/3 + 3γ⁴/4 − 4γ⁵/5), since the closed form loses every digit to
/// cancellation at small γ. Negative inputs are treated as 0.
pub fn kl_divergence(snr: f64) -> f64 {
    let g = snr.max(0.0);
    if g < SERIES_LIMIT {
        let g2 = g * g;
        0.5 * g2 * (0.5 - g * (2.0 / 3.0 - g * (0.75 - g * 0.8)))
    } else {
        0.5 * (g.ln_1p() - g / (1.0 + g))
    }
}

/// The constraint's limit 2ε² in nats (Pinsker: detection error ≥ 1 − ε).
pub fn kl_limit(epsilon: f64) -> f64 {
    2.0 * epsilon * epsilon
}

/// Eve's lowest achievable detection-error probability P_FA + P_MD for a divergence `kl` (nats),
/// by Pinsker's inequality: 1 − √(D/2), floored at 0. D ≤ 2ε² makes it ≥ 1 − ε, the covert
/// requirement (15a) read the other way.
pub fn detection_error_lower_bound(kl: f64) -> f64 {
    (1.0 - (kl.max(0.0) / 2.0).sqrt()).max(0.0)
}

/// Whether a team SNR `snr` at Eve is covert for `epsilon`: D(γ) ≤ 2ε².
pub fn is_covert(snr: f64, epsilon: f64) -> bool {
    kl_divergence(snr) <= kl_limit(epsilon)
}

/// The largest covert SNR γ*(ε), the root of D(γ) = 2ε², solved by bisection to machine
/// precision (D is strictly increasing in γ, so the root is unique).
///
/// D grows without bound (like ½ ln γ), so every finite ε > 0 has a finite root; ε ≤ 0 or NaN
/// gives 0 (nothing is covert).
pub fn max_covert_snr(epsilon: f64) -> f64 {
    if epsilon <= 0.0 || epsilon.is_nan() {
        return 0.0;
    }
    match bracket_root(kl_divergence, kl_limit(epsilon), 0.0, 1.0, f64::MAX) {
        Some((lo, _)) => lo,
        None => f64::INFINITY,
    }
}

/// The root of `f(x) = target` for an increasing `f`, bracketed to adjacent floats: from
/// [`lo`, `hi`], `hi` doubles until f(hi) ≥ target (`None` once it passes `limit`), then
/// bisection narrows the bracket (at most 200 halvings). Returns (lo, hi) with f(lo) < target
/// ≤ f(hi).
fn bracket_root(
    f: impl Fn(f64) -> f64,
    target: f64,
    mut lo: f64,
    mut hi: f64,
    limit: f64,
) -> Option<(f64, f64)> {
    while f(hi) < target {
        hi *= 2.0;
        if hi > limit {
            return None;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) < target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some((lo, hi))
}

/// The largest covert power of one AUV, W, given the SNR `others_snr` the rest of the team
/// already produces at Eve: P ≤ (γ* − γ_others)·A(d_{n,e})·σ².
///
/// Negative when the rest of the team alone already breaks covertness (infeasible even at P = 0).
pub fn max_covert_power_w(
    max_snr: f64,
    others_snr: f64,
    path_loss_to_eve: f64,
    noise_power_w: f64,
) -> f64 {
    (max_snr - others_snr) * path_loss_to_eve * noise_power_w
}

/// The covert radius, m: the distance from Eve inside which `num_auvs` co-located AUVs, each at
/// `power_w`, break covertness. 0 when they are covert even at the 1 m reference distance.
///
/// `path_loss_of` maps a distance in m to the linear path loss (monotone increasing for d ≥ 1 m);
/// the radius is the root of N·P / (A(r)·σ²) = γ*, found by bisection.
pub fn covert_radius_m(
    power_w: f64,
    num_auvs: usize,
    max_snr: f64,
    noise_power_w: f64,
    path_loss_of: impl Fn(f64) -> f64,
) -> f64 {
    let needed_loss = num_auvs as f64 * power_w / (max_snr * noise_power_w);
    if needed_loss <= path_loss_of(1.0) {
        return 0.0;
    }
    match bracket_root(path_loss_of, needed_loss, 1.0, 2.0, 1e12) {
        Some((_, hi)) => hi,
        None => f64::INFINITY,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::acoustics::propagation::path_loss;
    use proptest::prelude::*;

    const SIGMA2: f64 = 0.015_397_5;

    // At the covert limit D = 2ε² the bound is exactly 1 − ε; silence (D = 0) gives 1, and a
    // divergence beyond 2 nats gives the floor 0.
    #[test]
    fn detection_error_bound_at_the_limit() {
        for eps in [0.01, 0.05, 0.1] {
            assert!((detection_error_lower_bound(kl_limit(eps)) - (1.0 - eps)).abs() < 1e-15);
        }
        assert_eq!(detection_error_lower_bound(0.0), 1.0);
        assert_eq!(detection_error_lower_bound(3.0), 0.0);
    }

    // Hand-worked: ln(1.1558486) = 0.1448348 and 0.1558486/1.1558486 = 0.1348348, so
    // D = ½·0.0100000 = 0.005 = 2·0.05².
    #[test]
    fn kl_at_the_covert_limit() {
        assert!((kl_divergence(0.155_848_6) - 0.005).abs() < 1e-8);
        assert!((kl_limit(0.05) - 0.005).abs() < 1e-15);
    }

    // Model-notes table: γ* = 0.028826, 0.058769, 0.155849, 0.345585 for ε = 0.01 … 0.1.
    #[test]
    fn max_covert_snr_table() {
        for (eps, want) in [
            (0.01, 0.028_826),
            (0.02, 0.058_769),
            (0.05, 0.155_849),
            (0.10, 0.345_585),
        ] {
            let got = max_covert_snr(eps);
            assert!((got - want).abs() < 1e-6, "ε={eps}: {got} vs {want}");
            assert!((kl_divergence(got) - kl_limit(eps)).abs() < 1e-14);
        }
    }

    // At γ = 1e-3 the series and the closed form agree to better than 1e-6 relative:
    // 2.49667e-7 (model notes §4.10).
    #[test]
    fn series_matches_closed_form_at_the_switch() {
        let g: f64 = 1e-3;
        let closed = 0.5 * (g.ln_1p() - g / (1.0 + g));
        let series = kl_divergence(g * (1.0 - 1e-12));
        assert!((series / closed - 1.0).abs() < 1e-6);
        assert!((closed - 2.49667e-7).abs() < 1e-11);
    }

    #[test]
    fn small_snr_is_not_lost_to_cancellation() {
        // D ≈ γ²/4 for tiny γ; a naive closed form returns 0 or noise here.
        let g = 1e-9;
        assert!((kl_divergence(g) / (g * g / 4.0) - 1.0).abs() < 1e-6);
    }

    // Model notes §3.3: 80 m for one AUV at P_max, 2.6 m at P_min, 200.7 m for five at P_max.
    #[test]
    fn covert_radii_of_the_calibration() {
        let gs = max_covert_snr(0.05);
        let a = |d: f64| path_loss(d, 30.0, 1.5);
        assert!((covert_radius_m(2.0, 1, gs, SIGMA2, a) - 80.0).abs() < 0.05);
        assert!((covert_radius_m(0.01, 1, gs, SIGMA2, a) - 2.6).abs() < 0.05);
        assert!((covert_radius_m(2.0, 5, gs, SIGMA2, a) - 200.7).abs() < 0.1);
        assert_eq!(covert_radius_m(1e-6, 1, gs, SIGMA2, a), 0.0);
    }

    // Model notes: one AUV alone may use 0.22 W at 20 m and 2.90 W at 100 m.
    #[test]
    fn max_covert_power_single_auv() {
        let gs = max_covert_snr(0.05);
        let p20 = max_covert_power_w(gs, 0.0, path_loss(20.0, 30.0, 1.5), SIGMA2);
        let p100 = max_covert_power_w(gs, 0.0, path_loss(100.0, 30.0, 1.5), SIGMA2);
        assert!((p20 - 0.22).abs() < 0.005, "{p20}");
        assert!((p100 - 2.90).abs() < 0.005, "{p100}");
        assert!(max_covert_power_w(gs, 2.0 * gs, 100.0, SIGMA2) < 0.0);
    }

    #[test]
    fn covertness_flag() {
        assert!(is_covert(0.15, 0.05));
        assert!(!is_covert(0.16, 0.05));
    }

    proptest! {
        #[test]
        fn kl_is_non_negative_and_increasing(g in 0.0f64..1e6, step in 1e-9f64..10.0) {
            let d = kl_divergence(g);
            prop_assert!(d >= 0.0 && d.is_finite());
            prop_assert!(kl_divergence(g + step) >= d);
        }

        #[test]
        fn max_covert_snr_is_the_root(eps in 1e-4f64..0.7) {
            let g = max_covert_snr(eps);
            prop_assert!(is_covert(g, eps));
            prop_assert!(!is_covert(g * (1.0 + 1e-9) + 1e-15, eps));
        }
    }
}
