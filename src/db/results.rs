//! The `results` table: each finished job's best plan and summary.

use serde_json::Value;
use sqlx::types::Json;

use super::{Db, DbError};

impl Db {
    /// The stored result summary of a job.
    pub async fn result(&self, job_id: &str) -> Result<Option<Value>, DbError> {
        let row: Option<(Json<Value>,)> = sqlx::query_as("SELECT summary FROM results WHERE job_id = ?")
            .bind(job_id)
            .fetch_optional(self.reader())
            .await?;
        Ok(row.map(|(Json(v),)| v))
    }
}
