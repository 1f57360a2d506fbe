//! `hmappo tradeoff` end to end: the JSON document, the files, and refused input.

use crate::util::hmappo_at_root as hmappo;

#[test]
fn tradeoff_writes_its_document_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let run = hmappo(&[
        "tradeoff",
        "--config",
        "configs/smoke.toml",
        "--epsilon",
        "0.02,0.1",
        "--episodes",
        "2",
        "--seed",
        "7",
        "--out",
        out,
        "--json",
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = String::from_utf8(run.stdout).unwrap();
    assert_eq!(text.trim().lines().count(), 1, "one JSON document: {text}");
    let doc: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(doc["episodes"], 2);
    assert_eq!(doc["seed"], 7);
    let points = doc["points"].as_array().unwrap();
    let policies = [
        "team-1",
        "team-2",
        "team-3",
        "team-4",
        "team-5",
        "heuristic",
        "oracle",
    ];
    assert_eq!(points.len(), 2 * policies.len());
    for (i, p) in points.iter().enumerate() {
        assert_eq!(p["epsilon"], [0.02, 0.1][i / policies.len()]);
        assert_eq!(p["policy"], policies[i % policies.len()]);
        for key in [
            "efficiency",
            "covertness",
            "completion_ratio",
            "task_time_s",
            "selected_mean",
        ] {
            assert!(
                p[key]["mean"].is_f64() && p[key]["ci95"].is_f64(),
                "{key} in {p}"
            );
        }
        let share = &p["not_everyone_share"];
        assert_eq!(share.is_f64(), p["policy"] == "oracle", "{p}");
    }
    // team-k sends at most k AUVs.
    for p in points.iter().take(5) {
        let k: f64 = p["policy"].as_str().unwrap()[5..].parse().unwrap();
        assert!(p["selected_mean"]["mean"].as_f64().unwrap() <= k);
    }
    let saved: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("tradeoff.json")).unwrap())
            .unwrap();
    assert_eq!(saved, doc);
    for ext in ["png", "svg"] {
        assert!(
            dir.path()
                .join("figures")
                .join(format!("tradeoff.{ext}"))
                .is_file()
        );
    }
}

#[test]
fn tradeoff_refuses_bad_input_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let base = ["tradeoff", "--config", "configs/smoke.toml", "--out", out];
    let run = hmappo(&[&base[..], &["--epsilon", "0.02,1.5"]].concat());
    assert_eq!(run.status.code(), Some(2));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("--epsilon 1.5") && err.contains("scenario.covert.epsilon: must be in (0, 1)"),
        "{err}"
    );
    assert!(
        std::fs::read_dir(out).unwrap().next().is_none(),
        "refused before any work"
    );
    let run = hmappo(&["tradeoff", "--config", "no/such.toml", "--epsilon", "0.1"]);
    assert_eq!(run.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&run.stderr).contains("no/such.toml"));
    let run = hmappo(&[&base[..], &["--epsilon", "0.1", "--episodes", "0"]].concat());
    assert_eq!(run.status.code(), Some(2));
}
