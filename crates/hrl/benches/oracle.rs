//! The oracle's cost per slot: one team choice of the exhaustive oracle (every one of the
//! 2^N − 1 teams flown through the slot) and of the bounded greedy search, at N = 7, 10 and 12
//! AUVs, on the first slot of a seeded episode of the paper scenario.

use criterion::{Criterion, criterion_group, criterion_main};
use hrl::baseline::{greedy_oracle_selection, oracle_selection};
use uwsim::{Env, Scenario};

fn bench_oracle(c: &mut Criterion) {
    let mut group = c.benchmark_group("oracle_slot");
    group.sample_size(10);
    for n in [7, 10, 12] {
        let mut scenario = Scenario::default();
        scenario.fleet.num_auvs = n;
        let mut env = Env::new(scenario).expect("a valid scenario");
        env.reset(1);
        group.bench_function(format!("exhaustive/N={n}"), |b| {
            b.iter(|| oracle_selection(&env).expect("N within the oracle's bound"))
        });
        group.bench_function(format!("greedy/N={n}"), |b| {
            b.iter(|| greedy_oracle_selection(&env).expect("N within the search's bound"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_oracle);
criterion_main!(benches);
