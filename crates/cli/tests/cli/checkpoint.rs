//! Corrupt checkpoints from the command line: `eval` refuses one with exit 2 naming the file,
//! or a folder that is no run, and `--resume` takes the previous checkpoint when the newest is
//! corrupt.

use std::path::Path;

use crate::train::metrics_without_wall;
use crate::util::{SMOKE, hmappo, ok, whole_and_resumed};

/// Flips the 64 bytes in the middle of `path` (the weights, not the header).
fn flip_64_middle_bytes(path: &Path) {
    let mut bytes = std::fs::read(path).unwrap();
    let mid = bytes.len() / 2;
    for b in &mut bytes[mid - 32..mid + 32] {
        *b ^= 0xff;
    }
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn eval_of_a_checkpoint_with_flipped_weights_exits_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    ok(&["train", "--config", SMOKE, "--out", run.to_str().unwrap()]);
    // The run's checkpoint replaced the one before it, which stays as checkpoint.old: corrupt
    // both, so that nothing verified is left to fall back to.
    flip_64_middle_bytes(&run.join("checkpoint/low_actor.bpk"));
    flip_64_middle_bytes(&run.join("checkpoint.old/low_actor.bpk"));
    let out = hmappo(&[
        "eval",
        "--checkpoint",
        run.to_str().unwrap(),
        "--baselines",
        "heuristic",
        "--episodes",
        "5",
        "--out",
        dir.path().join("e").to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("low_actor.bpk") && stderr.contains("checksum"),
        "{stderr}"
    );
    assert!(!dir.path().join("e/eval.json").exists());
}

// A missing folder, and one that holds no run, are refused by name before anything is read.
#[test]
fn eval_of_a_folder_that_is_no_run_exits_2_saying_so() {
    let dir = tempfile::tempdir().unwrap();
    let missing = dir.path().join("missing");
    let empty = dir.path().join("empty");
    std::fs::create_dir(&empty).unwrap();
    for (folder, why) in [(&missing, "no such folder"), (&empty, "config.toml")] {
        let out = hmappo(&[
            "eval",
            "--checkpoint",
            folder.to_str().unwrap(),
            "--episodes",
            "2",
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
        let named = format!("--checkpoint {}", folder.display());
        assert!(stderr.contains(&named) && stderr.contains(why), "{stderr}");
    }
}

#[test]
fn resume_from_a_corrupt_newest_checkpoint_takes_the_old_one_and_ends_as_a_whole_run() {
    let dir = tempfile::tempdir().unwrap();
    // Checkpoints at episodes 8 and 16; corrupt the one at 16.
    let (whole, parts) = whole_and_resumed(dir.path());
    let p = parts.to_str().unwrap();
    flip_64_middle_bytes(&parts.join("checkpoint/high_actor.adam.bpk"));
    let out = ok(&["train", "--config", SMOKE, "--out", p, "--resume"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("high_actor.adam.bpk") && stderr.contains("checkpoint.old"),
        "{stderr}"
    );
    assert!(stderr.contains("trained episodes 8..16"), "{stderr}");
    assert_eq!(metrics_without_wall(&whole), metrics_without_wall(&parts));
}
