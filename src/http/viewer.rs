//! The built-in viewer: hand-written HTML, JS and CSS compiled into the
//! binary, served at `/viewer` with no CDN and no internet.

use axum::Router;
use axum::http::header;
use axum::response::IntoResponse;
use axum::routing::get;

use super::AppState;

/// The viewer page.
const INDEX: &str = include_str!("viewer/index.html");
/// The viewer's script.
const SCRIPT: &str = include_str!("viewer/viewer.js");
/// The viewer's style sheet.
const STYLE: &str = include_str!("viewer/viewer.css");

/// Whether a path is one of the viewer's static assets, open without a token
/// (the page itself asks for the token and sends it with every API call).
pub fn is_viewer_asset(path: &str) -> bool {
    matches!(path, "/viewer" | "/viewer/" | "/viewer/index.html" | "/viewer/viewer.js" | "/viewer/viewer.css")
}

/// Serves a static asset with its content type; the assets change with the
/// binary only, so they may be cached briefly.
fn asset(content_type: &'static str, body: &'static str) -> impl IntoResponse {
    ([(header::CONTENT_TYPE, content_type), (header::CACHE_CONTROL, "public, max-age=300")], body)
}

/// The viewer's routes.
pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/viewer", get(|| async { asset("text/html; charset=utf-8", INDEX) }))
        .route("/viewer/", get(|| async { asset("text/html; charset=utf-8", INDEX) }))
        .route("/viewer/index.html", get(|| async { asset("text/html; charset=utf-8", INDEX) }))
        .route("/viewer/viewer.js", get(|| async { asset("text/javascript; charset=utf-8", SCRIPT) }))
        .route("/viewer/viewer.css", get(|| async { asset("text/css; charset=utf-8", STYLE) }))
}
