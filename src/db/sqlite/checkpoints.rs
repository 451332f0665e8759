//! The `checkpoints` table on SQLite: the optimizer's latest serialised
//! state of each unfinished job.

use super::SqliteStore;
use crate::db::DbError;

impl SqliteStore {
    /// The latest checkpoint of a job: its generation and the serialised state.
    pub async fn checkpoint(&self, job_id: &str) -> Result<Option<(u64, String)>, DbError> {
        let row: Option<(i64, String)> = sqlx::query_as("SELECT generation, state FROM checkpoints WHERE job_id = ?")
            .bind(job_id)
            .fetch_optional(self.writer())
            .await?;
        Ok(row.map(|(g, s)| (g.max(0) as u64, s)))
    }
}
