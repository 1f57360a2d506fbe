//! The learner's two hot paths on every backend of the build: one PPO minibatch update (actor 64-64 and
//! centralized critic 64-64, minibatch 512) and one batched policy call (actor, sampling and
//! critic for 16 environments × 5 AUVs).

use criterion::{Criterion, criterion_group, criterion_main};
use hrl::backend::Backend;
use hrl::workload::LearnerWorkload;

fn bench_learner(c: &mut Criterion) {
    for &backend in Backend::BUILT {
        let mut w = LearnerWorkload::new(backend).expect("the workload builds");
        c.bench_function(&format!("ppo_update_512/{}", backend.name()), |b| {
            b.iter(|| w.ppo_update().expect("finite update"))
        });
        c.bench_function(&format!("policy_step_16x5/{}", backend.name()), |b| {
            b.iter(|| std::hint::black_box(w.policy_step().unwrap()))
        });
    }
}

criterion_group!(benches, bench_learner);
criterion_main!(benches);
