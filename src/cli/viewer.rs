//! `weldpath viewer --out FILE`: the viewer as one self-contained HTML file,
//! for opening trace files without a server (file mode through `file://`).

use clap::Args;
use std::path::PathBuf;

use super::CliError;
use crate::http::viewer::standalone::standalone_html;

/// Arguments of `weldpath viewer`.
#[derive(Debug, Args)]
pub struct ViewerArgs {
    /// Where to write the page, for example `weldpath-viewer.html`.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `weldpath viewer`.
pub fn run(args: ViewerArgs) -> Result<(), CliError> {
    let html = standalone_html().map_err(|e| CliError::Internal(e.to_string()))?;
    std::fs::write(&args.out, html).map_err(|e| CliError::Invalid(vec![format!("{}: {e}", args.out.display())]))
}
