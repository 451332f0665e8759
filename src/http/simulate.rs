//! `/v1/simulate`: evaluate plans synchronously, as `weldpath simulate` does.

use axum::extract::State;
use axum::response::{IntoResponse, Response};
use serde_json::Value;

use super::AppState;
use super::dto::{CompareRequest, Comparison, SimulateRequest, SimulationSummary};
use super::error::{ApiError, Problem};
use super::extract::{ApiJson, ApiQuery};
use super::layouts::request_layout;
use super::trace::{TraceFile, parse_format, trace_response};
use crate::domain::layout::Layout;
use crate::domain::plan::Plan;
use crate::domain::simulator::{DEFAULT_LAMBDA, Simulator};

/// λ from a request, checked.
fn lambda(value: Option<f64>) -> Result<f64, ApiError> {
    let l = value.unwrap_or(DEFAULT_LAMBDA);
    if l.is_finite() && l >= 0.0 { Ok(l) } else { Err(ApiError::invalid("/lambda", "must be a finite number >= 0")) }
}

/// Simulates plans on the blocking pool, away from the request threads.
async fn summarize(layout: Layout, plans: Vec<Plan>, lambda: f64) -> Result<Vec<SimulationSummary>, ApiError> {
    tokio::task::spawn_blocking(move || {
        let mut sim = Simulator::new(&layout, lambda);
        plans
            .iter()
            .enumerate()
            .map(|(i, plan)| {
                sim.summarize(plan)
                    .map(SimulationSummary::from)
                    .map_err(|e| ApiError::invalid(format!("/plans/{i}"), e.to_string()))
            })
            .collect::<Result<Vec<_>, _>>()
    })
    .await
    .map_err(|e| ApiError::internal(&e))?
}

/// Parses a plan document against the layout, reporting problems under `prefix`.
fn plan(layout: &Layout, doc: &Value, prefix: &str) -> Result<Plan, ApiError> {
    Plan::from_value(layout, doc).map_err(|p| ApiError::problems(prefix, p))
}

/// `?trace=`: answer with the plan's trace instead of its summary.
#[derive(Debug, Clone, serde::Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct SimulateQuery {
    /// `json`, `chrome` or `csv`: return the trace in that format.
    pub trace: Option<String>,
}

/// Simulates one plan and returns its summary, or with `?trace=` its trace.
#[utoipa::path(
    post, path = "/v1/simulate", tag = "simulate", request_body = SimulateRequest, params(SimulateQuery),
    responses(
        (status = 200, description = "The plan's summary, as `weldpath simulate` prints it; with `?trace=json|chrome|csv`, its trace in that format.",
            content(
                (SimulationSummary = "application/json"),
                (TraceFile = "application/json"),
                (String = "text/csv"),
            )),
        (status = 400, description = "Malformed JSON.", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large.", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not `application/json`.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid layout or plan.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn simulate(
    State(state): State<AppState>,
    ApiQuery(query): ApiQuery<SimulateQuery>,
    ApiJson(request): ApiJson<SimulateRequest>,
) -> Result<Response, ApiError> {
    let trace = query.trace.as_deref().map(|f| parse_format(Some(f), "trace")).transpose()?;
    let lambda = lambda(request.lambda)?;
    let mut layout = request_layout(&state, request.layout_id.as_deref(), request.layout.as_ref()).await?;
    let p = match &request.start_state {
        Some(doc) => {
            let residual = super::states::residual(&layout, doc, "/start_state")?;
            let p = residual.read_plan(&layout, &request.plan).map_err(|e| ApiError::problems("/plan", e))?;
            layout = residual.layout;
            p
        }
        None => plan(&layout, &request.plan, "/plan")?,
    };
    if let Some(format) = trace {
        return trace_response(layout, p, lambda, format).await;
    }
    let mut summaries = summarize(layout, vec![p], lambda).await?;
    summaries.pop().map(|s| ApiJson(s).into_response()).ok_or_else(|| ApiError::internal(&"no summary"))
}

/// Simulates two plans and returns both summaries and their differences (b − a).
#[utoipa::path(
    post, path = "/v1/simulate/compare", tag = "simulate", request_body = CompareRequest,
    responses(
        (status = 200, description = "Both summaries and b − a.", body = Comparison),
        (status = 400, description = "Malformed JSON.", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large.", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not `application/json`.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid layout or plans, or not exactly two plans.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn compare(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<CompareRequest>,
) -> Result<ApiJson<Comparison>, ApiError> {
    let lambda = lambda(request.lambda)?;
    if request.plans.len() != 2 {
        return Err(ApiError::invalid("/plans", format!("must hold exactly 2 plans, got {}", request.plans.len())));
    }
    let layout = request_layout(&state, request.layout_id.as_deref(), request.layout.as_ref()).await?;
    let plans = request
        .plans
        .iter()
        .enumerate()
        .map(|(i, doc)| plan(&layout, doc, &format!("/plans/{i}")))
        .collect::<Result<Vec<_>, _>>()?;
    let mut summaries = summarize(layout, plans, lambda).await?.into_iter();
    match (summaries.next(), summaries.next()) {
        (Some(a), Some(b)) => Ok(ApiJson(Comparison::new(a, b))),
        _ => Err(ApiError::internal(&"missing summaries")),
    }
}
