//! The workers' batched writes on PostgreSQL, one transaction per batch,
//! each job's writes conditional on this node's lease.

use std::collections::{HashMap, HashSet};

use super::PgStore;
use crate::db::generations::{encode_f32, encode_pairs};
use crate::db::jobs::Progress;
use crate::db::writes::WriteOp;
use crate::db::{DbError, now};

/// The job a write is for.
fn job_of(op: &WriteOp) -> &str {
    match op {
        WriteOp::Generation { job_id, .. }
        | WriteOp::Checkpoint { job_id, .. }
        | WriteOp::Finish { job_id, .. }
        | WriteOp::Requeue { job_id } => job_id,
    }
}

impl PgStore {
    /// Applies a batch in order in one transaction. The rows of the batch's
    /// jobs are first locked where this node still holds their lease (its
    /// `lease_owner` and `lease_epoch`); the writes of any other job are
    /// dropped, and the job is reported lost by the next lease tick.
    pub async fn apply(&self, batch: &[WriteOp]) -> Result<(), DbError> {
        let mut jobs: Vec<&str> = batch.iter().map(job_of).collect();
        jobs.sort_unstable();
        jobs.dedup();
        let (ids, epochs): (Vec<String>, Vec<i64>) = {
            let leases = self.leases();
            jobs.iter().filter_map(|id| leases.held.get(*id).map(|e| (id.to_string(), *e))).unzip()
        };
        let mut tx = self.pool().begin().await?;
        // Locked in id order, so two nodes' batches cannot deadlock.
        let held: Vec<(String,)> = sqlx::query_as(
            "SELECT jobs.id FROM jobs JOIN unnest($1::text[], $2::bigint[]) AS l(id, epoch) \
             ON jobs.id = l.id AND jobs.lease_epoch = l.epoch \
             WHERE jobs.lease_owner = $3 AND jobs.status = 'running' ORDER BY jobs.id FOR UPDATE OF jobs",
        )
        .bind(&ids)
        .bind(&epochs)
        .bind(self.node())
        .fetch_all(&mut *tx)
        .await?;
        let held: HashSet<String> = held.into_iter().map(|(id,)| id).collect();
        let mut latest: HashMap<&str, Progress> = HashMap::new();
        let mut released = Vec::new();
        for op in batch.iter().filter(|op| held.contains(job_of(op))) {
            match op {
                WriteOp::Generation { job_id, row } => {
                    sqlx::query(
                        "INSERT INTO generations (job_id, generation, elapsed_s, evaluations, best_objective, \
                         best_makespan, best_deadlocks, mean_objective, worst_objective, ranked, front, front_size, \
                         hypervolume) VALUES ($1, $2, $3, $4, $5, $6, $7, $8, $9, $10, $11, $12, $13) \
                         ON CONFLICT (job_id, generation) DO UPDATE SET elapsed_s = excluded.elapsed_s, \
                         evaluations = excluded.evaluations, best_objective = excluded.best_objective, \
                         best_makespan = excluded.best_makespan, best_deadlocks = excluded.best_deadlocks, \
                         mean_objective = excluded.mean_objective, worst_objective = excluded.worst_objective, \
                         ranked = excluded.ranked, front = excluded.front, front_size = excluded.front_size, \
                         hypervolume = excluded.hypervolume",
                    )
                    .bind(job_id)
                    .bind(i64::try_from(row.generation).unwrap_or(i64::MAX))
                    .bind(row.elapsed_s)
                    .bind(i64::try_from(row.evaluations).unwrap_or(i64::MAX))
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
                    let progress = Progress {
                        generation: row.generation,
                        best_objective: row.best_objective,
                        best_makespan: row.best_makespan,
                        best_deadlocks: row.best_deadlocks,
                        evaluations: row.evaluations,
                        elapsed_s: row.elapsed_s,
                        front_size: row.front_size,
                        hypervolume: row.hypervolume,
                    };
                    latest.insert(job_id.as_str(), progress);
                }
                WriteOp::Checkpoint { job_id, generation, state } => {
                    sqlx::query(
                        "INSERT INTO checkpoints (job_id, generation, state, created_at) VALUES ($1, $2, $3, $4) \
                         ON CONFLICT (job_id) DO UPDATE SET generation = excluded.generation, state = excluded.state, \
                         created_at = excluded.created_at",
                    )
                    .bind(job_id)
                    .bind(i64::try_from(*generation).unwrap_or(i64::MAX))
                    .bind(state)
                    .bind(now())
                    .execute(&mut *tx)
                    .await?;
                    sqlx::query("UPDATE jobs SET checkpointed_since_claim = TRUE WHERE id = $1")
                        .bind(job_id)
                        .execute(&mut *tx)
                        .await?;
                }
                WriteOp::Finish { job_id, status, result, schedules, error } => {
                    if let Some((plan, summary)) = result {
                        sqlx::query(
                            "INSERT INTO results (job_id, plan, summary) VALUES ($1, $2, $3) ON CONFLICT (job_id) \
                             DO UPDATE SET plan = excluded.plan, summary = excluded.summary",
                        )
                        .bind(job_id)
                        .bind(serde_json::to_string(plan)?)
                        .bind(serde_json::to_string(summary)?)
                        .execute(&mut *tx)
                        .await?;
                    }
                    for (n, point) in schedules.iter().enumerate() {
                        sqlx::query(
                            "INSERT INTO schedules (job_id, n, point) VALUES ($1, $2, $3) ON CONFLICT (job_id, n) \
                             DO UPDATE SET point = excluded.point",
                        )
                        .bind(job_id)
                        .bind(i64::try_from(n).unwrap_or(i64::MAX))
                        .bind(serde_json::to_string(point)?)
                        .execute(&mut *tx)
                        .await?;
                    }
                    sqlx::query(
                        "UPDATE jobs SET status = $1, error = $2, finished_at = $3, lease_owner = NULL, \
                         lease_expires = NULL WHERE id = $4",
                    )
                    .bind(status.as_str())
                    .bind(error)
                    .bind(now())
                    .bind(job_id)
                    .execute(&mut *tx)
                    .await?;
                    sqlx::query("DELETE FROM checkpoints WHERE job_id = $1").bind(job_id).execute(&mut *tx).await?;
                    released.push(job_id.as_str());
                }
                WriteOp::Requeue { job_id } => {
                    sqlx::query(
                        "UPDATE jobs SET status = 'queued', lease_owner = NULL, lease_expires = NULL WHERE id = $1",
                    )
                    .bind(job_id)
                    .execute(&mut *tx)
                    .await?;
                    released.push(job_id.as_str());
                }
            }
        }
        for (job_id, progress) in &latest {
            sqlx::query("UPDATE jobs SET progress = $1 WHERE id = $2")
                .bind(serde_json::to_string(progress)?)
                .bind(job_id)
                .execute(&mut *tx)
                .await?;
        }
        for job_id in &released {
            sqlx::query(
                "UPDATE claims SET ended_at = clock_timestamp() FROM jobs \
                 WHERE claims.job_id = $1 AND jobs.id = $1 AND claims.epoch = jobs.lease_epoch",
            )
            .bind(job_id)
            .execute(&mut *tx)
            .await?;
        }
        tx.commit().await?;
        let mut leases = self.leases();
        for job_id in released {
            leases.held.remove(job_id);
        }
        for job_id in jobs.iter().filter(|id| !held.contains(**id)) {
            if leases.held.remove(*job_id).is_some() {
                tracing::warn!(job = %job_id, "this node lost the job's lease; its writes are dropped");
                leases.lost.insert(job_id.to_string());
            }
        }
        Ok(())
    }
}
