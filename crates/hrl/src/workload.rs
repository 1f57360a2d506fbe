//! The learner workloads that benchmarks measure (the criterion bench and `hmappo bench`): the
//! AUVs' MAPPO at the paper's sizes (actor 64-64 over 28 + 5 inputs, centralized critic 64-64
//! over 5 × 29 inputs), a batched policy call for 16 environments × 5 AUVs, and one PPO
//! minibatch update of 512 rows.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use uwsim::LOW_OBS_DIM;

use crate::action::ACTION_DIM;
use crate::backend::Backend;
use crate::critic_input::CriticInput;
use crate::error::Result;
use crate::mappo::{ActOutput, Mappo, MappoShape};
use crate::minibatch::Minibatch;
use crate::ppo::PpoConfig;

/// AUVs in the workload.
pub const AGENTS: usize = 5;
/// Environments per batched policy call.
pub const ENVS: usize = 16;
/// Rows per PPO minibatch update.
pub const MINIBATCH: usize = 512;

/// Uniform values in [−1, 1).
fn random(n: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()
}

/// A MAPPO learner, its random inputs and a random minibatch, ready to be timed.
pub struct LearnerWorkload {
    mappo: Mappo,
    obs: Vec<f32>,
    minibatch: Minibatch,
    cfg: PpoConfig,
    rng: ChaCha8Rng,
    out: ActOutput,
}

impl LearnerWorkload {
    /// The workload on `backend`, from fixed seeds (an error if the networks' parameters
    /// cannot be read).
    pub fn new(backend: Backend) -> Result<Self> {
        let shape = MappoShape {
            agents: AGENTS,
            obs_dim: LOW_OBS_DIM,
            action_dim: ACTION_DIM,
            actor_hidden: vec![64, 64],
            critic_hidden: vec![64, 64],
            critic_input: CriticInput::Concat,
            log_std_init: vec![-0.5; ACTION_DIM],
            state_std: 0,
            normalize_obs: false,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let cfg = PpoConfig::default();
        let mappo = Mappo::new(shape, &cfg, &mut rng, backend.device(), "bench")?;
        let minibatch = Minibatch {
            rows: MINIBATCH,
            actor_obs: random(MINIBATCH * mappo.actor_dim(), &mut rng),
            critic_obs: random(MINIBATCH * mappo.critic_dim(), &mut rng),
            actions: random(MINIBATCH * ACTION_DIM, &mut rng),
            old_log_prob: random(MINIBATCH, &mut rng)
                .iter()
                .map(|x| x - 4.0)
                .collect(),
            advantages: random(MINIBATCH, &mut rng),
            returns: random(MINIBATCH, &mut rng),
            old_values: random(MINIBATCH, &mut rng),
            mask: vec![1.0; MINIBATCH],
        };
        Ok(Self {
            obs: random(ENVS * AGENTS * LOW_OBS_DIM, &mut rng),
            mappo,
            minibatch,
            cfg,
            rng,
            out: ActOutput::default(),
        })
    }

    /// One batched policy call: actor, sampling and critic for `ENVS × AGENTS` rows. Returns a
    /// value so that the work cannot be optimized away.
    pub fn policy_step(&mut self) -> Result<f64> {
        let live = [true; ENVS * AGENTS];
        self.mappo
            .act(&self.obs, &live, &mut self.rng, &mut self.out)?;
        Ok(self.out.values[0])
    }

    /// One PPO minibatch update of actor and critic (`MINIBATCH` rows).
    pub fn ppo_update(&mut self) -> Result<f64> {
        let s = self
            .mappo
            .ac
            .update_minibatch(&self.minibatch, &self.cfg, 0)?;
        Ok(s.actor_loss)
    }
}
