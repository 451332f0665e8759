//! Robust scheduling end to end: determinism, resumption, the front, and
//! that the most robust schedule really is more robust than the fastest.

use std::sync::atomic::AtomicBool;
use weldpath::domain::layout::Layout;
use weldpath::domain::optimizer::params::{Objective, ParameterRequest, Parameters, Robustness};
use weldpath::domain::robust::pareto::dominates;
use weldpath::domain::robust::solver::{NoRobustObserver, RobustResult, RobustSolver, RobustState};

fn example() -> Layout {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/examples/trans-panel.json")).unwrap();
    Layout::from_json_str(&text).unwrap()
}

fn params(robustness: Robustness, population: usize, generations: u64, threads: usize) -> Parameters {
    ParameterRequest {
        population: Some(population),
        generations: Some(generations),
        stagnation_generations: Some(10_000_000),
        seed: Some(5),
        threads: Some(threads),
        objective: Some(Objective::Robust),
        robustness: Some(robustness),
        mc_samples: Some(12),
        final_samples: Some(40),
        ..Default::default()
    }
    .resolve(0, 1)
    .unwrap()
}

fn solve(layout: &Layout, p: Parameters) -> RobustResult {
    let mut s = RobustSolver::new(layout, p, None).unwrap();
    let reason = s.run(&mut NoRobustObserver, &AtomicBool::new(false)).unwrap();
    s.result(reason).unwrap()
}

fn comparable(mut r: RobustResult) -> RobustResult {
    r.elapsed_s = 0.0;
    r
}

#[test]
fn robust_runs_are_deterministic_across_thread_counts() {
    let layout = example();
    let a = solve(&layout, params(Robustness::Slack, 16, 6, 1));
    let b = solve(&layout, params(Robustness::Slack, 16, 6, 2));
    assert_eq!(comparable(a), comparable(b));
}

#[test]
fn a_robust_run_resumed_from_its_state_ends_identical() {
    let layout = example();
    let whole = solve(&layout, params(Robustness::Slack, 12, 8, 2));
    let mut first = RobustSolver::new(&layout, params(Robustness::Slack, 12, 3, 2), None).unwrap();
    first.run(&mut NoRobustObserver, &AtomicBool::new(false)).unwrap();
    let mut state: RobustState = serde_json::from_str(&serde_json::to_string(first.state()).unwrap()).unwrap();
    state.parameters.generations = 8;
    let mut resumed = RobustSolver::resume(&layout, state).unwrap();
    let reason = resumed.run(&mut NoRobustObserver, &AtomicBool::new(false)).unwrap();
    assert_eq!(comparable(whole), comparable(resumed.result(reason).unwrap()));
}

#[test]
fn the_front_is_sorted_non_empty_and_non_dominated() {
    let layout = example();
    let mut s = RobustSolver::new(&layout, params(Robustness::Slack, 16, 5, 2), None).unwrap();
    let record = s.step().unwrap();
    assert_eq!(record.generation, 1);
    assert!(!record.front.is_empty());
    assert!(record.hypervolume >= 0.0);
    let r = s.result(weldpath::domain::optimizer::solver::StopReason::Generations).unwrap();
    assert!(!r.front.is_empty());
    assert!(r.front.windows(2).all(|w| w[0].makespan <= w[1].makespan));
    let points: Vec<[f64; 2]> = r.front.iter().map(|p| [p.objective, -p.robustness]).collect();
    for (i, a) in points.iter().enumerate() {
        for (j, b) in points.iter().enumerate() {
            assert!(i == j || !dominates(*a, *b), "{a:?} dominates {b:?}");
        }
    }
    assert!(r.front.iter().enumerate().all(|(i, p)| p.index == i));
    // The named points are deadlock-free whenever the front has such a point.
    if r.front.iter().any(|p| p.deadlocks == 0) {
        for i in [r.fastest, r.knee, r.most_robust] {
            assert_eq!(r.front[i].deadlocks, 0, "point {i}");
        }
    }
}

#[test]
fn the_most_robust_schedule_is_more_robust_than_the_fastest() {
    // Monte Carlo robustness at ±10 %: the front's most robust point must have
    // a lower deadlock probability and a lower 95th-percentile makespan than
    // its fastest point, measured on 400 scenarios the search never saw.
    let layout = example();
    let mut p = params(Robustness::MonteCarlo, 40, 40, 2);
    p.robust.mc_samples = 30;
    p.robust.final_samples = 400;
    let r = solve(&layout, p);
    assert!(r.front.len() >= 2, "front of {}", r.front.len());
    let fast = &r.front[r.fastest].monte_carlo;
    let robust = &r.front[r.most_robust].monte_carlo;
    assert_ne!(r.fastest, r.most_robust);
    assert!(robust.p95_makespan < fast.p95_makespan, "p95 {} vs {}", robust.p95_makespan, fast.p95_makespan);
    assert!(
        robust.deadlock_probability < fast.deadlock_probability,
        "deadlock probability {} vs {}",
        robust.deadlock_probability,
        fast.deadlock_probability
    );
}
