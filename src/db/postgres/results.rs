//! The `results`, `schedules` and `checkpoints` tables on PostgreSQL: what a
//! job leaves behind, finished or not.

use serde_json::Value;

use super::PgStore;
use crate::db::DbError;

impl PgStore {
    /// The stored result summary of a job.
    pub async fn result(&self, job_id: &str) -> Result<Option<Value>, DbError> {
        let row: Option<(String,)> = sqlx::query_as("SELECT summary FROM results WHERE job_id = $1")
            .bind(job_id)
            .fetch_optional(self.pool())
            .await?;
        Ok(row.map(|(text,)| serde_json::from_str(&text)).transpose()?)
    }

    /// Schedule `n` of a finished robust job's final front: the point JSON with its plan.
    pub async fn schedule(&self, job_id: &str, n: u64) -> Result<Option<Value>, DbError> {
        let Ok(n) = i64::try_from(n) else { return Ok(None) };
        let row: Option<(String,)> = sqlx::query_as("SELECT point FROM schedules WHERE job_id = $1 AND n = $2")
            .bind(job_id)
            .bind(n)
            .fetch_optional(self.pool())
            .await?;
        Ok(row.map(|(text,)| serde_json::from_str(&text)).transpose()?)
    }

    /// The latest checkpoint of a job: its generation and the serialised state.
    pub async fn checkpoint(&self, job_id: &str) -> Result<Option<(u64, String)>, DbError> {
        let row: Option<(i64, String)> = sqlx::query_as("SELECT generation, state FROM checkpoints WHERE job_id = $1")
            .bind(job_id)
            .fetch_optional(self.pool())
            .await?;
        Ok(row.map(|(g, s)| (u64::try_from(g).unwrap_or(0), s)))
    }
}
