//! The gradient steps of an agent group: the critics on their TD targets, then the actors on
//! their critics ([`AgentGroup::update`] runs both, then the soft update).

use burn::optim::GradientsParams;
use burn::tensor::{Tensor, TensorData};

use super::group::{AgentGroup, agents_with_rows};
use super::replay::Batch;
use crate::config::maddpg::MaddpgConfig;
use crate::error::Result;
use crate::grad::clip_module_global_norm;
use crate::stats::UpdateStats;

/// One update's batch as tensors, with each agent's count of active rows.
pub(super) struct UpdateData {
    pub(super) obs: Tensor<2>,
    pub(super) actions: Tensor<2>,
    pub(super) mask: Tensor<2>,
    pub(super) active: Vec<f32>,
}

impl UpdateData {
    /// The agents with at least one active row.
    pub(super) fn active_agents(&self) -> impl Iterator<Item = usize> + '_ {
        agents_with_rows(&self.active)
    }
}

/// What the critics' step measured.
pub(super) struct CriticStep {
    pub(super) loss: f64,
    pub(super) norm: f64,
    pub(super) q_mean: Option<f64>,
}

impl AgentGroup {
    /// One gradient step of every critic and then every actor on `b`, then the soft update of
    /// the targets. `episode` goes into error messages.
    pub fn update(&mut self, b: &Batch, cfg: &MaddpgConfig, episode: usize) -> Result<UpdateStats> {
        let y = self.targets(b, cfg.gamma)?;
        let t = self.shape().transition;
        let (n, rows) = (t.agents, b.rows);
        let d = self.device().clone();
        let t2 = |v: &[f32], cols: usize| {
            Tensor::<2>::from_data(TensorData::new(v.to_vec(), [rows, cols]), &d)
        };
        let data = UpdateData {
            obs: t2(&b.obs, n * t.obs_dim),
            actions: t2(&b.actions, n * t.action_dim),
            mask: t2(&b.mask, n),
            active: (0..n)
                .map(|i| (0..rows).map(|r| b.mask[r * n + i]).sum::<f32>())
                .collect(),
        };
        let Some(critic) = self.critic_step(&data, t2(&y, n), cfg, episode)? else {
            return Ok(UpdateStats::default());
        };
        let (actor_loss, actor_norm) = self.actor_step(&data, cfg, episode)?;
        self.check_parameters(episode)?;
        self.soft_update(cfg.tau);
        self.sync_inference();
        Ok(UpdateStats {
            actor_loss,
            critic_loss: critic.loss,
            actor_grad_norm: actor_norm,
            critic_grad_norm: critic.norm,
            q_mean: critic.q_mean,
            ..UpdateStats::default()
        })
    }

    /// Critics: masked mean squared TD error against `y`, one backward pass for all (disjoint
    /// parameters). `None` when no agent is active in the batch.
    pub(super) fn critic_step(
        &mut self,
        data: &UpdateData,
        y: Tensor<2>,
        cfg: &MaddpgConfig,
        episode: usize,
    ) -> Result<Option<CriticStep>> {
        let mut critic_loss: Option<Tensor<1>> = None;
        let mut q_sum: Option<Tensor<1>> = None;
        let inputs =
            self.critic_inputs(data.obs.clone(), data.actions.clone(), data.active_agents());
        for (i, input) in data.active_agents().zip(inputs) {
            let q = self.critics[self.net(i)].forward(input);
            let m_i = data.mask.clone().narrow(1, i, 1);
            let q_mean = (q.clone().detach() * m_i.clone())
                .sum()
                .div_scalar(data.active[i]);
            let err = (q - y.clone().narrow(1, i, 1)).square() * m_i;
            let loss = err.sum().div_scalar(data.active[i]);
            critic_loss = Some(match critic_loss {
                Some(l) => l + loss,
                None => loss,
            });
            q_sum = Some(match q_sum {
                Some(s) => s + q_mean,
                None => q_mean,
            });
        }
        let Some(critic_loss) = critic_loss else {
            return Ok(None);
        };
        let loss = self.read_loss(critic_loss.clone(), "critic", episode)?;
        let agents = data.active_agents().count() as f64;
        let q_mean = q_sum.map(|q| q.into_scalar::<f32>() as f64 / agents);
        let mut grads = critic_loss.backward();
        let mut norm_sum = 0.0;
        let networks = self.critics.len() as f64;
        for i in self.active_nets(&data.active) {
            let g = GradientsParams::from_module(&mut grads, &self.critics[i]);
            let (g, norm) = clip_module_global_norm(g, &self.critics[i], cfg.max_grad_norm);
            self.faults().gradient(norm, "critic", episode)?;
            norm_sum += norm / networks;
            self.critics[i] = self.critic_opts[i].step(cfg.lr_critic, self.critics[i].clone(), g);
        }
        Ok(Some(CriticStep {
            loss,
            norm: norm_sum,
            q_mean,
        }))
    }

    /// The actor loss's regularizer: `action_reg` × the mean squared pre-tanh output `z` over
    /// the `active` rows of `mask` and the action columns; a slice group's first column, the
    /// power, weighted `power_action_reg` instead when that is set.
    fn action_penalty(
        &self,
        z: Tensor<2>,
        mask: Tensor<2>,
        active: f32,
        cfg: &MaddpgConfig,
    ) -> Tensor<1> {
        let dim = self.shape().transition.action_dim;
        let squares = z.square() * mask;
        let mean = |x: Tensor<2>| x.sum().div_scalar(active * dim as f32);
        match cfg.power_action_reg {
            Some(power) if self.shape().power_first => {
                let power_sq = mean(squares.clone().narrow(1, 0, 1));
                let rest = mean(squares.narrow(1, 1, dim - 1));
                power_sq.mul_scalar(power) + rest.mul_scalar(cfg.action_reg)
            }
            _ => mean(squares).mul_scalar(cfg.action_reg),
        }
    }

    /// Actors: each maximizes its own critic with its own action replaced by μ_i(o_i). Returns
    /// the loss and the mean gradient norm.
    pub(super) fn actor_step(
        &mut self,
        data: &UpdateData,
        cfg: &MaddpgConfig,
        episode: usize,
    ) -> Result<(f64, f64)> {
        let t = self.shape().transition;
        let n = t.agents;
        let mut actor_loss: Option<Tensor<1>> = None;
        for i in data.active_agents() {
            let o_i = data.obs.clone().narrow(1, i * t.obs_dim, t.obs_dim);
            let z = self.actors[self.net(i)].forward(o_i.clone());
            let m_i = data.mask.clone().narrow(1, i, 1);
            let a_i = Self::policy_output(self.shape().hard, self.with_prior(z.clone(), o_i))
                * m_i.clone();
            let blocks: Vec<Tensor<2>> = (0..n)
                .map(|j| {
                    if j == i {
                        a_i.clone()
                    } else {
                        data.actions
                            .clone()
                            .narrow(1, j * t.action_dim, t.action_dim)
                    }
                })
                .collect();
            let input = self.critic_input(data.obs.clone(), Tensor::cat(blocks, 1), i);
            let q = self.critics[self.net(i)].forward(input);
            let reg = self.action_penalty(z, m_i.clone(), data.active[i], cfg);
            let loss = (q * m_i).sum().div_scalar(-data.active[i]) + reg;
            actor_loss = Some(match actor_loss {
                Some(l) => l + loss,
                None => loss,
            });
        }
        let Some(actor_loss) = actor_loss else {
            return Ok((0.0, 0.0));
        };
        let loss = self.read_loss(actor_loss.clone(), "actor", episode)?;
        let mut grads = actor_loss.backward();
        let mut norm_sum = 0.0;
        let networks = self.actors.len() as f64;
        for i in self.active_nets(&data.active) {
            let g = GradientsParams::from_module(&mut grads, &self.actors[i]);
            let (g, norm) = clip_module_global_norm(g, &self.actors[i], cfg.max_grad_norm);
            self.faults().gradient(norm, "actor", episode)?;
            norm_sum += norm / networks;
            self.actors[i] = self.actor_opts[i].step(cfg.lr_actor, self.actors[i].clone(), g);
        }
        Ok((loss, norm_sum))
    }
}

#[cfg(test)]
mod tests {
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    use super::*;
    use crate::backend::Backend;
    use crate::maddpg::group::GroupShape;
    use crate::maddpg::replay::TransitionShape;

    fn slice_group(power_first: bool) -> AgentGroup {
        let shape = GroupShape {
            transition: TransitionShape {
                agents: 1,
                obs_dim: 1,
                action_dim: 4,
            },
            actor_hidden: vec![4],
            critic_hidden: vec![4],
            hard: false,
            prior_logit: 0.0,
            shared: false,
            power_first,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        AgentGroup::new(shape, &mut rng, Backend::Flex.device(), "test")
    }

    #[test]
    fn the_power_column_is_regularized_apart_when_asked() {
        let d = Backend::Flex.device();
        let z = || {
            let v = vec![1.0f32, 2.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0];
            Tensor::<2>::from_data(TensorData::new(v, [2, 4]), &d)
        };
        // Row 1 is masked out: only row 0's squares (1, 4, 0, 0) count, over 1 row × 4 columns.
        let mask = || Tensor::<2>::from_data(TensorData::new(vec![1.0f32, 0.0], [2, 1]), &d);
        let cfg = |power_action_reg| MaddpgConfig {
            action_reg: 2.0,
            power_action_reg,
            ..MaddpgConfig::default()
        };
        let penalty = |g: &AgentGroup, c: &MaddpgConfig| {
            g.action_penalty(z(), mask(), 1.0, c).into_scalar::<f32>()
        };
        let slice = slice_group(true);
        assert!((penalty(&slice, &cfg(None)) - 2.0 * 5.0 / 4.0).abs() < 1e-6);
        assert!((penalty(&slice, &cfg(Some(0.1))) - (0.1 * 1.0 + 2.0 * 4.0) / 4.0).abs() < 1e-6);
        // A group whose first column is not the power (the slot level) ignores the weight.
        let other = slice_group(false);
        assert!((penalty(&other, &cfg(Some(0.1))) - 2.0 * 5.0 / 4.0).abs() < 1e-6);
    }
}
