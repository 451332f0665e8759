//! The baseline a job is compared with, playable like its result: the
//! warm-start plan when the job was given one, else the naive plan of its
//! layout (as the solver chose it). Regenerated deterministically, never stored.

use axum::extract::State;
use axum::response::Response;

use super::AppState;
use super::error::{ApiError, Problem};
use super::extract::{ApiPath, ApiQuery};
use super::trace::{TraceQuery, parse_format, stored_layout, trace_response};
use crate::domain::naive::naive_plan;
use crate::domain::plan::Plan;

/// The trace of a job's baseline plan.
#[utoipa::path(
    get, path = "/v1/jobs/{id}/baseline/trace", tag = "jobs",
    params(("id" = String, Path, description = "The job's id."), TraceQuery),
    responses(
        (status = 200, description = "The baseline's trace (the warm-start plan, else the naive plan), in the same formats as `/v1/jobs/{id}/trace`.",
            content(
                (super::trace::TraceFile = "application/json"),
                (String = "text/csv"),
            )),
        (status = 404, description = "No such job.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Unknown format.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn job_baseline_trace(
    State(state): State<AppState>,
    ApiPath(id): ApiPath<String>,
    ApiQuery(query): ApiQuery<TraceQuery>,
) -> Result<Response, ApiError> {
    let format = parse_format(query.format.as_deref(), "format")?;
    let job = state.db.job(&id).await?.ok_or_else(|| ApiError::not_found("job", &id))?;
    let layout = stored_layout(&state, &id).await?;
    let warm = state.db.job_warm_start_plan(&id).await?.ok_or_else(|| ApiError::not_found("job", &id))?;
    let plan = match warm {
        Some(doc) => Plan::from_value(&layout, &doc).map_err(|e| ApiError::internal(&e))?,
        None => naive_plan(&layout),
    };
    trace_response(layout, plan, job.parameters.lambda, format).await
}
