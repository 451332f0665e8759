//! The HTTP API: axum routes under `/v1`, problem+json errors, optional
//! bearer auth, metrics, the OpenAPI document and the docs UI.

pub mod auth;
pub mod baseline;
pub mod documents;
pub mod drift;
pub mod dto;
pub mod error;
pub mod extract;
pub mod health;
pub mod idempotency;
pub mod interlocks;
pub mod jobs;
pub mod layouts;
pub mod live;
pub mod metrics;
pub mod openapi;
pub mod pagination;
pub mod progress;
pub mod robust;
pub mod security;
pub mod simulate;
pub mod states;
pub mod trace;
pub mod viewer;

use std::sync::Arc;

use axum::Router;
use axum::extract::DefaultBodyLimit;
use axum::http::header;
use axum::routing::get;
use utoipa::OpenApi;
use utoipa_axum::router::OpenApiRouter;
use utoipa_axum::routes;
use utoipa_swagger_ui::SwaggerUi;

use self::error::{ApiError, ProblemType};
use self::live::LiveProgress;
use self::metrics::RequestMetrics;
use crate::db::Db;
use crate::domain::layout::LayoutLimits;
use crate::jobs::JobPool;

/// The limits the API enforces.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Limits {
    /// Largest request body, bytes.
    pub max_body_bytes: usize,
    /// Most robots, welds and workpieces in a layout.
    pub layout: LayoutLimits,
    /// Largest work of a job in simulations: population × generations, for
    /// robust `monte_carlo` jobs × (mc_samples + 2), for robust jobs plus
    /// archive_size × final_samples (see [`Parameters::work`](crate::domain::optimizer::params::Parameters::work)).
    pub max_work: u64,
    /// Most queued jobs; submissions beyond get 429.
    pub max_queued: u64,
}

impl Default for Limits {
    fn default() -> Limits {
        Limits {
            max_body_bytes: 10 * 1024 * 1024,
            layout: LayoutLimits::DEFAULT,
            max_work: 100_000_000,
            max_queued: 1000,
        }
    }
}

/// What every handler shares.
#[derive(Clone)]
pub struct AppState {
    /// The job store.
    pub db: Db,
    /// The worker pool.
    pub pool: Arc<JobPool>,
    /// The limits.
    pub limits: Arc<Limits>,
    /// Request latencies.
    pub metrics: Arc<RequestMetrics>,
    /// The shared readers of the live event streams.
    pub live: Arc<LiveProgress>,
    /// The bearer token, when auth is on.
    pub token: Option<Arc<str>>,
}

/// A new opaque id.
pub fn new_id() -> String {
    uuid::Uuid::new_v4().simple().to_string()
}

/// The documented routes.
fn api_router() -> OpenApiRouter<AppState> {
    OpenApiRouter::with_openapi(openapi::ApiDoc::openapi())
        .routes(routes!(layouts::create_layout, layouts::list_layouts))
        .routes(routes!(layouts::get_layout, layouts::delete_layout))
        .routes(routes!(jobs::submit_job, jobs::list_jobs))
        .routes(routes!(jobs::get_job))
        .routes(routes!(jobs::cancel_job))
        .routes(routes!(progress::list_generations))
        .routes(routes!(progress::job_events))
        .routes(routes!(progress::job_result))
        .routes(routes!(trace::job_trace_json))
        .routes(routes!(trace::job_trace_chrome))
        .routes(routes!(trace::job_trace_csv))
        .routes(routes!(baseline::job_baseline_trace_json))
        .routes(routes!(baseline::job_baseline_trace_chrome))
        .routes(routes!(baseline::job_baseline_trace_csv))
        .routes(routes!(robust::job_pareto))
        .routes(routes!(robust::job_schedule))
        .routes(routes!(robust::job_schedule_trace_json))
        .routes(routes!(robust::job_schedule_trace_chrome))
        .routes(routes!(robust::job_schedule_trace_csv))
        .routes(routes!(interlocks::interlocks))
        .routes(routes!(interlocks::interlocks_csv))
        .routes(routes!(interlocks::job_interlocks))
        .routes(routes!(interlocks::job_interlocks_csv))
        .routes(routes!(interlocks::job_schedule_interlocks))
        .routes(routes!(interlocks::job_schedule_interlocks_csv))
        .routes(routes!(drift::drift))
        .routes(routes!(drift::job_drift))
        .routes(routes!(drift::job_schedule_drift))
        .routes(routes!(simulate::simulate))
        .routes(routes!(simulate::simulate_trace_json))
        .routes(routes!(simulate::simulate_trace_chrome))
        .routes(routes!(simulate::simulate_trace_csv))
        .routes(routes!(simulate::compare))
        .routes(routes!(states::create_state))
        .routes(routes!(health::healthz))
        .routes(routes!(health::readyz))
        .routes(routes!(health::metrics))
}

/// The OpenAPI document, with the constraints utoipa's types cannot hold
/// (see [`openapi::add_constraints`]).
pub fn openapi() -> serde_json::Value {
    let mut doc = api_router().split_for_parts().1;
    openapi::add_unauthorized(&mut doc);
    openapi::describe_event_stream(&mut doc);
    utoipa::Modify::modify(&openapi::ProblemTypeNames, &mut doc);
    let mut value = serde_json::to_value(&doc).unwrap_or_default();
    openapi::add_constraints(&mut value);
    value
}

/// The OpenAPI document as committed in `openapi/openapi.json`.
pub fn openapi_json() -> String {
    serde_json::to_string_pretty(&openapi()).map(|s| s + "\n").unwrap_or_default()
}

/// Answers unknown routes.
async fn not_found() -> ApiError {
    ApiError::new(ProblemType::NotFound, "no such route")
}

/// Answers known routes with another method.
async fn method_not_allowed() -> ApiError {
    ApiError::new(ProblemType::MethodNotAllowed, "the route does not take this method")
}

/// The whole application router.
pub fn router(state: AppState) -> Router {
    let (api, _) = api_router().split_for_parts();
    let doc = openapi();
    let spec = openapi_json();
    // Undocumented aliases of the per-format trace operations, for the viewer and existing scripts.
    api.route("/v1/jobs/{id}/trace", get(trace::job_trace))
        .route("/v1/jobs/{id}/baseline/trace", get(baseline::job_baseline_trace))
        .route("/v1/jobs/{id}/schedules/{n}/trace", get(robust::job_schedule_trace))
        .route("/openapi.json", get(move || async move { ([(header::CONTENT_TYPE, "application/json")], spec) }))
        .merge(SwaggerUi::new("/docs").external_url_unchecked("/docs/openapi.json", doc))
        .merge(viewer::routes())
        .fallback(not_found)
        .method_not_allowed_fallback(method_not_allowed)
        .layer(DefaultBodyLimit::max(state.limits.max_body_bytes))
        .layer(axum::middleware::from_fn_with_state(state.clone(), auth::require_token))
        .layer(axum::middleware::from_fn_with_state(state.clone(), error::track_storage))
        .layer(axum::middleware::from_fn_with_state(state.clone(), metrics::track_latency))
        .layer(axum::middleware::from_fn(security::harden))
        .layer(tower_http::trace::TraceLayer::new_for_http())
        .with_state(state)
}
