//! The learner's two hot paths on both backends: one PPO minibatch update (actor 64-64 and
//! centralized critic 64-64, minibatch 512) and one batched policy call (actor, sampling and
//! critic for 16 environments × 5 AUVs).

use criterion::{Criterion, criterion_group, criterion_main};
use hrl::action::ACTION_DIM;
use hrl::backend::Backend;
use hrl::mappo::{ActOutput, Mappo, MappoShape};
use hrl::ppo::{Minibatch, PpoConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use uwsim::LOW_OBS_DIM;

const AGENTS: usize = 5;
const ENVS: usize = 16;
const MINIBATCH: usize = 512;

fn mappo(backend: Backend) -> Mappo {
    let shape = MappoShape {
        agents: AGENTS,
        obs_dim: LOW_OBS_DIM,
        action_dim: ACTION_DIM,
        actor_hidden: vec![64, 64],
        critic_hidden: vec![64, 64],
        log_std_init: -0.5,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    Mappo::new(
        shape,
        &PpoConfig::default(),
        &mut rng,
        backend.device(),
        "bench",
    )
}

fn random(n: usize, rng: &mut ChaCha8Rng) -> Vec<f32> {
    (0..n).map(|_| rng.random_range(-1.0..1.0)).collect()
}

fn minibatch(m: &Mappo, rng: &mut ChaCha8Rng) -> Minibatch {
    Minibatch {
        rows: MINIBATCH,
        actor_obs: random(MINIBATCH * m.actor_dim(), rng),
        critic_obs: random(MINIBATCH * m.critic_dim(), rng),
        actions: random(MINIBATCH * ACTION_DIM, rng),
        old_log_prob: random(MINIBATCH, rng).iter().map(|x| x - 4.0).collect(),
        advantages: random(MINIBATCH, rng),
        returns: random(MINIBATCH, rng),
        old_values: random(MINIBATCH, rng),
        mask: vec![1.0; MINIBATCH],
    }
}

fn bench_learner(c: &mut Criterion) {
    for backend in [Backend::Flex, Backend::Ndarray] {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut m = mappo(backend);
        let mb = minibatch(&m, &mut rng);
        let cfg = PpoConfig::default();
        c.bench_function(&format!("ppo_update_512/{}", backend.name()), |b| {
            b.iter(|| m.ac.update_minibatch(&mb, &cfg, 0).expect("finite update"))
        });
        let obs = random(ENVS * AGENTS * LOW_OBS_DIM, &mut rng);
        let mut out = ActOutput::default();
        c.bench_function(&format!("policy_step_16x5/{}", backend.name()), |b| {
            b.iter(|| {
                m.act(&obs, ENVS, &mut rng, &mut out);
                std::hint::black_box(out.values[0]);
            })
        });
    }
}

criterion_group!(benches, bench_learner);
criterion_main!(benches);
