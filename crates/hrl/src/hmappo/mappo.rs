//! MAPPO for the AUVs: one Gaussian actor shared by all agents (its input is the agent's own
//! observation plus a one-hot agent id) and one centralized critic whose input is the
//! concatenation of every agent's observation plus the same one-hot. Independent of the
//! environment: it sees `envs × agents` rows of `obs_dim` features.

use burn::tensor::Device;
use rand::Rng;

use crate::buffer::{Row, TrajectoryBuffer, Widths};
use crate::error::Result;
use crate::nets::{CodedRows, push_one_hot};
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
    /// The joint observations of the last call (`envs × agents × obs_dim`): each critic input
    /// is its environment's row followed by the agent's one-hot code.
    joint_obs: Vec<f32>,
    /// Per row of the last call: its place among the rows whose inputs were built (`None`:
    /// not built, its outputs are zeros).
    input_of: Vec<Option<usize>>,
    /// Per built row of the last call: its environment and agent, which is how the critic
    /// sees its input (the environment's joint observation, then the agent's one-hot code).
    critic_codes: Vec<(usize, usize)>,
}

/// A batch of fewer rows than this is padded up to it with rows whose outputs are not needed:
/// the matrix products of a row then take the same path, and give the same bits, in a batch of
/// any size (see `dense::matmul`, whose small-batch path starts at 5 rows).
const MIN_BATCH_ROWS: usize = 8;

impl Mappo {
    /// New networks on the autodiff `device`, initialized from `rng` (an error if their
    /// parameters cannot be read).
    pub fn new(
        shape: MappoShape,
        cfg: &PpoConfig,
        rng: &mut impl Rng,
        device: Device,
        level: &'static str,
    ) -> Result<Self> {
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
        Ok(Self {
            ac: ActorCritic::new(actor, critic, cfg, device, level)?,
            shape,
            actor_in: Vec::new(),
            joint_obs: Vec::new(),
            input_of: Vec::new(),
            critic_codes: Vec::new(),
        })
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
        self.build_inputs_of(obs, &vec![true; envs * self.shape.agents]);
    }

    /// Builds the actor and critic inputs of the rows of `obs` that `wanted` marks (one flag per
    /// row, env-major then agent), padded with the first unmarked rows up to
    /// [`MIN_BATCH_ROWS`].
    fn build_inputs_of(&mut self, obs: &[f32], wanted: &[bool]) {
        let (n, d) = (self.shape.agents, self.shape.obs_dim);
        self.actor_in.clear();
        self.joint_obs.clear();
        self.joint_obs.extend_from_slice(obs);
        let shortfall = MIN_BATCH_ROWS.saturating_sub(wanted.iter().filter(|&&w| w).count());
        let mut padding = shortfall;
        let mut built = 0;
        self.input_of.clear();
        self.critic_codes.clear();
        for (row, &want) in wanted.iter().enumerate() {
            let build = want || padding > 0;
            padding -= usize::from(build && !want);
            self.input_of.push(build.then_some(built));
            if !build {
                continue;
            }
            built += 1;
            let (k, a) = (row / n, row % n);
            self.critic_codes.push((k, a));
            let global = &obs[k * n * d..(k + 1) * n * d];
            self.actor_in.extend_from_slice(&global[a * d..(a + 1) * d]);
            push_one_hot(&mut self.actor_in, a, n);
        }
    }

    /// One batched call for the rows of `obs` (`envs × agents × obs_dim`) that `live` marks
    /// (one flag per row): actions sampled from `rng`, their log-probabilities and the
    /// centralized values. The other rows get zeros, but `rng` moves past their draws as if
    /// they had been sampled, so a row's action depends on neither which rows are live nor the
    /// batch's size. The actor's part and the critic's run side by side when the thread pool
    /// has two threads.
    pub fn act(
        &mut self,
        obs: &[f32],
        live: &[bool],
        rng: &mut (impl Rng + Send),
        out: &mut ActOutput,
    ) -> Result<()> {
        self.build_inputs_of(obs, live);
        let ActOutput {
            actions,
            log_probs,
            values,
        } = out;
        let this = &*self;
        let (sampled, valued) = rayon::join(
            || this.sample_built(rng, actions, log_probs),
            || this.values_built(values),
        );
        sampled.and(valued)
    }

    /// Samples the actions of the rows whose inputs the last call built.
    fn sample_built(
        &self,
        rng: &mut impl Rng,
        actions: &mut Vec<f32>,
        log_probs: &mut Vec<f64>,
    ) -> Result<()> {
        self.ac
            .sample_rows(&self.actor_in, &self.input_of, rng, actions, log_probs)
    }

    /// The centralized values of the rows whose inputs the last call built into `values`, one
    /// per row (zero where the row's inputs were not built).
    fn values_built(&self, values: &mut Vec<f64>) -> Result<()> {
        let built_values = self.critic_values()?;
        values.clear();
        values.extend(
            self.input_of
                .iter()
                .map(|i| i.map_or(0.0, |i| built_values[i])),
        );
        Ok(())
    }

    /// The critic's values of the rows the last call built. Each environment's joint
    /// observation goes through the critic's first layer once, not once per agent
    /// (`DenseNet::forward_coded`: the same bits as the rows in full).
    fn critic_values(&self) -> Result<Vec<f64>> {
        let rows = CodedRows {
            prefixes: &self.joint_obs,
            code_width: self.shape.agents,
            codes: &self.critic_codes,
        };
        self.ac.values_coded(&rows)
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
        self.critic_values()
    }

    /// Records row `row` of the last `act` (or `build_inputs`) call into `buffer` under `key`.
    /// The row must be one whose inputs were built.
    pub fn record(&self, buffer: &mut TrajectoryBuffer, key: usize, row: usize, out: &ActOutput) {
        let (ad, acd) = (self.actor_dim(), self.shape.action_dim);
        let joint = self.shape.agents * self.shape.obs_dim;
        let input = self.input_of[row].expect("a recorded row's inputs were built");
        let (env, agent) = self.critic_codes[input];
        buffer.record(
            key,
            Row {
                actor_obs: &self.actor_in[input * ad..(input + 1) * ad],
                critic_obs: &self.joint_obs[env * joint..(env + 1) * joint],
                critic_one_hot: Some((agent, self.shape.agents)),
                action: &out.actions[row * acd..(row + 1) * acd],
                log_prob: out.log_probs[row],
                value: out.values[row],
            },
        );
    }
}
