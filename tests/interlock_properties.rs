//! Property tests of the interlocks on random small layouts and plans: the
//! nominal replay is never later than the simulator, and under any positive
//! durations the interlocked execution finishes with no interference, as
//! seen by the independent checker.

mod support;

use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use support::{random_layout, random_plan};
use weldpath::domain::interlock::{DependencyGraph, Executor, Interlock, InterlockError, check};
use weldpath::domain::layout::Layout;
use weldpath::domain::plan::Plan;

/// The graph of a random case, or None when its nominal simulation deadlocks.
fn graph(layout: &Layout, plan: &Plan) -> Option<DependencyGraph> {
    match DependencyGraph::for_plan(layout, plan) {
        Ok(g) => Some(g),
        Err(InterlockError::Deadlock { .. }) => None,
        Err(e) => panic!("{e}"),
    }
}

/// Per-step factors log-uniform in [0.3, 3].
fn log_uniform(rng: &mut Xoshiro256PlusPlus) -> f64 {
    (0.3f64.ln() + rng.random_range(0.0..1.0) * (3.0f64.ln() - 0.3f64.ln())).exp()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn the_nominal_replay_starts_every_step_no_later_than_the_simulator(seed in any::<u64>()) {
        let layout = random_layout(seed, true);
        let plan = random_plan(&layout, seed);
        let Some(g) = graph(&layout, &plan) else { return Ok(()) };
        let mut executor = Executor::new();
        let out = executor.run(&g, &mut |_, _| 1.0).unwrap();
        prop_assert!(!out.stuck);
        for (r, runs) in executor.runs().iter().enumerate() {
            for (s, run) in runs.iter().enumerate() {
                let nominal = g.nominal[r][s].start;
                prop_assert!(run.start <= nominal + 1e-9, "robot {} step {}: {} after {}", r, s, run.start, nominal);
            }
        }
        prop_assert!(out.makespan <= g.nominal_makespan + 1e-9);
    }

    #[test]
    fn under_any_drift_the_interlocked_run_finishes_without_interference(seed in any::<u64>()) {
        let layout = random_layout(seed, true);
        let plan = random_plan(&layout, seed);
        let Some(g) = graph(&layout, &plan) else { return Ok(()) };
        let program = Interlock::new(&layout, &g);
        let mut executor = Executor::new();
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed ^ 0x5eed);
        for _ in 0..4 {
            let out = executor.run(&g, &mut |_, _| log_uniform(&mut rng)).unwrap();
            prop_assert!(!out.stuck);
            let violations = check(&layout, &program, executor.runs());
            prop_assert!(violations.is_empty(), "log-uniform: {:?}", violations);
        }
        // Per-robot extremes: every robot's steps all ×0.3 or all ×3, every combination.
        let n = layout.robots.len();
        for mask in 0..1u32 << n {
            let out = executor.run(&g, &mut |r, _| if mask >> r & 1 == 1 { 3.0 } else { 0.3 }).unwrap();
            prop_assert!(!out.stuck);
            let violations = check(&layout, &program, executor.runs());
            prop_assert!(violations.is_empty(), "extremes {:b}: {:?}", mask, violations);
        }
    }
}

#[test]
fn random_cases_do_exercise_interlocks_and_the_checker_catches_their_removal() {
    // Guards the generator and the checker: the properties above are only
    // meaningful if random cells need interlocks, and if dropping one lets
    // the checker see an interference under some drift.
    let (mut cases, mut with_latches, mut caught) = (0, 0, 0);
    for seed in 0..300 {
        let layout = random_layout(seed, true);
        let plan = random_plan(&layout, seed);
        let Some(mut g) = graph(&layout, &plan) else { continue };
        cases += 1;
        if g.dependencies() == 0 {
            continue;
        }
        with_latches += 1;
        for steps in &mut g.wait_for {
            for latches in steps {
                latches.clear();
            }
        }
        let program = Interlock::new(&layout, &g);
        let mut executor = Executor::new();
        let n = layout.robots.len();
        let broken = (0..1u32 << n).any(|mask| {
            executor.run(&g, &mut |r, _| if mask >> r & 1 == 1 { 3.0 } else { 0.3 }).unwrap();
            !check(&layout, &program, executor.runs()).is_empty()
        });
        caught += usize::from(broken);
    }
    eprintln!("{cases} deadlock-free, {with_latches} with interlocks, {caught} caught");
    assert!(cases > 80, "only {cases} deadlock-free cases");
    assert!(with_latches > 50, "only {with_latches} cases with interlocks");
    assert!(caught > with_latches / 2, "the checker caught only {caught} of {with_latches}");
}
