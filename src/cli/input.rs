//! Reading input files into validated domain types, with problems turned
//! into `PATH: message` lines.

use std::path::Path;

use super::CliError;
use crate::domain::layout::Layout;
use crate::domain::plan::Plan;
use crate::domain::validation::Problems;

/// Reads a whole file as UTF-8 text; an unreadable file is invalid input.
pub fn read_text(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path)
        .map_err(|e| CliError::Invalid(vec![format!("/: cannot read {}: {e}", path.display())]))
}

/// Turns validation problems into the CLI's error.
pub fn invalid(problems: Problems) -> CliError {
    CliError::Invalid(problems.0.iter().map(ToString::to_string).collect())
}

/// Reads and validates a layout file.
pub fn read_layout(path: &Path) -> Result<Layout, CliError> {
    Layout::from_json_str(&read_text(path)?).map_err(invalid)
}

/// Reads and validates a plan file against `layout`. A `weldpath solve`
/// result is accepted as it is: its `plan` member is used.
pub fn read_plan(layout: &Layout, path: &Path) -> Result<Plan, CliError> {
    let text = read_text(path)?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| invalid(Problems::malformed_json(&e)))?;
    let doc = match value.get("plan") {
        Some(plan) if value.get("sequences").is_none() => plan,
        _ => &value,
    };
    Plan::from_value(layout, doc).map_err(invalid)
}

/// Writes JSON to a file, pretty-printed.
pub fn write_json(path: &Path, value: &impl serde::Serialize) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| CliError::Internal(e.to_string()))?;
    std::fs::write(path, text + "\n").map_err(|e| CliError::Internal(format!("cannot write {}: {e}", path.display())))
}

/// Prints JSON on stdout, pretty-printed.
pub fn print_json(value: &impl serde::Serialize) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value).map_err(|e| CliError::Internal(e.to_string()))?;
    write_stdout(&(text + "\n"))
}

/// Writes to stdout. A reader that closed the pipe early (`| head`) ends
/// the output quietly instead of a panic; other failures are errors.
pub fn write_stdout(text: &str) -> Result<(), CliError> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        Err(e) => Err(CliError::Internal(format!("cannot write to stdout: {e}"))),
    }
}
