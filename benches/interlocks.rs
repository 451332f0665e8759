//! Interlocks on trans-panel's best plan (`examples/trans-panel.best.plan.json`):
//! `cargo bench --bench interlocks`.
//!
//! - graph construction: the nominal simulation, the candidates and the exact reduction;
//! - one interlocked execution under ±10 % drift, against one free-running
//!   simulation of the same scenario (the simulator's evaluation mode).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

use weldpath::domain::interlock::{DependencyGraph, Executor};
use weldpath::domain::layout::Layout;
use weldpath::domain::optimizer::params::Distribution;
use weldpath::domain::plan::Plan;
use weldpath::domain::robust::monte_carlo::{Perturbation, factor};
use weldpath::domain::simulator::{DEFAULT_LAMBDA, Simulator};

fn load() -> (Layout, Plan) {
    let dir = env!("CARGO_MANIFEST_DIR");
    let read = |n: &str| std::fs::read_to_string(format!("{dir}/examples/{n}")).expect("example file");
    let layout = Layout::from_json_str(&read("trans-panel.json")).expect("valid layout");
    let plan = Plan::from_json_str(&layout, &read("trans-panel.best.plan.json")).expect("valid plan");
    (layout, plan)
}

fn interlocks(c: &mut Criterion) {
    let (layout, plan) = load();
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let mut group = c.benchmark_group("interlocks");
    group.throughput(Throughput::Elements(1));
    group.bench_function("trans-panel best plan, graph construction", |b| {
        b.iter(|| black_box(DependencyGraph::build(&mut sim, black_box(&plan)).expect("builds")))
    });
    let graph = DependencyGraph::build(&mut sim, &plan).expect("builds");
    let p = Perturbation { distribution: Distribution::Uniform, amount: 0.1 };
    let mut executor = Executor::new();
    let mut scenario = 0u64;
    group.bench_function("trans-panel best plan, interlocked execution, ±10 % drift", |b| {
        b.iter(|| {
            scenario += 1;
            black_box(executor.run(&graph, &mut |r, m| factor(p, 1, scenario, r, m)).expect("runs"))
        })
    });
    let mut scenario = 0u64;
    group.bench_function("trans-panel best plan, free-running simulation, ±10 % drift", |b| {
        b.iter(|| {
            scenario += 1;
            black_box(sim.evaluate_perturbed(&plan, &mut |r, m| factor(p, 1, scenario, r, m)).expect("simulates"))
        })
    });
    group.finish();
}

criterion_group!(benches, interlocks);
criterion_main!(benches);
