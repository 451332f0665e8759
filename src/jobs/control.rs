//! Stop flags of the jobs that workers hold, so the API can cancel a running
//! job and a shutdown can stop them all.

use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, PoisonError};

/// The flags of one claimed job.
#[derive(Debug, Default)]
pub struct JobControl {
    /// Set to stop the optimizer at the next generation; checked by the solver.
    pub stop: AtomicBool,
    /// Set when the stop is a user's cancel rather than a shutdown.
    pub cancelled: AtomicBool,
}

impl JobControl {
    /// Asks the job to stop and finish as cancelled.
    pub fn cancel(&self) {
        self.cancelled.store(true, Ordering::SeqCst);
        self.stop.store(true, Ordering::SeqCst);
    }

    /// Whether a user cancelled the job.
    pub fn is_cancelled(&self) -> bool {
        self.cancelled.load(Ordering::SeqCst)
    }
}

/// Every claimed job's flags, by job id.
#[derive(Debug, Default)]
pub struct Controls {
    /// The flags; entries are created on claim (or on an early cancel) and removed when the job ends.
    map: Mutex<HashMap<String, Arc<JobControl>>>,
    /// Set once a shutdown began: every new entry starts stopped.
    shutting_down: AtomicBool,
}

impl Controls {
    /// The flags of a job, created if missing.
    pub fn get(&self, id: &str) -> Arc<JobControl> {
        let mut map = self.map.lock().unwrap_or_else(PoisonError::into_inner);
        let control = map.entry(id.to_string()).or_default().clone();
        if self.shutting_down.load(Ordering::SeqCst) {
            control.stop.store(true, Ordering::SeqCst);
        }
        control
    }

    /// Acts on a job's flags if this node holds the job; never creates them.
    pub fn if_present(&self, id: &str, act: impl FnOnce(&JobControl)) {
        if let Some(control) = self.map.lock().unwrap_or_else(PoisonError::into_inner).get(id) {
            act(control);
        }
    }

    /// Forgets a job that ended.
    pub fn remove(&self, id: &str) {
        self.map.lock().unwrap_or_else(PoisonError::into_inner).remove(id);
    }

    /// Stops every job at its next generation, for a shutdown.
    pub fn stop_all(&self) {
        self.shutting_down.store(true, Ordering::SeqCst);
        for control in self.map.lock().unwrap_or_else(PoisonError::into_inner).values() {
            control.stop.store(true, Ordering::SeqCst);
        }
    }
}
