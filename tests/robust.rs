//! Robust scheduling end to end: determinism, resumption, the front, and
//! that the most robust schedule really is more robust than the fastest.

use std::sync::atomic::AtomicBool;
use weldpath::domain::layout::Layout;
use weldpath::domain::optimizer::params::{Objective, ParameterRequest, Parameters, Robustness};
use weldpath::domain::robust::pareto::{dominates, hypervolume};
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
    s.complete(&mut NoRobustObserver, &AtomicBool::new(false)).unwrap()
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
    let resumed = resumed.complete(&mut NoRobustObserver, &AtomicBool::new(false)).unwrap();
    assert_eq!(comparable(whole), comparable(resumed));
}

/// A robust checkpoint written before the tail swaps holds three operator
/// weights; robust runs never use them, so it resumes to the same end.
#[test]
fn a_robust_state_from_before_the_tail_swaps_resumes_identically() {
    let layout = example();
    let whole = solve(&layout, params(Robustness::Slack, 12, 8, 2));
    let mut first = RobustSolver::new(&layout, params(Robustness::Slack, 12, 3, 2), None).unwrap();
    first.run(&mut NoRobustObserver, &AtomicBool::new(false)).unwrap();
    let mut doc = serde_json::to_value(first.state()).unwrap();
    let weights = doc["operators"]["weights"].as_array_mut().unwrap();
    assert_eq!(weights.len(), 4);
    weights.pop();
    let mut state: RobustState = serde_json::from_value(doc).unwrap();
    state.parameters.generations = 8;
    let mut resumed = RobustSolver::resume(&layout, state).unwrap();
    assert_eq!(resumed.state().operators.weights.len(), 4);
    let resumed = resumed.complete(&mut NoRobustObserver, &AtomicBool::new(false)).unwrap();
    assert_eq!(comparable(whole), comparable(resumed));
}

#[test]
fn the_front_is_sorted_non_empty_and_non_dominated() {
    let layout = example();
    let mut s = RobustSolver::new(&layout, params(Robustness::Slack, 16, 5, 2), None).unwrap();
    let record = s.step().unwrap();
    assert_eq!(record.generation, 1);
    assert!(!record.front.is_empty());
    // The hypervolume is the area the (J, -slack) front dominates up to the
    // reference point (the initial population's worst corner), and the
    // front improves on that corner.
    let minimised: Vec<[f64; 2]> = record.front.iter().map(|&[j, slack]| [j, -slack]).collect();
    let expected = hypervolume(&minimised, s.state().policy.reference);
    assert!(expected > 0.0, "front {:?}, reference {:?}", record.front, s.state().policy.reference);
    assert!((record.hypervolume - expected).abs() <= 1e-9 * expected, "{} != {expected}", record.hypervolume);
    let r = s.result(weldpath::domain::optimizer::solver::StopReason::Generations).unwrap();
    assert!(!r.front.is_empty());
    assert!(r.front.windows(2).all(|w| w[0].makespan <= w[1].makespan));
    let points: Vec<[f64; 2]> = r.front.iter().map(|p| [p.objective, -p.robustness]).collect();
    for (i, a) in points.iter().enumerate() {
        for (j, b) in points.iter().enumerate() {
            assert!(i == j || !dominates(*a, *b), "{a:?} dominates {b:?}");
        }
    }
    assert!(r.front.iter().enumerate().all(|(i, p)| p.schedule_id == i));
    // This front has deadlock-free points, so the named points are deadlock-free.
    assert!(r.front.iter().any(|p| p.deadlocks == 0), "{:?}", r.front);
    for pick in [&r.fastest, &r.knee, &r.most_robust] {
        let pick = pick.as_ref().expect("a non-empty front has every named point");
        assert_eq!(pick.point.deadlocks, 0, "point {}", pick.point.schedule_id);
        assert_eq!(&pick.point, &r.front[pick.point.schedule_id]);
    }
    // The fastest is the smallest deadlock-free makespan, and its plan is the result's.
    let fastest = r.fastest.as_ref().unwrap();
    let quickest = r.front.iter().filter(|p| p.deadlocks == 0).map(|p| p.makespan).fold(f64::INFINITY, f64::min);
    assert_eq!(fastest.point.makespan, quickest);
    assert_eq!(r.plan.as_ref(), Some(&fastest.plan));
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
    let (fastest, most_robust) = (r.fastest.as_ref().unwrap(), r.most_robust.as_ref().unwrap());
    let fast = fastest.point.monte_carlo.as_ref().expect("every point is measured");
    let robust = most_robust.point.monte_carlo.as_ref().expect("every point is measured");
    assert_ne!(fastest.point.schedule_id, most_robust.point.schedule_id);
    assert!(robust.p95_makespan < fast.p95_makespan, "p95 {} vs {}", robust.p95_makespan, fast.p95_makespan);
    assert!(
        robust.deadlock_probability < fast.deadlock_probability,
        "deadlock probability {} vs {}",
        robust.deadlock_probability,
        fast.deadlock_probability
    );
}

/// Sets the stop flag once the final phase has measured its first batch.
struct StopAfterFirstFinal<'a>(&'a AtomicBool);

impl weldpath::domain::robust::solver::Observer<weldpath::domain::robust::solver::Nsga2> for StopAfterFirstFinal<'_> {
    fn on_generation(&mut self, _: &weldpath::domain::robust::solver::RobustRecord, _: &RobustState) {}
    fn on_final_point(&mut self, _: &RobustState) {
        self.0.store(true, std::sync::atomic::Ordering::SeqCst);
    }
}

#[test]
fn an_interrupted_final_phase_keeps_its_points_and_resumes_identically() {
    use weldpath::domain::optimizer::solver::{SolverError, StopReason};
    let layout = example();
    let p = params(Robustness::Slack, 12, 6, 1);
    let whole = solve(&layout, p.clone());
    assert!(whole.front.len() >= 2, "a front of {} cannot show a partial phase", whole.front.len());
    assert!(whole.front.iter().all(|f| f.monte_carlo.is_some()));

    let mut s = RobustSolver::new(&layout, p, None).unwrap();
    let reason = s.run(&mut NoRobustObserver, &AtomicBool::new(false)).unwrap();
    let stop = AtomicBool::new(false);
    let err = s.finish(reason, &mut StopAfterFirstFinal(&stop), &stop).unwrap_err();
    assert!(matches!(err, SolverError::Interrupted), "{err}");
    // A cancel now: the first point keeps its figures, the others have none.
    let cancelled = s.result(StopReason::Cancelled).unwrap();
    assert_eq!(cancelled.front[0].monte_carlo, whole.front[0].monte_carlo);
    assert!(cancelled.front[1..].iter().all(|f| f.monte_carlo.is_none()));
    // A shutdown instead: the checkpointed state resumes the phase where it was.
    let text = serde_json::to_string(s.state()).unwrap();
    let mut resumed = RobustSolver::resume(&layout, serde_json::from_str(&text).unwrap()).unwrap();
    let again = resumed.complete(&mut NoRobustObserver, &AtomicBool::new(false)).unwrap();
    assert_eq!(comparable(again), comparable(whole));
}

#[test]
fn a_generation_interrupted_by_the_stop_flag_is_discarded() {
    let layout = example();
    let mut s = RobustSolver::new(&layout, params(Robustness::MonteCarlo, 12, 6, 1), None).unwrap();
    let before = s.state().clone();
    let err = s.step_until(&AtomicBool::new(true)).unwrap_err();
    assert!(matches!(err, weldpath::domain::optimizer::solver::SolverError::Interrupted), "{err}");
    assert_eq!(s.state(), &before);
    assert_eq!(s.step().unwrap().generation, 1);
}

#[test]
fn the_interlocked_measure_scores_drifted_makespans_of_deadlock_free_plans() {
    use weldpath::domain::interlock::monte_carlo::interlocked_figures;
    use weldpath::domain::interlock::{DependencyGraph, Executor};
    use weldpath::domain::robust::monte_carlo::Perturbation;
    let layout = example();
    let p = params(Robustness::Interlocked, 12, 4, 1);
    let mut s = RobustSolver::new(&layout, p.clone(), None).unwrap();
    s.complete(&mut NoRobustObserver, &AtomicBool::new(false)).unwrap();
    let schedules = s.schedules();
    assert!(!schedules.is_empty());
    let free: Vec<_> = schedules.iter().filter(|f| f.point.deadlocks == 0).collect();
    assert!(!free.is_empty(), "the memetic search finds deadlock-free plans on trans-panel");
    let drift = Perturbation { distribution: p.robust.distribution, amount: p.robust.perturbation };
    for point in free {
        // The measure is exactly the interlocked p95 over the search's scenarios.
        let graph = DependencyGraph::for_plan(&layout, &point.plan.plan(&layout).unwrap()).unwrap();
        let point = &point.point;
        let f =
            interlocked_figures(&mut Executor::new(), &graph, drift, p.seed, 0, p.robust.mc_samples, &mut |_, _| {})
                .unwrap();
        assert_eq!(point.robustness, f.figures.p95_makespan);
        assert_eq!(f.figures.deadlock_probability, 0.0);
        assert!(point.robustness >= point.makespan * 0.9 && point.robustness <= point.makespan * 1.2);
    }
}
