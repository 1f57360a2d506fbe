//! `hmappo link` end to end: the reference budget, the table, and refused input.

use crate::util::hmappo;

fn json(args: &[&str]) -> serde_json::Value {
    let out = hmappo(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        text.trim().lines().count(),
        1,
        "exactly one JSON object: {text}"
    );
    serde_json::from_str(&text).unwrap()
}

fn close(v: &serde_json::Value, key: &str, want: f64, tol: f64) {
    let got = v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} missing from {v}"));
    assert!((got - want).abs() <= tol, "{key}: {got} vs {want}");
}

#[test]
fn paper_defaults_at_100_m_and_2_w() {
    let v = json(&["link", "--distance-m", "100", "--power-w", "2", "--json"]);
    close(&v, "path_loss_db", 30.828, 5e-4);
    close(&v, "noise_psd_db", 21.269, 5e-4);
    close(&v, "snr", 0.10734, 5e-6);
    close(&v, "rate_bps", 1.4710e6, 100.0);
    close(&v, "absorption_db_per_km", 8.2804, 1e-4);
    close(&v, "kl_limit", 0.005, 1e-12);
    close(&v, "max_covert_snr", 0.155849, 1e-6);
    close(&v, "covert_radius_m", 80.0, 0.01);
    assert_eq!(v["covert"], serde_json::Value::Bool(true));
    for key in [
        "noise_turbulence_db",
        "noise_shipping_db",
        "noise_wind_db",
        "noise_thermal_db",
        "snr_db",
        "kl_divergence",
        "max_covert_power_w",
    ] {
        assert!(v[key].is_number(), "{key}");
    }
}

// Two AUVs 99.5 m from Eve at P_max break covertness (γ = 0.217). By hand: A(99.4987 m) =
// 992.49 · 10^{0.082389} = 1199.85, so each of the two may use 0.155849·1199.85·0.0153975/2
// = 1.4396 W.
#[test]
fn a_team_shares_the_budget() {
    let v = json(&[
        "link",
        "--distance-m",
        "99.4987",
        "--power-w",
        "2",
        "--auvs",
        "2",
        "--json",
    ]);
    close(&v, "snr", 0.2171, 1e-3);
    assert_eq!(v["covert"], serde_json::Value::Bool(false));
    close(&v, "max_covert_power_w", 1.4396, 1e-3);
    close(&v, "covert_radius_m", 120.6, 0.1);
}

#[test]
fn flags_override_the_config() {
    let v = json(&[
        "link",
        "--distance-m",
        "100",
        "--power-w",
        "2",
        "--epsilon",
        "0.01",
        "--wind-mps",
        "5",
        "--json",
    ]);
    close(&v, "max_covert_snr", 0.028826, 1e-6);
    close(&v, "noise_psd_db", 37.023, 1e-3);
    close(&v, "covert_radius_m", 209.1, 0.1);
}

#[test]
fn table_has_units() {
    let out = hmappo(&["link", "--distance-m", "100", "--power-w", "2"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for unit in ["dB/km", "dB re 1 uPa^2/Hz", "Mbit/s", "nats", " m\n"] {
        assert!(text.contains(unit), "{unit} missing from\n{text}");
    }
}

#[test]
fn bad_input_is_one_line_naming_the_flag() {
    for (args, flag) in [
        (vec!["--distance-m", "-1", "--power-w", "1"], "--distance-m"),
        (
            vec!["--distance-m", "NaN", "--power-w", "1"],
            "--distance-m",
        ),
        (
            vec!["--distance-m", "10", "--power-w", "1", "--freq-khz", "0"],
            "--freq-khz",
        ),
        (
            vec!["--distance-m", "10", "--power-w", "1", "--epsilon", "0"],
            "--epsilon",
        ),
        (
            vec!["--distance-m", "10", "--power-w", "1", "--epsilon", "-0.5"],
            "--epsilon",
        ),
        (
            vec!["--distance-m", "10", "--power-w", "1", "--auvs", "0"],
            "--auvs",
        ),
        (
            vec!["--distance-m", "10", "--power-w", "1", "--bogus"],
            "--bogus",
        ),
        (vec!["--power-w", "1"], "--distance-m"),
    ] {
        let mut all = vec!["link"];
        all.extend(args);
        let out = hmappo(&all);
        assert_eq!(out.status.code(), Some(2), "{all:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim().lines().count(), 1, "{all:?}: {err}");
        assert!(
            err.contains(flag) && !err.contains("panicked"),
            "{all:?}: {err}"
        );
        assert!(out.stdout.is_empty());
    }
}

#[test]
fn a_bad_config_names_its_field() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.toml");
    std::fs::write(&p, "[scenario.fleet]\np_min_w = 5.0\n").unwrap();
    let out = hmappo(&[
        "link",
        "--config",
        p.to_str().unwrap(),
        "--distance-m",
        "10",
        "--power-w",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(err.contains("scenario.fleet.p_min_w"), "{err}");
}
