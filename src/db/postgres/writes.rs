//! The workers' batched writes on PostgreSQL, one transaction per batch,
//! each job's writes conditional on this node's lease.

use std::collections::{HashMap, HashSet};

use super::PgStore;
use crate::db::generations::{Generation, encode_f32, encode_pairs};
use crate::db::jobs::Progress;
use crate::db::writes::WriteOp;
use crate::db::{DbError, now};
use crate::domain::optimizer::solver::StopReason;

/// The job a write is for.
fn job_of(op: &WriteOp) -> &str {
    match op {
        WriteOp::Generation { job_id, .. }
        | WriteOp::ThinRanked { job_id, .. }
        | WriteOp::Checkpoint { job_id, .. }
        | WriteOp::Finish { job_id, .. }
        | WriteOp::Requeue { job_id } => job_id,
    }
}

/// A batch's generation rows as columns, inserted by one statement.
#[derive(Default)]
struct GenerationColumns {
    /// Each row's (job, generation), to keep only the last of duplicates.
    keys: HashMap<(String, i64), usize>,
    job_id: Vec<String>,
    generation: Vec<i64>,
    elapsed_s: Vec<f64>,
    evaluations: Vec<i64>,
    best_objective: Vec<f64>,
    best_makespan: Vec<f64>,
    best_deadlocks: Vec<i64>,
    mean_objective: Vec<f64>,
    worst_objective: Vec<f64>,
    ranked: Vec<Option<Vec<u8>>>,
    front: Vec<Option<Vec<u8>>>,
    front_size: Vec<Option<i64>>,
    hypervolume: Vec<Option<f64>>,
}

impl GenerationColumns {
    /// Blanks the ranked values and fronts of `job_id`'s pending rows whose
    /// generation is not a multiple of `stride`, as the stored rows are.
    fn thin(&mut self, job_id: &str, stride: i64) {
        for at in 0..self.job_id.len() {
            if self.job_id[at] == job_id && self.generation[at] % stride != 0 {
                self.ranked[at] = None;
                self.front[at] = None;
            }
        }
    }

    /// Adds a row; a later row of the same job and generation replaces an earlier one.
    fn push(&mut self, job_id: &str, row: &Generation) {
        let generation = i64::try_from(row.generation).unwrap_or(i64::MAX);
        let values = (
            i64::try_from(row.evaluations).unwrap_or(i64::MAX),
            row.ranked.as_deref().map(encode_f32),
            row.front.as_deref().map(encode_pairs),
        );
        if let Some(&at) = self.keys.get(&(job_id.to_string(), generation)) {
            self.elapsed_s[at] = row.elapsed_s;
            self.evaluations[at] = values.0;
            self.best_objective[at] = row.best_objective;
            self.best_makespan[at] = row.best_makespan;
            self.best_deadlocks[at] = i64::from(row.best_deadlocks);
            self.mean_objective[at] = row.mean_objective;
            self.worst_objective[at] = row.worst_objective;
            self.ranked[at] = values.1;
            self.front[at] = values.2;
            self.front_size[at] = row.front_size.map(i64::from);
            self.hypervolume[at] = row.hypervolume;
            return;
        }
        self.keys.insert((job_id.to_string(), generation), self.job_id.len());
        self.job_id.push(job_id.to_string());
        self.generation.push(generation);
        self.elapsed_s.push(row.elapsed_s);
        self.evaluations.push(values.0);
        self.best_objective.push(row.best_objective);
        self.best_makespan.push(row.best_makespan);
        self.best_deadlocks.push(i64::from(row.best_deadlocks));
        self.mean_objective.push(row.mean_objective);
        self.worst_objective.push(row.worst_objective);
        self.ranked.push(values.1);
        self.front.push(values.2);
        self.front_size.push(row.front_size.map(i64::from));
        self.hypervolume.push(row.hypervolume);
    }

    /// Inserts (or, for a resumed run, replaces) every row in one statement.
    async fn insert(self, tx: &mut sqlx::PgConnection) -> Result<(), DbError> {
        if self.job_id.is_empty() {
            return Ok(());
        }
        sqlx::query(
            "INSERT INTO generations (job_id, generation, elapsed_s, evaluations, best_objective, best_makespan, \
             best_deadlocks, mean_objective, worst_objective, ranked, front, front_size, hypervolume) \
             SELECT * FROM unnest($1::text[], $2::bigint[], $3::float8[], $4::bigint[], $5::float8[], $6::float8[], \
             $7::bigint[], $8::float8[], $9::float8[], $10::bytea[], $11::bytea[], $12::bigint[], $13::float8[]) \
             ON CONFLICT (job_id, generation) DO UPDATE SET elapsed_s = excluded.elapsed_s, \
             evaluations = excluded.evaluations, best_objective = excluded.best_objective, \
             best_makespan = excluded.best_makespan, best_deadlocks = excluded.best_deadlocks, \
             mean_objective = excluded.mean_objective, worst_objective = excluded.worst_objective, \
             ranked = excluded.ranked, front = excluded.front, front_size = excluded.front_size, \
             hypervolume = excluded.hypervolume",
        )
        .bind(self.job_id)
        .bind(self.generation)
        .bind(self.elapsed_s)
        .bind(self.evaluations)
        .bind(self.best_objective)
        .bind(self.best_makespan)
        .bind(self.best_deadlocks)
        .bind(self.mean_objective)
        .bind(self.worst_objective)
        .bind(self.ranked)
        .bind(self.front)
        .bind(self.front_size)
        .bind(self.hypervolume)
        .execute(tx)
        .await?;
        Ok(())
    }
}

impl PgStore {
    /// Applies a batch in order in one transaction. The rows of the batch's
    /// jobs are first locked where this node still holds their lease (its
    /// `lease_owner` and `lease_epoch`); the writes of any other job are
    /// dropped, and the job is reported lost by the next lease tick.
    pub async fn apply(&self, batch: &[WriteOp]) -> Result<(), DbError> {
        let _writing = self.writing.lock().await;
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
        let mut rows = GenerationColumns::default();
        for op in batch.iter().filter(|op| held.contains(job_of(op))) {
            match op {
                WriteOp::Generation { job_id, row } => {
                    rows.push(job_id, row);
                    latest.insert(job_id.as_str(), row.progress());
                }
                WriteOp::ThinRanked { job_id, stride } => {
                    let stride = i64::try_from(*stride).unwrap_or(i64::MAX).max(1);
                    rows.thin(job_id, stride);
                    sqlx::query(
                        "UPDATE generations SET ranked = NULL, front = NULL \
                         WHERE job_id = $1 AND generation % $2 != 0 AND (ranked IS NOT NULL OR front IS NOT NULL)",
                    )
                    .bind(job_id)
                    .bind(stride)
                    .execute(&mut *tx)
                    .await?;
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
                WriteOp::Finish { job_id, status, stop_reason, result, schedules, error } => {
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
                         lease_expires = NULL, stop_reason = $5 WHERE id = $4",
                    )
                    .bind(status.as_str())
                    .bind(error)
                    .bind(now())
                    .bind(job_id)
                    .bind(stop_reason.map(StopReason::as_str))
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
        rows.insert(&mut tx).await?;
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
