//! The controller program of a plan: its interlocks, which make it
//! drift-proof (`weldpath interlocks`). For any layout and plan, for a
//! finished job's best plan, and for each schedule of a robust job's front.
//! Programs are rebuilt deterministically from the plan; none is stored.
//! Each route answers the JSON document; its `.csv` twin one row per interlock.

use axum::extract::State;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use serde::Deserialize;
use serde_json::Value;

use super::AppState;
use super::dto::InterlocksRequest;
use super::error::{ApiError, Problem};
use super::extract::{ApiJson, ApiPath, ApiQuery};
use super::layouts::request_layout;
use super::robust::schedule_plan;
use super::trace::job_plan;
use crate::domain::interlock::{InterlockError, ProgramFormat, render_program};
use crate::domain::layout::Layout;
use crate::domain::plan::Plan;

/// `?format=`: the program's format; an undocumented alias of the `….csv`
/// operations, kept for existing scripts (each format is its own documented
/// operation, since generated clients read one media type per response).
#[derive(Debug, Clone, Deserialize)]
pub struct ProgramQuery {
    /// `json` (default): the versioned `weldpath-interlocks` document; `csv`: one row per interlock.
    pub format: Option<String>,
}

impl ProgramQuery {
    fn format(&self) -> Result<ProgramFormat, ApiError> {
        match &self.format {
            None => Ok(ProgramFormat::Json),
            Some(s) => s.parse().map_err(|e: String| ApiError::invalid("format", e)),
        }
    }
}

/// Builds and renders the program on the blocking pool. A plan whose nominal
/// simulation deadlocks is answered by `deadlocked`.
async fn program_response(
    layout: Layout,
    plan: Plan,
    format: ProgramFormat,
    deadlocked: fn(String) -> ApiError,
) -> Result<Response, ApiError> {
    let body = tokio::task::spawn_blocking(move || render_program(&layout, &plan, format))
        .await
        .map_err(|e| ApiError::internal(&e))?
        .map_err(|e| match e {
            InterlockError::Deadlock { .. } => deadlocked(e.to_string()),
            other => ApiError::internal(&other),
        })?;
    Ok(([(header::CONTENT_TYPE, format.content_type())], body).into_response())
}

/// The answer to a stored plan with a deadlock: it has no program.
fn stored_plan_deadlocks(message: String) -> ApiError {
    ApiError::conflict(format!("the plan deadlocks in its nominal simulation, so it has no interlocks: {message}"))
}

/// The interlocks of a request's plan in `format`.
async fn any_program(
    state: &AppState,
    request: &InterlocksRequest,
    format: ProgramFormat,
) -> Result<Response, ApiError> {
    let layout = request_layout(state, request.layout_id.as_deref(), request.layout.as_ref()).await?;
    let plan = Plan::from_value(&layout, &request.plan).map_err(|p| ApiError::problems("/plan", p))?;
    program_response(layout, plan, format, |m| ApiError::invalid("/plan", m)).await
}

/// The interlocks of any plan.
#[utoipa::path(
    post, path = "/v1/interlocks", tag = "interlocks", request_body = InterlocksRequest,
    responses(
        (status = 200, description = "The controller program: the versioned `weldpath-interlocks` document.", body = crate::domain::interlock::Interlock),
        (status = 400, description = "Malformed JSON.", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large.", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not `application/json`.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid layout or plan, or a plan whose nominal simulation deadlocks (the message names the first deadlock).", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn interlocks(
    State(state): State<AppState>,
    ApiQuery(query): ApiQuery<ProgramQuery>,
    ApiJson(request): ApiJson<InterlocksRequest>,
) -> Result<Response, ApiError> {
    any_program(&state, &request, query.format()?).await
}

/// The interlocks of any plan as CSV.
#[utoipa::path(
    post, path = "/v1/interlocks.csv", tag = "interlocks", request_body = InterlocksRequest,
    responses(
        (status = 200, description = CSV, body = String, content_type = "text/csv"),
        (status = 400, description = "Malformed JSON.", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large.", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not `application/json`.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid layout or plan, or a plan whose nominal simulation deadlocks (the message names the first deadlock).", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn interlocks_csv(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<InterlocksRequest>,
) -> Result<Response, ApiError> {
    any_program(&state, &request, ProgramFormat::Csv).await
}

/// The interlocks of a finished job's best plan in `format`.
async fn job_program(state: &AppState, id: &str, format: ProgramFormat) -> Result<Response, ApiError> {
    let (layout, result, _) = job_plan(state, id).await?;
    let plan_doc = result.get("plan").cloned().unwrap_or(Value::Null);
    let plan = Plan::from_value(&layout, &plan_doc).map_err(|e| ApiError::internal(&e))?;
    program_response(layout, plan, format, stored_plan_deadlocks).await
}

/// The interlocks of a finished job's best plan (for a robust job, its fastest deadlock-free schedule).
#[utoipa::path(
    get, path = "/v1/jobs/{id}/interlocks", tag = "interlocks",
    params(("id" = String, Path, description = "The job's id.")),
    responses(
        (status = 200, description = "The controller program, as for `POST /v1/interlocks`.", body = crate::domain::interlock::Interlock),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, has no plan, or its plan deadlocks.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_interlocks(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
    ApiQuery(query): ApiQuery<ProgramQuery>,
) -> Result<Response, ApiError> {
    job_program(&state, &id, query.format()?).await
}

/// The interlocks of a finished job's best plan as CSV.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/interlocks.csv", tag = "interlocks",
    params(("id" = String, Path, description = "The job's id.")),
    responses(
        (status = 200, description = CSV, body = String, content_type = "text/csv"),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, has no plan, or its plan deadlocks.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_interlocks_csv(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
) -> Result<Response, ApiError> {
    job_program(&state, &id, ProgramFormat::Csv).await
}

/// The interlocks of schedule `n` of a finished robust job's front in `format`.
async fn schedule_program(state: &AppState, id: &str, n: &str, format: ProgramFormat) -> Result<Response, ApiError> {
    let (_, layout, plan) = schedule_plan(state, id, n).await?;
    program_response(layout, plan, format, stored_plan_deadlocks).await
}

/// The interlocks of schedule `n` of a finished robust job's front.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/schedules/{n}/interlocks", tag = "interlocks",
    params(("id" = String, Path, description = "The job's id."),
        ("n" = u64, Path, description = "The schedule's number in the front, from 0.")),
    responses(
        (status = 200, description = "The controller program, as for `POST /v1/interlocks`.", body = crate::domain::interlock::Interlock),
        (status = 404, description = "No such job, or no schedule `n` in its front.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, is not robust, or the schedule deadlocks.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_schedule_interlocks(
    State(state): State<AppState>,
    ApiPath((id, n)): ApiPath<(String, String)>,
    ApiQuery(query): ApiQuery<ProgramQuery>,
) -> Result<Response, ApiError> {
    schedule_program(&state, &id, &n, query.format()?).await
}

/// The interlocks of schedule `n` of a finished robust job's front as CSV.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/schedules/{n}/interlocks.csv", tag = "interlocks",
    params(("id" = String, Path, description = "The job's id."),
        ("n" = u64, Path, description = "The schedule's number in the front, from 0.")),
    responses(
        (status = 200, description = CSV, body = String, content_type = "text/csv"),
        (status = 404, description = "No such job, or no schedule `n` in its front.", body = Problem, content_type = "application/problem+json"),
        (status = 409, description = "The job has not finished, is not robust, or the schedule deadlocks.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_schedule_interlocks_csv(
    State(state): State<AppState>,
    ApiPath((id, n)): ApiPath<(String, String)>,
) -> Result<Response, ApiError> {
    schedule_program(&state, &id, &n, ProgramFormat::Csv).await
}

/// The description of every CSV program answer.
const CSV: &str =
    "The program, one row per interlock: `robot,step,kind,weld,waits_for_robot,waits_for_step,progress,nominal_wait`.";
