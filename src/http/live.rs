//! Live job progress fanned out to every event stream of a job.
//!
//! The first stream of a job starts one reader task, which reads the job's
//! status and newest generation from the database every 250 ms and publishes
//! them, already encoded as server-sent events, on a `watch` channel. Later
//! streams of the same job share that reader. A `watch` channel holds only the
//! newest value, so a slow client never blocks the others and never falls
//! behind: it skips to the newest generation, as the event stream documents.
//! The reader ends once it has published the finished job, when its last
//! stream has gone, or when the service stops.

use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use axum::response::sse::Event;
use tokio::sync::watch;

use super::dto::Job;
use crate::db::Db;
use crate::db::generations::Generation;

/// Least time between two reads of a job, so at most 4 progress events per second.
pub const EVENT_INTERVAL: Duration = Duration::from_millis(250);

/// What a job's reader has published last.
#[derive(Debug, Clone, Default)]
pub struct Snapshot {
    /// The newest generation read and its `progress` event.
    pub latest: Option<(u64, Event)>,
    /// The final `status` event, once the job has finished.
    pub finished: Option<Event>,
}

/// A `progress` event: the generation without its ranked values.
pub fn progress_event(row: Generation) -> Event {
    let p = row.without_ranked();
    let id = p.generation.to_string();
    Event::default().event("progress").id(id).json_data(p).unwrap_or_else(|_| Event::default().comment("skipped"))
}

/// The readers of the jobs that have live event streams.
#[derive(Debug, Default)]
pub struct LiveProgress {
    /// One channel per job with a running reader.
    feeds: Mutex<HashMap<String, watch::Sender<Snapshot>>>,
    /// Readers running now.
    readers: AtomicU64,
    /// Readers started since start-up.
    readers_started: AtomicU64,
    /// Database queries the readers made since start-up.
    reads: AtomicU64,
}

impl LiveProgress {
    /// Follows job `id`: joins its reader, or starts one.
    pub fn subscribe(
        self: &Arc<Self>,
        db: &Db,
        shutdown: watch::Receiver<bool>,
        id: &str,
    ) -> watch::Receiver<Snapshot> {
        let mut feeds = self.feeds.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(feed) = feeds.get(id) {
            return feed.subscribe();
        }
        let (feed, rx) = watch::channel(Snapshot::default());
        feeds.insert(id.to_string(), feed.clone());
        self.readers.fetch_add(1, Ordering::Relaxed);
        self.readers_started.fetch_add(1, Ordering::Relaxed);
        tokio::spawn(Arc::clone(self).read(db.clone(), shutdown, id.to_string(), feed));
        rx
    }

    /// Readers running now (`weldpath_event_readers`).
    pub fn readers(&self) -> u64 {
        self.readers.load(Ordering::Relaxed)
    }

    /// Readers started since start-up (`weldpath_event_readers_started_total`).
    pub fn readers_started(&self) -> u64 {
        self.readers_started.load(Ordering::Relaxed)
    }

    /// Database queries of the readers since start-up (`weldpath_event_reads_total`).
    pub fn reads(&self) -> u64 {
        self.reads.load(Ordering::Relaxed)
    }

    /// The reader of job `id`.
    async fn read(
        self: Arc<Self>,
        db: Db,
        mut shutdown: watch::Receiver<bool>,
        id: String,
        feed: watch::Sender<Snapshot>,
    ) {
        let mut sent = None;
        loop {
            // The status is read before the latest generation: once a job has
            // finished, every generation row is already stored.
            self.reads.fetch_add(2, Ordering::Relaxed);
            let Ok(Some(record)) = db.job(&id).await else { break };
            let latest =
                db.latest_generation(&id).await.ok().flatten().filter(|l| sent.is_none_or(|s| l.generation > s));
            let finished = record.status.is_finished();
            let status = finished.then(|| {
                Event::default().event("status").json_data(Job::from(record)).unwrap_or_else(|_| Event::default())
            });
            if finished {
                // New streams from now on start a reader of their own, which
                // finds the job finished at once.
                self.leave(&id, &feed, true);
            }
            if latest.is_some() || finished {
                feed.send_modify(|snapshot| {
                    if let Some(row) = latest {
                        sent = Some(row.generation);
                        snapshot.latest = Some((row.generation, progress_event(row)));
                    }
                    snapshot.finished = status;
                });
            }
            if finished {
                break;
            }
            tokio::select! {
                _ = tokio::time::sleep(EVENT_INTERVAL) => {}
                _ = feed.closed() => if self.leave(&id, &feed, false) { break },
                _ = shutdown.changed() => break,
            }
        }
        self.leave(&id, &feed, true);
        self.readers.fetch_sub(1, Ordering::Relaxed);
    }

    /// Removes job `id`'s channel when `always` or when no stream is left on
    /// it; says whether it did.
    fn leave(&self, id: &str, feed: &watch::Sender<Snapshot>, always: bool) -> bool {
        let mut feeds = self.feeds.lock().unwrap_or_else(PoisonError::into_inner);
        if !always && feed.receiver_count() > 0 {
            return false;
        }
        if feeds.get(id).is_some_and(|f| f.same_channel(feed)) {
            feeds.remove(id);
        }
        true
    }
}
