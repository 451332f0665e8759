//! The program for trans-panel's best plan, replayed under drift and checked
//! by the independent checker: no interference and no stuck step in 1 000
//! scenarios of each kind (±10 % and ±30 % uniform, per-step log-uniform
//! factors in [0.3, 3]) and in all 1 024 per-robot extremes.

use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use weldpath::domain::interlock::{DependencyGraph, Executor, Interlock, check};
use weldpath::domain::layout::Layout;
use weldpath::domain::optimizer::params::Distribution;
use weldpath::domain::plan::Plan;
use weldpath::domain::robust::monte_carlo::{Perturbation, factor};

fn best_plan() -> (Layout, Plan) {
    let dir = env!("CARGO_MANIFEST_DIR");
    let read = |n: &str| std::fs::read_to_string(format!("{dir}/examples/{n}")).unwrap();
    let layout = Layout::from_json_str(&read("trans-panel.json")).unwrap();
    let plan = Plan::from_json_str(&layout, &read("trans-panel.best.plan.json")).unwrap();
    (layout, plan)
}

#[test]
fn no_interference_and_no_stuck_step_under_every_kind_of_drift() {
    let (layout, plan) = best_plan();
    let graph = DependencyGraph::for_plan(&layout, &plan).unwrap();
    let program = Interlock::new(&layout, &graph);
    let mut executor = Executor::new();
    let mut runs = 0;
    let mut verify = |executor: &Executor, what: &str| {
        let violations = check(&layout, &program, executor.runs());
        assert!(violations.is_empty(), "{what}: {:?}", &violations[..violations.len().min(5)]);
        runs += 1;
    };
    for amount in [0.1, 0.3] {
        let p = Perturbation { distribution: Distribution::Uniform, amount };
        for scenario in 0..1000 {
            let out = executor.run(&graph, &mut |r, m| factor(p, 1, scenario, r, m)).unwrap();
            assert!(!out.stuck);
            verify(&executor, &format!("±{amount} scenario {scenario}"));
        }
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let (lo, hi) = (0.3f64.ln(), 3.0f64.ln());
    for scenario in 0..1000 {
        executor.run(&graph, &mut |_, _| (lo + rng.random_range(0.0..1.0) * (hi - lo)).exp()).unwrap();
        verify(&executor, &format!("log-uniform scenario {scenario}"));
    }
    for mask in 0..1u32 << layout.robots.len() {
        executor.run(&graph, &mut |r, _| if mask >> r & 1 == 1 { 3.0 } else { 0.3 }).unwrap();
        verify(&executor, &format!("extremes {mask:b}"));
    }
    assert_eq!(runs, 4024);
}
