//! `/v1/simulate`: evaluate plans synchronously, as `weldpath simulate` does.

use axum::extract::State;
use axum::response::{IntoResponse, Response};
use serde_json::Value;

use super::AppState;
use super::dto::{CompareRequest, SimulateRequest};
use super::error::{ApiError, Problem};
use super::extract::{ApiJson, ApiQuery};
use super::layouts::request_layout;
use super::trace::{CSV_DESCRIPTION, ChromeTrace, TraceFile, parse_format, trace_response};
use crate::domain::comparison::Comparison;
use crate::domain::export::TraceFormat;
use crate::domain::layout::Layout;
use crate::domain::plan::Plan;
use crate::domain::simulator::{DEFAULT_LAMBDA, Simulator};
use crate::domain::trace::Summary;

/// λ from a request, checked.
fn lambda(value: Option<f64>) -> Result<f64, ApiError> {
    let l = value.unwrap_or(DEFAULT_LAMBDA);
    if l.is_finite() && l >= 0.0 { Ok(l) } else { Err(ApiError::invalid("/lambda", "must be a finite number >= 0")) }
}

/// Simulates plans on the blocking pool, away from the request threads.
async fn summarize(layout: Layout, plans: Vec<Plan>, lambda: f64) -> Result<Vec<Summary>, ApiError> {
    tokio::task::spawn_blocking(move || {
        let mut sim = Simulator::new(&layout, lambda);
        plans
            .iter()
            .enumerate()
            .map(|(i, plan)| sim.summarize(plan).map_err(|e| ApiError::invalid(format!("/plans/{i}"), e.to_string())))
            .collect::<Result<Vec<_>, _>>()
    })
    .await
    .map_err(|e| ApiError::internal(&e))?
}

/// Parses a plan document against the layout, reporting problems under `prefix`.
fn plan(layout: &Layout, doc: &Value, prefix: &str) -> Result<Plan, ApiError> {
    Plan::from_value(layout, doc).map_err(|p| ApiError::problems(prefix, p))
}

/// `?trace=`: answer with the plan's trace instead of its summary. An
/// undocumented alias of the `/v1/simulate/trace.*` operations, kept for the
/// viewer and existing scripts.
#[derive(Debug, Clone, serde::Deserialize)]
pub struct SimulateQuery {
    /// `json`, `chrome` or `csv`: return the trace in that format.
    pub trace: Option<String>,
}

/// The layout, plan and λ of a simulate request, checked.
async fn simulation(state: &AppState, request: &SimulateRequest) -> Result<(Layout, Plan, f64), ApiError> {
    let lambda = lambda(request.lambda)?;
    let mut layout = request_layout(state, request.layout_id.as_deref(), request.layout.as_ref()).await?;
    let p = match &request.start_state {
        Some(doc) => {
            let residual = super::states::residual(&layout, doc, "/start_state")?;
            let p = residual.read_plan(&layout, &request.plan).map_err(|e| ApiError::problems("/plan", e))?;
            layout = residual.layout;
            p
        }
        None => plan(&layout, &request.plan, "/plan")?,
    };
    Ok((layout, p, lambda))
}

/// Simulates one plan and returns its summary (with the undocumented `?trace=`, its trace).
#[utoipa::path(
    post, path = "/v1/simulate", tag = "simulate", request_body = SimulateRequest,
    responses(
        (status = 200, description = "The plan's summary, as `weldpath simulate` prints it.", body = Summary),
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
    let (layout, p, lambda) = simulation(&state, &request).await?;
    if let Some(format) = trace {
        return trace_response(layout, p, lambda, format).await;
    }
    let mut summaries = summarize(layout, vec![p], lambda).await?;
    summaries.pop().map(|s| ApiJson(s).into_response()).ok_or_else(|| ApiError::internal(&"no summary"))
}

/// Simulates one plan and answers with its trace in `format`.
async fn simulate_trace(state: AppState, request: SimulateRequest, format: TraceFormat) -> Result<Response, ApiError> {
    let (layout, p, lambda) = simulation(&state, &request).await?;
    trace_response(layout, p, lambda, format).await
}

/// Simulates one plan and returns its native trace.
#[utoipa::path(
    post, path = "/v1/simulate/trace.json", tag = "simulate", request_body = SimulateRequest,
    responses(
        (status = 200, description = "The plan's native trace, as `weldpath simulate --trace` writes it.", body = TraceFile),
        (status = 400, description = "Malformed JSON.", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large.", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not `application/json`.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid layout or plan.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn simulate_trace_json(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<SimulateRequest>,
) -> Result<Response, ApiError> {
    simulate_trace(state, request, TraceFormat::Json).await
}

/// Simulates one plan and returns its Chrome trace.
#[utoipa::path(
    post, path = "/v1/simulate/trace.chrome.json", tag = "simulate", request_body = SimulateRequest,
    responses(
        (status = 200, description = "The plan's trace in the Chrome Trace Event Format.", body = ChromeTrace),
        (status = 400, description = "Malformed JSON.", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large.", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not `application/json`.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid layout or plan.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn simulate_trace_chrome(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<SimulateRequest>,
) -> Result<Response, ApiError> {
    simulate_trace(state, request, TraceFormat::Chrome).await
}

/// Simulates one plan and returns its motions as CSV.
#[utoipa::path(
    post, path = "/v1/simulate/trace.csv", tag = "simulate", request_body = SimulateRequest,
    responses(
        (status = 200, description = CSV_DESCRIPTION, body = String, content_type = "text/csv"),
        (status = 400, description = "Malformed JSON.", body = Problem, content_type = "application/problem+json"),
        (status = 413, description = "Body too large.", body = Problem, content_type = "application/problem+json"),
        (status = 415, description = "Not `application/json`.", body = Problem, content_type = "application/problem+json"),
        (status = 422, description = "Invalid layout or plan.", body = Problem, content_type = "application/problem+json"),
    )
)]
pub async fn simulate_trace_csv(
    State(state): State<AppState>,
    ApiJson(request): ApiJson<SimulateRequest>,
) -> Result<Response, ApiError> {
    simulate_trace(state, request, TraceFormat::Csv).await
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
