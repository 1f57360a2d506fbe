//! MADDPG learning test: two agents with a shared reward that depends on their joint action must
//! learn it through their centralized critics, with networks of their own or one actor and one
//! critic shared; the same learner whose critics are fed the negated reward (a broken critic)
//! must not.

use hrl::backend::Backend;
use hrl::config::maddpg::MaddpgConfig;
use hrl::maddpg::group::{AgentGroup, GroupShape};
use hrl::maddpg::replay::{Batch, ReplayBuffer, Transition, TransitionShape};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

const SHAPE: TransitionShape = TransitionShape {
    agents: 2,
    obs_dim: 2,
    action_dim: 2,
};

/// The team's reward for observations `o` and actions `a` (both `2 × 2`): the joint action must
/// sum to the joint observation, and each agent is nudged towards its own.
fn reward(o: &[f32], a: &[f32]) -> f32 {
    let joint: f32 = (0..2)
        .map(|d| (a[d] + a[2 + d] - o[d] - o[2 + d]).powi(2))
        .sum();
    let own: f32 = (0..4).map(|i| (a[i] - o[i]).powi(2)).sum();
    -joint / 4.0 - 0.1 * own
}

fn observe(rng: &mut ChaCha8Rng) -> Vec<f32> {
    (0..4).map(|_| rng.random_range(-0.8..0.8)).collect()
}

fn joint_action(g: &AgentGroup, o: &[f32]) -> Vec<f32> {
    [
        g.act(0, &o[0..2], 1).unwrap(),
        g.act(1, &o[2..4], 1).unwrap(),
    ]
    .concat()
}

/// Mean reward of the deterministic policies on fixed observations.
fn evaluate(g: &AgentGroup) -> f32 {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let total: f32 = (0..256)
        .map(|_| {
            let o = observe(&mut rng);
            reward(&o, &joint_action(g, &o))
        })
        .sum();
    total / 256.0
}

/// Trains on one-step episodes; `sign` multiplies the stored reward (−1: a broken critic), and
/// `shared` gives both agents one actor and one critic.
fn train(sign: f32, shared: bool) -> (f32, f32) {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let shape = GroupShape {
        transition: SHAPE,
        actor_hidden: vec![32, 32],
        critic_hidden: vec![64, 64],
        hard: false,
        prior_logit: 0.0,
        shared,
        power_first: false,
    };
    let mut g = AgentGroup::new(shape, &mut rng, Backend::Flex.device(), "test");
    let cfg = MaddpgConfig {
        lr_actor: 1e-3,
        lr_critic: 3e-3,
        tau: 0.05,
        batch: 128,
        // The reference code's regularizer: this task's best actions are near ±1, which the
        // paper config's 1.0 (made for residuals near zero) would pull back.
        action_reg: 1e-3,
        ..MaddpgConfig::default()
    };
    let mut buf = ReplayBuffer::new(SHAPE, 20_000);
    let mut batch = Batch::default();
    let before = evaluate(&g);
    for _ in 0..300 {
        for _ in 0..16 {
            let o = observe(&mut rng);
            let mut a = joint_action(&g, &o);
            for x in &mut a {
                let e: f32 = rng.sample(StandardNormal);
                *x = (*x + 0.3 * e).clamp(-1.0, 1.0);
            }
            let r = sign * reward(&o, &a);
            buf.push(&Transition {
                obs: &o,
                actions: &a,
                rewards: &[r, r],
                next_obs: &o,
                mask: &[1.0, 1.0],
                terminal: true,
            });
        }
        buf.sample(cfg.batch, &mut rng, &mut batch);
        g.update(&batch, &cfg, 0).unwrap();
    }
    (before, evaluate(&g))
}

fn learns(shared: bool) {
    let (before, after) = train(1.0, shared);
    assert!(before < -0.2, "start {before}");
    eprintln!("MADDPG (shared: {shared}): {before} -> {after}");
    assert!(after > -0.03, "MADDPG reached only {after} (from {before})");
}

fn broken_critic_does_not_learn(shared: bool) {
    let (before, after) = train(-1.0, shared);
    eprintln!("broken critic (shared: {shared}): {before} -> {after}");
    assert!(
        after < before,
        "the broken critic still improved: {before} -> {after}"
    );
}

#[test]
fn maddpg_learns_a_joint_action_task() {
    learns(false);
}

#[test]
fn maddpg_with_a_broken_critic_does_not_learn() {
    broken_critic_does_not_learn(false);
}

#[test]
fn maddpg_with_shared_networks_learns_a_joint_action_task() {
    learns(true);
}

#[test]
fn maddpg_with_shared_networks_and_a_broken_critic_does_not_learn() {
    broken_critic_does_not_learn(true);
}
