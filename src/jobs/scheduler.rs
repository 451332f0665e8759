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
    pub async fn run(mut self) {
        loop {
            if *self.shutdown.borrow() {
                return;
            }
            if self.claim_one().await {
                continue;
            }
            tokio::select! {
                _ = self.wake.notified() => {}
                _ = tokio::time::sleep(POLL) => {}
                _ = self.shutdown.changed() => {}
            }
        }
    }

    /// Claims and hands out the next job if it fits; true if one was handed out.
    async fn claim_one(&mut self) -> bool {
        let free = self.slots.available_permits();
        if free == 0 || self.storage.problem().is_some() {
            return false;
        }
        // With every slot free, the oldest job is claimed whatever it asks
        // for: a job queued under a larger `--workers` must not block the queue.
        let fits = if free >= self.total_slots { usize::MAX } else { free };
        let job = match self.db.claim_job(fits).await {
            Ok(Some(job)) => job,
            Ok(None) => return false,
            Err(e) => {
                tracing::error!(error = %e, "cannot claim a job");
                return false;
            }
        };
        let needed = u32::try_from(job.threads).unwrap_or(u32::MAX).clamp(1, u32::try_from(free).unwrap_or(u32::MAX));
        // Only the scheduler takes permits, so `needed <= free` are available.
        let Ok(permit) = self.slots.clone().try_acquire_many_owned(needed) else {
            tracing::error!(job = %job.id, "worker slots vanished; the job goes back to the queue at restart");
            return false;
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
            return false;
        }
        true
    }
}
