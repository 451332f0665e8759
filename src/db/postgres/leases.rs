//! Leases on PostgreSQL: renewal of this node's leases, re-queueing of the
//! jobs whose lease expired (at start-up too), and the cancel poll.

use std::time::Instant;

use super::PgStore;
use crate::db::jobs::{MAX_CRASHES, Recovered};
use crate::db::{DbError, LeaseTick, now};

impl PgStore {
    /// Re-queues the jobs whose lease expired, on any node: their claim in
    /// the lease history ends at the expiry; a crash counts when no
    /// checkpoint was written since the claim, and the [`MAX_CRASHES`]th
    /// fails the job. Jobs with a live lease are left to their nodes.
    pub async fn recover_crashed(&self) -> Result<Recovered, DbError> {
        let mut tx = self.pool().begin().await?;
        // Rows another transaction holds are left for the next pass, so this never waits on a frozen node.
        let expired: Vec<(String,)> = sqlx::query_as(
            "SELECT id FROM jobs WHERE status = 'running' AND lease_expires < now() FOR UPDATE SKIP LOCKED",
        )
        .fetch_all(&mut *tx)
        .await?;
        let expired: Vec<String> = expired.into_iter().map(|(id,)| id).collect();
        if expired.is_empty() {
            tx.rollback().await?;
            return Ok(Recovered::default());
        }
        sqlx::query(
            "UPDATE claims c SET ended_at = j.lease_expires FROM jobs j \
             WHERE j.id = ANY($1) AND j.id = c.job_id AND c.epoch = j.lease_epoch AND c.ended_at IS NULL",
        )
        .bind(&expired)
        .execute(&mut *tx)
        .await?;
        sqlx::query("UPDATE jobs SET crashes = crashes + 1 WHERE id = ANY($1) AND NOT checkpointed_since_claim")
            .bind(&expired)
            .execute(&mut *tx)
            .await?;
        let failed: Vec<(String,)> = sqlx::query_as(
            "UPDATE jobs SET status = 'failed', finished_at = $1, error = $2, lease_owner = NULL, lease_expires = NULL \
             WHERE id = ANY($3) AND crashes >= $4 RETURNING id",
        )
        .bind(now())
        .bind(format!(
            "the node running this job stopped abnormally {MAX_CRASHES} times before the job wrote a checkpoint; \
             it is not retried"
        ))
        .bind(&expired)
        .bind(MAX_CRASHES)
        .fetch_all(&mut *tx)
        .await?;
        let requeued = sqlx::query(
            "UPDATE jobs SET status = 'queued', lease_owner = NULL, lease_expires = NULL \
             WHERE id = ANY($1) AND status = 'running'",
        )
        .bind(&expired)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(Recovered { requeued: requeued.rows_affected(), failed: failed.into_iter().map(|(id,)| id).collect() })
    }

    /// One pass of lease upkeep: the cancel poll on every call; every
    /// `--lease-renew`, the renewal of this node's leases and the re-queueing
    /// of expired ones. A lease that could not be renewed (another node
    /// re-queued the job) is lost, as is one whose writes were refused.
    pub async fn lease_tick(&self) -> Result<LeaseTick, DbError> {
        let mut tick = LeaseTick::default();
        let writing = self.writing.lock().await;
        let (due, held) = {
            let leases = self.leases();
            let due = leases.renewed.is_none_or(|at| at.elapsed() >= self.lease.renew);
            (due, leases.held.clone())
        };
        if due && !held.is_empty() {
            let (ids, epochs): (Vec<String>, Vec<i64>) = held.iter().map(|(id, e)| (id.clone(), *e)).unzip();
            let renewed: Vec<(String,)> = sqlx::query_as(
                "UPDATE jobs SET lease_expires = now() + make_interval(secs => $1) \
                 FROM unnest($2::text[], $3::bigint[]) AS l(id, epoch) \
                 WHERE jobs.id = l.id AND jobs.lease_epoch = l.epoch AND jobs.lease_owner = $4 \
                 AND jobs.status = 'running' RETURNING jobs.id",
            )
            .bind(self.ttl_s())
            .bind(&ids)
            .bind(&epochs)
            .bind(self.node())
            .fetch_all(self.pool())
            .await?;
            let renewed: std::collections::HashSet<String> = renewed.into_iter().map(|(id,)| id).collect();
            let mut leases = self.leases();
            for (id, epoch) in held {
                if !renewed.contains(&id) && leases.held.get(&id) == Some(&epoch) {
                    leases.held.remove(&id);
                    leases.lost.insert(id);
                }
            }
        }
        drop(writing);
        if due {
            tick.recovered = self.recover_crashed().await?;
            self.leases().renewed = Some(Instant::now());
        }
        let cancelled: Vec<(String,)> =
            sqlx::query_as("SELECT id FROM jobs WHERE lease_owner = $1 AND status = 'running' AND cancel_requested")
                .bind(self.node())
                .fetch_all(self.pool())
                .await?;
        tick.cancelled = cancelled.into_iter().map(|(id,)| id).collect();
        tick.lost = self.leases().lost.drain().collect();
        Ok(tick)
    }
}
