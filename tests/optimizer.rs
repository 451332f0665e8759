//! The optimizer end to end: determinism, resumption, optimality on a
//! brute-forced case, deadlock avoidance and the lower bound.

mod support;

use proptest::prelude::*;
use serde_json::json;
use std::sync::atomic::AtomicBool;
use weldpath::domain::layout::Layout;
use weldpath::domain::optimizer::bound::lower_bound;
use weldpath::domain::optimizer::engine::RESTART_AFTER;
use weldpath::domain::optimizer::params::{ParameterRequest, Parameters, Strategy};
use weldpath::domain::optimizer::proxy::Proxy;
use weldpath::domain::optimizer::solver::{
    Elitism, GenerationRecord, NoObserver, Observer, SolveResult, Solver, SolverState, StopReason,
};
use weldpath::domain::plan::Plan;
use weldpath::domain::simulator::{DEFAULT_LAMBDA, Simulator};

fn example(name: &str) -> Layout {
    let text = std::fs::read_to_string(format!("{}/examples/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    Layout::from_json_str(&text).unwrap()
}

fn params(population: usize, generations: u64, seed: u64, threads: usize) -> Parameters {
    ParameterRequest {
        population: Some(population),
        generations: Some(generations),
        stagnation_generations: Some(10_000_000),
        seed: Some(seed),
        threads: Some(threads),
        ..Default::default()
    }
    .resolve(0, 1)
    .unwrap()
}

fn solve(layout: &Layout, p: Parameters) -> SolveResult {
    let mut solver = Solver::new(layout, p, None).unwrap();
    let reason = solver.run(&mut NoObserver, &AtomicBool::new(false)).unwrap();
    solver.result(reason).unwrap()
}

/// The result without its wall-clock figure, which is the only part allowed to differ.
fn comparable(mut r: SolveResult) -> SolveResult {
    r.elapsed_s = 0.0;
    r
}

#[test]
fn the_same_seed_gives_the_same_result_with_one_and_two_threads() {
    let layout = example("trans-panel.json");
    let one = solve(&layout, params(24, 15, 7, 1));
    let two = solve(&layout, params(24, 15, 7, 2));
    assert_eq!(one.stop_reason, StopReason::Generations);
    assert_eq!(comparable(one), comparable(two));
}

#[test]
fn a_run_serialised_and_resumed_ends_identical_to_an_uninterrupted_one() {
    let layout = example("trans-panel.json");
    let whole = solve(&layout, params(20, 12, 11, 2));

    let mut first = Solver::new(&layout, params(20, 5, 11, 2), None).unwrap();
    first.run(&mut NoObserver, &AtomicBool::new(false)).unwrap();
    let text = serde_json::to_string(first.state()).unwrap();
    drop(first);
    let mut state: SolverState = serde_json::from_str(&text).unwrap();
    state.parameters.generations = 12;
    let mut resumed = Solver::resume(&layout, state).unwrap();
    let reason = resumed.run(&mut NoObserver, &AtomicBool::new(false)).unwrap();
    let resumed = resumed.result(reason).unwrap();
    assert_eq!(resumed.generations, 12);
    assert_eq!(comparable(whole), comparable(resumed));
}

/// A restart of the population, due once a run has not improved for
/// `RESTART_AFTER` generations, is the same whatever the thread count, and a
/// run checkpointed just before it resumes into it exactly.
#[test]
fn a_restart_is_the_same_with_one_and_two_threads_and_after_a_resume() {
    let layout = example("trans-panel.json");
    let mut s = Solver::new(&layout, params(16, 6, 5, 1), None).unwrap();
    for _ in 0..2 {
        s.step().unwrap();
    }
    // As if the last generations had not improved.
    let mut due = s.state().clone();
    due.stagnation = RESTART_AFTER;
    let run = |threads: usize, through_text: bool| {
        let mut state = due.clone();
        state.parameters.threads = threads;
        if through_text {
            state = serde_json::from_str(&serde_json::to_string(&state).unwrap()).unwrap();
        }
        let mut r = Solver::resume(&layout, state).unwrap();
        let reason = r.run(&mut NoObserver, &AtomicBool::new(false)).unwrap();
        assert_eq!(r.state().restarts, 1);
        comparable(r.result(reason).unwrap())
    };
    let one = run(1, false);
    assert_eq!((one.generations, one.restarts), (6, 1));
    assert_eq!(one, run(2, false));
    assert_eq!(one, run(1, true));
}

/// On a cell whose best plan is found at once, the search stagnates and the
/// population restarts every `RESTART_AFTER` generations, identically with
/// one and two threads.
#[test]
fn a_stagnating_run_restarts_on_its_own() {
    let layout = example("tiny-wait.json");
    /// (stagnation, restarts) after each generation.
    struct Counts(Vec<(u64, u64)>);
    impl Observer<Elitism> for Counts {
        fn on_generation(&mut self, _: &GenerationRecord, state: &SolverState) {
            self.0.push((state.stagnation, state.restarts));
        }
    }
    let run = |threads: usize| {
        let mut s = Solver::new(&layout, params(16, 3 * RESTART_AFTER, 2, threads), None).unwrap();
        let mut counts = Counts(Vec::new());
        let reason = s.run(&mut counts, &AtomicBool::new(false)).unwrap();
        (counts.0, comparable(s.result(reason).unwrap()))
    };
    let (counts, one) = run(1);
    assert_eq!(counts.len() as u64, 3 * RESTART_AFTER + 1);
    // A generation restarts exactly when the one before left the stagnation
    // at a positive multiple of RESTART_AFTER.
    for w in counts.windows(2) {
        let ((stagnation, restarts), (_, next)) = (w[0], w[1]);
        let due = stagnation > 0 && stagnation.is_multiple_of(RESTART_AFTER);
        assert_eq!(next, restarts + u64::from(due), "{counts:?}");
    }
    assert!(counts.last().unwrap().1 >= 2, "{counts:?}");
    // The result reports them.
    assert_eq!(one.restarts, counts.last().unwrap().1);
    assert_eq!((counts, one), run(2));
}

#[test]
fn resuming_rejects_a_state_that_does_not_fit_the_layout() {
    let layout = example("trans-panel.json");
    let solver = Solver::new(&layout, params(4, 1, 1, 1), None).unwrap();
    let mut state = solver.state().clone();
    state.population[0].sequences[0].push(0);
    assert!(Solver::resume(&layout, state).is_err());
    let mut state = solver.state().clone();
    state.version += 1;
    assert!(Solver::resume(&layout, state).is_err());
}

/// Seven welds on one robot, with interference off, spread so that order matters.
fn seven_weld_layout() -> Layout {
    let points = [(100, 900), (900, 100), (500, 500), (100, 100), (900, 900), (300, 700), (700, 300)];
    let welds: Vec<_> = points
        .iter()
        .enumerate()
        .map(|(i, &(x, y))| json!({"id": format!("W{i}"), "start": [x, y], "end": [x + 50, y]}))
        .collect();
    Layout::from_value(&json!({
        "table": {"width": 1000, "height": 1000},
        "defaults": {"travel_speed": 100, "weld_speed": 10, "descend_time": 1, "sense_time": 1, "ascend_time": 1, "service_time": 1},
        "interference": {"enabled": false},
        "robots": [{"id": "R1", "home": [0, 0], "reach": {"min": [0, 0], "max": [1000, 1000]}, "return_home": true}],
        "workpieces": [{"id": "P", "origin": [0, 0], "welds": welds}]
    }))
    .unwrap()
}

fn permutations(items: &mut Vec<usize>, k: usize, out: &mut Vec<Vec<usize>>) {
    if k == items.len() {
        out.push(items.clone());
        return;
    }
    for i in k..items.len() {
        items.swap(k, i);
        permutations(items, k + 1, out);
        items.swap(k, i);
    }
}

#[test]
fn the_solver_finds_the_brute_forced_optimum_of_seven_welds() {
    let layout = seven_weld_layout();
    let mut all = Vec::new();
    permutations(&mut (0..7).collect(), 0, &mut all);
    assert_eq!(all.len(), 5040);
    let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
    let optimum = all
        .into_iter()
        .map(|seq| sim.evaluate(&Plan { sequences: vec![seq] }).unwrap().makespan)
        .fold(f64::INFINITY, f64::min);
    for strategy in [Strategy::Memetic, Strategy::Paper] {
        let mut p = params(30, 150, 5, 1);
        p.strategy = strategy;
        let r = solve(&layout, p);
        assert!((r.makespan - optimum).abs() < 1e-9, "{strategy:?}: {} vs optimum {optimum}", r.makespan);
    }
}

#[test]
fn the_solver_finds_a_deadlock_free_plan_for_the_deadlock_example() {
    let layout = example("tiny-deadlock.json");
    let naive = Simulator::new(&layout, DEFAULT_LAMBDA)
        .evaluate(
            &Plan::from_json_str(
                &layout,
                &std::fs::read_to_string(format!("{}/examples/tiny-deadlock.plan.json", env!("CARGO_MANIFEST_DIR")))
                    .unwrap(),
            )
            .unwrap(),
        )
        .unwrap();
    assert_eq!(naive.deadlocks, 1);
    for strategy in [Strategy::Memetic, Strategy::Paper] {
        let mut p = params(10, 30, 3, 1);
        p.strategy = strategy;
        let r = solve(&layout, p);
        assert_eq!(r.deadlocks, 0, "{strategy:?}");
        // R2 welds W1 where it stands; R1 drives 200 mm to W2: 2 s.
        assert!((r.makespan - 2.0).abs() < 1e-9, "{strategy:?}: {}", r.makespan);
    }
}

#[test]
fn a_warm_start_is_the_baseline_and_is_never_lost() {
    let layout = example("trans-panel.json");
    let text =
        std::fs::read_to_string(format!("{}/examples/trans-panel.plan.json", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let warm = Plan::from_json_str(&layout, &text).unwrap();
    let baseline = Simulator::new(&layout, DEFAULT_LAMBDA).evaluate(&warm).unwrap();
    let mut p = params(8, 3, 2, 1);
    p.strategy = Strategy::Paper;
    let mut solver = Solver::new(&layout, p, Some(warm)).unwrap();
    let reason = solver.run(&mut NoObserver, &AtomicBool::new(false)).unwrap();
    let r = solver.result(reason).unwrap();
    assert_eq!(r.baseline.objective, baseline.objective);
    assert!(r.objective <= baseline.objective);
}

#[test]
fn cancellation_stops_before_the_next_generation() {
    let layout = example("trans-panel.json");
    let mut solver = Solver::new(&layout, params(6, 1000, 1, 1), None).unwrap();
    let reason = solver.run(&mut NoObserver, &AtomicBool::new(true)).unwrap();
    assert_eq!(reason, StopReason::Cancelled);
    assert_eq!(solver.state().generation, 0);
    assert!(solver.result(reason).unwrap().plan.plan(&layout).is_ok());
}

#[test]
fn the_record_ranks_the_whole_population() {
    let layout = example("trans-panel.json");
    let mut solver = Solver::new(&layout, params(12, 2, 4, 1), None).unwrap();
    let record = solver.step().unwrap();
    assert_eq!(record.generation, 1);
    assert_eq!(record.ranked.len(), 12);
    assert!(record.ranked.windows(2).all(|w| w[0] <= w[1]));
    assert_eq!(record.worst_objective, *record.ranked.last().unwrap());
    assert!(record.best_objective <= record.ranked[0]);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(150))]

    #[test]
    fn the_lower_bound_never_exceeds_any_plans_makespan(seed in any::<u64>()) {
        let layout = support::random_layout(seed, true);
        let lb = lower_bound(&layout, &Proxy::new(&layout));
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        for k in 0..5 {
            let plan = support::random_plan(&layout, seed.wrapping_add(k));
            let m = sim.evaluate(&plan).unwrap().makespan;
            prop_assert!(lb <= m + 1e-9, "bound {lb} above makespan {m}");
        }
        let r = solve(&layout, params(8, 5, seed, 1));
        prop_assert!(lb <= r.makespan + 1e-9, "bound {lb} above solved makespan {}", r.makespan);
    }
}
