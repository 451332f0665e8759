//! The worker threads: plain OS threads that take claimed jobs from a
//! channel and run the CPU-bound optimizer, never on the async runtime.

use std::panic::AssertUnwindSafe;
use std::sync::atomic::Ordering;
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
use crate::domain::checkpoint::Checkpoint;
use crate::domain::layout::{Layout, LayoutLimits};
use crate::domain::naive::naive_plan;
use crate::domain::optimizer::engine::{Engine, Observer, Outcome, Policy, SolverError, StopReason};
use crate::domain::optimizer::params::Objective;
use crate::domain::optimizer::solver::Elitism;
use crate::domain::plan::{Plan, PlanDocument};
use crate::domain::robust::solver::Nsga2;
use crate::domain::start_state::{StartState, add_comparison, replan_warm_start};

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
    /// Bytes of recorded runs each job's engine may keep.
    pub recordings: usize,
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
                stop_reason: None,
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
/// checkpoint holds. A job with a start state re-plans its remaining work.
fn run_job(a: &Assignment, ctx: &WorkerContext) -> Result<WriteOp, String> {
    let layout = Layout::from_value_within(&a.job.layout.0, &ctx.layout_limits)
        .map_err(|p| format!("stored layout is invalid: {p}"))?;
    if let Some(doc) = &a.job.start_state {
        return run_replan(a, ctx, &layout, &doc.0);
    }
    let warm = || -> Result<Option<Plan>, String> {
        match &a.job.warm_start_plan {
            Some(doc) => Plan::from_value(&layout, &doc.0)
                .map(Some)
                .map_err(|p| format!("stored warm-start plan is invalid: {p}")),
            None => Ok(None),
        }
    };
    match a.job.parameters.0.objective {
        Objective::Makespan => drive::<Elitism>(a, ctx, &layout, warm, |_, _| Ok(())),
        Objective::Robust => drive::<Nsga2>(a, ctx, &layout, warm, |_, _| Ok(())),
    }
}

/// Re-plans a job's remaining work from its start state, on the residual
/// layout the state gives (rebuilt identically on every claim, so a
/// checkpoint resumes on it), warm-started with the greedy continuation of
/// its warm-start plan (the naive plan of the remaining welds without one);
/// the result carries the comparison from `t0`.
fn run_replan(a: &Assignment, ctx: &WorkerContext, layout: &Layout, doc: &Value) -> Result<WriteOp, String> {
    if a.job.parameters.0.objective != Objective::Makespan {
        return Err("re-planning optimises the makespan objective only".into());
    }
    let residual = StartState::from_value(doc)
        .and_then(|state| state.residual(layout))
        .map_err(|p| format!("stored start state is invalid: {p}"))?;
    let current = match &a.job.warm_start_plan {
        Some(plan) => {
            residual.read_plan(layout, &plan.0).map_err(|p| format!("stored warm-start plan is invalid: {p}"))?
        }
        None => naive_plan(&residual.layout),
    };
    let warm = || replan_warm_start(&residual, &current).map(Some).map_err(|e| e.to_string());
    drive::<Elitism>(a, ctx, &residual.layout, warm, |engine, outcome| {
        add_comparison(&residual, engine, &mut outcome.result)
    })
}

/// A typed result as the JSON document that is stored and served.
fn document<T: serde::Serialize>(x: &T) -> Result<Value, SolverError> {
    serde_json::to_value(x).map_err(|e| SolverError::BadState(format!("cannot write the result: {e}")))
}

/// The engine of a job: resumed from its checkpoint when that holds a state
/// of the right kind that fits the layout, started afresh otherwise. A
/// checkpoint that cannot be used is logged, counted and ignored: it never
/// fails the job.
fn open_engine<'l, P: Policy>(
    a: &Assignment,
    ctx: &WorkerContext,
    layout: &'l Layout,
    warm: impl FnOnce() -> Result<Option<Plan>, String>,
) -> Result<Engine<'l, P>, String> {
    let mut engine = open_or_start::<P>(a, ctx, layout, warm)?;
    engine.limit_recordings(ctx.recordings);
    Ok(engine)
}

/// [`open_engine`] before its bound on recordings.
fn open_or_start<'l, P: Policy>(
    a: &Assignment,
    ctx: &WorkerContext,
    layout: &'l Layout,
    warm: impl FnOnce() -> Result<Option<Plan>, String>,
) -> Result<Engine<'l, P>, String> {
    if let Some(text) = &a.checkpoint {
        let why = match Checkpoint::from_json(text) {
            Err(e) => format!("it does not parse ({e})"),
            Ok(checkpoint) => match Engine::<P>::from_checkpoint(layout, checkpoint) {
                Some(Ok(engine)) => return Ok(engine),
                Some(Err(e)) => e.to_string(),
                None => "it holds another kind of solver state".to_string(),
            },
        };
        tracing::warn!(job = %a.job.id, reason = %why, "ignoring the job's checkpoint; the job starts over");
        ctx.stats.checkpoints_discarded.fetch_add(1, Ordering::Relaxed);
    }
    Engine::new(layout, a.job.parameters.0.clone(), warm()?).map_err(|e| e.to_string())
}

/// Runs a job's engine from its checkpoint or from scratch; returns the
/// final write: the finished job, or a requeue when the pool stops for
/// shutdown. A cancel or a shutdown takes effect within a generation, or
/// within a few scenarios of the robust final phase. `complete` adds to the
/// finished run's outcome what the job needs beyond the policy's result.
fn drive<'l, P: Policy>(
    a: &Assignment,
    ctx: &WorkerContext,
    layout: &'l Layout,
    warm: impl FnOnce() -> Result<Option<Plan>, String>,
    complete: impl FnOnce(&Engine<'l, P>, &mut Outcome<P::Result>) -> Result<(), SolverError>,
) -> Result<WriteOp, String>
where
    JobObserver: Observer<P>,
{
    let job_id = a.job.id.clone();
    let mut engine: Engine<'l, P> = open_engine(a, ctx, layout, warm)?;
    let s = engine.state();
    let mut observer = JobObserver::new(&job_id, ctx.writes.clone(), ctx.stats.clone(), s.generation, s.evaluations);
    let run = engine.run_to_end(&mut observer, &a.control.stop);
    ctx.stats.recording_hits.fetch_add(engine.recording_hits(), Ordering::Relaxed);
    let reason = run.map_err(|e| e.to_string())?;
    if reason == StopReason::Cancelled && !a.control.is_cancelled() {
        observer.checkpoint(engine.checkpoint(), engine.state().generation);
        return Ok(WriteOp::Requeue { job_id });
    }
    let mut outcome = engine.outcome(reason).map_err(|e| e.to_string())?;
    complete(&engine, &mut outcome).map_err(|e| e.to_string())?;
    let plan = outcome.best.as_ref().map_or(Value::Null, PlanDocument::to_value);
    let result = document(&outcome.result).map_err(|e| e.to_string())?;
    let schedules = outcome.schedules.iter().map(document).collect::<Result<_, _>>().map_err(|e| e.to_string())?;
    let status = if reason == StopReason::Cancelled { JobStatus::Cancelled } else { JobStatus::Succeeded };
    Ok(WriteOp::Finish {
        job_id,
        status,
        stop_reason: Some(reason),
        result: Some((plan, result)),
        schedules,
        error: None,
    })
}
