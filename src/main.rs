//! The `weldpath` binary: parses the command line, sets up logging and runs
//! the chosen subcommand.

use clap::Parser;
use std::process::ExitCode;

use weldpath::cli::{Cli, init_logging, run};

fn main() -> ExitCode {
    let cli = Cli::parse();
    init_logging(cli.log_format);
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            e.report();
            ExitCode::from(e.exit_code())
        }
    }
}
