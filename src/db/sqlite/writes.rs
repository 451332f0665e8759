//! The workers' batched writes on SQLite, one transaction per batch.

use sqlx::types::Json;
use std::collections::HashMap;

use super::SqliteStore;
use crate::db::generations::{encode_f32, encode_pairs};
use crate::db::jobs::Progress;
use crate::db::writes::WriteOp;
use crate::db::{DbError, now};
use crate::domain::optimizer::solver::StopReason;

impl SqliteStore {
    /// Applies a batch of writes in order, in one transaction.
    pub async fn apply(&self, batch: &[WriteOp]) -> Result<(), DbError> {
        let mut tx = self.writer().begin_with("BEGIN IMMEDIATE").await?;
        // Only each job's last generation in the batch sets its `progress`.
        let mut latest: HashMap<&str, Progress> = HashMap::new();
        for op in batch {
            match op {
                WriteOp::Generation { job_id, row } => {
                    sqlx::query(
                        "INSERT OR REPLACE INTO generations (job_id, generation, elapsed_s, evaluations, \
                         best_objective, best_makespan, best_deadlocks, mean_objective, worst_objective, ranked, \
                         front, front_size, hypervolume) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                    )
                    .bind(job_id)
                    .bind(row.generation as i64)
                    .bind(row.elapsed_s)
                    .bind(row.evaluations as i64)
                    .bind(row.best_objective)
                    .bind(row.best_makespan)
                    .bind(i64::from(row.best_deadlocks))
                    .bind(row.mean_objective)
                    .bind(row.worst_objective)
                    .bind(row.ranked.as_deref().map(encode_f32))
                    .bind(row.front.as_deref().map(encode_pairs))
                    .bind(row.front_size.map(i64::from))
                    .bind(row.hypervolume)
                    .execute(&mut *tx)
                    .await?;
                    latest.insert(job_id.as_str(), row.progress());
                }
                WriteOp::ThinRanked { job_id, stride } => {
                    sqlx::query(
                        "UPDATE generations SET ranked = NULL, front = NULL \
                         WHERE job_id = ? AND generation % ? != 0 AND (ranked IS NOT NULL OR front IS NOT NULL)",
                    )
                    .bind(job_id)
                    .bind(i64::try_from(*stride).unwrap_or(i64::MAX))
                    .execute(&mut *tx)
                    .await?;
                }
                WriteOp::Checkpoint { job_id, generation, state } => {
                    sqlx::query(
                        "INSERT OR REPLACE INTO checkpoints (job_id, generation, state, created_at) VALUES (?, ?, ?, ?)",
                    )
                    .bind(job_id)
                    .bind(*generation as i64)
                    .bind(state)
                    .bind(now())
                    .execute(&mut *tx)
                    .await?;
                    sqlx::query("UPDATE jobs SET checkpointed_since_claim = 1 WHERE id = ?")
                        .bind(job_id)
                        .execute(&mut *tx)
                        .await?;
                }
                WriteOp::Finish { job_id, status, stop_reason, result, schedules, error } => {
                    if let Some((plan, summary)) = result {
                        sqlx::query("INSERT OR REPLACE INTO results (job_id, plan, summary) VALUES (?, ?, ?)")
                            .bind(job_id)
                            .bind(Json(plan))
                            .bind(Json(summary))
                            .execute(&mut *tx)
                            .await?;
                    }
                    for (n, point) in schedules.iter().enumerate() {
                        sqlx::query("INSERT OR REPLACE INTO schedules (job_id, n, point) VALUES (?, ?, ?)")
                            .bind(job_id)
                            .bind(n as i64)
                            .bind(Json(point))
                            .execute(&mut *tx)
                            .await?;
                    }
                    sqlx::query(
                        "UPDATE jobs SET status = ?, stop_reason = ?, error = ?, finished_at = ? \
                         WHERE id = ? AND status = 'running'",
                    )
                    .bind(status)
                    .bind(stop_reason.map(StopReason::as_str))
                    .bind(error)
                    .bind(now())
                    .bind(job_id)
                    .execute(&mut *tx)
                    .await?;
                    sqlx::query("DELETE FROM checkpoints WHERE job_id = ?").bind(job_id).execute(&mut *tx).await?;
                }
                WriteOp::Requeue { job_id } => {
                    sqlx::query("UPDATE jobs SET status = 'queued' WHERE id = ? AND status = 'running'")
                        .bind(job_id)
                        .execute(&mut *tx)
                        .await?;
                }
            }
        }
        for (job_id, progress) in latest {
            sqlx::query("UPDATE jobs SET progress = ? WHERE id = ?")
                .bind(Json(&progress))
                .bind(job_id)
                .execute(&mut *tx)
                .await?;
        }
        tx.commit().await?;
        Ok(())
    }
}
