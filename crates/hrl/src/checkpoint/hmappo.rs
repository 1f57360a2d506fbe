//! H-MAPPO's checkpoint files: `value_norms.json`, `adam_steps.json`, with
//! `train.low_obs_norm` the AUVs' observation statistics `obs_norm.json`, and the networks
//! `high_actor`, `high_critic`, `low_actor`, `low_critic`, each with its Adam moments
//! (`NAME.adam.bpk`: the first and second moments as two modules of the network's shape).

use std::path::Path;

use burn::module::Module;
use serde::{Deserialize, Serialize};
use uwsim::{LOW_OBS_DIM, Scenario};

use super::{
    Meta, Opened, load_network, open_checked, read_json, save_module, save_with, write_json,
};
use crate::config::TrainConfig;
use crate::error::{HrlError, Result};
use crate::hmappo::Hmappo;
use crate::obs_norm::ObsNorm;
use crate::policy::DensePolicy;
use crate::ppo::ActorCritic;
use crate::valuenorm::ValueNorm;

/// The AUVs' observation statistics (`train.low_obs_norm`).
const OBS_NORM_FILE: &str = "obs_norm.json";

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ValueNorms {
    high: ValueNorm,
    low: ValueNorm,
}

/// Adam steps taken by each level.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct AdamSteps {
    high: u32,
    low: u32,
}

/// The first and second Adam moments of one network, in the network's own shape.
#[derive(Module, Debug)]
struct Moments<M: Module> {
    first: M,
    second: M,
}

/// Writes one level's two networks and their moments as `NAME_actor` and `NAME_critic`.
fn save_level<P: DensePolicy>(tmp: &Path, level: &str, ac: &ActorCritic<P>) -> Result<u32> {
    let r = ac.records();
    let [a1, a2] = r.actor_moments;
    let [c1, c2] = r.critic_moments;
    save_module(tmp, &format!("{level}_actor"), r.actor, None)?;
    save_module(
        tmp,
        &format!("{level}_actor.adam"),
        Moments {
            first: a1,
            second: a2,
        },
        None,
    )?;
    save_module(tmp, &format!("{level}_critic"), r.critic, None)?;
    save_module(
        tmp,
        &format!("{level}_critic.adam"),
        Moments {
            first: c1,
            second: c2,
        },
        None,
    )?;
    Ok(r.steps)
}

/// Reads one level's networks and moments into `ac` (whose shapes they must fit).
fn load_level<P: DensePolicy>(
    dir: &Path,
    level: &str,
    ac: &mut ActorCritic<P>,
    steps: u32,
) -> Result<()> {
    let mut r = ac.records();
    let [a1, a2] = r.actor_moments.clone();
    let [c1, c2] = r.critic_moments.clone();
    let mut am = Moments {
        first: a1,
        second: a2,
    };
    let mut cm = Moments {
        first: c1,
        second: c2,
    };
    load_network(dir, &format!("{level}_actor"), &mut r.actor, None)?;
    load_network(dir, &format!("{level}_actor.adam"), &mut am, None)?;
    load_network(dir, &format!("{level}_critic"), &mut r.critic, None)?;
    load_network(dir, &format!("{level}_critic.adam"), &mut cm, None)?;
    r.actor_moments = [am.first, am.second];
    r.critic_moments = [cm.first, cm.second];
    r.steps = steps;
    ac.load_records(&r)
}

/// Writes `agent` with `meta` to `dir` atomically.
pub fn save(dir: &Path, agent: &Hmappo, meta: &Meta) -> Result<()> {
    save_with(dir, meta, |tmp, _| {
        let norms = ValueNorms {
            high: agent.high.value_norm.clone(),
            low: agent.low.ac.value_norm.clone(),
        };
        write_json(tmp, "value_norms.json", &norms)?;
        if let Some(obs_norm) = &agent.low.obs_norm {
            write_json(tmp, OBS_NORM_FILE, obs_norm)?;
        }
        let steps = AdamSteps {
            high: save_level(tmp, "high", &agent.high)?,
            low: save_level(tmp, "low", &agent.low.ac)?,
        };
        write_json(tmp, "adam_steps.json", &steps)
    })
}

/// Loads the checkpoint in `dir` into networks built for `scenario` and `cfg`, after verifying
/// its files and checking that its shapes fit. Returns the agent and what the load found.
pub fn load(dir: &Path, scenario: &Scenario, cfg: &TrainConfig) -> Result<(Hmappo, Opened)> {
    let opened = open_checked(dir, scenario, cfg)?;
    let dir = opened.dir.clone();
    let mut agent = Hmappo::new(scenario, cfg)?;
    let norms: ValueNorms = read_json(&dir, "value_norms.json")?;
    agent.high.value_norm = norms.high;
    agent.low.ac.value_norm = norms.low;
    if agent.low.obs_norm.is_some() {
        let obs_norm: ObsNorm = read_json(&dir, OBS_NORM_FILE)?;
        if !obs_norm.fits(LOW_OBS_DIM) {
            return Err(HrlError::Checkpoint {
                path: dir.join(OBS_NORM_FILE).display().to_string(),
                reason: format!(
                    "not the statistics of the AUVs' {LOW_OBS_DIM} features (a mean and a variance each, finite)"
                ),
            });
        }
        agent.low.obs_norm = Some(obs_norm);
    }
    let steps: AdamSteps = read_json(&dir, "adam_steps.json")?;
    load_level(&dir, "high", &mut agent.high, steps.high)?;
    load_level(&dir, "low", &mut agent.low.ac, steps.low)?;
    Ok((agent, opened))
}
