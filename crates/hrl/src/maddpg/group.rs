//! One MADDPG learner over one decision timescale (Lowe et al., 2017): a deterministic tanh
//! actor per agent over its own observation, a centralized Q-critic per agent over every
//! agent's observation and action, target copies of both that follow by soft updates, Adam per
//! network and global-norm gradient clipping per network.
//!
//! With `hard` outputs (the participation decision) an actor's forward value is the sign of its
//! tanh output, ±1, and its gradient is that of the tanh (the straight-through estimator).
//! Agents masked out of a transition contribute zero actions to every critic input and no rows
//! to their own losses.
//!
//! With `shared` networks one actor and one critic serve every agent (parameter sharing, as
//! for homogeneous agents in EPyMARL's MADDPG): agent i's critic input is the joint observation
//! and action with agent i's blocks moved to the front, so the one critic knows whose value it
//! gives, and every agent's rows train the same two networks.

use burn::module::{Module, ModuleMapper, ModuleVisitor, Param};
use burn::optim::{AdamConfig, ModuleOptimizer};
use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;

use crate::error::Result;
use crate::grad::Faults;
use crate::nets::{Mlp, POLICY_HEAD_GAIN, VALUE_HEAD_GAIN, offset_towards_prior};
use crate::tensor_io::read_f32;

use super::replay::{Batch, TransitionShape};

/// The sizes of one group.
#[derive(Debug, Clone, PartialEq)]
pub struct GroupShape {
    /// Agents, observation and action widths.
    pub transition: TransitionShape,
    /// Hidden widths of each actor.
    pub actor_hidden: Vec<usize>,
    /// Hidden widths of each critic.
    pub critic_hidden: Vec<usize>,
    /// Whether the actions are hard ±1 decisions (straight-through).
    pub hard: bool,
    /// Offset of each actor's pre-tanh output towards a prior's choice (0: no prior). When
    /// positive, an agent's last observation column holds the prior's choice (0/1) and its
    /// output is `tanh(z + prior_logit·(2·prior − 1))`, z the network's.
    pub prior_logit: f64,
    /// One actor and one critic for all agents (see the module's doc), instead of one each.
    pub shared: bool,
    /// Whether the first action column is the transmit power (the slice level), which
    /// `MaddpgConfig::power_action_reg` weighs apart.
    pub power_first: bool,
}

/// Actors, critics, their targets and optimizers for N agents.
#[derive(Clone)]
pub struct AgentGroup {
    /// Each agent's actor (autodiff device); one for all with shared networks.
    pub actors: Vec<Mlp>,
    /// Each agent's centralized critic (autodiff device); one for all with shared networks.
    pub critics: Vec<Mlp>,
    /// Target actors (inference device).
    pub target_actors: Vec<Mlp>,
    /// Target critics (inference device).
    pub target_critics: Vec<Mlp>,
    /// Adam of each actor.
    pub actor_opts: Vec<ModuleOptimizer>,
    /// Adam of each critic.
    pub critic_opts: Vec<ModuleOptimizer>,
    infer_actors: Vec<Mlp>,
    shape: GroupShape,
    device: Device,
    level: &'static str,
}

impl AgentGroup {
    /// Fresh networks drawn from `rng` on the autodiff `device`; the targets start equal to
    /// them. `level` names the group in error messages.
    pub fn new(shape: GroupShape, rng: &mut impl Rng, device: Device, level: &'static str) -> Self {
        let t = shape.transition;
        let critic_in = t.agents * (t.obs_dim + t.action_dim);
        let networks = if shape.shared { 1 } else { t.agents };
        let actors: Vec<Mlp> = (0..networks)
            .map(|_| {
                let h = &shape.actor_hidden;
                Mlp::new(t.obs_dim, h, t.action_dim, POLICY_HEAD_GAIN, rng, &device)
            })
            .collect();
        let critics: Vec<Mlp> = (0..networks)
            .map(|_| {
                Mlp::new(
                    critic_in,
                    &shape.critic_hidden,
                    1,
                    VALUE_HEAD_GAIN,
                    rng,
                    &device,
                )
            })
            .collect();
        let adam = AdamConfig::new().init();
        Self {
            target_actors: actors.iter().map(|m| m.valid()).collect(),
            target_critics: critics.iter().map(|m| m.valid()).collect(),
            infer_actors: actors.iter().map(|m| m.valid()).collect(),
            actor_opts: vec![adam.clone(); networks],
            critic_opts: vec![adam; networks],
            actors,
            critics,
            shape,
            device,
            level,
        }
    }

    /// The group's sizes.
    pub fn shape(&self) -> &GroupShape {
        &self.shape
    }

    /// The index of agent `agent`'s actor and critic: 0 for all with shared networks.
    pub(super) fn net(&self, agent: usize) -> usize {
        if self.shape.shared { 0 } else { agent }
    }

    /// The networks that have an active agent in `active` (each agent's count of active rows).
    pub(super) fn active_nets(&self, active: &[f32]) -> Vec<usize> {
        let mut nets: Vec<usize> = agents_with_rows(active).map(|i| self.net(i)).collect();
        nets.dedup();
        nets
    }

    /// Agent `agent`'s critic input from the joint observations and actions (`rows × N·obs_dim`
    /// and `rows × N·action_dim`): both side by side, with shared networks each in the agent's
    /// own order (its block first, the others in index order after it).
    pub(super) fn critic_input(
        &self,
        obs: Tensor<2>,
        actions: Tensor<2>,
        agent: usize,
    ) -> Tensor<2> {
        if !self.shape.shared {
            return Tensor::cat(vec![obs, actions], 1);
        }
        let t = self.shape.transition;
        Tensor::cat(
            vec![
                own_first(obs, agent, t.obs_dim, t.agents),
                own_first(actions, agent, t.action_dim, t.agents),
            ],
            1,
        )
    }

    /// The critic inputs of `agents` (each as [`critic_input`](Self::critic_input)), the
    /// joint input concatenated once when every agent's is the same.
    pub(super) fn critic_inputs(
        &self,
        obs: Tensor<2>,
        actions: Tensor<2>,
        agents: impl Iterator<Item = usize>,
    ) -> Vec<Tensor<2>> {
        if self.shape.shared {
            return agents
                .map(|i| self.critic_input(obs.clone(), actions.clone(), i))
                .collect();
        }
        let joint = Tensor::cat(vec![obs, actions], 1);
        agents.map(|_| joint.clone()).collect()
    }

    /// The autodiff device the networks live on.
    pub(super) fn device(&self) -> &Device {
        &self.device
    }

    /// The inference device.
    fn inner(&self) -> Device {
        self.device.clone().inner()
    }

    /// Refreshes the inference copies of the actors (after an update or a load).
    pub fn sync_inference(&mut self) {
        self.infer_actors = self.actors.iter().map(|m| m.valid()).collect();
    }

    /// Agent `agent`'s deterministic outputs for `rows` observations (`rows × obs_dim`): tanh
    /// values in (−1, 1), before any thresholding.
    pub fn act(&self, agent: usize, obs: &[f32], rows: usize) -> Result<Vec<f32>> {
        let od = self.shape.transition.obs_dim;
        let x = Tensor::<2>::from_data(TensorData::new(obs.to_vec(), [rows, od]), &self.inner());
        let z = self.infer_actors[self.net(agent)].forward(x.clone());
        read_f32(self.with_prior(z, x).tanh(), "MADDPG action")
    }

    /// The pre-tanh output `z` of an actor on `obs` with the prior's offset added (see
    /// [`GroupShape::prior_logit`]); `z` itself without a prior.
    pub(super) fn with_prior(&self, z: Tensor<2>, obs: Tensor<2>) -> Tensor<2> {
        let g = self.shape.prior_logit;
        if g == 0.0 {
            return z;
        }
        offset_towards_prior(z, obs, g)
    }

    /// A policy's action from its pre-tanh output `z`: tanh, or for hard groups its sign with
    /// the tanh's gradient (straight-through).
    pub(super) fn policy_output(hard: bool, z: Tensor<2>) -> Tensor<2> {
        let a = z.tanh();
        if hard {
            let sign = a.clone().sign().detach();
            a.clone() + (sign - a.detach())
        } else {
            a
        }
    }

    /// The TD targets `y_i = r_i + γ · not_done · Q'_i(s', μ'(o'))` of every agent for `b`,
    /// `rows × N`, with the target actors' next actions zeroed for agents masked out.
    pub fn targets(&self, b: &Batch, gamma: f64) -> Result<Vec<f32>> {
        let t = self.shape.transition;
        let (n, rows) = (t.agents, b.rows);
        let d = self.inner();
        let next_obs = Tensor::<2>::from_data(
            TensorData::new(b.next_obs.clone(), [rows, n * t.obs_dim]),
            &d,
        );
        let mask = Tensor::<2>::from_data(TensorData::new(b.mask.clone(), [rows, n]), &d);
        let next_actions: Vec<Tensor<2>> = (0..n)
            .map(|j| {
                let o = next_obs.clone().narrow(1, j * t.obs_dim, t.obs_dim);
                let z = self.with_prior(self.target_actors[self.net(j)].forward(o.clone()), o);
                let a = Self::policy_output(self.shape.hard, z);
                a * mask.clone().narrow(1, j, 1)
            })
            .collect();
        let next_actions = Tensor::cat(next_actions, 1);
        let q_next: Vec<Tensor<2>> = self
            .critic_inputs(next_obs, next_actions, 0..n)
            .into_iter()
            .enumerate()
            .map(|(i, input)| self.target_critics[self.net(i)].forward(input))
            .collect();
        let q_next = Tensor::cat(q_next, 1);
        let r = Tensor::<2>::from_data(TensorData::new(b.rewards.clone(), [rows, n]), &d);
        let not_done = Tensor::<2>::from_data(TensorData::new(b.not_done.clone(), [rows, 1]), &d);
        read_f32(r + q_next * not_done.mul_scalar(gamma), "MADDPG TD targets")
    }

    /// Reads a scalar loss back, failing on NaN or infinity.
    pub(super) fn read_loss(
        &self,
        loss: Tensor<1>,
        network: &'static str,
        episode: usize,
    ) -> Result<f64> {
        let v = loss.detach().into_scalar::<f32>() as f64;
        self.faults().loss(v, network, episode)
    }

    pub(super) fn check_parameters(&self, episode: usize) -> Result<()> {
        let faults = self.faults();
        for actor in &self.actors {
            faults.parameters(actor, "actor", episode)?;
        }
        for critic in &self.critics {
            faults.parameters(critic, "critic", episode)?;
        }
        Ok(())
    }

    /// This group's error reporter.
    pub(super) fn faults(&self) -> Faults {
        Faults { level: self.level }
    }

    /// θ' ← τ θ + (1 − τ) θ' for every target network.
    pub fn soft_update(&mut self, tau: f64) {
        for (target, online) in self.target_actors.iter_mut().zip(&self.actors) {
            *target = blend(target.clone(), &online.valid(), tau);
        }
        for (target, online) in self.target_critics.iter_mut().zip(&self.critics) {
            *target = blend(target.clone(), &online.valid(), tau);
        }
    }
}

/// The agents with at least one active row in `active` (each agent's count of active rows).
pub(super) fn agents_with_rows(active: &[f32]) -> impl Iterator<Item = usize> + '_ {
    (0..active.len()).filter(|&i| active[i] > 0.0)
}

/// The `n` blocks of `width` columns of `x` with block `first` moved to the front.
fn own_first(x: Tensor<2>, first: usize, width: usize, n: usize) -> Tensor<2> {
    let order = std::iter::once(first).chain((0..n).filter(|&j| j != first));
    Tensor::cat(
        order
            .map(|j| x.clone().narrow(1, j * width, width))
            .collect(),
        1,
    )
}

/// Collects a module's float parameters, flattened, in visiting order.
struct Flatten(Vec<Tensor<1>>);

impl ModuleVisitor for Flatten {
    fn visit_float<const D: usize>(&mut self, param: &Param<Tensor<D>>) {
        self.0.push(param.val().flatten(0, D - 1));
    }
}

/// Replaces each float parameter `p'` by `τ p + (1 − τ) p'`, taking `p` in visiting order.
struct Blend {
    online: std::vec::IntoIter<Tensor<1>>,
    tau: f64,
}

impl ModuleMapper for Blend {
    fn map_float<const D: usize>(&mut self, param: Param<Tensor<D>>) -> Param<Tensor<D>> {
        let Some(online) = self.online.next() else {
            return param;
        };
        let tau = self.tau;
        param.map(|target| {
            let shape = target.shape();
            target.mul_scalar(1.0 - tau) + online.reshape(shape).mul_scalar(tau)
        })
    }
}

/// `target` moved a fraction `tau` of the way to `online` (both on the same device, same
/// architecture).
fn blend<M: Module>(target: M, online: &M, tau: f64) -> M {
    let mut flat = Flatten(Vec::new());
    online.visit(&mut flat);
    target.map(&mut Blend {
        online: flat.0.into_iter(),
        tau,
    })
}

#[cfg(test)]
mod tests {
    use burn::nn::Linear;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::backend::Backend;

    fn params<M: Module>(m: &M) -> Vec<f32> {
        let mut flat = Flatten(Vec::new());
        m.visit(&mut flat);
        flat.0
            .into_iter()
            .flat_map(|t| t.into_data().try_to_vec::<f32>().unwrap())
            .collect()
    }

    fn group(agents: usize, hidden: &[usize]) -> AgentGroup {
        let shape = GroupShape {
            transition: TransitionShape {
                agents,
                obs_dim: 1,
                action_dim: 1,
            },
            actor_hidden: hidden.to_vec(),
            critic_hidden: hidden.to_vec(),
            hard: false,
            prior_logit: 0.0,
            shared: false,
            power_first: false,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        AgentGroup::new(shape, &mut rng, Backend::Flex.device(), "test")
    }

    #[test]
    fn soft_update_moves_targets_a_fraction_tau() {
        let mut g = group(2, &[4]);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let d = Backend::Flex.device();
        let other = Mlp::new(2 * 2, &[4], 1, 1.0, &mut rng, &d);
        g.critics[1] = other;
        let (before, online) = (params(&g.target_critics[1]), params(&g.critics[1]));
        assert_ne!(before, online);
        g.soft_update(0.25);
        let after = params(&g.target_critics[1]);
        for ((a, b), o) in after.iter().zip(&before).zip(&online) {
            assert!((a - (0.25 * o + 0.75 * b)).abs() < 1e-6);
        }
        // τ = 1 copies, τ = 0 keeps.
        g.soft_update(1.0);
        assert_eq!(params(&g.target_critics[1]), online);
        let kept = params(&g.target_actors[0]);
        g.soft_update(0.0);
        assert_eq!(params(&g.target_actors[0]), kept);
    }

    /// A linear layer with the given weight (`[d_in, d_out]`, row-major) and bias.
    fn linear(w: Vec<f32>, d_in: usize, bias: Vec<f32>, d: &Device) -> Linear {
        let d_out = bias.len();
        Linear {
            weight: Param::from_tensor(Tensor::from_data(TensorData::new(w, [d_in, d_out]), d)),
            bias: Some(Param::from_tensor(Tensor::from_data(
                TensorData::new(bias, [d_out]),
                d,
            ))),
        }
    }

    #[test]
    fn targets_match_a_hand_worked_case() {
        // Two agents, one observation and one action each. Target actors: a' = tanh(atanh(0.5))
        // = 0.5 whatever the observation. Target critics (linear over [o1, o2, a1, a2]):
        // Q'_1 = a1 + a2 + 0.5, Q'_2 = 2 o1 + 0.
        let mut g = group(2, &[]);
        let d = Backend::Flex.device().inner();
        let c = 0.5f32.atanh();
        g.target_actors = vec![Mlp::from_layers(vec![linear(vec![0.0], 1, vec![c], &d)]); 2];
        g.target_critics = vec![
            Mlp::from_layers(vec![linear(vec![0.0, 0.0, 1.0, 1.0], 4, vec![0.5], &d)]),
            Mlp::from_layers(vec![linear(vec![2.0, 0.0, 0.0, 0.0], 4, vec![0.0], &d)]),
        ];
        let b = Batch {
            rows: 3,
            obs: vec![0.0; 6],
            actions: vec![0.0; 6],
            rewards: vec![1.0, 1.0, 1.0, -1.0, 1.0, 1.0],
            next_obs: vec![0.3, 0.0, 0.3, 0.0, 0.3, 0.0],
            // Row 0: both take part. Row 1: agent 2 masked out. Row 2: terminal.
            mask: vec![1.0, 1.0, 1.0, 0.0, 1.0, 1.0],
            not_done: vec![1.0, 1.0, 0.0],
        };
        let y = g.targets(&b, 0.9).unwrap();
        // Row 0: y1 = 1 + 0.9·(0.5 + 0.5 + 0.5) = 2.35, y2 = 1 + 0.9·0.6 = 1.54.
        // Row 1: a2' masked to 0: y1 = 1 + 0.9·(0.5 + 0.5) = 1.9; y2 = −1 + 0.54 = −0.46.
        // Row 2: terminal: y = r.
        let want = [2.35, 1.54, 1.9, -0.46, 1.0, 1.0];
        for (got, want) in y.iter().zip(want) {
            assert!((got - want).abs() < 1e-5, "{y:?}");
        }
    }

    fn row(x: Tensor<2>) -> Vec<f32> {
        read_f32(x, "test tensor").unwrap()
    }

    #[test]
    fn shared_networks_are_one_actor_and_one_critic_fed_in_each_agents_order() {
        let g = group(3, &[4]);
        let own = g.critic_input(obs3(), act3(), 2);
        assert_eq!(g.actors.len(), 3);
        // Networks of their own: every agent's critic sees the joint input as stored.
        assert_eq!(row(own), vec![1.0, 2.0, 3.0, 10.0, 20.0, 30.0]);
        let shape = GroupShape {
            shared: true,
            ..g.shape.clone()
        };
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let shared = AgentGroup::new(shape, &mut rng, Backend::Flex.device(), "test");
        assert_eq!((shared.actors.len(), shared.critics.len()), (1, 1));
        assert_eq!((shared.net(0), shared.net(2)), (0, 0));
        // Shared: the agent's own blocks first, the others in index order.
        assert_eq!(
            row(shared.critic_input(obs3(), act3(), 0)),
            vec![1.0, 2.0, 3.0, 10.0, 20.0, 30.0]
        );
        assert_eq!(
            row(shared.critic_input(obs3(), act3(), 1)),
            vec![2.0, 1.0, 3.0, 20.0, 10.0, 30.0]
        );
        assert_eq!(
            row(shared.critic_input(obs3(), act3(), 2)),
            vec![3.0, 1.0, 2.0, 30.0, 10.0, 20.0]
        );
        assert_eq!(shared.active_nets(&[0.0, 4.0, 1.0]), vec![0]);
        assert!(shared.active_nets(&[0.0, 0.0, 0.0]).is_empty());
        assert_eq!(g.active_nets(&[2.0, 0.0, 1.0]), vec![0, 2]);
    }

    /// One row of three agents' observations (width 1) and of their actions (width 1).
    fn obs3() -> Tensor<2> {
        Tensor::from_data(
            TensorData::new(vec![1.0f32, 2.0, 3.0], [1, 3]),
            &Backend::Flex.device(),
        )
    }

    fn act3() -> Tensor<2> {
        Tensor::from_data(
            TensorData::new(vec![10.0f32, 20.0, 30.0], [1, 3]),
            &Backend::Flex.device(),
        )
    }

    #[test]
    fn hard_outputs_are_signs_with_the_tanh_gradient() {
        let d = Backend::Flex.device();
        let z =
            Tensor::<2>::from_data(TensorData::new(vec![0.3f32, -2.0], [2, 1]), &d).require_grad();
        let a = AgentGroup::policy_output(true, z.clone());
        assert_eq!(row(a.clone()), vec![1.0, -1.0]);
        let grads = a.sum().backward();
        let g = z
            .grad(&grads)
            .unwrap()
            .into_data()
            .try_to_vec::<f32>()
            .unwrap();
        // d tanh(z)/dz = 1 − tanh²(z)
        assert!((g[0] - (1.0 - 0.3f32.tanh().powi(2))).abs() < 1e-6);
        assert!((g[1] - (1.0 - 2.0f32.tanh().powi(2))).abs() < 1e-6);
    }
}
