//! One episode driven straight through [`uwsim::Env`], written apart from [`crate::batch`] on
//! purpose: the Python tests compare the Python environments with it bit for bit.

use uwsim::vehicle::action::{ACTION_DIM, ActionMap};
use uwsim::{AuvAction, Env, Scenario};

/// What [`episode`] records, one row per step of the Python timeline.
#[derive(Debug, Default)]
pub struct Recorded {
    /// The central AUV's observation after each step.
    pub high_obs: Vec<f32>,
    /// The AUVs' observations after each step.
    pub low_obs: Vec<f32>,
    /// The AUVs' rewards of each step (0 in selection steps).
    pub low_rewards: Vec<f64>,
    /// The central AUV's reward of each step (R_global where a slot ended, else 0).
    pub high_rewards: Vec<f64>,
}

impl Recorded {
    fn push(&mut self, env: &Env, low_rewards: &[f64], high_reward: f64) {
        self.high_obs.extend_from_slice(env.high_observation());
        self.low_obs.extend_from_slice(env.low_observations());
        self.low_rewards.extend_from_slice(low_rewards);
        self.high_rewards.push(high_reward);
    }
}

/// Plays `seed`'s episode: each slot takes the next row of `selections` (N flags; none set
/// passes the slot), each slice the next N × 4 raw actions. Stops at the episode's end or when
/// the rows run out.
pub fn episode(
    scenario: Scenario,
    seed: u64,
    selections: &[bool],
    raw_actions: &[f32],
) -> Result<Recorded, String> {
    let map = ActionMap::new(&scenario);
    let mut env = Env::new(scenario).map_err(|e| e.to_string())?;
    let n = env.num_auvs();
    let zeros = vec![0.0; n];
    let mut teams = selections.chunks_exact(n);
    let mut slices = raw_actions.chunks_exact(n * ACTION_DIM);
    let mut rec = Recorded::default();
    env.reset(seed);
    while !env.episode_done() {
        let Some(team) = teams.next() else { break };
        if team.iter().any(|&g| g) {
            env.begin_slot(team).map_err(|e| e.to_string())?;
            rec.push(&env, &zeros, 0.0);
        } else {
            env.pass_slot().map_err(|e| e.to_string())?;
            let r = env.slot_outcome().map_or(0.0, |o| o.high_reward);
            rec.push(&env, &zeros, r);
            continue;
        }
        while env.in_slot() {
            let Some(raw) = slices.next() else {
                return Ok(rec);
            };
            let actions: Vec<AuvAction> =
                raw.chunks_exact(ACTION_DIM).map(|a| map.apply(a)).collect();
            env.step(&actions).map_err(|e| e.to_string())?;
            let high = if env.in_slot() {
                0.0
            } else {
                env.slot_outcome().map_or(0.0, |o| o.high_reward)
            };
            let low = env.rewards().to_vec();
            rec.push(&env, &low, high);
        }
    }
    Ok(rec)
}
