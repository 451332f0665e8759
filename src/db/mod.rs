//! The job store: one interface, [`Db`], that the worker pool and the HTTP
//! layer use, over two backends. SQLite ([`sqlite`]) is the default: one
//! file, one node. PostgreSQL ([`postgres`]) is the shared store of any
//! number of nodes: claims with `FOR UPDATE SKIP LOCKED`, leases timed on
//! the database's clock, and every write of a job conditional on its lease.
//! Only this module speaks SQL, and each backend's SQL stays in its module.

#[macro_use]
pub mod generations;
#[macro_use]
pub mod jobs;
pub mod layouts;
pub mod postgres;
pub mod sqlite;
pub mod writes;

#[cfg(test)]
mod tests;

use serde_json::Value;
use std::path::PathBuf;
use std::time::Duration;

use self::generations::Generation;
use self::jobs::{BodyHash, CancelOutcome, ClaimedJob, JobRecord, JobStatus, NewJob, Recovered, Submitted};
use self::layouts::{LayoutRecord, NewLayout};
use self::postgres::PgStore;
use self::sqlite::SqliteStore;
use self::writes::WriteOp;

/// Why a database operation failed.
#[derive(Debug, thiserror::Error)]
pub enum DbError {
    /// The database or the driver failed.
    #[error("database error: {0}")]
    Sqlx(#[from] sqlx::Error),
    /// A migration failed.
    #[error("migration failed: {0}")]
    Migrate(#[from] sqlx::migrate::MigrateError),
    /// A stored JSON column could not be read back.
    #[error("corrupt stored JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// A stored row could not be read back.
    #[error("the stored {what} cannot be read: {cause}")]
    Undecodable {
        /// Which row, e.g. `job "…"`.
        what: String,
        /// The decoding error.
        cause: String,
    },
    /// The database could not be opened; says which one and why.
    #[error("cannot open the database {location}: {cause}")]
    Open {
        /// The database file, or the URL without its password.
        location: String,
        /// Why, in plain words.
        cause: String,
    },
}

impl DbError {
    /// Whether SQLite reports the file as corrupt (`SQLITE_CORRUPT`, `SQLITE_NOTADB`).
    pub fn is_corrupt(&self) -> bool {
        match self {
            DbError::Sqlx(sqlx::Error::Database(e)) if e.try_downcast_ref::<sqlx::sqlite::SqliteError>().is_some() => {
                let code = e.code();
                let primary = code.as_deref().and_then(|c| c.parse::<i32>().ok()).map(|c| c & 0xff);
                matches!(primary, Some(11 | 26))
            }
            _ => false,
        }
    }
}

/// Where the job store is: a SQLite file or a PostgreSQL server.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    /// A SQLite database file, created if missing.
    Sqlite(PathBuf),
    /// A `postgres://` (or `postgresql://`) URL.
    Postgres(String),
}

impl Location {
    /// A `postgres://` or `postgresql://` URL is a PostgreSQL server; anything else a SQLite path.
    pub fn parse(text: &str) -> Location {
        if text.starts_with("postgres://") || text.starts_with("postgresql://") {
            Location::Postgres(text.to_string())
        } else {
            Location::Sqlite(PathBuf::from(text))
        }
    }
}

impl From<PathBuf> for Location {
    fn from(path: PathBuf) -> Location {
        Location::Sqlite(path)
    }
}

impl std::fmt::Display for Location {
    /// The path, or the URL with its password replaced by `***`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Location::Sqlite(path) => write!(f, "{}", path.display()),
            Location::Postgres(url) => f.write_str(&postgres::redact(url)),
        }
    }
}

/// How long a node's claim on a job lasts, and how often it is renewed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LeaseSettings {
    /// A lease not renewed for this long has expired (on the database's clock).
    pub ttl: Duration,
    /// How often a node renews the leases of its running jobs.
    pub renew: Duration,
}

impl Default for LeaseSettings {
    fn default() -> LeaseSettings {
        LeaseSettings { ttl: Duration::from_secs(30), renew: Duration::from_secs(5) }
    }
}

/// How to open the job store.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OpenOptions {
    /// SQLite: open a file that fails `PRAGMA quick_check` anyway (to rescue what can be read).
    pub allow_corrupt: bool,
    /// This node's id, recorded on the jobs it claims.
    pub node: String,
    /// PostgreSQL: the lease settings.
    pub lease: LeaseSettings,
}

impl Default for OpenOptions {
    /// A fresh node id, the default leases, no corrupt files.
    fn default() -> OpenOptions {
        OpenOptions { allow_corrupt: false, node: uuid::Uuid::new_v4().to_string(), lease: LeaseSettings::default() }
    }
}

/// What one pass of lease upkeep found (see [`Db::lease_tick`]).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LeaseTick {
    /// Jobs this node runs whose lease it lost: they must stop without writing.
    pub lost: Vec<String>,
    /// Jobs this node runs that a user cancelled (through any node).
    pub cancelled: Vec<String>,
    /// Jobs whose expired lease was cleared, back in the queue (or failed for crashing too often).
    pub recovered: Recovered,
}

/// The backend behind a [`Db`].
#[derive(Debug, Clone)]
enum Backend {
    /// One SQLite file.
    Sqlite(SqliteStore),
    /// A PostgreSQL server shared by many nodes.
    Postgres(PgStore),
}

/// The job store.
#[derive(Debug, Clone)]
pub struct Db {
    /// The backend.
    backend: Backend,
}

/// Calls the same method on whichever backend this is.
macro_rules! dispatch {
    ($self:ident . $method:ident ( $($arg:expr),* )) => {
        match &$self.backend {
            Backend::Sqlite(s) => s.$method($($arg),*).await,
            Backend::Postgres(p) => p.$method($($arg),*).await,
        }
    };
}

impl Db {
    /// Opens the store and applies its migrations. SQLite creates a missing
    /// file and checks its integrity; PostgreSQL must answer within a few
    /// seconds. Every failure names the file or URL (without its password)
    /// and the cause.
    pub async fn open(location: &Location, options: &OpenOptions) -> Result<Db, DbError> {
        let backend = match location {
            Location::Sqlite(path) => Backend::Sqlite(SqliteStore::open(path, options).await?),
            Location::Postgres(url) => Backend::Postgres(PgStore::open(url, options).await?),
        };
        Ok(Db { backend })
    }

    /// Where the store is: the SQLite file, or the URL without its password.
    pub fn location(&self) -> String {
        match &self.backend {
            Backend::Sqlite(s) => s.path().display().to_string(),
            Backend::Postgres(p) => p.location().to_string(),
        }
    }

    /// Whether the store is shared by several nodes (PostgreSQL).
    pub fn is_shared(&self) -> bool {
        matches!(self.backend, Backend::Postgres(_))
    }

    /// This node's id.
    pub fn node(&self) -> &str {
        match &self.backend {
            Backend::Sqlite(s) => s.node(),
            Backend::Postgres(p) => p.node(),
        }
    }

    /// SQLite: whether the file at the database's path is still the one
    /// opened. A server cannot be swapped under the service: always true.
    pub fn is_same_file(&self) -> bool {
        match &self.backend {
            Backend::Sqlite(s) => s.is_same_file(),
            Backend::Postgres(_) => true,
        }
    }

    /// The readiness probe: one row written and committed.
    pub async fn probe_write(&self) -> Result<(), DbError> {
        dispatch!(self.probe_write())
    }

    /// Closes every connection.
    pub async fn close(&self) {
        dispatch!(self.close())
    }

    /// Queues a job, honouring its idempotency key and the queue limit
    /// (cluster-wide on PostgreSQL), atomically.
    pub async fn submit_job(&self, job: NewJob<'_>, max_queued: u64) -> Result<Submitted, DbError> {
        dispatch!(self.submit_job(job, max_queued))
    }

    /// The job submitted with this idempotency key, and whether `hash` is its body's.
    pub async fn job_by_idempotency_key(
        &self,
        key: &str,
        hash: &BodyHash,
    ) -> Result<Option<(JobRecord, bool)>, DbError> {
        dispatch!(self.job_by_idempotency_key(key, hash))
    }

    /// The job with this id. A stored row that cannot be read back is
    /// [`DbError::Undecodable`], naming the job.
    pub async fn job(&self, id: &str) -> Result<Option<JobRecord>, DbError> {
        dispatch!(self.job(id))
    }

    /// Up to `limit` jobs, newest first, older than `before` (a `seq`) when
    /// given, with this status when given. A row that cannot be read back is
    /// skipped and logged.
    pub async fn jobs(
        &self,
        status: Option<JobStatus>,
        before: Option<i64>,
        limit: u32,
    ) -> Result<Vec<JobRecord>, DbError> {
        dispatch!(self.jobs(status, before, limit))
    }

    /// Cancels a queued job, or reports where the job is. A running job on
    /// PostgreSQL gets `cancel_requested`, which its owning node polls.
    pub async fn cancel_job(&self, id: &str) -> Result<CancelOutcome, DbError> {
        dispatch!(self.cancel_job(id))
    }

    /// Crash recovery at start-up. SQLite: every job still `running` was
    /// left by a crash of this node. PostgreSQL: only jobs whose lease has
    /// expired, since live nodes hold the others. Each goes back to the
    /// queue and resumes from its checkpoint; its crash counts when no
    /// checkpoint was written since its claim, and the
    /// [`jobs::MAX_CRASHES`]th counted crash fails it instead.
    pub async fn recover_crashed(&self) -> Result<Recovered, DbError> {
        dispatch!(self.recover_crashed())
    }

    /// Claims the oldest queued job if it needs at most `free_slots` worker
    /// slots, marks it running on this node (with a fresh lease on
    /// PostgreSQL). The claim is returned only once committed.
    pub async fn claim_job(&self, free_slots: usize) -> Result<Option<ClaimedJob>, DbError> {
        dispatch!(self.claim_job(free_slots))
    }

    /// Lease upkeep, called about every 250 ms by the worker pool:
    /// PostgreSQL renews this node's leases when due, re-queues jobs whose
    /// lease expired, and reports the jobs this node lost or must cancel.
    /// SQLite has no leases: nothing to do.
    pub async fn lease_tick(&self) -> Result<LeaseTick, DbError> {
        match &self.backend {
            Backend::Sqlite(_) => Ok(LeaseTick::default()),
            Backend::Postgres(p) => p.lease_tick().await,
        }
    }

    /// The number of jobs in each status.
    pub async fn job_counts(&self) -> Result<Vec<(JobStatus, i64)>, DbError> {
        dispatch!(self.job_counts())
    }

    /// The job's own copy of its layout document, if the job exists.
    pub async fn job_layout(&self, id: &str) -> Result<Option<Value>, DbError> {
        dispatch!(self.job_layout(id))
    }

    /// The job's warm-start plan document: `None` when the job does not exist,
    /// `Some(None)` when it has none.
    pub async fn job_warm_start_plan(&self, id: &str) -> Result<Option<Option<Value>>, DbError> {
        dispatch!(self.job_warm_start_plan(id))
    }

    /// The job's start-state document: `None` when the job does not exist,
    /// `Some(None)` when it plans from scratch.
    pub async fn job_start_state(&self, id: &str) -> Result<Option<Option<Value>>, DbError> {
        dispatch!(self.job_start_state(id))
    }

    /// The job's status, if the job exists.
    pub async fn job_status(&self, id: &str) -> Result<Option<JobStatus>, DbError> {
        dispatch!(self.job_status(id))
    }

    /// Up to `limit` generations of a job from generation `from` on, in order.
    pub async fn generations(&self, job_id: &str, from: u64, limit: u32) -> Result<Vec<Generation>, DbError> {
        dispatch!(self.generations(job_id, from, limit))
    }

    /// The latest stored generation of a job.
    pub async fn latest_generation(&self, job_id: &str) -> Result<Option<Generation>, DbError> {
        dispatch!(self.latest_generation(job_id))
    }

    /// Stores a layout and returns its record.
    pub async fn insert_layout(&self, layout: NewLayout<'_>) -> Result<LayoutRecord, DbError> {
        dispatch!(self.insert_layout(layout))
    }

    /// The layout with this id and its document.
    pub async fn layout(&self, id: &str) -> Result<Option<(LayoutRecord, Value)>, DbError> {
        dispatch!(self.layout(id))
    }

    /// Up to `limit` layouts, newest first, older than `before` (a `seq`) when given.
    pub async fn layouts(&self, before: Option<i64>, limit: u32) -> Result<Vec<LayoutRecord>, DbError> {
        dispatch!(self.layouts(before, limit))
    }

    /// Deletes a layout; false when there was none.
    pub async fn delete_layout(&self, id: &str) -> Result<bool, DbError> {
        dispatch!(self.delete_layout(id))
    }

    /// The stored result summary of a job.
    pub async fn result(&self, job_id: &str) -> Result<Option<Value>, DbError> {
        dispatch!(self.result(job_id))
    }

    /// Schedule `n` of a finished robust job's final front: the point JSON with its plan.
    pub async fn schedule(&self, job_id: &str, n: u64) -> Result<Option<Value>, DbError> {
        dispatch!(self.schedule(job_id, n))
    }

    /// The latest checkpoint of a job: its generation and the serialised state.
    pub async fn checkpoint(&self, job_id: &str) -> Result<Option<(u64, String)>, DbError> {
        dispatch!(self.checkpoint(job_id))
    }

    /// Applies a batch of writes in order, in one transaction. On PostgreSQL
    /// the writes of a job whose lease this node no longer holds are dropped
    /// (and the job is reported lost by the next [`Db::lease_tick`]).
    pub async fn apply(&self, batch: &[WriteOp]) -> Result<(), DbError> {
        dispatch!(self.apply(batch))
    }
}

/// The current time as RFC 3339 text in UTC, the format of every stored timestamp.
pub fn now() -> String {
    use time::format_description::well_known::Rfc3339;
    time::OffsetDateTime::now_utc().format(&Rfc3339).unwrap_or_else(|_| "1970-01-01T00:00:00Z".to_string())
}
