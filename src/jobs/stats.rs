//! Counters the workers update and `/metrics` and `/readyz` read.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Live figures of the worker pool.
#[derive(Debug, Default)]
pub struct Stats {
    /// Simulator evaluations done by every job since start-up.
    pub evaluations: AtomicU64,
    /// Worker threads currently alive.
    pub workers_alive: AtomicUsize,
    /// Worker slots in use by running jobs.
    pub busy_slots: AtomicUsize,
    /// Checkpoints that could not be used (unreadable, another kind, or not
    /// fitting the layout), whose jobs started over.
    pub checkpoints_discarded: AtomicU64,
    /// Bottleneck searches of finished or paused jobs that took their start
    /// plan's recorded run from the job's shelf instead of simulating it.
    pub recording_hits: AtomicU64,
    /// Evaluations per second over the last sampling window, as f64 bits.
    rate_bits: AtomicU64,
}

/// How often the evaluation rate is sampled.
pub const SAMPLE_EVERY: Duration = Duration::from_secs(2);

impl Stats {
    /// Evaluations per second over the last sampling window.
    pub fn evaluations_per_second(&self) -> f64 {
        f64::from_bits(self.rate_bits.load(Ordering::Relaxed))
    }

    /// Records a new sample: `total` evaluations at `now`, the previous sample being `(at, total)`.
    pub fn sample(&self, previous: (Instant, u64), now: Instant) -> (Instant, u64) {
        let total = self.evaluations.load(Ordering::Relaxed);
        let dt = now.duration_since(previous.0).as_secs_f64();
        if dt > 0.0 {
            let rate = total.saturating_sub(previous.1) as f64 / dt;
            self.rate_bits.store(rate.to_bits(), Ordering::Relaxed);
        }
        (now, total)
    }
}
