//! Checkpoints: both levels' networks, their optimizer states and value normalizers, and the
//! metadata that ties them to a run, in one folder written atomically.
//!
//! Layout of `DIR/`: `meta.json`, `value_norms.json`, and for each of `high_actor`,
//! `high_critic`, `low_actor`, `low_critic` a burnpack module record (`NAME.bpk`) and its Adam
//! state (`NAME.adam.bpk`). A save writes a sibling `DIR.tmp`, syncs it, moves the old `DIR`
//! aside to `DIR.old`, renames `DIR.tmp` to `DIR` and removes `DIR.old`. A process killed at any
//! moment leaves either `DIR` or `DIR.old` complete; [`load`] falls back to `DIR.old`.

use std::fs;
use std::path::{Path, PathBuf};

use burn::module::Module;
use burn::optim::ModuleOptimizer;
use burn::store::ModuleRecord;
use serde::{Deserialize, Serialize};
use uwsim::{LOW_OBS_DIM, Scenario, high_obs_dim};

use crate::action::ACTION_DIM;
use crate::config::TrainConfig;
use crate::error::{HrlError, Result};
use crate::hmappo::Hmappo;
use crate::valuenorm::ValueNorm;

/// Version of the folder layout; bumped on incompatible changes.
pub const FORMAT_VERSION: u32 = 1;

/// What a checkpoint says about itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Meta {
    /// Layout version.
    pub format_version: u32,
    /// The learner: `hmappo`.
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
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ValueNorms {
    high: ValueNorm,
    low: ValueNorm,
}

/// FNV-1a, 64 bits: a stable hash of bytes (unlike `std`'s, it never changes between builds).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Hash of the scenario and every training setting that changes results (all but `episodes` and
/// `checkpoint_every`), as 16 hex digits.
pub fn config_hash(scenario: &Scenario, cfg: &TrainConfig) -> String {
    let mut c = cfg.clone();
    c.episodes = 0;
    c.checkpoint_every = 1;
    let text = serde_json::to_string(&(scenario, &c)).unwrap_or_default();
    format!("{:016x}", fnv1a(text.as_bytes()))
}

/// The metadata a checkpoint of this run would carry.
pub fn meta_for(scenario: &Scenario, cfg: &TrainConfig, episodes_done: usize) -> Meta {
    let n = scenario.fleet.num_auvs;
    Meta {
        format_version: FORMAT_VERSION,
        algo: "hmappo".into(),
        episodes_done,
        seed: cfg.seed,
        config_hash: config_hash(scenario, cfg),
        num_auvs: n,
        low_obs_dim: LOW_OBS_DIM,
        high_obs_dim: high_obs_dim(n),
        action_dim: ACTION_DIM,
        actor_hidden: cfg.actor_hidden.clone(),
        critic_hidden: cfg.critic_hidden.clone(),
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

/// Writes `agent` with `meta` to `dir` atomically (see the module documentation).
pub fn save(dir: &Path, agent: &Hmappo, meta: &Meta) -> Result<()> {
    let tmp = sibling(dir, ".tmp");
    let old = sibling(dir, ".old");
    if tmp.exists() {
        fs::remove_dir_all(&tmp).map_err(|e| err(&tmp, format!("cannot clear: {e}")))?;
    }
    fs::create_dir_all(&tmp).map_err(|e| err(&tmp, format!("cannot create: {e}")))?;
    write_contents(&tmp, agent, meta)?;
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
    if old.exists() {
        fs::remove_dir_all(&old).map_err(|e| err(&old, format!("cannot remove: {e}")))?;
    }
    Ok(())
}

fn write_contents(tmp: &Path, agent: &Hmappo, meta: &Meta) -> Result<()> {
    let write_json = |name: &str, text: String| {
        let p = tmp.join(name);
        fs::write(&p, text).map_err(|e| err(&p, format!("cannot write: {e}")))
    };
    write_json(
        "meta.json",
        serde_json::to_string_pretty(meta).map_err(|e| err(tmp, e.to_string()))?,
    )?;
    let norms = ValueNorms {
        high: agent.high.value_norm.clone(),
        low: agent.low.ac.value_norm.clone(),
    };
    write_json(
        "value_norms.json",
        serde_json::to_string_pretty(&norms).map_err(|e| err(tmp, e.to_string()))?,
    )?;
    save_module(
        tmp,
        "high_actor",
        agent.high.actor.clone(),
        &agent.high.actor_opt,
    )?;
    save_module(
        tmp,
        "high_critic",
        agent.high.critic.clone(),
        &agent.high.critic_opt,
    )?;
    save_module(
        tmp,
        "low_actor",
        agent.low.ac.actor.clone(),
        &agent.low.ac.actor_opt,
    )?;
    save_module(
        tmp,
        "low_critic",
        agent.low.ac.critic.clone(),
        &agent.low.ac.critic_opt,
    )
}

fn save_module<M: Module>(dir: &Path, name: &str, module: M, opt: &ModuleOptimizer) -> Result<()> {
    let p = dir.join(format!("{name}.bpk"));
    module
        .into_record()
        .save(&p)
        .map_err(|e| err(&p, format!("cannot write: {e}")))?;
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

/// Reads the metadata of the checkpoint in `dir` (or its `.old` twin when a save was cut short).
pub fn read_meta(dir: &Path) -> Result<(Meta, PathBuf)> {
    let dir = resolve(dir)?;
    let p = dir.join("meta.json");
    let text = fs::read_to_string(&p).map_err(|e| err(&p, format!("cannot read: {e}")))?;
    let meta: Meta = serde_json::from_str(&text)
        .map_err(|e| err(&p, format!("not a checkpoint's metadata: {e}")))?;
    if meta.format_version != FORMAT_VERSION {
        return Err(err(
            &p,
            format!(
                "format version {} is not {FORMAT_VERSION}",
                meta.format_version
            ),
        ));
    }
    Ok((meta, dir))
}

fn resolve(dir: &Path) -> Result<PathBuf> {
    if dir.join("meta.json").exists() {
        return Ok(dir.to_path_buf());
    }
    let old = sibling(dir, ".old");
    if old.join("meta.json").exists() {
        return Ok(old);
    }
    Err(err(dir, "no checkpoint here (meta.json missing)"))
}

/// Loads the checkpoint in `dir` into networks built for `scenario` and `cfg`, after checking
/// that its shapes fit. Returns the agent and the episodes it had finished.
pub fn load(dir: &Path, scenario: &Scenario, cfg: &TrainConfig) -> Result<(Hmappo, Meta)> {
    let (meta, dir) = read_meta(dir)?;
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
            &dir,
            format!(
                "trained for another scenario or network: {field} differs (checkpoint {meta:?}, config {want:?})"
            ),
        ));
    }
    let mut agent = Hmappo::new(scenario, cfg);
    let p = dir.join("value_norms.json");
    let text = fs::read_to_string(&p).map_err(|e| err(&p, format!("cannot read: {e}")))?;
    let norms: ValueNorms =
        serde_json::from_str(&text).map_err(|e| err(&p, format!("corrupted: {e}")))?;
    agent.high.value_norm = norms.high;
    agent.low.ac.value_norm = norms.low;
    let h = &mut agent.high;
    (h.actor, h.actor_opt) = load_module(&dir, "high_actor", h.actor.clone(), h.actor_opt.clone())?;
    (h.critic, h.critic_opt) =
        load_module(&dir, "high_critic", h.critic.clone(), h.critic_opt.clone())?;
    h.sync_inference();
    let l = &mut agent.low.ac;
    (l.actor, l.actor_opt) = load_module(&dir, "low_actor", l.actor.clone(), l.actor_opt.clone())?;
    (l.critic, l.critic_opt) =
        load_module(&dir, "low_critic", l.critic.clone(), l.critic_opt.clone())?;
    l.sync_inference();
    Ok((agent, meta))
}

fn load_module<M: Module>(
    dir: &Path,
    name: &str,
    module: M,
    opt: ModuleOptimizer,
) -> Result<(M, ModuleOptimizer)> {
    let p = dir.join(format!("{name}.bpk"));
    let record = ModuleRecord::load(&p).map_err(|e| err(&p, format!("cannot read: {e}")))?;
    let module = module
        .try_load_record(record)
        .map_err(|e| err(&p, format!("does not fit: {e}")))?;
    let p = dir.join(format!("{name}.adam.bpk"));
    let opt = opt
        .load(&p)
        .map_err(|e| err(&p, format!("cannot read optimizer state: {e}")))?;
    Ok((module, opt))
}
