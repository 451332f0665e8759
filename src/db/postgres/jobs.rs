//! The `jobs` table on PostgreSQL: submissions under an advisory lock, reads,
//! cancels through `cancel_requested`, and claims with `FOR UPDATE SKIP LOCKED`.

use serde_json::Value;
use sqlx::types::Json;
use sqlx::{FromRow, Row};

use super::PgStore;
use crate::db::jobs::{BodyHash, CancelOutcome, ClaimedJob, JobRecord, JobStatus, NewJob, Submitted};
use crate::db::{DbError, now};

/// The advisory lock key that serialises submissions cluster-wide ("weldpath" in ASCII).
pub(crate) const SUBMIT_LOCK: i64 = 0x7765_6c64_7061_7468;

/// A job row as PostgreSQL returns it: JSON as text.
#[derive(FromRow)]
struct JobRow {
    seq: i64,
    id: String,
    layout_id: Option<String>,
    parameters: String,
    threads: i64,
    status: String,
    error: Option<String>,
    progress: Option<String>,
    created_at: String,
    started_at: Option<String>,
    finished_at: Option<String>,
    stop_reason: Option<String>,
    node: Option<String>,
}

impl JobRow {
    /// The record, or [`DbError::Undecodable`] naming the job.
    fn record(self) -> Result<JobRecord, DbError> {
        let what = || format!("job {:?}", self.id);
        let undecodable = |cause: String| DbError::Undecodable { what: what(), cause };
        let parameters = serde_json::from_str(&self.parameters).map_err(|e| undecodable(e.to_string()))?;
        let status = self.status.parse::<JobStatus>().map_err(undecodable)?;
        let progress = match self.progress.as_deref() {
            Some(text) => Some(Json(serde_json::from_str(text).map_err(|e| undecodable(e.to_string()))?)),
            None => None,
        };
        Ok(JobRecord {
            seq: self.seq,
            id: self.id,
            layout_id: self.layout_id,
            parameters: Json(parameters),
            threads: self.threads,
            status,
            error: self.error,
            progress,
            created_at: self.created_at,
            started_at: self.started_at,
            finished_at: self.finished_at,
            stop_reason: self.stop_reason,
            node: self.node,
        })
    }
}

/// The status column as the enum.
fn status(text: &str) -> Result<JobStatus, DbError> {
    text.parse().map_err(|cause| DbError::Undecodable { what: "job status".into(), cause })
}

/// A JSON column's text as a document.
fn document(text: &str) -> Result<Value, DbError> {
    Ok(serde_json::from_str(text)?)
}

/// The columns of [`JobRow`].
macro_rules! pg_job_columns {
    () => {
        "seq, id, layout_id, parameters, threads, status, error, progress, created_at, started_at, finished_at, \
         stop_reason, node"
    };
}

impl PgStore {
    /// Queues a job. The transaction first takes [`SUBMIT_LOCK`], so
    /// concurrent submissions on any node see each other's keys and count.
    pub async fn submit_job(&self, job: NewJob<'_>, max_queued: u64) -> Result<Submitted, DbError> {
        let mut tx = self.pool().begin().await?;
        sqlx::query("SELECT pg_advisory_xact_lock($1)").bind(SUBMIT_LOCK).execute(&mut *tx).await?;
        if let Some((key, hash)) = job.idempotency {
            let seen = sqlx::query(concat!(
                "SELECT ",
                pg_job_columns!(),
                ", body_hash, body_hash_version FROM jobs WHERE idempotency_key = $1"
            ))
            .bind(key)
            .fetch_optional(&mut *tx)
            .await?;
            if let Some(row) = seen {
                let stored: Option<String> = row.try_get("body_hash")?;
                let version: i64 = row.try_get("body_hash_version")?;
                let outcome = if hash.matches(stored.as_deref(), version) {
                    Submitted::Replayed(JobRow::from_row(&row)?.record()?)
                } else {
                    Submitted::KeyReused
                };
                tx.rollback().await?;
                return Ok(outcome);
            }
        }
        let (queued,): (i64,) =
            sqlx::query_as("SELECT COUNT(*) FROM jobs WHERE status = 'queued'").fetch_one(&mut *tx).await?;
        if u64::try_from(queued).unwrap_or(0) >= max_queued {
            tx.rollback().await?;
            return Ok(Submitted::QueueFull);
        }
        let row = sqlx::query_as::<_, JobRow>(concat!(
            "INSERT INTO jobs (id, layout_id, layout, parameters, warm_start_plan, start_state, threads, status, \
             created_at, idempotency_key, body_hash, body_hash_version) \
             VALUES ($1, $2, $3, $4, $5, $6, $7, 'queued', $8, $9, $10, $11) RETURNING ",
            pg_job_columns!()
        ))
        .bind(job.id)
        .bind(job.layout_id)
        .bind(serde_json::to_string(job.layout)?)
        .bind(serde_json::to_string(job.parameters)?)
        .bind(job.warm_start_plan.map(serde_json::to_string).transpose()?)
        .bind(job.start_state.map(serde_json::to_string).transpose()?)
        .bind(i64::try_from(job.parameters.threads).unwrap_or(i64::MAX))
        .bind(now())
        .bind(job.idempotency.map(|(k, _)| k))
        .bind(job.idempotency.map(|(_, h)| h.v2.as_str()))
        .bind(BodyHash::CURRENT_VERSION)
        .fetch_one(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(Submitted::Created(row.record()?))
    }

    /// The job submitted with this idempotency key, and whether `hash` is its body's.
    pub async fn job_by_idempotency_key(
        &self,
        key: &str,
        hash: &BodyHash,
    ) -> Result<Option<(JobRecord, bool)>, DbError> {
        let row = sqlx::query(concat!(
            "SELECT ",
            pg_job_columns!(),
            ", body_hash, body_hash_version FROM jobs WHERE idempotency_key = $1"
        ))
        .bind(key)
        .fetch_optional(self.pool())
        .await?;
        let Some(row) = row else { return Ok(None) };
        let stored: Option<String> = row.try_get("body_hash")?;
        let version: i64 = row.try_get("body_hash_version")?;
        Ok(Some((JobRow::from_row(&row)?.record()?, hash.matches(stored.as_deref(), version))))
    }

    /// The job with this id.
    pub async fn job(&self, id: &str) -> Result<Option<JobRecord>, DbError> {
        let row = sqlx::query_as::<_, JobRow>(concat!("SELECT ", pg_job_columns!(), " FROM jobs WHERE id = $1"))
            .bind(id)
            .fetch_optional(self.pool())
            .await?;
        row.map(JobRow::record).transpose()
    }

    /// Up to `limit` jobs, newest first; rows that cannot be read back are skipped and logged.
    pub async fn jobs(
        &self,
        status: Option<JobStatus>,
        before: Option<i64>,
        limit: u32,
    ) -> Result<Vec<JobRecord>, DbError> {
        let rows = sqlx::query_as::<_, JobRow>(concat!(
            "SELECT ",
            pg_job_columns!(),
            " FROM jobs WHERE seq < $1 AND ($2::text IS NULL OR status = $2) ORDER BY seq DESC LIMIT $3"
        ))
        .bind(before.unwrap_or(i64::MAX))
        .bind(status.map(JobStatus::as_str))
        .bind(i64::from(limit))
        .fetch_all(self.pool())
        .await?;
        Ok(rows
            .into_iter()
            .filter_map(|row| match row.record() {
                Ok(record) => Some(record),
                Err(e) => {
                    tracing::error!(error = %e, "skipping a stored job that cannot be read");
                    None
                }
            })
            .collect())
    }

    /// Cancels a queued job at once; a running one gets `cancel_requested`,
    /// which its owning node polls.
    pub async fn cancel_job(&self, id: &str) -> Result<CancelOutcome, DbError> {
        let mut tx = self.pool().begin().await?;
        let found: Option<(String,)> = sqlx::query_as("SELECT status FROM jobs WHERE id = $1 FOR UPDATE")
            .bind(id)
            .fetch_optional(&mut *tx)
            .await?;
        let outcome = match found.as_ref().map(|(s,)| status(s)).transpose()? {
            None => CancelOutcome::NotFound,
            Some(JobStatus::Queued) => {
                sqlx::query("UPDATE jobs SET status = 'cancelled', finished_at = $1 WHERE id = $2")
                    .bind(now())
                    .bind(id)
                    .execute(&mut *tx)
                    .await?;
                CancelOutcome::CancelledQueued
            }
            Some(JobStatus::Running) => {
                sqlx::query("UPDATE jobs SET cancel_requested = TRUE WHERE id = $1").bind(id).execute(&mut *tx).await?;
                CancelOutcome::Running
            }
            Some(finished) => CancelOutcome::Finished(finished),
        };
        tx.commit().await?;
        Ok(outcome)
    }

    /// Claims the oldest queued job not being claimed by another node, if it
    /// needs at most `free_slots` slots, with a fresh lease and a claim row.
    pub async fn claim_job(&self, free_slots: usize) -> Result<Option<ClaimedJob>, DbError> {
        let mut tx = self.pool().begin().await?;
        let oldest: Option<(String, i64)> = sqlx::query_as(
            "SELECT id, threads FROM jobs WHERE status = 'queued' ORDER BY seq LIMIT 1 FOR UPDATE SKIP LOCKED",
        )
        .fetch_optional(&mut *tx)
        .await?;
        let Some((id, threads)) = oldest else {
            tx.rollback().await?;
            return Ok(None);
        };
        if threads > i64::try_from(free_slots).unwrap_or(i64::MAX) {
            // Ended here, not on drop: sqlx only queues a dropped
            // transaction's rollback, and until it runs the row stays
            // locked, so another claim would skip it for a younger job.
            tx.rollback().await?;
            return Ok(None);
        }
        #[derive(FromRow)]
        struct Claimed {
            layout: String,
            parameters: String,
            warm_start_plan: Option<String>,
            start_state: Option<String>,
            lease_epoch: i64,
        }
        let claimed = sqlx::query_as::<_, Claimed>(
            "UPDATE jobs SET status = 'running', started_at = COALESCE(started_at, $1), \
             checkpointed_since_claim = FALSE, node = $2, lease_owner = $2, lease_epoch = lease_epoch + 1, \
             lease_expires = now() + make_interval(secs => $3) WHERE id = $4 \
             RETURNING layout, parameters, warm_start_plan, start_state, lease_epoch",
        )
        .bind(now())
        .bind(self.node())
        .bind(self.ttl_s())
        .bind(&id)
        .fetch_one(&mut *tx)
        .await?;
        sqlx::query("INSERT INTO claims (job_id, epoch, node, claimed_at) VALUES ($1, $2, $3, now())")
            .bind(&id)
            .bind(claimed.lease_epoch)
            .bind(self.node())
            .execute(&mut *tx)
            .await?;
        let job = ClaimedJob {
            id: id.clone(),
            layout: Json(document(&claimed.layout)?),
            parameters: Json(serde_json::from_str(&claimed.parameters)?),
            warm_start_plan: claimed.warm_start_plan.as_deref().map(document).transpose()?.map(Json),
            start_state: claimed.start_state.as_deref().map(document).transpose()?.map(Json),
            threads,
        };
        tx.commit().await?;
        self.leases().held.insert(id, claimed.lease_epoch);
        Ok(Some(job))
    }

    /// The number of jobs in each status.
    pub async fn job_counts(&self) -> Result<Vec<(JobStatus, i64)>, DbError> {
        let rows: Vec<(String, i64)> =
            sqlx::query_as("SELECT status, COUNT(*) FROM jobs GROUP BY status").fetch_all(self.pool()).await?;
        rows.into_iter().map(|(s, n)| Ok((status(&s)?, n))).collect()
    }

    /// The job's own copy of its layout document, if the job exists.
    pub async fn job_layout(&self, id: &str) -> Result<Option<Value>, DbError> {
        let row: Option<(String,)> =
            sqlx::query_as("SELECT layout FROM jobs WHERE id = $1").bind(id).fetch_optional(self.pool()).await?;
        row.map(|(text,)| document(&text)).transpose()
    }

    /// The job's warm-start plan document: `None` when the job does not exist.
    pub async fn job_warm_start_plan(&self, id: &str) -> Result<Option<Option<Value>>, DbError> {
        let row: Option<(Option<String>,)> = sqlx::query_as("SELECT warm_start_plan FROM jobs WHERE id = $1")
            .bind(id)
            .fetch_optional(self.pool())
            .await?;
        row.map(|(plan,)| plan.as_deref().map(document).transpose()).transpose()
    }

    /// The job's start-state document: `None` when the job does not exist.
    pub async fn job_start_state(&self, id: &str) -> Result<Option<Option<Value>>, DbError> {
        let row: Option<(Option<String>,)> =
            sqlx::query_as("SELECT start_state FROM jobs WHERE id = $1").bind(id).fetch_optional(self.pool()).await?;
        row.map(|(doc,)| doc.as_deref().map(document).transpose()).transpose()
    }

    /// The job's status, if the job exists.
    pub async fn job_status(&self, id: &str) -> Result<Option<JobStatus>, DbError> {
        let row: Option<(String,)> =
            sqlx::query_as("SELECT status FROM jobs WHERE id = $1").bind(id).fetch_optional(self.pool()).await?;
        row.map(|(s,)| status(&s)).transpose()
    }
}
