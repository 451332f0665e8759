//! A drift playback: one seeded drift scenario of a plan, executed
//! free-running (the simulator, first come first served at every band) and
//! interlocked (each step waits for its interlocks), as two traces on one
//! clock, with both executions' Monte Carlo figures over the same seed.
//!
//! Both executions meet the same drift on the same motion: the robust
//! module's factors, which depend only on (seed, scenario, weld, motion kind).

use serde::Serialize;

use super::analysis::Execution;
use super::interlocks::trace_interlocks;
use super::viewer::ViewerTrace;
use crate::domain::interlock::monte_carlo::{ExecutionFigures, free_figures, interlocked_figures};
use crate::domain::interlock::{DependencyGraph, Executor, InterlockError, StepRun};
use crate::domain::layout::Layout;
use crate::domain::optimizer::params::Distribution;
use crate::domain::plan::Plan;
use crate::domain::robust::monte_carlo::{MonteCarloError, Perturbation, factor};
use crate::domain::simulator::{DEFAULT_LAMBDA, SimulationError, Simulator};
use crate::domain::trace::{MotionRecord, RobotSummary, Summary, Trace};

/// Identifies the document.
pub const FORMAT: &str = "weldpath-drift";
/// The document's version.
pub const VERSION: u32 = 1;
/// Most Monte Carlo scenarios one playback may ask for.
pub const MAX_SAMPLES: usize = 5000;

/// Which scenario to play, and how many to summarise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriftRequest {
    /// The drift's seed.
    pub seed: u64,
    /// The scenario played, numbered from 0.
    pub scenario: u64,
    /// The drift: distribution and amount.
    pub perturbation: Perturbation,
    /// Scenarios 0.. of the Monte Carlo figures, at most [`MAX_SAMPLES`].
    pub samples: usize,
}

/// Why no drift playback could be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DriftError {
    /// A parameter is out of range.
    #[error("{parameter}: {message}")]
    Invalid {
        /// The parameter's name.
        parameter: &'static str,
        /// What is wrong with it.
        message: String,
    },
    /// The plan has no interlocks (its nominal simulation deadlocks) or could not be simulated.
    #[error(transparent)]
    Interlock(#[from] InterlockError),
    /// An execution failed.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
}

impl From<MonteCarloError> for DriftError {
    fn from(e: MonteCarloError) -> DriftError {
        match e {
            MonteCarloError::Simulation(s) => DriftError::Simulation(s),
            // Nothing sets the stop flag of a playback.
            MonteCarloError::Interrupted => DriftError::Invalid { parameter: "samples", message: e.to_string() },
        }
    }
}

impl DriftRequest {
    /// Checks the ranges: amount in [0, 1), samples in 1..=[`MAX_SAMPLES`].
    pub fn validate(&self) -> Result<(), DriftError> {
        let a = self.perturbation.amount;
        if !(a.is_finite() && (0.0..1.0).contains(&a)) {
            return Err(DriftError::Invalid {
                parameter: "perturbation",
                message: format!("must be in [0, 1), got {a}"),
            });
        }
        if !(1..=MAX_SAMPLES).contains(&self.samples) {
            return Err(DriftError::Invalid {
                parameter: "samples",
                message: format!("must be in 1..={MAX_SAMPLES}, got {}", self.samples),
            });
        }
        Ok(())
    }
}

/// Both executions' Monte Carlo figures over scenarios `0..samples`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct DriftFigures {
    /// The free-running simulator's.
    pub free: ExecutionFigures,
    /// The interlocked execution's (P(deadlock) is 0 by construction).
    pub interlocked: ExecutionFigures,
}

/// One drift scenario, executed both ways.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DriftPlayback {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u32,
    /// The drift's seed.
    pub seed: u64,
    /// The scenario played.
    pub scenario: u64,
    /// `uniform` or `normal`.
    pub distribution: Distribution,
    /// p for uniform, σ for normal.
    #[serde(serialize_with = "crate::domain::finite::number")]
    pub perturbation: f64,
    /// The free-running execution of the scenario: a version 2 trace, `execution: free`, no interlocks.
    pub free: ViewerTrace,
    /// The interlocked execution of the scenario: a version 2 trace,
    /// `execution: interlocked`, its waits `interlock_wait` events, its interlocks in its times.
    pub interlocked: ViewerTrace,
    /// Both executions over scenarios `0..samples` of the same seed.
    pub figures: DriftFigures,
}

/// Plays scenario `request.scenario` of `plan` on `layout` both ways. A
/// plan whose nominal simulation deadlocks has no interlocks:
/// [`InterlockError::Deadlock`], naming the first deadlock.
pub fn drift_playback(layout: &Layout, plan: &Plan, request: DriftRequest) -> Result<DriftPlayback, DriftError> {
    request.validate()?;
    let DriftRequest { seed, scenario, perturbation: p, samples } = request;
    let mut sim = Simulator::new(layout, DEFAULT_LAMBDA);
    let graph = DependencyGraph::build(&mut sim, plan)?;
    let drift = |r, m: &_| factor(p, seed, scenario, r, m);
    let free_trace = sim.trace_perturbed(plan, &mut |r, m| drift(r, m))?;
    let mut executor = Executor::new();
    let out = executor.run(&graph, &mut |r, m| drift(r, m))?;
    if out.stuck {
        return Err(InterlockError::Inconsistent("a step of the interlocked execution never started".into()).into());
    }
    let runs = executor.runs();
    let interlocked_trace = executed_trace(layout, plan, &graph, runs);
    let interlocks = trace_interlocks(layout, &graph, runs);
    let figures = DriftFigures {
        free: free_figures(&mut sim, plan, p, seed, 0, samples)?,
        interlocked: interlocked_figures(&mut executor, &graph, p, seed, 0, samples, &mut |_, _| {})?,
    };
    Ok(DriftPlayback {
        format: FORMAT.to_string(),
        version: VERSION,
        seed,
        scenario,
        distribution: p.distribution,
        perturbation: p.amount,
        free: ViewerTrace::of_execution(layout, plan, free_trace, Execution::Free, Vec::new()),
        interlocked: ViewerTrace::of_execution(layout, plan, interlocked_trace, Execution::Interlocked, interlocks),
        figures,
    })
}

/// The trace of an interlocked execution of `graph`: its steps as motion
/// records in start order (ties by robot), each wait naming the robot whose
/// interlock held it; no deadlocks.
fn executed_trace(layout: &Layout, plan: &Plan, graph: &DependencyGraph, runs: &[Vec<StepRun>]) -> Trace {
    let mut motions = Vec::with_capacity(graph.steps.total());
    let mut robots = Vec::with_capacity(layout.robots.len());
    for (r, robot) in layout.robots.iter().enumerate() {
        for (s, (step, run)) in graph.steps.robots[r].iter().zip(&runs[r]).enumerate() {
            let m = &step.motion;
            let holder = run.held_by.map(|i| graph.wait_for[r][s][i].robot);
            motions.push(MotionRecord {
                robot: robot.id.clone(),
                weld: m.weld_index().map(|w| layout.welds[w].id.clone()),
                kind: m.kind,
                start: run.start,
                end: run.end,
                from: m.from,
                to: m.to,
                wait_before: run.wait,
                waited_for: holder.map(|h| layout.robots[h].id.clone()).into_iter().collect(),
                deadlock: false,
                robot_index: r,
            });
        }
        robots.push(RobotSummary {
            id: robot.id.clone(),
            completion_time: runs[r].last().map_or(0.0, |s| s.end),
            wait_time: runs[r].iter().map(|s| s.wait).sum(),
            welds: plan.sequences.get(r).map_or(0, Vec::len),
        });
    }
    motions.sort_by(|a, b| a.start.total_cmp(&b.start));
    let makespan = robots.iter().map(|r| r.completion_time).fold(0.0, f64::max);
    let total_wait = robots.iter().map(|r| r.wait_time).sum();
    Trace {
        summary: Summary { makespan, deadlocks: 0, objective: makespan, total_wait, robots },
        motions,
        deadlocks: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::export::analysis::EventKind;

    fn best() -> (Layout, Plan) {
        crate::domain::examples::example("trans-panel.json", "trans-panel.best.plan.json")
    }

    fn request(scenario: u64, amount: f64) -> DriftRequest {
        let perturbation = Perturbation { distribution: Distribution::Uniform, amount };
        DriftRequest { seed: 1, scenario, perturbation, samples: 40 }
    }

    /// The first scenario in which the free-running best plan deadlocks at ±10 %.
    fn deadlocking_scenario(layout: &Layout, plan: &Plan) -> u64 {
        let mut sim = Simulator::new(layout, DEFAULT_LAMBDA);
        let p = request(0, 0.1).perturbation;
        (0..100)
            .find(|&s| sim.evaluate_perturbed(plan, &mut |r, m| factor(p, 1, s, r, m)).unwrap().deadlocks > 0)
            .unwrap()
    }

    #[test]
    fn both_executions_meet_the_same_drift_and_only_the_free_one_deadlocks() {
        let (layout, plan) = best();
        let scenario = deadlocking_scenario(&layout, &plan);
        let d = drift_playback(&layout, &plan, request(scenario, 0.1)).unwrap();
        assert_eq!((d.free.execution, d.interlocked.execution), (Execution::Free, Execution::Interlocked));
        // The free-running trace is the simulator's under the scenario's factors.
        let p = request(scenario, 0.1).perturbation;
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let out = sim.evaluate_perturbed(&plan, &mut |r, m| factor(p, 1, scenario, r, m)).unwrap();
        assert_eq!(d.free.trace.summary.makespan, out.makespan);
        assert!(d.free.trace.summary.deadlocks > 0);
        assert!(d.free.analysis.events.iter().any(|e| e.kind == EventKind::Deadlock));
        assert!(d.free.interlocks.is_empty());
        // The interlocked one: same motions (kind, weld, drifted duration), no deadlock.
        let (f, i) = (&d.free.trace, &d.interlocked.trace);
        assert_eq!(i.summary.deadlocks, 0);
        assert!(i.deadlocks.is_empty());
        for r in &layout.robots {
            let a: Vec<_> = f.motions.iter().filter(|m| m.robot == r.id).collect();
            let b: Vec<_> = i.motions.iter().filter(|m| m.robot == r.id).collect();
            assert_eq!(a.len(), b.len(), "{}", r.id);
            for (x, y) in a.iter().zip(&b) {
                assert_eq!((x.kind, &x.weld), (y.kind, &y.weld));
                assert!(((x.end - x.start) - (y.end - y.start)).abs() < 1e-9);
            }
        }
        // Every interlock holds before its step starts; the held ones are the interlock waits.
        assert!(!d.interlocked.interlocks.is_empty());
        assert!(d.interlocked.interlocks.iter().all(|l| l.released <= l.start + 1e-12));
        let held: Vec<_> = d.interlocked.interlocks.iter().filter(|l| l.held).collect();
        let waits: Vec<_> =
            d.interlocked.analysis.events.iter().filter(|e| e.kind == EventKind::InterlockWait).collect();
        assert!(!waits.is_empty());
        assert_eq!(held.len(), waits.len());
        assert!(d.interlocked.analysis.events.iter().all(|e| e.kind == EventKind::InterlockWait));
        for w in &waits {
            let l = held.iter().find(|l| l.robot == w.robot && (l.start - (w.time + w.duration)).abs() < 1e-9).unwrap();
            assert_eq!(w.partners, std::slice::from_ref(&l.wait_for.robot));
            assert!((l.released - l.start).abs() < 1e-9);
        }
        let total: f64 = waits.iter().map(|e| e.duration).sum();
        assert!((total - i.summary.total_wait).abs() < 1e-6);
        // The figures: interlocked never deadlocks, free-running does at ±10 %.
        assert_eq!(d.figures.interlocked.figures.deadlock_probability, 0.0);
        assert!(d.figures.free.figures.deadlock_probability > 0.0);
        assert_eq!(d.figures.free.figures.samples, 40);
    }

    #[test]
    fn the_nominal_trace_carries_the_program_at_the_simulators_times() {
        let (layout, plan) = best();
        let trace = Simulator::new(&layout, DEFAULT_LAMBDA).trace(&plan).unwrap();
        let v = ViewerTrace::new(&layout, &plan, trace);
        let graph = DependencyGraph::for_plan(&layout, &plan).unwrap();
        assert_eq!(v.interlocks.len(), graph.dependencies());
        for l in &v.interlocks {
            let r = layout.robots.iter().position(|x| x.id == l.robot).unwrap();
            let motion = v.trace.motions.iter().filter(|m| m.robot == l.robot).nth(l.step).unwrap();
            assert!((motion.start - l.start).abs() < 1e-9);
            assert!((graph.nominal[r][l.step].start - l.start).abs() < 1e-9);
            assert!(l.released <= l.start + 1e-9);
        }
    }

    #[test]
    fn a_plan_that_deadlocks_has_no_playback_and_its_trace_no_interlocks() {
        let dir = env!("CARGO_MANIFEST_DIR");
        let read = |n: &str| std::fs::read_to_string(format!("{dir}/examples/{n}")).unwrap();
        let layout = Layout::from_json_str(&read("trans-panel.json")).unwrap();
        let plan = Plan::from_json_str(&layout, &read("trans-panel.plan.json")).unwrap();
        assert!(matches!(
            drift_playback(&layout, &plan, request(0, 0.1)),
            Err(DriftError::Interlock(InterlockError::Deadlock { .. }))
        ));
        let trace = Simulator::new(&layout, DEFAULT_LAMBDA).trace(&plan).unwrap();
        assert!(ViewerTrace::new(&layout, &plan, trace).interlocks.is_empty());
    }

    #[test]
    fn out_of_range_parameters_are_refused() {
        let (layout, plan) = best();
        for (amount, samples, parameter) in
            [(1.0, 10, "perturbation"), (f64::NAN, 10, "perturbation"), (0.1, 0, "samples")]
        {
            let r = DriftRequest { samples, ..request(0, amount) };
            match drift_playback(&layout, &plan, r) {
                Err(DriftError::Invalid { parameter: p, .. }) => assert_eq!(p, parameter),
                other => panic!("{other:?}"),
            }
        }
        let r = DriftRequest { samples: MAX_SAMPLES + 1, ..request(0, 0.1) };
        assert!(matches!(drift_playback(&layout, &plan, r), Err(DriftError::Invalid { parameter: "samples", .. })));
    }
}
