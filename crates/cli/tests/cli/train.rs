//! `hmappo train` and `hmappo eval` end to end on the smoke config, in a temporary folder.

use std::path::Path;
use std::process::Command;

use crate::util::{SMOKE, hmappo, ok, whole_and_resumed};

/// The lines of `run/file` without their last column (the wall time of metrics.csv and
/// evals.csv).
fn without_wall(run: &Path, file: &str) -> Vec<String> {
    let text = std::fs::read_to_string(run.join(file)).unwrap();
    text.lines()
        .map(|l| l.rsplit_once(',').unwrap().0.to_string())
        .collect()
}

/// metrics.csv without its last column (wall_s).
pub fn metrics_without_wall(run: &Path) -> Vec<String> {
    without_wall(run, "metrics.csv")
}

#[test]
fn smoke_train_then_eval() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let r = run.to_str().unwrap();
    ok(&["train", "--config", SMOKE, "--out", r]);
    for f in [
        "config.toml",
        "metrics.csv",
        "checkpoint/meta.json",
        "checkpoint/low_actor.bpk",
    ] {
        assert!(run.join(f).exists(), "{f} missing");
    }
    let rows = metrics_without_wall(&run);
    assert_eq!(rows.len(), 17, "a header and one row per episode");
    assert!(rows[0].starts_with("episode,high_reward,low_reward,efficiency,coverage"));
    // The resolved config parses back.
    let text = std::fs::read_to_string(run.join("config.toml")).unwrap();
    let _: toml::Table = toml::from_str(&text).unwrap();
    let ckpt = run.join("checkpoint");
    let out = ok(&[
        "eval",
        "--checkpoint",
        ckpt.to_str().unwrap(),
        "--episodes",
        "3",
        "--json",
    ]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(doc["episodes"], 3);
    // The run folder, as a user types it, names the same checkpoint.
    let by_run = ok(&[
        "eval",
        "--checkpoint",
        run.to_str().unwrap(),
        "--episodes",
        "3",
        "--json",
    ]);
    assert_eq!(by_run.stdout, out.stdout);
    for m in ["hmappo", "random", "heuristic", "oracle"] {
        for k in [
            "efficiency",
            "completion_ratio",
            "covertness",
            "task_efficiency",
        ] {
            assert!(doc["methods"][m][k]["mean"].is_number(), "{m}.{k}");
            assert!(doc["methods"][m][k]["ci95"].is_number(), "{m}.{k}");
        }
    }
    // One level swapped for the heuristic's: the learned flight with the heuristic's teams and
    // the learned teams with the heuristic's flight.
    let swapped = ok(&[
        "eval",
        "--checkpoint",
        run.to_str().unwrap(),
        "--episodes",
        "3",
        "--baselines",
        "heuristic,heuristic-teams,heuristic-flight",
        "--out",
        dir.path().join("swapped").to_str().unwrap(),
        "--json",
    ]);
    let swapped: serde_json::Value = serde_json::from_slice(&swapped.stdout).unwrap();
    for m in ["heuristic-teams", "heuristic-flight"] {
        assert!(
            swapped["methods"][m]["efficiency"]["mean"].is_number(),
            "{m}"
        );
    }
    assert_eq!(
        swapped["methods"]["hmappo"], doc["methods"]["hmappo"],
        "the learner itself is unchanged"
    );
    assert!(run.join("eval.json").exists());
    for f in ["radar", "trajectories", "convergence"] {
        for ext in ["png", "svg"] {
            let p = run.join("figures").join(format!("{f}.{ext}"));
            assert!(
                std::fs::metadata(&p).unwrap().len() > 1000,
                "{}",
                p.display()
            );
        }
    }
    // Same seed, same metrics (apart from wall_s), on one thread as on every core; a second
    // run needs --force.
    let again = hmappo(&["train", "--config", SMOKE, "--out", r]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    let run2 = dir.path().join("run2");
    let r2 = run2.to_str().unwrap();
    ok(&["train", "--config", SMOKE, "--out", r2, "--threads", "1"]);
    assert_eq!(metrics_without_wall(&run), metrics_without_wall(&run2));
}

/// metrics.csv's last column (wall_s), one value per episode.
fn wall_column(run: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(run.join("metrics.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.rsplit_once(',').unwrap().1.parse().unwrap())
        .collect()
}

/// `dir/run`: the smoke config's first eight episodes, a run to resume.
fn first_eight_episodes(dir: &Path) -> std::path::PathBuf {
    let run = dir.join("run");
    ok(&[
        "train",
        "--config",
        SMOKE,
        "--out",
        run.to_str().unwrap(),
        "--episodes",
        "8",
    ]);
    run
}

#[test]
fn a_resumed_run_counts_its_wall_time_on_from_the_kept_episodes() {
    let dir = tempfile::tempdir().unwrap();
    let run = first_eight_episodes(dir.path());
    let r = run.to_str().unwrap();
    // As if the first process had trained for 1000 s: the resumed rows count on from there.
    let metrics = run.join("metrics.csv");
    let text = std::fs::read_to_string(&metrics).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    for l in lines.iter_mut().skip(1) {
        *l = format!("{},1000.000", l.rsplit_once(',').unwrap().0);
    }
    std::fs::write(&metrics, lines.join("\n") + "\n").unwrap();
    ok(&["train", "--config", SMOKE, "--out", r, "--resume"]);
    let wall = wall_column(&run);
    assert_eq!(wall.len(), 16);
    assert!(wall[..8].iter().all(|&w| w == 1000.0), "{wall:?}");
    assert!(wall[8..].iter().all(|&w| w >= 1000.0), "{wall:?}");
}

#[test]
fn resume_equals_an_uninterrupted_run() {
    let dir = tempfile::tempdir().unwrap();
    let (whole, parts) = whole_and_resumed(dir.path());
    assert_eq!(metrics_without_wall(&whole), metrics_without_wall(&parts));
    // The evaluation curve too: the same rows (a header, episodes 8 and 16) but the wall time.
    let evals = without_wall(&whole, "evals.csv");
    assert_eq!(evals.len(), 3, "{evals:?}");
    assert_eq!(evals, without_wall(&parts, "evals.csv"));
    // The final networks act alike: evaluating both checkpoints gives the same document.
    let eval = |run: &Path| {
        let c = run.join("checkpoint");
        let out = ok(&[
            "eval",
            "--checkpoint",
            c.to_str().unwrap(),
            "--episodes",
            "2",
            "--baselines",
            "random",
            "--json",
        ]);
        String::from_utf8(out.stdout).unwrap()
    };
    assert!(
        eval(&whole) == eval(&parts),
        "the resumed run's final checkpoint differs"
    );
}

#[test]
fn a_bad_config_gives_a_named_error_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("bad.toml");
    let run = dir.path().join("run");
    for (text, field) in [
        ("[train]\nepisodes = 0\n", "train.episodes"),
        (
            "[scenario.covert]\nepsilon = nan\n",
            "scenario.covert.epsilon",
        ),
    ] {
        std::fs::write(&cfg, text).unwrap();
        let out = hmappo(&[
            "train",
            "--config",
            cfg.to_str().unwrap(),
            "--out",
            run.to_str().unwrap(),
        ]);
        assert_eq!(out.status.code(), Some(2));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(field), "{err}");
        assert!(!err.contains("panicked"));
        assert!(!run.exists());
    }
}

#[test]
fn ctrl_c_saves_a_checkpoint_and_exits_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let mut child = Command::new(env!("CARGO_BIN_EXE_hmappo"))
        .args([
            "train",
            "--config",
            SMOKE,
            "--out",
            run.to_str().unwrap(),
            "--episodes",
            "100000",
        ])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Wait until training is under way (the handler is installed before the first round).
    let metrics = run.join("metrics.csv");
    let rows = || {
        std::fs::read_to_string(&metrics)
            .map(|t| t.lines().count())
            .unwrap_or(0)
    };
    while rows() < 2 {
        assert!(child.try_wait().unwrap().is_none(), "training ended early");
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success()
    );
    let status = child.wait().unwrap();
    assert!(status.success(), "{status:?}");
    let meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("checkpoint/meta.json")).unwrap())
            .unwrap();
    let done = meta["episodes_done"].as_u64().unwrap() as usize;
    assert_eq!(rows(), done + 1, "one metrics row per checkpointed episode");
    let more = (done + 8).to_string();
    ok(&[
        "train",
        "--config",
        SMOKE,
        "--out",
        run.to_str().unwrap(),
        "--resume",
        "--episodes",
        &more,
    ]);
    assert_eq!(rows(), done + 9);
}

#[test]
fn maddpg_trains_and_evaluates_next_to_hmappo() {
    let dir = tempfile::tempdir().unwrap();
    let (h, m) = (dir.path().join("h"), dir.path().join("m"));
    let common = ["--config", SMOKE, "--episodes", "8"];
    ok(&[&["train", "--out", h.to_str().unwrap()], &common[..]].concat());
    let algo = ["--algo", "maddpg"];
    ok(&[
        &["train", "--out", m.to_str().unwrap()],
        &common[..],
        &algo[..],
    ]
    .concat());
    assert!(m.join("checkpoint/slice_replay.bin").exists());
    // Each learner fills the statistics it computes and leaves the other's columns empty.
    let ppo_only = ["entropy", "approx_kl", "clip_frac", "explained_var"];
    let maddpg_only = ["q_mean", "noise_std"];
    for (run, filled, empty) in [
        (&h, &ppo_only[..], &maddpg_only[..]),
        (&m, &maddpg_only[..], &ppo_only[..]),
    ] {
        let text = std::fs::read_to_string(run.join("metrics.csv")).unwrap();
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        let last: Vec<&str> = lines.last().unwrap().split(',').collect();
        let cell = |name: &str| last[header.iter().position(|h| *h == name).unwrap()];
        for name in filled {
            assert!(
                cell(name).parse::<f64>().is_ok_and(f64::is_finite),
                "{}: {name}",
                run.display()
            );
        }
        for name in empty {
            assert_eq!(cell(name), "", "{}: {name}", run.display());
        }
    }
    let meta = std::fs::read_to_string(m.join("checkpoint/meta.json")).unwrap();
    assert!(meta.contains("\"maddpg\""), "{meta}");
    let out = ok(&[
        "eval",
        "--checkpoint",
        h.join("checkpoint").to_str().unwrap(),
        "--checkpoint",
        m.join("checkpoint").to_str().unwrap(),
        "--episodes",
        "2",
        "--out",
        dir.path().join("cmp").to_str().unwrap(),
        "--json",
    ]);
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for name in ["hmappo", "maddpg", "random", "heuristic"] {
        assert!(
            doc["methods"][name]["efficiency"]["mean"].is_number(),
            "{name}"
        );
    }
    assert!(dir.path().join("cmp/figures/radar.png").exists());
}

/// A checkpoint's JSON files by name with their text, and its network files by name only
/// (network records embed parameter ids, which differ between processes, and so do the
/// checksums of them that `meta.json` records).
fn checkpoint_summary(dir: &Path) -> Vec<(String, String)> {
    let mut files: Vec<(String, String)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            let content = if name.ends_with(".json") {
                let mut v: serde_json::Value =
                    serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
                if let Some(obj) = v.as_object_mut() {
                    obj.remove("checksums");
                    obj.remove("meta_checksum");
                }
                v.to_string()
            } else {
                String::new()
            };
            (name, content)
        })
        .collect();
    files.sort();
    files
}

#[test]
fn a_run_killed_with_sigkill_resumes_to_the_uninterrupted_result() {
    let dir = tempfile::tempdir().unwrap();
    let (whole, killed) = (dir.path().join("whole"), dir.path().join("killed"));
    let budget = ["--episodes", "32", "--checkpoint-every", "8"];
    let args = |out: &Path| -> Vec<String> {
        ["train", "--config", SMOKE, "--out", out.to_str().unwrap()]
            .iter()
            .chain(&budget)
            .map(|s| s.to_string())
            .collect()
    };
    let a = args(&whole);
    ok(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let b = args(&killed);
    let mut child = Command::new(env!("CARGO_BIN_EXE_hmappo"))
        .args(&b)
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // Kill as soon as the first checkpoint is complete, mid-run.
    while !killed.join("checkpoint/meta.json").exists() {
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let mut resume = b.clone();
    resume.push("--resume".into());
    ok(&resume.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(metrics_without_wall(&whole), metrics_without_wall(&killed));
    let evals = without_wall(&whole, "evals.csv");
    assert_eq!(
        evals.len(),
        5,
        "a header and episodes 8, 16, 24, 32: {evals:?}"
    );
    assert_eq!(evals, without_wall(&killed, "evals.csv"));
    let (cw, ck) = (whole.join("checkpoint"), killed.join("checkpoint"));
    assert_eq!(checkpoint_summary(&cw), checkpoint_summary(&ck));
    // The final networks act identically: the same evaluation to the last bit.
    let eval = |c: &Path, out: &Path| {
        let args = [
            "eval",
            "--checkpoint",
            c.to_str().unwrap(),
            "--episodes",
            "2",
        ];
        let rest = [
            "--baselines",
            "random",
            "--json",
            "--out",
            out.to_str().unwrap(),
        ];
        ok(&[&args[..], &rest[..]].concat()).stdout
    };
    assert_eq!(
        eval(&cw, &dir.path().join("ew")),
        eval(&ck, &dir.path().join("ek"))
    );
}

#[test]
fn a_numerical_fault_stops_training_and_keeps_the_last_checkpoint() {
    let dir = tempfile::tempdir().unwrap();
    let run = first_eight_episodes(dir.path());
    let r = run.to_str().unwrap();
    // Poison the low level's value normalizer: its mean becomes infinite, every value NaN.
    let norms = run.join("checkpoint/value_norms.json");
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&norms).unwrap()).unwrap();
    doc["low"]["mean"] = 1e300.into();
    doc["low"]["debias"] = 1e-300.into();
    std::fs::write(&norms, doc.to_string()).unwrap();
    // A changed file no longer matches its checksum and would be refused before training; drop
    // the checksums, so that the poisoned checkpoint loads as one written before them.
    let meta_path = run.join("checkpoint/meta.json");
    let mut meta: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&meta_path).unwrap()).unwrap();
    let obj = meta.as_object_mut().unwrap();
    obj.remove("checksums");
    obj.remove("meta_checksum");
    std::fs::write(&meta_path, serde_json::to_string_pretty(&meta).unwrap()).unwrap();
    let before = std::fs::read_to_string(&norms).unwrap();
    let out = hmappo(&[
        "train",
        "--config",
        SMOKE,
        "--out",
        r,
        "--episodes",
        "16",
        "--resume",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("non-finite") && err.contains("low level") && err.contains("episode 8"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    // The checkpoint is the last good one (episode 8), untouched; metrics end there too.
    let meta = std::fs::read_to_string(run.join("checkpoint/meta.json")).unwrap();
    assert!(meta.contains("\"episodes_done\": 8"), "{meta}");
    assert_eq!(std::fs::read_to_string(&norms).unwrap(), before);
    assert_eq!(metrics_without_wall(&run).len(), 9);
}

#[test]
fn an_output_path_that_cannot_take_a_run_is_refused_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "not a folder").unwrap();
    for out in [file.clone(), file.join("below-a-file")] {
        let o = hmappo(&["train", "--config", SMOKE, "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{}", out.display());
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("--out"), "{err}");
    }
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a folder");
}

#[test]
fn a_second_writer_on_a_locked_run_folder_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let out = run.to_str().unwrap();
    ok(&["train", "--config", SMOKE, "--out", out, "--episodes", "8"]);
    let before = std::fs::read_to_string(run.join("metrics.csv")).unwrap();
    // This process plays the running job: it holds the folder's lock.
    let held = ::hmappo::run_lock::RunLock::acquire(&run).unwrap();
    for extra in [&["--resume"][..], &["--force"][..], &[][..]] {
        let mut args = vec!["train", "--config", SMOKE, "--out", out];
        args.extend_from_slice(extra);
        let o = hmappo(&args);
        assert_eq!(o.status.code(), Some(2), "{extra:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(out), "{err}");
        assert!(
            err.contains(&format!("pid {}", std::process::id())),
            "{err}"
        );
    }
    assert_eq!(
        std::fs::read_to_string(run.join("metrics.csv")).unwrap(),
        before
    );
    assert!(run.join("checkpoint").exists(), "--force removed nothing");
    drop(held);
    ok(&["train", "--config", SMOKE, "--out", out, "--resume"]);
}
