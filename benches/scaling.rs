//! The simulator on cells of 10 to 60 robots: `cargo bench --bench scaling`.
//!
//! For each cell, one full simulation of its naive plan (`evaluate`,
//! including loading the plan). Before each cell it prints its robots, welds
//! and queue events per simulation; criterion reports the time per
//! simulation and the throughput in queue events per second, so
//! µs per weld = time / welds and ns per event = 10⁹ / throughput.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

use weldpath::domain::layout::Layout;
use weldpath::domain::plan::Plan;
use weldpath::domain::simulator::{DEFAULT_LAMBDA, Simulator};

/// The cells, smallest first.
const CELLS: [&str; 5] =
    ["trans-panel", "trans-panel-C10R2", "trans-panel-C10R4", "trans-panel-C15R4", "trans-panel-C15R4-dense"];

fn load(name: &str) -> (Layout, String) {
    let dir = env!("CARGO_MANIFEST_DIR");
    let layout = std::fs::read_to_string(format!("{dir}/examples/{name}.json")).expect("example layout");
    let plan = std::fs::read_to_string(format!("{dir}/examples/{name}.plan.json")).expect("example plan");
    (Layout::from_json_str(&layout).expect("valid layout"), plan)
}

fn scaling(c: &mut Criterion) {
    let mut group = c.benchmark_group("scaling");
    for name in CELLS {
        let (layout, plan_text) = load(name);
        let plan = Plan::from_json_str(&layout, &plan_text).expect("valid plan");
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let out = sim.evaluate(&plan).expect("simulates");
        let events = sim.last_events();
        eprintln!(
            "{name}: {} robots, {} welds, {events} queue events per simulation, makespan {:.1} s, {} deadlocks",
            layout.robots.len(),
            layout.welds.len(),
            out.makespan,
            out.deadlocks
        );
        group.throughput(Throughput::Elements(events));
        group.bench_function(format!("{name} naive plan"), |b| {
            b.iter(|| black_box(sim.evaluate(black_box(&plan)).expect("simulates")))
        });
    }
    group.finish();
}

criterion_group!(benches, scaling);
criterion_main!(benches);
