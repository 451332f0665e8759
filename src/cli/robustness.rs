//! `weldpath robustness LAYOUT PLAN`: Monte Carlo figures and slack of any plan.

use clap::{Args, ValueEnum};
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

use super::CliError;
use super::input::{print_json, read_layout, read_plan};
use super::interlocks::build_graph;
use super::simulate::parse_lambda;
use crate::domain::interlock::monte_carlo::{free_figures, interlocked_figures};
use crate::domain::interlock::{Executor, Interlock, check};
use crate::domain::optimizer::params::Distribution;
use crate::domain::robust::monte_carlo::Perturbation;
use crate::domain::robust::slack::SlackMeter;
use crate::domain::simulator::{DEFAULT_LAMBDA, Simulator};

/// Arguments of `weldpath robustness`.
#[derive(Debug, Args)]
pub struct RobustnessArgs {
    /// The layout JSON file.
    pub layout: PathBuf,
    /// The plan JSON file (a `weldpath solve` result is accepted too).
    pub plan: PathBuf,
    /// Perturbed scenarios to simulate.
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..=1_000_000), env = "WELDPATH_SAMPLES")]
    pub samples: u64,
    /// Perturbation as a percentage: p for uniform, σ for normal (`10%` or `10`).
    #[arg(long, default_value = "10%", value_parser = parse_percentage, env = "WELDPATH_PERTURBATION")]
    pub perturbation: f64,
    /// Distribution of the duration factors.
    #[arg(long, default_value = "uniform", value_parser = |s: &str| s.parse::<Distribution>(), env = "WELDPATH_DISTRIBUTION")]
    pub distribution: Distribution,
    /// Seed of the scenarios.
    #[arg(long, default_value_t = 1, env = "WELDPATH_SEED")]
    pub seed: u64,
    /// Deadlock penalty λ in seconds.
    #[arg(long, default_value_t = DEFAULT_LAMBDA, value_parser = parse_lambda, env = "WELDPATH_LAMBDA")]
    pub lambda: f64,
    /// Which executions to measure: the free-running simulator, the plan's
    /// interlocks, or both on the same scenarios. Interlocks need a plan
    /// whose nominal simulation has no deadlock.
    #[arg(long, value_enum, default_value_t = Execution::Both, env = "WELDPATH_EXECUTION")]
    pub execution: Execution,
}

/// Parses a percentage in [0, 100], with or without `%`, into a fraction.
pub fn parse_percentage(s: &str) -> Result<f64, String> {
    let number = s.trim().trim_end_matches('%').trim();
    match number.parse::<f64>() {
        Ok(x) if x.is_finite() && (0.0..=100.0).contains(&x) => Ok(x / 100.0),
        _ => Err(format!("expected a percentage between 0 and 100, such as 10%, got {s:?}")),
    }
}

/// Which executions `weldpath robustness` measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Execution {
    /// The free-running simulator: first come, first served at every boundary band.
    Free,
    /// The plan's interlocks: the order of passing kept, the timing floating.
    Interlocked,
    /// Both, side by side on the same scenarios.
    Both,
}

/// Runs `weldpath robustness`.
pub fn run(args: RobustnessArgs) -> Result<(), CliError> {
    let layout = read_layout(&args.layout)?;
    let plan = read_plan(&layout, &args.plan)?;
    let internal = |e: crate::domain::simulator::SimulationError| CliError::Internal(e.to_string());
    let p = Perturbation { distribution: args.distribution, amount: args.perturbation };
    let samples = args.samples as usize;
    let mut sim = Simulator::new(&layout, args.lambda);
    let graph = match args.execution {
        Execution::Free => None,
        Execution::Interlocked | Execution::Both => Some(build_graph(&layout, &plan).map_err(|e| match e {
            CliError::Invalid(lines) => CliError::Invalid(
                lines.into_iter().map(|l| l + "; --execution free measures it without interlocks").collect(),
            ),
            other => other,
        })?),
    };
    let nominal = sim.evaluate(&plan).map_err(internal)?;
    let (_, slack) = SlackMeter::new(&layout).measure(&mut sim, &plan).map_err(internal)?;
    let mut out = json!({
        "samples": samples,
        "distribution": args.distribution.as_str(),
        "perturbation": args.perturbation,
        "seed": args.seed,
        "nominal_makespan": nominal.makespan,
        "nominal_deadlocks": nominal.deadlocks,
        "slack": slack,
    });
    if args.execution != Execution::Interlocked {
        let started = Instant::now();
        let free =
            free_figures(&mut sim, &plan, p, args.seed, 0, samples).map_err(|e| CliError::Internal(e.to_string()))?;
        tracing::info!(elapsed_s = started.elapsed().as_secs_f64(), "free-running Monte Carlo done");
        out["free"] = serde_json::to_value(free).map_err(|e| CliError::Internal(e.to_string()))?;
    }
    if let Some(graph) = &graph {
        let program = Interlock::new(&layout, graph);
        let mut executor = Executor::new();
        let started = Instant::now();
        let figures =
            interlocked_figures(&mut executor, graph, p, args.seed, 0, samples, &mut |_, _| {}).map_err(internal)?;
        tracing::info!(elapsed_s = started.elapsed().as_secs_f64(), "interlocked Monte Carlo done");
        // The same scenarios again, each run checked by the independent checker.
        let (mut checked, mut violations) = (0usize, 0usize);
        interlocked_figures(&mut executor, graph, p, args.seed, 0, samples, &mut |_, runs| {
            checked += 1;
            violations += check(&layout, &program, runs).len();
        })
        .map_err(internal)?;
        let mut v = serde_json::to_value(figures).map_err(|e| CliError::Internal(e.to_string()))?;
        v["dependencies"] = json!(graph.dependencies());
        v["dependencies_before_reduction"] = json!(graph.before_reduction);
        v["checked_scenarios"] = json!(checked);
        v["violations"] = json!(violations);
        out["interlocked"] = v;
    }
    print_json(&out)
}
