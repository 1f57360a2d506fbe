//! `--set KEY=VALUE` and `--overlay FILE` from the command line: the value reaches the run's
//! `config.toml`, and a wrong key, value or file exits 2 naming it, before anything is written.

use std::path::Path;

use crate::util::{SMOKE, hmappo, ok};

/// Trains the smoke config with `extra` arguments into `dir/run` and returns the run's
/// recorded `config.toml`.
fn trained_config(dir: &Path, extra: &[&str]) -> toml::Table {
    let out = dir.join("run");
    let mut args = vec!["train", "--config", SMOKE];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    ok(&args);
    std::fs::read_to_string(out.join("config.toml"))
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn a_set_field_is_recorded_in_the_runs_config() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = trained_config(
        dir.path(),
        &[
            "--set",
            "scenario.covert.epsilon=0.02",
            "--set",
            "train.episodes=8",
        ],
    );
    assert_eq!(cfg["scenario"]["covert"]["epsilon"].as_float(), Some(0.02));
    assert_eq!(cfg["train"]["episodes"].as_integer(), Some(8));
    // The file's own values stay where no override names them.
    assert_eq!(cfg["train"]["num_envs"].as_integer(), Some(8));
}

/// An overlay applies the fields its file sets itself (the scratch formulation's) over another
/// config, and not those of the file it extends; `--set` comes after it.
#[test]
fn an_overlay_applies_its_own_fields_then_the_sets() {
    let dir = tempfile::tempdir().unwrap();
    let scratch = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../configs/paper-scratch.toml"
    );
    let cfg = trained_config(
        dir.path(),
        &[
            "--overlay",
            scratch,
            "--set",
            "train.low.entropy_coef=0.002",
            "--set",
            "train.episodes=8",
        ],
    );
    assert_eq!(cfg["train"]["low_prior"].as_str(), Some("none"));
    assert_eq!(
        cfg["train"]["high_selector"].as_str(),
        Some("per_auv_ranked")
    );
    assert_eq!(cfg["train"]["low"]["entropy_coef"].as_float(), Some(0.002));
    // The overlay's own budget (8000), then the --set after it.
    assert_eq!(cfg["train"]["episodes"].as_integer(), Some(8));
    // The smoke config's environments stay: paper-scratch.toml's own file does not set them,
    // and the paper config it extends is not applied.
    assert_eq!(cfg["train"]["num_envs"].as_integer(), Some(8));
    let out = dir.path().join("run"); // the run trained above: a bad overlay must leave it alone
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[train]\nno_such_field = 1\n").unwrap();
    for (file, needle) in [
        ("/no/such/recipe.toml", "--overlay /no/such/recipe.toml"),
        (bad.to_str().unwrap(), "no_such_field"),
    ] {
        let res = hmappo(&[
            "train",
            "--config",
            SMOKE,
            "--overlay",
            file,
            "--out",
            out.to_str().unwrap(),
            "--force",
        ]);
        assert_eq!(res.status.code(), Some(2), "{file}");
        let err = String::from_utf8_lossy(&res.stderr);
        assert!(err.contains(needle), "{file}: {err}");
    }
}

#[test]
fn a_wrong_key_or_value_exits_2_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    for (set, key) in [
        ("scenario.covert.epsilonn=1", "scenario.covert.epsilonn"),
        ("train.num_envs=-1", "train.num_envs"),
        ("scenario.fleet.num_auvs=0", "scenario.fleet.num_auvs"),
        (
            "scenario.episode.slots_per_episode=0",
            "scenario.episode.slots_per_episode",
        ),
        (
            "scenario.fleet.energy_unit_j=0.001",
            "scenario.fleet.initial_energy_max_units",
        ),
        ("bogus.field=1", "bogus.field"),
        ("train.low_prior", "train.low_prior"),
        ("train.power_std=\"loud\"", "train.power_std"),
        ("train.low_tanh=true", "train.low_tanh"),
    ] {
        let out = dir.path().join("run");
        let res = hmappo(&[
            "train",
            "--config",
            SMOKE,
            "--set",
            set,
            "--out",
            out.to_str().unwrap(),
        ]);
        let stderr = String::from_utf8_lossy(&res.stderr);
        assert_eq!(res.status.code(), Some(2), "{set}: {stderr}");
        assert!(stderr.contains(key), "{set}: {stderr}");
        assert!(!out.join("config.toml").exists(), "{set} wrote a run");
    }
}

#[test]
fn tradeoff_and_eval_take_set_too() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t");
    let res = ok(&[
        "tradeoff",
        "--config",
        SMOKE,
        "--epsilon",
        "0.05",
        "--episodes",
        "1",
        "--set",
        "scenario.fleet.num_auvs=3",
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    let doc: serde_json::Value = serde_json::from_slice(&res.stdout).unwrap();
    let teams: Vec<&str> = doc["points"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|p| p["policy"].as_str())
        .filter(|p| p.starts_with("team-"))
        .collect();
    assert_eq!(teams, ["team-1", "team-2", "team-3"], "{doc}");
    // eval applies --set to the run's own config.toml.
    let run = dir.path().join("run");
    ok(&[
        "train",
        "--config",
        SMOKE,
        "--episodes",
        "8",
        "--out",
        run.to_str().unwrap(),
    ]);
    let eval = |set: &str| {
        hmappo(&[
            "eval",
            "--checkpoint",
            run.to_str().unwrap(),
            "--episodes",
            "1",
            "--baselines",
            "heuristic",
            "--json",
            "--set",
            set,
            "--out",
            dir.path().join("e").to_str().unwrap(),
        ])
    };
    let res = eval("scenario.covert.epsilon=0.02");
    assert!(
        res.status.success(),
        "{}",
        String::from_utf8_lossy(&res.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&res.stdout).unwrap();
    assert_eq!(doc["epsilon"].as_f64(), Some(0.02), "{doc}");
    let res = eval("scenario.covert.nope=1");
    assert_eq!(res.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&res.stderr).contains("scenario.covert.nope"));
}
