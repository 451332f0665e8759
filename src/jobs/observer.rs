//! The optimizer observer of a job: turns each generation into a write for
//! the writer task, thins out ranked values and takes checkpoints. It runs
//! on the worker thread and never touches the database itself.

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use super::stats::Stats;
use super::writer::WriteSender;
use crate::db::generations::Generation;
use crate::db::writes::WriteOp;
use crate::domain::checkpoint::CheckpointRef;
use crate::domain::optimizer::engine::Observer;
use crate::domain::optimizer::solver::{Elitism, GenerationRecord, SolverState};
use crate::domain::robust::solver::{Nsga2, RobustRecord, RobustState};

/// Most generation rows of one job that hold ranked values (and, for robust
/// jobs, a front) at any time.
pub const MAX_RANKED_ROWS: u64 = 2000;
/// A checkpoint is taken at least this often.
pub const CHECKPOINT_EVERY: Duration = Duration::from_secs(2);
/// A checkpoint is taken at least every this many generations.
pub const CHECKPOINT_GENERATIONS: u64 = 250;

/// The stride of the ranked values once generation `g` is stored: the rows
/// `0..=g` that are multiples of it hold ranked values, and the others do
/// not. It is 1 until [`MAX_RANKED_ROWS`] rows hold them, and doubles each
/// time they would be exceeded, so it depends on the generation alone (not
/// on the run's limit or on where it resumed) and at most
/// [`MAX_RANKED_ROWS`] rows hold ranked values.
pub fn ranked_stride(g: u64) -> u64 {
    let mut stride = 1u64;
    while g / stride >= MAX_RANKED_ROWS {
        stride *= 2;
    }
    stride
}

/// The stride to thin the stored rows to when generation `g` is stored:
/// `Some` at the generations where [`ranked_stride`] doubles.
pub fn thins_at(g: u64) -> Option<u64> {
    let stride = ranked_stride(g);
    (g > 0 && stride > ranked_stride(g - 1)).then_some(stride)
}

/// Observes one job's run.
pub struct JobObserver {
    /// The job.
    job_id: String,
    /// Where writes go.
    writes: WriteSender,
    /// Pool counters.
    stats: Arc<Stats>,
    /// When and at which generation the last checkpoint was taken.
    last_checkpoint: (Instant, u64),
    /// Evaluations already counted in [`Stats::evaluations`].
    counted: u64,
}

impl JobObserver {
    /// An observer for a job whose run starts (or resumes) at `generation`
    /// with `evaluations` done.
    pub fn new(job_id: &str, writes: WriteSender, stats: Arc<Stats>, generation: u64, evaluations: u64) -> JobObserver {
        JobObserver {
            job_id: job_id.to_string(),
            writes,
            stats,
            last_checkpoint: (Instant::now(), generation),
            counted: evaluations,
        }
    }

    /// Sends a checkpoint of a solver state taken after `generation`.
    pub fn checkpoint(&mut self, state: CheckpointRef<'_>, generation: u64) {
        match state.to_json() {
            Ok(text) => {
                self.writes.send(WriteOp::Checkpoint { job_id: self.job_id.clone(), generation, state: text });
                self.last_checkpoint = (Instant::now(), generation);
            }
            Err(e) => tracing::error!(job = %self.job_id, error = %e, "cannot serialise a checkpoint"),
        }
    }

    /// Whether generation `g` keeps its ranked values (and front).
    fn keeps(g: u64) -> bool {
        g.is_multiple_of(ranked_stride(g))
    }

    /// Counts evaluations, stores the row and checkpoints when due.
    fn record(&mut self, row: Generation, state: CheckpointRef<'_>) {
        self.stats.evaluations.fetch_add(row.evaluations.saturating_sub(self.counted), Ordering::Relaxed);
        self.counted = row.evaluations;
        let g = row.generation;
        self.writes.send(WriteOp::Generation { job_id: self.job_id.clone(), row });
        if let Some(stride) = thins_at(g) {
            self.writes.send(WriteOp::ThinRanked { job_id: self.job_id.clone(), stride });
        }
        let (at, generation) = self.last_checkpoint;
        if at.elapsed() >= CHECKPOINT_EVERY || g >= generation + CHECKPOINT_GENERATIONS {
            self.checkpoint(state, g);
        }
    }
}

impl Observer<Elitism> for JobObserver {
    fn on_generation(&mut self, r: &GenerationRecord, state: &SolverState) {
        let row = Generation::of_makespan_run(r, Self::keeps(r.generation));
        self.record(row, CheckpointRef::Makespan(state));
    }
}

impl Observer<Nsga2> for JobObserver {
    fn on_generation(&mut self, r: &RobustRecord, state: &RobustState) {
        let row = Generation::of_robust_run(r, state, Self::keeps(r.generation));
        self.record(row, CheckpointRef::Robust(state));
    }

    /// Every batch of final points is checkpointed: a shutdown in the final
    /// phase resumes it where it was.
    fn on_final_point(&mut self, state: &RobustState) {
        self.checkpoint(CheckpointRef::Robust(state), state.generation);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    /// The rows a job's store holds (generation → has ranked values) after
    /// the observer's writes for `generations`, applied as `Db::apply` does.
    fn store(rows: &mut BTreeMap<u64, bool>, generations: std::ops::RangeInclusive<u64>) {
        for g in generations {
            rows.insert(g, JobObserver::keeps(g));
            if let Some(stride) = thins_at(g) {
                rows.iter_mut().filter(|(k, _)| !k.is_multiple_of(stride)).for_each(|(_, v)| *v = false);
            }
        }
    }

    fn ranked(rows: &BTreeMap<u64, bool>) -> Vec<u64> {
        rows.iter().filter(|(_, v)| **v).map(|(k, _)| *k).collect()
    }

    #[test]
    fn the_stride_doubles_when_the_rows_would_pass_the_bound() {
        assert_eq!(ranked_stride(0), 1);
        assert_eq!(ranked_stride(1999), 1);
        assert_eq!(ranked_stride(2000), 2);
        assert_eq!(ranked_stride(3999), 2);
        assert_eq!(ranked_stride(4000), 4);
        assert_eq!(ranked_stride(u64::MAX), 1 << 54);
        assert_eq!(thins_at(1999), None);
        assert_eq!(thins_at(2000), Some(2));
        assert_eq!(thins_at(2001), None);
        assert_eq!(thins_at(8000), Some(8));
        assert_eq!(thins_at(0), None);
    }

    #[test]
    fn every_run_length_keeps_evenly_spaced_ranked_values_within_the_bound() {
        let mut rows = BTreeMap::new();
        let mut last = 0;
        for end in [0u64, 37, 1999, 2000, 2001, 4321, 8000, 17_000] {
            store(&mut rows, last..=end);
            last = end + 1;
            let kept = ranked(&rows);
            let stride = ranked_stride(end);
            assert_eq!(kept, (0..=end).step_by(stride as usize).collect::<Vec<_>>(), "after generation {end}");
            assert!(kept.len() as u64 <= MAX_RANKED_ROWS, "after generation {end}: {}", kept.len());
            assert!(kept.len() as u64 > MAX_RANKED_ROWS / 2 || end < MAX_RANKED_ROWS, "after generation {end}");
        }
    }

    #[test]
    fn a_resumed_run_stores_the_same_rows_as_an_uninterrupted_one() {
        let mut whole = BTreeMap::new();
        store(&mut whole, 0..=9000);
        // Stopped at `stop`, resumed from a checkpoint taken after `checkpoint`:
        // the generations after it run and are stored again.
        for (checkpoint, stop) in [(1900, 2100), (1999, 2000), (2000, 2000), (3500, 8100), (0, 4000), (8999, 8999)] {
            let mut resumed = BTreeMap::new();
            store(&mut resumed, 0..=stop);
            store(&mut resumed, checkpoint + 1..=9000);
            assert_eq!(ranked(&resumed), ranked(&whole), "checkpoint {checkpoint}, stopped at {stop}");
            assert_eq!(resumed.len(), whole.len());
        }
    }
}
