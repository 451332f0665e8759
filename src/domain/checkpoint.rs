//! A resumable run's checkpoint: the solver state, tagged with its `kind`
//! (and, inside each state, its `version`), so that a stored checkpoint says
//! what it holds instead of being inferred from the job's parameters.

use serde::{Deserialize, Serialize};

use super::optimizer::solver::SolverState;
use super::robust::solver::RobustState;

/// A stored checkpoint: `{"kind": "makespan" | "robust", "version": N, ...}`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Checkpoint {
    /// The makespan GA's state.
    Makespan(SolverState),
    /// The robust GA's state.
    Robust(RobustState),
}

/// A checkpoint to store, borrowing the state.
#[derive(Debug, Clone, Copy, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum CheckpointRef<'a> {
    /// The makespan GA's state.
    Makespan(&'a SolverState),
    /// The robust GA's state.
    Robust(&'a RobustState),
}

impl Checkpoint {
    /// Reads a stored checkpoint.
    pub fn from_json(text: &str) -> Result<Checkpoint, serde_json::Error> {
        serde_json::from_str(text)
    }
}

impl CheckpointRef<'_> {
    /// The text to store.
    pub fn to_json(&self) -> Result<String, serde_json::Error> {
        serde_json::to_string(self)
    }
}
