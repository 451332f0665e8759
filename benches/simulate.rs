//! Simulations per second on the bundled example: `cargo bench --bench simulate`.
//!
//! Criterion reports the throughput in elements per second, one element
//! being one full evaluation of `examples/trans-panel.json` with its naive plan.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

use weldpath::domain::layout::Layout;
use weldpath::domain::plan::Plan;
use weldpath::domain::simulator::{DEFAULT_LAMBDA, Simulator};

fn load() -> (Layout, String) {
    let dir = env!("CARGO_MANIFEST_DIR");
    let layout = std::fs::read_to_string(format!("{dir}/examples/trans-panel.json")).expect("example layout");
    let plan = std::fs::read_to_string(format!("{dir}/examples/trans-panel.plan.json")).expect("example plan");
    (Layout::from_json_str(&layout).expect("valid layout"), plan)
}

fn simulate(c: &mut Criterion) {
    let (layout, plan_text) = load();
    let plan = Plan::from_json_str(&layout, &plan_text).expect("valid plan");
    let mut group = c.benchmark_group("simulate");
    group.throughput(Throughput::Elements(1));
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    group.bench_function("trans-panel naive plan, evaluation mode", |b| {
        b.iter(|| black_box(sim.evaluate(black_box(&plan)).expect("simulates")))
    });
    group.sample_size(20);
    group.bench_function("trans-panel naive plan, trace mode", |b| {
        b.iter(|| black_box(sim.trace(black_box(&plan)).expect("simulates")))
    });
    group.finish();
}

criterion_group!(benches, simulate);
criterion_main!(benches);
