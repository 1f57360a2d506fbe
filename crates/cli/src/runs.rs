//! Trained runs as the reports use them: a run folder (or its `checkpoint/`) loaded with the
//! settings it was trained with, and every run and baseline evaluated on the same episodes.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use hrl::checkpoint::{self, Agent};
use hrl::evaluate::{
    FixedTeam, Heuristic, HmappoMethod, MaddpgMethod, Method, Mixed, Oracle, RandomTeams, Rationed,
    SlotTrace, evaluate,
};
use hrl::lookahead::LookaheadPlanner;
use uwsim::Scenario;

use crate::args::Overrides;
use crate::best_policy;
use crate::report::{MethodMetrics, summarize};
use crate::settings::{InputError, Settings};

/// A trained learner with the settings of its run and its name in the tables.
pub struct Run {
    /// `hmappo`, `maddpg`, or with a suffix when several of one kind are compared.
    pub name: String,
    /// The run's settings (its `config.toml`).
    pub settings: Settings,
    /// The networks.
    pub agent: Agent,
}

/// Loads a checkpoint with the settings of the run it belongs to (`config.toml` beside it, with
/// the `--set` overrides `sets` applied); `dir` is the run folder or its `checkpoint/`.
pub fn load_run(dir: &Path, overrides: &Overrides) -> Result<(Settings, Agent)> {
    let (run, ckpt) = run_and_checkpoint(dir);
    let cfg = run.join("config.toml");
    if !dir.is_dir() || !cfg.is_file() {
        let why = if dir.is_dir() {
            "neither it nor the folder above holds the run's config.toml"
        } else {
            "no such folder"
        };
        return Err(InputError(format!(
            "--checkpoint {}: {why} (give the folder `hmappo train --out` wrote, or its checkpoint/)",
            dir.display()
        ))
        .into());
    }
    let settings = Settings::load(Some(&cfg), overrides)
        .with_context(|| format!("--checkpoint {}: the run's config", dir.display()))?;
    let (agent, opened) = checkpoint::load_agent(&ckpt, &settings.scenario, &settings.train)
        .map_err(|e| InputError(format!("--checkpoint {}: {e}", dir.display())))?;
    opened.warnings.iter().for_each(|w| eprintln!("{w}"));
    if ckpt.ends_with(best_policy::DIR) {
        eprintln!(
            "{}: the run's best policy, of episode {} (its last is in checkpoint/)",
            ckpt.display(),
            opened.meta.episodes_done
        );
    }
    Ok((settings, agent))
}

/// The run folder and the checkpoint folder that `--checkpoint DIR` names: DIR may be a run
/// folder (holding `config.toml` and `checkpoint/`), whose policy is its `best/` when it kept
/// one ([`best_policy::policy_checkpoint`]), or one of that run's checkpoint folders.
pub fn run_and_checkpoint(dir: &Path) -> (PathBuf, PathBuf) {
    if dir.join("checkpoint").is_dir() && dir.join("config.toml").is_file() {
        (dir.to_path_buf(), best_policy::policy_checkpoint(dir))
    } else {
        let run = dir.parent().unwrap_or(Path::new("."));
        (run.to_path_buf(), dir.to_path_buf())
    }
}

/// The evaluation method of a trained agent.
fn learned(agent: &Agent) -> Box<dyn Method + '_> {
    match agent {
        Agent::Hmappo(a) => Box::new(HmappoMethod::new(a)),
        Agent::Maddpg(a) => Box::new(MaddpgMethod(a)),
    }
}

/// The first H-MAPPO run (the first run, if none): the learner the baselines borrow a level of.
fn first_hmappo(runs: &[Run]) -> &Agent {
    &runs
        .iter()
        .find(|r| matches!(r.agent, Agent::Hmappo(_)))
        .unwrap_or(&runs[0])
        .agent
}

/// Random teams acting with the first H-MAPPO run's AUV policy (the first run's, if none).
fn random_teams(runs: &[Run]) -> Box<dyn Method + '_> {
    match first_hmappo(runs) {
        Agent::Hmappo(a) => Box::new(RandomTeams(HmappoMethod::new(a))),
        Agent::Maddpg(a) => Box::new(RandomTeams(MaddpgMethod(a))),
    }
}

/// `heuristic-teams`: the heuristic's teams flown by the first H-MAPPO run's AUV policy;
/// `heuristic-flight`: that run's teams flown by the heuristic.
fn mixed(runs: &[Run], heuristic_teams: bool) -> Box<dyn Method + '_> {
    let learned = learned(first_hmappo(runs));
    let (teams, flight): (Box<dyn Method>, Box<dyn Method>) = if heuristic_teams {
        (Box::new(Heuristic), learned)
    } else {
        (learned, Box::new(Heuristic))
    };
    Box::new(Mixed { teams, flight })
}

/// The baseline named `name` (a `--baselines` entry) on `scenario`; an input error naming the
/// flag when the scenario cannot have it (the oracle beyond 12 AUVs, `team-K` beyond N), before
/// anything is evaluated.
fn baseline<'r>(name: &str, scenario: &Scenario, runs: &'r [Run]) -> Result<Box<dyn Method + 'r>> {
    Ok(match name {
        "random" => random_teams(runs),
        "heuristic-teams" => mixed(runs, true),
        "heuristic-flight" => mixed(runs, false),
        "oracle" => Box::new(
            Oracle::new(scenario.fleet.num_auvs)
                .map_err(|e| InputError(format!("--baselines oracle: {e}")))?,
        ),
        "oracle-greedy" => Box::new(Oracle::greedy()),
        "oracle-lookahead" => Box::new(LookaheadPlanner::oracle()),
        "lookahead" => Box::new(LookaheadPlanner::sampled()),
        "rationed" => Box::new(Rationed),
        "heuristic" => Box::new(Heuristic),
        team => Box::new(fixed_team(team, scenario.fleet.num_auvs)?),
    })
}

/// The `team-K` baseline (K parsed by the flag's parser), refused when K exceeds the fleet.
fn fixed_team(name: &str, num_auvs: usize) -> Result<FixedTeam> {
    let k = name
        .strip_prefix("team-")
        .and_then(|k| k.parse::<usize>().ok())
        .ok_or_else(|| InputError(format!("--baselines {name}: not a baseline")))?;
    if k > num_auvs {
        return Err(InputError(format!(
            "--baselines {name}: the scenario has {num_auvs} AUVs (scenario.fleet.num_auvs)"
        ))
        .into());
    }
    Ok(FixedTeam(k))
}

/// Every run and baseline on the same `episodes` seeded from `seed`; the first run's first
/// episode is recorded into `trace`.
pub fn evaluate_all(
    scenario: &Scenario,
    runs: &[Run],
    baselines: &[String],
    episodes: usize,
    seed: u64,
    mut trace: Option<&mut Vec<SlotTrace>>,
) -> Result<BTreeMap<String, MethodMetrics>> {
    let mut made = baselines
        .iter()
        .map(|b| Ok((b, baseline(b, scenario, runs)?)))
        .collect::<Result<Vec<_>>>()?;
    let mut methods = BTreeMap::new();
    for (i, run) in runs.iter().enumerate() {
        let t = if i == 0 { trace.as_deref_mut() } else { None };
        let stats = evaluate(scenario, learned(&run.agent).as_mut(), episodes, seed, t)?;
        methods.insert(run.name.clone(), summarize(&stats));
    }
    for (name, method) in &mut made {
        let stats = evaluate(scenario, method.as_mut(), episodes, seed, None)?;
        methods.insert(name.to_string(), summarize(&stats));
    }
    Ok(methods)
}
