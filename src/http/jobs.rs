//! `/v1/jobs`: submit (idempotently), list, fetch and cancel optimization jobs.

use axum::extract::State;
use axum::http::{HeaderMap, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;
use utoipa::IntoParams;

use super::AppState;
use super::dto::{Job, JobPage, SubmitJob};
use super::error::{ApiError, FieldError, Problem, ProblemType};
use super::extract::{ApiJson, ApiPath, ApiQuery};
use super::idempotency;
use super::layouts::request_layout;
use super::pagination::{PageQuery, page};
use crate::db::jobs::{CancelOutcome, JobRecord, JobStatus, NewJob, Submitted};
use crate::domain::optimizer::params::Objective;
use crate::domain::plan::Plan;

/// Seconds a client should wait when the queue is full.
const RETRY_AFTER_S: u32 = 5;

/// 64 random bits from the operating system's generator, for a drawn seed.
fn entropy() -> u64 {
    uuid::Uuid::new_v4().as_u64_pair().0
}

/// The job's answer with its `Location`.
fn job_response(status: StatusCode, record: JobRecord) -> Response {
    let location = format!("/v1/jobs/{}", record.id);
    (status, [(header::LOCATION, location)], ApiJson(Job::from(record))).into_response()
}

/// Submits an optimization job.
#[utoipa::path(
    post, path = "/v1/jobs", tag = "jobs", request_body = SubmitJob,
    params(("Idempotency-Key" = Option<String>, Header, min_length = 1, max_length = 255, pattern = "^[!-~]+$",
        description = "1 to 255 visible ASCII characters. Repeating a request with the same key and body returns the original job (200).")),
    responses(
        (status = 202, description = "Queued; `Location` names the job.", body = Job,
            headers(("Location" = String, description = "`/v1/jobs/{id}`"))),
        (status = 200, description = "A repeat of an earlier request with the same `Idempotency-Key` and body: the original job.", body = Job,
            headers(("Location" = String, description = "`/v1/jobs/{id}`"))),
        (status = 400, description = "Malformed JSON.", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large.", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not `application/json`.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid values (a bad `start_state` gets each problem's pointer under `/start_state`; a robust job cannot have one), a limit exceeded, or an `Idempotency-Key` reused with a different body. The limit on work counts simulations: population × generations, for robust `monte_carlo` jobs × (mc_samples + 2), for robust jobs plus archive_size × final_samples.", body = Problem, content_type = "application/problem+json"),
        (status = 429, description = "The queue is full; retry after `Retry-After` seconds.", body = Problem, content_type = "application/problem+json",
            headers(("Retry-After" = u32, description = "Seconds to wait."))),
        (status = 503, description = "The database does not take writes (a full disk, a deleted or corrupt file); retry after `Retry-After` seconds. `/readyz` says why.", body = Problem, content_type = "application/problem+json",
            headers(("Retry-After" = u32, description = "Seconds to wait."))),
    )
)]
pub async fn submit_job(
    State(state): State<AppState>,
    headers: HeaderMap,
    ApiJson(request): ApiJson<SubmitJob>,
) -> Result<Response, ApiError> {
    let key = idempotency::key(&headers)?;
    let hash = idempotency::body_hash(&request);
    if let Some(key) = &key
        && let Some((record, same)) = state.db.job_by_idempotency_key(key, &hash).await?
    {
        return if same { Ok(job_response(StatusCode::OK, record)) } else { Err(key_reused()) };
    }
    if let Some(reason) = state.pool.storage().problem() {
        let mut e = ApiError::new(ProblemType::NotReady, format!("jobs cannot be stored now: {reason}"));
        e.retry_after = Some(RETRY_AFTER_S);
        return Err(e);
    }

    let layout = request_layout(&state, request.layout_id.as_deref(), request.layout.as_ref()).await?;
    let mut wanted = request.parameters.clone();
    wanted.threads = wanted.threads.or(Some(1));
    let params = wanted.resolve(entropy(), 1).map_err(|errors| {
        ApiError::validation(
            errors
                .into_iter()
                .map(|e| FieldError { path: format!("/parameters/{}", e.name), message: e.message })
                .collect(),
        )
    })?;
    let mut errors = Vec::new();
    if params.threads > state.pool.workers() {
        errors.push(FieldError {
            path: "/parameters/threads".into(),
            message: format!("must be at most the {} worker slots, got {}", state.pool.workers(), params.threads),
        });
    }
    let (work, formula) = params.work();
    if work > u128::from(state.limits.max_work) {
        errors.push(FieldError {
            path: "/parameters".into(),
            message: format!("{formula} is {work}; the limit is {}", state.limits.max_work),
        });
    }
    if !errors.is_empty() {
        return Err(ApiError::validation(errors));
    }
    match &request.start_state {
        Some(doc) => {
            if params.objective == Objective::Robust {
                return Err(ApiError::invalid("/start_state", "re-planning optimises the makespan objective only"));
            }
            let residual = super::states::residual(&layout, doc, "/start_state")?;
            if let Some(plan) = &request.warm_start_plan {
                residual.read_plan(&layout, plan).map_err(|p| ApiError::problems("/warm_start_plan", p))?;
            }
        }
        None => {
            if let Some(doc) = &request.warm_start_plan {
                Plan::from_value(&layout, doc).map_err(|p| ApiError::problems("/warm_start_plan", p))?;
            }
        }
    }

    let id = super::new_id();
    let submitted = state
        .db
        .submit_job(
            NewJob {
                id: &id,
                layout_id: request.layout_id.as_deref(),
                layout: layout.document(),
                parameters: &params,
                warm_start_plan: request.warm_start_plan.as_ref(),
                start_state: request.start_state.as_ref(),
                idempotency: key.as_deref().map(|k| (k, &hash)),
            },
            state.limits.max_queued,
        )
        .await?;
    match submitted {
        Submitted::Created(record) => {
            state.pool.submitted();
            Ok(job_response(StatusCode::ACCEPTED, record))
        }
        Submitted::Replayed(record) => Ok(job_response(StatusCode::OK, record)),
        Submitted::KeyReused => Err(key_reused()),
        Submitted::QueueFull => {
            let mut e = ApiError::new(
                ProblemType::QueueFull,
                format!("the queue holds {} jobs, its limit; retry later", state.limits.max_queued),
            );
            e.retry_after = Some(RETRY_AFTER_S);
            Err(e)
        }
    }
}

/// The problem of a key reused with another body.
fn key_reused() -> ApiError {
    ApiError::new(
        ProblemType::IdempotencyKeyReused,
        "this Idempotency-Key was used before with a different request body",
    )
}

/// The query of `GET /v1/jobs`.
#[derive(Debug, Clone, Default, Deserialize, IntoParams)]
#[into_params(parameter_in = Query)]
pub struct JobListQuery {
    /// Only jobs in this state.
    pub status: Option<JobStatus>,
    /// Items per page, 1 to 100 (default 20).
    #[param(minimum = 1, maximum = 100)]
    pub page_size: Option<u32>,
    /// The `next_page_token` of the previous page.
    pub page_token: Option<String>,
}

/// Lists jobs, newest first.
#[utoipa::path(
    get, path = "/v1/jobs", tag = "jobs", params(JobListQuery),
    responses(
        (status = 200, description = "A page of jobs.", body = JobPage),
        (status = 422, description = "Bad `status`, `page_size` or `page_token`.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn list_jobs(
    State(state): State<AppState>,
    ApiQuery(query): ApiQuery<JobListQuery>,
) -> Result<ApiJson<JobPage>, ApiError> {
    let (size, before) = PageQuery { page_size: query.page_size, page_token: query.page_token }.resolve()?;
    let rows = state.db.jobs(query.status, before, size + 1).await?;
    let (items, next_page_token) = page(rows, size, |r| r.seq, Job::from);
    Ok(ApiJson(JobPage { items, next_page_token }))
}

/// Fetches a job.
#[utoipa::path(
    get, path = "/v1/jobs/{id}", tag = "jobs",
    params(("id" = String, Path, description = "Job id.")),
    responses(
        (status = 200, description = "The job.", body = Job),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn get_job(State(state): State<AppState>, ApiPath(id): ApiPath<String>) -> Result<ApiJson<Job>, ApiError> {
    let record = state.db.job(&id).await?.ok_or_else(|| ApiError::not_found("job", &id))?;
    Ok(ApiJson(record.into()))
}

/// Cancels a job: a queued one at once, a running one within one
/// generation, keeping its best plan so far as the result.
#[utoipa::path(
    post, path = "/v1/jobs/{id}/cancel", tag = "jobs",
    params(("id" = String, Path, description = "Job id.")),
    responses(
        (status = 202, description = "Cancellation accepted; the job shows `cancelled` once its worker stops.", body = Job),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has already finished.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn cancel_job(State(state): State<AppState>, ApiPath(id): ApiPath<String>) -> Result<Response, ApiError> {
    match state.pool.cancel(&id).await? {
        CancelOutcome::NotFound => Err(ApiError::not_found("job", &id)),
        CancelOutcome::Finished(status) => {
            Err(ApiError::conflict(format!("the job has already finished as {}", status.as_str())))
        }
        CancelOutcome::CancelledQueued | CancelOutcome::Running => {
            let record = state.db.job(&id).await?.ok_or_else(|| ApiError::not_found("job", &id))?;
            Ok((StatusCode::ACCEPTED, ApiJson(Job::from(record))).into_response())
        }
    }
}
