//! The command line: argument definitions, logging set-up and the
//! subcommands. Each subcommand parses its inputs once into domain types and
//! reports bad input as `PATH: message` lines with exit code 2.

pub mod input;
pub mod interlocks;
pub mod naive;
pub mod recordings;
pub mod robustness;
pub mod serve;
pub mod simulate;
pub mod solve;
pub mod state;
pub mod viewer;

use clap::{Parser, Subcommand, ValueEnum};
use std::io::IsTerminal;

/// weldpath: plans the welding paths of a multi-robot welding cell.
#[derive(Debug, Parser)]
#[command(name = "weldpath", version, about, propagate_version = true)]
pub struct Cli {
    /// Log format on stderr.
    #[arg(long, global = true, value_enum, default_value_t = LogFormat::Text, env = "WELDPATH_LOG_FORMAT")]
    pub log_format: LogFormat,
    /// The subcommand to run.
    #[command(subcommand)]
    pub command: Command,
}

/// How log lines are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum LogFormat {
    /// Human-readable lines.
    Text,
    /// One JSON object per line, for machines.
    Json,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate a plan on a layout and print its summary as JSON.
    Simulate(simulate::SimulateArgs),
    /// Optimize a layout's weld orders and print the result summary as JSON.
    Solve(solve::SolveArgs),
    /// Monte Carlo robustness and slack of a plan, as JSON.
    Robustness(robustness::RobustnessArgs),
    /// The controller program of a plan: every step and the interlocks it waits for.
    Interlocks(interlocks::InterlocksArgs),
    /// The start state a plan's nominal simulation has at a time T, for re-planning.
    State(state::StateArgs),
    /// Print the naive baseline plan of a layout as JSON.
    Naive(naive::NaiveArgs),
    /// Run the HTTP service: layouts, optimization jobs, simulation.
    Serve(serve::ServeArgs),
    /// Write the viewer as one self-contained HTML file for trace files without a server.
    Viewer(viewer::ViewerArgs),
    /// Print the OpenAPI document of the HTTP service.
    #[command(hide = true)]
    Openapi,
}

/// Why a command failed; decides the exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// The input was invalid: exit code 2, one `PATH: message` line per problem.
    #[error("invalid input")]
    Invalid(Vec<String>),
    /// Something failed inside weldpath: exit code 1.
    #[error("{0}")]
    Internal(String),
}

impl CliError {
    /// The process exit code for this error.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::Invalid(_) => 2,
            CliError::Internal(_) => 1,
        }
    }

    /// Writes the error to stderr.
    pub fn report(&self) {
        match self {
            CliError::Invalid(lines) => lines.iter().for_each(|l| eprintln!("{l}")),
            CliError::Internal(msg) => eprintln!("error: {msg}"),
        }
    }
}

/// Installs the tracing subscriber: an environment filter (`RUST_LOG`,
/// default `info`), text or JSON lines on stderr.
pub fn init_logging(format: LogFormat) {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt().with_env_filter(filter).with_writer(std::io::stderr);
    // A second initialisation (in tests) is harmless, so its error is ignored.
    let _ = match format {
        LogFormat::Text => builder.with_ansi(std::io::stderr().is_terminal()).try_init(),
        LogFormat::Json => builder.json().try_init(),
    };
}

/// Runs the parsed command.
pub fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Simulate(args) => simulate::run(args),
        Command::Solve(args) => solve::run(args),
        Command::Robustness(args) => robustness::run(args),
        Command::Interlocks(args) => interlocks::run(args),
        Command::Naive(args) => naive::run(args),
        Command::State(args) => state::run(args),
        Command::Serve(args) => serve::run(args),
        Command::Viewer(args) => viewer::run(args),
        Command::Openapi => input::write_stdout(&crate::http::openapi_json()),
    }
}
