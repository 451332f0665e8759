//! The `generations` table on SQLite: one row per generation of every job.

use super::SqliteStore;
use crate::db::DbError;
use crate::db::generations::{Generation, Row};

impl SqliteStore {
    /// Up to `limit` generations of a job from generation `from` on, in order.
    pub async fn generations(&self, job_id: &str, from: u64, limit: u32) -> Result<Vec<Generation>, DbError> {
        let rows = sqlx::query_as::<_, Row>(concat!(
            "SELECT ",
            generation_columns!(),
            " FROM generations WHERE job_id = ? AND generation >= ? ORDER BY generation LIMIT ?"
        ))
        .bind(job_id)
        .bind(i64::try_from(from).unwrap_or(i64::MAX))
        .bind(i64::from(limit))
        .fetch_all(self.reader())
        .await?;
        Ok(rows.into_iter().map(Generation::from).collect())
    }

    /// The latest stored generation of a job.
    pub async fn latest_generation(&self, job_id: &str) -> Result<Option<Generation>, DbError> {
        let row = sqlx::query_as::<_, Row>(concat!(
            "SELECT ",
            generation_columns!(),
            " FROM generations WHERE job_id = ? ORDER BY generation DESC LIMIT 1"
        ))
        .bind(job_id)
        .fetch_optional(self.reader())
        .await?;
        Ok(row.map(Generation::from))
    }
}
