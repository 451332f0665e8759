//! The scheduler task: claims queued jobs from the database in submission
//! order whenever enough worker slots are free, and hands them to workers.

use std::sync::Arc;
use std::sync::mpsc::Sender;
use std::time::Duration;

use tokio::sync::{Notify, Semaphore, watch};

use super::control::Controls;
use super::storage::StorageHealth;
use super::worker::Assignment;
use crate::db::Db;

/// How often the queue is polled when nothing wakes the scheduler.
const POLL: Duration = Duration::from_millis(500);
/// The longest wait between claims while the store fails.
const MAX_BACKOFF: Duration = Duration::from_secs(8);

/// The wait before the next claim after `failures` failed claims in a row:
/// the poll interval, doubled per failure up to [`MAX_BACKOFF`].
fn retry_after(failures: u32) -> Duration {
    POLL.saturating_mul(1 << failures.min(16)).min(MAX_BACKOFF)
}

/// What one claim attempt did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Claim {
    /// A job went to a worker.
    HandedOut,
    /// Nothing to claim, or no room for it.
    Idle,
    /// The store failed.
    Failed,
}

/// What the scheduler needs.
pub struct Scheduler {
    /// The job store.
    pub db: Db,
    /// Free worker slots.
    pub slots: Arc<Semaphore>,
    /// All worker slots.
    pub total_slots: usize,
    /// Woken on submission and when slots free up.
    pub wake: Arc<Notify>,
    /// Every job's stop flags.
    pub controls: Arc<Controls>,
    /// Where claimed jobs go.
    pub workers: Sender<Assignment>,
    /// Turns true on shutdown.
    pub shutdown: watch::Receiver<bool>,
    /// The store's health: nothing is claimed while it is degraded.
    pub storage: Arc<StorageHealth>,
}

impl Scheduler {
    /// Runs until shutdown; dropping `workers` on return lets idle workers exit.
    /// While the store fails, claims back off (see [`retry_after`]) and
    /// wake-ups do not cut the wait short.
    pub async fn run(mut self) {
        let mut failures: u32 = 0;
        loop {
            if *self.shutdown.borrow() {
                return;
            }
            match self.claim_one().await {
                Claim::HandedOut => {
                    failures = 0;
                    continue;
                }
                Claim::Idle => failures = 0,
                Claim::Failed => failures = failures.saturating_add(1),
            }
            if failures > 0 {
                let wait = retry_after(failures);
                tracing::warn!(failures, retry_in_ms = wait.as_millis() as u64, "claims fail; backing off");
                tokio::select! {
                    _ = tokio::time::sleep(wait) => {}
                    _ = self.shutdown.changed() => {}
                }
                continue;
            }
            tokio::select! {
                _ = self.wake.notified() => {}
                _ = tokio::time::sleep(POLL) => {}
                _ = self.shutdown.changed() => {}
            }
        }
    }

    /// Claims and hands out the next job if it fits.
    async fn claim_one(&mut self) -> Claim {
        let free = self.slots.available_permits();
        if free == 0 || self.storage.problem().is_some() {
            return Claim::Idle;
        }
        // With every slot free, the oldest job is claimed whatever it asks
        // for: a job queued under a larger `--workers` must not block the queue.
        let fits = if free >= self.total_slots { usize::MAX } else { free };
        let job = match self.db.claim_job(fits).await {
            Ok(Some(job)) => job,
            Ok(None) => return Claim::Idle,
            Err(e) => {
                tracing::error!(error = %e, "cannot claim a job");
                return Claim::Failed;
            }
        };
        let needed = u32::try_from(job.threads).unwrap_or(u32::MAX).clamp(1, u32::try_from(free).unwrap_or(u32::MAX));
        // Only the scheduler takes permits, so `needed <= free` are available.
        let Ok(permit) = self.slots.clone().try_acquire_many_owned(needed) else {
            tracing::error!(job = %job.id, "worker slots vanished; the job goes back to the queue at restart");
            return Claim::Idle;
        };
        let control = self.controls.get(&job.id);
        let checkpoint = match self.db.checkpoint(&job.id).await {
            Ok(c) => c.map(|(_, state)| state),
            Err(e) => {
                tracing::error!(job = %job.id, error = %e, "cannot read the checkpoint; starting over");
                None
            }
        };
        if self.workers.send(Assignment { job, checkpoint, control, permit }).is_err() {
            tracing::error!("every worker has stopped");
            return Claim::Idle;
        }
        Claim::HandedOut
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failed_claims_back_off_by_doubling_to_a_cap() {
        let waits: Vec<u64> = (1..=7).map(|n| retry_after(n).as_millis() as u64).collect();
        assert_eq!(waits, [1000, 2000, 4000, 8000, 8000, 8000, 8000]);
        assert_eq!(retry_after(u32::MAX), MAX_BACKOFF);
    }
}
