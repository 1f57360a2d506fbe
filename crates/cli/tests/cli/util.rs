//! What the end-to-end tests share: the smoke config and ways to run the binary.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The smoke config (the paper's scenario, a 16-episode budget).
pub const SMOKE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/smoke.toml");

/// The repository's root.
const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

/// Runs `hmappo` with `args` (in the crate's folder, where cargo starts tests).
pub fn hmappo(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hmappo"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Runs `hmappo` with `args` from the repository's root (for relative paths such as
/// `configs/paper.toml`).
pub fn hmappo_at_root(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hmappo"))
        .args(args)
        .current_dir(ROOT)
        .output()
        .expect("the binary runs")
}

/// The smoke config trained in `dir` twice: `dir/whole` in one run, and `dir/parts` for 8
/// episodes, then resumed to the end. Returns both run folders.
pub fn whole_and_resumed(dir: &Path) -> (PathBuf, PathBuf) {
    let whole = dir.join("whole");
    ok(&["train", "--config", SMOKE, "--out", whole.to_str().unwrap()]);
    let parts = dir.join("parts");
    let p = parts.to_str().unwrap();
    ok(&["train", "--config", SMOKE, "--out", p, "--episodes", "8"]);
    ok(&["train", "--config", SMOKE, "--out", p, "--resume"]);
    (whole, parts)
}

/// Runs `hmappo` with `args` and insists that it succeeds.
pub fn ok(args: &[&str]) -> Output {
    let out = hmappo(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}
