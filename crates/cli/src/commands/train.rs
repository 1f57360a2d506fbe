//! `hmappo train`: trains H-MAPPO or MADDPG and writes the run folder.

use std::path::{Path, PathBuf};

use anyhow::Result;
use hrl::checkpoint;
use hrl::config::Algo;

use crate::args::TrainArgs;
use crate::run_lock::RunLock;
use crate::settings::{EPSILON, InputError, Settings, SettingsDoc};
use crate::training::train_in;

/// Runs `hmappo train`.
pub fn run(args: &TrainArgs) -> Result<()> {
    let settings = resolve_settings(args)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| default_out(&args.config, &settings));
    refuse_non_folder(&out)?;
    let _lock = RunLock::acquire(&out)?;
    prepare_out(&out, args)?;
    train_in(&out, &settings, args.resume).map(|_| ())
}

/// The config with the command line's overrides applied, validated.
fn resolve_settings(args: &TrainArgs) -> Result<Settings> {
    let mut s = SettingsDoc::load(Some(&args.config), &args.overrides)?
        .with_some("--epsilon", EPSILON, args.epsilon)?
        .settings()?;
    if let Some(seed) = args.seed {
        s.train.seed = seed;
    }
    if let Some(e) = args.episodes {
        s.train.episodes = e;
    }
    if let Some(algo) = args.algo {
        s.train.algo = algo;
    }
    if let Some(c) = args.checkpoint_every {
        s.train.checkpoint_every = c;
    }
    if let Some(t) = args.threads {
        s.train.threads = t as usize;
    }
    s.validate("command line")?;
    Ok(s)
}

/// `runs/<config name>-seed<N>` for H-MAPPO, `runs/<config name>-<algo>-seed<N>` otherwise.
fn default_out(config: &Path, settings: &Settings) -> PathBuf {
    let stem = config.file_stem().and_then(|s| s.to_str()).unwrap_or("run");
    let algo = match settings.train.algo {
        Algo::Hmappo => String::new(),
        other => format!("-{}", other.name()),
    };
    PathBuf::from("runs").join(format!("{stem}{algo}-seed{}", settings.train.seed))
}

/// Refuses an output path that exists and is not a folder.
fn refuse_non_folder(out: &Path) -> Result<()> {
    if out.exists() && !out.is_dir() {
        return Err(InputError(format!(
            "--out {}: exists and is not a folder",
            out.display()
        ))
        .into());
    }
    Ok(())
}

/// Refuses a run folder (locked by the caller) that cannot take this run, before any work
/// starts; with `--force`, clears the old run's checkpoints (the newest and the one before it).
fn prepare_out(out: &Path, args: &TrainArgs) -> Result<()> {
    let ckpt = out.join("checkpoint");
    let holds_run = out.join("metrics.csv").exists() || checkpoint::exists(&ckpt);
    if args.resume && !holds_run {
        return Err(InputError(format!(
            "--resume: {} holds no run to resume",
            out.display()
        ))
        .into());
    }
    if holds_run && !args.resume && !args.force {
        return Err(InputError(format!(
            "--out {}: already holds a run; pass --resume to continue it or --force to replace it",
            out.display()
        ))
        .into());
    }
    if args.force {
        checkpoint::remove(&ckpt)?;
    }
    Ok(())
}
