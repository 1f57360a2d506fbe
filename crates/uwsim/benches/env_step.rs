//! Throughput of one environment slice with 5 AUVs, in agent-slices per second.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use uwsim::{AuvAction, Env, Scenario};

/// A fixed, varied action table so the benchmark does not measure an action generator.
fn action_table(num_auvs: usize) -> Vec<Vec<AuvAction>> {
    (0..64)
        .map(|k| {
            (0..num_auvs)
                .map(|n| {
                    let a = 0.37 * k as f64 + 1.3 * n as f64;
                    AuvAction {
                        power_w: 0.01 + 0.3 * (1.0 + a.sin()),
                        thrust_mps: [3.0 * a.cos(), 3.0 * (1.7 * a).sin(), 0.5 * (0.3 * a).cos()],
                    }
                })
                .collect()
        })
        .collect()
}

fn bench_env_slice(c: &mut Criterion) {
    let scenario = Scenario::default();
    let n = scenario.fleet.num_auvs;
    let mut env = Env::new(scenario).expect("default scenario is valid");
    let actions = action_table(n);
    let all = vec![true; n];
    let mut seed = 0;
    env.reset(seed);
    let mut k = 0usize;
    let mut group = c.benchmark_group("env");
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function("slice_5_auvs", |b| {
        b.iter(|| {
            if !env.in_slot() {
                if env.episode_done() {
                    seed += 1;
                    env.reset(seed);
                }
                env.begin_slot(&all).expect("valid selection");
            }
            k = (k + 1) & 63;
            let r = env.step(&actions[k]).expect("finite actions");
            std::hint::black_box(r.info.team_snr);
        })
    });
    group.finish();
}

criterion_group!(benches, bench_env_slice);
criterion_main!(benches);
