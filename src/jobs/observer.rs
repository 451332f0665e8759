//! The optimizer observer of a job: turns each generation into a write for
//! the writer task, thins out ranked values and takes checkpoints. It runs
//! on the worker thread and never touches the database itself.

use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use super::stats::Stats;
use super::writer::WriteSender;
use crate::db::generations::GenerationRow;
use crate::db::writes::WriteOp;
use crate::domain::checkpoint::CheckpointRef;
use crate::domain::optimizer::engine::Observer;
use crate::domain::optimizer::solver::{Elitism, GenerationRecord, SolverState};
use crate::domain::robust::solver::{Nsga2, RobustRecord, RobustState};

/// Most generations of one run that keep their ranked values (and, for
/// robust jobs, their front).
pub const MAX_RANKED_GENERATIONS: u64 = 1000;
/// A checkpoint is taken at least this often.
pub const CHECKPOINT_EVERY: Duration = Duration::from_secs(2);
/// A checkpoint is taken at least every this many generations.
pub const CHECKPOINT_GENERATIONS: u64 = 250;

/// Keep ranked values of generation `g` only when `g % stride == 0`: every
/// generation of runs up to [`MAX_RANKED_GENERATIONS`] generations, and at
/// most that many evenly spaced ones of the generations `0..=limit` of longer runs.
pub fn ranked_stride(limit: u64) -> u64 {
    if limit <= MAX_RANKED_GENERATIONS { 1 } else { limit.saturating_add(1).div_ceil(MAX_RANKED_GENERATIONS) }
}

/// Observes one job's run.
pub struct JobObserver {
    /// The job.
    job_id: String,
    /// Where writes go.
    writes: WriteSender,
    /// Pool counters.
    stats: Arc<Stats>,
    /// See [`ranked_stride`].
    stride: u64,
    /// When and at which generation the last checkpoint was taken.
    last_checkpoint: (Instant, u64),
    /// Evaluations already counted in [`Stats::evaluations`].
    counted: u64,
}

impl JobObserver {
    /// An observer for a job whose run of at most `generations` generations
    /// starts (or resumes) at `generation` with `evaluations` done.
    pub fn new(
        job_id: &str,
        writes: WriteSender,
        stats: Arc<Stats>,
        generations: u64,
        generation: u64,
        evaluations: u64,
    ) -> JobObserver {
        JobObserver {
            job_id: job_id.to_string(),
            writes,
            stats,
            stride: ranked_stride(generations),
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
    fn keeps(&self, g: u64) -> bool {
        g.is_multiple_of(self.stride)
    }

    /// Counts evaluations, stores the row and checkpoints when due.
    fn record(&mut self, row: GenerationRow, state: CheckpointRef<'_>) {
        self.stats.evaluations.fetch_add(row.evaluations.saturating_sub(self.counted), Ordering::Relaxed);
        self.counted = row.evaluations;
        let g = row.generation;
        self.writes.send(WriteOp::Generation { job_id: self.job_id.clone(), row });
        let (at, generation) = self.last_checkpoint;
        if at.elapsed() >= CHECKPOINT_EVERY || g >= generation + CHECKPOINT_GENERATIONS {
            self.checkpoint(state, g);
        }
    }
}

impl Observer<Elitism> for JobObserver {
    fn on_generation(&mut self, r: &GenerationRecord, state: &SolverState) {
        let ranked = self.keeps(r.generation).then(|| r.ranked.iter().map(|&v| v as f32).collect());
        let row = GenerationRow {
            generation: r.generation,
            elapsed_s: r.elapsed_s,
            evaluations: r.evaluations,
            best_objective: r.best_objective,
            best_makespan: r.best_makespan,
            best_deadlocks: r.best_deadlocks,
            mean_objective: r.mean_objective,
            worst_objective: r.worst_objective,
            ranked,
            front: None,
            front_size: None,
            hypervolume: None,
        };
        self.record(row, CheckpointRef::Makespan(state));
    }
}

impl Observer<Nsga2> for JobObserver {
    fn on_generation(&mut self, r: &RobustRecord, state: &RobustState) {
        let keep = self.keeps(r.generation);
        // The row's "best" is the archive's best schedule.
        let (best_makespan, best_deadlocks) = state.best().map_or((f64::INFINITY, 0), |m| (m.makespan, m.deadlocks));
        let row = GenerationRow {
            generation: r.generation,
            elapsed_s: r.elapsed_s,
            evaluations: r.evaluations,
            best_objective: r.best_objective,
            best_makespan,
            best_deadlocks,
            mean_objective: r.mean_objective,
            worst_objective: r.worst_objective,
            ranked: keep.then(|| state.population.iter().map(|m| m.objective as f32).collect()),
            front: keep.then(|| r.front.clone()),
            front_size: Some(u32::try_from(r.front.len()).unwrap_or(u32::MAX)),
            hypervolume: Some(r.hypervolume),
        };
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

    #[test]
    fn at_most_1000_generations_keep_ranked_values() {
        for limit in [1u64, 10, 999, 1000, 1001, 4321, 10_000_000] {
            let stride = ranked_stride(limit);
            let kept = (0..=limit).filter(|g| g.is_multiple_of(stride)).count() as u64;
            if limit <= MAX_RANKED_GENERATIONS {
                assert_eq!(kept, limit + 1, "limit {limit}: all kept");
            } else {
                assert!((MAX_RANKED_GENERATIONS / 2..=MAX_RANKED_GENERATIONS).contains(&kept), "limit {limit}: {kept}");
            }
        }
    }
}
