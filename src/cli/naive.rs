//! `weldpath naive LAYOUT`: the baseline plan every result is compared with.

use clap::Args;
use std::path::PathBuf;

use super::CliError;
use super::input::{print_json, read_layout};
use crate::domain::naive::naive_plan;

/// Arguments of `weldpath naive`.
#[derive(Debug, Args)]
pub struct NaiveArgs {
    /// The layout JSON file.
    pub layout: PathBuf,
}

/// Runs `weldpath naive`.
pub fn run(args: NaiveArgs) -> Result<(), CliError> {
    let layout = read_layout(&args.layout)?;
    print_json(&naive_plan(&layout).to_value(&layout))
}
