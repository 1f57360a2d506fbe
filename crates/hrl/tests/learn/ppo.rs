//! Learning tests: each learner must solve a small task that a broken learner cannot.
//! Deterministic under fixed seeds; sized to run in seconds in a test build.

use hrl::backend::Backend;
use hrl::buffer::{Row, TrajectoryBuffer, Widths};
use hrl::critic_input::CriticInput;
use hrl::dist;
use hrl::mappo::{ActOutput, Mappo, MappoShape};
use hrl::nets::{BernoulliActor, Critic, GaussianActor};
use hrl::ppo::{ActorCritic, PpoConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn test_cfg(minibatch: usize, epochs: usize) -> PpoConfig {
    PpoConfig {
        lr_actor: 3e-3,
        lr_critic: 3e-3,
        entropy_coef: 0.0,
        minibatch,
        epochs,
        ..PpoConfig::default()
    }
}

/// Whether the learner is handed the true advantages or their negation (a broken learner).
#[derive(Clone, Copy, PartialEq)]
enum Advantages {
    True,
    Negated,
}

impl Advantages {
    /// Hands `adv` to the learner as they are, or negated.
    fn apply(self, adv: &mut [f64]) {
        if self == Advantages::Negated {
            adv.iter_mut().for_each(|a| *a = -*a);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// (a) PPO with the Gaussian head: steer a point in the plane to a fixed target.

const STEPS: usize = 12;
const TARGET: [f32; 2] = [0.6, -0.4];

fn reach_step(p: &mut [f32; 2], a: &[f32]) -> f64 {
    for i in 0..2 {
        p[i] = (p[i] + 0.25 * a[i].clamp(-1.0, 1.0)).clamp(-1.5, 1.5);
    }
    -(((p[0] - TARGET[0]).powi(2) + (p[1] - TARGET[1]).powi(2)).sqrt() as f64)
}

/// Mean return of the deterministic (mean) policy over fixed starts.
fn reach_eval(ac: &ActorCritic<GaussianActor>) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(999);
    let mut total = 0.0;
    for _ in 0..32 {
        let mut p = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
        for _ in 0..STEPS {
            let (mean, _) = ac.mean_action(&p, 1).unwrap();
            total += reach_step(&mut p, &mean);
        }
    }
    total / 32.0
}

fn train_reach(advantages: Advantages) -> (f64, f64) {
    let device = Backend::Flex.device();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let cfg = test_cfg(256, 4);
    let actor = GaussianActor::new(2, &[32, 32], &[-0.7; 2], &mut rng, &device);
    let critic = Critic::new(2, &[32, 32], &mut rng, &device);
    let mut ac = ActorCritic::new(actor, critic, &cfg, device, "test").unwrap();
    let before = reach_eval(&ac);
    let envs = 32;
    let mut buf = TrajectoryBuffer::new(
        envs,
        Widths {
            actor: 2,
            critic: 2,
            action: 2,
        },
    );
    let (mut actions, mut logp) = (Vec::new(), Vec::new());
    for iter in 0..40 {
        buf.clear();
        let mut pos: Vec<[f32; 2]> = (0..envs)
            .map(|_| [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)])
            .collect();
        for _ in 0..STEPS {
            let obs: Vec<f32> = pos.iter().flatten().copied().collect();
            ac.sample(&obs, envs, &mut rng, &mut actions, &mut logp)
                .unwrap();
            let values = ac.values(&obs, envs).unwrap();
            for k in 0..envs {
                let o = &obs[2 * k..2 * k + 2];
                let a = &actions[2 * k..2 * k + 2];
                buf.record(
                    k,
                    Row {
                        actor_obs: o,
                        critic_obs: o,
                        critic_one_hot: None,
                        action: a,
                        log_prob: logp[k],
                        value: values[k],
                    },
                );
                let r = reach_step(&mut pos[k], a);
                buf.reward(k, r);
            }
        }
        let obs: Vec<f32> = pos.iter().flatten().copied().collect();
        let last = ac.values(&obs, envs).unwrap();
        for (k, v) in last.into_iter().enumerate() {
            buf.finish(k, false, v, 0.95, 0.95);
        }
        advantages.apply(&mut buf.samples.advantage);
        ac.train(&buf.samples, &cfg, &mut rng, iter).unwrap();
    }
    (before, reach_eval(&ac))
}

#[test]
fn learn_gaussian_ppo_reaches_the_target() {
    let (before, after) = train_reach(Advantages::True);
    // The initial policy (mean ≈ 0, it barely moves) scores about −11.5 per episode from these
    // starts; the trained one about −1.6 (flying straight in and stopping on the target).
    assert!(
        after > -4.0 && after > before + 4.0,
        "before {before:.3}, after {after:.3}"
    );
}

#[test]
fn learn_gaussian_ppo_fails_with_a_broken_advantage_sign() {
    let (before, after) = train_reach(Advantages::Negated);
    assert!(
        after < before,
        "a sign-flipped learner must not improve: {before:.3} → {after:.3}"
    );
}

// ---------------------------------------------------------------------------------------------
// (b) The Bernoulli selector on a combinatorial bandit: 5 items, the best subset is {0, 2, 3}.

const VALUES: [f64; 5] = [1.0, -0.8, 0.6, 0.3, -0.4];
const BEST: [bool; 5] = [true, false, true, true, false];

fn subset_reward(bits: &[bool]) -> f64 {
    // Additive values plus a crowding cost: picking four or more costs 1.
    let picked = bits.iter().filter(|&&b| b).count();
    let v: f64 = bits
        .iter()
        .zip(VALUES)
        .filter(|(b, _)| **b)
        .map(|(_, v)| v)
        .sum();
    v - if picked >= 4 { 1.0 } else { 0.0 }
}

/// The selector's network shape in the bandit: one network over the (constant) observation
/// with five logits, or one network shared by the five items, each item's logit from a row of
/// its own that holds its value (the per-AUV selector's layout).
#[derive(Clone, Copy)]
enum Layout {
    Joint,
    PerItem,
}

impl Layout {
    /// The selector's input of one sample.
    fn sample_obs(self) -> Vec<f32> {
        match self {
            Self::Joint => vec![1.0],
            Self::PerItem => VALUES.iter().map(|&v| v as f32).collect(),
        }
    }
}

fn train_bandit(advantages: Advantages, layout: Layout) -> f64 {
    let device = Backend::Flex.device();
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let cfg = test_cfg(128, 4);
    let one = layout.sample_obs();
    let (input, outputs, rows) = match layout {
        Layout::Joint => (1, 5, 1),
        Layout::PerItem => (1, 1, 5),
    };
    let actor = BernoulliActor::new(input, &[16], outputs, 0.0, &mut rng, &device);
    let critic = Critic::new(1, &[16], &mut rng, &device);
    let mut ac = ActorCritic::new(actor, critic, &cfg, device, "test")
        .unwrap()
        .with_actor_rows(rows);
    let batch = 128;
    let mut buf = TrajectoryBuffer::new(
        batch,
        Widths {
            actor: one.len(),
            critic: 1,
            action: 5,
        },
    );
    let obs: Vec<f32> = (0..batch).flat_map(|_| one.iter().copied()).collect();
    let state = vec![1.0f32; batch];
    let mut bits = vec![false; 5];
    for iter in 0..30 {
        buf.clear();
        let logits = ac.logits(&obs, batch).unwrap();
        let values = ac.values(&state, batch).unwrap();
        for k in 0..batch {
            let l = &logits[5 * k..5 * k + 5];
            dist::sample_bernoulli(l, &mut rng, &mut bits);
            let a: Vec<f32> = bits.iter().map(|&b| b as u8 as f32).collect();
            let lp = dist::bernoulli_log_prob(l, &bits);
            buf.record(
                k,
                Row {
                    actor_obs: &one,
                    critic_obs: &state[..1],
                    critic_one_hot: None,
                    action: &a,
                    log_prob: lp,
                    value: values[k],
                },
            );
            buf.reward(k, subset_reward(&bits));
            buf.finish(k, true, 0.0, 0.99, 0.95);
        }
        advantages.apply(&mut buf.samples.advantage);
        ac.train(&buf.samples, &cfg, &mut rng, iter).unwrap();
    }
    best_subset_probability(&ac, &one)
}

/// The probability that the trained selector picks [`BEST`].
fn best_subset_probability(ac: &ActorCritic<BernoulliActor>, obs: &[f32]) -> f64 {
    let logits = ac.logits(obs, 1).unwrap();
    logits
        .iter()
        .zip(BEST)
        .map(|(&l, b)| dist::log_sigmoid(if b { l as f64 } else { -(l as f64) }).exp())
        .product()
}

#[test]
fn learn_bernoulli_selector_finds_the_best_subset() {
    let p = train_bandit(Advantages::True, Layout::Joint);
    assert!(p > 0.8, "P(best subset) = {p:.3}");
}

#[test]
fn learn_bernoulli_selector_fails_with_a_broken_advantage_sign() {
    let p = train_bandit(Advantages::Negated, Layout::Joint);
    // Uniform choice gives 1/32.
    assert!(p < 0.05, "P(best subset) = {p:.3}");
}

// The shared per-item network must learn to pick the items of positive value from their own
// rows: one function of the item's value serves all five. It has to place its threshold
// between the values 0.3 and −0.4 of the two closest items, so in the same 30 iterations it is
// less sure of those than the joint network (uniform choice gives 1/32).
#[test]
fn learn_per_item_selector_finds_the_best_subset() {
    let p = train_bandit(Advantages::True, Layout::PerItem);
    assert!(p > 0.5, "P(best subset) = {p:.3}");
}

#[test]
fn learn_per_item_selector_fails_with_a_broken_advantage_sign() {
    let p = train_bandit(Advantages::Negated, Layout::PerItem);
    assert!(p < 0.05, "P(best subset) = {p:.3}");
}

// ---------------------------------------------------------------------------------------------
// (c) MAPPO with the centralized critic: two agents on a line must meet at the midpoint of their
// starts' mirror images; the reward is shared, so each agent's credit depends on the other.

const MEET_STEPS: usize = 10;

/// Shared reward: minus the distance between the agents, minus the distance of their midpoint
/// from 0.5 (they must meet, and meet there).
fn meet_reward(x: &[f32; 2]) -> f64 {
    -((x[0] - x[1]).abs() as f64) - ((0.5 * (x[0] + x[1]) - 0.5).abs() as f64)
}

fn meet_eval(m: &mut Mappo) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let mut total = 0.0;
    for _ in 0..32 {
        let mut x = [
            rng.random_range(-1.0..1.0f32),
            rng.random_range(-1.0..1.0f32),
        ];
        for _ in 0..MEET_STEPS {
            let obs = [x[0], x[1], x[1], x[0]];
            let a = m.act_mean(&obs, 1).unwrap();
            for (xi, ai) in x.iter_mut().zip(&a) {
                *xi = (*xi + 0.25 * ai.clamp(-1.0, 1.0)).clamp(-1.5, 1.5);
            }
            total += meet_reward(&x);
        }
    }
    total / 32.0
}

fn train_meet(advantages: Advantages, critic_input: CriticInput) -> (f64, f64) {
    let device = Backend::Flex.device();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let cfg = test_cfg(256, 4);
    let shape = MappoShape {
        agents: 2,
        obs_dim: 2,
        action_dim: 1,
        actor_hidden: vec![32, 32],
        critic_hidden: vec![32, 32],
        critic_input,
        log_std_init: vec![-0.7],
        state_std: 0,
        normalize_obs: false,
    };
    let mut m = Mappo::new(shape, &cfg, &mut rng, device, "test").unwrap();
    let before = meet_eval(&mut m);
    let envs = 32;
    let mut buf = m.buffer(envs);
    let mut out = ActOutput::default();
    for iter in 0..40 {
        buf.clear();
        let mut xs: Vec<[f32; 2]> = (0..envs)
            .map(|_| [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)])
            .collect();
        for _ in 0..MEET_STEPS {
            // Each agent observes its own position, then its partner's.
            let obs: Vec<f32> = xs.iter().flat_map(|x| [x[0], x[1], x[1], x[0]]).collect();
            m.act(&obs, &vec![true; 2 * envs], &mut rng, &mut out)
                .unwrap();
            for (k, x) in xs.iter_mut().enumerate() {
                for (i, xi) in x.iter_mut().enumerate() {
                    let row = 2 * k + i;
                    m.record(&mut buf, row, row, &out);
                    *xi = (*xi + 0.25 * out.actions[row].clamp(-1.0, 1.0)).clamp(-1.5, 1.5);
                }
                let r = meet_reward(x);
                buf.reward(2 * k, r);
                buf.reward(2 * k + 1, r);
            }
        }
        let obs: Vec<f32> = xs.iter().flat_map(|x| [x[0], x[1], x[1], x[0]]).collect();
        let last = m.values(&obs, envs).unwrap();
        for (key, v) in last.into_iter().enumerate() {
            buf.finish(key, false, v, 0.95, 0.95);
        }
        advantages.apply(&mut buf.samples.advantage);
        m.ac.train(&buf.samples, &cfg, &mut rng, iter).unwrap();
    }
    (before, meet_eval(&mut m))
}

/// The "agents meet" bar: the trained policy's mean evaluation return is above −3.5 and at
/// least 3 above the untrained one's.
fn assert_the_agents_meet((before, after): (f64, f64)) {
    assert!(
        after > before + 3.0 && after > -3.5,
        "before {before:.3}, after {after:.3}"
    );
}

#[test]
fn learn_mappo_agents_meet() {
    // Untrained about −12.1; trained about −1.7.
    assert_the_agents_meet(train_meet(Advantages::True, CriticInput::Concat));
}

// The pooled critic (each agent's own observation, its partner's as the mean and max of the
// others) values the same task; the learner reaches the same bar through it.
#[test]
fn learn_mappo_agents_meet_with_the_pooled_critic() {
    assert_the_agents_meet(train_meet(Advantages::True, CriticInput::Pooled));
}

#[test]
fn learn_mappo_fails_with_a_broken_advantage_sign() {
    let (before, after) = train_meet(Advantages::Negated, CriticInput::Concat);
    assert!(after < before, "{before:.3} → {after:.3}");
}
