//! `hmappo link`: the link budget of one acoustic link.

use anyhow::Result;
use uwsim::acoustics::budget::{LinkBudget, link_budget};

use crate::args::LinkArgs;
use crate::settings::{EPSILON, InputError, SettingsDoc};

/// Runs `hmappo link`.
pub fn run(args: &LinkArgs) -> Result<()> {
    check_flags(args)?;
    let scenario = SettingsDoc::load(args.config.as_deref(), &args.overrides)?
        .with_some("--freq-khz", "scenario.acoustics.freq_khz", args.freq_khz)?
        .with_some("--shipping", "scenario.acoustics.shipping", args.shipping)?
        .with_some("--wind-mps", "scenario.acoustics.wind_mps", args.wind_mps)?
        .with_some("--epsilon", EPSILON, args.epsilon)?
        .settings()?
        .scenario;
    let budget = link_budget(&scenario, args.distance_m, args.power_w, args.auvs)
        .map_err(|e| InputError(e.to_string()))?;
    if args.json {
        println!("{}", serde_json::to_string(&budget)?);
    } else {
        print!("{}", table(&budget));
    }
    Ok(())
}

/// Checks the range of each flag that is not a field of the settings, naming the flag (the
/// others are checked with the settings).
fn check_flags(a: &LinkArgs) -> Result<(), InputError> {
    let bad = |flag: &str, why: String| Err(InputError(format!("{flag}: {why}")));
    if !(a.distance_m.is_finite() && a.distance_m >= 0.0) {
        return bad(
            "--distance-m",
            format!("must be a finite distance >= 0 m, got {}", a.distance_m),
        );
    }
    if !(a.power_w.is_finite() && a.power_w >= 0.0) {
        return bad(
            "--power-w",
            format!("must be a finite power >= 0 W, got {}", a.power_w),
        );
    }
    if a.auvs == 0 {
        return bad("--auvs", "must be at least 1".to_string());
    }
    Ok(())
}

/// The readable table, with units.
fn table(b: &LinkBudget) -> String {
    let rows: Vec<(&str, String)> = vec![
        ("distance", format!("{:.3} m", b.distance_m)),
        ("power per AUV", format!("{} W", b.power_w)),
        ("AUVs", b.auvs.to_string()),
        ("frequency", format!("{} kHz", b.freq_khz)),
        (
            "absorption (Thorp)",
            format!("{:.4} dB/km", b.absorption_db_per_km),
        ),
        ("path loss", format!("{:.3} dB", b.path_loss_db)),
        (
            "noise PSD, total",
            format!("{:.3} dB re 1 uPa^2/Hz", b.noise_psd_db),
        ),
        ("  turbulence", format!("{:.3} dB", b.noise_turbulence_db)),
        ("  shipping", format!("{:.3} dB", b.noise_shipping_db)),
        ("  wind", format!("{:.3} dB", b.noise_wind_db)),
        ("  thermal", format!("{:.3} dB", b.noise_thermal_db)),
        ("receiver noise power", format!("{:.7} W", b.noise_power_w)),
        ("SNR at Eve", format!("{:.5} ({:.2} dB)", b.snr, b.snr_db)),
        ("KL divergence D", format!("{:.6} nats", b.kl_divergence)),
        (
            "limit 2 eps^2",
            format!("{:.6} nats (eps = {})", b.kl_limit, b.epsilon),
        ),
        ("largest covert SNR", format!("{:.6}", b.max_covert_snr)),
        ("covert", if b.covert { "yes" } else { "NO" }.to_string()),
        (
            "largest covert power",
            format!("{:.4} W per AUV", b.max_covert_power_w),
        ),
        ("covert radius", format!("{:.2} m", b.covert_radius_m)),
        ("rate (one AUV)", format!("{:.4} Mbit/s", b.rate_bps / 1e6)),
    ];
    rows.iter().map(|(k, v)| format!("{k:<24}{v}\n")).collect()
}
