//! The gradient steps of an agent group: the critics on their TD targets, then the actors on
//! their critics ([`AgentGroup::update`] runs both, then the soft update).

use burn::optim::GradientsParams;
use burn::tensor::{Tensor, TensorData};

use super::config::MaddpgConfig;
use super::group::AgentGroup;
use super::replay::Batch;
use crate::error::Result;
use crate::grad::clip_global_norm;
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
        (0..self.active.len()).filter(|&i| self.active[i] > 0.0)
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
        let n = self.shape().transition.agents;
        let input = Tensor::cat(vec![data.obs.clone(), data.actions.clone()], 1);
        let mut critic_loss: Option<Tensor<1>> = None;
        let mut q_sum: Option<Tensor<1>> = None;
        for i in data.active_agents() {
            let q = self.critics[i].forward(input.clone());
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
        for i in data.active_agents() {
            let g = GradientsParams::from_module(&mut grads, &self.critics[i]);
            let (g, norm) = clip_global_norm(g, &self.critics[i], cfg.max_grad_norm);
            self.faults().gradient(norm, "critic", episode)?;
            norm_sum += norm / n as f64;
            self.critics[i] = self.critic_opts[i].step(cfg.lr_critic, self.critics[i].clone(), g);
        }
        Ok(Some(CriticStep {
            loss,
            norm: norm_sum,
            q_mean,
        }))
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
            let z = self.actors[i].forward(o_i.clone());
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
            let q = self.critics[i].forward(Tensor::cat(
                vec![data.obs.clone(), Tensor::cat(blocks, 1)],
                1,
            ));
            let reg = (z.square() * m_i.clone())
                .sum()
                .div_scalar(data.active[i] * t.action_dim as f32);
            let loss = (q * m_i).sum().div_scalar(-data.active[i]) + reg.mul_scalar(cfg.action_reg);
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
        for i in data.active_agents() {
            let g = GradientsParams::from_module(&mut grads, &self.actors[i]);
            let (g, norm) = clip_global_norm(g, &self.actors[i], cfg.max_grad_norm);
            self.faults().gradient(norm, "actor", episode)?;
            norm_sum += norm / n as f64;
            self.actors[i] = self.actor_opts[i].step(cfg.lr_actor, self.actors[i].clone(), g);
        }
        Ok((loss, norm_sum))
    }
}
