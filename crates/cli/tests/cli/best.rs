//! `train.keep_best`: a run keeps the checkpoint of its best evaluation in `best/`, its folder's
//! policy is that one, a resumed run keeps the same, and a fresh run in the folder drops it.

use std::path::Path;

use crate::util::{SMOKE, hmappo, ok};

/// The arguments of `hmappo train` of the smoke config for 32 episodes in `run` with its best
/// policy kept (four evaluations, one per round of 8), `extra` appended.
fn keeping_best<'a>(run: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec![
        "train",
        "--config",
        SMOKE,
        "--out",
        run.to_str().unwrap(),
        "--set",
        "train.keep_best=true",
        "--set",
        "train.eval_episodes=4",
        "--set",
        "train.episodes=32",
    ];
    args.extend_from_slice(extra);
    args
}

/// [`keeping_best`]'s run, which must succeed.
fn train_keeping_best(run: &Path, extra: &[&str]) {
    ok(&keeping_best(run, extra));
}

/// The episode of the first evaluation of highest η in `run/evals.csv` among those whose
/// covert share reaches the default floor, 0.99.
fn best_row_episode(run: &Path) -> u64 {
    let text = std::fs::read_to_string(run.join("evals.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let covert = header.iter().position(|c| *c == "covertness").unwrap();
    let mut best = (f64::NEG_INFINITY, 0);
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let eta: f64 = cells[1].parse().unwrap();
        let share: f64 = cells[covert].parse().unwrap();
        if share >= 0.99 && eta > best.0 {
            best = (eta, cells[0].parse().unwrap());
        }
    }
    best.1
}

/// The episode count in a checkpoint's meta.json.
fn checkpoint_episode(ckpt: &Path) -> u64 {
    let text = std::fs::read_to_string(ckpt.join("meta.json")).unwrap();
    let meta: serde_json::Value = serde_json::from_str(&text).unwrap();
    meta["episodes_done"].as_u64().unwrap()
}

/// `hmappo eval --checkpoint DIR` on two episodes: the JSON document and stderr.
fn eval(dir: &Path) -> (String, String) {
    let out = ok(&[
        "eval",
        "--checkpoint",
        dir.to_str().unwrap(),
        "--episodes",
        "2",
        "--baselines",
        "heuristic",
        "--json",
    ]);
    (
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn a_run_keeps_its_best_evaluation_and_its_folder_evaluates_it() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    train_keeping_best(&run, &[]);
    let best = run.join("best");
    assert_eq!(checkpoint_episode(&best), best_row_episode(&run));
    assert_eq!(checkpoint_episode(&run.join("checkpoint")), 32);
    // The run folder names its best policy, and says so; checkpoint/ stays the last.
    let (by_run, note) = eval(&run);
    assert_eq!(by_run, eval(&best).0);
    assert!(note.contains("best policy"), "{note}");
    // A resumed run weighs its new evaluations against those before the stop: its best is
    // still the highest row of the whole curve.
    let parts = dir.path().join("parts");
    train_keeping_best(&parts, &["--episodes", "16"]);
    train_keeping_best(&parts, &["--resume"]);
    assert_eq!(
        checkpoint_episode(&parts.join("best")),
        best_row_episode(&parts)
    );
    // A fresh run in the folder, without the setting, drops the old best policy.
    let r = run.to_str().unwrap();
    ok(&["train", "--config", SMOKE, "--out", r, "--force"]);
    assert!(!best.exists(), "a stale best/ outlived --force");
}

#[test]
fn keeping_the_best_without_evaluations_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let o = hmappo(&keeping_best(&run, &["--set", "train.eval_every=0"]));
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("keep_best") && err.contains("eval_every"),
        "{err}"
    );
    assert!(!run.join("metrics.csv").exists());
}
