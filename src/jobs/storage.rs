//! The storage guard: notices when the job store stops taking writes (a
//! full disk, an I/O error), when its file is corrupt, and when the file was
//! deleted or replaced under the running service. While it is degraded,
//! `/readyz` answers 503 with the reason, submissions are refused with 503
//! and nothing is claimed. The final writes of the batches the writer gave
//! up (each job's finish or requeue, and its generation rows) are kept in
//! memory; a successful probe write applies them and clears the state, so no
//! job stays `running` without a worker and no result or cancel is lost. If
//! the service stops first, those jobs are `running` at the next start and
//! resume from their checkpoints.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use tokio::sync::{Notify, watch};

use crate::db::writes::WriteOp;
use crate::db::{Db, DbError};

/// Most generation rows kept for replay; finishes and requeues are always kept.
const MAX_RETAINED_ROWS: usize = 100_000;

/// How long a probe's answer is reused.
pub const PROBE_EVERY: Duration = Duration::from_secs(5);

/// What is wrong with the store, if anything.
#[derive(Debug, Default)]
struct Condition {
    /// The writer gave up a batch: the reason. Cleared by a successful probe write.
    writes_failing: Option<String>,
    /// SQLite reported the file corrupt: the reason. Lasts until a restart.
    corrupt: Option<String>,
    /// The lost writes kept for replay: finishes, requeues and generation rows.
    retained: Vec<WriteOp>,
    /// The latest probe: when, and its answer.
    last_probe: Option<(Instant, Result<(), String>)>,
}

/// The store's health, shared by the writer, the scheduler and the API.
#[derive(Debug)]
pub struct StorageHealth {
    /// The store.
    db: Db,
    /// Its condition.
    condition: Mutex<Condition>,
    /// Woken when the store recovers.
    wake: Arc<Notify>,
}

impl StorageHealth {
    /// A healthy store.
    pub fn new(db: Db, wake: Arc<Notify>) -> StorageHealth {
        StorageHealth { db, condition: Mutex::new(Condition::default()), wake }
    }

    fn condition(&self) -> std::sync::MutexGuard<'_, Condition> {
        self.condition.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// The writer gave up `batch`: keeps its final writes, generation rows and
    /// thinnings for replay. Checkpoints are not kept: a newer one supersedes them, and
    /// replaying an old one could overwrite a newer one.
    pub fn writes_lost(&self, error: &DbError, batch: &[WriteOp]) {
        if error.is_corrupt() {
            self.corrupt(error);
        }
        let mut c = self.condition();
        c.writes_failing = Some(format!("the database does not take writes: {error}"));
        let mut rows = c.retained.iter().filter(|op| matches!(op, WriteOp::Generation { .. })).count();
        for op in batch {
            match op {
                WriteOp::Checkpoint { .. } => {}
                WriteOp::Generation { .. } if rows >= MAX_RETAINED_ROWS => {}
                WriteOp::Generation { .. } => {
                    rows += 1;
                    c.retained.push(op.clone());
                }
                WriteOp::ThinRanked { .. } | WriteOp::Finish { .. } | WriteOp::Requeue { .. } => {
                    c.retained.push(op.clone());
                }
            }
        }
        c.last_probe = None;
    }

    /// SQLite reported the file corrupt.
    pub fn corrupt(&self, error: &dyn std::fmt::Display) {
        let mut c = self.condition();
        if c.corrupt.is_none() {
            tracing::error!(error = %error, "the database file is corrupt; /readyz reports it until a restart");
            c.corrupt = Some(format!("the database file is corrupt: {error}"));
        }
    }

    /// Why the store is degraded, as last seen, without probing.
    pub fn problem(&self) -> Option<String> {
        let c = self.condition();
        c.corrupt.clone().or_else(|| c.writes_failing.clone()).or_else(|| match &c.last_probe {
            Some((_, Err(e))) => Some(e.clone()),
            _ => None,
        })
    }

    /// Probes the store at most every [`PROBE_EVERY`]: the file at the
    /// database's path is still the one opened, and a one-row write commits.
    /// A successful write clears a write failure and requeues the orphans.
    pub async fn probe(&self) -> Result<(), String> {
        let cached = self.condition().last_probe.clone();
        if let Some((at, answer)) = cached
            && at.elapsed() < PROBE_EVERY
        {
            return answer.and_then(|()| self.problem().map_or(Ok(()), Err));
        }
        let answer = self.probe_now().await;
        self.condition().last_probe = Some((Instant::now(), answer.clone()));
        answer?;
        self.problem().map_or(Ok(()), Err)
    }

    async fn probe_now(&self) -> Result<(), String> {
        if !self.db.is_same_file() {
            let e = format!(
                "the database file {} was deleted or replaced while the service ran; nothing written now is kept: \
                 restore the file and restart",
                self.db.location()
            );
            tracing::error!("{e}");
            return Err(e);
        }
        if let Err(e) = self.db.probe_write().await {
            if e.is_corrupt() {
                self.corrupt(&e);
            }
            return Err(format!("the database does not take writes: {e}"));
        }
        let retained = std::mem::take(&mut self.condition().retained);
        if !retained.is_empty() {
            if let Err(e) = self.db.apply(&retained).await {
                self.condition().retained.splice(0..0, retained);
                return Err(format!("the database does not take the writes it lost: {e}"));
            }
            tracing::info!(writes = retained.len(), "the writes lost while the database failed are stored now");
        }
        if self.condition().writes_failing.take().is_some() {
            tracing::info!("the database takes writes again");
            self.wake.notify_one();
        }
        Ok(())
    }
}

/// Probes every [`PROBE_EVERY`] until shutdown, so a degraded store recovers
/// (and a deleted file is noticed) even when nobody asks `/readyz`.
pub async fn watch(health: Arc<StorageHealth>, mut shutdown: watch::Receiver<bool>) {
    loop {
        tokio::select! {
            _ = tokio::time::sleep(PROBE_EVERY) => { let _ = health.probe().await; }
            _ = shutdown.changed() => return,
        }
    }
}
