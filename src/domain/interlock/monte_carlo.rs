//! Free-running against interlocked execution under the same drift.
//!
//! Both use the robust module's duration factors, which depend only on
//! (seed, scenario, weld, motion kind): scenario s perturbs every motion of
//! the free-running simulator and the same step of the interlocked
//! execution identically (common random numbers).

use serde::Serialize;

use crate::domain::plan::Plan;
use crate::domain::robust::monte_carlo::{MonteCarloFigures, Perturbation, factor, nearest_rank, summarize};
use crate::domain::simulator::{SimulationError, Simulator};

use super::executor::{Executor, StepRun};
use super::graph::DependencyGraph;

/// The Monte Carlo figures of one way of executing a plan, with the median.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExecutionFigures {
    /// Mean, p95, added wait and deadlock probability. For interlocked
    /// execution, `nominal_makespan` and the added wait are against its own
    /// replay at nominal durations, and a deadlock is a step that never
    /// started.
    #[serde(flatten)]
    pub figures: MonteCarloFigures,
    /// Median makespan (nearest rank), s.
    pub p50_makespan: f64,
}

fn with_median(figures: MonteCarloFigures, sorted: &[f64]) -> ExecutionFigures {
    let p50_makespan = nearest_rank(sorted, 0.5).unwrap_or(figures.nominal_makespan);
    ExecutionFigures { figures, p50_makespan }
}

/// The free-running simulator's figures over `samples` scenarios numbered from `first_scenario`.
pub fn free_figures(
    sim: &mut Simulator<'_>,
    plan: &Plan,
    p: Perturbation,
    seed: u64,
    first_scenario: u64,
    samples: usize,
) -> Result<ExecutionFigures, SimulationError> {
    let nominal = sim.evaluate(plan)?;
    let mut makespans = Vec::with_capacity(samples);
    let (mut wait, mut deadlocked) = (0.0, 0usize);
    for scenario in first_scenario..first_scenario + samples as u64 {
        let out = sim.evaluate_perturbed(plan, &mut |r, m| factor(p, seed, scenario, r, m))?;
        makespans.push(out.makespan);
        wait += out.total_wait;
        deadlocked += usize::from(out.deadlocks > 0);
    }
    let figures = summarize(nominal.makespan, nominal.total_wait, &mut makespans, wait, deadlocked);
    Ok(with_median(figures, &makespans))
}

/// The interlocked execution's figures over the same scenarios.
/// `inspect(scenario, runs)` sees every scenario's executed steps, for a check.
pub fn interlocked_figures(
    executor: &mut Executor,
    graph: &DependencyGraph,
    p: Perturbation,
    seed: u64,
    first_scenario: u64,
    samples: usize,
    inspect: &mut dyn FnMut(u64, &[Vec<StepRun>]),
) -> Result<ExecutionFigures, SimulationError> {
    let nominal = executor.run(graph, &mut |_, _| 1.0)?;
    let mut makespans = Vec::with_capacity(samples);
    let (mut wait, mut stuck) = (0.0, 0usize);
    for scenario in first_scenario..first_scenario + samples as u64 {
        let out = executor.run(graph, &mut |r, m| factor(p, seed, scenario, r, m))?;
        inspect(scenario, executor.runs());
        makespans.push(out.makespan);
        wait += out.total_wait;
        stuck += usize::from(out.stuck);
    }
    let figures = summarize(nominal.makespan, nominal.total_wait, &mut makespans, wait, stuck);
    Ok(with_median(figures, &makespans))
}
