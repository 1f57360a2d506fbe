//! Throughput of one environment slice with 5 AUVs, in agent-slices per second.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use uwsim::Scenario;
use uwsim::workload::SliceLoop;

fn bench_env_slice(c: &mut Criterion) {
    let mut slices = SliceLoop::new(Scenario::default(), 0).expect("default scenario is valid");
    let mut group = c.benchmark_group("env");
    group.throughput(Throughput::Elements(slices.num_auvs() as u64));
    group.bench_function("slice_5_auvs", |b| {
        b.iter(|| std::hint::black_box(slices.step().expect("finite actions")))
    });
    group.finish();
}

criterion_group!(benches, bench_env_slice);
criterion_main!(benches);
