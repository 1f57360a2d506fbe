//! H-MAPPO's checkpoint files: `value_norms.json` and the networks `high_actor`,
//! `high_critic`, `low_actor`, `low_critic`, each with its Adam state.

use std::path::Path;

use serde::{Deserialize, Serialize};
use uwsim::Scenario;

use super::{
    Meta, Opened, load_network, open_checked, read_json, save_module, save_with, write_json,
};
use crate::config::TrainConfig;
use crate::error::Result;
use crate::hmappo::Hmappo;
use crate::valuenorm::ValueNorm;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ValueNorms {
    high: ValueNorm,
    low: ValueNorm,
}

/// Writes `agent` with `meta` to `dir` atomically.
pub fn save(dir: &Path, agent: &Hmappo, meta: &Meta) -> Result<()> {
    save_with(dir, meta, |tmp, _| {
        let norms = ValueNorms {
            high: agent.high.value_norm.clone(),
            low: agent.low.ac.value_norm.clone(),
        };
        write_json(tmp, "value_norms.json", &norms)?;
        let (h, l) = (&agent.high, &agent.low.ac);
        save_module(tmp, "high_actor", h.actor.clone(), Some(&h.actor_opt))?;
        save_module(tmp, "high_critic", h.critic.clone(), Some(&h.critic_opt))?;
        save_module(tmp, "low_actor", l.actor.clone(), Some(&l.actor_opt))?;
        save_module(tmp, "low_critic", l.critic.clone(), Some(&l.critic_opt))
    })
}

/// Loads the checkpoint in `dir` into networks built for `scenario` and `cfg`, after verifying
/// its files and checking that its shapes fit. Returns the agent and what the load found.
pub fn load(dir: &Path, scenario: &Scenario, cfg: &TrainConfig) -> Result<(Hmappo, Opened)> {
    let opened = open_checked(dir, scenario, cfg)?;
    let dir = opened.dir.clone();
    let mut agent = Hmappo::new(scenario, cfg);
    let norms: ValueNorms = read_json(&dir, "value_norms.json")?;
    agent.high.value_norm = norms.high;
    agent.low.ac.value_norm = norms.low;
    let h = &mut agent.high;
    load_network(&dir, "high_actor", &mut h.actor, Some(&mut h.actor_opt))?;
    load_network(&dir, "high_critic", &mut h.critic, Some(&mut h.critic_opt))?;
    h.sync_inference();
    let l = &mut agent.low.ac;
    load_network(&dir, "low_actor", &mut l.actor, Some(&mut l.actor_opt))?;
    load_network(&dir, "low_critic", &mut l.critic, Some(&mut l.critic_opt))?;
    l.sync_inference();
    Ok((agent, opened))
}
