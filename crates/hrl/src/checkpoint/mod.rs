//! Checkpoints: a learner's networks, optimizer states and whatever else it needs to continue
//! exactly (value normalizers, replay buffers), and the metadata that ties them to a run, in one
//! folder written atomically.
//!
//! Layout of `DIR/`: `meta.json`, then per learner ([`hmappo`], [`maddpg`]) a burnpack module
//! record per network (`NAME.bpk`) and its Adam state (`NAME.adam.bpk`). `meta.json` is written
//! last and records the BLAKE3 hash of every other file and of its own content ([`checksum`]).
//!
//! A save writes a sibling `DIR.tmp`, syncs it, replaces `DIR.old` by the current `DIR` and
//! renames `DIR.tmp` to `DIR`: the newest checkpoint is `DIR`, the one before it `DIR.old`. A
//! process killed at any moment leaves `DIR` or `DIR.old` complete. A load verifies every file of
//! `DIR` against its checksums before reading any; when `DIR` is missing or fails, it takes
//! `DIR.old` if that verifies (and says so in [`Opened::warnings`]), and otherwise fails naming
//! the first file of `DIR` that does not match. Nothing is trained or evaluated from bytes that
//! were not verified, except those of a checkpoint written before checksums existed, which load
//! with a warning.

use crate::stable_hash::fnv1a;
use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::optim::ModuleOptimizer;
use burn::store::ModuleRecord;
use serde::{Deserialize, Serialize};
use uwsim::{LOW_OBS_DIM, Scenario, high_obs_dim};

use crate::action::ACTION_DIM;
use crate::config::{Algo, TrainConfig};
use crate::error::{HrlError, Result};
use crate::hmappo::Hmappo;
use crate::maddpg::Maddpg;

pub mod checksum;
pub mod hmappo;
pub mod maddpg;
pub mod workload;

use checksum::META_FILE;

/// Version of the folder layout; bumped on incompatible changes.
pub const FORMAT_VERSION: u32 = 2;

/// What a checkpoint says about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Meta {
    /// Layout version.
    pub format_version: u32,
    /// The learner: `hmappo` or `maddpg`.
    pub algo: String,
    /// Episodes finished when it was written.
    pub episodes_done: usize,
    /// The run's seed.
    pub seed: u64,
    /// Hash of everything that shapes the run's results (see [`config_hash`]).
    pub config_hash: String,
    /// N.
    pub num_auvs: usize,
    /// Low-level observation width.
    pub low_obs_dim: usize,
    /// High-level observation width.
    pub high_obs_dim: usize,
    /// Low-level action width.
    pub action_dim: usize,
    /// Actor hidden widths.
    pub actor_hidden: Vec<usize>,
    /// Critic hidden widths.
    pub critic_hidden: Vec<usize>,
    /// The covertness multiplier λ when it was written (`train.covert_dual_lr` > 0; absent
    /// otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub covert_multiplier: Option<f64>,
    /// BLAKE3 hash of every other file of the checkpoint, by file name (hex); absent in
    /// checkpoints written before checksums existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub checksums: Option<BTreeMap<String, String>>,
    /// BLAKE3 hash of this metadata's own content ([`checksum::meta_digest`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub meta_checksum: Option<String>,
}

/// A checkpoint folder as a load found it: its metadata, the folder actually read (`DIR` or
/// `DIR.old`), and what the caller should tell the user (a fallback, missing checksums).
#[derive(Debug, Clone)]
pub struct Opened {
    /// The checkpoint's metadata.
    pub meta: Meta,
    /// The folder the files were read from.
    pub dir: PathBuf,
    /// One line each, for stderr.
    pub warnings: Vec<String>,
}

/// Hash of the scenario and every training setting that changes results (all but `episodes`,
/// `checkpoint_every` and `threads`), as 16 hex digits.
pub fn config_hash(scenario: &Scenario, cfg: &TrainConfig) -> String {
    let mut c = cfg.clone();
    c.episodes = 0;
    c.checkpoint_every = 1;
    c.threads = 0;
    let text = serde_json::to_string(&(scenario, &c)).unwrap_or_default();
    format!("{:016x}", fnv1a(text.as_bytes()))
}

/// The metadata a checkpoint of this run would carry.
pub fn meta_for(scenario: &Scenario, cfg: &TrainConfig, episodes_done: usize) -> Meta {
    let n = scenario.fleet.num_auvs;
    Meta {
        format_version: FORMAT_VERSION,
        algo: cfg.algo.name().into(),
        episodes_done,
        seed: cfg.seed,
        config_hash: config_hash(scenario, cfg),
        num_auvs: n,
        low_obs_dim: LOW_OBS_DIM,
        high_obs_dim: high_obs_dim(n),
        action_dim: ACTION_DIM,
        actor_hidden: cfg.actor_hidden.clone(),
        critic_hidden: cfg.learner_critic_hidden().to_vec(),
        covert_multiplier: None,
        checksums: None,
        meta_checksum: None,
    }
}

fn err(path: &Path, reason: impl Into<String>) -> HrlError {
    HrlError::Checkpoint {
        path: path.display().to_string(),
        reason: reason.into(),
    }
}

fn sibling(dir: &Path, suffix: &str) -> PathBuf {
    let mut name = dir
        .file_name()
        .map(|n| n.to_os_string())
        .unwrap_or_else(|| "checkpoint".into());
    name.push(suffix);
    dir.with_file_name(name)
}

/// Writes a checkpoint with `meta` to `dir` atomically (see the module documentation); `write`
/// fills the temporary folder with the learner's files (recording the checksums of those it
/// hashed as it wrote them), and `meta.json`, with every file's checksum, is written after them.
fn save_with(
    dir: &Path,
    meta: &Meta,
    write: impl FnOnce(&Path, &mut checksum::Checksums) -> Result<()>,
) -> Result<()> {
    let tmp = sibling(dir, ".tmp");
    let old = sibling(dir, ".old");
    if tmp.exists() {
        fs::remove_dir_all(&tmp).map_err(|e| err(&tmp, format!("cannot clear: {e}")))?;
    }
    fs::create_dir_all(&tmp).map_err(|e| err(&tmp, format!("cannot create: {e}")))?;
    let mut known = checksum::Checksums::new();
    write(&tmp, &mut known)?;
    let mut meta = meta.clone();
    meta.checksums = Some(checksum::digest_files(&tmp, &known)?);
    meta.meta_checksum = Some(checksum::meta_digest(&meta));
    write_json(&tmp, META_FILE, &meta)?;
    sync_dir(&tmp)?;
    if dir.exists() {
        if old.exists() {
            fs::remove_dir_all(&old).map_err(|e| err(&old, format!("cannot clear: {e}")))?;
        }
        fs::rename(dir, &old).map_err(|e| err(dir, format!("cannot move aside: {e}")))?;
    }
    fs::rename(&tmp, dir).map_err(|e| err(dir, format!("cannot rename into place: {e}")))?;
    if let Some(parent) = dir.parent() {
        let _ = fs::File::open(parent).and_then(|f| f.sync_all());
    }
    Ok(())
}

/// Whether a checkpoint is in `dir` or its `.old` twin (complete or not: a load tells).
pub fn exists(dir: &Path) -> bool {
    dir.exists() || sibling(dir, ".old").exists()
}

/// Removes the checkpoint in `dir` with its `.old` and `.tmp` twins, to start a run afresh.
pub fn remove(dir: &Path) -> Result<()> {
    for d in [
        dir.to_path_buf(),
        sibling(dir, ".old"),
        sibling(dir, ".tmp"),
    ] {
        if d.exists() {
            fs::remove_dir_all(&d).map_err(|e| err(&d, format!("cannot remove: {e}")))?;
        }
    }
    Ok(())
}

/// Writes `value` as pretty JSON to `dir/name`.
fn write_json(dir: &Path, name: &str, value: &impl Serialize) -> Result<()> {
    let p = dir.join(name);
    let text = serde_json::to_string_pretty(value).map_err(|e| err(&p, e.to_string()))?;
    fs::write(&p, text).map_err(|e| err(&p, format!("cannot write: {e}")))
}

/// Reads `dir/name` as JSON.
fn read_json<T: serde::de::DeserializeOwned>(dir: &Path, name: &str) -> Result<T> {
    let p = dir.join(name);
    let text = fs::read_to_string(&p).map_err(|e| err(&p, format!("cannot read: {e}")))?;
    serde_json::from_str(&text).map_err(|e| err(&p, format!("corrupted: {e}")))
}

/// Writes `module` to `dir/NAME.bpk` and, when given, its optimizer to `dir/NAME.adam.bpk`.
fn save_module<M: Module>(
    dir: &Path,
    name: &str,
    module: M,
    opt: Option<&ModuleOptimizer>,
) -> Result<()> {
    let p = dir.join(format!("{name}.bpk"));
    module
        .into_record()
        .save(&p)
        .map_err(|e| err(&p, format!("cannot write: {e}")))?;
    let Some(opt) = opt else {
        return Ok(());
    };
    let p = dir.join(format!("{name}.adam.bpk"));
    opt.save(&p)
        .map_err(|e| err(&p, format!("cannot write: {e}")))
}

fn sync_dir(dir: &Path) -> Result<()> {
    let entries = fs::read_dir(dir).map_err(|e| err(dir, format!("cannot list: {e}")))?;
    for entry in entries.flatten() {
        fs::File::open(entry.path())
            .and_then(|f| f.sync_all())
            .map_err(|e| err(&entry.path(), format!("cannot sync: {e}")))?;
    }
    fs::File::open(dir)
        .and_then(|f| f.sync_all())
        .map_err(|e| err(dir, format!("cannot sync: {e}")))
}

/// Opens the checkpoint in `dir`: its metadata, with every file verified against its checksums,
/// or, when `dir` is missing or fails, its `.old` twin if that verifies (see the module
/// documentation). On failure the error names the first file of `dir` that does not match.
pub fn open(dir: &Path) -> Result<Opened> {
    let old = sibling(dir, ".old");
    if !dir.join(META_FILE).exists() {
        if old.join(META_FILE).exists() {
            return open_one(&old);
        }
        return Err(err(dir, "no checkpoint here (meta.json missing)"));
    }
    let newest = open_one(dir);
    let Err(why) = newest else {
        return newest;
    };
    if !old.join(META_FILE).exists() {
        return Err(why);
    }
    let Ok(mut opened) = open_one(&old) else {
        return Err(why);
    };
    opened.warnings.insert(
        0,
        format!(
            "warning: {why}; using the previous checkpoint {} (episode {}) instead",
            old.display(),
            opened.meta.episodes_done
        ),
    );
    Ok(opened)
}

/// Reads and verifies the checkpoint in exactly the folder `dir`.
fn open_one(dir: &Path) -> Result<Opened> {
    let p = dir.join(META_FILE);
    let text = fs::read_to_string(&p).map_err(|e| err(&p, format!("cannot read: {e}")))?;
    let meta: Meta = serde_json::from_str(&text)
        .map_err(|e| err(&p, format!("not a checkpoint's metadata (corrupt?): {e}")))?;
    if meta.format_version != FORMAT_VERSION {
        return Err(err(
            &p,
            format!(
                "format version {} is not {FORMAT_VERSION}",
                meta.format_version
            ),
        ));
    }
    let warnings = checksum::verify(dir, &meta)?.into_iter().collect();
    Ok(Opened {
        meta,
        dir: dir.to_path_buf(),
        warnings,
    })
}

/// Opens the checkpoint in `dir` ([`open`]) and checks that it fits `scenario` and `cfg` (the
/// learner and every shape).
fn open_checked(dir: &Path, scenario: &Scenario, cfg: &TrainConfig) -> Result<Opened> {
    let opened = open(dir)?;
    let (meta, dir) = (&opened.meta, &opened.dir);
    let want = meta_for(scenario, cfg, meta.episodes_done);
    let fits = [
        ("algo", meta.algo == want.algo),
        ("num_auvs", meta.num_auvs == want.num_auvs),
        ("low_obs_dim", meta.low_obs_dim == want.low_obs_dim),
        ("high_obs_dim", meta.high_obs_dim == want.high_obs_dim),
        ("action_dim", meta.action_dim == want.action_dim),
        ("actor_hidden", meta.actor_hidden == want.actor_hidden),
        ("critic_hidden", meta.critic_hidden == want.critic_hidden),
    ];
    if let Some((field, _)) = fits.iter().find(|(_, ok)| !ok) {
        return Err(err(
            dir,
            format!(
                "trained for another learner, scenario or network: {field} differs (checkpoint {meta:?}, config {want:?})"
            ),
        ));
    }
    Ok(opened)
}

/// A trained learner, of either kind.
#[derive(Clone)]
pub enum Agent {
    /// H-MAPPO's two levels.
    Hmappo(Box<Hmappo>),
    /// MADDPG's two decision levels.
    Maddpg(Box<Maddpg>),
}

/// Loads the networks of the checkpoint in `dir`, of the learner `cfg.algo` names, after
/// checking that it fits `scenario` and `cfg` and verifying every file (for evaluation:
/// optimizer states load too, replay buffers do not).
pub fn load_agent(dir: &Path, scenario: &Scenario, cfg: &TrainConfig) -> Result<(Agent, Opened)> {
    Ok(match cfg.algo {
        Algo::Hmappo => {
            let (a, m) = hmappo::load(dir, scenario, cfg)?;
            (Agent::Hmappo(Box::new(a)), m)
        }
        Algo::Maddpg => {
            let (a, m) = maddpg::load(dir, scenario, cfg)?;
            (Agent::Maddpg(Box::new(a)), m)
        }
    })
}

/// Loads `dir/NAME.bpk` into `module` and, when given, `dir/NAME.adam.bpk` into `opt`.
fn load_network<M: Module>(
    dir: &Path,
    name: &str,
    module: &mut M,
    opt: Option<&mut ModuleOptimizer>,
) -> Result<()> {
    let p = dir.join(format!("{name}.bpk"));
    let record = ModuleRecord::load(&p).map_err(|e| err(&p, format!("cannot read: {e}")))?;
    *module = module
        .clone()
        .try_load_record(record)
        .map_err(|e| err(&p, format!("does not fit: {e}")))?;
    let Some(opt) = opt else {
        return Ok(());
    };
    let p = dir.join(format!("{name}.adam.bpk"));
    *opt = opt
        .clone()
        .load(&p)
        .map_err(|e| err(&p, format!("cannot read optimizer state: {e}")))?;
    Ok(())
}
