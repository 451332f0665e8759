//! The `layouts` table on SQLite: stored, validated layout documents.

use serde_json::Value;
use sqlx::FromRow;

use super::SqliteStore;
use crate::db::DbError;
use crate::db::layouts::{LayoutRecord, NewLayout};

impl SqliteStore {
    /// Stores a layout and returns its record.
    pub async fn insert_layout(&self, layout: NewLayout<'_>) -> Result<LayoutRecord, DbError> {
        let record = sqlx::query_as::<_, LayoutRecord>(
            "INSERT INTO layouts (id, name, document, welds, robots, created_at) VALUES (?, ?, ?, ?, ?, ?) \
             RETURNING seq, id, name, welds, robots, created_at",
        )
        .bind(layout.id)
        .bind(layout.name)
        .bind(serde_json::to_string(layout.document)?)
        .bind(layout.welds as i64)
        .bind(layout.robots as i64)
        .bind(crate::db::now())
        .fetch_one(self.writer())
        .await?;
        Ok(record)
    }

    /// The layout with this id and its document.
    pub async fn layout(&self, id: &str) -> Result<Option<(LayoutRecord, Value)>, DbError> {
        #[derive(FromRow)]
        struct Row {
            #[sqlx(flatten)]
            record: LayoutRecord,
            document: String,
        }
        let row = sqlx::query_as::<_, Row>(
            "SELECT seq, id, name, welds, robots, created_at, document FROM layouts WHERE id = ?",
        )
        .bind(id)
        .fetch_optional(self.reader())
        .await?;
        match row {
            Some(r) => Ok(Some((r.record, serde_json::from_str(&r.document)?))),
            None => Ok(None),
        }
    }

    /// Up to `limit` layouts, newest first, older than `before` (a `seq`) when given.
    pub async fn layouts(&self, before: Option<i64>, limit: u32) -> Result<Vec<LayoutRecord>, DbError> {
        let rows = sqlx::query_as::<_, LayoutRecord>(
            "SELECT seq, id, name, welds, robots, created_at FROM layouts WHERE seq < ? ORDER BY seq DESC LIMIT ?",
        )
        .bind(before.unwrap_or(i64::MAX))
        .bind(i64::from(limit))
        .fetch_all(self.reader())
        .await?;
        Ok(rows)
    }

    /// Deletes a layout; false when there was none.
    pub async fn delete_layout(&self, id: &str) -> Result<bool, DbError> {
        let done = sqlx::query("DELETE FROM layouts WHERE id = ?").bind(id).execute(self.writer()).await?;
        Ok(done.rows_affected() > 0)
    }
}
