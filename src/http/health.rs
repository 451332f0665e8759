//! Health, readiness and Prometheus metrics.

use std::fmt::Write;

use axum::extract::State;
use axum::http::{StatusCode, header};
use axum::response::{IntoResponse, Response};

use super::AppState;
use super::dto::Health;
use super::error::{ApiError, Problem, ProblemType};
use super::extract::ApiJson;
use crate::db::jobs::JobStatus;

/// Liveness: the process answers.
#[utoipa::path(get, path = "/healthz", tag = "operations",
    responses((status = 200, description = "The process is alive.", body = Health)))]
pub async fn healthz() -> ApiJson<Health> {
    ApiJson(Health { status: "ok".into() })
}

/// Readiness: the store takes writes (a probe at most every 5 s: the
/// database file is still the one opened, and a one-row write commits), its
/// file is not corrupt, and every worker thread is alive.
#[utoipa::path(get, path = "/readyz", tag = "operations",
    responses(
        (status = 200, description = "Ready to take jobs.", body = Health),
        (status = 503, description = "The database does not take writes, is corrupt or was deleted; the workers are down; or a shutdown is under way. `detail` says which.", body = Problem, content_type = "application/problem+json"),
    ))]
pub async fn readyz(State(state): State<AppState>) -> Result<ApiJson<Health>, ApiError> {
    if let Err(reason) = state.pool.storage().probe().await {
        return Err(ApiError::new(ProblemType::NotReady, reason));
    }
    if !state.pool.is_alive() {
        return Err(ApiError::new(ProblemType::NotReady, "the worker pool is not running"));
    }
    Ok(ApiJson(Health { status: "ready".into() }))
}

/// Prometheus metrics: jobs by status, queue depth, evaluation rate, worker use and request latencies.
#[utoipa::path(get, path = "/metrics", tag = "operations",
    responses(
        (status = 200, description = "Prometheus text format 0.0.4.", body = String, content_type = "text/plain; version=0.0.4"),
    ))]
pub async fn metrics(State(state): State<AppState>) -> Result<Response, ApiError> {
    let counts = state.db.job_counts().await?;
    let count = |s: JobStatus| counts.iter().find(|(st, _)| *st == s).map_or(0, |(_, n)| *n);
    let stats = state.pool.stats();
    let mut out = String::new();
    let _ = writeln!(out, "# HELP weldpath_jobs Jobs by status.\n# TYPE weldpath_jobs gauge");
    for s in JobStatus::ALL {
        let _ = writeln!(out, "weldpath_jobs{{status=\"{}\"}} {}", s.as_str(), count(s));
    }
    let _ =
        writeln!(out, "# HELP weldpath_queue_depth Jobs waiting for worker slots.\n# TYPE weldpath_queue_depth gauge");
    let _ = writeln!(out, "weldpath_queue_depth {}", count(JobStatus::Queued));
    let _ = writeln!(
        out,
        "# HELP weldpath_evaluations_per_second Simulator evaluations per second over the last seconds.\n\
         # TYPE weldpath_evaluations_per_second gauge\nweldpath_evaluations_per_second {}",
        stats.evaluations_per_second()
    );
    let _ = writeln!(
        out,
        "# HELP weldpath_evaluations_total Simulator evaluations since start-up.\n\
         # TYPE weldpath_evaluations_total counter\nweldpath_evaluations_total {}",
        stats.evaluations.load(std::sync::atomic::Ordering::Relaxed)
    );
    let _ = writeln!(
        out,
        "# HELP weldpath_checkpoints_discarded_total Checkpoints that could not be used; their jobs started over.\n\
         # TYPE weldpath_checkpoints_discarded_total counter\nweldpath_checkpoints_discarded_total {}",
        stats.checkpoints_discarded.load(std::sync::atomic::Ordering::Relaxed)
    );
    let _ = writeln!(
        out,
        "# HELP weldpath_recording_hits_total Bottleneck searches that took their start plan's recorded run \
         from the job's shelf (--recordings-mib) instead of simulating it; counted when the job stops.\n\
         # TYPE weldpath_recording_hits_total counter\nweldpath_recording_hits_total {}",
        stats.recording_hits.load(std::sync::atomic::Ordering::Relaxed)
    );
    let _ = writeln!(
        out,
        "# HELP weldpath_node_info This node's id (--node-id).\n# TYPE weldpath_node_info gauge\n\
         weldpath_node_info{{node=\"{}\"}} 1",
        state.pool.node().replace('\\', "\\\\").replace('"', "\\\"")
    );
    let _ = writeln!(
        out,
        "# HELP weldpath_worker_slots Worker slots.\n# TYPE weldpath_worker_slots gauge\nweldpath_worker_slots {}",
        state.pool.workers()
    );
    let _ = writeln!(
        out,
        "# HELP weldpath_worker_slots_busy Worker slots held by running jobs.\n\
         # TYPE weldpath_worker_slots_busy gauge\nweldpath_worker_slots_busy {}",
        stats.busy_slots.load(std::sync::atomic::Ordering::Relaxed)
    );
    let _ = writeln!(
        out,
        "# HELP weldpath_event_readers Tasks reading live progress for event streams, one per followed job.\n\
         # TYPE weldpath_event_readers gauge\nweldpath_event_readers {}\n\
         # HELP weldpath_event_readers_started_total Event-stream reader tasks started since start-up.\n\
         # TYPE weldpath_event_readers_started_total counter\nweldpath_event_readers_started_total {}\n\
         # HELP weldpath_event_reads_total Database queries of the event-stream readers since start-up.\n\
         # TYPE weldpath_event_reads_total counter\nweldpath_event_reads_total {}",
        state.live.readers(),
        state.live.readers_started(),
        state.live.reads()
    );
    state.metrics.render(&mut out);
    Ok((StatusCode::OK, [(header::CONTENT_TYPE, "text/plain; version=0.0.4; charset=utf-8")], out).into_response())
}
