//! `weldpath interlocks LAYOUT PLAN`: the controller program of a plan, the
//! interlocks that make it drift-proof, as JSON or CSV.

use clap::{Args, ValueEnum};
use std::path::PathBuf;
use std::time::Instant;

use super::CliError;
use super::input::{read_layout, read_plan};
use crate::domain::interlock::{DependencyGraph, Executor, Interlock, InterlockError, interlocks_csv};
use crate::domain::layout::Layout;
use crate::domain::plan::Plan;

/// The file format of the program.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ProgramFormat {
    /// The versioned `weldpath-interlocks` document.
    Json,
    /// One row per interlock, for people.
    Csv,
}

/// Arguments of `weldpath interlocks`.
#[derive(Debug, Args)]
pub struct InterlocksArgs {
    /// The layout JSON file.
    pub layout: PathBuf,
    /// The plan JSON file (a `weldpath solve` result is accepted too).
    pub plan: PathBuf,
    /// The program from this start state (`weldpath state`): steps count from 0 at t0.
    #[arg(long, env = "WELDPATH_FROM")]
    pub from: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = ProgramFormat::Json, env = "WELDPATH_FORMAT")]
    pub format: ProgramFormat,
    /// Write the program to this file instead of stdout.
    #[arg(long, env = "WELDPATH_OUT")]
    pub out: Option<PathBuf>,
}

/// Builds the dependency graph of `plan`; a plan whose nominal simulation
/// deadlocks is invalid input, reported with its first deadlock.
pub fn build_graph(layout: &Layout, plan: &Plan) -> Result<DependencyGraph, CliError> {
    let started = Instant::now();
    let graph = DependencyGraph::for_plan(layout, plan).map_err(|e| match e {
        InterlockError::Deadlock { .. } => CliError::Invalid(vec![format!("/: {e}")]),
        other => CliError::Internal(other.to_string()),
    })?;
    tracing::info!(
        dependencies = graph.dependencies(),
        before_reduction = graph.before_reduction,
        build_ms = started.elapsed().as_secs_f64() * 1e3,
        "interlocks built"
    );
    Ok(graph)
}

/// Runs `weldpath interlocks`.
pub fn run(args: InterlocksArgs) -> Result<(), CliError> {
    let full = read_layout(&args.layout)?;
    let residual = args.from.as_ref().map(|p| super::state::read_residual(&full, p)).transpose()?;
    let (layout, plan) = match &residual {
        Some(res) => (&res.layout, super::state::read_plan_from(&full, res, &args.plan)?),
        None => (&full, read_plan(&full, &args.plan)?),
    };
    let graph = build_graph(layout, &plan)?;
    let text = match args.format {
        ProgramFormat::Json => {
            let program = Interlock::new(layout, &graph);
            serde_json::to_string_pretty(&program).map_err(|e| CliError::Internal(e.to_string()))? + "\n"
        }
        ProgramFormat::Csv => {
            let mut executor = Executor::new();
            executor.run(&graph, &mut |_, _| 1.0).map_err(|e| CliError::Internal(e.to_string()))?;
            interlocks_csv(layout, &graph, executor.runs())
        }
    };
    match &args.out {
        Some(path) => {
            std::fs::write(path, text).map_err(|e| CliError::Internal(format!("cannot write {}: {e}", path.display())))
        }
        None => super::input::write_stdout(&text),
    }
}
