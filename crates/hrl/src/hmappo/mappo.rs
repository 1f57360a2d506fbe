//! MAPPO for the AUVs: one Gaussian actor shared by all agents (its input is the agent's own
//! observation plus a one-hot agent id) and one centralized critic whose input is the
//! concatenation of every agent's observation plus the same one-hot. Independent of the
//! environment: it sees `envs × agents` rows of `obs_dim` features.

use burn::tensor::Device;
use rand::Rng;

use crate::buffer::{Row, TrajectoryBuffer, Widths};
use crate::error::Result;
use crate::nets::{Critic, GaussianActor};
use crate::ppo::{ActorCritic, PpoConfig};

/// Network shapes of the low level.
#[derive(Debug, Clone, PartialEq)]
pub struct MappoShape {
    /// Number of agents.
    pub agents: usize,
    /// Features of one agent's observation.
    pub obs_dim: usize,
    /// Action width.
    pub action_dim: usize,
    /// Hidden widths of the actor.
    pub actor_hidden: Vec<usize>,
    /// Hidden widths of the critic.
    pub critic_hidden: Vec<usize>,
    /// Initial log σ of the actor, one per action dimension (`action_dim` of them).
    pub log_std_init: Vec<f64>,
}

/// What one batched policy call returns, one entry per row (env-major, then agent).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ActOutput {
    /// Raw sampled actions, `rows × action_dim`.
    pub actions: Vec<f32>,
    /// Their log-probabilities.
    pub log_probs: Vec<f64>,
    /// Centralized values, de-normalized.
    pub values: Vec<f64>,
}

/// The low-level learner.
#[derive(Clone)]
pub struct Mappo {
    /// Shared actor and centralized critic with their optimizers.
    pub ac: ActorCritic<GaussianActor>,
    shape: MappoShape,
    actor_in: Vec<f32>,
    critic_in: Vec<f32>,
}

impl Mappo {
    /// New networks on the autodiff `device`, initialized from `rng`.
    pub fn new(
        shape: MappoShape,
        cfg: &PpoConfig,
        rng: &mut impl Rng,
        device: Device,
        level: &'static str,
    ) -> Self {
        let actor_dim = shape.obs_dim + shape.agents;
        let critic_dim = shape.agents * shape.obs_dim + shape.agents;
        debug_assert_eq!(shape.log_std_init.len(), shape.action_dim);
        let actor = GaussianActor::new(
            actor_dim,
            &shape.actor_hidden,
            &shape.log_std_init,
            rng,
            &device,
        );
        let critic = Critic::new(critic_dim, &shape.critic_hidden, rng, &device);
        Self {
            ac: ActorCritic::new(actor, critic, cfg, device, level),
            shape,
            actor_in: Vec::new(),
            critic_in: Vec::new(),
        }
    }

    /// The network shapes.
    pub fn shape(&self) -> &MappoShape {
        &self.shape
    }

    /// Width of an actor input row.
    pub fn actor_dim(&self) -> usize {
        self.shape.obs_dim + self.shape.agents
    }

    /// Width of a critic input row.
    pub fn critic_dim(&self) -> usize {
        self.shape.agents * (self.shape.obs_dim + 1)
    }

    /// A trajectory buffer keyed by `env × agents + agent`.
    pub fn buffer(&self, envs: usize) -> TrajectoryBuffer {
        let widths = Widths {
            actor: self.actor_dim(),
            critic: self.critic_dim(),
            action: self.shape.action_dim,
        };
        TrajectoryBuffer::new(envs * self.shape.agents, widths)
    }

    /// Builds the actor and critic inputs of every row from `obs` (`envs × agents × obs_dim`).
    pub fn build_inputs(&mut self, obs: &[f32], envs: usize) {
        let (n, d) = (self.shape.agents, self.shape.obs_dim);
        self.actor_in.clear();
        self.critic_in.clear();
        for k in 0..envs {
            let global = &obs[k * n * d..(k + 1) * n * d];
            for a in 0..n {
                self.actor_in.extend_from_slice(&global[a * d..(a + 1) * d]);
                push_one_hot(&mut self.actor_in, a, n);
                self.critic_in.extend_from_slice(global);
                push_one_hot(&mut self.critic_in, a, n);
            }
        }
    }

    /// One batched call for every row of `obs` (`envs × agents × obs_dim`): actions sampled from
    /// `rng`, their log-probabilities and the centralized values.
    pub fn act(
        &mut self,
        obs: &[f32],
        envs: usize,
        rng: &mut impl Rng,
        out: &mut ActOutput,
    ) -> Result<()> {
        self.build_inputs(obs, envs);
        let rows = envs * self.shape.agents;
        self.ac.sample(
            &self.actor_in,
            rows,
            rng,
            &mut out.actions,
            &mut out.log_probs,
        )?;
        out.values = self.ac.values(&self.critic_in, rows)?;
        Ok(())
    }

    /// The policy's mean actions for every row (deterministic evaluation).
    pub fn act_mean(&mut self, obs: &[f32], envs: usize) -> Result<Vec<f32>> {
        self.build_inputs(obs, envs);
        Ok(self
            .ac
            .mean_action(&self.actor_in, envs * self.shape.agents)?
            .0)
    }

    /// Centralized values of every row of `obs` (for bootstrapping a cut trajectory).
    pub fn values(&mut self, obs: &[f32], envs: usize) -> Result<Vec<f64>> {
        self.build_inputs(obs, envs);
        self.ac.values(&self.critic_in, envs * self.shape.agents)
    }

    /// Records row `row` of the last `act` (or `build_inputs`) call into `buffer` under `key`.
    pub fn record(&self, buffer: &mut TrajectoryBuffer, key: usize, row: usize, out: &ActOutput) {
        let (ad, cd, acd) = (self.actor_dim(), self.critic_dim(), self.shape.action_dim);
        buffer.record(
            key,
            Row {
                actor_obs: &self.actor_in[row * ad..(row + 1) * ad],
                critic_obs: &self.critic_in[row * cd..(row + 1) * cd],
                action: &out.actions[row * acd..(row + 1) * acd],
                log_prob: out.log_probs[row],
                value: out.values[row],
            },
        );
    }
}

/// Appends the one-hot code of `index` among `n`.
pub fn push_one_hot(out: &mut Vec<f32>, index: usize, n: usize) {
    out.extend((0..n).map(|i| if i == index { 1.0 } else { 0.0 }));
}
