//! The worker threads: plain OS threads that take claimed jobs from a
//! channel and run the CPU-bound optimizer, never on the async runtime.

use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Receiver;
use std::sync::{Arc, Mutex, PoisonError};
use std::thread::JoinHandle;

use serde_json::Value;

use super::control::{Controls, JobControl};
use super::observer::JobObserver;
use super::stats::Stats;
use super::writer::WriteSender;
use crate::db::jobs::{ClaimedJob, JobStatus};
use crate::db::writes::WriteOp;
use crate::domain::checkpoint::{Checkpoint, CheckpointRef};
use crate::domain::layout::{Layout, LayoutLimits};
use crate::domain::optimizer::params::{Objective, Parameters};
use crate::domain::optimizer::report::result_details;
use crate::domain::optimizer::solver::{Solver, SolverError, StopReason};
use crate::domain::plan::Plan;
use crate::domain::robust::report::{front_point, robust_summary};
use crate::domain::robust::solver::RobustSolver;

/// A claimed job handed to a worker, with the worker slots it holds.
pub struct Assignment {
    /// The job.
    pub job: ClaimedJob,
    /// Its latest checkpoint, if it ran before.
    pub checkpoint: Option<String>,
    /// Its stop flags.
    pub control: Arc<JobControl>,
    /// Released when the job ends, freeing its slots.
    pub permit: tokio::sync::OwnedSemaphorePermit,
}

/// What every worker shares.
#[derive(Clone)]
pub struct WorkerContext {
    /// Where writes go.
    pub writes: WriteSender,
    /// Pool counters.
    pub stats: Arc<Stats>,
    /// Every job's stop flags.
    pub controls: Arc<Controls>,
    /// Woken when slots free up.
    pub slots_freed: Arc<tokio::sync::Notify>,
    /// The limits stored layouts are read within.
    pub layout_limits: LayoutLimits,
}

/// Decrements the live-worker count when a worker thread ends, even by a panic.
struct AliveGuard(Arc<Stats>);

impl Drop for AliveGuard {
    fn drop(&mut self) {
        self.0.workers_alive.fetch_sub(1, Ordering::SeqCst);
    }
}

/// Starts `n` worker threads taking assignments from `jobs`.
pub fn spawn_workers(
    n: usize,
    jobs: Receiver<Assignment>,
    ctx: &WorkerContext,
) -> std::io::Result<Vec<JoinHandle<()>>> {
    let jobs = Arc::new(Mutex::new(jobs));
    (0..n)
        .map(|i| {
            let jobs = jobs.clone();
            let ctx = ctx.clone();
            ctx.stats.workers_alive.fetch_add(1, Ordering::SeqCst);
            let guard = AliveGuard(ctx.stats.clone());
            std::thread::Builder::new().name(format!("weldpath-worker-{i}")).spawn(move || {
                let _guard = guard;
                loop {
                    let next = jobs.lock().unwrap_or_else(PoisonError::into_inner).recv();
                    match next {
                        Ok(assignment) => run_assignment(assignment, &ctx),
                        Err(_) => break,
                    }
                }
            })
        })
        .collect()
}

/// Runs one job to its end and reports it; never panics.
fn run_assignment(a: Assignment, ctx: &WorkerContext) {
    let id = a.job.id.clone();
    let threads = a.permit.num_permits();
    ctx.stats.busy_slots.fetch_add(threads, Ordering::SeqCst);
    tracing::info!(job = %id, resumed = a.checkpoint.is_some(), "job started");
    let outcome = std::panic::catch_unwind(AssertUnwindSafe(|| run_job(&a, ctx)))
        .unwrap_or_else(|_| Err("internal error: the optimizer panicked".to_string()));
    let op = match outcome {
        Ok(op) => op,
        Err(error) => {
            tracing::error!(job = %id, error = %error, "job failed");
            WriteOp::Finish {
                job_id: id.clone(),
                status: JobStatus::Failed,
                result: None,
                schedules: Vec::new(),
                error: Some(error),
            }
        }
    };
    if let WriteOp::Finish { status, .. } = &op {
        tracing::info!(job = %id, status = status.as_str(), "job ended");
    } else {
        tracing::info!(job = %id, "job stopped before its end (shutdown or lost lease); it resumes from its checkpoint");
    }
    ctx.writes.send(op);
    ctx.controls.remove(&id);
    ctx.stats.busy_slots.fetch_sub(threads, Ordering::SeqCst);
    drop(a.permit);
    ctx.slots_freed.notify_one();
}

/// Runs the optimizer for a job; returns the final write (finish or requeue).
/// The job's `objective` says which solver runs, and so which state its
/// checkpoint holds.
fn run_job(a: &Assignment, ctx: &WorkerContext) -> Result<WriteOp, String> {
    let layout = Layout::from_value_within(&a.job.layout.0, &ctx.layout_limits)
        .map_err(|p| format!("stored layout is invalid: {p}"))?;
    let warm = || -> Result<Option<Plan>, String> {
        match &a.job.warm_start_plan {
            Some(doc) => Plan::from_value(&layout, &doc.0)
                .map(Some)
                .map_err(|p| format!("stored warm-start plan is invalid: {p}")),
            None => Ok(None),
        }
    };
    match a.job.parameters.0.objective {
        Objective::Makespan => drive::<Solver<'_>>(a, ctx, &layout, warm),
        Objective::Robust => drive::<RobustSolver<'_>>(a, ctx, &layout, warm),
    }
}

/// The final figures of a run: the best plan, the stored result document,
/// and (robust runs) every front schedule.
type Outcome = (Value, Value, Vec<Value>);

/// What a worker needs of a solver: start it or resume it from its
/// checkpointed state, run it, and turn its end into what is stored.
trait JobSolver<'l>: Sized {
    /// Starts a fresh run.
    fn start(layout: &'l Layout, params: Parameters, warm: Option<Plan>) -> Result<Self, SolverError>;
    /// Resumes from a checkpoint, if it holds this solver's state.
    fn resume(layout: &'l Layout, checkpoint: Checkpoint) -> Option<Result<Self, SolverError>>;
    /// The current state as a checkpoint.
    fn current(&self) -> CheckpointRef<'_>;
    /// (generation limit, generations done, evaluations so far).
    fn counters(&self) -> (u64, u64, u64);
    /// Runs until a limit, the stop flag or a cancellation.
    fn run_observed(&mut self, observer: &mut JobObserver, stop: &AtomicBool) -> Result<StopReason, SolverError>;
    /// The work after the search, if any (the robust final phase).
    fn finish(
        &mut self,
        _reason: StopReason,
        _observer: &mut JobObserver,
        _stop: &AtomicBool,
    ) -> Result<(), SolverError> {
        Ok(())
    }
    /// The stored outcome after stopping for `reason`.
    fn outcome(&self, layout: &Layout, reason: StopReason) -> Result<Outcome, SolverError>;
}

impl<'l> JobSolver<'l> for Solver<'l> {
    fn start(layout: &'l Layout, params: Parameters, warm: Option<Plan>) -> Result<Self, SolverError> {
        Solver::new(layout, params, warm)
    }
    fn resume(layout: &'l Layout, checkpoint: Checkpoint) -> Option<Result<Self, SolverError>> {
        match checkpoint {
            Checkpoint::Makespan(state) => Some(Solver::resume(layout, state)),
            Checkpoint::Robust(_) => None,
        }
    }
    fn current(&self) -> CheckpointRef<'_> {
        CheckpointRef::Makespan(self.state())
    }
    fn counters(&self) -> (u64, u64, u64) {
        let s = self.state();
        (s.parameters.generations, s.generation, s.evaluations)
    }
    fn run_observed(&mut self, observer: &mut JobObserver, stop: &AtomicBool) -> Result<StopReason, SolverError> {
        self.run(observer, stop)
    }
    fn outcome(&self, layout: &Layout, reason: StopReason) -> Result<Outcome, SolverError> {
        let result = self.result(reason)?;
        Ok((result.plan.to_value(layout), result_details(layout, &result)?, Vec::new()))
    }
}

impl<'l> JobSolver<'l> for RobustSolver<'l> {
    fn start(layout: &'l Layout, params: Parameters, warm: Option<Plan>) -> Result<Self, SolverError> {
        RobustSolver::new(layout, params, warm)
    }
    fn resume(layout: &'l Layout, checkpoint: Checkpoint) -> Option<Result<Self, SolverError>> {
        match checkpoint {
            Checkpoint::Robust(state) => Some(RobustSolver::resume(layout, state)),
            Checkpoint::Makespan(_) => None,
        }
    }
    fn current(&self) -> CheckpointRef<'_> {
        CheckpointRef::Robust(self.state())
    }
    fn counters(&self) -> (u64, u64, u64) {
        let s = self.state();
        (s.parameters.generations, s.generation, s.evaluations)
    }
    fn run_observed(&mut self, observer: &mut JobObserver, stop: &AtomicBool) -> Result<StopReason, SolverError> {
        self.run(observer, stop)
    }
    fn finish(&mut self, reason: StopReason, observer: &mut JobObserver, stop: &AtomicBool) -> Result<(), SolverError> {
        RobustSolver::finish(self, reason, observer, stop)
    }
    /// The robust summary is the result; every front point is stored as a schedule.
    fn outcome(&self, layout: &Layout, reason: StopReason) -> Result<Outcome, SolverError> {
        let result = self.result(reason)?;
        let summary = robust_summary(layout, &result)?;
        let plan = summary["plan"].clone();
        let schedules = result.front.iter().map(|p| front_point(layout, p, true)).collect::<Result<_, _>>()?;
        Ok((plan, summary, schedules))
    }
}

/// The solver of a job: resumed from its checkpoint when that holds a state
/// of the right kind that fits the layout, started afresh otherwise. A
/// checkpoint that cannot be used is logged, counted and ignored: it never
/// fails the job.
fn open_solver<'l, S: JobSolver<'l>>(
    a: &Assignment,
    ctx: &WorkerContext,
    layout: &'l Layout,
    warm: impl FnOnce() -> Result<Option<Plan>, String>,
) -> Result<S, String> {
    if let Some(text) = &a.checkpoint {
        let why = match Checkpoint::from_json(text) {
            Err(e) => format!("it does not parse ({e})"),
            Ok(checkpoint) => match S::resume(layout, checkpoint) {
                Some(Ok(solver)) => return Ok(solver),
                Some(Err(e)) => e.to_string(),
                None => "it holds another kind of solver state".to_string(),
            },
        };
        tracing::warn!(job = %a.job.id, reason = %why, "ignoring the job's checkpoint; the job starts over");
        ctx.stats.checkpoints_discarded.fetch_add(1, Ordering::Relaxed);
    }
    S::start(layout, a.job.parameters.0.clone(), warm()?).map_err(|e| e.to_string())
}

/// Runs a job's solver from its checkpoint or from scratch; returns the
/// final write: the finished job, or a requeue when the pool stops for
/// shutdown. A cancel or a shutdown takes effect within a generation, or
/// within a few scenarios of the robust final phase.
fn drive<'l, S: JobSolver<'l>>(
    a: &Assignment,
    ctx: &WorkerContext,
    layout: &'l Layout,
    warm: impl FnOnce() -> Result<Option<Plan>, String>,
) -> Result<WriteOp, String> {
    let job_id = a.job.id.clone();
    let mut solver: S = open_solver(a, ctx, layout, warm)?;
    let (limit, generation, evaluations) = solver.counters();
    let mut observer = JobObserver::new(&job_id, ctx.writes.clone(), ctx.stats.clone(), limit, generation, evaluations);
    let mut reason = solver.run_observed(&mut observer, &a.control.stop).map_err(|e| e.to_string())?;
    if reason != StopReason::Cancelled {
        match solver.finish(reason, &mut observer, &a.control.stop) {
            Ok(()) => {}
            Err(SolverError::Interrupted) => reason = StopReason::Cancelled,
            Err(e) => return Err(e.to_string()),
        }
    }
    if reason == StopReason::Cancelled && !a.control.is_cancelled() {
        let (_, generation, _) = solver.counters();
        observer.checkpoint(solver.current(), generation);
        return Ok(WriteOp::Requeue { job_id });
    }
    let (plan, result, schedules) = solver.outcome(layout, reason).map_err(|e| e.to_string())?;
    let status = if reason == StopReason::Cancelled { JobStatus::Cancelled } else { JobStatus::Succeeded };
    Ok(WriteOp::Finish { job_id, status, result: Some((plan, result)), schedules, error: None })
}
