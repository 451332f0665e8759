//! The `jobs` table: the queue, each job's lifecycle and its idempotency key.

use crate::domain::optimizer::params::Parameters;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use sqlx::FromRow;
use sqlx::types::Json;

/// Where a job is in its lifecycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, sqlx::Type)]
#[serde(rename_all = "lowercase")]
#[sqlx(type_name = "TEXT", rename_all = "lowercase")]
#[cfg_attr(feature = "openapi", derive(utoipa::ToSchema))]
pub enum JobStatus {
    /// Waiting for worker slots.
    Queued,
    /// A worker runs it.
    Running,
    /// It finished normally; a result exists.
    Succeeded,
    /// It could not run; `error` says why.
    Failed,
    /// It was cancelled; a result exists if it had started.
    Cancelled,
}

impl JobStatus {
    /// Every status, in lifecycle order.
    pub const ALL: [JobStatus; 5] =
        [JobStatus::Queued, JobStatus::Running, JobStatus::Succeeded, JobStatus::Failed, JobStatus::Cancelled];

    /// The name used in JSON and in the database.
    pub fn as_str(self) -> &'static str {
        match self {
            JobStatus::Queued => "queued",
            JobStatus::Running => "running",
            JobStatus::Succeeded => "succeeded",
            JobStatus::Failed => "failed",
            JobStatus::Cancelled => "cancelled",
        }
    }

    /// Whether the job has finished for good.
    pub fn is_finished(self) -> bool {
        matches!(self, JobStatus::Succeeded | JobStatus::Failed | JobStatus::Cancelled)
    }
}

impl std::str::FromStr for JobStatus {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        JobStatus::ALL
            .into_iter()
            .find(|st| st.as_str() == s)
            .ok_or_else(|| format!("unknown status {s:?}: expected queued, running, succeeded, failed or cancelled"))
    }
}

pub use crate::domain::optimizer::progress::Progress;

/// A job as the API shows it.
#[derive(Debug, Clone, PartialEq, FromRow)]
pub struct JobRecord {
    /// Submission order, the queue order and the pagination cursor.
    pub seq: i64,
    /// Opaque id.
    pub id: String,
    /// The stored layout it was submitted with, if any.
    pub layout_id: Option<String>,
    /// The effective parameters, seed included.
    pub parameters: Json<Parameters>,
    /// Worker slots it takes.
    pub threads: i64,
    /// Lifecycle state.
    pub status: JobStatus,
    /// Why it failed.
    pub error: Option<String>,
    /// The latest generation's figures.
    pub progress: Option<Json<Progress>>,
    /// Submission time, RFC 3339.
    pub created_at: String,
    /// When a worker first started it.
    pub started_at: Option<String>,
    /// When it finished.
    pub finished_at: Option<String>,
    /// Why its run stopped (a [`StopReason`](crate::domain::optimizer::solver::StopReason) name).
    pub stop_reason: Option<String>,
    /// The node that claimed it last (the one running it, while it runs).
    pub node: Option<String>,
}

/// The columns of [`JobRecord`].
macro_rules! job_columns {
    () => {
        "seq, id, layout_id, parameters, threads, status, error, progress, created_at, started_at, finished_at, \
         stop_reason, node"
    };
}

/// A job to submit.
#[derive(Debug, Clone)]
pub struct NewJob<'a> {
    /// Opaque id.
    pub id: &'a str,
    /// The stored layout it refers to, if any.
    pub layout_id: Option<&'a str>,
    /// The job's own copy of the layout document.
    pub layout: &'a Value,
    /// The effective parameters.
    pub parameters: &'a Parameters,
    /// The warm-start plan document.
    pub warm_start_plan: Option<&'a Value>,
    /// The start-state document of a re-plan.
    pub start_state: Option<&'a Value>,
    /// The idempotency key and the hashes of the request body.
    pub idempotency: Option<(&'a str, &'a BodyHash)>,
}

/// A request body's hash under every hash version, so that a key stored
/// under an older version still matches its retries.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BodyHash {
    /// Version 1: the SHA-256 of the request as serialised (key-order sensitive).
    pub v1: String,
    /// Version 2, the current one: the SHA-256 of its canonical JSON.
    pub v2: String,
}

impl BodyHash {
    /// The version new keys are stored with.
    pub const CURRENT_VERSION: i64 = 2;

    /// Whether a stored hash of this version is this body's.
    pub fn matches(&self, stored: Option<&str>, version: i64) -> bool {
        match version {
            1 => stored == Some(self.v1.as_str()),
            2 => stored == Some(self.v2.as_str()),
            _ => false,
        }
    }
}

/// What became of a submission.
#[derive(Debug, Clone, PartialEq)]
pub enum Submitted {
    /// A new job was queued.
    Created(JobRecord),
    /// The idempotency key was seen with the same body: the original job.
    Replayed(JobRecord),
    /// The idempotency key was seen with a different body.
    KeyReused,
    /// The queue holds `max_queued` jobs already.
    QueueFull,
}

/// What a cancel request found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CancelOutcome {
    /// The job was queued and is now cancelled.
    CancelledQueued,
    /// The job is running; its worker must stop it.
    Running,
    /// The job had already finished with this status.
    Finished(JobStatus),
    /// No such job.
    NotFound,
}

/// Counted crashes after which a job fails instead of running again.
pub const MAX_CRASHES: i64 = 3;

/// What crash recovery did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Recovered {
    /// Jobs put back in the queue.
    pub requeued: u64,
    /// Jobs failed for crashing the service too often.
    pub failed: Vec<String>,
}

/// A job claimed by a worker, with everything it needs to run.
#[derive(Debug, Clone, FromRow)]
pub struct ClaimedJob {
    /// Opaque id.
    pub id: String,
    /// The job's layout document.
    pub layout: Json<Value>,
    /// The effective parameters.
    pub parameters: Json<Parameters>,
    /// The warm-start plan document.
    pub warm_start_plan: Option<Json<Value>>,
    /// The start-state document of a re-plan: the job plans the remaining work from it.
    pub start_state: Option<Json<Value>>,
    /// Worker slots it takes.
    pub threads: i64,
}
