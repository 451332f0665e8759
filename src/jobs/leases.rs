//! The lease keeper: calls the store's lease upkeep every [`TICK`], stops
//! the jobs whose lease this node lost (without writing), cancels the jobs a
//! user cancelled through any node, and wakes the scheduler when expired
//! jobs went back to the queue. A failing store is retried with backoff.

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::Duration;

use tokio::sync::{Notify, watch};

use super::control::{Controls, JobControl};
use crate::db::Db;

/// How often the upkeep runs: a cancel through another node takes effect
/// within this plus one generation.
pub const TICK: Duration = Duration::from_millis(250);
/// The longest wait between attempts while the store fails.
const MAX_BACKOFF: Duration = Duration::from_secs(5);

/// Runs the upkeep until `stop` turns true.
pub async fn keep(db: Db, controls: Arc<Controls>, wake: Arc<Notify>, mut stop: watch::Receiver<bool>) {
    let mut wait = TICK;
    loop {
        tokio::select! {
            _ = tokio::time::sleep(wait) => {}
            _ = stop.wait_for(|s| *s) => return,
        }
        let tick = match db.lease_tick().await {
            Ok(tick) => {
                wait = TICK;
                tick
            }
            Err(e) => {
                wait = (wait * 2).min(MAX_BACKOFF);
                tracing::warn!(error = %e, retry_in_ms = wait.as_millis() as u64, "lease upkeep failed");
                continue;
            }
        };
        for id in &tick.lost {
            tracing::warn!(job = %id, "lost the job's lease; it stops at its next generation, another node resumes it");
            controls.if_present(id, |c| c.stop.store(true, Ordering::SeqCst));
        }
        for id in &tick.cancelled {
            controls.if_present(id, JobControl::cancel);
        }
        for id in &tick.recovered.failed {
            tracing::error!(job = %id, "the job crashed its node repeatedly before its first checkpoint; failed");
        }
        if tick.recovered.requeued > 0 {
            tracing::info!(jobs = tick.recovered.requeued, "re-queued jobs whose lease expired");
            wake.notify_one();
        }
    }
}
