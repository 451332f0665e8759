//! Drift-proof execution: interlocks for the robot controllers.
//!
//! An action dependency graph (Hönig et al., RA-L 2019, with the sparse
//! construction of arXiv 2412.01277) turns a plan whose nominal simulation
//! is deadlock-free into interlocks, "R4 may start step 18 once R5 is 42 %
//! through step 41", that keep the order in which robots pass each other
//! and let the timing float. Executed that way, the plan cannot deadlock and
//! its regions never interfere, under any positive durations.
//!
//! - [`steps`]: a robot's steps and the regions they occupy;
//! - [`latch`]: progress latches and guarantees;
//! - [`graph`]: the dependency graph from the nominal simulation;
//! - [`reduction`]: the exact transitive reduction;
//! - [`program`]: the versioned controller program (JSON) and its CSV;
//! - [`executor`]: interlocked execution under any durations;
//! - [`checker`]: an independent check of an executed run;
//! - [`monte_carlo`]: free-running against interlocked execution under drift.

pub mod checker;
pub mod executor;
pub mod graph;
pub mod latch;
pub mod monte_carlo;
pub mod program;
pub mod reduction;
pub mod steps;

pub use checker::{Violation, check};
pub use executor::{ExecutionOutcome, Executor, StepRun};
pub use graph::{DependencyGraph, InterlockError};
pub use program::{Interlock, ProgramFormat, interlocks_csv, render_program};

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::layout::Layout;
    use crate::domain::optimizer::params::Distribution;
    use crate::domain::plan::Plan;
    use crate::domain::robust::monte_carlo::{Perturbation, factor};
    use crate::domain::simulator::{DEFAULT_LAMBDA, Simulator};

    use crate::domain::examples::example;

    /// Every step of the interlocked replay at nominal durations starts
    /// within `tolerance` of the simulator and never later.
    fn assert_nominal_replay(layout: &Layout, plan: &Plan, tolerance: f64) {
        let graph = DependencyGraph::for_plan(layout, plan).unwrap();
        let mut executor = Executor::new();
        let out = executor.run(&graph, &mut |_, _| 1.0).unwrap();
        assert!(!out.stuck);
        for (r, runs) in executor.runs().iter().enumerate() {
            assert_eq!(runs.len(), graph.steps.len(r));
            for (s, run) in runs.iter().enumerate() {
                let nominal = graph.nominal[r][s].start;
                assert!(run.start <= nominal + 1e-12, "robot {r} step {s}: {} after {nominal}", run.start);
                assert!(nominal - run.start <= tolerance, "robot {r} step {s}: {} vs {nominal}", run.start);
            }
        }
        assert!((out.makespan - graph.nominal_makespan).abs() <= tolerance);
        let program = Interlock::new(layout, &graph);
        assert_eq!(check(layout, &program, executor.runs()), vec![]);
    }

    #[test]
    fn tiny_wait_gets_one_progress_latch_and_replays_the_simulator() {
        let (layout, plan) = example("tiny-wait.json", "tiny-wait.plan.json");
        let graph = DependencyGraph::for_plan(&layout, &plan).unwrap();
        // R2's approach waits until R1 is half-way along its approach.
        assert!(graph.wait_for[0][0].is_empty());
        let w = &graph.wait_for[1][0];
        assert_eq!(w.len(), 1);
        assert_eq!(w[0].robot, 0);
        assert_eq!(w[0].at.step, 0);
        assert!((w[0].at.progress - 0.5).abs() < 1e-8, "{:?}", w[0]);
        assert_eq!((graph.before_reduction, graph.dependencies()), (1, 1));
        assert_nominal_replay(&layout, &plan, 1e-9);
    }

    #[test]
    fn the_best_trans_panel_plan_replays_the_simulator_to_a_nanosecond() {
        let (layout, plan) = example("trans-panel.json", "trans-panel.best.plan.json");
        assert_nominal_replay(&layout, &plan, 1e-9);
        let graph = DependencyGraph::for_plan(&layout, &plan).unwrap();
        assert!(graph.dependencies() > 0 && graph.dependencies() < graph.before_reduction);
    }

    #[test]
    fn every_wait_for_names_a_step_started_earlier_in_processing_order() {
        let (layout, plan) = example("trans-panel.json", "trans-panel.best.plan.json");
        let graph = DependencyGraph::for_plan(&layout, &plan).unwrap();
        for (r, steps) in graph.wait_for.iter().enumerate() {
            for (s, latches) in steps.iter().enumerate() {
                for l in latches {
                    assert_ne!(l.robot, r);
                    assert!(graph.nominal[l.robot][l.at.step].order < graph.nominal[r][s].order);
                    assert!((0.0..=1.0).contains(&l.at.progress));
                }
            }
        }
    }

    #[test]
    fn a_robot_without_welds_has_no_steps_and_nobody_waits_for_it_to_leave_a_clear_home() {
        let (layout, _) = example("tiny-wait.json", "tiny-wait.plan.json");
        let plan = Plan::from_json_str(&layout, r#"{"sequences": {"R1": ["W1", "W2"]}}"#).unwrap();
        let graph = DependencyGraph::for_plan(&layout, &plan).unwrap();
        let program = Interlock::new(&layout, &graph);
        assert_eq!(program.robots[1].id, "R2");
        assert!(program.robots[1].steps.is_empty());
        assert_eq!(program.dependencies, 0);
        assert_nominal_replay(&layout, &plan, 1e-9);
    }

    #[test]
    fn a_plan_with_a_deadlock_gets_an_error_naming_the_first_one() {
        let (layout, plan) = example("tiny-deadlock.json", "tiny-deadlock.plan.json");
        let first = Simulator::new(&layout, DEFAULT_LAMBDA).trace(&plan).unwrap().deadlocks[0].clone();
        match DependencyGraph::for_plan(&layout, &plan) {
            Err(InterlockError::Deadlock { time, robot, involved }) => {
                assert_eq!((time, robot, involved), (first.time, first.robot, first.involved));
            }
            other => panic!("expected a deadlock error, got {other:?}"),
        }
    }

    #[test]
    fn drift_never_breaks_the_best_trans_panel_plan() {
        let (layout, plan) = example("trans-panel.json", "trans-panel.best.plan.json");
        let graph = DependencyGraph::for_plan(&layout, &plan).unwrap();
        let program = Interlock::new(&layout, &graph);
        let mut executor = Executor::new();
        let drift = Perturbation { distribution: Distribution::Uniform, amount: 0.3 };
        for scenario in 0..20u64 {
            let out = executor.run(&graph, &mut |r, m| factor(drift, 3, scenario, r, m)).unwrap();
            assert!(!out.stuck);
            assert_eq!(check(&layout, &program, executor.runs()), vec![], "scenario {scenario}");
        }
    }

    #[test]
    fn the_checker_sees_an_interference_when_a_latch_is_removed() {
        let (layout, plan) = example("tiny-wait.json", "tiny-wait.plan.json");
        let mut graph = DependencyGraph::for_plan(&layout, &plan).unwrap();
        graph.wait_for[1][0].clear();
        let mut executor = Executor::new();
        executor.run(&graph, &mut |_, _| 1.0).unwrap();
        let program = Interlock::new(&layout, &graph);
        let violations = check(&layout, &program, executor.runs());
        assert!(
            violations.iter().any(|v| matches!(v, Violation::Interference { robot, .. } if robot == "R2")),
            "{violations:?}"
        );
    }

    #[test]
    fn a_cycle_of_waits_is_reported_as_stuck_by_the_executor_and_the_checker() {
        let (layout, plan) = example("tiny-wait.json", "tiny-wait.plan.json");
        let mut graph = DependencyGraph::for_plan(&layout, &plan).unwrap();
        let back = latch::Latch { robot: 1, at: latch::Position { step: 0, progress: 0.0 } };
        graph.wait_for[0][0].push(back);
        let mut executor = Executor::new();
        assert!(executor.run(&graph, &mut |_, _| 1.0).unwrap().stuck);
        let program = Interlock::new(&layout, &graph);
        let violations = check(&layout, &program, executor.runs());
        assert!(violations.contains(&Violation::NotStarted { robot: "R1".into(), step: 0 }), "{violations:?}");
        assert!(violations.contains(&Violation::NotStarted { robot: "R2".into(), step: 0 }), "{violations:?}");
    }
}
