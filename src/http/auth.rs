//! Optional bearer-token authentication (`WELDPATH_API_TOKEN`).

use axum::extract::{Request, State};
use axum::http::header;
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use super::AppState;
use super::error::{ApiError, ProblemType};

/// Whether a path is open without a token: health checks, and the docs UI's
/// and the viewer's static assets.
pub fn is_public(path: &str) -> bool {
    matches!(path, "/healthz" | "/readyz" | "/docs")
        || path.starts_with("/docs/")
        || super::viewer::is_viewer_asset(path)
}

/// Compares in time independent of where the inputs differ.
fn same(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// Middleware: with a token configured, requires `Authorization: Bearer <token>`.
pub async fn require_token(State(state): State<AppState>, request: Request, next: Next) -> Response {
    let Some(token) = state.token.as_deref() else { return next.run(request).await };
    if is_public(request.uri().path()) {
        return next.run(request).await;
    }
    let given = request
        .headers()
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.strip_prefix("Bearer ").or_else(|| v.strip_prefix("bearer ")));
    match given {
        Some(g) if same(g.trim().as_bytes(), token.as_bytes()) => next.run(request).await,
        Some(_) => ApiError::new(ProblemType::Unauthorized, "the bearer token is wrong").into_response(),
        None => ApiError::new(ProblemType::Unauthorized, "send `Authorization: Bearer <token>`").into_response(),
    }
}
