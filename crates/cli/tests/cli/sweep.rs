//! `hmappo sweep` end to end: every point trained and evaluated, reruns skip finished points,
//! and sharded runs merged with `--collect` give the same `sweep.csv` as one unsharded sweep.

use crate::util::{SMOKE, hmappo as run, ok as hmappo};

fn sweep(out: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let base = [
        "sweep",
        "--config",
        SMOKE,
        "--epsilon",
        "0.02,0.1",
        "--episodes",
        "8",
        "--eval-episodes",
        "2",
        "--algos",
        "hmappo,maddpg",
        "--out",
        out.to_str().unwrap(),
    ];
    hmappo(&[&base[..], extra].concat())
}

#[test]
fn sweep_then_rerun_then_shards_and_collect() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole");
    sweep(&whole, &[]);
    let csv = std::fs::read_to_string(whole.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(lines[0].starts_with("scenario,epsilon,seed,algo,method,efficiency,efficiency_ci95"));
    // 2 ε × (hmappo with random, heuristic and oracle, maddpg).
    assert_eq!(lines.len(), 1 + 2 * 5, "{csv}");
    for start in [
        "smoke,0.02,1,hmappo,oracle,",
        "smoke,0.1,1,maddpg,maddpg,",
        "smoke,0.02,1,hmappo,hmappo,",
        "smoke,0.1,1,hmappo,heuristic,",
    ] {
        assert!(lines.iter().any(|l| l.starts_with(start)), "{start}: {csv}");
    }
    assert!(!whole.join("scenarios.md").exists());
    for ext in ["png", "svg"] {
        assert!(whole.join(format!("figures/sweep.{ext}")).exists());
    }
    // A rerun trains nothing.
    let again = sweep(&whole, &[]);
    let log = String::from_utf8_lossy(&again.stderr);
    assert_eq!(log.matches("finished earlier").count(), 4, "{log}");
    assert_eq!(
        std::fs::read_to_string(whole.join("sweep.csv")).unwrap(),
        csv
    );
    // Two shards, then collect.
    let sharded = dir.path().join("sharded");
    for shard in ["0/2", "1/2"] {
        sweep(&sharded, &["--shard", shard]);
    }
    assert!(!sharded.join("sweep.csv").exists());
    hmappo(&["sweep", "--collect", sharded.to_str().unwrap()]);
    assert_eq!(
        without_wall_time(&std::fs::read_to_string(sharded.join("sweep.csv")).unwrap()),
        without_wall_time(&csv)
    );
}

/// `sweep.csv` without its `train_s` column, the one that is not the same bits from run to run.
fn without_wall_time(csv: &str) -> String {
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let at = header.iter().position(|h| *h == "train_s").unwrap();
    csv.lines()
        .map(|l| {
            let mut cells: Vec<&str> = l.split(',').collect();
            cells.remove(at);
            cells.join(",") + "\n"
        })
        .collect()
}

/// Two scenarios in one sweep, each at its own ε: one row per scenario in `scenarios.md`, the
/// scenario comparison figure, and the points named by their configs.
#[test]
fn a_sweep_over_two_configs_compares_the_scenarios() {
    let dir = tempfile::tempdir().unwrap();
    let three = dir.path().join("three-auvs.toml");
    let text = format!(
        "extends = {SMOKE:?}\n[scenario.fleet]\nnum_auvs = 3\n[scenario.covert]\nepsilon = 0.1\n"
    );
    std::fs::write(&three, text).unwrap();
    let out = dir.path().join("both");
    let args = [
        "sweep",
        "--config",
        SMOKE,
        three.to_str().unwrap(),
        "--episodes",
        "8",
        "--eval-episodes",
        "2",
        "--out",
        out.to_str().unwrap(),
    ];
    let run = hmappo(&args);
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    assert!(
        csv.lines()
            .any(|l| l.starts_with("smoke,0.05,1,hmappo,oracle,")),
        "{csv}"
    );
    assert!(
        csv.lines()
            .any(|l| l.starts_with("three-auvs,0.1,1,hmappo,hmappo,")),
        "{csv}"
    );
    assert!(
        out.join("three-auvs-eps0.1-seed1-hmappo/point.json")
            .exists()
    );
    let table = std::fs::read_to_string(out.join("scenarios.md")).unwrap();
    assert!(
        table.contains("| smoke |") && table.contains("| three-auvs |"),
        "{table}"
    );
    assert_eq!(String::from_utf8_lossy(&run.stdout), table);
    for ext in ["png", "svg"] {
        assert!(out.join(format!("figures/scenarios.{ext}")).exists());
    }
}

#[test]
fn bad_sweep_flags_are_named() {
    for (args, needle) in [
        (
            vec!["sweep", "--config", SMOKE, "--epsilon", "0,0.1"],
            "--epsilon",
        ),
        (
            vec![
                "sweep",
                "--config",
                SMOKE,
                "--epsilon",
                "0.1",
                "--shard",
                "2/2",
            ],
            "--shard",
        ),
        (vec!["sweep", "--collect", "/nonexistent/dir"], "--collect"),
        (vec!["sweep", "--config", SMOKE, SMOKE], "also named smoke"),
    ] {
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// Several budgets make a budget axis: one point per budget, its folder named by it, the budget
/// and the run's own columns in `sweep.csv`, and the sample-efficiency figure.
#[test]
fn a_sweep_over_budgets_draws_the_sample_efficiency_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("budgets");
    let args = [
        "sweep",
        "--config",
        SMOKE,
        "--episodes",
        "4,8",
        "--eval-episodes",
        "2",
        "--baselines",
        "heuristic",
        "--out",
        out.to_str().unwrap(),
    ];
    hmappo(&args);
    for n in [4, 8] {
        assert!(
            out.join(format!("smoke-eps0.05-seed1-hmappo-ep{n}/point.json"))
                .exists()
        );
    }
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert!(
        lines[0].ends_with(",episodes,train_s,share_slope_per_kep,share_slope_per_kep_ci95"),
        "{csv}"
    );
    // The learner's rows carry the budget and a wall time; the heuristic's only the budget.
    let hmappo: Vec<&&str> = lines
        .iter()
        .filter(|l| l.starts_with("smoke,0.05,1,hmappo,hmappo,"))
        .collect();
    assert_eq!(hmappo.len(), 2, "{csv}");
    for (row, n) in hmappo.iter().zip(["4", "8"]) {
        let cells: Vec<&str> = row.split(',').collect();
        let at = cells.len() - 4;
        assert_eq!(cells[at], n, "{row}");
        assert!(cells[at + 1].parse::<f64>().unwrap() > 0.0, "{row}");
    }
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("smoke,0.05,1,hmappo,heuristic,") && l.ends_with(",4,,,")),
        "{csv}"
    );
    for ext in ["png", "svg"] {
        assert!(out.join(format!("figures/budget.{ext}")).exists());
    }
}
