//! The worker pool and the job lifecycle: a scheduler claims queued jobs in
//! submission order, N worker threads run the optimizer, a writer task
//! stores generations, checkpoints and results in batches. Running jobs
//! checkpoint regularly, so after a crash they resume where they were; a
//! graceful shutdown checkpoints them and puts them back in the queue.

pub mod control;
pub mod leases;
pub mod observer;
pub mod scheduler;
pub mod stats;
pub mod storage;
pub mod worker;
pub mod writer;

use std::sync::atomic::Ordering;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Instant;

use tokio::sync::{Notify, Semaphore, watch};

use self::control::{Controls, JobControl};
use self::scheduler::Scheduler;
use self::stats::{SAMPLE_EVERY, Stats};
use self::storage::StorageHealth;
use self::worker::{WorkerContext, spawn_workers};
use crate::db::jobs::CancelOutcome;
use crate::db::{Db, DbError};
use crate::domain::layout::LayoutLimits;

/// Why the pool could not start.
#[derive(Debug, thiserror::Error)]
pub enum PoolError {
    /// The database failed during recovery.
    #[error(transparent)]
    Db(#[from] DbError),
    /// A worker thread could not be spawned.
    #[error("cannot start worker threads: {0}")]
    Spawn(#[from] std::io::Error),
}

/// The background tasks and threads, joined at shutdown.
struct Running {
    /// The scheduler task.
    scheduler: tokio::task::JoinHandle<()>,
    /// The writer task.
    writer: tokio::task::JoinHandle<()>,
    /// The worker threads.
    workers: Vec<std::thread::JoinHandle<()>>,
    /// Stops the lease keeper, once every write is stored.
    stop_leases: watch::Sender<bool>,
    /// The lease keeper task.
    leases: tokio::task::JoinHandle<()>,
}

/// The running worker pool.
pub struct JobPool {
    /// The job store.
    db: Db,
    /// The number of worker slots (threads).
    workers: usize,
    /// Every claimed job's stop flags.
    controls: Arc<Controls>,
    /// Counters for metrics and readiness.
    stats: Arc<Stats>,
    /// The store's health.
    storage: Arc<StorageHealth>,
    /// Wakes the scheduler.
    wake: Arc<Notify>,
    /// Turns true on shutdown.
    shutdown: watch::Sender<bool>,
    /// Joined at shutdown.
    running: Mutex<Option<Running>>,
}

impl JobPool {
    /// Recovers jobs left running by a crash, then starts `workers` worker
    /// threads, the scheduler and the writer. Stored layouts are read within
    /// `layout_limits`. Must be called inside a tokio runtime.
    pub async fn start(
        db: Db,
        workers: usize,
        layout_limits: LayoutLimits,
        recordings: usize,
    ) -> Result<Arc<JobPool>, PoolError> {
        let workers = workers.max(1);
        let recovered = db.recover_crashed().await?;
        if recovered.requeued > 0 {
            tracing::info!(
                jobs = recovered.requeued,
                "recovered jobs that were running; they resume from their checkpoints"
            );
        }
        for id in &recovered.failed {
            tracing::error!(job = %id, "the job crashed the service repeatedly before its first checkpoint; failed");
        }
        let controls = Arc::new(Controls::default());
        let stats = Arc::new(Stats::default());
        let wake = Arc::new(Notify::new());
        let storage = Arc::new(StorageHealth::new(db.clone(), wake.clone()));
        let (shutdown, shutdown_rx) = watch::channel(false);
        let (writes, writer) = writer::spawn(db.clone(), storage.clone());
        let (to_workers, from_scheduler) = std::sync::mpsc::channel();
        let ctx = WorkerContext {
            writes,
            stats: stats.clone(),
            controls: controls.clone(),
            slots_freed: wake.clone(),
            layout_limits,
            recordings,
        };
        let threads = spawn_workers(workers, from_scheduler, &ctx)?;
        drop(ctx);
        let scheduler = Scheduler {
            db: db.clone(),
            slots: Arc::new(Semaphore::new(workers)),
            total_slots: workers,
            wake: wake.clone(),
            controls: controls.clone(),
            workers: to_workers,
            shutdown: shutdown_rx.clone(),
            storage: storage.clone(),
        };
        let scheduler = tokio::spawn(scheduler.run());
        tokio::spawn(storage::watch(storage.clone(), shutdown_rx.clone()));
        tokio::spawn(sample_rate(stats.clone(), shutdown_rx));
        let (stop_leases, leases_rx) = watch::channel(false);
        let leases = tokio::spawn(leases::keep(db.clone(), controls.clone(), wake.clone(), leases_rx));
        tracing::info!(workers, "worker pool started");
        Ok(Arc::new(JobPool {
            db,
            workers,
            controls,
            stats,
            storage,
            wake,
            shutdown,
            running: Mutex::new(Some(Running { scheduler, writer, workers: threads, stop_leases, leases })),
        }))
    }

    /// This node's id.
    pub fn node(&self) -> &str {
        self.db.node()
    }

    /// The number of worker slots.
    pub fn workers(&self) -> usize {
        self.workers
    }

    /// Counters for metrics.
    pub fn stats(&self) -> &Stats {
        &self.stats
    }

    /// The store's health.
    pub fn storage(&self) -> &StorageHealth {
        &self.storage
    }

    /// Tells the scheduler a job was queued.
    pub fn submitted(&self) {
        self.wake.notify_one();
    }

    /// Cancels a job: a queued one at once, a running one at its next generation.
    pub async fn cancel(&self, id: &str) -> Result<CancelOutcome, DbError> {
        let outcome = self.db.cancel_job(id).await?;
        if outcome == CancelOutcome::Running {
            if self.db.is_shared() {
                // The owning node, this one or another, polls `cancel_requested`.
                self.controls.if_present(id, JobControl::cancel);
            } else {
                self.controls.get(id).cancel();
            }
        }
        Ok(outcome)
    }

    /// Whether every worker thread is alive and no shutdown began.
    pub fn is_alive(&self) -> bool {
        !*self.shutdown.borrow() && self.stats.workers_alive.load(Ordering::SeqCst) == self.workers
    }

    /// Turns true when a shutdown begins.
    pub fn shutdown_signal(&self) -> watch::Receiver<bool> {
        self.shutdown.subscribe()
    }

    /// Graceful shutdown: stops claiming, stops running jobs at their next
    /// generation (they checkpoint and go back to the queue), waits for the
    /// workers and for every write to be stored.
    pub async fn shutdown(&self) {
        self.shutdown.send_replace(true);
        self.controls.stop_all();
        let running = self.running.lock().unwrap_or_else(PoisonError::into_inner).take();
        let Some(running) = running else { return };
        if let Err(e) = running.scheduler.await {
            tracing::error!(error = %e, "the scheduler task failed");
        }
        let workers = running.workers;
        let joined = tokio::task::spawn_blocking(move || {
            for w in workers {
                if w.join().is_err() {
                    tracing::error!("a worker thread panicked");
                }
            }
        })
        .await;
        if joined.is_err() {
            tracing::error!("cannot join the worker threads");
        }
        if let Err(e) = running.writer.await {
            tracing::error!(error = %e, "the writer task failed");
        }
        // Leases were renewed until the last write; the requeues released them.
        running.stop_leases.send_replace(true);
        if running.leases.await.is_err() {
            tracing::error!("the lease keeper task failed");
        }
        tracing::info!("worker pool stopped");
    }
}

/// Samples the evaluation rate until shutdown.
async fn sample_rate(stats: Arc<Stats>, mut shutdown: watch::Receiver<bool>) {
    let mut previous = (Instant::now(), 0);
    loop {
        tokio::select! {
            _ = tokio::time::sleep(SAMPLE_EVERY) => previous = stats.sample(previous, Instant::now()),
            _ = shutdown.changed() => return,
        }
    }
}
