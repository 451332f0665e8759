//! The writer task: receives the workers' writes over a channel and applies
//! them to the database in batches, in order.

use std::sync::Arc;

use tokio::sync::mpsc;

use super::storage::StorageHealth;
use crate::db::Db;
use crate::db::writes::WriteOp;

/// Writes buffered before the workers wait for the writer.
const CHANNEL: usize = 16_384;
/// Most writes in one transaction.
const BATCH: usize = 2_048;
/// Attempts at a batch before it is given up.
const ATTEMPTS: u32 = 5;

/// The workers' end of the channel.
#[derive(Debug, Clone)]
pub struct WriteSender(mpsc::Sender<WriteOp>);

impl WriteSender {
    /// Queues a write; blocks the (worker) thread while the channel is full.
    /// Must not be called from the async runtime.
    pub fn send(&self, op: WriteOp) {
        if self.0.blocking_send(op).is_err() {
            tracing::error!("the writer task has stopped; a write was lost");
        }
    }
}

/// Starts the writer task; it ends once every sender is dropped and the
/// channel is drained. A batch given up after [`ATTEMPTS`] marks the store
/// degraded, with the jobs whose final writes it held.
pub fn spawn(db: Db, health: Arc<StorageHealth>) -> (WriteSender, tokio::task::JoinHandle<()>) {
    let (tx, mut rx) = mpsc::channel::<WriteOp>(CHANNEL);
    let task = tokio::spawn(async move {
        let mut batch = Vec::with_capacity(BATCH);
        while rx.recv_many(&mut batch, BATCH).await > 0 {
            let mut attempt = 1;
            while let Err(e) = db.apply(&batch).await {
                if attempt >= ATTEMPTS {
                    tracing::error!(error = %e, writes = batch.len(), "giving up a batch of writes");
                    health.writes_lost(&e, &batch);
                    break;
                }
                tracing::warn!(error = %e, attempt, "a batch of writes failed; retrying");
                tokio::time::sleep(std::time::Duration::from_millis(100 << attempt)).await;
                attempt += 1;
            }
            batch.clear();
        }
    });
    (WriteSender(tx), task)
}
