//! `hmappo bench --json` prints one object with the documented keys (values are not asserted:
//! timing belongs in benchmarks, not in tests).

use crate::util::ok;

#[test]
fn bench_json_has_the_documented_keys() {
    let out = ok(&["bench", "--json", "--repetitions", "1", "--threads", "2"]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in [
        "env_agent_slices_per_s",
        "env_agent_slices_per_s_all_cores",
        "policy_step_us",
        "ppo_update_us",
    ] {
        assert!(doc[key].as_f64().is_some_and(|x| x > 0.0), "{key}: {doc}");
    }
    assert_eq!(doc["backend"], "flex");
    assert_eq!(doc["threads"], 2);
    assert!(doc["checkpoint_save_ms_maddpg"].is_null(), "{doc}");
}

#[test]
fn bench_checkpoint_times_both_learners_writes_and_their_checksums() {
    let out = ok(&["bench", "--json", "--repetitions", "1", "--checkpoint"]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for algo in ["hmappo", "maddpg"] {
        let save = doc[format!("checkpoint_save_ms_{algo}")].as_f64();
        let sums = doc[format!("checkpoint_checksums_ms_{algo}")].as_f64();
        assert!(
            save.zip(sums).is_some_and(|(a, b)| a > 0.0 && b > 0.0),
            "{algo}: {doc}"
        );
    }
}
