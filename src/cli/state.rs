//! `weldpath state LAYOUT PLAN --at T [--down R3[:UNTIL]]…`: the start state a
//! plan's nominal simulation has at T; and the start-state parts of
//! `simulate --from`, `solve --from` and `interlocks --from`.

use clap::{Args, ValueEnum};
use std::path::{Path, PathBuf};

use super::CliError;
use super::input::{invalid, print_json, read_layout, read_plan, read_text, write_json};
use crate::domain::layout::Layout;
use crate::domain::plan::Plan;
use crate::domain::simulator::{DEFAULT_LAMBDA, Simulator};
use crate::domain::start_state::{Availability, Residual, StartState, WhenDown};
use crate::domain::validation::Problems;

/// Where robots that go down are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DownMode {
    /// They stand where they are and block.
    InPlace,
    /// They are lifted out of the way.
    Absent,
}

/// Arguments of `weldpath state`.
#[derive(Debug, Args)]
pub struct StateArgs {
    /// The layout JSON file.
    pub layout: PathBuf,
    /// The plan JSON file (a `weldpath solve` result is accepted too).
    pub plan: PathBuf,
    /// The time of the state, s.
    #[arg(long, allow_negative_numbers = true)]
    pub at: f64,
    /// A robot that goes down at T: `R3` for good, `R3:1800` until t = 1800 s. Repeats.
    #[arg(long)]
    pub down: Vec<String>,
    /// Where the robots that go down are.
    #[arg(long, value_enum, default_value_t = DownMode::InPlace)]
    pub when_down: DownMode,
    /// Write the state to this file instead of stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// Runs `weldpath state`.
pub fn run(args: StateArgs) -> Result<(), CliError> {
    let layout = read_layout(&args.layout)?;
    let plan = read_plan(&layout, &args.plan)?;
    if !(args.at.is_finite() && args.at >= 0.0) {
        return Err(CliError::Invalid(vec![format!("--at: {} is not a time ≥ 0 s", args.at)]));
    }
    let how = match args.when_down {
        DownMode::InPlace => WhenDown::InPlace,
        DownMode::Absent => WhenDown::Absent,
    };
    let mut down = Vec::new();
    let mut errors = Vec::new();
    for text in &args.down {
        match Availability::parse_down(text) {
            Ok((id, avail)) => match layout.robot_index(&id) {
                Some(r) if down.iter().any(|&(d, _, _)| d == r) => {
                    errors.push(format!("--down: {id:?} is given twice"))
                }
                Some(r) => down.push((r, avail, how)),
                None => errors.push(format!("--down: unknown robot {id:?}")),
            },
            Err(e) => errors.push(format!("--down: {e}")),
        }
    }
    if !errors.is_empty() {
        return Err(CliError::Invalid(errors));
    }
    let state = Simulator::new(&layout, DEFAULT_LAMBDA)
        .state_at(&plan, args.at, &down)
        .map_err(|e| CliError::Internal(e.to_string()))?;
    match &args.out {
        Some(path) => write_json(path, &state),
        None => print_json(&state),
    }
}

/// Reads a start state file and validates it against `layout`: the
/// residual layout of the remaining welds. Every problem is exit 2.
pub fn read_residual(layout: &Layout, path: &Path) -> Result<Residual, CliError> {
    let text = read_text(path)?;
    let state = StartState::from_json_str(&text).map_err(invalid)?;
    state.residual(layout).map_err(invalid)
}

/// Reads a plan for a start state: of the remaining welds, or a full plan
/// whose done welds are skipped.
pub fn read_plan_from(layout: &Layout, residual: &Residual, path: &Path) -> Result<Plan, CliError> {
    let text = read_text(path)?;
    let value: serde_json::Value = serde_json::from_str(&text).map_err(|e| invalid(Problems::malformed_json(&e)))?;
    let doc = match value.get("plan") {
        Some(plan) if value.get("sequences").is_none() => plan,
        _ => &value,
    };
    residual.read_plan(layout, doc).map_err(invalid)
}
