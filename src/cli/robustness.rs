//! `weldpath robustness LAYOUT PLAN`: Monte Carlo figures and slack of any plan.

use clap::Args;
use serde_json::json;
use std::path::PathBuf;

use super::CliError;
use super::input::{print_json, read_layout, read_plan};
use super::simulate::parse_lambda;
use crate::domain::optimizer::params::Distribution;
use crate::domain::robust::monte_carlo::{Perturbation, figures};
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
}

/// Parses a percentage in [0, 100], with or without `%`, into a fraction.
pub fn parse_percentage(s: &str) -> Result<f64, String> {
    let number = s.trim().trim_end_matches('%').trim();
    match number.parse::<f64>() {
        Ok(x) if x.is_finite() && (0.0..=100.0).contains(&x) => Ok(x / 100.0),
        _ => Err(format!("expected a percentage between 0 and 100, such as 10%, got {s:?}")),
    }
}

/// Runs `weldpath robustness`.
pub fn run(args: RobustnessArgs) -> Result<(), CliError> {
    let layout = read_layout(&args.layout)?;
    let plan = read_plan(&layout, &args.plan)?;
    let internal = |e: crate::domain::simulator::SimulationError| CliError::Internal(e.to_string());
    let p = Perturbation { distribution: args.distribution, amount: args.perturbation };
    let f = figures(&layout, &plan, args.lambda, p, args.seed, args.samples as usize)
        .map_err(|e| CliError::Internal(e.to_string()))?;
    let (_, slack) =
        SlackMeter::new(&layout).measure(&mut Simulator::new(&layout, args.lambda), &plan).map_err(internal)?;
    print_json(&json!({
        "samples": f.samples,
        "distribution": args.distribution.as_str(),
        "perturbation": args.perturbation,
        "nominal_makespan": f.nominal_makespan,
        "mean_makespan": f.mean_makespan,
        "p95_makespan": f.p95_makespan,
        "mean_added_wait": f.mean_added_wait,
        "deadlock_probability": f.deadlock_probability,
        "slack": slack,
        "seed": args.seed,
    }))
}
