//! Batched writes from the workers, applied by the job writer task in one
//! transaction per batch.

use serde_json::Value;

use super::generations::Generation;
use super::jobs::JobStatus;
use crate::domain::optimizer::solver::StopReason;

/// One write a worker asks for.
#[derive(Debug, Clone, PartialEq)]
pub enum WriteOp {
    /// A generation finished.
    Generation {
        /// The job.
        job_id: String,
        /// Its record.
        row: Generation,
    },
    /// A job's ranked values (and fronts) are thinned: only the generations
    /// that are multiples of `stride` keep them.
    ThinRanked {
        /// The job.
        job_id: String,
        /// The new stride.
        stride: u64,
    },
    /// A checkpoint of the optimizer state was taken.
    Checkpoint {
        /// The job.
        job_id: String,
        /// Generations completed in the state.
        generation: u64,
        /// The serialised `SolverState`.
        state: String,
    },
    /// The job ended for good.
    Finish {
        /// The job.
        job_id: String,
        /// `succeeded`, `failed` or `cancelled`.
        status: JobStatus,
        /// Why the run stopped; none when it failed.
        stop_reason: Option<StopReason>,
        /// The best plan and the result summary, when there is a result.
        result: Option<(Value, Value)>,
        /// Robust jobs: every point of the final front with its plan, in order.
        schedules: Vec<Value>,
        /// Why it failed.
        error: Option<String>,
    },
    /// The job stopped for a shutdown and goes back to the queue.
    Requeue {
        /// The job.
        job_id: String,
    },
}
