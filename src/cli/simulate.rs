//! `weldpath simulate LAYOUT PLAN`: the summary of one plan, and optionally its trace.

use clap::Args;
use std::path::PathBuf;
use std::time::Instant;

use super::CliError;
use super::input::{print_json, read_layout, read_plan};
use crate::domain::export::{TraceFormat, render_trace};
use crate::domain::simulator::{DEFAULT_LAMBDA, Simulator};

/// Arguments of `weldpath simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The layout JSON file.
    pub layout: PathBuf,
    /// The plan JSON file (a `weldpath solve` result is accepted too).
    pub plan: PathBuf,
    /// Deadlock penalty λ in seconds.
    #[arg(long, default_value_t = DEFAULT_LAMBDA, value_parser = parse_lambda, env = "WELDPATH_LAMBDA")]
    pub lambda: f64,
    /// Write the trace to this file: the summary, every motion and deadlock,
    /// and (json) everything a viewer needs to draw the cell.
    #[arg(long, env = "WELDPATH_TRACE")]
    pub trace: Option<PathBuf>,
    /// Format of the trace file: json (native), chrome (Perfetto / chrome://tracing) or csv.
    #[arg(long, default_value = "json", value_parser = |s: &str| s.parse::<TraceFormat>(), env = "WELDPATH_TRACE_FORMAT")]
    pub trace_format: TraceFormat,
    /// Simulate from this start state (`weldpath state`): PLAN sequences the
    /// remaining welds, or is a full plan whose done welds are skipped.
    #[arg(long, env = "WELDPATH_FROM")]
    pub from: Option<PathBuf>,
    /// Run the evaluation this many times, for timing; the summary is the same.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..), env = "WELDPATH_REPEAT")]
    pub repeat: u64,
}

/// Parses λ: a finite number >= 0.
pub fn parse_lambda(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err(format!("lambda must be a finite number >= 0, got {s:?}")),
    }
}

/// Runs `weldpath simulate`.
pub fn run(args: SimulateArgs) -> Result<(), CliError> {
    let full = read_layout(&args.layout)?;
    let residual = args.from.as_ref().map(|p| super::state::read_residual(&full, p)).transpose()?;
    let (layout, plan) = match &residual {
        Some(res) => (&res.layout, super::state::read_plan_from(&full, res, &args.plan)?),
        None => (&full, read_plan(&full, &args.plan)?),
    };
    let mut sim = Simulator::new(layout, args.lambda);
    let internal = |e: crate::domain::simulator::SimulationError| CliError::Internal(e.to_string());
    let started = Instant::now();
    for _ in 0..args.repeat {
        sim.evaluate(&plan).map_err(internal)?;
    }
    let elapsed = started.elapsed().as_secs_f64();
    if args.repeat > 1 {
        tracing::info!(
            repeat = args.repeat,
            elapsed_s = elapsed,
            per_second = args.repeat as f64 / elapsed.max(1e-12),
            "evaluations timed"
        );
    }
    let summary = sim.summary();
    if let Some(path) = &args.trace {
        let text = render_trace(layout, &plan, args.lambda, args.trace_format)
            .map_err(|e| CliError::Internal(e.to_string()))?;
        std::fs::write(path, text).map_err(|e| CliError::Internal(format!("cannot write {}: {e}", path.display())))?;
    }
    match layout.start.as_deref() {
        // From a state: the same summary, with the state's time and the remaining makespan.
        Some(start) => {
            let mut value = serde_json::to_value(&summary).map_err(|e| CliError::Internal(e.to_string()))?;
            value["t0"] = serde_json::json!(start.t0());
            value["remaining_makespan"] = serde_json::json!((summary.makespan - start.t0()).max(0.0));
            print_json(&value)
        }
        None => print_json(&summary),
    }
}
