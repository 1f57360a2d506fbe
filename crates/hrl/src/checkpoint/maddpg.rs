//! MADDPG's checkpoint files: for each group (`slot`, `slice`) and agent `i`, the networks
//! `G_actor_i` and `G_critic_i` with their Adam states and the targets `G_target_actor_i` and
//! `G_target_critic_i`; and the two replay buffers `slot_replay.bin` and `slice_replay.bin`.

use std::path::Path;

use uwsim::Scenario;

use super::{Meta, Opened, checksum, err, load_network, open_checked, save_module, save_with};
use crate::config::TrainConfig;
use crate::error::Result;
use crate::maddpg::Maddpg;
use crate::maddpg::group::AgentGroup;
use crate::maddpg::replay::ReplayBuffer;

/// The file of the replay buffer of the decision level `level` (`slot` or `slice`).
pub fn replay_file(level: &str) -> String {
    format!("{level}_replay.bin")
}

/// Writes `agent` and its replay buffers (slot, slice) with `meta` to `dir` atomically.
pub fn save(
    dir: &Path,
    agent: &Maddpg,
    buffers: (&ReplayBuffer, &ReplayBuffer),
    meta: &Meta,
) -> Result<()> {
    save_with(dir, meta, |tmp, known| {
        save_group(tmp, "slot", &agent.slot)?;
        save_group(tmp, "slice", &agent.slice)?;
        for (name, buf) in [("slot", buffers.0), ("slice", buffers.1)] {
            let file = replay_file(name);
            checksum::write_hashed(tmp, &file, &buf.to_bytes(), known)?;
        }
        Ok(())
    })
}

fn save_group(dir: &Path, name: &str, g: &AgentGroup) -> Result<()> {
    for i in 0..g.actors.len() {
        save_module(
            dir,
            &format!("{name}_actor_{i}"),
            g.actors[i].clone(),
            Some(&g.actor_opts[i]),
        )?;
        save_module(
            dir,
            &format!("{name}_critic_{i}"),
            g.critics[i].clone(),
            Some(&g.critic_opts[i]),
        )?;
        save_module(
            dir,
            &format!("{name}_target_actor_{i}"),
            g.target_actors[i].clone(),
            None,
        )?;
        save_module(
            dir,
            &format!("{name}_target_critic_{i}"),
            g.target_critics[i].clone(),
            None,
        )?;
    }
    Ok(())
}

fn load_group(dir: &Path, name: &str, g: &mut AgentGroup) -> Result<()> {
    for i in 0..g.actors.len() {
        load_network(
            dir,
            &format!("{name}_actor_{i}"),
            &mut g.actors[i],
            Some(&mut g.actor_opts[i]),
        )?;
        load_network(
            dir,
            &format!("{name}_critic_{i}"),
            &mut g.critics[i],
            Some(&mut g.critic_opts[i]),
        )?;
        load_network(
            dir,
            &format!("{name}_target_actor_{i}"),
            &mut g.target_actors[i],
            None,
        )?;
        load_network(
            dir,
            &format!("{name}_target_critic_{i}"),
            &mut g.target_critics[i],
            None,
        )?;
    }
    g.sync_inference();
    Ok(())
}

/// Loads the networks of the checkpoint in `dir` (built for `scenario` and `cfg`, files
/// verified, shapes checked). Returns the agent and what the load found.
pub fn load(dir: &Path, scenario: &Scenario, cfg: &TrainConfig) -> Result<(Maddpg, Opened)> {
    let opened = open_checked(dir, scenario, cfg)?;
    Ok((load_networks(&opened.dir, scenario, cfg)?, opened))
}

/// Loads the networks and the replay buffers (slot, slice) of the checkpoint in `dir`, all from
/// the one verified folder it resolves to, to continue training.
pub fn load_for_training(
    dir: &Path,
    scenario: &Scenario,
    cfg: &TrainConfig,
) -> Result<(Maddpg, (ReplayBuffer, ReplayBuffer), Opened)> {
    let opened = open_checked(dir, scenario, cfg)?;
    let dir = &opened.dir;
    let agent = load_networks(dir, scenario, cfg)?;
    let one = |name: &str, shape, capacity| {
        let p = dir.join(replay_file(name));
        ReplayBuffer::load(&p, shape, capacity).map_err(|e| err(&p, e))
    };
    let m = &cfg.maddpg;
    let buffers = (
        one("slot", agent.slot.shape().transition, m.buffer_slots)?,
        one("slice", agent.slice.shape().transition, m.buffer_slices)?,
    );
    Ok((agent, buffers, opened))
}

/// The networks in the resolved checkpoint folder `dir`.
fn load_networks(dir: &Path, scenario: &Scenario, cfg: &TrainConfig) -> Result<Maddpg> {
    let mut agent = Maddpg::new(scenario, cfg);
    load_group(dir, "slot", &mut agent.slot)?;
    load_group(dir, "slice", &mut agent.slice)?;
    Ok(agent)
}
