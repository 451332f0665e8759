//! The built-in viewer: hand-written HTML, native ES modules and CSS compiled
//! into the binary, served at `/viewer` with no CDN, no build step and no
//! internet. One route serves every asset of the table below with its content
//! type, `Cache-Control: no-cache` and a content-hash ETag, so a browser
//! revalidates each module and an upgrade never mixes old and new modules.

pub mod assets;
pub mod standalone;

use axum::Router;
use axum::extract::Path;
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::routing::get;

pub use self::assets::{ASSETS, Asset, asset};
use super::AppState;
use super::error::{ApiError, ProblemType};

/// The path of the viewer's page among the assets.
const INDEX: &str = "index.html";

/// Whether a path is one of the viewer's static assets, open without a token:
/// module imports carry no `Authorization` header (the page itself asks for
/// the token and sends it with every API call).
pub fn is_viewer_asset(path: &str) -> bool {
    match path {
        "/viewer" | "/viewer/" => true,
        _ => path.strip_prefix("/viewer/").is_some_and(|p| asset(p).is_some()),
    }
}

/// Whether an `If-None-Match` header value matches `etag` (weak comparison,
/// RFC 9110 §13.1.2: a list of entity tags or `*`).
fn matches_etag(if_none_match: &str, etag: &str) -> bool {
    if_none_match.split(',').map(str::trim).any(|t| t == "*" || t.strip_prefix("W/").unwrap_or(t) == etag)
}

/// Answers with one asset, or 304 when the client already has this version.
fn serve(a: &'static Asset, headers: &HeaderMap) -> Response {
    let etag = a.etag();
    let fresh = headers.get(header::IF_NONE_MATCH).and_then(|v| v.to_str().ok()).is_some_and(|v| matches_etag(v, etag));
    let tag = HeaderValue::from_str(etag).unwrap_or(HeaderValue::from_static("\"\""));
    let common = [(header::ETAG, tag), (header::CACHE_CONTROL, HeaderValue::from_static("no-cache"))];
    if fresh {
        return (StatusCode::NOT_MODIFIED, common).into_response();
    }
    (common, [(header::CONTENT_TYPE, HeaderValue::from_static(a.content_type))], a.body).into_response()
}

/// `GET /viewer` and `/viewer/`: the page.
async fn index(headers: HeaderMap) -> Response {
    match asset(INDEX) {
        Some(a) => serve(a, &headers),
        None => ApiError::new(ProblemType::NotFound, "the viewer page is missing").into_response(),
    }
}

/// `GET /viewer/{*path}`: any asset of the table.
async fn any_asset(Path(path): Path<String>, headers: HeaderMap) -> Response {
    match asset(&path) {
        Some(a) => serve(a, &headers),
        None => ApiError::new(ProblemType::NotFound, format!("the viewer has no asset {path:?}")).into_response(),
    }
}

/// The viewer's routes.
pub fn routes() -> Router<AppState> {
    Router::new().route("/viewer", get(index)).route("/viewer/", get(index)).route("/viewer/{*path}", get(any_asset))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn if_none_match_accepts_lists_weak_tags_and_star() {
        let tag = "\"abc\"";
        assert!(matches_etag("\"abc\"", tag));
        assert!(matches_etag("\"x\", W/\"abc\"", tag));
        assert!(matches_etag("*", tag));
        assert!(!matches_etag("\"abd\"", tag));
        assert!(!matches_etag("", tag));
    }

    #[test]
    fn only_table_paths_are_open() {
        assert!(is_viewer_asset("/viewer"));
        assert!(is_viewer_asset("/viewer/"));
        assert!(is_viewer_asset("/viewer/main.js"));
        assert!(is_viewer_asset("/viewer/views/player.js"));
        assert!(!is_viewer_asset("/viewer/nope.js"));
        assert!(!is_viewer_asset("/viewer/../v1/jobs"));
        assert!(!is_viewer_asset("/viewerx"));
    }
}
