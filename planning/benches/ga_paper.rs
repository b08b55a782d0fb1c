//! One full GA run (500 generations, default population) on the paper's waypoints.
use criterion::{criterion_group, criterion_main, Criterion};
use hydroarm_planning::{GaConfig, TimingProblem};

fn bench(c: &mut Criterion) {
    let p = TimingProblem::paper();
    let cfg = GaConfig::default();
    let mut g = c.benchmark_group("ga");
    g.sample_size(10);
    g.bench_function("paper_500_generations", |b| b.iter(|| p.optimise(&cfg, |_| {}).unwrap()));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
