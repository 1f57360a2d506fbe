//! The minibatch's shards: its rows split into [`SHARDS`] runs of consecutive rows whose
//! forward passes, losses and backward passes run apart (on two threads when the run has two)
//! and are summed in shard order, so that the result does not depend on the thread count.

use super::PpoConfig;
use super::heads::{self, ActorTerms, Head, HeadPass};
use super::minibatch::{Minibatch, Rows, fill_minibatch};
use crate::buffer::Samples;
use crate::nets::{Activations, DenseNet};

/// A minibatch's rows are split into this many shards of consecutive rows, whose gradients are
/// computed apart, on as many threads as the run has (up to this many), and summed in shard
/// order: the result does not depend on the number of threads.
pub const SHARDS: usize = 2;

/// One shard's working buffers and results, kept from minibatch to minibatch so that the
/// update does not allocate.
#[derive(Debug, Clone, Default)]
pub(super) struct Shard {
    pub(super) actor: Activations,
    pub(super) critic: Activations,
    pub(super) d_output: Vec<f32>,
    pub(super) d_value: Vec<f32>,
    pub(super) scratch: Vec<f32>,
    pub(super) actor_share: ActorShare,
    pub(super) critic_share: CriticShare,
}

/// A shard's part of the actor's step: the gradients of its loss (network and head) and its
/// terms.
#[derive(Debug, Clone, Default)]
pub(super) struct ActorShare {
    pub(super) grads: Vec<f32>,
    pub(super) d_head: Vec<f32>,
    pub(super) terms: ActorTerms,
}

impl ActorShare {
    /// Adds the second shard's part (`other`) to this, the first's, then the head's terms that
    /// do not depend on the rows.
    pub(super) fn add<H: Head>(&mut self, other: &ActorShare, head: &H, cfg: &PpoConfig) {
        add_into(&mut self.grads, &other.grads);
        add_into(&mut self.d_head, &other.d_head);
        self.terms = self.terms.plus(other.terms);
        head.shared_terms(cfg, &mut self.terms, &mut self.d_head);
    }
}

/// A shard's part of the critic's step: the gradients of its weighted value loss, and the loss.
#[derive(Debug, Clone, Default)]
pub(super) struct CriticShare {
    pub(super) grads: Vec<f32>,
    pub(super) loss: f64,
}

impl CriticShare {
    /// Adds the second shard's part (`other`) to this, the first's.
    pub(super) fn add(&mut self, other: &CriticShare) {
        add_into(&mut self.grads, &other.grads);
        self.loss += other.loss;
    }
}

impl Shard {
    /// Forward passes, losses and backward passes on rows `mb` (of a minibatch of `active` real
    /// rows): this shard's part of the actor's terms, of the value loss and of every gradient.
    pub(super) fn run<H: Head>(
        &mut self,
        nets: (&DenseNet, &H, &DenseNet, usize),
        mb: &Rows<'_>,
        cfg: &PpoConfig,
        active: f64,
    ) {
        let (actor, head, critic, actor_rows) = nets;
        let (a, c) = (&mut self.actor_share, &mut self.critic_share);
        a.grads.resize(actor.params.len(), 0.0);
        c.grads.resize(critic.params.len(), 0.0);
        a.d_head.resize(head.params().len(), 0.0);
        if mb.rows == 0 {
            a.grads.fill(0.0);
            c.grads.fill(0.0);
            a.d_head.fill(0.0);
            a.terms = ActorTerms::default();
            c.loss = 0.0;
            return;
        }
        actor.forward(mb.actor_obs, mb.rows * actor_rows, &mut self.actor);
        self.d_output
            .resize(mb.rows * actor_rows * actor.output_dim(), 0.0);
        self.actor_share.terms = head.terms(HeadPass {
            mb,
            cfg,
            active,
            output: self.actor.output(),
            scratch: &mut self.scratch,
            d_output: &mut self.d_output,
            d_params: &mut self.actor_share.d_head,
        });
        critic.forward(mb.critic_obs, mb.rows, &mut self.critic);
        self.d_value.resize(mb.rows, 0.0);
        self.critic_share.loss = heads::value(
            self.critic.output(),
            mb,
            cfg.value_clip,
            active,
            &mut self.d_value,
        );
        let value_coef = cfg.value_coef as f32;
        self.d_value.iter_mut().for_each(|d| *d *= value_coef);
        actor.backward(
            mb.actor_obs,
            &mut self.actor,
            &self.d_output,
            &mut self.actor_share.grads,
        );
        critic.backward(
            mb.critic_obs,
            &mut self.critic,
            &self.d_value,
            &mut self.critic_share.grads,
        );
    }
}

/// Adds `from` to `to`, element by element.
pub(super) fn add_into(to: &mut [f32], from: &[f32]) {
    to.iter_mut().zip(from).for_each(|(t, f)| *t += f);
}

/// One network's loss and gradient norm (before clipping) in a minibatch step.
#[derive(Debug, Clone, Copy)]
pub(super) struct Applied {
    pub(super) loss: f64,
    pub(super) norm: f64,
}

impl Applied {
    /// Whether the step was taken: loss and norm both finite.
    pub(super) fn finite(&self) -> bool {
        self.loss.is_finite() && self.norm.is_finite()
    }
}

/// The shards' row ranges of a minibatch of `rows` rows: consecutive, the first ones one row
/// longer when `rows` does not divide.
pub(super) fn shard_ranges(rows: usize) -> [std::ops::Range<usize>; SHARDS] {
    let mut start = 0;
    std::array::from_fn(|i| {
        let len = rows / SHARDS + usize::from(i < rows % SHARDS);
        let r = start..start + len;
        start += len;
        r
    })
}

/// Where a minibatch's rows come from.
pub(super) enum Source<'a> {
    /// Already gathered into one minibatch (padding rows allowed).
    Filled(&'a Minibatch),
    /// Rows of the samples, which each shard gathers for itself, in parallel like its passes.
    Gather(Gather<'a>),
}

/// The rows `idx` of `samples`, with the advantages, normalized returns and old values of
/// every sample: what [`fill_minibatch`] copies.
pub(super) struct Gather<'a> {
    pub(super) samples: &'a Samples,
    pub(super) idx: &'a [usize],
    pub(super) adv: &'a [f64],
    pub(super) returns: &'a [f32],
    pub(super) old_values: &'a [f32],
}

impl Source<'_> {
    /// Rows in the minibatch, padding included.
    pub(super) fn rows(&self) -> usize {
        match self {
            Source::Filled(mb) => mb.rows,
            Source::Gather(g) => g.idx.len(),
        }
    }

    /// Real rows (at least 1): the losses' divisor.
    pub(super) fn active(&self) -> f64 {
        match self {
            Source::Filled(mb) => mb.mask.iter().map(|&m| m as f64).sum::<f64>().max(1.0),
            Source::Gather(g) => (g.idx.len() as f64).max(1.0),
        }
    }

    /// Rows `range` of the minibatch, gathered into `buffer` if they still have to be.
    pub(super) fn rows_of<'s>(
        &'s self,
        range: std::ops::Range<usize>,
        buffer: &'s mut Minibatch,
    ) -> Rows<'s> {
        match self {
            Source::Filled(mb) => mb.slice(range),
            Source::Gather(g) => {
                let idx = &g.idx[range];
                fill_minibatch(buffer, g.samples, idx, g.adv, g.returns, g.old_values);
                buffer.all()
            }
        }
    }
}
