//! The `jobs` table on SQLite: the queue, each job's lifecycle and its idempotency key.

use serde_json::Value;
use sqlx::types::Json;
use sqlx::{FromRow, Row};

use super::SqliteStore;
use crate::db::jobs::{
    BodyHash, CancelOutcome, ClaimedJob, JobRecord, JobStatus, MAX_CRASHES, NewJob, Recovered, Submitted,
};
use crate::db::{DbError, now};

impl SqliteStore {
    /// Queues a job, honouring its idempotency key and the queue limit, in
    /// one immediate transaction.
    pub async fn submit_job(&self, job: NewJob<'_>, max_queued: u64) -> Result<Submitted, DbError> {
        let mut tx = self.writer().begin_with("BEGIN IMMEDIATE").await?;
        if let Some((key, hash)) = job.idempotency {
            #[derive(FromRow)]
            struct Seen {
                id: String,
                body_hash: Option<String>,
                body_hash_version: i64,
            }
            let seen = sqlx::query_as::<_, Seen>(
                "SELECT id, body_hash, body_hash_version FROM jobs WHERE idempotency_key = ?",
            )
            .bind(key)
            .fetch_optional(&mut *tx)
            .await?;
            if let Some(seen) = seen {
                if !hash.matches(seen.body_hash.as_deref(), seen.body_hash_version) {
                    tx.rollback().await?;
                    return Ok(Submitted::KeyReused);
                }
                let record =
                    sqlx::query_as::<_, JobRecord>(concat!("SELECT ", job_columns!(), " FROM jobs WHERE id = ?"))
                        .bind(&seen.id)
                        .fetch_one(&mut *tx)
                        .await?;
                tx.rollback().await?;
                return Ok(Submitted::Replayed(record));
            }
        }
        let (queued,): (i64,) =
            sqlx::query_as("SELECT COUNT(*) FROM jobs WHERE status = 'queued'").fetch_one(&mut *tx).await?;
        if queued as u64 >= max_queued {
            tx.rollback().await?;
            return Ok(Submitted::QueueFull);
        }
        let record = sqlx::query_as::<_, JobRecord>(concat!(
            "INSERT INTO jobs (id, layout_id, layout, parameters, warm_start_plan, start_state, threads, status, \
             created_at, idempotency_key, body_hash, body_hash_version) \
             VALUES (?, ?, ?, ?, ?, ?, ?, 'queued', ?, ?, ?, ?) RETURNING ",
            job_columns!()
        ))
        .bind(job.id)
        .bind(job.layout_id)
        .bind(Json(job.layout))
        .bind(Json(job.parameters))
        .bind(job.warm_start_plan.map(Json))
        .bind(job.start_state.map(Json))
        .bind(job.parameters.threads as i64)
        .bind(now())
        .bind(job.idempotency.map(|(k, _)| k))
        .bind(job.idempotency.map(|(_, h)| h.v2.as_str()))
        .bind(BodyHash::CURRENT_VERSION)
        .fetch_one(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(Submitted::Created(record))
    }

    /// The job submitted with this idempotency key, and whether `hash` is its body's.
    pub async fn job_by_idempotency_key(
        &self,
        key: &str,
        hash: &BodyHash,
    ) -> Result<Option<(JobRecord, bool)>, DbError> {
        #[derive(FromRow)]
        struct Row {
            #[sqlx(flatten)]
            record: JobRecord,
            body_hash: Option<String>,
            body_hash_version: i64,
        }
        let row = sqlx::query_as::<_, Row>(concat!(
            "SELECT ",
            job_columns!(),
            ", body_hash, body_hash_version FROM jobs WHERE idempotency_key = ?"
        ))
        .bind(key)
        .fetch_optional(self.reader())
        .await?;
        Ok(row.map(|r| {
            let same = hash.matches(r.body_hash.as_deref(), r.body_hash_version);
            (r.record, same)
        }))
    }

    /// The job with this id. A stored row that cannot be read back is
    /// [`DbError::Undecodable`], naming the job.
    pub async fn job(&self, id: &str) -> Result<Option<JobRecord>, DbError> {
        let row = sqlx::query(concat!("SELECT ", job_columns!(), " FROM jobs WHERE id = ?"))
            .bind(id)
            .fetch_optional(self.reader())
            .await?;
        row.map(|row| {
            JobRecord::from_row(&row)
                .map_err(|e| DbError::Undecodable { what: format!("job {id:?}"), cause: e.to_string() })
        })
        .transpose()
    }

    /// Up to `limit` jobs, newest first, older than `before` (a `seq`) when
    /// given, with this status when given. A row that cannot be read back is
    /// skipped and logged, so one damaged job never hides the others.
    pub async fn jobs(
        &self,
        status: Option<JobStatus>,
        before: Option<i64>,
        limit: u32,
    ) -> Result<Vec<JobRecord>, DbError> {
        let rows = sqlx::query(concat!(
            "SELECT ",
            job_columns!(),
            " FROM jobs WHERE seq < ? AND (? IS NULL OR status = ?) ORDER BY seq DESC LIMIT ?"
        ))
        .bind(before.unwrap_or(i64::MAX))
        .bind(status)
        .bind(status)
        .bind(i64::from(limit))
        .fetch_all(self.reader())
        .await?;
        Ok(rows
            .iter()
            .filter_map(|row| match JobRecord::from_row(row) {
                Ok(record) => Some(record),
                Err(e) => {
                    let id: Option<String> = row.try_get("id").ok();
                    tracing::error!(job = id.as_deref().unwrap_or("?"), error = %e, "skipping a stored job that cannot be read");
                    None
                }
            })
            .collect())
    }

    /// Cancels a queued job, or reports where the job is.
    pub async fn cancel_job(&self, id: &str) -> Result<CancelOutcome, DbError> {
        let mut tx = self.writer().begin_with("BEGIN IMMEDIATE").await?;
        let status: Option<(JobStatus,)> =
            sqlx::query_as("SELECT status FROM jobs WHERE id = ?").bind(id).fetch_optional(&mut *tx).await?;
        let outcome = match status {
            None => CancelOutcome::NotFound,
            Some((JobStatus::Queued,)) => {
                sqlx::query("UPDATE jobs SET status = 'cancelled', finished_at = ? WHERE id = ?")
                    .bind(now())
                    .bind(id)
                    .execute(&mut *tx)
                    .await?;
                CancelOutcome::CancelledQueued
            }
            Some((JobStatus::Running,)) => CancelOutcome::Running,
            Some((finished,)) => CancelOutcome::Finished(finished),
        };
        tx.commit().await?;
        Ok(outcome)
    }

    /// Crash recovery at start-up: every job still `running` was running
    /// when the process died. It goes back to the queue to resume from its
    /// checkpoint, and its crash counts when no checkpoint was written since
    /// its claim (a SIGTERM requeues jobs as `queued`, so it never counts).
    /// The [`MAX_CRASHES`]th counted crash fails the job instead.
    pub async fn recover_crashed(&self) -> Result<Recovered, DbError> {
        let mut tx = self.writer().begin_with("BEGIN IMMEDIATE").await?;
        sqlx::query("UPDATE jobs SET crashes = crashes + 1 WHERE status = 'running' AND checkpointed_since_claim = 0")
            .execute(&mut *tx)
            .await?;
        let failed: Vec<(String,)> = sqlx::query_as(
            "UPDATE jobs SET status = 'failed', finished_at = ?, error = ? \
             WHERE status = 'running' AND crashes >= ? RETURNING id",
        )
        .bind(now())
        .bind(format!(
            "the service stopped abnormally {MAX_CRASHES} times while running this job before it wrote a checkpoint; \
             it is not retried"
        ))
        .bind(MAX_CRASHES)
        .fetch_all(&mut *tx)
        .await?;
        let requeued =
            sqlx::query("UPDATE jobs SET status = 'queued' WHERE status = 'running'").execute(&mut *tx).await?;
        tx.commit().await?;
        Ok(Recovered { requeued: requeued.rows_affected(), failed: failed.into_iter().map(|(id,)| id).collect() })
    }

    /// Claims the oldest queued job if it needs at most `free_slots` worker
    /// slots, and marks it running. The claim is returned only once its
    /// transaction has committed, so a claim whose write failed (a full disk)
    /// is never acted on.
    pub async fn claim_job(&self, free_slots: usize) -> Result<Option<ClaimedJob>, DbError> {
        let mut tx = self.writer().begin_with("BEGIN IMMEDIATE").await?;
        let rows = sqlx::query_as::<_, ClaimedJob>(
            "UPDATE jobs SET status = 'running', started_at = COALESCE(started_at, ?), checkpointed_since_claim = 0, \
             node = ? WHERE id = (SELECT id FROM jobs WHERE status = 'queued' ORDER BY seq LIMIT 1) AND threads <= ? \
             RETURNING id, layout, parameters, warm_start_plan, start_state, threads",
        )
        .bind(now())
        .bind(self.node())
        .bind(i64::try_from(free_slots).unwrap_or(i64::MAX))
        .fetch_all(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(rows.into_iter().next())
    }

    /// The number of jobs in each status.
    pub async fn job_counts(&self) -> Result<Vec<(JobStatus, i64)>, DbError> {
        let rows = sqlx::query_as::<_, (JobStatus, i64)>("SELECT status, COUNT(*) FROM jobs GROUP BY status")
            .fetch_all(self.reader())
            .await?;
        Ok(rows)
    }

    /// The job's own copy of its layout document, if the job exists.
    pub async fn job_layout(&self, id: &str) -> Result<Option<Value>, DbError> {
        let row: Option<(Json<Value>,)> =
            sqlx::query_as("SELECT layout FROM jobs WHERE id = ?").bind(id).fetch_optional(self.reader()).await?;
        Ok(row.map(|(Json(v),)| v))
    }

    /// The job's warm-start plan document: `None` when the job does not exist,
    /// `Some(None)` when it has none.
    pub async fn job_warm_start_plan(&self, id: &str) -> Result<Option<Option<Value>>, DbError> {
        let row: Option<(Option<Json<Value>>,)> = sqlx::query_as("SELECT warm_start_plan FROM jobs WHERE id = ?")
            .bind(id)
            .fetch_optional(self.reader())
            .await?;
        Ok(row.map(|(plan,)| plan.map(|Json(v)| v)))
    }

    /// The job's start-state document: `None` when the job does not exist,
    /// `Some(None)` when it has none.
    pub async fn job_start_state(&self, id: &str) -> Result<Option<Option<Value>>, DbError> {
        let row: Option<(Option<Json<Value>>,)> =
            sqlx::query_as("SELECT start_state FROM jobs WHERE id = ?").bind(id).fetch_optional(self.reader()).await?;
        Ok(row.map(|(doc,)| doc.map(|Json(v)| v)))
    }

    /// The job's status, if the job exists.
    pub async fn job_status(&self, id: &str) -> Result<Option<JobStatus>, DbError> {
        let row: Option<(JobStatus,)> =
            sqlx::query_as("SELECT status FROM jobs WHERE id = ?").bind(id).fetch_optional(self.reader()).await?;
        Ok(row.map(|(s,)| s))
    }
}
