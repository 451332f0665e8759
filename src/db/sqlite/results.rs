//! The `results` and `schedules` tables on SQLite: each finished job's best
//! plan and summary, and every schedule of a robust job's final front.

use serde_json::Value;
use sqlx::types::Json;

use super::SqliteStore;
use crate::db::DbError;

impl SqliteStore {
    /// The stored result summary of a job.
    pub async fn result(&self, job_id: &str) -> Result<Option<Value>, DbError> {
        let row: Option<(Json<Value>,)> = sqlx::query_as("SELECT summary FROM results WHERE job_id = ?")
            .bind(job_id)
            .fetch_optional(self.reader())
            .await?;
        Ok(row.map(|(Json(v),)| v))
    }

    /// Schedule `n` of a finished robust job's final front: the point JSON with its plan.
    pub async fn schedule(&self, job_id: &str, n: u64) -> Result<Option<Value>, DbError> {
        let Ok(n) = i64::try_from(n) else { return Ok(None) };
        let row: Option<(Json<Value>,)> = sqlx::query_as("SELECT point FROM schedules WHERE job_id = ? AND n = ?")
            .bind(job_id)
            .bind(n)
            .fetch_optional(self.reader())
            .await?;
        Ok(row.map(|(Json(v),)| v))
    }
}
