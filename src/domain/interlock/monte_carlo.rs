//! Free-running against interlocked execution under the same drift.
//!
//! Both use the robust module's duration factors, which depend only on
//! (seed, scenario, weld, motion kind): scenario s perturbs every motion of
//! the free-running simulator and the same step of the interlocked
//! execution identically (common random numbers).

use serde::Serialize;

use crate::domain::plan::Plan;
use crate::domain::robust::monte_carlo::{
    MonteCarloError, MonteCarloFigures, Perturbation, factor, monte_carlo_makespans, nearest_rank, summarize,
};
use crate::domain::simulator::{SimulationError, Simulator};

use super::executor::{Executor, StepRun};
use super::graph::DependencyGraph;

/// The Monte Carlo figures of one way of executing a plan, with the median.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub struct ExecutionFigures {
    /// Mean, p95, added wait and deadlock probability. For interlocked
    /// execution, `nominal_makespan` and the added wait are against its own
    /// replay at nominal durations, and a deadlock is a step that never
    /// started.
    #[serde(flatten)]
    pub figures: MonteCarloFigures,
    /// Median makespan (nearest rank), s.
    #[serde(serialize_with = "crate::domain::finite::number")]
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
) -> Result<ExecutionFigures, MonteCarloError> {
    let never = std::sync::atomic::AtomicBool::new(false);
    let (_, figures, sorted) = monte_carlo_makespans(sim, plan, p, seed, first_scenario, samples, &never)?;
    Ok(with_median(figures, &sorted))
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::layout::Layout;
    use crate::domain::optimizer::params::Distribution;
    use crate::domain::simulator::DEFAULT_LAMBDA;

    fn best() -> (Layout, Plan) {
        crate::domain::examples::example("trans-panel.json", "trans-panel.best.plan.json")
    }

    #[test]
    fn without_drift_both_executions_give_the_nominal_makespan() {
        let (layout, plan) = best();
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let graph = DependencyGraph::build(&mut sim, &plan).unwrap();
        let p = Perturbation { distribution: Distribution::Uniform, amount: 0.0 };
        let free = free_figures(&mut sim, &plan, p, 1, 0, 5).unwrap();
        let mut seen = Vec::new();
        let locked = interlocked_figures(&mut Executor::new(), &graph, p, 1, 0, 5, &mut |s, _| seen.push(s)).unwrap();
        assert_eq!(seen, [0, 1, 2, 3, 4]);
        for f in [&free, &locked] {
            assert!((f.figures.nominal_makespan - graph.nominal_makespan).abs() < 1e-9);
            assert_eq!(f.p50_makespan, f.figures.nominal_makespan);
            assert_eq!(f.figures.p95_makespan, f.figures.nominal_makespan);
            assert_eq!(f.figures.deadlock_probability, 0.0);
            assert!(f.figures.mean_added_wait.abs() < 1e-9);
        }
    }

    #[test]
    fn under_drift_only_the_free_running_cell_deadlocks() {
        let (layout, plan) = best();
        let mut sim = Simulator::new(&layout, DEFAULT_LAMBDA);
        let graph = DependencyGraph::build(&mut sim, &plan).unwrap();
        let p = Perturbation { distribution: Distribution::Uniform, amount: 0.1 };
        let free = free_figures(&mut sim, &plan, p, 1, 0, 40).unwrap();
        let locked = interlocked_figures(&mut Executor::new(), &graph, p, 1, 0, 40, &mut |_, _| {}).unwrap();
        assert!(free.figures.deadlock_probability > 0.2, "{free:?}");
        assert_eq!(locked.figures.deadlock_probability, 0.0);
        assert!(locked.p50_makespan <= locked.figures.p95_makespan);
        assert!(locked.figures.p95_makespan < free.figures.p95_makespan);
    }
}
