//! MAPPO for the AUVs: one Gaussian actor shared by all agents (its input is the agent's own
//! observation plus a one-hot agent id) and one centralized critic whose input is the
//! concatenation of every agent's observation plus the same one-hot (or, with the pooled
//! critic, the agent's own observation and a summary of its teammates': [`CriticInput`]).
//! Independent of the environment: it sees `envs × agents` rows of `obs_dim` features, as they
//! come or normalized by running statistics ([`ObsNorm`], `MappoShape::normalize_obs`).

use burn::tensor::Device;
use rand::Rng;

use crate::buffer::{Row, TrajectoryBuffer, Widths};
use crate::critic_input::{CriticInput, TeamPool};
use crate::error::Result;
use crate::nets::{CodedRows, push_one_hot};
use crate::nets::{Critic, GaussianActor};
use crate::obs_norm::ObsNorm;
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
    /// What the critic reads.
    pub critic_input: CriticInput,
    /// Initial log σ of the actor, one per action dimension (`action_dim` of them).
    pub log_std_init: Vec<f64>,
    /// Dimensions, from the first, whose log σ the actor's network offsets row by row
    /// (`crate::power_std`; 0: none).
    pub state_std: usize,
    /// Whether both networks read the observations normalized by running statistics
    /// ([`ObsNorm`]), folded in from every observation the training acts on.
    pub normalize_obs: bool,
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
    /// Per built row of the last call: its environment and agent, which is how the
    /// concatenating critic sees its input (the environment's joint observation, then the
    /// agent's one-hot code).
    critic_codes: Vec<(usize, usize)>,
    /// The pooled critic's rows of the last call, one per built row (empty for the
    /// concatenating critic).
    pooled_in: Vec<f32>,
    /// The team summary the pooled rows of one environment are made from (reused).
    pool: TeamPool,
    /// The observations' running statistics when `shape.normalize_obs`.
    pub obs_norm: Option<ObsNorm>,
    /// The normalized observations of the last call (reused).
    normalized: Vec<f32>,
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
        let critic_dim = shape.critic_input.width(shape.agents, shape.obs_dim);
        debug_assert_eq!(shape.log_std_init.len(), shape.action_dim);
        let actor = GaussianActor::with_state_std(
            actor_dim,
            &shape.actor_hidden,
            &shape.log_std_init,
            shape.state_std,
            rng,
            &device,
        );
        let critic = Critic::new(critic_dim, &shape.critic_hidden, rng, &device);
        let obs_norm = shape.normalize_obs.then(|| ObsNorm::new(shape.obs_dim));
        Ok(Self {
            ac: ActorCritic::new(actor, critic, cfg, device, level)?,
            shape,
            obs_norm,
            normalized: Vec::new(),
            actor_in: Vec::new(),
            joint_obs: Vec::new(),
            input_of: Vec::new(),
            critic_codes: Vec::new(),
            pooled_in: Vec::new(),
            pool: TeamPool::default(),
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
        self.shape
            .critic_input
            .width(self.shape.agents, self.shape.obs_dim)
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
        let all = vec![true; envs * self.shape.agents];
        self.with_normalized(obs, None, |this, obs| this.build_inputs_of(obs, &all));
    }

    /// Calls `f` with `obs` as the networks read it: as it is, or normalized by the running
    /// statistics, into which the rows `counted` marks are folded first (training's acting
    /// calls; evaluation and bootstrapping leave the statistics alone).
    fn with_normalized<R>(
        &mut self,
        obs: &[f32],
        counted: Option<&[bool]>,
        f: impl FnOnce(&mut Self, &[f32]) -> R,
    ) -> R {
        let Some(norm) = self.obs_norm.as_mut() else {
            return f(self, obs);
        };
        if let Some(counted) = counted {
            norm.update(obs, counted);
        }
        let mut normalized = std::mem::take(&mut self.normalized);
        norm.normalize_into(obs, &mut normalized);
        let out = f(self, &normalized);
        self.normalized = normalized;
        out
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
        self.pooled_in.clear();
        let pooled = self.shape.critic_input == CriticInput::Pooled;
        let mut pooled_env = None;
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
            let own = &global[a * d..(a + 1) * d];
            self.actor_in.extend_from_slice(own);
            push_one_hot(&mut self.actor_in, a, n);
            if pooled {
                if pooled_env != Some(k) {
                    self.pool.of(global, d);
                    pooled_env = Some(k);
                }
                self.pool.push_row(a, own, &mut self.pooled_in);
            }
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
        self.with_normalized(obs, Some(live), |this, obs| this.build_inputs_of(obs, live));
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

    /// The critic's values of the rows the last call built. For the concatenating critic each
    /// environment's joint observation goes through the first layer once, not once per agent
    /// (`DenseNet::forward_coded`: the same bits as the rows in full).
    fn critic_values(&self) -> Result<Vec<f64>> {
        if self.shape.critic_input == CriticInput::Pooled {
            let rows = self.pooled_in.len() / self.critic_dim();
            return self.ac.values(&self.pooled_in, rows);
        }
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
        let (critic_obs, critic_one_hot) = match self.shape.critic_input {
            CriticInput::Concat => (
                &self.joint_obs[env * joint..(env + 1) * joint],
                Some((agent, self.shape.agents)),
            ),
            CriticInput::Pooled => {
                let w = self.critic_dim();
                (&self.pooled_in[input * w..(input + 1) * w], None)
            }
        };
        buffer.record(
            key,
            Row {
                actor_obs: &self.actor_in[input * ad..(input + 1) * ad],
                critic_obs,
                critic_one_hot,
                action: &out.actions[row * acd..(row + 1) * acd],
                log_prob: out.log_probs[row],
                value: out.values[row],
            },
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn pooled(agents: usize) -> Mappo {
        built(agents, false)
    }

    fn built(agents: usize, normalize_obs: bool) -> Mappo {
        let shape = MappoShape {
            agents,
            obs_dim: 3,
            action_dim: 1,
            actor_hidden: vec![8],
            critic_hidden: vec![8],
            critic_input: CriticInput::Pooled,
            log_std_init: vec![-1.0],
            state_std: 0,
            normalize_obs,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let device = crate::backend::Backend::Flex.device();
        Mappo::new(shape, &PpoConfig::default(), &mut rng, device, "test").unwrap()
    }

    // The pooled critic's rows are 3·d wide at any N, its values are the network's on those
    // rows, a member's value does not move when its teammates trade places, and the buffer
    // records the same rows.
    #[test]
    fn the_pooled_critic_reads_own_mean_and_max_rows() {
        assert_eq!(pooled(50).critic_dim(), 9);
        let mut m = pooled(4);
        // Two environments; in the second, agent 1 is outside the team (all zeros).
        let obs: Vec<f32> = [
            [0.1, 0.2, 0.3],
            [0.4, -0.5, 0.6],
            [0.7, 0.8, -0.9],
            [-0.2, 0.1, 0.5],
            [0.3, 0.3, 0.3],
            [0.0, 0.0, 0.0],
            [0.9, -0.1, 0.2],
            [0.5, 0.6, 0.7],
        ]
        .concat();
        let values = m.values(&obs, 2).unwrap();
        let mut rows = Vec::new();
        let mut pool = TeamPool::default();
        for k in 0..2 {
            pool.of(&obs[k * 12..(k + 1) * 12], 3);
            for a in 0..4 {
                let own = &obs[k * 12 + a * 3..k * 12 + (a + 1) * 3];
                pool.push_row(a, own, &mut rows);
            }
        }
        assert_eq!(values, m.ac.values(&rows, 8).unwrap());
        let mut swapped = obs.clone();
        for j in 0..3 {
            swapped.swap(3 + j, 6 + j);
        }
        let after = m.values(&swapped, 2).unwrap();
        assert_eq!((after[0], after[3]), (values[0], values[3]));
        let mut buf = m.buffer(2);
        let out = ActOutput {
            actions: vec![0.0; 8],
            log_probs: vec![0.0; 8],
            values: values.clone(),
        };
        m.values(&obs, 2).unwrap();
        m.record(&mut buf, 6, 6, &out);
        assert_eq!(buf.samples.critic_obs, rows[6 * 9..7 * 9]);
    }

    // With the observations normalized, acting folds the live rows into the statistics and the
    // networks read the normalized rows (the buffer records those); evaluation and values read
    // them too but leave the statistics alone.
    #[test]
    fn acting_moves_the_observation_statistics_and_evaluating_does_not() {
        let mut m = built(2, true);
        let obs = [5.0f32, 6.0, 7.0, 9.0, 6.5, 3.0];
        let (mut rng, mut out) = (ChaCha8Rng::seed_from_u64(1), ActOutput::default());
        m.act(&obs, &[true, true], &mut rng, &mut out).unwrap();
        let stats = m.obs_norm.clone().unwrap();
        assert_ne!(stats, ObsNorm::new(3));
        let mut normalized = Vec::new();
        stats.normalize_into(&obs, &mut normalized);
        assert_eq!(m.actor_in[..3], normalized[..3]);
        let mut buf = m.buffer(1);
        m.record(&mut buf, 1, 1, &out);
        // The pooled critic's row: the agent's own, then its one teammate's as mean and max.
        let teammate = &normalized[..3];
        assert_eq!(
            buf.samples.critic_obs,
            [&normalized[3..], teammate, teammate].concat()
        );
        m.act_mean(&obs, 1).unwrap();
        m.values(&obs, 1).unwrap();
        assert_eq!(m.obs_norm, Some(stats));
        assert_eq!(m.actor_in[..3], normalized[..3]);
    }
}
