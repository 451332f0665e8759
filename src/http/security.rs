//! Response hardening for every route: `X-Content-Type-Options: nosniff`
//! everywhere, a Content Security Policy with `frame-ancestors 'none'` on the
//! viewer and the docs UI, a URI length limit below hyper's, and problem+json
//! in place of any bare error response (the docs UI's 404s, for one).
//!
//! What hyper still answers itself, before any of this runs, with an empty
//! body: URIs over its 64 KiB limit (only when this layer's limit is raised
//! above it), header sections over its limit (431), and header values with
//! control characters other than tab (400). Clients see a bare status there.

use axum::extract::Request;
use axum::http::{HeaderValue, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};

use super::error::{ApiError, ProblemType};

/// Longest request URI (path and query), bytes; longer ones get 414.
pub const MAX_URI_BYTES: usize = 8 * 1024;

/// The viewer's policy: everything from this origin only, no inline script
/// or style, no plugins, no framing.
pub const VIEWER_POLICY: &str = "default-src 'self'; script-src 'self'; style-src 'self'; img-src 'self' data: blob:; \
     connect-src 'self'; object-src 'none'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'";

/// The docs UI's policy: as the viewer's, but Swagger UI sets inline styles
/// and embeds its fonts and icons as `data:` URLs.
pub const DOCS_POLICY: &str = "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; \
     img-src 'self' data: blob:; connect-src 'self'; font-src 'self' data:; object-src 'none'; base-uri 'none'; \
     form-action 'self'; frame-ancestors 'none'";

/// The policy of a path: the viewer's pages and assets, the docs UI's, or none.
fn policy(path: &str) -> Option<&'static str> {
    if path == "/viewer" || path.starts_with("/viewer/") {
        Some(VIEWER_POLICY)
    } else if path == "/docs" || path.starts_with("/docs/") {
        Some(DOCS_POLICY)
    } else {
        None
    }
}

/// Middleware: refuses overlong URIs, then sets the security headers and
/// turns bare error responses into problem+json.
pub async fn harden(request: Request, next: Next) -> Response {
    let policy = policy(request.uri().path());
    let uri_len = request.uri().path_and_query().map_or(0, |p| p.as_str().len());
    let mut response = if uri_len > MAX_URI_BYTES {
        ApiError::new(ProblemType::UriTooLong, format!("the URI is {uri_len} bytes; the limit is {MAX_URI_BYTES}"))
            .into_response()
    } else {
        next.run(request).await
    };
    if is_bare_error(&response) {
        response = bare_error_problem(response.status());
    }
    let headers = response.headers_mut();
    headers.insert(header::X_CONTENT_TYPE_OPTIONS, HeaderValue::from_static("nosniff"));
    if let Some(policy) = policy {
        headers.insert(header::CONTENT_SECURITY_POLICY, HeaderValue::from_static(policy));
        headers.insert(header::X_FRAME_OPTIONS, HeaderValue::from_static("DENY"));
    }
    response
}

/// An error status without a body type: something below the handlers answered.
fn is_bare_error(response: &Response) -> bool {
    let status = response.status();
    (status.is_client_error() || status.is_server_error()) && !response.headers().contains_key(header::CONTENT_TYPE)
}

/// The problem+json for a bare error status.
fn bare_error_problem(status: StatusCode) -> Response {
    let kind = match status {
        StatusCode::NOT_FOUND => ProblemType::NotFound,
        StatusCode::METHOD_NOT_ALLOWED => ProblemType::MethodNotAllowed,
        StatusCode::PAYLOAD_TOO_LARGE => ProblemType::PayloadTooLarge,
        StatusCode::URI_TOO_LONG => ProblemType::UriTooLong,
        StatusCode::UNSUPPORTED_MEDIA_TYPE => ProblemType::UnsupportedMediaType,
        StatusCode::SERVICE_UNAVAILABLE => ProblemType::NotReady,
        s if s.is_server_error() => ProblemType::InternalError,
        _ => ProblemType::BadRequest,
    };
    let detail = match kind {
        ProblemType::NotFound => "no such route or asset".to_string(),
        _ => status.canonical_reason().unwrap_or("the request failed").to_lowercase(),
    };
    let mut response = ApiError::new(kind, detail).into_response();
    if kind == ProblemType::BadRequest {
        *response.status_mut() = status;
    }
    response
}

/// An empty body, for tests of this module.
#[cfg(test)]
fn empty(status: StatusCode) -> Response {
    let mut r = Response::new(axum::body::Body::empty());
    *r.status_mut() = status;
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bare_errors_become_problems() {
        assert!(is_bare_error(&empty(StatusCode::NOT_FOUND)));
        assert!(!is_bare_error(&empty(StatusCode::OK)));
        let r = bare_error_problem(StatusCode::NOT_FOUND);
        assert_eq!(r.status(), StatusCode::NOT_FOUND);
        assert_eq!(r.headers()[header::CONTENT_TYPE], "application/problem+json");
        let r = bare_error_problem(StatusCode::IM_A_TEAPOT);
        assert_eq!(r.status(), StatusCode::IM_A_TEAPOT);
        assert_eq!(policy("/docs/x"), Some(DOCS_POLICY));
        assert_eq!(policy("/viewer"), Some(VIEWER_POLICY));
        assert_eq!(policy("/v1/jobs"), None);
        assert_eq!(policy("/docsx"), None);
    }
}
