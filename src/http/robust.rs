//! Robust jobs' Pareto fronts: the final front, each of its schedules and
//! their traces. A schedule's number is its position in the front sorted by
//! makespan, from 0; the points are stored when the job finishes (a
//! cancelled job keeps the front it had found).

use axum::extract::State;
use axum::response::Response;

use super::AppState;
use super::dto::{ParetoFront, ParetoPoint, Schedule};
use super::error::{ApiError, Problem};
use super::extract::{ApiJson, ApiPath, ApiQuery};
use super::trace::{CSV_DESCRIPTION, ChromeTrace, TraceFile, TraceQuery, parse_format, stored_layout, trace_response};
use crate::db::jobs::{JobRecord, JobStatus};
use crate::domain::export::TraceFormat;
use crate::domain::layout::Layout;
use crate::domain::optimizer::params::Objective;
use crate::domain::plan::Plan;
use crate::domain::robust::report::{FrontSchedule, RobustResult};

/// A finished robust job and its stored result.
async fn finished_robust_job(state: &AppState, id: &str) -> Result<(JobRecord, RobustResult), ApiError> {
    let job = state.db.job(id).await?.ok_or_else(|| ApiError::not_found("job", id))?;
    if job.parameters.0.objective != Objective::Robust {
        return Err(ApiError::conflict(
            "the job optimizes makespan only and has no Pareto front; submit it with `\"objective\": \"robust\"`",
        ));
    }
    if !job.status.is_finished() {
        return Err(ApiError::conflict(format!(
            "the job is {}; its Pareto front exists once it finishes",
            job.status.as_str()
        )));
    }
    let result = state.db.result(id).await?.ok_or_else(|| match job.status {
        JobStatus::Failed => ApiError::conflict("the job failed; it has no Pareto front"),
        _ => ApiError::conflict("the job was cancelled before it started; it has no Pareto front"),
    })?;
    let result = serde_json::from_value(result).map_err(|e| ApiError::internal(&e))?;
    Ok((job, result))
}

/// Schedule `n` of a finished robust job: the job, its layout and the schedule's plan.
pub async fn schedule_plan(state: &AppState, id: &str, n: &str) -> Result<(JobRecord, Layout, Plan), ApiError> {
    let (job, schedule) = stored_schedule(state, id, n).await?;
    let layout = stored_layout(state, id).await?;
    let plan = schedule.plan.plan(&layout).map_err(|e| ApiError::internal(&e))?;
    Ok((job, layout, plan))
}

/// Schedule `n` of a finished robust job: the stored point with its plan.
pub async fn stored_schedule(state: &AppState, id: &str, n: &str) -> Result<(JobRecord, FrontSchedule), ApiError> {
    let (job, result) = finished_robust_job(state, id).await?;
    let size = result.front_size;
    let out_of_range =
        || ApiError::not_found("schedule", &format!("{n} (the front's schedules are 0 to {})", size.saturating_sub(1)));
    let k: u64 = n.parse().map_err(|_| out_of_range())?;
    let point = state.db.schedule(id, k).await?.ok_or_else(out_of_range)?;
    let schedule = serde_json::from_value(point).map_err(|e| ApiError::internal(&e))?;
    Ok((job, schedule))
}

/// Lists a finished robust job's Pareto front.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/pareto", tag = "robust",
    params(("id" = String, Path, description = "Job id.")),
    responses(
        (status = 200, description = "The final front sorted by makespan and numbered from 0, each point with its Monte Carlo figures (for a cancelled job, the front found before it stopped).", body = ParetoFront),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, failed, was cancelled before it started, or optimizes makespan only.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_pareto(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
) -> Result<ApiJson<ParetoFront>, ApiError> {
    let (_, result) = finished_robust_job(&state, &id).await?;
    let pick = |s: &Option<FrontSchedule>| s.as_ref().map(|s| s.point.schedule_id as u64);
    let (fastest, knee, most_robust) = (pick(&result.fastest), pick(&result.knee), pick(&result.most_robust));
    let items = result.front.into_iter().map(ParetoPoint::from).collect();
    Ok(ApiJson(ParetoFront {
        items,
        hypervolume: result.hypervolume,
        reference: result.reference,
        robustness: result.robustness,
        fastest,
        knee,
        most_robust,
    }))
}

/// Fetches one schedule of a finished robust job's front, with its plan.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/schedules/{n}", tag = "robust",
    params(("id" = String, Path, description = "Job id."),
        ("n" = u64, Path, description = "The schedule's number in the front sorted by makespan, from 0.")),
    responses(
        (status = 200, description = "The schedule's figures and plan.", body = Schedule),
        (status = 404, description = "No such job, or no schedule `n` in its front.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, failed, was cancelled before it started, or optimizes makespan only.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_schedule(
    State(state): State<AppState>,
    ApiPath((id, n)): ApiPath<(String, String)>,
) -> Result<ApiJson<Schedule>, ApiError> {
    let (_, schedule) = stored_schedule(&state, &id, &n).await?;
    Ok(ApiJson(Schedule::from(schedule)))
}

/// The trace of schedule `n` of a finished robust job in `format`.
async fn schedule_trace_in(state: &AppState, id: &str, n: &str, format: TraceFormat) -> Result<Response, ApiError> {
    let (job, layout, plan) = schedule_plan(state, id, n).await?;
    trace_response(layout, plan, job.parameters.0.lambda, format).await
}

/// `GET /v1/jobs/{id}/schedules/{n}/trace?format=`: the undocumented alias of the three schedule trace operations.
pub async fn job_schedule_trace(
    State(state): State<AppState>,
    ApiPath((id, n)): ApiPath<(String, String)>,
    ApiQuery(query): ApiQuery<TraceQuery>,
) -> Result<Response, ApiError> {
    let format = parse_format(query.format.as_deref(), "format")?;
    schedule_trace_in(&state, &id, &n, format).await
}

/// The native trace of one schedule of a finished robust job's front.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/schedules/{n}/trace.json", tag = "robust",
    params(("id" = String, Path, description = "Job id."),
        ("n" = u64, Path, description = "The schedule's number in the front sorted by makespan, from 0.")),
    responses(
        (status = 200, description = "The schedule's native trace, regenerated on the job's layout copy.", body = TraceFile),
        (status = 404, description = "No such job, or no schedule `n` in its front.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, failed, was cancelled before it started, or optimizes makespan only.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_schedule_trace_json(
    State(state): State<AppState>,
    ApiPath((id, n)): ApiPath<(String, String)>,
) -> Result<Response, ApiError> {
    schedule_trace_in(&state, &id, &n, TraceFormat::Json).await
}

/// The Chrome trace of one schedule of a finished robust job's front.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/schedules/{n}/trace.chrome.json", tag = "robust",
    params(("id" = String, Path, description = "Job id."),
        ("n" = u64, Path, description = "The schedule's number in the front sorted by makespan, from 0.")),
    responses(
        (status = 200, description = "The schedule's trace in the Chrome Trace Event Format.", body = ChromeTrace),
        (status = 404, description = "No such job, or no schedule `n` in its front.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, failed, was cancelled before it started, or optimizes makespan only.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_schedule_trace_chrome(
    State(state): State<AppState>,
    ApiPath((id, n)): ApiPath<(String, String)>,
) -> Result<Response, ApiError> {
    schedule_trace_in(&state, &id, &n, TraceFormat::Chrome).await
}

/// The motions of one schedule of a finished robust job's front as CSV.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/schedules/{n}/trace.csv", tag = "robust",
    params(("id" = String, Path, description = "Job id."),
        ("n" = u64, Path, description = "The schedule's number in the front sorted by makespan, from 0.")),
    responses(
        (status = 200, description = CSV_DESCRIPTION, body = String, content_type = "text/csv"),
        (status = 404, description = "No such job, or no schedule `n` in its front.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, failed, was cancelled before it started, or optimizes makespan only.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_schedule_trace_csv(
    State(state): State<AppState>,
    ApiPath((id, n)): ApiPath<(String, String)>,
) -> Result<Response, ApiError> {
    schedule_trace_in(&state, &id, &n, TraceFormat::Csv).await
}
